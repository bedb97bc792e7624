"""The far harmonics of an interval interpolated (components/track/far_harmonics.py) against node-by-node sums."""

import numpy as np
import pytest

from railrough.components.track import far_harmonics as fh


def test_the_lagrange_basis_reproduces_polynomials_below_its_degree():
    x = np.random.default_rng(1).uniform(-0.3, 2.2, 50)
    t = fh.chebyshev_points(-0.3, 2.2, 9)
    basis = fh.lagrange_basis(x, t)
    for degree in range(9):
        np.testing.assert_allclose(basis @ t**degree, x**degree, rtol=0, atol=1e-12 * 2.2**degree)
    np.testing.assert_allclose(fh.lagrange_basis(t[3:4], t), np.eye(9)[3:4])  # a node on a point


def test_a_pole_off_the_interval_is_interpolated_geometrically():
    """1/(x - z) on [-1, 1] with z = 2.5: the Bernstein ellipse through z has rho = 2.5 + sqrt(5.25) = 4.79,
    so the error falls about as rho^-r (Trefethen 2013, Thm 8.2)."""
    x = np.linspace(-1, 1, 201)
    errors = []
    for r in (6, 10, 14):
        basis = fh.lagrange_basis(x, fh.chebyshev_points(-1, 1, r))
        t = fh.chebyshev_points(-1, 1, r)
        errors.append(np.abs(basis @ (1 / (t - 2.5)) - 1 / (x - 2.5)).max())
    rho = 2.5 + np.sqrt(2.5**2 - 1)
    assert errors[1] < errors[0] * rho**-3 and errors[2] < errors[1] * rho**-3


def _case(seed=3, K=300, nh=23, n=3, r=12, separations=(0.0, 1.37)):
    """Nodes on [2, 5]; harmonics with poles near the nodes (near) or far from them, phases, W, weights."""
    rng = np.random.default_rng(seed)
    nodes = np.sort(rng.uniform(2.0, 5.0, K))
    poles = np.linspace(-30, 30, nh) + 0.05j  # those within a few units of [2, 5] are near
    def inverse_at(t, harmonics=None):
        z = poles if harmonics is None else poles[harmonics]
        return 1.0 / (t[:, None] - z[None, :])
    E = np.exp(2j * np.pi * rng.uniform(size=(nh, n)))
    W = rng.normal(size=(K, n, n)) + 1j * rng.normal(size=(K, n, n))
    weights = [rng.uniform(size=K) * np.exp(1j * nodes * d) for d in separations]
    return nodes, inverse_at, E, W, weights, poles, r


def _direct(dinv, E, W, h):
    x = dinv[:, :, None] * E.conj()[None]
    y = dinv[:, :, None] * E[None]
    return np.einsum("k,kpj,kjl,kml->pm", h, x, W, y)


@pytest.mark.parametrize("separations", [(0.0, 1.37), (0.0, 1.37, -1.37, 3.3, -3.3, 0.4)])
def test_the_interval_sum_equals_the_node_by_node_sum(separations):
    """Two separations take the near-near products one per separation, six form each node's once (both
    paths of add_support)."""
    assert (len(separations) >= fh._NEAR_PRODUCTS) == (len(separations) == 6)
    nodes, inverse_at, E, W, weights, poles, r = _case(separations=separations)
    dinv = inverse_at(nodes)
    s = fh.split(nodes, inverse_at, r, 1e-10)
    close = np.flatnonzero((poles.real > -1) & (poles.real < 8))
    assert set(close) <= set(s.near) and len(s.near) < len(poles) / 2
    out = [np.zeros((len(poles),) * 2, dtype=complex) for _ in weights]
    fh.add_support(out, s, E, W, weights)
    for got, h in zip(out, weights):
        want = _direct(dinv, E, W, h)
        scale = np.einsum("k,kp,km->pm", np.abs(h), np.abs(dinv), np.abs(dinv)) * np.abs(W).max() * 9
        assert np.abs(got - want).max() < 1e-9 * np.abs(want).max()
        assert (np.abs(got - want) <= 1e-8 * scale).all()  # every entry to its own size, the far ones too
    # the sums of 1/D_m times node values, from the interpolant and the corrections
    values = np.column_stack([weights[0], nodes**2])
    np.testing.assert_allclose(fh.weighted_sums(s, values), dinv.T @ values, rtol=1e-8)


@pytest.mark.parametrize("eps", [1e-4, 1e-8])
def test_the_error_follows_eps(eps):
    nodes, inverse_at, E, W, weights, poles, r = _case(r=20)
    dinv = inverse_at(nodes)
    s = fh.split(nodes, inverse_at, r, eps)
    out = [np.zeros((len(poles),) * 2, dtype=complex)]
    fh.add_support(out, s, E, W, weights[:1])
    want = _direct(dinv, E, W, weights[0])
    err = np.abs(out[0] - want).max() / np.abs(want).max()
    assert err < 10 * eps
