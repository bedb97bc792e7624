"""No host of the FMUs aborts at exit, and an FMU needs only numpy and scipy of the Python that loads it.

Each host runs in a child process, whose exit code is the figure: fmpy's
command line, the small C host of tests/fmu/hosts/fmi2_host.c (no Python in its
process, an empty environment), the C host under valgrind, ecos and
libcosim running the exported SSP, dask worker processes, and a virtual
environment holding fmpy, numpy and scipy alone.  benchmarks/fmu_hosts.py
measures the same over many runs.
"""

from __future__ import annotations

import csv
import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import _fmu_hosts as H

N = 64  # the small grid of the fmu_dir fixture (tests/conftest.py)
STEP = 10000.0  # one block of passages, the FMUs' default experiment


@pytest.fixture(scope="module")
def fmus(fmu_dir) -> dict[str, H.Fmu]:
    return H.fmus_in(fmu_dir)


def _csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    flags = {"True": 1.0, "False": 0.0}
    values = np.array([[flags[x] if x in flags else float(x) for x in row] for row in rows[1:]])
    return {name: values[:, i] for i, name in enumerate(rows[0])}


# ------------------------------------------------------------------ fmpy's command line

#: What ``fmpy simulate X.fmu`` computes with the start values: one block of 10,000 passages.
def _default_experiment_means_this(name: str, out: dict[str, np.ndarray]) -> None:
    last = {k: v[-1] for k, v in out.items()}
    assert last["time"] == STEP
    if name == "TrackDynamics":  # a smooth rail under the static load: the force varies over the bay
        force = np.array([last[f"force[1,{i}]"] for i in range(1, N + 1)])
        assert abs(force.mean() / 1e5 - 1) < 1e-9 and 0.9e5 < force.min() < force.max() < 1.1e5
    elif name == "VehicleCreepage":  # the vehicle's parameters for the block
        assert (last["speed_m_s"], last["static_load_N[1]"], last["creepage_long[1]"]) == (40.0, 1e5, 1e-3)
    elif name == "RoughnessStore":  # a smooth rail with no wear stays smooth, and counts the passages
        assert last["passages"] == STEP and last["rms"] == 0.0
    elif name == "ContactWear":  # unconnected: each wheel presses with its static load on a smooth rail
        assert 1e-10 < last["wear_mean"] == pytest.approx(last["wear_max"], rel=1e-9)
    elif name == "WheelsetDynamics":  # the default wheelset is rigid: no gain
        gains = [v for k, v in last.items() if k.startswith("creepage_gain_")]
        assert len(gains) == N and not any(gains)


@pytest.mark.parametrize("name", H.FMU_NAMES + ("WheelsetDynamics",))
def test_fmpy_simulate_exits_0_run_after_run(fmus, fmu_dir, name, tmp_path):
    fmu = fmus[name] if name in fmus else H.Fmu.read(fmu_dir / f"{name}.fmu")
    codes = []
    for k in range(3):
        proc = H.fmpy_simulate(sys.executable, fmu, tmp_path / f"{k}.csv", timeout=120, cwd=tmp_path)
        codes.append(proc.returncode)
        assert proc.returncode == 0, f"run {k + 1}: {H.exit_text(proc.returncode)}\n{proc.stderr[-2000:]}"
    assert codes == [0, 0, 0]
    _default_experiment_means_this(name, _csv(tmp_path / "2.csv"))


# ------------------------------------------------------------------ the C host


def _starts(name: str) -> dict[str, float]:
    """Inputs that make the numbers worth comparing: a rough rail, a wear profile."""
    x = np.arange(N) / N
    if name == "TrackDynamics":
        profile = 2e-6 * np.sin(2 * np.pi * 7 * x) + 1e-6 * np.cos(2 * np.pi * 3 * x)
        return {f"roughness[{i + 1}]": float(v) for i, v in enumerate(profile)}
    profile = 1e-11 * (1.0 + np.cos(2 * np.pi * 5 * x)) + 3e-12 * np.sin(2 * np.pi * 2 * x)
    return {f"wear[{i + 1}]": float(v) for i, v in enumerate(profile)}


