"""FASTSIM on the profile's patch (components/contact/fastsim_profile.py): the simplified theory's normal
contact on the rail under the wheel and FASTSIM on its centre line, against closed forms, FASTSIM on the
Hertz ellipse, and the identities of steady rolling and of full sliding."""

import numpy as np
import pytest

import railrough.components.contact.wear as wear_module
from railrough.components.config.scenario import load_parameters
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.fastsim import fastsim
from railrough.components.contact.fastsim_profile import approach, foundation, profile_fastsim
from railrough.components.contact.wear import passage_wear

from linear_growth import linear_growth

PARAMS = load_parameters()
EL = elastic_from_params(PARAMS)
R = PARAMS.wheel.radius_m
RT = PARAMS.contact.transverse_radius_m
MU = PARAMS.contact.friction_coefficient
V = 20.0
F0 = 1.0e5
DX = 1.0e-4
HALF = 120
XX = np.arange(-HALF, HALF + 1) * DX


def _solve(gap, xi, eta=0.0, phi=0.0, force=F0, dx=DX):
    gap = np.atleast_2d(gap)
    return profile_fastsim(gap, np.full(gap.shape[0], force), xi, eta, phi, wheel_radius=R, transverse_radius=RT,
                           e_star=EL.e_star, G=EL.shear_modulus_Pa, nu=EL.poisson_ratio, mu=MU, dx=dx, speed=V)


def _rough_gap(seed=3):
    rng = np.random.default_rng(seed)
    k = np.arange(1, 30)
    prof = sum(15e-6 / kk * np.cos(2 * np.pi * kk * XX / 0.011 + rng.uniform(0, 2 * np.pi)) for kk in k)
    return XX**2 / (2 * R) - (prof - prof[HALF])


def _power(res, dx=DX):
    return float((res.power_density * dx).sum())


def test_the_normal_force_is_the_pressure_integrated_over_the_patch_on_a_rough_profile():
    gap = _rough_gap()
    found = foundation(np.array([F0]), R, RT, EL.e_star)
    delta = approach(gap[None], np.array([F0]), found, DX)[0]
    # the 3D pressure (delta - z(x) - y^2/(2 R_y))_+ / L_n integrated on a fine grid across the rail
    y = np.linspace(-0.03, 0.03, 24001)
    c = np.clip(delta - gap, 0.0, None)
    p3 = np.clip(c[:, None] - y[None, :] ** 2 / (2 * found.lateral_radius[0]), 0.0, None) / found.compliance[0]
    assert np.trapezoid(p3, y, axis=1).sum() * DX == pytest.approx(F0, rel=1e-5)
    res = _solve(gap, 1e-3)
    assert np.all(res.pressure[0, gap >= delta] == 0.0) and np.all(res.pressure[0, gap < delta] > 0.0)
    pieces = np.count_nonzero(np.diff((res.pressure[0] > 0).astype(int)) == 1)
    assert pieces >= 2  # the rough profile's crests carry the wheel apart


def test_on_the_smooth_rail_the_patch_is_the_hertz_ellipse_with_fastsims_parabolic_pressure():
    res = _solve(XX**2 / (2 * R), 1e-3)
    found = foundation(np.array([F0]), R, RT, EL.e_star)
    a0, b0 = float(found.a0[0]), float(found.b0[0])
    inside = np.abs(XX) < 0.95 * a0
    parabola = 2 * F0 / (np.pi * a0 * b0) * (1 - XX**2 / a0**2)
    assert np.allclose(res.pressure[0, inside], parabola[inside], rtol=2e-3 * a0**2 / (a0**2 - XX[inside] ** 2))
    # the lateral radius reproduces Hertz's axis ratio, not the separation's sqrt(R_t/R)
    assert float(found.lateral_radius[0]) != pytest.approx(RT, rel=0.05)
    assert np.sqrt(found.lateral_radius[0] / R) == pytest.approx(b0 / a0, rel=1e-12)


