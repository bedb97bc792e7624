"""Orchestrated runs: fmu backend == local backend, resume == uninterrupted, SSP round trip, adaptivity."""

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

SMALL_GRID = 64  # the small grid of the shared fixtures (tests/conftest.py)
from railrough.orchestrator.app.runner import export_ssp, resume, run
from railrough.orchestrator.app.scenario_system import system_from_scenario
from railrough.orchestrator.app.scenarios import ScenarioError
from railrough.orchestrator.app.system import read_system

N = SMALL_GRID
ARRAYS = ("passages", "block_size", "roughness", "wear", "rms", "band_level", "spectrum_level")



@pytest.fixture(scope="module")
def scenario_text(small_scenario):
    """The scenario of these tests (the small grid)."""
    return small_scenario(seed=11)


@pytest.fixture(scope="module")
def scenario(tmp_path_factory, scenario_text):
    path = tmp_path_factory.mktemp("scenario") / "small.toml"
    path.write_text(scenario_text)
    return path


def load(directory, arrays=ARRAYS):
    with xr.open_dataset(directory / "results.nc") as ds:
        return {k: ds[k].values.copy() for k in arrays}, dict(ds.attrs)


def assert_same(a, b):
    for k in ARRAYS:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.fixture(scope="module")
def reference(scenario, fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("fmu_gs")
    result = run(scenario, out, backend="fmu", fmu_dir=fmu_dir, quiet=True, plots=False)
    return out, result


def test_fmu_backend_equals_local_backend(reference, scenario, tmp_path):
    out, result = reference
    assert result.finished and result.blocks == 3 and result.passages == 30000.0
    local = run(scenario, tmp_path, backend="local", quiet=True, plots=False)
    assert local.finished
    a, attrs = load(out)
    b, _ = load(tmp_path)
    assert_same(a, b)
    assert a["roughness"].shape == (4, N)
    assert np.all(np.abs(a["roughness"].mean(axis=1)) < 1e-20)
    assert not np.array_equal(a["roughness"][0], a["roughness"][-1])  # it grows
    assert attrs["track.rail.density_kg_m3"] == 7850.0 and attrs["store.initial.kind"] == "random"
    assert json.loads(attrs["run_settings"])["run"]["algorithm"] == "gauss-seidel"


def test_gauss_seidel_block_is_store_track_contact_store(reference):
    """In Gauss-Seidel the store integrates exactly the wear recorded for the block, the contact's own response
    to the profile implicitly (``r_n' = (r_n - h (w_n - T_n r_n)) / (1 + h T_n)`` where ``Re T_n > 0``)."""
    out, _ = reference
    a, _ = load(out, ARRAYS + ("wear_relaxation_re", "wear_relaxation_im"))
    for k in range(1, 4):
        h, T = a["block_size"][k], a["wear_relaxation_re"][k] + 1j * a["wear_relaxation_im"][k]
        r = np.fft.rfft(a["roughness"][k - 1])
        w = np.fft.rfft(a["wear"][k])
        damped = np.concatenate([[False], T.real > 0])
        Tn = np.concatenate([[0.0], T])
        new = np.where(damped, (r - h * (w - Tn * r)) / (1 + h * Tn), r - h * w)
        new[0] = 0.0
        np.testing.assert_allclose(a["roughness"][k], np.fft.irfft(new, N), rtol=0, atol=1e-22)
        explicit = a["roughness"][k - 1] - h * a["wear"][k]
        assert np.max(np.abs(a["roughness"][k] - (explicit - explicit.mean()))) > 1e-10  # the implicit part counts


def test_jacobi_differs_and_matches_across_backends(scenario, fmu_dir, reference, tmp_path):
    a = run(scenario, tmp_path / "f", backend="fmu", fmu_dir=fmu_dir, quiet=True, plots=False,
            overrides={"algorithm": "jacobi"})
    b = run(scenario, tmp_path / "l", backend="local", quiet=True, plots=False, overrides={"algorithm": "jacobi"})
    assert a.finished and b.finished
    ja, _ = load(tmp_path / "f")
    jb, _ = load(tmp_path / "l")
    assert_same(ja, jb)
    gs, _ = load(reference[0])
    np.testing.assert_array_equal(ja["roughness"][1], gs["roughness"][1])  # same first block
    assert not np.array_equal(ja["roughness"][-1], gs["roughness"][-1])


@pytest.mark.parametrize("backend", ["local", "fmu"])
def test_interrupted_and_resumed_equals_uninterrupted(backend, scenario, fmu_dir, reference, tmp_path):
    first = run(scenario, tmp_path, backend=backend, fmu_dir=fmu_dir, quiet=True, plots=False, max_blocks=2)
    assert not first.finished and first.blocks == 2
    assert not (tmp_path / "results.nc").exists()
    done = resume(tmp_path, quiet=True, plots=False)
    assert done.finished and done.blocks == 3
    a, _ = load(tmp_path)
    b, _ = load(reference[0])
    assert_same(a, b)


@pytest.mark.slow
def test_resume_after_kill(scenario, fmu_dir, reference, tmp_path):
    """A run killed (SIGKILL) after its second checkpoint resumes to the uninterrupted result."""
    code = (
        "import sys, os, signal; sys.path[:0] = sys.argv[1:3]\n"
        "from railrough.orchestrator.cosim import checkpoints as m\n"
        "write = m.Checkpointer.write\n"
        "def killing(self, master, states):\n"
        "    path = write(self, master, states)\n"
        "    if master['block'] == 2: os.kill(os.getpid(), signal.SIGKILL)\n"
        "    return path\n"
        "m.Checkpointer.write = killing\n"
        "from railrough.orchestrator.app.runner import run\n"
        f"run({str(scenario)!r}, {str(tmp_path)!r}, backend='fmu', fmu_dir={str(fmu_dir)!r}, quiet=True, plots=False)\n"
    )
    import os
    here = os.path.dirname(__file__)
    proc = subprocess.run([sys.executable, "-c", code, here, os.getcwd()], capture_output=True, text=True)
    assert proc.returncode == -9, proc.stderr
    assert (tmp_path / "checkpoints" / "latest").read_text() == "00000002"
    done = resume(tmp_path, quiet=True, plots=False)
    assert done.finished
    a, _ = load(tmp_path)
    b, _ = load(reference[0])
    assert_same(a, b)


@pytest.mark.slow
def test_exported_ssp_runs_to_the_same_result(scenario, reference, tmp_path):
    ssp = export_ssp(scenario, tmp_path / "system.ssp")
    system = read_system(ssp, tmp_path / "x")
    assert {c.name for c in system.components} == {"store", "track", "contact", "vehicle", "wheelset"}
    # profile (to track and contact), forces, wear, the contact's own response (2 x N / 2), the vehicle's creepage
    # along the passage, the wheelset's gains (2 x N / 2); speed, load, 3 creepages; the wheelset's speed, load, creepage;
    # the contact's shortest wavelength to the store
    assert len(system.connections) == 7 * N + 11
    assert system.component("store").parameters["initial.seed"] == 11
    b, _ = load(reference[0])
    for backend in ("fmu", "local"):
        out = tmp_path / backend
        result = run(ssp, out, backend=backend, quiet=True, plots=False)
        assert result.finished
        a, _ = load(out)
        assert_same(a, b)


@pytest.mark.slow
def test_adaptive_blocks_limit_the_profile_change(scenario, reference, tmp_path):
    ref, _ = load(reference[0])
    # a third of the change of the first 10,000-passage block: a 20,000-passage block is too large
    limit = float(np.max(np.abs(ref["roughness"][1] - ref["roughness"][0]))) / 3
    result = run(scenario, tmp_path, backend="local", quiet=True, plots=True,
                 overrides={"adaptive": True, "max_change_m": limit, "block": 20000.0})
    assert result.finished and result.passages == 30000.0
    with xr.open_dataset(tmp_path / "results.nc") as ds:
        change = ds["max_change"].values[1:]
        sizes = ds["block_size"].values[1:]
    assert np.all(change <= 1.5 * limit)
    assert sizes.sum() == pytest.approx(30000.0, rel=1e-12)
    assert result.rejected_blocks >= 1  # the first 20000-passage block was too large
    assert 5 <= sizes.size <= 40
    assert (tmp_path / "profiles.png").stat().st_size > 1000 and (tmp_path / "spectra.png").exists()
    assert (tmp_path / "report.png").stat().st_size > 10_000
    assert (tmp_path / "summary.csv").read_text().count("\n") == sizes.size + 2


def test_adaptive_blocks_take_a_change_small_against_the_profile(scenario, reference, tmp_path):
    """run.max_relative_change: a block is taken whose change is within the absolute limit or within the
    fraction of the profile's largest height at its start, so a rough profile is not held to steps its
    absolute limit would make ever smaller."""
    ref, _ = load(reference[0])
    limit = float(np.max(np.abs(ref["roughness"][1] - ref["roughness"][0]))) / 20  # absolute alone: tiny blocks
    relative = 0.3 * float(np.max(np.abs(ref["roughness"][1] - ref["roughness"][0]))) / float(
        np.max(np.abs(ref["roughness"][0])))
    result = run(scenario, tmp_path, backend="local", quiet=True, plots=False,
                 overrides={"adaptive": True, "max_change_m": limit, "max_relative_change": relative,
                            "block": 20000.0})
    assert result.finished and result.passages == 30000.0
    with xr.open_dataset(tmp_path / "results.nc") as ds:
        change = ds["max_change"].values[1:]
        sizes = ds["block_size"].values[1:]
        heights = np.max(np.abs(ds["roughness"].values[:-1]), axis=1)
    allowed = np.maximum(limit, relative * heights)
    assert np.all(change <= 1.5 * allowed)
    assert np.all(change > 1.5 * limit)  # every block the relative limit's, none the absolute one's
    assert result.rejected_blocks >= 1 and 3 <= sizes.size <= 20
    assert sizes.sum() == pytest.approx(30000.0, rel=1e-12)


def test_a_relative_change_beyond_the_profile_is_refused(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[run]\nadaptive = true\nmax_relative_change = 1.5\n")
    with pytest.raises(ScenarioError) as info:
        system_from_scenario(bad)
    (said,) = info.value.problems
    assert "run.max_relative_change" in said and "1.5" in said and "[0, 1]" in said


def test_scenario_errors_are_listed(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[run]\nblock = -5\nalgorithm = 'newton'\n[rails]\nx = 1\n")
    with pytest.raises(ScenarioError) as info:
        system_from_scenario(bad)
    assert any("[rails]" in p for p in info.value.problems)
    bad.write_text("[run]\nblock = -5\nalgorithm = 'newton'\n")
    with pytest.raises(ScenarioError) as info:
        system_from_scenario(bad)
    assert len(info.value.problems) == 2


def test_invalid_parameter_value_fails_the_run_with_its_name(scenario, tmp_path, scenario_text):
    bad = tmp_path / "bad.toml"
    bad.write_text(scenario_text + "\n[pad]\nstiffness_N_m = -1.0\n")
    proc = subprocess.run([sys.executable, "-m", "railrough.orchestrator.cli", "run", str(bad), "--backend", "local",
                           "--out", str(tmp_path / "o"), "--quiet", "--no-plots"], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "pad.stiffness_N_m = -1.0" in proc.stdout


@pytest.mark.slow
def test_two_wheels_local_run(tmp_path, scenario_text):
    scen = tmp_path / "two.toml"
    scen.write_text(scenario_text.replace("[run]", "[operation]\nwheel_offsets_m = [0.0, 2.5]\n\n[run]")
                    .replace("passages = 30000", "passages = 20000"))
    result = run(scen, tmp_path / "o", backend="local", quiet=True, plots=False)
    assert result.finished
    with xr.open_dataset(tmp_path / "o" / "results.nc") as ds:
        assert ds.attrs["track.operation.wheel_offsets_m[2]"] == 2.5
        assert ds["roughness"].shape == (3, N)


@pytest.mark.slow
def test_build_fmus_command_with_wheel_offsets(tmp_path):
    from fmpy.validation import validate_fmu

    proc = subprocess.run([sys.executable, "-m", "railrough.orchestrator.cli", "build-fmus", "--out", str(tmp_path),
                           "--grid-points", "32", "--wheel-offsets", "0,2.5"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for name in ("RoughnessStore", "TrackDynamics", "ContactWear", "VehicleCreepage"):
        assert validate_fmu(str(tmp_path / f"{name}.fmu")) == []
    from fmpy import read_model_description
    md = read_model_description(str(tmp_path / "ContactWear.fmu"))
    names = {v.name for v in md.modelVariables}
    assert {"force[2,32]", "spin[2]", "operation.wheel_offsets_m[2]"} <= names and "force[3,1]" not in names
    proc = subprocess.run([sys.executable, "-m", "railrough.orchestrator.cli", "build-fmus", "--out", str(tmp_path / "x"),
                           "--wheels", "3"], capture_output=True, text=True)
    assert proc.returncode == 1 and "--wheel-offsets" in proc.stdout


def test_cli_default_run_local(tmp_path, capsys):
    """``railrough run`` without a scenario: Table 1 defaults, one wheel, smooth rail (shortened)."""
    from railrough.orchestrator.cli import main

    out = tmp_path / "default"
    code = main(["run", "--backend", "local", "--passages", "20000", "--out", str(out), "--no-plots", "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["finished"] and summary["blocks"] == 2
    with xr.open_dataset(out / "results.nc") as ds:
        assert ds.sizes["x"] == 600 and ds.attrs["vehicle.vehicle.speed_m_s"] == 40.0
        assert ds.attrs["contact.contact.model"] == "steady2d" and ds.attrs["store.initial.kind"] == "smooth"
        assert np.all(ds["roughness"].values[0] == 0.0) and ds["rms"].values[-1] > 0
        assert ds["block_size"].values[1] == 10000.0



def test_failure_in_a_block_keeps_the_completed_blocks(tmp_path, capsys, monkeypatch, scenario_text):
    from railrough.components.contact import wear
    from railrough.orchestrator.cli import main

    calls = {"n": 0, "probing": False}
    real, own_response = wear.passage_contact, wear.own_response

    def failing(*args, **kwargs):  # the third block's wear evaluation fails
        calls["n"] += 0 if calls["probing"] else 1
        if calls["n"] == 3:  # initialisation (block 1 has the same inputs), block 2, then block 3
            raise ValueError("creepage_long[1] = 5.0: outside the allowed range [-1, 1] (injected)")
        return real(*args, **kwargs)

    def probe(*args, **kwargs):  # the contact's own response (at initialisation) is not a block's wear
        calls["probing"] = True
        try:
            return own_response(*args, **kwargs)
        finally:
            calls["probing"] = False

    monkeypatch.setattr(wear, "passage_contact", failing)
    monkeypatch.setattr(wear, "own_response", probe)
    scen = tmp_path / "s.toml"
    scen.write_text(scenario_text)
    out = tmp_path / "o"
    code = main(["run", str(scen), "--backend", "local", "--out", str(out), "--quiet", "--no-plots"])
    text = capsys.readouterr().out
    assert code == 1 and "railrough run: failed: contact" in text and "creepage_long[1] = 5.0" in text
    with xr.open_dataset(out / "results.nc") as ds:
        assert ds.sizes["block"] == 3  # initial state and the two blocks before the failure
        assert "failed after block 2" in json.loads(ds.attrs["run_settings"])["status"]


def test_a_bad_timetable_stops_the_run_before_anything_is_built(tmp_path, capsys, scenario_text):
    from railrough.orchestrator.cli import main

    table = tmp_path / "timetable.csv"
    table.write_text("passages,creepage_long[1],creepage_lat[1],spin[1]\n0,0.001,0,0\n15000,5.0,0,0\n")
    scen = tmp_path / "s.toml"
    scen.write_text(scenario_text + f"\n[run.traffic]\ntimetable = {str(table)!r}\n")
    code = main(["run", str(scen), "--backend", "fmu", "--out", str(tmp_path / "o"), "--quiet", "--no-plots"])
    text = capsys.readouterr().out
    assert code == 1 and text == (f"railrough run: {scen}: run.traffic.timetable = {str(table)!r}: line 3, column 2: "
                                  "creepage_long[1] = 5.0: outside the allowed range [-1, 1]\n")
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_cli_relative_paths_export_stop_and_resume(tmp_path, monkeypatch, capsys, scenario_text):
    from railrough.orchestrator.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(scenario_text)
    assert main(["export-ssp", "s.toml", "--out", "s.ssp"]) == 0
    assert main(["run", "s.ssp", "--out", "r", "--quiet", "--no-plots", "--stop-after", "1"]) == 0
    assert not (tmp_path / "r" / "results.nc").exists()
    assert main(["run", "--resume", "r", "--quiet", "--no-plots"]) == 0
    assert main(["run", "s.toml", "--out", "l", "--backend", "local", "--quiet", "--no-plots"]) == 0
    a, _ = load(tmp_path / "r")
    b, _ = load(tmp_path / "l")
    assert_same(a, b)


@pytest.mark.slow
def test_resume_from_an_older_checkpoint(scenario, tmp_path):
    """Checkpoints every 2 blocks, interrupted after 3 of 4: block 3 is recomputed identically."""
    overrides = {"checkpoint_every": 2, "block": 7500.0}
    whole = run(scenario, tmp_path / "u", backend="local", quiet=True, plots=False, overrides=overrides)
    assert whole.finished and whole.blocks == 4
    first = run(scenario, tmp_path / "i", backend="local", quiet=True, plots=False, max_blocks=3,
                overrides=overrides)
    assert first.blocks == 3 and not first.finished
    assert (tmp_path / "i" / "checkpoints" / "latest").read_text() == "00000002"
    done = resume(tmp_path / "i", quiet=True, plots=False)
    assert done.finished
    a, _ = load(tmp_path / "i")
    b, _ = load(tmp_path / "u")
    assert_same(a, b)
