"""The 2D steady rolling contact solved in the continuum (components/contact/chebyshev2d.py).

References: Hertz's line contact and Carter's closed form (Johnson 1985, eqs. 4.45 and 8.39-8.44),
which the method must reproduce to round-off on the Hertz profile; the power identity of steady
rolling; the panel solver of steady2d.py (an independent discretisation of the same equations).
"""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.contact import chebyshev2d as c2
from railrough.components.contact import steady2d as sd
from railrough.components.contact.carter import carter
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.hertz import hertz_line

PARAMS = load_parameters()
E = elastic_from_params(PARAMS).e_star
R = PARAMS.wheel.radius_m
MU = PARAMS.contact.friction_coefficient
L = PARAMS.sleeper.spacing_m
N = PARAMS.numerics.grid_points
X = np.arange(N) * L / N


def _hertz(force):
    a, p0 = hertz_line(force / PARAMS.contact.width_m, 1.0 / R, E)
    return float(a), float(p0)


@pytest.mark.parametrize("xi", [2.7e-4, 1.3e-3, -2.1e-3])
def test_the_hertz_profile_gives_hertz_and_carter_to_round_off(xi):
    forces = np.array([0.63e5, 1.0e5, 1.71e5])
    res = c2.contacts(c2.ProfileSlope(np.zeros(N), L), np.array([0.113, 0.287, 0.431]),
                      forces / PARAMS.contact.width_m, R, E, xi, MU)
    assert res.ok.all()
    for i, F in enumerate(forces):
        a, p0 = _hertz(F)
        ref = carter(a, p0, MU, xi, E)
        assert res.half_length[i] == pytest.approx(a, rel=1e-12)
        assert abs(res.centre[i]) < 1e-12 * a
        assert res.force_per_width[i] == pytest.approx(ref.force_per_width, rel=1e-11)
        if ref.c > 0:
            assert res.stick_start[i] == pytest.approx(a - 2 * ref.c, abs=1e-11 * a)


def test_the_frictional_work_is_carters_slip_and_obeys_the_power_identity():
    a, p0 = _hertz(1e5)
    xi = 1.1e-3
    res = c2.contacts(c2.ProfileSlope(np.zeros(N), L), np.array([0.2]), np.array([1e5 / PARAMS.contact.width_m]),
                      R, E, xi, MU)
    edges = np.linspace(-1.2 * a, 1.2 * a, 97)
    work = res.work(edges[None, :-1], edges[None, 1:], points=8)[0]
    # the power identity of steady rolling: the whole work is xi |Fx'|
    assert work.sum() == pytest.approx(abs(xi * res.force_per_width[0]), rel=2e-4)
    # and each interval's work is Carter's |q s| / V integrated there
    ref = carter(a, p0, MU, xi, E)
    fine = np.linspace(-1.2 * a, 1.2 * a, 96 * 400 + 1)
    mid = 0.5 * (fine[1:] + fine[:-1])
    dens = np.abs(ref.traction(mid) * ref.slip_velocity(mid, 1.0))
    carter_work = dens.reshape(96, 400).sum(axis=1) * (fine[1] - fine[0])
    assert np.allclose(work, carter_work, atol=2e-3 * carter_work.max())


def test_full_slip_slides_the_whole_patch():
    a, p0 = _hertz(1e5)
    xi = 1.4 * 2 * MU * p0 / E
    res = c2.contacts(c2.ProfileSlope(np.zeros(N), L), np.array([0.3]), np.array([1e5 / PARAMS.contact.width_m]),
                      R, E, xi, MU)
    assert res.full_slip[0] and res.force_per_width[0] == pytest.approx(-MU * 1e5 / PARAMS.contact.width_m, rel=1e-12)
    edges = np.linspace(-1.1 * a, 1.1 * a, 41)
    assert res.work(edges[None, :-1], edges[None, 1:], points=8).sum() == pytest.approx(
        xi * MU * 1e5 / PARAMS.contact.width_m, rel=2e-4)


def _rough(seed=4, scale=1.0):
    rng = np.random.default_rng(seed)
    return scale * sum(amp * np.cos(2 * np.pi * k * X / L + rng.uniform(0, 2 * np.pi))
                       for k, amp in ((19, 0.5e-6), (61, 0.3e-6), (150, 0.1e-6), (240, 0.05e-6)))


def test_the_expansion_converges_spectrally_in_its_nodes():
    slope = c2.ProfileSlope(_rough(), L)
    xs = np.array([0.0417, 0.2113, 0.3391, 0.5127])
    P = np.full(4, 1e5 / PARAMS.contact.width_m)
    ref = c2.contacts(slope, xs, P, R, E, 9e-4, MU, nodes=96)
    for nodes, tol in ((24, 1e-3), (32, 1e-5), (48, 1e-6)):
        res = c2.contacts(slope, xs, P, R, E, 9e-4, MU, nodes=nodes)
        assert np.allclose(res.force_per_width, ref.force_per_width, rtol=tol)
        assert np.allclose(res.half_length, ref.half_length, rtol=tol)