@pytest.mark.parametrize("eta, phi", [(0.0, 0.0), (2e-4, 0.3), (-1e-4, -0.45)])
def test_on_the_smooth_rail_the_wear_is_fastsims_on_the_ellipse(eta, phi):
    res = _solve(XX**2 / (2 * R), 1e-3, eta, phi)
    found = foundation(np.array([F0]), R, RT, EL.e_star)
    a0, b0 = float(found.a0[0]), float(found.b0[0])
    line = fastsim(a0, b0, F0, 1e-3, eta, phi, mu=MU, G=EL.shear_modulus_Pa, nu=EL.poisson_ratio, speed=V,
                   nx=3200, y_over_b=[0.0])
    per_width = float(line.frictional_power) / (2 * b0)  # the one strip of width 2b
    # first order in the element (a0 / dx = 60 here): up to 0.5 % with spin (measured), 0.02 % without
    assert _power(res) == pytest.approx(per_width, rel=7e-3 if phi else 5e-4)


def test_the_wear_converges_to_fastsims_on_the_ellipse_at_first_order_in_the_element():
    found = foundation(np.array([F0]), R, RT, EL.e_star)
    line = fastsim(float(found.a0[0]), float(found.b0[0]), F0, 1e-3, -1e-4, -0.45, mu=MU, G=EL.shear_modulus_Pa,
                   nu=EL.poisson_ratio, speed=V, nx=12800, y_over_b=[0.0])
    limit = float(line.frictional_power) / (2 * float(found.b0[0]))
    errors = []
    for dx in (1e-4, 5e-5, 2.5e-5):
        x = np.arange(-int(0.012 / dx), int(0.012 / dx) + 1) * dx
        errors.append(_power(_solve(x**2 / (2 * R), 1e-3, -1e-4, -0.45, dx=dx), dx) - limit)
    assert 1.6 < errors[0] / errors[1] < 2.5 and 1.6 < errors[1] / errors[2] < 2.5


def _work_centroid(elements_per_half_length, xi):
    a0 = float(foundation(np.array([F0]), R, RT, EL.e_star).a0[0])
    dx = a0 / elements_per_half_length
    x = np.arange(-int(1.5 * a0 / dx), int(1.5 * a0 / dx) + 1) * dx
    res = _solve(x**2 / (2 * R) + 3e-7 * np.sin(2 * np.pi * x / 0.017 + 0.4), xi, dx=dx)
    w = res.power_density[0]
    return float((w * (x + res.work_offset[0])).sum() / w.sum()), dx


def test_the_work_is_placed_where_the_patch_slides_at_second_order_in_the_element():
    # in partial slip the work starts where the trial traction meets the bound, inside an element; each
    # interval's work sits in the middle of its sliding part, between the centres it is marched over
    for xi in (1e-3, 2.7e-3):
        reference, _ = _work_centroid(1280, xi)
        (c20, dx20), (c40, dx40) = _work_centroid(20, xi), _work_centroid(40, xi)
        assert abs(c20 - reference) < 0.05 * dx20
        assert abs(c20 - reference) / abs(c40 - reference) > 2.5


def test_the_wears_response_to_a_short_wavelength_is_the_same_on_every_grid():
    # partial slip, a 0.1 nm harmonic at 2 cm under a constant force: the wear's harmonic per unit roughness.
    # The grid's point value would put a point's wear on one grid point (its place lost by up to h/2): 600
    # points were then 60 % off 2400 in this response, 900 points 20 %
    p = PARAMS.replace(**{"contact.model": "fastsim", "operation.speed_m_s": V})

    def response(points):
        q = p.replace(**{"numerics.grid_points": points})
        x = np.arange(points) * q.period_m / points
        F = np.full((1, points), F0)
        r = 1e-10 * np.cos(2 * np.pi * 30 * x / q.period_m + 0.8)
        w0 = passage_wear(q, F, np.zeros(points), [1e-3], [0.0], [0.0])
        w1 = passage_wear(q, F, r, [1e-3], [0.0], [0.0])
        return np.fft.rfft(w1 - w0)[30] / np.fft.rfft(r)[30]

    fine = response(2400)
    for points in (600, 900, 1200):
        assert abs(response(points) - fine) < 0.07 * abs(fine)


def _linear_growth(points, harmonics):
    p = PARAMS.replace(**{"operation.speed_m_s": V, "contact.model": "fastsim", "numerics.grid_points": points})
    return float(linear_growth(p, harmonics)[0].real)


