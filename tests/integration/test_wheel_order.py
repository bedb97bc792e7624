"""Each wheel's own values reach its own force, wear and response, through the FMUs and in-process.

Three wheels at offsets that are no multiples of half a bay, each with its own static load and
creepage (a timetable's per-wheel columns), on a rough rail.  The first block of a run is computed
here without the co-simulation, from the components (the track's forces for the wheels' loads, the
wear of each wheel's force and creepage, the store's implicit update with the wheels' own
responses), and the run must match it: a wheel index swapped, reversed or repeated anywhere on the
way (the vehicle's columns, an FMU's array inputs, the contact's per-wheel loop) fails.
"""

import numpy as np
import pytest
import xarray as xr

from railrough.orchestrator.app.runner import run

OFFSETS = [0.0, 1.37, 3.11]  # 4.57 and 10.37 half-bays behind the first
LOADS = [82_000.0, 101_000.0, 127_000.0]
CREEPAGES = [0.0008, 0.0013, 0.0021]
LATERAL = [0.0011, -0.0004, 0.0007]  # FASTSIM's
SPIN = [0.35, 0.9, -0.2]  # 1/m
POINTS = 64


def _columns(fastsim: bool) -> dict[str, list[float]]:
    columns = {"static_load_N": LOADS, "creepage_long": CREEPAGES}
    return {**columns, "creepage_lat": LATERAL, "spin": SPIN} if fastsim else columns


def _scenario(folder, fastsim: bool = False):
    table = folder / "wheels.csv"
    columns = _columns(fastsim)
    table.write_text("passages," + ",".join(f"{name}[{w}]" for name in columns for w in (1, 2, 3)) + "\n"
                     + "0," + ",".join(repr(v) for values in columns.values() for v in values) + "\n")
    scenario = folder / "wheels.toml"
    model = '[contact]\nmodel = "fastsim"\n' if fastsim else ""
    scenario.write_text(f"""{model}
[numerics]
grid_points = {POINTS}
min_wavelength_m = {0.6 / 31!r}

[operation]
wheel_offsets_m = {OFFSETS!r}

[run]
passages = 8000.0
block = 4000.0

[run.initial]
kind = "random"
seed = 5
level_offset_dB = -20.0

[run.traffic]
timetable = "{table.name}"
""")
    return scenario


def _first_block(params, r0, h, fastsim=False):
    """Block 1 from the components: forces of the initial profile, each wheel's wear, the implicit update."""
    from railrough.components.contact.wear import passage_wear, wear_relaxation
    from railrough.components.roughness import integrate_block
    from railrough.components.track.interaction import WheelTrackInteraction

    loads, xi = np.array(LOADS), np.array(CREEPAGES)
    eta, phi = (np.array(LATERAL), np.array(SPIN)) if fastsim else (np.zeros(3), np.zeros(3))
    force = np.maximum(WheelTrackInteraction(params).solve(r0, static_load=loads).force, 0.0)
    wear = passage_wear(params, force, r0, xi, eta, phi, static_load=loads)
    T = wear_relaxation(params, xi, eta, phi, static_load=loads)
    return wear, integrate_block(r0, wear, h, T)


def _run_matches_the_components(tmp_path, backend, fastsim=False):
    """The run's first block against :func:`_first_block`; its parameters, initial profile and wear."""
    from railrough.orchestrator.app.scenarios import load_scenario

    scenario = _scenario(tmp_path, fastsim)
    result = run(scenario, tmp_path / "out", backend=backend, quiet=True, plots=False)
    assert result.finished
    with xr.open_dataset(tmp_path / "out" / "results.nc") as ds:
        for name, values in _columns(fastsim).items():
            np.testing.assert_array_equal(ds[name].values[1], values, err_msg=name)
        r0, r1 = ds["roughness"].values[0], ds["roughness"].values[1]
        recorded_wear, h = ds["wear"].values[1], float(ds["block_size"].values[1])
    params = load_scenario(scenario).parameters()
    wear, expected = _first_block(params, r0, h, fastsim)
    np.testing.assert_allclose(recorded_wear, wear, rtol=0, atol=1e-9 * np.max(np.abs(wear)))
    np.testing.assert_allclose(r1, expected, rtol=0, atol=1e-9 * np.max(np.abs(r1 - r0)))
    return params, r0, wear


def _wear_of(params, r0, loads, xi, eta=(0.0, 0.0, 0.0), phi=(0.0, 0.0, 0.0)):
    """One passage's wear of the three wheels with these per-wheel values (the swapped cases)."""
    from railrough.components.contact.wear import passage_wear
    from railrough.components.track.interaction import WheelTrackInteraction

    loads = np.asarray(loads, dtype=float)
    force = np.maximum(WheelTrackInteraction(params).solve(r0, static_load=loads).force, 0.0)
    return passage_wear(params, force, r0, np.asarray(xi), np.asarray(eta), np.asarray(phi), static_load=loads)


@pytest.mark.parametrize("backend", ["local", "fmu"])
def test_each_wheel_takes_its_own_load_and_creepage(tmp_path, backend):
    params, r0, wear = _run_matches_the_components(tmp_path, backend)
    # the check can fail: the loads and creepages taken in another order give another block's wear
    for order in ([2, 1, 0], [1, 0, 2]):
        other = _wear_of(params, r0, np.array(LOADS)[order], np.array(CREEPAGES)[order])
        assert np.max(np.abs(other - wear)) > 1e-3 * np.max(np.abs(wear))


@pytest.mark.parametrize("backend", ["local", "fmu"])
def test_each_wheel_takes_its_own_lateral_creepage_and_spin(tmp_path, backend):
    """FASTSIM, the model that takes them: each wheel's lateral creepage and spin where its own wear is made."""
    params, r0, wear = _run_matches_the_components(tmp_path, backend, fastsim=True)
    for eta, phi in ((LATERAL[::-1], SPIN), (LATERAL, SPIN[::-1])):  # the check can fail
        other = _wear_of(params, r0, LOADS, CREEPAGES, eta, phi)
        assert np.max(np.abs(other - wear)) > 1e-3 * np.max(np.abs(wear))