@pytest.mark.parametrize("name", ["TrackDynamics", "RoughnessStore"])
def test_the_c_host_with_no_python_and_an_empty_environment_gives_fmpys_numbers(fmus, name):
    from fmpy import simulate_fmu

    fmu, starts = fmus[name], _starts(name)
    outputs = list(fmu.outputs)
    proc = subprocess.run(H.c_host_command(fmu, outputs, steps=2, step=STEP, starts=starts), capture_output=True,
                          text=True, env=H.clean_env(), timeout=120, cwd="/")
    assert proc.returncode == 0, f"{H.exit_text(proc.returncode)}\n{proc.stderr[-2000:]}"
    theirs = H.parse_c_host(proc.stdout, outputs)
    mine = simulate_fmu(str(fmu.path), start_values=starts, stop_time=2 * STEP, output_interval=STEP,
                        output=outputs)
    assert theirs["time"] == [STEP, 2 * STEP] and list(mine["time"][1:]) == theirs["time"]
    for n in outputs:
        np.testing.assert_array_equal(np.array(theirs[n]), mine[n][1:], err_msg=n)
    if name == "TrackDynamics":  # the rough rail's forces, not the smooth rail's
        smooth = simulate_fmu(str(fmu.path), output=outputs)
        assert max(abs(theirs[n][-1] - smooth[n][-1]) for n in outputs) > 1e3
    else:  # the wear has roughened the rail, block after block
        assert 0 < theirs["rms"][0] < theirs["rms"][1]


def _bare_venv(folder: Path) -> Path:
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(folder)], check=True, timeout=120)
    return folder / "bin" / "python"


def test_an_fmu_whose_python_lacks_numpy_says_so_in_the_c_host(fmus, tmp_path):
    """A host without Python starts the interpreter recorded in the FMU; here one with no packages."""
    import json

    bare = _bare_venv(tmp_path / "bare")
    fmu = H.Fmu.read(fmus["TrackDynamics"].path)
    resources = fmu.unzip(tmp_path / "fmu") / "resources"
    runtime_txt = (resources / "runtime.txt").read_text()
    (resources / "runtime.txt").write_text("".join(f"executable={bare}\n" if line.startswith("executable=")
                                                   else line + "\n" for line in runtime_txt.splitlines()))
    runtime = json.loads((resources / "runtime.json").read_text())
    runtime["site"] = []  # the build environment's site folders, which the bridge adds in such a host
    (resources / "runtime.json").write_text(json.dumps(runtime))
    proc = subprocess.run(H.c_host_command(fmu, ["force[1,1]"]), capture_output=True, text=True,
                          env=H.clean_env(), timeout=120, cwd="/")
    assert proc.returncode == 2, proc.stderr
    assert "fmi2Instantiate returned NULL" in proc.stderr
    assert "the TrackDynamics FMU needs the Python package numpy>=1.26 in the Python that loads it" in proc.stderr
    assert str(bare) in proc.stderr and "No module named 'numpy'" in proc.stderr


# ------------------------------------------------------------------ valgrind


@pytest.mark.slow
def test_valgrind_finds_no_error_at_exit_and_no_invalid_write_or_free(fmus, tmp_path):
    """The C host (faster under valgrind than fmpy: no lxml, no fmpy) running VehicleCreepage.

    The exit path is the same for each FMU (one binary); the loader's reads past short rpath strings while
    dlopen loads a library (strncmp/is_dst) are glibc's and the only invalid reads allowed."""
    if not shutil.which("valgrind"):
        pytest.skip("valgrind is not installed (apt-get install valgrind)")
    fmu, log = fmus["VehicleCreepage"], tmp_path / "valgrind.xml"
    cmd = [*H.valgrind_command(log), "--keep-stacktraces=none", *H.c_host_command(fmu, ["speed_m_s"], steps=2)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=H.clean_env(PYTHONMALLOC="malloc"),
                          timeout=600, cwd="/")
    assert proc.returncode == 0, f"{H.exit_text(proc.returncode)}\n{proc.stderr[-2000:]}"
    assert H.parse_c_host(proc.stdout, ["speed_m_s"])["speed_m_s"] == [40.0, 40.0]
    errors = H.read_valgrind(log)
    summary = H.summarise_valgrind(errors)
    assert log.read_text().rstrip().endswith("</valgrindoutput>")  # the report is complete
    assert [e for e in errors if e.at_exit] == [], summary
    assert [e for e in errors if e.place == "at-finalize"] == [], summary  # nothing finalises the interpreter
    assert [e for e in errors if e.kind in ("InvalidWrite", "InvalidFree", "MismatchedFree")] == [], summary
    assert [e for e in errors if e.kind == "InvalidRead" and e.place != "loader-rpath"] == [], summary
    assert [e for e in errors if e.place == "fmu-binary"] == [], summary


# ------------------------------------------------------------------ SSP masters: ecos, libcosim


