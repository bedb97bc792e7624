"""One-passage frictional-work wear (Eq. 1/2 of Sheng et al. 2006) for the three models."""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.carter import carter
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.fastsim import fastsim
from railrough.components.contact.hertz import hertz_ellipse, hertz_line
from railrough.components.contact.wear import passage_wear, steady_contact

PARAMS = load_parameters()
N = PARAMS.numerics.grid_points
L = PARAMS.sleeper.spacing_m
X = np.arange(N) * L / N
KR = PARAMS.contact.wear_constant_kg_N_m / PARAMS.rail.density_kg_m3
XI = 1e-3


def _const(F=1e5):
    return np.full((1, N), F)


def test_carter_wear_identity():
    w = passage_wear(PARAMS, _const(), np.zeros(N), [XI], [0.0], [0.0], model="carter")
    el = elastic_from_params(PARAMS)
    a, p0 = hertz_line(1e5 / PARAMS.contact.width_m, 1 / PARAMS.wheel.radius_m, el.e_star)
    fxw = carter(float(a), float(p0), 0.3, XI, el.e_star).force_per_width
    assert np.allclose(w, KR * XI * abs(fxw), rtol=2e-3)


def test_fastsim_centre_line_wear_identity():
    w = passage_wear(PARAMS, _const(), np.zeros(N), [XI], [0.0], [0.0], model="fastsim")
    el = elastic_from_params(PARAMS)
    ell = hertz_ellipse(1e5, 1 / PARAMS.wheel.radius_m, 1 / PARAMS.contact.transverse_radius_m, el.e_star)
    line = fastsim(float(ell.a), float(ell.b), 1e5, XI, mu=0.3, G=el.shear_modulus_Pa,
                   nu=el.poisson_ratio, nx=400, y_over_b=[0.0])
    fx_per_width = float(line.fx) / (2 * float(ell.b))  # the strip of width 2b/ny, ny = 1
    assert np.allclose(w, KR * XI * abs(fx_per_width), rtol=2e-3)


@pytest.mark.slow
def test_transient_wear_identity_and_agreement_with_carter():
    w = passage_wear(PARAMS, _const(), np.zeros(N), [XI], [0.0], [0.0], model="transient2d")
    wc = passage_wear(PARAMS, _const(), np.zeros(N), [XI], [0.0], [0.0], model="carter")
    assert np.std(w) / np.mean(w) < 0.01
    assert np.mean(w) == pytest.approx(np.mean(wc), rel=0.025)  # Fx error ~1 % at 20 points per a
    steady = steady_contact(PARAMS, 1e5, model="transient2d")
    fxw = abs(steady["Fx_N"]) / PARAMS.contact.width_m
    assert np.mean(w) == pytest.approx(KR * XI * fxw, rel=0.015)


def _bumpy_force(centre):
    d = (X - centre + L / 2) % L - L / 2
    return (1e5 + 3e4 * np.exp(-(d / 0.01) ** 2))[None, :]


@pytest.mark.parametrize("model", ["carter", "fastsim", "transient2d"])
@pytest.mark.slow
def test_periodic_wrap_and_shift_equivariance(model):
    rng = np.random.default_rng(0)
    k = np.arange(1, 25)
    amp = 0.2e-6 / k
    ph = rng.uniform(0, 2 * np.pi, k.size)
    rough = (amp[:, None] * np.sin(2 * np.pi * k[:, None] * X[None, :] / L + ph[:, None])).sum(axis=0)
    F = _bumpy_force(0.0)  # the bump sits on x = 0: its patches cross the bay end
    w0 = passage_wear(PARAMS, F, rough, [XI], [0.0], [0.0], model=model)
    s = 137
    w1 = passage_wear(PARAMS, np.roll(F, s, axis=1), np.roll(rough, s), [XI], [0.0], [0.0], model=model)
    # exact for the quasi-steady models; the transient model starts from rest
    # a few patch lengths ahead, and its decayed start-up leaves ~1e-5
    tol = 1e-9 if model != "transient2d" else 1e-3
    assert np.allclose(np.roll(w0, s), w1, rtol=tol, atol=tol * w0.max())
    # the force peak on x = 0 wears the rail behind the wheel (slip zone at the
    # trailing edge): the wear peak lies within a patch length before x = 0,
    # i.e. at the end of the bay after the wrap
    peak = int(np.argmax(w0))
    assert N - 13 <= peak <= N - 1
    assert w0[-3] > 1.05 * np.median(w0) and w0[-3] > w0[3]


def _carter_response(points, n):
    """Carter's wear per unit roughness at harmonic ``n`` of a 1 nm harmonic under 100 kN, over the mean."""
    q = PARAMS.replace(**{"contact.model": "carter", "numerics.grid_points": points})
    x = np.arange(points) * L / points
    F = np.full((1, points), 1e5)
    r = 1e-9 * np.cos(2 * np.pi * n * x / L + 0.4)
    w0 = passage_wear(q, F, np.zeros(points), [XI], [0.0], [0.0])
    w1 = passage_wear(q, F, r, [XI], [0.0], [0.0])
    return np.fft.rfft(w1 - w0)[n] / np.fft.rfft(r)[n] / w0.mean()


def test_the_wears_response_to_a_short_wavelength_does_not_depend_on_the_grid():
    # 3 cm: the part in phase with the roughness, which decides the growth, is 3 % of the whole; the grid's
    # point value (one box, a feature's place lost by up to h/2) made it change sign from 1200 to 600 points
    fine = _carter_response(2400, 20)
    for points in (600, 1200):
        coarse = _carter_response(points, 20)
        assert abs(coarse - fine) < 0.015 * abs(fine)
        assert coarse.real == pytest.approx(fine.real, rel=0.05)


