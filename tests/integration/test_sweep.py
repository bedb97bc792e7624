"""``railrough sweep``: cases on dask.distributed, a failing case among them, the combined results, resume after SIGKILL.

The cases are small (64 points, in-process slaves).  The first case runs the
vehicle as an FMU from a file that is not one: it passes the scenario check
(the file exists) and fails when the run opens it.  (A case on 80 points,
whose measured profile has 64 heights, is refused by the scenario check
before any run.)
"""

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest
import xarray as xr

from railrough.components.config.scenario import toml_text
from railrough.orchestrator.app.sweep import SweepError, read_sweep, run_sweep
from railrough.orchestrator.cli import main

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"

BASE = """
[numerics]
grid_points = 64
min_wavelength_m = {lam!r}

[run]
passages = 30000
block = 500
checkpoint_every = 1
[run.initial]
kind = "csv"
file = "profile.csv"
""".format(lam=0.6 / 31)

CASES = """
base = "base.toml"
[[case]]
"run.components.vehicle.fmu" = "broken.fmu"
[[case]]
"run.passages" = 5000
[[case]]
"contact.creepage_long" = 2e-3
"run.passages" = 40000
[[case]]
"contact.creepage_long" = 3e-3
[sweep.plot]
quantity = "rms"
x = "contact.creepage_long"
"""

GRID = """
base = "base_fast.toml"
[sweep]
mode = "grid"
[sweep.keys]
"contact.creepage_long" = [3e-3, 1e-3]
"pad.stiffness_N_m" = [3.5e8, 1e9]
[sweep.plot]
quantity = "band_level@31.5cm"
"""

FINAL = ("roughness", "spectrum_level", "band_level", "band_exceedance", "rms", "passages")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    profile = 1e-7 * np.random.default_rng(3).normal(size=64)
    np.savetxt(d / "profile.csv", profile, header="roughness_m", comments="")
    (d / "base.toml").write_text(BASE)
    (d / "base_fast.toml").write_text(BASE.replace("block = 500", "block = 10000"))
    (d / "cases.toml").write_text(CASES)
    (d / "broken.fmu").write_text("not an FMU")
    (d / "grid.toml").write_text(GRID)
    return d


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    environ = dict(os.environ)  # the nannies set OMP_NUM_THREADS=1 and the like here: not for later tests
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": "127.0.0.1:0"}) as c:
        yield c
    os.environ.clear()
    os.environ.update(environ)


@pytest.fixture(scope="module")
def reference(folder):
    """The four cases on a local cluster of two process workers, uninterrupted."""
    out = folder / "reference"
    code = main(["sweep", str(folder / "cases.toml"), "--out", str(out), "--workers", "2", "--quiet"])
    return out, code


def last_block(directory):
    with xr.open_dataset(directory / "results.nc") as ds:
        return {v: ds[v].values[-1] for v in FINAL}


def test_a_failing_case_is_reported_and_the_others_finish(reference, capsys):
    out, code = reference
    assert code == 1
    with xr.open_dataset(out / "sweep.nc") as ds:
        assert ds["case"].values.tolist() == ["case_000", "case_001", "case_002", "case_003"]
        assert ds["status"].values.tolist() == ["failed", "finished", "finished", "finished"]
        error = str(ds["error"].values[0])
        assert "vehicle" in error and "broken.fmu is not a readable FMU" in error
        assert ds["error"].values[1:].tolist() == ["", "", ""]
        assert ds.attrs["failed_cases"] == 1 and ds.attrs["mode"] == "cases"
        for v in FINAL:
            assert np.all(np.isnan(ds[v].values[0])), v
    assert "Traceback" in (out / "case_000" / "error.txt").read_text()
    assert not (out / "case_000" / "results.nc").exists()
    rows = (out / "sweep.csv").read_text().splitlines()
    assert rows[0].split(",")[:8] == ["case", "run.components.vehicle.fmu", "run.passages",
                                      "contact.creepage_long", "status", "passages", "rms_m", "max_exceedance_dB"]
    assert rows[1].startswith("case_000,broken.fmu,30000.0,0.001,failed,,,") and "not a readable FMU" in rows[1]
    assert rows[2].startswith("case_001,null,5000.0,0.001,finished,5000.0,")
    assert (out / "sweep.png").stat().st_size > 10_000


