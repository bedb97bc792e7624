"""Growth runs with the wheelsets' torsion (wheelset.model = "torsion"): the WheelsetDynamics FMU in the system,
the result independent of where in the order the wheelset steps, different from the rigid wheelsets', and a
contact model that cannot close the loop refused by name."""

import numpy as np
import pytest
import xarray as xr

from railrough.orchestrator.app.runner import run
from railrough.orchestrator.app.scenarios import ScenarioError

TORSION = ('\n[wheelset]\nmodel = "torsion"\n[contact]\ncreepage_long = 0.0027\n'
           '[operation]\nwheel_offsets_m = [0.0, 1.3]\n')


def _run(tmp_path, small_scenario, name, extra="", **run_settings):
    path = tmp_path / f"{name}.toml"
    path.write_text(small_scenario(5, passages=30000, block=10000, **run_settings) + extra)
    out = tmp_path / name
    result = run(path, out, backend="local", quiet=True, plots=False)
    assert result.finished
    with xr.open_dataset(out / "results.nc") as ds:
        return ds["roughness"].values.copy(), ds["loop_evaluations"].values.copy()


@pytest.mark.slow
def test_a_torsion_run_does_not_depend_on_where_the_wheelset_steps(tmp_path, small_scenario):
    derived, evaluations = _run(tmp_path, small_scenario, "derived", TORSION)
    # the wheelset first, or after the contact that reads its gains (the others in the derived order: a
    # Gauss-Seidel order of the store, the track and the contact is a scheme of its own)
    before = _run(tmp_path, small_scenario, "before", TORSION,
                  order=["wheelset", "track", "contact", "store", "vehicle"])[0]
    after = _run(tmp_path, small_scenario, "after", TORSION,
                 order=["track", "contact", "wheelset", "store", "vehicle"])[0]
    np.testing.assert_array_equal(before, derived)
    np.testing.assert_array_equal(after, derived)
    assert np.all(evaluations[1:] > 2)  # both wheels' loops closed in every block
    rigid = _run(tmp_path, small_scenario, "rigid", TORSION.replace('"torsion"', '"rigid"'))[0]
    assert np.max(np.abs(rigid[-1] - derived[-1])) > 1e-3 * np.max(np.abs(rigid[-1]))


def test_a_contact_model_without_the_force_along_the_passage_is_refused(tmp_path, small_scenario):
    path = tmp_path / "fastsim.toml"
    path.write_text(small_scenario(5) + '\n[wheelset]\nmodel = "torsion"\n[contact]\nmodel = "fastsim"\n')
    with pytest.raises(ScenarioError, match="wheelset.model = 'torsion' with contact.model = 'fastsim'"):
        run(path, tmp_path / "o", backend="local", quiet=True, plots=False)
