"""What a new user meets on the command line: one voice, options named as given, resume that says what it does,
a closing summary, notices that fit their cause."""

import json
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr

from railrough.orchestrator.cli import main


def _roughness(out):
    with xr.open_dataset(out / "results.nc") as ds:
        return ds["roughness"].values[-1].copy(), ds["passages"].values.copy()


@pytest.fixture
def scenario(small_scenario, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(small_scenario(seed=5, passages=30000, block=10000))
    return path


def test_a_negative_value_gets_the_range_message_naming_the_option(capsys):
    assert main(["run", "--passages", "-1e5", "--backend", "local"]) == 1
    assert capsys.readouterr().out == "railrough run: --passages = -100000.0: outside the allowed range (0, 1e12]\n"
    assert main(["contact", "--normal-force", "-1e5"]) == 2
    assert capsys.readouterr().out == ("railrough contact: --normal-force = -100000.0: outside the allowed range "
                                       "(0, inf), finite\n")


def test_a_sweep_file_given_to_run_points_to_sweep(tmp_path, capsys):
    sweep = tmp_path / "s.toml"
    sweep.write_text('[sweep.keys]\n"operation.speed_m_s" = [20.0, 40.0]\n')
    assert main(["run", str(sweep), "--out", str(tmp_path / "o")]) == 1
    assert capsys.readouterr().out == f"railrough run: {sweep}: a sweep file; run it with: railrough sweep {sweep}\n"
    assert not (tmp_path / "o").exists()


def test_contact_warns_of_saturation_as_validate_does(tmp_path, capsys):
    assert main(["contact", "--normal-force", "1e5", "--creepage-long", "0.5"]) == 0
    err = capsys.readouterr().err
    scenario = tmp_path / "s.toml"
    scenario.write_text("[contact]\ncreepage_long = 0.5\n")
    assert main(["validate", str(scenario)]) == 0
    said = capsys.readouterr().out.splitlines()[0]
    assert err.startswith("railrough contact: warning: --creepage-long = 0.5: beyond saturation (the whole patch "
                          "slides from |xi| = 0.0033 at 100000 N, Carter)")
    assert said.startswith(f"railrough validate: {scenario}: warning: contact.creepage_long = 0.5: beyond "
                           "saturation (the whole patch slides from |xi| = 0.0033 at the static load, Carter)")
    assert err.split("Carter)")[1] == said.split("Carter)")[1] + "\n"


def test_fmus_of_another_structure_are_refused_in_one_line_with_the_rebuild(fmu_dir, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", "--fmus", str(fmu_dir), "--out", str(out), "--quiet"]) == 1  # Table 1: 600 points
    assert capsys.readouterr().out == (
        f"railrough run: --fmus {fmu_dir}: RoughnessStore.fmu was built for 64 grid points and 1 wheel, the "
        f"scenario has 600 grid points and 1 wheel; rebuild them with: railrough build-fmus --out {fmu_dir} "
        "--grid-points 600 --wheel-offsets 0 (or leave out --fmus: the FMUs of each structure are built once into "
        "the cache)\n")
    assert not out.exists()


def test_a_run_ends_with_a_short_summary_and_the_json_on_request(scenario, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", str(scenario), "--out", str(out), "--backend", "local"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("railrough run: finished: 30,000 passages in 3 blocks, ")
    assert lines[1].startswith("railrough run: final state: rms roughness ") and " µm; worst band " in lines[1]
    assert "dB under the ISO 3095 limit" in lines[1] or "dB above the ISO 3095 limit" in lines[1]
    assert lines[2] == (f"railrough run: wrote in {out}: results.nc, summary.csv, report.png, profiles.png, "
                        "spectra.png")
    assert len(lines) == 3
    assert main(["run", str(scenario), "--out", str(out), "--backend", "local", "--json", "--no-plots"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["finished"] and data["blocks"] == 3 and data["files"] == [str(out / "results.nc"),
                                                                          str(out / "summary.csv")]


def test_resume_of_a_finished_run_says_so_and_continues_it_with_passages(scenario, small_scenario, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", str(scenario), "--out", str(out), "--backend", "local", "--quiet", "--no-plots"]) == 0
    before = (out / "results.nc").read_bytes()
    assert main(["run", "--resume", str(out)]) == 0
    assert capsys.readouterr().out == (f"railrough run: --resume {out}: the run finished at 30,000 passages; "
                                       "nothing to resume (give --passages with a larger total to continue it)\n")
    assert (out / "results.nc").read_bytes() == before
    assert main(["run", "--resume", str(out), "--passages", "50000", "--no-plots"]) == 0
    captured = capsys.readouterr()
    assert "railrough run: continuing from block 3 (30000 passages) to 50000 passages" in captured.err
    assert captured.out.startswith("railrough run: finished: 50,000 passages in 5 blocks")
    whole = tmp_path / "whole.toml"
    whole.write_text(small_scenario(seed=5, passages=50000, block=10000))
    assert main(["run", str(whole), "--out", str(tmp_path / "w"), "--backend", "local", "--quiet", "--no-plots"]) == 0
    got, passages = _roughness(out)
    expected, expected_passages = _roughness(tmp_path / "w")
    np.testing.assert_array_equal(got, expected)  # continued to the new total: the run of that total, bit for bit
    np.testing.assert_array_equal(passages, expected_passages)
    assert main(["run", "--resume", str(out), "--passages", "40000"]) == 1
    assert capsys.readouterr().out.startswith("railrough run: --passages 40000: not more than the 50000 passages "
                                              "of the run's latest checkpoint (block 5)")


def test_options_a_resume_cannot_honour_are_refused_by_name(scenario, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", str(scenario), "--out", str(out), "--backend", "local", "--quiet", "--no-plots",
                 "--stop-after", "1"]) == 0
    for extra, named in ((["--block", "5000"], "--block"), ([str(scenario)], str(scenario)),
                         (["--backend", "fmu", "--out", "x"], "--out, --backend")):
        assert main(["run", "--resume", str(out), *extra]) == 2
        assert capsys.readouterr().out == (f"railrough run: --resume continues the run in {out} as it was set up; it "
                                           f"takes none of {named} (start a new run with them; --passages continues "
                                           "a finished run)\n")
    assert json.loads((out / "run.json").read_text())["blocks"] == 1  # nothing ran


def test_a_resume_without_a_checkpoint_says_it_starts_from_the_beginning(scenario, tmp_path, capsys):
    import shutil

    out = tmp_path / "o"
    assert main(["run", str(scenario), "--out", str(out), "--backend", "local", "--quiet", "--no-plots",
                 "--stop-after", "2"]) == 0
    shutil.rmtree(out / "checkpoints")
    assert main(["run", "--resume", str(out), "--no-plots"]) == 0
    captured = capsys.readouterr()
    assert "railrough run: no checkpoint in the run's folder: the run starts again from its beginning" in captured.err
    assert captured.out.startswith("railrough run: finished: 30,000 passages in 3 blocks")


def test_a_second_signal_says_how_to_continue_and_leaves_nothing_half_written(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "results.nc.tmp").write_bytes(b"half")
    (out / "checkpoints").mkdir()
    (out / "checkpoints" / ".00000003.tmp").mkdir()
    code = textwrap.dedent(f"""
        import os, signal, time
        from pathlib import Path
        from railrough.orchestrator.app.guards import remove_partial, stop_signals
        from railrough.orchestrator.app.progress import speak_as
        out = Path({str(out)!r})
        speak_as("run")
        with stop_signals("continue with: railrough run --resume " + str(out), lambda: remove_partial(out)):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5)
        """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130
    assert proc.stderr.splitlines() == [
        "railrough run: SIGINT: stopping after the current block (again to stop at once)",
        f"railrough run: SIGINT again: stopping now; continue with: railrough run --resume {out}"]
    assert sorted(p.name for p in out.rglob("*")) == ["checkpoints"]


@pytest.mark.slow
def test_a_sweep_stopped_by_a_signal_says_how_to_resume(small_scenario, tmp_path):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(textwrap.dedent("""
        [base.numerics]
        grid_points = 64
        min_wavelength_m = 0.0193548
        [base.run]
        passages = 1e7
        block = 100.0
        checkpoint_every = 50
        [base.run.initial]
        kind = "random"
        seed = 9
        level_offset_dB = -60.0
        [sweep.keys]
        "operation.speed_m_s" = [30.0, 40.0]
        """))
    out = tmp_path / "o"
    # started with SIGINT ignored, as a shell starts a job in its background (and as a suite's earlier tests had
    # left this process: the sweep then never stopped): the sweep must stop on it all the same
    proc = subprocess.Popen([sys.executable, "-m", "railrough.orchestrator.cli", "sweep", str(sweep), "--out", str(out),
                             "--workers", "1", "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        deadline = 120
        import time

        start = time.monotonic()
        while not list(out.glob("case_*/checkpoints/latest")) and time.monotonic() - start < deadline:
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        try:
            stdout, stderr = proc.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            proc.kill()
            stdout, stderr = proc.communicate()
            raise AssertionError(f"the sweep did not stop within 120 s of SIGINT:\n{stdout}\n{stderr}")
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stdout + stderr
    assert "Traceback" not in stderr
    assert f"continue with: railrough sweep {sweep} --out {out} --resume" in stderr
    assert stderr.strip().splitlines()[-1].startswith("railrough sweep: interrupted: ")


@pytest.mark.slow
def test_a_port_another_cluster_holds_is_no_warning_of_dask_s(tmp_path, capfd, recwarn):
    import socket

    sweep = tmp_path / "sweep.toml"
    sweep.write_text('[base.numerics]\ngrid_points = 64\nmin_wavelength_m = 0.0193548\n[base.run]\npassages = 2000.0\n'
                     'block = 1000.0\n[sweep.keys]\n"operation.speed_m_s" = [30.0]\n')
    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", 8787))  # what another dask cluster's dashboard holds
        holder.listen()
    except OSError:
        pass  # held already: the same for the sweep
    try:
        assert main(["sweep", str(sweep), "--out", str(tmp_path / "o"), "--workers", "1", "--quiet"]) == 0
    finally:
        holder.close()
    captured = capfd.readouterr()
    assert "already in use" not in captured.out + captured.err and "warn" not in captured.err.lower()
    assert not [w for w in recwarn if "already in use" in str(w.message)]


def _folder_bytes(folder):
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def test_a_run_folder_is_bounded_in_the_blocks_run(small_scenario, tmp_path):
    """With run.record_blocks = 10: 40 and 160 blocks keep 11 records each; the folders are as large."""
    from railrough.orchestrator.app.runner import run

    sizes = {}
    for blocks in (40, 160):
        scen = tmp_path / f"s{blocks}.toml"
        scen.write_text(small_scenario(seed=2, passages=blocks * 250.0, block=250.0, record_blocks=10))
        out = tmp_path / f"o{blocks}"
        assert run(scen, out, backend="local", quiet=True, plots=False).finished
        with xr.open_dataset(out / "results.nc") as ds:
            assert ds["block"].values.tolist() == list(range(0, blocks + 1, blocks // 10))
            assert ds["passages"].values.tolist() == [250.0 * b for b in range(0, blocks + 1, blocks // 10)]
            assert ds["block"].attrs == {"units": "1", "long_name": "block number (0: the initial state)"}
        assert (out / "summary.csv").read_text().count("\n") == 12
        sizes[blocks] = _folder_bytes(out) - _folder_bytes(out / "checkpoints")
    assert abs(sizes[160] - sizes[40]) < 0.02 * sizes[40], sizes


class _StopAfter:
    """The stop signals of a run, asked to stop after ``blocks`` blocks (as a Ctrl-C between blocks would)."""

    def __init__(self, blocks):
        self.blocks, self.calls, self.requested = blocks, 0, None

    def __call__(self):
        self.calls += 1
        if self.calls > self.blocks:
            self.requested = "SIGINT"
        return self.requested is not None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return None


def test_an_interrupted_run_with_a_record_budget_ends_with_the_state_it_reached_and_resumes_bit_for_bit(
        small_scenario, tmp_path, monkeypatch):
    from railrough.orchestrator.app import runner
    from railrough.orchestrator.app.runner import resume, run

    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=2, passages=40 * 250.0, block=250.0, record_blocks=4))
    whole = tmp_path / "whole"
    assert run(scen, whole, backend="local", quiet=True, plots=False).finished
    out = tmp_path / "o"
    with monkeypatch.context() as m:
        m.setattr(runner, "stop_signals", lambda *a, **k: _StopAfter(13))
        assert run(scen, out, backend="local", quiet=True, plots=False).interrupted == "SIGINT"
    with xr.open_dataset(out / "results.nc") as ds:
        assert ds["block"].values.tolist() == [0, 10, 13]  # the kept block and the one the run reached
    assert resume(out, quiet=True, plots=False).finished
    with xr.open_dataset(out / "results.nc") as a, xr.open_dataset(whole / "results.nc") as b:
        assert a["block"].values.tolist() == [0, 10, 20, 30, 40]
        for name in ("roughness", "wear", "band_level", "passages", "block"):
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert (out / "records.bin").read_bytes() == (whole / "records.bin").read_bytes()
