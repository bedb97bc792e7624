"""Runs on a track whose period is a cell of several bays ([cell]): the whole system, its FMUs and the SSP.

A cell of equal bays is the single bay repeated, so its run must give the single bay's profile twice (the
cell's moving loads come from another quadrature, :mod:`railrough.components.track.cell_moving_load`); a cell of
unequal bays and pads runs through the FMUs as the in-process growth loop of the studies does through the
components (:func:`railrough.orchestrator.app.studies._loop.grow`), a cell given bay by bay (a hanging sleeper)
as the same cell built by hand, and libcosim runs its exported SSP.  The scenario check, the cost said before a
run, the bands a cell fills and the FMUs built for a cell are tested here too.
"""

import numpy as np
import pytest
import xarray as xr

from railrough.components.config.scenario import load_parameters, load_scenario
from railrough.components.track.interaction import WheelTrackInteraction
from railrough.orchestrator.app.runner import export_ssp, run
from railrough.orchestrator.app.scenarios import ScenarioError
from railrough.orchestrator.app.studies._loop import grow

SMALL = 64  # points per bay (tests/conftest.py SMALL_GRID)
#: Three unequal bays and pads, two wheels 1.37 m apart (not a multiple of a bay, nor of half of one).
UNEQUAL = {"bays": 3, "spacing_sd": 0.08, "pad_sd": 0.15, "seed": 3}
OFFSETS = [0.0, 1.37]


def _scenario(path, profile, cell=None, tol=1e-7, offsets=(0.0,), passages=20000, **run_keys):
    """A fast growth scenario on the small grid from the profile ``profile`` (one column of heights; None: a
    random profile 30 dB under the ISO 3095 limit, no file)."""
    if profile is None:
        initial = 'kind = "random"\nseed = 5\nlevel_offset_dB = -30.0'
    else:
        np.savetxt(path.with_suffix(".csv"), profile)
        name = path.with_suffix(".csv").name
        initial = f'kind = "csv"\nfile = "{name}"'
    cell_table = "[cell]\n" + "".join(f"{k} = {v!r}\n" for k, v in cell.items()) if cell else ""
    extra = "".join(f"{k} = {v!r}\n" for k, v in run_keys.items())
    path.write_text(f"""
[numerics]
grid_points = {SMALL}
min_wavelength_m = {0.6 / 31!r}
quadrature_tol = {tol!r}

[operation]
wheel_offsets_m = {list(offsets)!r}

{cell_table}
[run]
passages = {passages!r}
block = 10000.0
{extra}
[run.initial]
{initial}
""")
    return path


def _profile(points, seed=11):
    """A random profile of about 1 um with its mean removed."""
    r = 1e-6 * np.random.default_rng(seed).standard_normal(points)
    return r - r.mean()


def _roughness(out):
    with xr.open_dataset(out / "results.nc") as ds:
        return ds["roughness"].values.copy(), ds["x"].values.copy()


def test_a_cell_of_equal_bays_runs_the_single_bay_twice(tmp_path):
    one = _profile(SMALL)
    differences = {}
    for tol in (1e-7, 1e-9):
        single = _scenario(tmp_path / f"one{tol:g}.toml", one, tol=tol)
        cell = _scenario(tmp_path / f"two{tol:g}.toml", np.tile(one, 2), {"bays": 2}, tol=tol)
        assert run(single, tmp_path / f"o1_{tol:g}", backend="local", quiet=True, plots=False).finished
        assert run(cell, tmp_path / f"o2_{tol:g}", backend="local", quiet=True, plots=False).finished
        r1, x1 = _roughness(tmp_path / f"o1_{tol:g}")
        r2, x2 = _roughness(tmp_path / f"o2_{tol:g}")
        assert r2.shape == (3, 2 * SMALL) and x2[-1] == pytest.approx(1.2 * (1 - 1 / (2 * SMALL)))
        grown = r1[-1] - r1[0]
        assert np.ptp(grown) > 1e-3 * np.ptp(r1[0])  # the blocks changed the profile
        differences[tol] = np.max(np.abs(np.tile(r1[-1], 2) - r2[-1])) / np.ptp(grown)
    # The two quadratures part at their tolerance, and converge together as it tightens.
    assert differences[1e-9] < 1e-6
    assert differences[1e-9] < 0.2 * differences[1e-7]


