"""Mixed traffic: in the linear regime a 50/50 mix of two speeds grows the mean of their profiles."""

import numpy as np
import pytest
import xarray as xr

from railrough.orchestrator.app.runner import run

BASE = """
[numerics]
grid_points = 64
min_wavelength_m = {lam!r}
[operation]
speed_m_s = {speed!r}
[run]
passages = 20000
block = {block!r}
"""
MIX = ("[[run.traffic.mix]]\nshare = 0.5\nspeed_m_s = 20.0\n"
       "[[run.traffic.mix]]\nshare = 0.5\nspeed_m_s = 40.0\n")


@pytest.fixture(scope="module")
def grow(tmp_path_factory):
    work = tmp_path_factory.mktemp("mix")
    cache = work / "operators"

    def final(name, block, speed=40.0, mix=False):
        scen = work / f"{name}.toml"
        scen.write_text(BASE.format(lam=0.6 / 31, speed=speed, block=block) + (MIX if mix else ""))
        result = run(scen, work / name, backend="local", quiet=True, plots=False,
                     overrides={"operator_cache": str(cache)})
        assert result.finished
        with xr.open_dataset(work / name / "results.nc") as ds:
            return ds["roughness"].values[-1].copy(), ds["speed_m_s"].values[1:].copy()

    return final


@pytest.mark.slow
def test_a_fifty_fifty_mix_is_the_mean_of_the_two_speeds(grow):
    """20,000 passages from a smooth rail (rms ~0.05 um: wear independent of the roughness to first order)."""
    r20, s20 = grow("slow", 1000.0, speed=20.0)
    r40, _ = grow("fast", 1000.0, speed=40.0)
    mix, speeds = grow("mix_1000", 1000.0, mix=True)
    assert np.all(s20 == 20.0) and sorted(set(speeds)) == [20.0, 40.0]
    assert np.count_nonzero(speeds == 20.0) == np.count_nonzero(speeds == 40.0) == 10
    mean = 0.5 * (r20 + r40)
    assert np.max(np.abs(mix - mean)) <= 0.01 * np.max(np.abs(mean))
    # the two speeds grow different profiles: the test is not met by accident
    assert np.max(np.abs(r20 - r40)) > 0.3 * np.max(np.abs(mean))


@pytest.mark.slow
def test_the_mix_converges_as_the_blocks_shrink(grow):
    profiles = [grow(f"mix_{b:g}", b, mix=True)[0] for b in (2000.0, 1000.0, 500.0, 250.0)]
    steps = [np.max(np.abs(a - b)) for a, b in zip(profiles, profiles[1:])]
    assert steps[0] > steps[1] > steps[2] > 0.0
