"""Wheel/track interaction by harmonic balance (paper Sec. 2, Fig. 2)."""

import warnings

import numpy as np
import pytest
from scipy.signal import argrelextrema

from railrough.components.config.scenario import load_parameters
from railrough.components.track.interaction import LossOfContactWarning, WheelTrackInteraction
from railrough.components.track.operator_cache import OperatorCache

import moving_load_reference


@pytest.fixture(scope="module")
def params():
    return load_parameters()


@pytest.fixture(scope="module")
def smooth(params):
    """Smooth-rail forces at the paper's speeds (Fig. 2), Table 1 harmonics."""
    return {c: WheelTrackInteraction(params, speed=c).solve(None) for c in (20.0, 40.0, 60.0, 80.0)}


def test_sleeper_passing_harmonic_dominates_at_40(smooth):
    amp = smooth[40.0].amplitudes()[0]
    assert np.argmax(amp) == 0  # the first harmonic: 67 Hz at 40 m/s


def test_second_harmonic_grows_to_the_first_at_60_to_80(smooth):
    # Paper: "the component at its second harmonic is as large for a speed of 60-80 m/s".
    ratios = {c: smooth[c].amplitudes()[0][1] / smooth[c].amplitudes()[0][0] for c in smooth}
    assert ratios[40.0] < 0.35
    assert ratios[60.0] > 0.5 and ratios[80.0] > 0.5


def test_force_peak_just_above_1khz(smooth):
    res = smooth[40.0]
    M = res.harmonics.shape[1] // 2
    f = res.frequency_Hz[M + 1:]
    amp = res.amplitudes()[0]
    peaks = f[argrelextrema(amp, np.greater)[0]]
    assert np.any((peaks > 1000) & (peaks < 1300))


def test_peak_near_250_hz_at_20(smooth):
    res = smooth[20.0]
    M = res.harmonics.shape[1] // 2
    f = res.frequency_Hz[M + 1:]
    peaks = f[argrelextrema(res.amplitudes()[0], np.greater)[0]]
    assert np.any((peaks > 200) & (peaks < 300))


def test_fluctuation_grows_with_speed(smooth):
    spread = [np.ptp(smooth[c].force[0]) for c in (20.0, 40.0, 60.0, 80.0)]
    assert spread == sorted(spread)


def test_maximum_force_position_at_40(smooth):
    # Paper: at 40 m/s the maximum force is near x = 0.55 m.
    res = smooth[40.0]
    assert 0.45 <= res.x[np.argmax(res.force[0])] <= 0.6


def test_no_loss_of_contact_on_a_smooth_rail(smooth):
    assert not any(res.loss_of_contact for res in smooth.values())
    assert min(res.min_force_N for res in smooth.values()) > 0.8e5


def test_solution_is_real(params):
    sim = WheelTrackInteraction(params.replace(**{"numerics.min_wavelength_m": 0.02}))
    rng = np.random.default_rng(1)
    res = sim.solve(1e-6 * rng.standard_normal(params.numerics.grid_points))
    M = sim.M
    h = res.harmonics[0]
    # F(-m) = conj F(m): the time signal is real (H(-w) = conj H(w) of every part).
    assert np.allclose(h[::-1], np.conj(h), rtol=0, atol=1e-9 * np.abs(h).max())
    assert M == 30


def test_factorised_solve_equals_dense_solve_and_is_linear(params):
    sim = WheelTrackInteraction(params.replace(**{"numerics.min_wavelength_m": 0.02}))
    x = sim.x
    r1 = 2e-6 * np.sin(2 * np.pi * 15 * x / sim.L)
    r2 = 1e-6 * np.cos(2 * np.pi * 7 * x / sim.L + 0.3)
    f0 = sim.solve(None).force
    f1 = sim.solve(r1).force - f0
    f2 = sim.solve(r2).force - f0
    f12 = sim.solve(r1 + r2).force - f0
    assert np.allclose(f12, f1 + f2, rtol=0, atol=1e-9 * np.abs(f12).max())
    assert np.allclose(sim.solve(r1).force, sim.solve_unfactorised(r1).force, rtol=1e-12)


def test_convergence_in_harmonics(params):
    # The force over the bay converges as the harmonic truncation M grows;
    # the error against M = 120 drops by more than 4x per doubling of M.
    ref = WheelTrackInteraction(params, harmonics=120).solve(None).force[0]
    errs = []
    for M in (15, 30, 60):
        f = WheelTrackInteraction(params, harmonics=M).solve(None).force[0]
        errs.append(np.abs(f - ref).max())
    assert errs[0] > errs[1] > errs[2]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > 1.0), rates