def _run_and_loop(tmp_path, start, keys, cell=None):
    """The run of a 3-bay scenario with the [cell] ``keys`` from ``start`` (two wheels, in-process FMUs), and the
    growth loop on the same components with ``cell`` (default the scenario's): the two final profiles, the
    run's ``x``, the change of the run and its parameters."""
    scenario = _scenario(tmp_path / "s.toml", start, keys, offsets=OFFSETS)
    assert run(scenario, tmp_path / "o", backend="local", quiet=True, plots=False).finished
    mine, x = _roughness(tmp_path / "o")
    params = load_parameters(scenario)
    theirs = grow(params, WheelTrackInteraction(params, cell=cell), 20000, 2, initial=start)
    change = mine[-1] - start
    assert np.ptp(change) > 1e-3 * np.ptp(start)
    return mine[-1], theirs, x, change, params


@pytest.mark.slow
def test_an_unequal_cell_runs_as_the_in_process_growth_loop(tmp_path):
    start = _profile(3 * SMALL, seed=5)
    mine, theirs, x, change, params = _run_and_loop(tmp_path, start, UNEQUAL)
    cell = params.track_cell()
    assert cell.bays == 3 and len(set(np.round(cell.bays_m, 9))) == 3 and len(set(cell.pad_factors)) == 3
    assert x[1] == pytest.approx(cell.length / (3 * SMALL))
    assert np.max(np.abs(mine - theirs)) <= 1e-9 * np.ptp(change)
    with xr.open_dataset(tmp_path / "o" / "results.nc") as ds:  # the cell the track ran on, as drawn
        np.testing.assert_array_equal(ds["bay_length"].values, cell.bays_m)
        np.testing.assert_array_equal(ds["pad_factor"].values, cell.pad_factors)
        np.testing.assert_allclose(ds["support_x"].values, np.cumsum((0.0,) + cell.bays_m[:-1]), rtol=1e-15)
        for name in ("bay_length", "pad_factor", "support_x", "x"):
            assert ds[name].attrs["units"] and ds[name].attrs["long_name"], name


def test_the_scenario_draws_its_cell_from_its_seed_about_the_sleeper_spacing():
    def cell(**keys):
        overrides = {f"cell.{k}": v for k, v in {**UNEQUAL, **keys}.items()}
        return load_parameters(overrides={"sleeper.spacing_m": 0.65, **overrides}).track_cell()

    a, b = cell(), cell(seed=4)
    assert a == cell() and a != b and set(a.bays_m) != set(b.bays_m) and set(a.pad_factors) != set(b.pad_factors)
    assert sum(a.bays_m) == pytest.approx(3 * 0.65, rel=1e-12) and a.length == pytest.approx(
        load_parameters(overrides={"sleeper.spacing_m": 0.65, "cell.bays": 3}).period_m, rel=1e-12)
    spread = np.std(np.asarray(cell(bays=200).bays_m) / 0.65 - 1)
    assert 0.06 < spread < 0.10  # cell.spacing_sd = 0.08
    assert load_parameters().track_cell() is None


def test_a_cell_scenario_is_checked_before_any_work(tmp_path):
    start = _profile(SMALL)
    cases = [
        ({"spacing_sd": 0.05}, "cell.spacing_sd = 0.05: a scatter needs a cell of several bays"),
        ({"bays": 0}, "cell.bays = 0: outside the allowed range [1, 200]"),
        ({"bays": 2, "pad_sd": 0.7}, "cell.pad_sd = 0.7: outside the allowed range [0, 0.5]"),
    ]
    for cell, message in cases:
        with pytest.raises(ScenarioError) as err:
            load_scenario(_scenario(tmp_path / "bad.toml", start, cell))
        assert any(message in p for p in err.value.problems), err.value.problems
    # a cell drawn beyond the bays' range: a mean bay of 0.2 m with a 30 % scatter
    doc = {"sleeper": {"spacing_m": 0.2}, "numerics": {"min_wavelength_m": 0.02},
           "cell": {"bays": 10, "spacing_sd": 0.3, "seed": 1}}
    with pytest.raises(ScenarioError) as err:
        load_scenario(doc)
    assert any("the cell drawn by cell.bays = 10" in p and "outside the allowed range [0.2, 2]" in p
               for p in err.value.problems), err.value.problems
    # the profile must cover the cell: 64 heights for two bays of 64 points
    with pytest.raises(ScenarioError) as err:
        load_scenario(_scenario(tmp_path / "short.toml", start, {"bays": 2}))
    assert any("run.initial.file" in p and "128" in p for p in err.value.problems), err.value.problems


