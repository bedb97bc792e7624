"""Several wheels at separations that are not multiples of half a bay, checked another way.

At separations of k L/2 the Floquet phase of another wheel's offset is +-1,
so sign errors in it, wheels placed ahead instead of behind, or the static
load of the wrong wheel go unseen.  Here the separations are 2.5 and 3.3 m
(4.17 and 5.5 bays), with a wheel both ahead and behind, and the references
are built from other pieces of the code than the ones under test: the
stationary receptance of the rail (slow loads) and the single-pair
coefficients ``alpha`` (the interaction of Sheng et al., J. Sound Vib. 293
(2006), Sec. 2, assembled by hand).
"""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.track.interaction import WheelTrackInteraction
from railrough.components.track.model import TrackModel
from railrough.components.track.moving_load import moving_receptance_matrices
from railrough.components.track.receptance import rail_receptance

#: 700 Hz: above the pad resonance the rail carries waves far enough for wheels 2.5-3.3 m apart to interact.
OMEGA = 2 * np.pi * 700.0
M = 5


@pytest.fixture(scope="module")
def params():
    return load_parameters(overrides={"numerics.min_wavelength_m": 0.6 / M, "numerics.grid_points": 64})


@pytest.fixture(scope="module")
def model(params):
    return TrackModel.from_parameters(params)


def _stationary_fourier(model, omega, a, b, n=48):
    """Position Fourier coefficients n = -2M..2M of the stationary receptance, load at s+a, response at s+b."""
    L = model.spacing
    s = np.arange(n) * L / n
    h = np.array([rail_receptance(model, np.array([omega]), (si + a) % L, (si + a) % L + (b - a))[0] for si in s])
    return np.fft.fft(h) / n


@pytest.mark.parametrize("offsets", [(0.0, -2.5), (0.0, 3.3)])
@pytest.mark.slow
def test_slow_wheels_see_each_other_through_the_stationary_receptance(model, offsets):
    """As c -> 0, A[v, w, p, m] -> the position coefficient p - m of H(s + a_w -> s + a_v), O(c)."""
    A = moving_receptance_matrices(model, 0.01, M, offsets=offsets, omega0=OMEGA, tol=1e-9)
    idx = np.arange(-M, M + 1)
    for v, w in ((0, 1), (1, 0), (1, 1)):
        coef = _stationary_fourier(model, OMEGA, offsets[w], offsets[v])
        ref = coef[(idx[:, None] - idx[None, :]) % coef.size]
        assert np.max(np.abs(A[v, w] - ref)) <= 1e-2 * np.max(np.abs(ref)), (v, w)
    # the wheels are coupled at this distance (and, slowly, reciprocal: A[0, 1] ~ A[1, 0])
    assert 0.1 < np.max(np.abs(A[0, 1])) / np.max(np.abs(A[0, 0])) < 0.9


def _forces_by_hand(params, model, offsets_m, speed):
    """The interaction of Sec. 2 assembled from the separation blocks by their documented phases.

    Wheel v runs at x = c t + a_v, a_v = -d_v (behind the first);
    ``alpha_{p-m}(m w_s; a_w -> a_v) = exp(2 pi i (p a_v - m a_w) / L) B_{a_v - a_w}[p, m]``
    (:func:`railrough.components.track.moving_load.separation_blocks`); for p != 0
    ``F_{v,p} (1/k_H - 1/(M (p w_s)^2)) + sum_{w, m != 0} A F_{w,m} = -W sum_w A[v, w, p, 0]``.
    """
    from railrough.components.track.moving_load import separation_blocks

    L = model.spacing
    a = -np.asarray(offsets_m)
    W, ws = len(a), 2 * np.pi * speed / L
    m = np.arange(-M, M + 1)
    blocks, _ = separation_blocks(model, speed, M, sorted({round(x - y, 12) for x in a for y in a}),
                                  tol=params.numerics.quadrature_tol)
    A = np.array([[np.exp(2j * np.pi * (m[:, None] * a[v] - m[None, :] * a[w]) / L) * blocks[round(a[v] - a[w], 12)]
                   for w in range(W)] for v in range(W)])  # [v, w, p, m]
    keep = m != 0
    kH, Mw, load = params.contact.stiffness_N_m, params.wheel.mass_kg, params.wheel.static_load_N
    n = keep.sum()
    S = np.zeros((W * n, W * n), dtype=complex)
    rhs = np.zeros(W * n, dtype=complex)
    for v in range(W):
        rows = slice(v * n, (v + 1) * n)
        rhs[rows] = -load * A[v][:, keep, M].sum(axis=0)  # the static load of every wheel w
        for w in range(W):
            S[rows, w * n:(w + 1) * n] = A[v, w][np.ix_(keep, keep)]
        S[rows, rows] += np.diag(1 / kH - 1 / (Mw * (m[keep] * ws) ** 2))
    F = np.zeros((W, m.size), dtype=complex)
    F[:, keep] = np.linalg.solve(S, rhs).reshape(W, n)
    F[:, M] = load
    x = np.arange(params.numerics.grid_points) * L / params.numerics.grid_points
    # F_w(t) = sum F_m exp(i m w_s t), and wheel w is at rail position x when c t = x - a_w
    return np.array([np.real(np.exp(1j * np.outer(x - a[w], m) * ws / speed) @ F[w]) for w in range(W)])


@pytest.mark.parametrize("offsets", [[0.0, 2.5], [0.0, 3.3, 10.0]])
@pytest.mark.slow
def test_wheels_match_the_interaction_assembled_by_hand(params, model, offsets):
    speed = 40.0
    p = params.replace(**{"operation.wheel_offsets_m": offsets})
    got = WheelTrackInteraction(p, speed=speed).solve(None).force
    ref = _forces_by_hand(p, model, offsets, speed)
    fluct = np.ptp(ref, axis=1).max()
    assert np.max(np.abs(got - ref)) <= 1e-9 * fluct
    single = WheelTrackInteraction(params, speed=speed).solve(None).force[0]
    assert np.max(np.abs(got[1] - single)) > 1e-3 * fluct  # the wheels do interact at this distance