def test_a_local_cluster_gives_the_environment_back(monkeypatch):
    """The workers' OMP_NUM_THREADS=1 (set here by dask's nannies) must not reach what this process
    starts after a sweep: BLAS with other thread counts rounds differently, and resumed runs would
    no longer equal uninterrupted ones bit for bit."""
    from railrough.orchestrator.app.sweep_cluster import SweepCluster

    monkeypatch.setenv("OMP_NUM_THREADS", "2")
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    before = dict(os.environ)
    with SweepCluster(1) as cluster:
        client = cluster.client
        assert set(client.run(lambda: os.environ.get("OPENBLAS_NUM_THREADS")).values()) == {"1"}  # the workers
        assert os.environ.get("OPENBLAS_NUM_THREADS") == "1"
    assert dict(os.environ) == before


def test_the_combined_netcdf_holds_every_case_as_its_own_results(reference):
    from test_results import assert_cf_attributes

    out, _ = reference
    with xr.open_dataset(out / "sweep.nc") as ds:
        assert_cf_attributes(ds)
        assert ds["contact.creepage_long"].attrs == {"units": "1", "long_name": "longitudinal creepage xi of every "
                                                     "wheel (contact.creepage_long)"}
        # a key some cases do not set: its values as JSON (null: not set)
        assert ds["run.components.vehicle.fmu"].values.tolist() == ['"broken.fmu"', "null", "null", "null"]
        assert ds["run.passages"].values.tolist() == [30000.0, 5000.0, 40000.0, 30000.0]
        assert ds["contact.creepage_long"].values.tolist() == [1e-3, 1e-3, 2e-3, 3e-3]
        assert ds["band"].dims == ("band",) and "wavelength_cm" in ds.coords
        for i in (1, 2, 3):
            own = last_block(out / f"case_{i:03d}")
            for v in FINAL:
                np.testing.assert_array_equal(ds[v].values[i], own[v], err_msg=f"case {i} {v}")
        assert ds["passages"].values[1:].tolist() == [5000.0, 40000.0, 30000.0]
        with xr.open_dataset(out / "case_003" / "results.nc") as own:
            np.testing.assert_array_equal(ds["wavelength_cm"].values, own["wavelength_cm"].values)
            np.testing.assert_array_equal(ds["band_limit"].values, own["band_limit"].values)
    # the creepage cases share their track operators: one matrix for the 64-point grid
    assert len(list((out / "operators").glob("moving_receptance_*.npy"))) == 1


def _children(pid):
    import psutil

    return psutil.Process(pid).children(recursive=True)


def test_resume_after_the_sweep_is_killed_gives_the_uninterrupted_result(folder, reference, cluster):
    """SIGKILL while a case runs: finished cases are skipped, the interrupted one resumed from its checkpoint."""
    import psutil

    out = folder / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "railrough.orchestrator.cli", "sweep", str(folder / "cases.toml"),
                             "--out", str(out), "--workers", "2", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)

    def finished(name):  # run.json says so and the results are written (run.json comes first)
        try:
            done = json.loads((out / name / "run.json").read_text()).get("finished", False)
        except (OSError, ValueError):
            return False
        return done and (out / name / "results.nc").exists()

    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline:
        if finished("case_001") and (out / "case_002" / "checkpoints" / "latest").exists() \
                and not finished("case_002"):
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the sweep ended before it could be interrupted: " + proc.stderr.read().decode()
    workers = _children(proc.pid)
    os.kill(proc.pid, signal.SIGKILL)
    assert proc.wait(timeout=30) == -signal.SIGKILL
    proc.stdout.close()
    proc.stderr.close()
    gone, alive = psutil.wait_procs(workers, timeout=30)
    assert not alive, "worker processes outlived the killed sweep"
    assert not (out / "sweep.nc").exists()
    assert not finished("case_002")

    result = run_sweep(read_sweep(folder / "cases.toml"), out, scheduler=cluster.scheduler_address, resume=True,
                       quiet=True)
    assert "case_001" in result["skipped"] and "case_002" in result["resumed"]
    assert result["finished"] == 3 and list(result["failed"]) == ["case_000"]
    with xr.open_dataset(out / "sweep.nc") as a, xr.open_dataset(reference[0] / "sweep.nc") as b:
        assert a["status"].values.tolist() == b["status"].values.tolist()
        for v in FINAL + ("max_exceedance_dB",):
            np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    for i in (1, 2, 3):
        a, b = last_block(out / f"case_{i:03d}"), last_block(reference[0] / f"case_{i:03d}")
        for v in FINAL:
            np.testing.assert_array_equal(a[v], b[v], err_msg=f"case {i} {v}")


