"""The 2D steady rolling contact on panels (components/contact/steady2d.py) and the model 'steady2d'.

steady2d.py solves the patches the continuum method cannot (a patch in pieces); the model
'steady2d' of wear.py uses both.  References: Carter's closed form (Johnson 1985, section 8.2)
on a Hertz patch; the transient step of transient2d iterated to its steady state with the
pressure frozen; the power identity of steady rolling; the model 'carter' of wear.py on smooth
and long-wavelength profiles.
"""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.contact import steady2d as sd
from railrough.components.contact import wear as wear_module
from railrough.components.contact.carter import carter
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.hertz import hertz_line
from railrough.components.contact.wear import fourier_refine, passage_wear

PARAMS = load_parameters()
EL = elastic_from_params(PARAMS)
E = EL.e_star
R = PARAMS.wheel.radius_m
MU = PARAMS.contact.friction_coefficient
P = 1e5 / PARAMS.contact.width_m
A, P0 = (float(v) for v in hertz_line(P, 1.0 / R, E))
N = PARAMS.numerics.grid_points
L = PARAMS.sleeper.spacing_m
X = np.arange(N) * L / N
KR = PARAMS.contact.wear_constant_kg_N_m / PARAMS.rail.density_kg_m3


def _window(ppa, shift=0.37, span=3.6):
    """Panels of a/ppa about the wheel, the gap of the smooth rail centred ``shift`` panels off a panel."""
    dx = A / ppa
    n = int(np.ceil(span * A / dx)) | 1
    x = (np.arange(n) - (n - 1) / 2) * dx
    return x, dx, (x - shift * dx) ** 2 / (2 * R)


def test_the_normal_contact_of_a_smooth_rail_is_hertz():
    x, dx, gap = _window(48)
    res = sd.steady_contacts(gap[None], [P], 1e-3, MU, E, dx)
    p = res.pressure[0]
    assert p.sum() * dx == pytest.approx(P, rel=1e-12)
    loaded = np.flatnonzero(p > 0)
    half = 0.5 * (loaded[-1] - loaded[0] + 1) * dx
    assert abs(half - A) <= dx
    assert p.max() == pytest.approx(P0, rel=5e-3)


@pytest.mark.parametrize("xi", [3e-4, 1e-3, -2.5e-3])
def test_the_traction_on_a_hertz_patch_converges_to_carter_at_first_order(xi):
    errors = []
    for ppa in (20, 40, 80):
        x, dx, gap = _window(ppa)
        res = sd.steady_contacts(gap[None], [P], xi, MU, E, dx)
        errors.append(res.force_per_width[0] / carter(A, P0, MU, xi, E).force_per_width - 1.0)
    errors = np.array(errors)
    assert np.all(errors > 0) and np.all(errors < 0.5 / np.array([20, 40, 80]))
    assert 1.6 < errors[0] / errors[1] < 2.4 and 1.6 < errors[1] / errors[2] < 2.4  # order 1


def test_full_slip_gives_the_friction_bound_and_the_power_identity():
    x, dx, gap = _window(30)
    xi = 2.0 * MU * P0 / E * 1.3  # beyond Carter's saturation creepage
    res = sd.steady_contacts(gap[None], [P], xi, MU, E, dx)
    assert res.force_per_width[0] == pytest.approx(-MU * P, rel=1e-12)
    assert res.work[0].sum() * dx == pytest.approx(xi * MU * P, rel=1e-12)


def _rough_gap(x, seed=3, amplitude=0.6e-6):
    rng = np.random.default_rng(seed)
    r = np.zeros_like(x)
    for lam in (0.004, 0.007, 0.013, 0.031):
        r += amplitude * rng.uniform(0.5, 1.0) * np.cos(2 * np.pi * x / lam + rng.uniform(0, 2 * np.pi))
    return x ** 2 / (2 * R) - r


def test_the_frictional_work_obeys_the_power_identity_on_a_rough_profile():
    x, dx, _ = _window(40)
    gaps = np.array([_rough_gap(x, seed) for seed in range(5)])
    for xi in (4e-4, -1.3e-3):
        res = sd.steady_contacts(gaps, np.full(5, P), xi, MU, E, dx)
        assert np.allclose(res.work.sum(axis=1) * dx, np.abs(xi * res.force_per_width), rtol=1e-10)
        assert np.all(np.sign(res.force_per_width) == -np.sign(xi))


def test_the_traction_changes_sign_with_the_creepage():
    x, dx, _ = _window(40)
    gaps = np.array([_rough_gap(x, seed) for seed in range(3)])
    a = sd.steady_contacts(gaps, np.full(3, P), 7e-4, MU, E, dx)
    b = sd.steady_contacts(gaps, np.full(3, P), -7e-4, MU, E, dx)
    assert np.allclose(a.traction, -b.traction, atol=1e-9 * MU * P0)
    assert np.allclose(a.work, b.work, rtol=1e-9, atol=1e-12 * a.work.max())