def test_the_fastest_growing_harmonics_grow_alike_on_600_and_2400_points():
    # 1.4-2.3 cm at 20 m/s: the track's force couples each harmonic to its neighbours one and two bay
    # harmonics away, and these grow by about 10 dB per 10^6 passages.  The rail cell's mean (a hat) folded
    # the moving start of sliding onto them: 600 points grew 12 % slower than 2400
    harmonics = np.arange(26, 44)
    fine = _linear_growth(2400, harmonics)
    assert 8.0 < fine * 1e6 * 20 / np.log(10) < 12.0
    assert _linear_growth(600, harmonics) == pytest.approx(fine, rel=0.01)  # 0.01 % (its transfer kept: 1.8 %)


def test_a_sloping_rail_moves_the_patch_by_R_times_the_slope_and_leaves_its_work_alone():
    slope = 3e-4
    flat = _solve(XX**2 / (2 * R), 1e-3, 2e-4, 0.4)
    tilted = _solve(XX**2 / (2 * R) - slope * XX, 1e-3, 2e-4, 0.4)
    centre = (tilted.pressure[0] * XX).sum() / tilted.pressure[0].sum()
    assert centre == pytest.approx(R * slope, rel=1e-3)
    # the spin turns about the patch, not the wheel's position: the same work
    assert _power(tilted) == pytest.approx(_power(flat), rel=2e-3)


def test_steady_rolling_work_tends_to_the_creep_force_times_the_creepage_on_a_rough_profile():
    # steady rolling dissipates -V xi Fx.  The march holds it exactly but for the intervals where sliding
    # starts, whose work is done from the traction where it starts (second order in the element)
    xi = 1.3e-3
    rng = np.random.default_rng(3)
    phases = rng.uniform(0, 2 * np.pi, 29)

    def gap(x):
        prof = sum(15e-6 / k * (np.cos(2 * np.pi * k * x / 0.011 + ph) - np.cos(ph)) for k, ph in enumerate(phases, 1))
        return x**2 / (2 * R) - prof

    mismatch = []
    for dx in (1e-4, 5e-5, 2.5e-5):
        x = np.arange(-int(0.012 / dx), int(0.012 / dx) + 1) * dx
        res = _solve(gap(x), xi, dx=dx)
        assert np.all(res.traction <= 0.0)  # the traction on the wheel opposes a positive creepage
        mismatch.append(_power(res, dx) / (-V * xi * res.traction.sum() * dx) - 1.0)
    assert 0.0 < mismatch[2] < 5e-4
    assert mismatch[0] / mismatch[1] > 3.0 and mismatch[1] / mismatch[2] > 3.0


def test_in_full_sliding_the_work_is_mu_p_times_the_slip_velocity():
    res = _solve(_rough_gap(), -0.02)
    assert _power(res) == pytest.approx(V * 0.02 * MU * res.pressure.sum() * DX, rel=1e-2)
    assert np.all(res.traction >= 0.0)


def test_the_passage_on_a_profile_without_a_hertz_ellipse_is_finite_and_moves_with_the_profile():
    # 100 um at 4 cm: 1/R_eff < 0 at the troughs, where FASTSIM on the ellipse has none
    p = PARAMS.replace(**{"contact.model": "fastsim"})
    N = p.period_points
    x = np.arange(N) * p.period_m / N
    rough = 100e-6 * np.sin(2 * np.pi * 15 * x / p.period_m + 0.3)
    F = np.full((1, N), 1e5) * (1 + 0.2 * np.sin(2 * np.pi * x / p.period_m))[None, :]
    w = passage_wear(p, F, rough, [1e-3], [1e-4], [0.2])
    # (band-limited at the patch length: the ringing of the cut stays a few per cent of the peak)
    assert np.all(np.isfinite(w)) and w.min() > -0.05 * w.max() and w.max() > 3 * abs(w.min())
    s = 173
    w1 = passage_wear(p, np.roll(F, s, axis=1), np.roll(rough, s), [1e-3], [1e-4], [0.2])
    assert np.allclose(np.roll(w, s), w1, rtol=1e-9, atol=1e-9 * w.max())