@pytest.mark.slow
def test_libcosim_runs_the_ssp_of_a_cell_like_the_fmu_backend(tmp_path, libcosim_roughness):
    # a random initial profile: libcosim does not resolve a file parameter relative to the archive
    scenario = _scenario(tmp_path / "s.toml", None, UNEQUAL, offsets=OFFSETS, passages=30000, algorithm="jacobi")
    ssp = export_ssp(scenario, tmp_path / "system.ssp")
    assert run(ssp, tmp_path / "o", backend="fmu", quiet=True, plots=False).finished
    mine, _ = _roughness(tmp_path / "o")
    theirs = libcosim_roughness(ssp, 10_000, 3, grid_points=3 * SMALL)
    for k in range(1, 4):
        scale = np.ptp(mine[k] - mine[0])
        assert scale > 0
        assert np.max(np.abs(theirs[k - 1] - mine[k])) <= 1e-9 * np.max(np.abs(mine[k])), k


def test_a_costly_cell_is_said_before_the_run_with_a_wavelength_that_is_not():
    import re

    ten = {"cell": {"bays": 30, "spacing_sd": 0.05}}
    said = [w for w in load_scenario(ten).warnings if w.startswith("cell.bays = 30")]
    assert len(said) == 1 and "min" in said[0] and "GiB" in said[0], said
    hint = float(re.search(r"numerics.min_wavelength_m = ([0-9.]+) takes about", said[0]).group(1))
    assert 0.005 < hint <= 0.05
    shorter = {**ten, "numerics": {"min_wavelength_m": hint}}
    assert not [w for w in load_scenario(shorter).warnings if w.startswith("cell.bays")]
    # four wheels cost more: the same wavelength is said again
    four = {**shorter, "operation": {"wheel_offsets_m": [0.0, 3.3, 10.0, 13.3]}}
    assert [w for w in load_scenario(four).warnings if w.startswith("cell.bays")]
    assert not [w for w in load_scenario({"cell": {"bays": 2}, "numerics": {"min_wavelength_m": 0.01}}).warnings
                if w.startswith("cell.bays")]


def test_the_bands_empty_on_one_bay_hold_harmonics_from_three_bays():
    from railrough.components import roughness as rg

    bands = [3, 4, 6]  # 50, 40 and 25 cm
    levels = {n: rg.band_levels(_profile(SMALL * n), 0.6 * n, bands).level_dB for n in (1, 2, 3, 10)}
    assert np.isnan(levels[1]).all() and np.isnan(levels[2]).sum() == 1
    assert np.isfinite(levels[3]).all() and np.isfinite(levels[10]).all()