def _marched_force(pressure, xi, ops):
    q, _ = sd._marched(MU * pressure, xi, ops)
    return q.sum() * ops.dx


def test_one_patch_agrees_with_the_transient_step_marched_to_its_steady_state():
    x, dx, gap = _window(24, shift=0.21)
    ops = sd.window_operators(x.size, dx, E)
    res = sd.steady_contacts(gap[None], [P], 1e-3, MU, E, dx)
    marched = _marched_force(res.pressure[0], 1e-3, ops)
    # the same discrete equations; the patch's stick/slip boundary interpolated within one panel
    assert res.force_per_width[0] == pytest.approx(marched, rel=1.0 / 24)
    assert res.force_per_width[0] == pytest.approx(marched, rel=0.01)


def test_a_patch_in_pieces_agrees_with_the_transient_step_marched_to_its_steady_state():
    x, dx, gap = _window(24, shift=0.21)
    # a hollow of 20 um under the wheel's centre splits the patch in two
    gap = gap + 20e-6 * np.exp(-((x - 0.3 * A) / (0.25 * A)) ** 2)
    res = sd.steady_contacts(gap[None], [P], 8e-4, MU, E, dx)
    loaded = res.pressure[0] > 0
    assert np.count_nonzero(np.diff(loaded.astype(int)) == 1) == 2  # two pieces
    ops = sd.window_operators(x.size, dx, E)
    q_marched, _ = sd._marched(MU * res.pressure[0], 8e-4, ops)
    # the march stops at a change of 1e-12 of the bound per step: agreement to 1e-4 of it
    assert np.allclose(res.traction[0], q_marched, atol=1e-4 * MU * P0)
    assert res.traction[0].sum() == pytest.approx(q_marched.sum(), rel=1e-5)


def test_the_window_widens_for_a_profile_that_carries_the_patch_away():
    force = np.full((1, N), 1e5)
    r = np.zeros(N)
    # a ridge 12 mm ahead of a grid point, high enough to take the whole load there
    d = (X - 0.3017 + L / 2) % L - L / 2
    r += 80e-6 * np.exp(-(d / 0.002) ** 2)
    w = passage_wear(PARAMS, force, r, [1e-3], [0.0], [0.0], model="steady2d")
    assert np.all(np.isfinite(w)) and np.all(w >= 0)
    # the whole passage's work is the creepage times the tangential force of every wheel position
    assert w.sum() > 0.5 * N * KR * 1e-3 * MU * P * (1 - (1 - 1e-3 / (2 * MU * P0 / E)) ** 2)


def test_no_finite_profile_makes_it_fail_where_carter_does():
    rng = np.random.default_rng(11)
    # 3 um of roughness at the grid scale and a pit 0.12 mm deep and 12 mm wide: 1/R_eff < 0 over
    # the pit for Carter's patch; the wheel bridges it on two pieces of patch
    d = (X - 0.2113 + L / 2) % L - L / 2
    r = 3e-6 * rng.standard_normal(N) - 120e-6 * np.exp(-(d / 0.006) ** 2)
    force = np.full((1, N), 1e5)
    with pytest.raises(ValueError, match="1/R_eff"):
        passage_wear(PARAMS, force, r, [1e-3], [0.0], [0.0], model="carter")
    w = passage_wear(PARAMS, force, r, [1e-3], [0.0], [0.0], model="steady2d")
    assert np.all(np.isfinite(w)) and np.all(w >= 0)
    smooth = passage_wear(PARAMS, force, np.zeros(N), [1e-3], [0.0], [0.0], model="steady2d")
    assert 0.5 < w.mean() / smooth.mean() < 2.0


def _track_force(r):
    from railrough.components.track.interaction import WheelTrackInteraction

    return WheelTrackInteraction(PARAMS).solve(r).force


#: the ISO 3095 limit [dB re 1 um] at 2, 4, 10, 20 cm (shared/reference/iso3095_limit.csv)
ISO = {0.02: -6.2, 0.04: -3.2, 0.10: 4.9, 0.20: 11.0}


@pytest.mark.parametrize("wavelength, tolerance", [(None, 0.002), (0.20, 0.005), (0.10, 0.008), (0.04, 0.016),
                                                   (0.02, 0.025)])