@pytest.fixture(scope="module")
def ssp_and_jacobi(tmp_path_factory, small_scenario):
    """The exported SSP of a small scenario and the roughness after each block by railrough's Jacobi master."""
    import xarray as xr

    from railrough.orchestrator.app.runner import export_ssp, run

    work = tmp_path_factory.mktemp("ssp")
    scenario = work / "s.toml"
    scenario.write_text(small_scenario(seed=11, algorithm="jacobi"))
    ssp = export_ssp(scenario, work / "system.ssp")
    result = run(ssp, work / "jacobi", backend="fmu", quiet=True, plots=False)
    assert result.finished
    with xr.open_dataset(work / "jacobi" / "results.nc") as ds:
        roughness = ds["roughness"].values.copy()
    assert roughness.shape == (4, N)
    return ssp, roughness[1:]


ROUGHNESS = [f"roughness[{i}]" for i in range(1, N + 1)]


def _relative(theirs: np.ndarray, mine: np.ndarray) -> float:
    return float(np.max(np.abs(theirs - mine)) / np.max(np.abs(mine)))


@pytest.mark.slow
def test_ecos_runs_the_exported_ssp_like_the_jacobi_master_and_exits_0(ssp_and_jacobi, tmp_path):
    if importlib.util.find_spec("ecospy") is None:  # not imported here: it needs libtbb loaded first
        pytest.skip("ecospy is not installed")
    ssp, mine = ssp_and_jacobi
    proc, rows = H.run_master(H.ECOS_CHILD, sys.executable, H.ssp_for_ecos(ssp, tmp_path / "ecos.ssp"), 3, STEP,
                              "store", ROUGHNESS, timeout=300)
    assert proc.returncode == 0, f"{H.exit_text(proc.returncode)}\n{proc.stderr[-2000:]}"
    theirs = np.array(rows)
    assert theirs.shape == mine.shape
    assert not np.array_equal(mine[0], mine[2])  # the roughness grows: the comparison has something to compare
    # measured: 0 (bit for bit); ecos and the Jacobi master hand the same values to the same FMU calls
    for k in range(3):
        assert _relative(theirs[k], mine[k]) <= 1e-12, (k, _relative(theirs[k], mine[k]))


@pytest.mark.slow
def test_ecos_runs_the_exported_ssp_of_a_cell_of_three_bays_like_the_jacobi_master(small_scenario, tmp_path):
    """The SSP of a track that repeats every three unequal bays ([cell]): 3 x 64 points, the same result."""
    if importlib.util.find_spec("ecospy") is None:
        pytest.skip("ecospy is not installed")
    import xarray as xr

    from railrough.orchestrator.app.runner import export_ssp, run

    scenario = tmp_path / "s.toml"
    scenario.write_text(small_scenario(seed=11, algorithm="jacobi").replace(
        "[run]", "[cell]\nbays = 3\nspacing_sd = 0.08\npad_sd = 0.15\nseed = 3\n\n[run]"))
    ssp = export_ssp(scenario, tmp_path / "system.ssp")
    assert run(ssp, tmp_path / "jacobi", backend="fmu", quiet=True, plots=False).finished
    with xr.open_dataset(tmp_path / "jacobi" / "results.nc") as ds:
        mine = ds["roughness"].values[1:].copy()
    roughness = [f"roughness[{i}]" for i in range(1, 3 * N + 1)]
    proc, rows = H.run_master(H.ECOS_CHILD, sys.executable, H.ssp_for_ecos(ssp, tmp_path / "ecos.ssp"), 3, STEP,
                              "store", roughness, timeout=300)
    assert proc.returncode == 0, f"{H.exit_text(proc.returncode)}\n{proc.stderr[-2000:]}"
    theirs = np.array(rows)
    assert theirs.shape == mine.shape == (3, 3 * N)
    assert not np.array_equal(mine[0], mine[2])
    for k in range(3):
        assert _relative(theirs[k], mine[k]) <= 1e-12, (k, _relative(theirs[k], mine[k]))


def test_ecos_applies_one_parameter_set_so_the_exported_names_are_made_one(ssp_and_jacobi, tmp_path):
    """ssp_for_ecos renames every component's ParameterSet alike and changes nothing else."""
    import zipfile

    ssp, _ = ssp_and_jacobi
    out = H.ssp_for_ecos(ssp, tmp_path / "ecos.ssp")
    with zipfile.ZipFile(ssp) as a, zipfile.ZipFile(out) as b:
        assert a.namelist() == b.namelist()
        for name in a.namelist():
            before, after = a.read(name), b.read(name)
            if name.endswith(".ssv"):
                assert f'name="{H.ECOS_PARAMETER_SET}"'.encode() in after
                assert before.replace(b'name="' + Path(name).stem.encode() + b'"',
                                      f'name="{H.ECOS_PARAMETER_SET}"'.encode(), 1) == after
            else:
                assert before == after, name


