"""railrough study torsion on a small grid: its files, its runs with and without the driven wheelset, the
creepage fluctuation of the driven one only, and the wheelset's modes."""

import numpy as np
import pytest
import scipy.linalg

from railrough.components.config.scenario import load_parameters
from railrough.components.vehicle.wheelset import Wheelset
from railrough.orchestrator.app.studies import torsion


@pytest.mark.slow
def test_the_torsion_study_compares_the_driven_wheelset_with_the_rigid(tmp_path):
    params = load_parameters(None, {"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.6 / 31})
    settings = {"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.6 / 31}
    r = torsion.compare(tmp_path, params, settings, passages=60000, block=5000, speeds=(40.0, 60.0),
                        creepages=(0.003,), workers=1)
    files = torsion.write(tmp_path, r)
    assert [f.name for f in files] == ["torsion_bands.csv", "torsion_summary.csv", "torsion.png"]
    assert set(r["runs"]) == {(0.003, v, m) for v in (40.0, 60.0) for m in ("rigid", "torsion")}
    summary = np.loadtxt(tmp_path / "torsion_summary.csv", delimiter=",", skiprows=1)
    assert summary.shape == (4, 7)
    np.testing.assert_allclose(summary[:, 4], summary[:, 1] / (summary[:, 3] / 100))  # V / lambda
    rigid, driven = summary[summary[:, 2] == 0], summary[summary[:, 2] == 1]
    assert np.all(rigid[:, 6] == 0) and np.all(driven[:, 6] > 0)  # only a wheelset that turns fluctuates
    # the profiles differ: the driven wheelset wears the rail otherwise
    assert not np.allclose(r["runs"][(0.003, 40.0, "rigid")]["profile"], r["runs"][(0.003, 40.0, "torsion")]["profile"])
    # its modes: the generalised symmetric eigenproblem K v = w^2 M v of the same wheelset, solved another way
    M, _, K = Wheelset.of(params.replace(**torsion.DRIVE)).matrices()
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    np.testing.assert_allclose(r["modes_Hz"], np.sqrt(w2[w2 > 1.0]) / (2 * np.pi), rtol=1e-9)
    assert len(r["modes_Hz"]) == 2