@pytest.fixture(scope="module")
def grid(folder, cluster):
    """The 2 x 2 grid on the cluster at an address (its stdout captured)."""
    out = folder / "grid"
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(["sweep", str(folder / "grid.toml"), "--out", str(out), "--scheduler", cluster.scheduler_address])
    return out, code, stdout.getvalue()


def test_a_grid_on_an_existing_scheduler_puts_each_case_at_its_values(grid, cluster):
    out, code, text = grid
    assert code == 0, text
    assert f"the scheduler at {cluster.scheduler_address}" in text and "4 finished, 0 failed" in text
    with xr.open_dataset(out / "sweep.nc") as ds:
        assert ds["roughness"].dims == ("contact.creepage_long", "pad.stiffness_N_m", "x")
        assert ds["contact.creepage_long"].values.tolist() == [3e-3, 1e-3]  # the file's order
        assert ds["pad.stiffness_N_m"].values.tolist() == [3.5e8, 1e9]
        cases = ds["case"].values
        assert cases.tolist() == [["case_000", "case_001"], ["case_002", "case_003"]]  # the first key slowest
        for creepage in (3e-3, 1e-3):
            for pad in (3.5e8, 1e9):
                cell = ds.sel({"contact.creepage_long": creepage, "pad.stiffness_N_m": pad})
                name = str(cell["case"].values)
                given = tomllib.loads((out / name / "scenario.toml").read_text())
                assert given["contact"]["creepage_long"] == creepage and given["pad"]["stiffness_N_m"] == pad
                own = last_block(out / name)
                for v in FINAL:
                    np.testing.assert_array_equal(cell[v].values, own[v], err_msg=f"{name} {v}")
        level = ds["band_level"].swap_dims(band="wavelength_cm").sel(wavelength_cm=31.5)
        assert np.all(np.isfinite(level.values))
    # cases that differ in creepage only share the operators: one per pad stiffness
    assert len(list((out / "operators").glob("moving_receptance_*.npy"))) == 2
    assert (out / "sweep.png").stat().st_size > 10_000


def test_resuming_a_finished_sweep_runs_nothing_and_redraws_the_plot(folder, grid, capsys):
    out = grid[0]
    again = folder / "grid_replot.toml"
    again.write_text(GRID.replace('quantity = "band_level@31.5cm"', 'quantity = "max_exceedance"\nx = "pad.stiffness_N_m"'))
    before = (out / "sweep.png").read_bytes()
    with xr.open_dataset(out / "sweep.nc") as ds:
        levels = ds["band_level"].values.copy()
    assert main(["sweep", str(again), "--out", str(out), "--resume"]) == 0
    assert "4 finished before, 0 resumed" in capsys.readouterr().out
    assert (out / "sweep.png").read_bytes() != before
    with xr.open_dataset(out / "sweep.nc") as ds:
        np.testing.assert_array_equal(ds["band_level"].values, levels)