@pytest.mark.slow
def test_libcosim_runs_the_exported_ssp_in_its_own_process_and_exits_0(ssp_and_jacobi):
    if importlib.util.find_spec("libcosimpy") is None:
        pytest.skip("libcosimpy is not installed")
    ssp, mine = ssp_and_jacobi
    proc, rows = H.run_master(H.LIBCOSIM_CHILD, sys.executable, ssp, 3, STEP, "store", ROUGHNESS, timeout=300)
    assert proc.returncode == 0, f"{H.exit_text(proc.returncode)}\n{proc.stderr[-2000:]}"
    theirs = np.array(rows)
    assert theirs.shape == mine.shape
    for k in range(3):
        assert _relative(theirs[k], mine[k]) <= 1e-9, k


# ------------------------------------------------------------------ dask workers


@pytest.mark.slow
def test_dask_worker_processes_run_the_fmus_and_end_normally(fmus):
    proc, info = H.run_dask(sys.executable, list(fmus.values()), rounds=1, workers=2, timeout=600)
    assert proc.returncode == 0, f"{H.exit_text(proc.returncode)}\n{proc.stderr[-3000:]}"
    assert info["workers"] == 2 and info["fmu_runs"] == 8, info
    assert info["abnormal"] == [], info


# ------------------------------------------------------------------ a Python with fmpy, numpy and scipy only


def _version(name: str) -> str:
    from importlib import metadata

    return metadata.version(name)


@pytest.fixture(scope="module")
def bare_python(tmp_path_factory) -> Path:
    """A new virtual environment with fmpy, numpy and scipy (this environment's releases) and nothing else."""
    folder = tmp_path_factory.mktemp("fmpy_numpy_scipy") / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(folder)], check=True, timeout=300)
    python = folder / "bin" / "python"
    wanted = [f"{n}=={_version(n)}" for n in ("fmpy", "numpy", "scipy")]
    proc = subprocess.run([str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check", *wanted],
                          capture_output=True, text=True, timeout=900, cwd=folder)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return python


@pytest.mark.slow
def test_a_python_with_only_fmpy_numpy_and_scipy_runs_each_fmu_as_this_one_does(bare_python, fmus, tmp_path):
    env = H.clean_env()
    for absent in ("railrough", "pythonfmu"):
        proc = subprocess.run([str(bare_python), "-c", f"import {absent}"], capture_output=True, text=True,
                              env=env, cwd=tmp_path)
        assert proc.returncode == 1 and "ModuleNotFoundError" in proc.stderr, absent
    for name, fmu in fmus.items():
        theirs, mine = tmp_path / f"{name}.theirs.csv", tmp_path / f"{name}.mine.csv"
        proc = H.fmpy_simulate(bare_python, fmu, theirs, timeout=120, env=env, cwd=tmp_path)
        assert proc.returncode == 0, f"{name}: {H.exit_text(proc.returncode)}\n{proc.stderr[-2000:]}"
        # the same environment for both (BLAS threads, say, change the last digits of a factorisation)
        assert H.fmpy_simulate(sys.executable, fmu, mine, timeout=120, env=env, cwd=tmp_path).returncode == 0
        assert theirs.read_text() == mine.read_text(), name
        _default_experiment_means_this(name, _csv(theirs))


@pytest.mark.slow
def test_in_that_python_an_fmu_without_scipy_names_it(bare_python, fmus, tmp_path):
    """fmpy itself needs numpy, so there numpy cannot be missing; scipy is hidden from the FMU instead."""
    script = ("import sys\n"
              "sys.modules['scipy'] = None  # as if not installed\n"
              "from fmpy.cli import main\n"
              "sys.argv = ['fmpy', 'simulate', sys.argv[1]]\n"
              "main()\n")
    proc = subprocess.run([str(bare_python), "-c", script, str(fmus["ContactWear"].path)], capture_output=True,
                          text=True, env=H.clean_env(), cwd=tmp_path, timeout=120)
    assert proc.returncode != 0
    said = proc.stdout + proc.stderr
    assert "the ContactWear FMU needs the Python package scipy>=1.12 in the Python that loads it" in said, said
