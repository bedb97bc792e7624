"""TrackDynamics and ContactWear FMUs driven through fmpy against the components they wrap."""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.orchestrator.app.slaves import FmuSlave, SlaveError

N = 64
W = 1


def names(base, n):
    return [f"{base}[{i}]" for i in range(1, n + 1)]


def force_names(w, n):
    return [f"force[{a},{i}]" for a in range(1, w + 1) for i in range(1, n + 1)]


def small_params(**extra):
    # 64 points need harmonics up to 31: min wavelength L/31.
    return {"numerics.grid_points": N, "numerics.min_wavelength_m": 0.6 / 31, **extra}


def start(fmu_dir, name, params):
    s = FmuSlave(name.lower(), fmu_dir / f"{name}.fmu")
    s.setup(0.0)
    s.set_parameters(params)
    s.exit_initialization()
    return s


def profile():
    x = np.arange(N) / N
    return 1e-7 * np.sin(2 * np.pi * 3 * x) + 3e-8 * np.cos(2 * np.pi * 11 * x)


def test_contact_wear_fmu_equals_component(fmu_dir):
    from railrough.components.contact.wear import passage_wear

    params = load_parameters(overrides=small_params())
    s = start(fmu_dir, "ContactWear", small_params())
    try:
        x = np.arange(N) / N
        force = (1e5 + 2e4 * np.cos(2 * np.pi * x)).reshape(W, N)
        r = profile()
        cl, ct, sp = np.array([0.0015]), np.array([0.0]), np.array([0.0])
        s.set(force_names(W, N), force)
        s.set(names("roughness", N), r)
        s.set(["creepage_long[1]", "creepage_lat[1]", "spin[1]"], [cl[0], ct[0], sp[0]])
        s.do_step(0.0, 1000.0)
        got = s.get(names("wear", N))
        expected = passage_wear(params, force, r, cl, ct, sp)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=0)
        assert s.get(["wear_mean"])[0] == pytest.approx(expected.mean(), rel=1e-12)
        saved = s.get_state()
        s.set(force_names(W, N), 2 * force)
        s.do_step(1000.0, 1000.0)
        s.set_state(saved)
        s.do_step(1000.0, 1000.0)
        np.testing.assert_array_equal(s.get(names("wear", N)), got)
        s.set(["creepage_long[1]"], [5.0])  # out of range for the component
        with pytest.raises(SlaveError) as info:
            s.do_step(2000.0, 1000.0)
        assert info.value.messages
    finally:
        s.terminate()


def test_contact_wear_rejects_invalid_parameters(fmu_dir):
    with pytest.raises(SlaveError) as info:  # refused when set, fmi2Error
        start(fmu_dir, "ContactWear", small_params(**{"contact.friction_coefficient": -1.0}))
    assert info.value.call == "fmi2SetReal" and info.value.status == "error"
    assert any("contact.friction_coefficient = -1.0: outside the allowed range (0, 1]" in m
               for m in info.value.messages)


def test_track_dynamics_fmu_equals_component(fmu_dir):
    from railrough.components.track.interaction import WheelTrackInteraction

    params = load_parameters(overrides=small_params())
    sim = WheelTrackInteraction(params)
    s = start(fmu_dir, "TrackDynamics", small_params())
    try:
        r = profile()
        s.set(names("roughness", N), r)
        s.do_step(0.0, 1000.0)
        got = s.get(force_names(W, N)).reshape(W, N)
        expected = sim.solve(r).force
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=0)
        saved = s.get_state()
        s.set(names("roughness", N), 2 * r)
        s.do_step(1000.0, 1000.0)
        s.set_state(saved)
        s.do_step(1000.0, 1000.0)
        np.testing.assert_array_equal(s.get(force_names(W, N)).reshape(W, N), got)
        bad = r.copy()
        bad[4] = np.inf
        s.set(names("roughness", N), bad)
        with pytest.raises(SlaveError) as info:
            s.do_step(2000.0, 1.0)
        assert any("roughness[5] = inf" in m for m in info.value.messages)
    finally:
        s.terminate()