def test_zipped_cases_on_fmus_equal_the_same_cases_in_process(folder, grid, cluster):
    sweep = folder / "zip_fmu.toml"
    sweep.write_text('base = "base_fast.toml"\n[sweep]\nmode = "zip"\nbackend = "fmu"\n[sweep.keys]\n'
                     '"contact.creepage_long" = [3e-3, 1e-3]\n"pad.stiffness_N_m" = [1e9, 3.5e8]\n')
    out = folder / "zip_fmu"
    result = run_sweep(read_sweep(sweep), out, scheduler=cluster.scheduler_address, quiet=True)
    assert result["finished"] == 2 and not result["failed"]
    assert len(list((out / "fmus").iterdir())) == 1  # built once for the one grid and wheel layout
    assert json.loads((out / "case_000" / "run.json").read_text())["backend"] == "fmu"
    with xr.open_dataset(out / "sweep.nc") as z, xr.open_dataset(grid[0] / "sweep.nc") as g:
        assert z["roughness"].dims == ("case", "x")
        assert z["contact.creepage_long"].values.tolist() == [3e-3, 1e-3]
        assert z["pad.stiffness_N_m"].values.tolist() == [1e9, 3.5e8]
        for i in range(2):
            cell = g.sel({"contact.creepage_long": float(z["contact.creepage_long"][i]),
                          "pad.stiffness_N_m": float(z["pad.stiffness_N_m"][i])})
            for v in FINAL:
                np.testing.assert_array_equal(z[v].values[i], cell[v].values, err_msg=f"case {i} {v}")


@pytest.mark.parametrize("damage", ["a damaged checkpoint", "no checkpoint yet"])
def test_a_case_without_a_usable_checkpoint_starts_again(damage, folder, tmp_path):
    import shutil

    from railrough.orchestrator.app.runner import run
    from railrough.orchestrator.app.sweep import run_case

    case = tmp_path / "case_000"
    case.mkdir()
    (case / "scenario.toml").write_text(BASE.replace("profile.csv", str(folder / "profile.csv"))
                                        .replace("block = 500", f"block = 10000\noperator_cache = {str(tmp_path)!r}"))
    run(case / "scenario.toml", case, backend="local", quiet=True, plots=False, max_blocks=2)
    if damage == "no checkpoint yet":  # killed after its first blocks were recorded, before a checkpoint
        shutil.rmtree(case / "checkpoints")
    else:
        state = next((case / "checkpoints" / "00000002").glob("*.state"))
        state.write_bytes(state.read_bytes()[::-1])
    spec = {"name": "case_000", "directory": str(case), "backend": "local", "plots": False, "resume": True}
    report = run_case(spec)
    assert report["status"] == "finished" and report["start"] == "new", report
    assert json.loads((case / "run.json").read_text())["blocks"] == 3
    with xr.open_dataset(case / "results.nc") as ds:
        assert ds.sizes["block"] == 4 and ds["passages"].values.tolist() == [0.0, 10000.0, 20000.0, 30000.0]


def test_resume_refuses_a_folder_of_other_cases(folder, reference, capsys):
    assert main(["sweep", str(folder / "grid.toml"), "--out", str(reference[0]), "--resume", "--quiet"]) == 1
    text = capsys.readouterr().out
    assert "the sweep started here has other cases" in text and "without --resume" in text
    assert (reference[0] / "case_000" / "error.txt").exists()  # nothing of it touched


def test_cases_refused_by_the_scenario_check_are_listed_before_any_run(folder, tmp_path, capsys):
    sweep = folder / "bad_values.toml"
    sweep.write_text('base = "base.toml"\n[sweep.keys]\n"pad.stiffness_N_m" = [3.5e8, -1.0]\n'
                     '"operation.speed_m_s" = [40.0, 400.0]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out)]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(" (")[0] for line in lines] == [f"railrough sweep: {sweep}: case_{i}"
                                                       for i in ("001", "002", "003", "003")]
    assert lines[0].startswith(f"railrough sweep: {sweep}: case_001 (pad.stiffness_N_m = 350000000.0, operation.speed_m_s = 400.0): "
                               "operation.speed_m_s = 400.0: outside the allowed range")
    assert "pad.stiffness_N_m = -1.0" in lines[1] and "pad.stiffness_N_m = -1.0: " in lines[2]
    assert "operation.speed_m_s = 400.0: " in lines[3]
    assert not out.exists()


