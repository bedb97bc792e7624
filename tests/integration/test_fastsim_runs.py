"""A growth run with FASTSIM on the profile (contact.model = "fastsim"): the store's bands reaching below the
contact's shortest wavelength (its patch length, the ContactWear FMU's output) are NaN in the results, the
others are numbers (in-process: the same slave classes as the FMUs; test_orchestrator.py counts the
connection in the exported system)."""

import numpy as np
import pytest
import xarray as xr

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.wear import shortest_wavelength
from railrough.components.roughness import band_edges, band_levels
from railrough.orchestrator.app.runner import run


@pytest.mark.slow
def test_a_fastsim_run_reports_no_band_shorter_than_its_patch(tmp_path, small_scenario, backend="local"):
    path = tmp_path / "fastsim.toml"
    # a heavy axle on a large wheel: a patch of 27 mm, longer than the small grid's shortest wavelength (19 mm)
    path.write_text(small_scenario(7, passages=20000, block=10000) + '\n[contact]\nmodel = "fastsim"\n'
                    '[wheel]\nstatic_load_N = 450000.0\nradius_m = 1.4\n')
    result = run(path, tmp_path / backend, backend=backend, quiet=True, plots=False)
    assert result.finished
    params = load_parameters(path)
    shortest = shortest_wavelength(params, [params.wheel.static_load_N])
    with xr.open_dataset(tmp_path / backend / "results.nc") as ds:
        levels, bands = ds["band_level"].values[-1], ds["band"].values
        recorded = ds["shortest_wavelength"].values
        profile = ds["roughness"].values[-1]
    assert np.allclose(recorded[1:], shortest, rtol=1e-12)
    j = np.rint(10 * np.log10(bands)).astype(int)
    every = band_levels(profile, params.period_m, j).level_dB  # the profile's own levels, no cut
    below = band_edges(j)[1] > 1 / shortest
    assert below.sum() >= 2 and np.all(np.isnan(levels[below])) and np.all(np.isfinite(every[below]))
    np.testing.assert_allclose(levels[~below], every[~below], rtol=1e-9)
    assert np.isfinite(levels[~below]).sum() >= 8