def test_a_patch_far_from_the_wheel_widens_the_window_to_the_same_wear(monkeypatch):
    # 200 um at 2 cm: in a trough the wheel rests on the crests 1 cm either side, past the first window
    p = PARAMS.replace(**{"contact.model": "fastsim"})
    N = p.period_points
    x = np.arange(N) * p.period_m / N
    rough = 200e-6 * np.cos(2 * np.pi * 30 * x / p.period_m)
    F = np.full((1, N), 8e4)
    w = passage_wear(p, F, rough, [1e-3], [0.0], [0.0])
    monkeypatch.setattr(wear_module, "FASTSIM_WINDOW_HALF_LENGTHS", 6.0)
    wide = passage_wear(p, F, rough, [1e-3], [0.0], [0.0])
    assert np.allclose(w, wide, rtol=1e-9, atol=1e-12 * wide.max())
    assert w.sum() > 0


def test_fastsim_sees_no_wavelength_shorter_than_its_patch_and_the_store_reports_none():
    p = PARAMS.replace(**{"contact.model": "fastsim"})
    N, L = p.period_points, p.period_m
    shortest = wear_module.shortest_wavelength(p, [p.wheel.static_load_N, 0.7 * p.wheel.static_load_N])
    found = foundation(np.array([p.wheel.static_load_N]), R, RT, EL.e_star)
    assert shortest == pytest.approx(2 * float(found.a0[0]), rel=1e-12)  # the largest load's patch length
    assert wear_module.shortest_wavelength(p, [1e5], model="steady2d") == 0.0
    x = np.arange(N) * L / N
    F = np.full((1, N), p.wheel.static_load_N)
    n_cut = int(np.ceil(L / shortest))  # the first harmonic shorter than the patch
    base = 2e-6 * np.cos(2 * np.pi * 23 * x / L + 0.4)
    short = 0.5e-6 * np.cos(2 * np.pi * (n_cut + 5) * x / L + 1.1)
    w = passage_wear(p, F, base, [1e-3], [0.0], [0.0])
    assert np.allclose(passage_wear(p, F, base + short, [1e-3], [0.0], [0.0]), w, rtol=1e-12, atol=1e-12 * w.max())
    kept = 0.5e-6 * np.cos(2 * np.pi * (n_cut - 3) * x / L + 1.1)
    assert np.abs(passage_wear(p, F, base + kept, [1e-3], [0.0], [0.0]) - w).max() > 1e-3 * w.max()


def test_band_levels_reaching_below_the_shortest_wavelength_are_nan():
    from railrough.components.roughness import band_edges, band_levels

    N, L = 600, 0.6
    x = np.arange(N) * L / N
    r = sum(1e-6 * np.cos(2 * np.pi * n * x / L + n) for n in range(1, 300))
    every = band_levels(r, L)
    cut = band_levels(r, L, shortest_m=0.0121)
    upper = band_edges(every.j)[1]
    assert np.all(np.isnan(cut.level_dB[upper > 1 / 0.0121]))
    kept = upper <= 1 / 0.0121
    assert kept.sum() >= 10 and np.array_equal(cut.level_dB[kept], every.level_dB[kept], equal_nan=True)
    assert np.all(np.isfinite(every.level_dB[upper > 1 / 0.0121]))  # bands holding harmonics there


def test_fastsims_wear_holds_no_wavelength_shorter_than_its_patch():
    p = PARAMS.replace(**{"contact.model": "fastsim"})
    N, L = p.period_points, p.period_m
    x = np.arange(N) * L / N
    F = (1e5 * (1 + 0.3 * np.exp(-(((x - 0.2) / 0.004) ** 2))))[None, :]  # a sharp force peak
    rough = 1e-6 * np.cos(2 * np.pi * 7 * x / L)
    w = passage_wear(p, F, rough, [1e-3], [0.0], [0.0])
    spec = np.abs(np.fft.rfft(w))
    n_cut = int(np.ceil(L / wear_module.shortest_wavelength(p, [p.wheel.static_load_N])))
    assert spec[n_cut:].max() < 1e-12 * spec[1:].max() and spec[n_cut - 1] > 1e-4 * spec[1:].max()
