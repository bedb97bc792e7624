"""A run under signals, a second run, a hanging component, bad folders: clean stops, never a crash."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

SMALL_GRID = 64  # the small grid of the shared fixtures (tests/conftest.py)
from railrough.orchestrator.cosim.guards import RunError
from railrough.orchestrator.app.runner import resume, run

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"



def _cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "railrough.orchestrator.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def _wait_for_rows(out: Path, rows: int, proc, timeout: float = 120.0) -> None:
    """Until the run has recorded ``rows`` blocks (its records.bin), or fail."""
    width = None
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        header = out / "records.json"
        if header.exists() and width is None:
            width = sum(json.loads(header.read_text())["fields"].values())
        if width and (out / "records.bin").exists() and (out / "records.bin").stat().st_size >= 8 * width * rows:
            return
        time.sleep(0.05)
    raise AssertionError("the run did not start stepping")


def _roughness(out: Path) -> np.ndarray:
    with xr.open_dataset(out / "results.nc") as ds:
        return ds["roughness"].values.copy()


@pytest.fixture(scope="module")
def long_scenario(small_scenario, tmp_path_factory):
    path = tmp_path_factory.mktemp("long") / "long.toml"
    path.write_text(small_scenario(seed=9, passages=100_000, block=100, checkpoint_every=0,
                                   checkpoint_seconds=3600.0))
    return path


@pytest.fixture(scope="module")
def uninterrupted(long_scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    assert run(long_scenario, out, backend="local", quiet=True, plots=False).finished
    return _roughness(out)


def test_sigint_stops_after_the_block_checkpoints_and_resumes_to_the_whole_run(fmu_dir, long_scenario, uninterrupted,
                                                                              tmp_path):
    out = tmp_path / "o"
    proc = _cli("run", str(long_scenario), "--out", str(out), "--fmus", str(fmu_dir),
                "--no-plots", "--quiet")
    _wait_for_rows(out, 100, proc)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stdout + stderr
    assert "Traceback" not in stderr and "Segmentation" not in stderr
    assert "SIGINT: stopping after the current block" in stderr
    assert f"continue with: railrough run --resume {out}" in stdout
    latest = (out / "checkpoints" / "latest").read_text()
    assert not [p for p in (out / "checkpoints").iterdir() if p.name.startswith(".")]
    with xr.open_dataset(out / "results.nc") as ds:
        blocks = int(ds["block"].values[-1])  # the block the run reached (its record, kept or not, ends them)
        assert "interrupted after block" in json.loads(ds.attrs["run_settings"])["status"]
    assert int(latest) == blocks and 100 <= blocks < 1000
    done = resume(out, quiet=True, plots=False)
    assert done.finished
    np.testing.assert_array_equal(_roughness(out), uninterrupted)


def test_sigterm_stops_a_local_run_and_a_second_signal_ends_it_at_once(long_scenario, tmp_path):
    out = tmp_path / "term"
    proc = _cli("run", str(long_scenario), "--out", str(out), "--backend", "local", "--no-plots", "--quiet")
    _wait_for_rows(out, 50, proc)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in stderr and "interrupted (SIGTERM)" in stdout
    out2 = tmp_path / "twice"
    proc = _cli("run", str(long_scenario), "--out", str(out2), "--backend", "local", "--no-plots", "--quiet")
    _wait_for_rows(out2, 50, proc)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "Traceback" not in stderr


def test_a_second_run_on_the_same_folder_is_refused_and_a_killed_run_leaves_no_lock(long_scenario, tmp_path):
    out = tmp_path / "shared"
    proc = _cli("run", str(long_scenario), "--out", str(out), "--backend", "local", "--no-plots", "--quiet")
    try:
        _wait_for_rows(out, 20, proc)
        with pytest.raises(RunError, match=rf"in use by another railrough run \(process {proc.pid}\)"):
            run(long_scenario, out, backend="local", quiet=True, plots=False)
        with pytest.raises(RunError, match="in use by another railrough run"):
            resume(out, quiet=True, plots=False)
    finally:
        proc.kill()
        proc.communicate()
    assert proc.returncode == -9
    again = run(long_scenario, out, backend="local", quiet=True, plots=False, max_blocks=2)
    assert again.blocks == 2


def test_a_hanging_component_ends_the_run_keeping_the_completed_blocks(small_scenario, tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=3, passages=50_000, block=10_000, step_timeout_s=1.0))
    out = tmp_path / "hang"
    code = ("import sys, time\n"
            "from railrough.fmus import roughness_store as rs\n"
            "advance = rs.RoughnessStore.advance\n"
            "def hanging(self, t, h):\n"
            "    if t >= 20000: time.sleep(600)\n"
            "    return advance(self, t, h)\n"
            "rs.RoughnessStore.advance = hanging\n"
            "from railrough.orchestrator.cli import main\n"
            f"sys.exit(main(['run', {str(scen)!r}, '--out', {str(out)!r}, '--backend', 'local', '--quiet', "
            "'--no-plots']))\n")
    start = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1 and time.monotonic() - start < 120
    assert "store (fmi2DoStep) did not finish block 3 within 1 s (run.step_timeout_s)" in proc.stderr
    assert f"railrough run --resume {out}" in proc.stderr and "Traceback" not in proc.stderr
    with xr.open_dataset(out / "results.nc") as ds:
        assert ds.sizes["block"] == 3  # the initial state and the two blocks before the hang
    assert resume(out, quiet=True, plots=False).finished
    whole = run(scen, tmp_path / "whole", backend="local", quiet=True, plots=False)
    assert whole.finished
    np.testing.assert_array_equal(_roughness(out), _roughness(tmp_path / "whole"))


@pytest.mark.parametrize("argv, message", [
    (["run", "--out", "{file}/x", "--backend", "local"], "railrough run: --out {file}/x: {file} is a file, not a folder"),
    (["run", "--resume", "{empty}"], "railrough run: --resume {empty}: holds no railrough run (no run.json); start "
                                     "one with railrough run --out {empty}"),
    (["run", "--resume", "{file}"], "railrough run: --resume {file}: a file, not a folder"),
    (["validate", "{ssp}"], "railrough validate: {ssp}: an archive, not a scenario TOML file (railrough run takes "
                            "an .ssp)"),
    (["paper", "fig1", "--out", "{file}/p"], "railrough paper: --out {file}/p: {file} is a file, not a folder"),
    (["export-ssp", "--out", "{file}/s.ssp"], "railrough export-ssp: --out {file}/s.ssp: {file} is a file, not a "
                                              "folder"),
    (["export-ssp", "--out", "{file}"], "railrough export-ssp: --out {file}: a file that is not an SSP archive; it "
                                        "is left as it is: give another name, or remove it first"),
    (["run", "{missing}"], "railrough run: {missing}: cannot be read: No such file or directory"),
] + [([*command, "--out", "{file}"], f"railrough {command[0]}: --out {{file}}: a file, not a folder")
     for command in (["run", "--backend", "local"], ["paper", "fig1"], ["build-fmus"], ["decay"],
                     ["study", "speed-spread"], ["sweep", "{sweep}"])])
def test_bad_paths_get_one_line_naming_them(tmp_path, capsys, argv, message):
    """Each says what the user typed, as typed, and the same of an --out that is a file, whatever the command."""
    from railrough.orchestrator.cli import main

    names = {"file": tmp_path / "afile", "empty": tmp_path / "empty", "ssp": tmp_path / "s.ssp",
             "missing": tmp_path / "missing.toml", "sweep": tmp_path / "sweep.toml"}
    names["file"].write_text("x")
    names["empty"].mkdir()
    names["ssp"].write_bytes(b"PK")
    names["sweep"].write_text('[sweep.keys]\n"run.passages" = [1000.0]\n')
    argv = [a.format(**names) for a in argv]
    assert main(argv) == 1
    out, err = capsys.readouterr()
    lines = [line for line in (out + err).splitlines() if line.strip()]
    assert lines == [message.format(**names)]
    assert names["file"].read_text() == "x"


def test_an_out_folder_that_takes_no_files_is_named_as_given(tmp_path, capsys):
    from railrough.orchestrator.cli import main

    assert main(["export-ssp", "--out", "/proc/x.ssp"]) == 1
    assert capsys.readouterr().out == ("railrough export-ssp: --out /proc/x.ssp: cannot write in the folder /proc: "
                                       "it takes no new files\n")


def test_an_unwritable_folder_is_refused(tmp_path):
    if os.geteuid() == 0:
        target = Path("/proc/railrough-out")  # not even root can create a folder in /proc
    else:
        target = tmp_path / "ro"
        target.mkdir()
        target.chmod(0o500)
    with pytest.raises(RunError, match=str(target)):
        run(None, target, backend="local", quiet=True)


def test_a_damaged_checkpoint_is_refused_not_trusted(small_scenario, tmp_path, capsys):
    from railrough.orchestrator.cli import main

    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=4))
    out = tmp_path / "o"
    assert not run(scen, out, backend="local", quiet=True, plots=False, max_blocks=2).finished
    state = out / "checkpoints" / (out / "checkpoints" / "latest").read_text() / "store.state"
    data = bytearray(state.read_bytes())
    data[len(data) // 2] ^= 0x01  # one bit
    state.write_bytes(bytes(data))
    assert main(["run", "--resume", str(out), "--quiet", "--no-plots"]) == 1
    line = capsys.readouterr().out.strip()
    assert "store.state: checksum mismatch, the checkpoint is damaged" in line and "\n" not in line