def test_quasi_steady_total_wear_is_conserved_across_the_wrap():
    # sum of wear * h is the sum over positions of (K/rho)|xi| Fx'(x_k) h: no loss at the bay ends
    el = elastic_from_params(PARAMS)
    F = _bumpy_force(0.0)
    w = passage_wear(PARAMS, F, np.zeros(N), [XI], [0.0], [0.0], model="carter")
    a, p0 = hertz_line(F[0] / PARAMS.contact.width_m, 1 / PARAMS.wheel.radius_m, el.e_star)
    fx = np.array([carter(ai, pi, 0.3, XI, el.e_star).force_per_width for ai, pi in zip(a, p0)])
    assert w.sum() == pytest.approx(KR * XI * np.abs(fx).sum(), rel=2e-3)


def test_wheels_add_and_zero_force_or_creepage_gives_no_wear():
    F1, F2 = _bumpy_force(0.1), _bumpy_force(0.4)
    rough = np.zeros(N)
    both = passage_wear(PARAMS, np.vstack([F1, F2]), rough, [XI, -2 * XI], [0, 0], [0, 0], model="carter")
    one = passage_wear(PARAMS, F1, rough, [XI], [0], [0], model="carter")
    two = passage_wear(PARAMS, F2, rough, [-2 * XI], [0], [0], model="carter")
    assert np.allclose(both, one + two)
    F0 = F1.copy()
    F0[0, 100:200] = 0.0
    w = passage_wear(PARAMS, F0, rough, [XI], [0], [0], model="carter")
    assert np.all(w[120:180] == 0.0) and np.all(w[300:] > 0)
    # fastsim's wear is band-limited (its patch length, test_fastsim_profile.py): off the rail it rings
    w = passage_wear(PARAMS, F0, rough, [XI], [0], [0], model="fastsim")
    assert np.abs(w[120:180]).max() < 0.05 * w[300:].mean() and np.all(w[300:] > 0)
    assert np.all(passage_wear(PARAMS, F1, rough, [0.0], [0], [0], model="carter") == 0.0)
    # K scales the wear linearly
    p2 = PARAMS.replace(**{"contact.wear_constant_kg_N_m": 5e-9})
    assert np.allclose(passage_wear(p2, F1, rough, [XI], [0], [0]), 2 * one)


def test_fastsim_lateral_creepage_and_spin_add_wear():
    F, rough = _const(), np.zeros(N)
    w0 = passage_wear(PARAMS, F, rough, [XI], [0.0], [0.0], model="fastsim")
    w1 = passage_wear(PARAMS, F, rough, [XI], [1e-3], [0.0], model="fastsim")
    w2 = passage_wear(PARAMS, F, rough, [XI], [0.0], [0.5], model="fastsim")
    assert w1.mean() > 1.5 * w0.mean() and w2.mean() > w0.mean()


def test_passage_wear_bad_inputs():
    F, rough = _const(), np.zeros(N)
    bad = F.copy()
    bad[0, 7] = -10.0
    with pytest.raises(ValueError, match=r"force\[0, 7\]"):
        passage_wear(PARAMS, bad, rough, [XI], [0], [0])
    with pytest.raises(ValueError, match="force: expected shape"):
        passage_wear(PARAMS, F[:, :10], rough, [XI], [0], [0])
    with pytest.raises(ValueError, match="roughness"):
        passage_wear(PARAMS, F, rough[:10], [XI], [0], [0])
    with pytest.raises(ValueError, match="creepage_long"):
        passage_wear(PARAMS, F, rough, [2.0], [0], [0])
    with pytest.raises(ValueError, match="creepage_lat"):
        passage_wear(PARAMS, F, rough, [XI], [0, 0], [0])
    with pytest.raises(ValueError, match="model"):
        passage_wear(PARAMS, F, rough, [XI], [0], [0], model="kalker")
    with pytest.raises(ValueError, match="normal_force"):
        steady_contact(PARAMS, -1.0)


@pytest.mark.slow
def test_non_hertzian_curvature_is_rejected_or_handled():
    # a 40 mm wavelength (15 over the bay): r'' up to 2.5 1/m, 2.1 1/m averaged over
    # the ~12 mm patch, > 1/R = 1.74 1/m
    p = PARAMS.replace(**{"numerics.grid_points": 600})
    x = np.arange(600) * 0.6 / 600
    rough = 100e-6 * np.sin(2 * np.pi * x / 0.04)
    F = np.full((1, 600), 1e5)
    with pytest.raises(ValueError, match="roughness: the rail curvature"):
        passage_wear(p, F, rough, [XI], [0], [0], model="carter")
    # FASTSIM on the profile's patch (tests/unit/test_fastsim_profile.py) needs no ellipse
    wf = passage_wear(p, F, rough, [XI], [0], [0], model="fastsim")
    assert np.all(np.isfinite(wf)) and wf.min() > -0.05 * wf.max() and wf.mean() > 0
    w = passage_wear(p, F, rough, [XI], [0], [0], model="transient2d")
    assert np.all(np.isfinite(w)) and np.all(w >= 0) and w.max() > 0
    # the non-Hertzian patch follows the profile: the wear is far from uniform
    assert w.max() > 2 * w.min()