@pytest.mark.slow
def _the_track_fmu_gives_the_cell_it_drew(fmu, variables):
    """fmpy's own slave (not railrough's host) sets a scatter and reads the layout the FMU drew from it."""
    import shutil

    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    from railrough.components.config.cell import Cell

    where = extract(str(fmu))
    slave = FMU2Slave(guid=_guid(fmu), unzipDirectory=where, modelIdentifier="TrackDynamics", instanceName="t")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([variables["cell.spacing_sd"].valueReference, variables["cell.pad_sd"].valueReference,
                       variables["cell.pad_factors[2]"].valueReference], [0.07, 0.2, 1.3])
        slave.setInteger([variables["cell.seed"].valueReference], [4])
        slave.exitInitializationMode()
        got = {name: slave.getReal([variables[f"{name}[{j}]"].valueReference for j in (1, 2, 3)])
               for name in ("support_x", "bay_length", "pad_factor", "ballast_factor", "loss_factor")}
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(where, ignore_errors=True)
    cell = Cell.scattered(3, 0.6, 0.07, 0.2, 4, (), (1.0, 1.3, 1.0))
    np.testing.assert_allclose(got["bay_length"], cell.bays_m, rtol=1e-14)
    np.testing.assert_allclose(got["support_x"], cell.supports, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(got["pad_factor"], cell.pad_factors, rtol=1e-14)
    assert len(set(np.round(got["pad_factor"], 9))) == 3 and got["ballast_factor"] == [1.0] * 3


def _guid(fmu):
    from fmpy import read_model_description

    return read_model_description(str(fmu)).guid


def test_build_fmus_for_a_cell_and_a_run_that_needs_other_bays(tmp_path, capsys):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    from railrough.orchestrator.cli import main

    fmus = tmp_path / "f"
    assert main(["build-fmus", "--out", str(fmus), "--grid-points", "32", "--bays", "3"]) == 0
    for name in ("RoughnessStore", "TrackDynamics"):
        assert validate_fmu(str(fmus / f"{name}.fmu")) == []
    store = {v.name: v for v in read_model_description(str(fmus / "RoughnessStore.fmu")).modelVariables}
    assert "roughness[96]" in store and "roughness[97]" not in store
    assert store["cell.bays"].start == "3" and store["numerics.grid_points"].start == "32"
    assert store["period"].causality == "calculatedParameter"
    track = {v.name: v for v in read_model_description(str(fmus / "TrackDynamics.fmu")).modelVariables}
    assert {"force[1,96]", "cell.spacing_sd", "cell.seed", "cell.pad_factors[3]", "cell.ballast_factors[2]"} <= set(track)
    assert "cell.pad_factors[4]" not in track
    hanging = track["cell.ballast_factors[2]"]
    assert float(hanging.start) == 1.0 and hanging.description.endswith("; bay 2") and "hanging" in hanging.description
    assert track["support_x[3]"].causality == "calculatedParameter" and "support_x[4]" not in track
    _the_track_fmu_gives_the_cell_it_drew(fmus / "TrackDynamics.fmu", track)
    capsys.readouterr()
    scenario = tmp_path / "s.toml"
    scenario.write_text("[numerics]\ngrid_points = 32\nmin_wavelength_m = 0.04\n[cell]\nbays = 2\n")
    assert main(["run", str(scenario), "--fmus", str(fmus), "--out", str(tmp_path / "o"), "--quiet"]) == 1
    said = capsys.readouterr().out
    assert "was built for 32 grid points per bay over 3 bays and 1 wheel, the scenario has 32 grid points per " \
           "bay over 2 bays and 1 wheel" in said and "--bays 2" in said, said
    assert main(["build-fmus", "--out", str(tmp_path / "g"), "--bays", "0"]) == 1
    assert "--bays = 0: outside the allowed range [1, 200]" in capsys.readouterr().out


#: Three bays given one by one: lengths 0.57, 0.648 and 0.582 m, a stiff and a soft pad, the second sleeper
#: hanging, the third support twice as lossy.
EXPLICIT = {"bays": 3, "bay_factors": [0.95, 1.08, 0.97], "pad_factors": [1.0, 1.6, 0.7],
            "ballast_factors": [1.0, 0.0, 1.0], "loss_factors": [1.0, 1.0, 2.0]}


@pytest.mark.slow
def test_a_cell_given_bay_by_bay_with_a_hanging_sleeper_runs_as_that_cell(tmp_path):
    from railrough.components.config.cell import Cell

    start = _profile(3 * SMALL, seed=8)
    cell = Cell((0.57, 0.648, 0.582), (1.0, 1.6, 0.7), (1.0, 0.0, 1.0), (1.0, 1.0, 2.0))  # built here, by hand
    mine, theirs, _, change, params = _run_and_loop(tmp_path, start, EXPLICIT, cell)
    assert params.track_cell().bays_m == pytest.approx(cell.bays_m, rel=1e-14)
    assert np.max(np.abs(mine - theirs)) <= 1e-9 * np.ptp(change)
    with xr.open_dataset(tmp_path / "o" / "results.nc") as ds:
        np.testing.assert_array_equal(ds["ballast_factor"].values, [1.0, 0.0, 1.0])
        np.testing.assert_array_equal(ds["loss_factor"].values, [1.0, 1.0, 2.0])
    # the hanging sleeper changes the growth: the same cell on its ballast grows otherwise
    on_ballast = Cell(cell.bays_m, cell.pad_factors, (), cell.loss_factors)
    other = grow(params, WheelTrackInteraction(params, cell=on_ballast), 20000, 2, initial=start)
    assert np.max(np.abs(other - theirs)) > 0.05 * np.ptp(change)


def test_factors_per_bay_are_checked_with_the_cell(tmp_path):
    start = _profile(SMALL)
    cases = [
        ({"bays": 3, "pad_factors": [1.0, 1.2]}, "cell.pad_factors: 2 values for cell.bays = 3; give one per bay"),
        ({"ballast_factors": [1.0]}, "cell.ballast_factors = [1.0]: factors per bay need a cell of several bays"),
        ({"bays": 2, "ballast_factors": [1.0, -1.0]},
         "cell.ballast_factors[1] = -1.0: outside the allowed range [0, 100]"),
        ({"bays": 2, "bay_factors": [0.2, 1.8]}, "bays_m[0] = 0.12"),  # 0.12 m: under the bays' 0.2 m
    ]
    for cell, message in cases:
        with pytest.raises(ScenarioError) as err:
            load_scenario(_scenario(tmp_path / "bad.toml", start if cell.get("bays", 1) == 1 else
                                    _profile(SMALL * cell["bays"]), cell))
        assert any(message in p for p in err.value.problems), (message, err.value.problems)
