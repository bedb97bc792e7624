"""A vehicle FMU of another tool that sends a creepage profile along the passage: the C vehicle of
examples/vehicle_fmu built with --grid-points sends creepage_long_variation[w,i], the system connects it,
and each block's wear is the one the components give for the creepage plus the profile at each grid point."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from railrough.orchestrator.app.runner import run

SMALL = 64  # the small grid of tests/conftest.py
EXAMPLE = Path(__file__).parents[2] / "examples" / "vehicle_fmu"
AMPLITUDE, HARMONIC = 6.0e-4, 3.0


@pytest.fixture(scope="module")
def profile_vehicle(tmp_path_factory):
    out = tmp_path_factory.mktemp("cvehicle_profile")
    proc = subprocess.run([sys.executable, str(EXAMPLE / "build.py"), "--wheels", "2", "--grid-points", str(SMALL),
                           "--out", str(out)], capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        pytest.skip("the C vehicle cannot be built here: " + proc.stderr[-300:])
    assert proc.stderr == "", proc.stderr  # no compiler warning
    return out / "CVehicle.fmu"


def test_the_profile_vehicle_validates_and_declares_its_profile(profile_vehicle):
    assert validate_fmu(str(profile_vehicle)) == []
    md = read_model_description(str(profile_vehicle))
    names = {v.name: v for v in md.modelVariables}
    assert {f"creepage_long_variation[{w},{i}]" for w in (1, 2) for i in range(1, SMALL + 1)} <= set(names)
    assert names["creepage_long_variation[2,5]"].valueReference == 1000000 + SMALL + 5
    assert float(names["schedule.profile_harmonic"].start) == 3.0


def _scenario(small_scenario, fmu, tmp_path):
    text = small_scenario(seed=8, passages=20000, block=10000)
    text += '\n[operation]\nwheel_offsets_m = [0.0, 1.3]\n'
    text += f"\n[run.components.vehicle]\nfmu = {str(fmu)!r}\n[run.components.vehicle.parameters]\n"
    text += (f'"schedule.profile_amplitude" = {AMPLITUDE!r}\n"schedule.traction_creepage" = 0.0015\n'
             '"schedule.braking_creepage" = 0.0015\n"schedule.static_load_N" = 90000.0\n')
    path = tmp_path / "profile.toml"
    path.write_text(text)
    return path


def test_each_block_wears_with_the_vehicle_s_creepage_profile(profile_vehicle, small_scenario, tmp_path):
    from railrough.components.config.scenario import load_scenario
    from railrough.components.contact.wear import passage_wear
    from railrough.components.track.interaction import WheelTrackInteraction

    out = tmp_path / "o"
    result = run(_scenario(small_scenario, profile_vehicle, tmp_path), out, backend="local", quiet=True, plots=False)
    assert result.finished
    with xr.open_dataset(out / "results.nc") as ds:
        r = {k: ds[k].values.copy() for k in ("roughness", "wear", "creepage_long")}
    params = load_scenario(None, {"numerics.grid_points": SMALL, "numerics.min_wavelength_m": 0.6 / 31,
                                  "operation.wheel_offsets_m": [0.0, 1.3]}).parameters()
    i = np.arange(SMALL)
    # the README's rule, written here: wheel w's profile is a quarter period behind wheel w - 1's
    profile = AMPLITUDE * np.cos(2 * math.pi * HARMONIC * i / SMALL + np.array([[0.0], [math.pi / 2]]))
    sim = WheelTrackInteraction(params)
    loads = [9e4, 9e4]
    for k in (1, 2):
        force = sim.solve(r["roughness"][k - 1], static_load=loads).force
        creep = r["creepage_long"][k][:, None] + profile
        wear = passage_wear(params, np.maximum(force, 0.0), r["roughness"][k - 1], creep, [0.0, 0.0], [0.0, 0.0],
                            static_load=loads)
        np.testing.assert_allclose(r["wear"][k], wear, rtol=1e-10, atol=0)
        constant = passage_wear(params, np.maximum(force, 0.0), r["roughness"][k - 1], r["creepage_long"][k],
                                [0.0, 0.0], [0.0, 0.0], static_load=loads)
        assert np.max(np.abs(constant - wear)) > 0.05 * np.max(constant)  # the profile matters