def test_a_rough_profile_agrees_with_the_panel_solver():
    """The same contact on a profile with 3 cm to 2.5 mm roughness, solved on panels of a / 96:
    the panels' first-order error bounds the difference (docs/contact.md: +0.2 to +0.5 % at a / 96)."""
    r = _rough(scale=2.0)
    slope = c2.ProfileSlope(r, L)
    a, _ = _hertz(1e5)
    dx = a / 96
    half = int(np.ceil(1.6 * a / dx))
    x = np.arange(-half, half + 1) * dx
    from railrough.components.contact.wear import fourier_refine

    m = 16
    fine = fourier_refine(r, m)
    h = L / N
    for k in (71, 233, 418):
        pos = k * h + x
        # the profile at the panels from its trigonometric interpolant sampled 16 times finer
        prof = np.interp(pos, np.arange(fine.size + 1) * h / m, np.append(fine, fine[0]), period=L)
        gap = x ** 2 / (2 * R) - (prof - np.interp(k * h, np.arange(fine.size) * h / m, fine))
        panel = sd.steady_contacts(gap[None], [1e5 / PARAMS.contact.width_m], 9e-4, MU, E, dx)
        cont = c2.contacts(slope, np.array([k * h]), np.array([1e5 / PARAMS.contact.width_m]), R, E, 9e-4, MU)
        assert cont.ok[0]
        assert panel.force_per_width[0] == pytest.approx(cont.force_per_width[0], rel=0.008)
        loaded = np.flatnonzero(panel.pressure[0] > 0)
        assert abs(x[loaded[-1]] + 0.5 * dx - (cont.centre[0] + cont.half_length[0])) < 1.5 * dx
        assert abs(x[loaded[0]] - 0.5 * dx - (cont.centre[0] - cont.half_length[0])) < 1.5 * dx


def test_a_patch_in_pieces_is_reported_not_solved():
    r = np.zeros(N)
    d = (X - 0.3 + L / 2) % L - L / 2
    r -= 25e-6 * np.exp(-(d / 0.002) ** 2)  # a pit under the wheel splits the patch
    res = c2.contacts(c2.ProfileSlope(r, L), np.array([0.3, 0.1]), np.full(2, 1e5 / PARAMS.contact.width_m),
                      R, E, 1e-3, MU)
    assert not res.ok[0] and res.ok[1]


def test_the_profile_slope_is_the_trigonometric_interpolants():
    r = 1e-6 * np.cos(2 * np.pi * 37 * X / L + 0.3) + 0.4e-6 * np.sin(2 * np.pi * 211 * X / L)
    slope = c2.ProfileSlope(r, L)
    x = np.linspace(0.0, L, 997, endpoint=False) + 0.00013
    k1, k2 = 2 * np.pi * 37 / L, 2 * np.pi * 211 / L
    exact = -1e-6 * k1 * np.sin(k1 * x + 0.3) + 0.4e-6 * k2 * np.cos(k2 * x)
    assert np.abs(slope.slope(x) - exact).max() < 1e-3 * np.abs(exact).max()
    curv = -1e-6 * k1 ** 2 * np.cos(k1 * x + 0.3) - 0.4e-6 * k2 ** 2 * np.sin(k2 * x)
    assert np.abs(slope.curvature(x) - curv).max() < 3e-3 * np.abs(curv).max()


def _patch_fields(res):
    return [res.ok, res.centre, res.half_length, res.force_per_width, res.stick_start, res.a, res.a_stick]


def test_a_contact_solved_again_on_the_same_profile_and_loads_reuses_only_what_they_fix():
    # a wheelset's loop solves one passage's contact for each of its creepages: the normal contact is kept,
    # and what comes out is what a contact that has kept nothing gives, to the bit
    rng = np.random.default_rng(4)
    r = 2e-6 * np.cos(2 * np.pi * 13 * X / L + 0.3) + 1e-7 * rng.standard_normal(N)
    x = np.arange(N) * L / N + 0.13 * L / N
    P1 = 1e5 / PARAMS.contact.width_m * (1 + 0.1 * np.sin(2 * np.pi * X / L))
    P2 = P1 * (1 + 0.05 * np.cos(2 * np.pi * 3 * X / L))

    def solve(profile, positions, P, xi):
        return c2.contacts(c2.profile_slope(profile, L), positions, P, R, E, xi, MU)

    c2.forget_reused()
    solve(r, x, P1, 1e-3)
    for profile, positions, P, xi in ((r, x, P1, 2.7e-3), (r, x, P2, 1e-3), (r, x + 0.2 * L / N, P1, 1e-3),
                                      (r + 1e-7 * np.sin(2 * np.pi * 40 * X / L), x, P1, 1e-3)):
        again = solve(profile, positions, P, xi)
        c2.forget_reused()
        fresh = solve(profile, positions, P, xi)
        assert all(np.array_equal(u, v) for u, v in zip(_patch_fields(again), _patch_fields(fresh)))
        solve(r, x, P1, 1e-3)  # kept again for the next case
    kept = solve(r, x, P1, 1e-3)
    kept.ok[:] = False  # a caller's change of what it got changes nothing kept
    assert solve(r, x, P1, 1e-3).ok.any()