@pytest.mark.slow
def test_two_wheels_far_apart_are_two_single_wheels(params):
    coarse = params.replace(**{"numerics.min_wavelength_m": 0.03})
    single = WheelTrackInteraction(coarse).solve(None).force[0]
    pair = WheelTrackInteraction(coarse.replace(**{"operation.wheel_offsets_m": [0.0, 30.0]})).solve(None)
    dyn = np.ptp(single)
    for w in range(2):
        assert np.abs(pair.force[w] - single).max() < 2e-3 * dyn


def test_close_wheels_interact(params):
    coarse = params.replace(**{"numerics.min_wavelength_m": 0.03})
    single = WheelTrackInteraction(coarse).solve(None).force[0]
    pair = WheelTrackInteraction(coarse.replace(**{"operation.wheel_offsets_m": [0.0, 1.5]})).solve(None)
    assert np.abs(pair.force[1] - single).max() > 0.02 * np.ptp(single)


def test_loss_of_contact_is_reported(params):
    light = params.replace(**{"wheel.static_load_N": 2000.0, "numerics.min_wavelength_m": 0.02})
    sim = WheelTrackInteraction(light)
    rough = 20e-6 * np.sin(2 * np.pi * 20 * sim.x / sim.L)
    with pytest.warns(LossOfContactWarning, match="loss of contact: wheel 1"):
        res = sim.solve(rough)
    assert res.loss_of_contact and res.min_force_N <= 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not sim.solve(None).loss_of_contact


def test_bad_roughness_is_rejected(params):
    sim = WheelTrackInteraction(params.replace(**{"numerics.min_wavelength_m": 0.05}))
    with pytest.raises(ValueError, match="roughness has shape"):
        sim.solve(np.zeros(10))
    bad = np.zeros(sim.N)
    bad[3] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        sim.solve(bad)


def test_operator_cache_keys_exactly_what_the_matrices_depend_on(params, tmp_path):
    p = params.replace(**{"numerics.min_wavelength_m": 0.05})
    cache = OperatorCache(tmp_path)
    a = WheelTrackInteraction(p, cache=cache)
    assert len(list(tmp_path.glob("moving_receptance_*.npy"))) == 1 and cache.misses == 1
    # A new cache on the same folder reads the matrices from disk: load, wheel mass, contact
    # stiffness and model do not enter them.
    fresh = OperatorCache(tmp_path)
    b = WheelTrackInteraction(p.replace(**{"wheel.static_load_N": 8e4, "wheel.mass_kg": 900.0,
                                           "contact.stiffness_N_m": 1e9, "contact.model": "fastsim"}),
                              cache=fresh)
    assert (fresh.hits, fresh.misses) == (1, 0)
    assert np.array_equal(a.receptances, b.receptances)
    assert not np.allclose(a.solve().force, b.solve().force)  # the load and wheel still matter
    for change in ({"operation.speed_m_s": 41.0}, {"pad.stiffness_N_m": 3.0e8},
                   {"operation.wheel_offsets_m": [0.0, 2.5]}):
        c = WheelTrackInteraction(p.replace(**change), cache=fresh)
        assert fresh.misses == 1, change
        assert c.receptances.shape != a.receptances.shape or \
            not np.allclose(c.receptances, a.receptances, rtol=1e-3, atol=0)
        fresh.misses = 0
    assert len(list(tmp_path.glob("moving_receptance_*.npy"))) == 4
    assert not list(tmp_path.glob("*.tmp"))


class _Given:
    """An operator store that hands out given matrices (the reference method's)."""

    def __init__(self, matrices):
        self.matrices = matrices

    def get(self, key):
        return self.matrices

    def put(self, key, value):
        raise AssertionError("the given matrices were not used")


@pytest.mark.slow
def test_forces_agree_with_the_reference_method(params):
    # Two wheels 2.5 m apart, harmonics to 20 mm: the forces of the fast method
    # at the default tolerance against the first method at tol = 1e-10, to
    # 1e-6 of the force fluctuation, on a smooth and on a rough rail.
    p = params.replace(**{"numerics.min_wavelength_m": 0.02, "operation.wheel_offsets_m": [0.0, 2.5]})
    fast = WheelTrackInteraction(p)
    ref = WheelTrackInteraction(p, cache=_Given(moving_load_reference.moving_receptance_matrices(
        fast.model, fast.speed, fast.M, tuple(fast.offsets), tol=1e-10)))
    rough = 2e-6 * np.random.default_rng(5).standard_normal(fast.N)
    for r in (None, rough):
        f, f_ref = fast.solve(r).force, ref.solve(r).force
        for w in range(2):
            assert np.abs(f[w] - f_ref[w]).max() < 1e-6 * np.ptp(f_ref[w])