def test_the_wear_equals_carters_on_smooth_and_long_wavelength_profiles(wavelength, tolerance):
    """Measured (this test's cases): the mean within 0.03 %; pointwise within 0.07 % of the mean on the
    smooth rail, 0.35 % at 20 cm, 0.61 % at 10 cm, 1.2 % at 4 cm and 2.0 % at 2 cm, where the Hertz
    patch of Carter's model (the curvature averaged over the patch) departs from the contact on the
    profile (docs/contact.md)."""
    if wavelength is None:
        r = np.zeros(N)
    else:
        amplitude = np.sqrt(2) * 1e-6 * 10 ** (ISO[wavelength] / 20)  # the band's rms at the limit
        r = amplitude * np.cos(2 * np.pi * round(L / wavelength) * X / L + 0.7)
    force = _track_force(r)
    wc = passage_wear(PARAMS, force, r, [1e-3], [0.0], [0.0], model="carter")
    ws = passage_wear(PARAMS, force, r, [1e-3], [0.0], [0.0], model="steady2d")
    assert ws.mean() == pytest.approx(wc.mean(), rel=0.001)
    assert np.abs(ws - wc).max() < tolerance * wc.mean()


def test_the_wear_does_not_depend_on_the_rail_grid():
    """The same profile and force on 600 and 1200 points: the wear per passage agrees at the
    600 points to 0.2 % of its mean, and its response to the 3.2 cm and 1 cm harmonics to 1 %."""
    def case(n):
        x = np.arange(n) * L / n
        r = 0.8e-6 * np.cos(2 * np.pi * 19 * x / L + 0.4) + 0.3e-6 * np.cos(2 * np.pi * 61 * x / L + 1.1)
        force = (1e5 * (1 + 0.03 * np.cos(2 * np.pi * x / L - 0.3)))[None, :]
        return passage_wear(PARAMS.replace(**{"numerics.grid_points": n}), force, r, [1e-3], [0.0], [0.0],
                            model="steady2d")
    coarse, fine = case(600), case(1200)
    assert np.abs(coarse - fine[::2]).max() < 2e-3 * coarse.mean()
    c600, c1200 = np.fft.rfft(coarse) / 600, np.fft.rfft(fine) / 1200
    for n in (19, 61):
        assert abs(c600[n] / c1200[n] - 1) < 0.01


def test_the_fourier_refinement_passes_through_the_points_and_keeps_the_harmonics():
    rng = np.random.default_rng(5)
    v = rng.standard_normal(64)
    fine = fourier_refine(v, 3)
    assert np.allclose(fine[::3], v, atol=1e-12)
    t = np.arange(64) / 64
    s = np.sin(2 * np.pi * 5 * t + 0.3)
    assert np.allclose(fourier_refine(s, 4), np.sin(2 * np.pi * 5 * np.arange(256) / 256 + 0.3), atol=1e-12)


def test_steady2d_is_a_model_of_the_parameter_table_and_of_wear():
    from railrough.components.config import parameter_table as table

    assert "steady2d" in table.by_key("contact.model").choices
    assert wear_module.MODELS[0] == "steady2d"


def test_one_steady_contact_on_the_smooth_rail_is_carters():
    from railrough.components.contact.wear import steady_contact

    for xi in (4e-4, -1.7e-3):
        s2 = steady_contact(PARAMS, 0.83e5, creepage_long=xi, model="steady2d")
        c = steady_contact(PARAMS, 0.83e5, creepage_long=xi, model="carter")
        for key in ("a_m", "p0_Pa", "Fx_N", "adhesion_fraction"):
            assert s2[key] == pytest.approx(c[key], rel=1e-10)
        assert s2["wear_per_passage_m"] == pytest.approx(c["wear_per_passage_m"], rel=2e-3)


def test_an_overflow_keeps_the_solution_of_the_rows_inside_the_window():
    """The rows whose contact stays inside the window are solved once; ``solved`` holds them, in order."""
    from railrough.components.contact.steady2d import WindowOverflow, steady_contacts

    n, dx, R, e_star = 81, 1e-4, 0.46, 1.15e11
    x = (np.arange(n) - 0.5 * (n - 1)) * dx
    hertz = x ** 2 / (2 * R)
    edge = hertz - 3e-5 * np.exp(-((x - x[-1]) / (2 * dx)) ** 2)  # a crest at the window's end carries the wheel
    gaps = np.stack([hertz, edge, hertz * 1.3, hertz * 0.8])
    loads = np.array([4.0e5, 4.0e5, 3.0e5, 5.0e5])
    with pytest.raises(WindowOverflow) as err:
        steady_contacts(gaps, loads, 1e-3, 0.3, e_star, dx)
    assert err.value.rows.tolist() == [1]
    alone = steady_contacts(gaps[[0, 2, 3]], loads[[0, 2, 3]], 1e-3, 0.3, e_star, dx)
    np.testing.assert_allclose(err.value.solved.work, alone.work, rtol=1e-10, atol=0.0)
    np.testing.assert_allclose(err.value.solved.pressure, alone.pressure, rtol=1e-10, atol=0.0)