def test_a_case_whose_file_does_not_fit_is_refused_before_any_run(folder, tmp_path, capsys):
    sweep = folder / "bad_grid.toml"
    sweep.write_text('base = "base.toml"\n[[case]]\n"numerics.grid_points" = 80\n[[case]]\n"run.passages" = 5000\n')
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out)]) == 1
    assert capsys.readouterr().out.splitlines() == [
        f"railrough sweep: {sweep}: case_000 (numerics.grid_points = 80): run.initial.file = "
        f"{str(folder / 'profile.csv')!r}: 64 heights, the grid has 80 points (numerics.grid_points): give one "
        "height per grid point, or two columns x_m, roughness_m"]
    assert not out.exists()


def test_a_problem_of_every_case_is_named_once_as_the_base(folder, tmp_path, capsys):
    sweep = tmp_path / "s.toml"
    sweep.write_text('[base.pad]\nloss_factor = -2.0\n[sweep.keys]\n"contact.creepage_long" = [1e-3, 2e-3]\n')
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o")]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"railrough sweep: {sweep}: base (inline): pad.loss_factor = -2.0")


BAD = {
    "mode": ('[sweep]\nmode = "cartesian"\n[sweep.keys]\n"pad.stiffness_N_m" = [1e8]\n',
             "sweep.mode = 'cartesian': must be grid or zip"),
    "key": ('[sweep.keys]\n"pad.stifness_N_m" = [1e8]\n',
            "sweep.keys.'pad.stifness_N_m': not a scenario key (railrough parameters lists them)"),
    "scalar": ('[sweep.keys]\n"pad.stiffness_N_m" = 1e8\n',
               "sweep.keys.'pad.stiffness_N_m' = 100000000.0: must be a non-empty list of the key's values"),
    "zip": ('[sweep]\nmode = "zip"\n[sweep.keys]\n"pad.stiffness_N_m" = [1e8, 2e8]\n"operation.speed_m_s" = [40.0]\n',
            "sweep.mode = 'zip': the keys need lists of one length; got pad.stiffness_N_m: 2, operation.speed_m_s: 1"),
    "twice": ('[sweep.keys]\n"operation.speed_m_s" = [40.0, 40.0]\n',
              "sweep.keys.'operation.speed_m_s': lists 40.0 more than once (each value of a grid key once)"),
    "both": ('[sweep.keys]\n"operation.speed_m_s" = [40.0]\n[[case]]\n"operation.speed_m_s" = 30.0\n',
             "give [sweep.keys] or [[case]] tables, not both"),
    "none": ('[sweep]\nbackend = "local"\n', "nothing to sweep: give [sweep.keys] (lists of values) or [[case]] tables"),
    "backend": ('[sweep]\nbackend = "threads"\n[sweep.keys]\n"operation.speed_m_s" = [40.0]\n',
                "sweep.backend = 'threads': must be local or fmu"),
    "quantity": ('[sweep.keys]\n"operation.speed_m_s" = [40.0]\n[sweep.plot]\nquantity = "band@31.5"\n',
                 "sweep.plot.quantity = 'band@31.5': must be rms, max_exceedance, band_level@<wavelength>cm or "
                 "band_exceedance@<wavelength>cm"),
    "x": ('[sweep.keys]\n"operation.speed_m_s" = [40.0]\n[sweep.plot]\nx = "pad.stiffness_N_m"\n',
          "sweep.plot.x = 'pad.stiffness_N_m': must be one of the swept keys: operation.speed_m_s"),
    "base": ('base = "missing.toml"\n[sweep.keys]\n"operation.speed_m_s" = [40.0]\n',
             "base = 'missing.toml': cannot be read: No such file or directory"),
    "top": ('cases = 3\n[sweep.keys]\n"operation.speed_m_s" = [40.0]\n', "unknown key cases; known: base, sweep, case"),
    "empty case": ('[[case]]\n', "case[1]: sets no key"),
    "toml": ('[sweep.keys\n', "not valid TOML"),
    "too many": ('[sweep.keys]\n' + "".join(f'"{k}" = [{", ".join(str(v) for v in range(1, 41))}]\n'
                                             for k in ("pad.stiffness_N_m", "pad.loss_factor", "sleeper.mass_kg",
                                                       "ballast.stiffness_N_m")),
                 "sweep.keys: 2560000 cases; at most 100000"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_a_bad_sweep_file_gets_one_line_naming_the_key(name, tmp_path, capsys):
    text, message = BAD[name]
    sweep = tmp_path / "s.toml"
    sweep.write_text(text)
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o")]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"railrough sweep: {sweep}: ") and message in lines[0], lines
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv", [["--workers", "0"], ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
                                  ["--workers", "two"]])
