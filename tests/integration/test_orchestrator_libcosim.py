"""libcosim (libcosimpy) runs the exported SSP and reproduces the Jacobi master (1e-9 relative)."""

import numpy as np
import pytest
import xarray as xr

from railrough.orchestrator.app.runner import export_ssp, run

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"

pytest.importorskip("libcosimpy.CosimExecution")



@pytest.fixture(scope="module")
def scenario_text(small_scenario):
    """The scenario of these tests (the small grid)."""
    return small_scenario(seed=5, algorithm="jacobi")


def test_libcosim_runs_the_exported_ssp_like_the_jacobi_master(tmp_path, scenario_text, libcosim_roughness):
    scenario = tmp_path / "s.toml"
    scenario.write_text(scenario_text)
    ssp = export_ssp(scenario, tmp_path / "system.ssp")
    result = run(ssp, tmp_path / "jacobi", backend="fmu", quiet=True, plots=False)
    assert result.finished
    with xr.open_dataset(tmp_path / "jacobi" / "results.nc") as ds:
        mine = ds["roughness"].values.copy()
    theirs = libcosim_roughness(ssp, 10_000, 3)
    for k in range(1, 4):
        scale = np.max(np.abs(mine[k]))
        assert scale > 0
        assert np.max(np.abs(theirs[k - 1] - mine[k])) <= 1e-9 * scale, k
