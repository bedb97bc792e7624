"""The adaptive bisection of the wavenumber rules (components/track/quadrature.bisect_panels): a panel
that holds only some entries (the cell's windows) is bisected as if it held them all, the others zero."""

import numpy as np

from railrough.components.track.quadrature import bisect_panels

# Entries of peaked integrands 1 / ((g - c)^2 + w^2) on [0, 10]: four proxies, then two point diagonals.
CENTRES = np.array([1.3, 2.9, 6.1, 7.7, 3.4, 8.2])
WIDTHS = np.array([0.05, 0.2, 0.01, 0.3, 0.1, 0.02])


GL = np.polynomial.legendre.leggauss(8)


def _exact(lo, hi):
    """The integrals of every entry over [lo, hi] by the 8-point Gauss rule of the panel, (panels, 6)."""
    g = 0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * GL[0]
    w = 0.5 * (hi - lo)[:, None] * GL[1]
    return np.einsum("pk,pkc->pc", w, 1 / ((g[..., None] - CENTRES) ** 2 + WIDTHS**2)).astype(complex)


def _antiderivative(g):
    return np.arctan((g[:, None] - CENTRES) / WIDTHS) / WIDTHS


def _window(lo):
    """Entries a panel holds: those whose centre lies within 3 of the panel's root (left end rounded)."""
    root = np.floor(lo)
    return np.abs(CENTRES[None, :] - (root[:, None] + 0.5)) <= 3.0


def _dense(lo, hi, kind):
    return np.where(_window(lo), _exact(lo, hi), 0.0)


def _compact(lo, hi, kind):
    """The same integrals as (values, columns), the held entries first, 6 in unused slots (width 5)."""
    held = _window(lo)
    order = np.argsort(~held, axis=1, kind="stable")[:, :5]
    cols = np.where(np.take_along_axis(held, order, axis=1), order, 6)
    vals = np.where(cols < 6, np.take_along_axis(_exact(lo, hi), np.minimum(cols, 5), axis=1), 0.0)
    return vals, cols


def test_a_compact_integrand_gives_the_panels_of_the_dense_one():
    lo, hi = np.arange(10.0), np.arange(1.0, 11.0)
    kind = np.zeros(10, dtype=int)
    cross = np.array([False, True, False, False])
    dense = bisect_panels(_dense, lo, hi, kind, 4, cross, 1e-9, 40, 1e-4)
    compact = bisect_panels(_compact, lo, hi, kind, 4, cross, 1e-9, 40, 1e-4, ncols=6)
    assert dense[3] and compact[3]
    assert len(dense[0]) > 60  # refined around the peaks, not accepted at once
    order_d, order_c = np.argsort(dense[0]), np.argsort(compact[0])
    np.testing.assert_array_equal(dense[0][order_d], compact[0][order_c])
    np.testing.assert_array_equal(dense[1][order_d], compact[1][order_c])
    # the rule integrates the held entries to the tolerance of their L1 scale (the integrands are positive)
    held = _window(compact[0])
    rule = np.where(held, _exact(compact[0], compact[1]).real, 0.0).sum(axis=0)
    truth = np.where(_window(lo), _antiderivative(hi) - _antiderivative(lo), 0.0).sum(axis=0)
    assert np.all(np.abs(rule - truth)[:4] <= 1e-8 * truth[:4])

def test_the_depth_limit_stops_the_bisection_unconverged():
    lo, hi = np.array([1.0]), np.array([2.0])
    out = bisect_panels(_compact, lo, hi, np.zeros(1, dtype=int), 4, np.zeros(4, dtype=bool), 1e-14, 3,
                        ncols=6)
    assert not out[3] and (out[1] - out[0]).min() == 1 / 2**4  # bisected three levels deep, no further