def test_usage_errors_exit_2(argv, folder, capsys):
    with pytest.raises(SystemExit) as done:
        main(["sweep", str(folder / "grid.toml"), *argv])
    assert done.value.code == 2


def test_an_unreachable_scheduler_is_one_line(folder, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("railrough.orchestrator.app.sweep_cluster.CONNECT_TIMEOUT_S", 1.0)
    code = main(["sweep", str(folder / "grid.toml"), "--out", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:9"])
    lines = capsys.readouterr().out.splitlines()
    assert code == 1 and len(lines) == 1 and lines[0].startswith("railrough sweep: tcp://127.0.0.1:9: cannot reach the scheduler")


def test_dry_run_lists_the_cases_with_the_values_they_run(folder, tmp_path, capsys):
    assert main(["sweep", str(folder / "cases.toml"), "--out", str(tmp_path / "o"), "--dry-run"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == ("case_000  run.components.vehicle.fmu = 'broken.fmu', run.passages = 30000.0, "
                        "contact.creepage_long = 0.001")
    assert lines[-1] == "4 cases (cases), every one valid" and not (tmp_path / "o").exists()


def test_grid_and_zip_cases_in_order(folder):
    grid = read_sweep(folder / "grid.toml")
    assert [c.values for c in grid.cases] == [
        {"contact.creepage_long": 3e-3, "pad.stiffness_N_m": 3.5e8}, {"contact.creepage_long": 3e-3, "pad.stiffness_N_m": 1e9},
        {"contact.creepage_long": 1e-3, "pad.stiffness_N_m": 3.5e8}, {"contact.creepage_long": 1e-3, "pad.stiffness_N_m": 1e9}]
    assert grid.shape == (2, 2) and grid.plot_x == "contact.creepage_long"
    z = folder / "zip.toml"
    z.write_text('[sweep]\nmode = "zip"\n[sweep.keys.operation]\nspeed_m_s = [20.0, 40.0, 60.0]\n'
                 '[sweep.keys.pad]\nstiffness_N_m = [1e8, 2e8, 3e8]\n')
    zipped = read_sweep(z)
    assert [c.name for c in zipped.cases] == ["case_000", "case_001", "case_002"] and zipped.shape == (3,)
    assert zipped.cases[2].values == {"operation.speed_m_s": 60.0, "pad.stiffness_N_m": 3e8}


def test_case_scenarios_are_written_as_toml_that_reads_back():
    doc = {"pad": {"stiffness_N_m": 1e8, "loss_factor": 0.25}, "operation": {"wheel_offsets_m": [0.0, 2.5]},
           "run": {"passages": 2e4, "adaptive": True, "algorithm": "jacobi", "initial": {"kind": "random", "seed": 3},
                   "traffic": {"mix": [{"share": 0.5, "speed_m_s": 20.0}, {"share": 0.5, "speed_m_s": 40.0}]},
                   "components": {"vehicle": {"fmu": "/a b/C.fmu", "parameters": {"x.y": 1.5, 'q"': "é"}}}}}
    assert tomllib.loads(toml_text(doc)) == doc


def test_sweep_error_names_the_file(tmp_path):
    with pytest.raises(SweepError) as err:
        read_sweep(tmp_path / "none.toml")
    assert str(err.value) == f"{tmp_path / 'none.toml'}: no such file"


def test_the_sweep_plot_speaks_the_parameter_table(folder):
    """Axis and legend named and scaled from the table, a title that says what is shown, a y label that says a
    level against the limit is negative under it."""
    import dataclasses

    from railrough.orchestrator.app.sweep import plan
    from railrough.orchestrator.app.sweep_results import key_scale, sweep_figure, value_text

    assert value_text("pad.stiffness_N_m", 7e7) == "rail pad stiffness 70 MN/m"
    assert value_text("pad.stiffness_N_m", 1.2e9) == "rail pad stiffness 1.2 GN/m"
    assert value_text("operation.speed_m_s", 40.0) == "train speed 40 m/s"
    assert key_scale("pad.stiffness_N_m", [7e7, 3.5e8, 1.2e9]) == ("rail pad stiffness", "MN/m", 1e-6)
    assert key_scale("contact.width_m", [0.016]) == ("contact patch width", "mm", 1e3)
    sweep = dataclasses.replace(read_sweep(folder / "grid.toml"), quantity="max_exceedance")
    plans = plan(sweep, folder / "grid_plot")
    results = xr.Dataset({"max_exceedance_dB": (sweep.keys, [[-3.0, -1.0], [2.0, -4.0]]),
                          "status": (sweep.keys, np.full((2, 2), "finished", dtype=object))})
    ax = sweep_figure(results, sweep, plans).axes[0]
    assert ax.get_xlabel() == "longitudinal creepage"
    assert ax.get_ylabel() == "worst band: level minus the ISO 3095 limit (dB); negative: under it"
    assert ax.get_title() == ("worst band against the ISO 3095 limit at the end of each case, against longitudinal "
                              "creepage,\none line per rail pad stiffness (4 cases)")
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "rail pad stiffness 350 MN/m", "rail pad stiffness 1 GN/m", "the ISO 3095 limit"]


def test_the_workers_are_warmed_as_they_join(cluster):
    """On an existing cluster too: every worker has imported what a case runs before the first case."""
    import sys

    from railrough.orchestrator.app.sweep_cluster import WARM_MODULES, SweepCluster

    with SweepCluster(scheduler=cluster.scheduler_address) as warm:
        assert warm.workers == 2
        imported = warm.client.run(lambda: [m for m in WARM_MODULES if m not in sys.modules])
        assert list(imported.values()) == [[], []]
        assert all(0.0 <= t < 60.0 for t in warm.warm_times().values())


def test_sweeps_on_a_cluster_kept_open_equal_a_sweep_on_its_own(folder, reference, tmp_path):
    """Two sweeps on one open cluster: it stays open for the second, and each gives the reference's cases
    bit for bit (its failing case too)."""
    from railrough.orchestrator.app.sweep_cluster import SweepCluster

    ref, _ = reference
    sweep = read_sweep(folder / "cases.toml")
    with SweepCluster(2) as open_cluster:
        for k in range(2):
            result = run_sweep(sweep, tmp_path / f"s{k}", cluster=open_cluster, quiet=True)
            assert result["workers"] == 2 and result["cluster_start_s"] < 1.0
            assert open_cluster.client.status == "running"
            with xr.open_dataset(tmp_path / f"s{k}" / "sweep.nc") as ds, xr.open_dataset(ref / "sweep.nc") as want:
                for v in FINAL:
                    np.testing.assert_array_equal(ds[v].values, want[v].values, err_msg=v)
                assert ds["status"].values.tolist() == want["status"].values.tolist()


def test_a_finished_case_whose_results_cannot_be_read_is_a_failed_case(folder, reference, tmp_path):
    """Resumed, the sweep reads the finished cases' results again: a damaged results.nc fails that case alone,
    named, and the others keep their values."""
    ref, _ = reference
    out = tmp_path / "r"
    sweep = read_sweep(folder / "cases.toml")
    run_sweep(sweep, out, quiet=True, workers=2)
    (out / "case_002" / "results.nc").write_bytes(b"CDF\x01 not netCDF")
    result = run_sweep(sweep, out, resume=True, quiet=True, workers=1)
    assert result["failed"]["case_002"] == "finished, but its results.nc cannot be read"
    with xr.open_dataset(out / "sweep.nc") as ds, xr.open_dataset(ref / "sweep.nc") as want:
        assert np.isnan(ds["rms"].values[2]) and ds["rms"].values[3] == want["rms"].values[3]
