"""Faults: a component that fails, raises, hangs or dies stops the run cleanly, and the run resumes.

FaultVehicle (tests/fault_fmu: C, FMI 2.0 Co-Simulation, no FMU state) stands in for the vehicle with
constant outputs and injects one fault in its first step from 20,000 passages of a run of 40,000 in blocks
of 10,000 with a checkpoint after every block: the two blocks before the fault complete.  With
``fault.marker`` the fault is transient (the FMU creates the file as it faults), so that
``railrough run --resume`` gets past it; the resumed result must then equal, bit for bit, the run with the
fault off.  Faults that could take the test process down (fatal, hang, crash, kill) run the CLI in a
subprocess.  FaultVehicle reports any call FMI 2.0 forbids after a fault on stderr ("protocol violation")
and aborts on any call after fmi2Fatal, so a clean exit also shows the master's conduct after the fault.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from fault_fmu.build import KINDS
from railrough.orchestrator.app.slaves import SlaveError
from railrough.orchestrator.cosim.records import RecordLog
from railrough.orchestrator.app.runner import resume, run

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"

BLOCK, BLOCKS, AT = 10000.0, 4, 20000.0
DONE = 2  # blocks completed before the fault
ARRAYS = ("passages", "block_size", "roughness", "wear", "creepage_long", "speed_m_s")
CACHE = Path(tempfile.mkdtemp(prefix="railrough_faults_operators_"))


def scenario(small_scenario, folder: Path, fmu: Path, kind: str, marker: Path | None = None, **run_settings) -> Path:
    """The small scenario with FaultVehicle as the vehicle, injecting ``kind`` at 20,000 passages."""
    params = {"fault.kind": KINDS[kind], "fault.at_passages": AT, "vehicle.creepage_long": 0.003,
              "vehicle.speed_m_s": 40.0}
    if marker is not None:
        params["fault.marker"] = str(marker)
    run_settings.setdefault("operator_cache", str(CACHE))  # the track's operator is built once for all runs
    text = small_scenario(seed=17, passages=BLOCKS * BLOCK, block=BLOCK, **run_settings)
    text += f"\n[run.components.vehicle]\nfmu = {json.dumps(str(fmu))}\n[run.components.vehicle.parameters]\n"
    text += "".join(f'"{k}" = {json.dumps(v)}\n' for k, v in params.items())
    path = folder / f"{kind}.toml"
    path.write_text(text)
    return path


def load(out: Path) -> tuple[dict[str, np.ndarray], str]:
    with xr.open_dataset(out / "results.nc") as ds:
        return {k: ds[k].values.copy() for k in ARRAYS}, json.loads(ds.attrs["run_settings"])["status"]


def cli(*args, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "railrough.orchestrator.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def fmu(fault_fmu):
    try:
        return fault_fmu
    except RuntimeError as exc:
        if "no C compiler" in str(exc):
            pytest.skip("no C compiler: FaultVehicle cannot be built")
        raise


@pytest.fixture(scope="module")
def reference(fmu, tmp_path_factory, small_scenario):
    """The same scenario with the fault off, uninterrupted."""
    folder = tmp_path_factory.mktemp("fault_none")
    result = run(scenario(small_scenario, folder, fmu, "none"), folder / "out", backend="local", quiet=True, plots=False)
    assert result.finished and result.blocks == BLOCKS
    return load(folder / "out")[0]


def assert_kept_completed_blocks(out: Path, reference, status: str) -> None:
    """results.nc holds the initial state and the blocks before the fault, as the uninterrupted run has them."""
    r, got = load(out)
    assert got.startswith(status), got
    np.testing.assert_array_equal(r["passages"], [0.0, 10000.0, 20000.0][:DONE + 1])
    for k in ARRAYS:
        np.testing.assert_array_equal(r[k], reference[k][:DONE + 1], err_msg=k)


def assert_resumes_to_reference(out: Path, reference) -> None:
    done = resume(out, quiet=True, plots=False)
    assert done.finished and done.blocks == BLOCKS
    r, status = load(out)
    assert status == "finished"
    for k in ARRAYS:
        np.testing.assert_array_equal(r[k], reference[k], err_msg=k)


def fault_message(kind: str) -> str:
    return (f"vehicle: fmi2DoStep returned {kind}: vehicle: injected fault: {kind} in fmi2DoStep at 20000 "
            f"passages (fault.kind = {KINDS[kind]})")


def test_the_fault_fmu_validates_and_stands_in_for_the_vehicle(fmu, reference):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu)) == []
    np.testing.assert_array_equal(reference["creepage_long"][1:, 0], 0.003)
    np.testing.assert_array_equal(reference["speed_m_s"][1:], 40.0)
    assert not np.array_equal(reference["roughness"][0], reference["roughness"][-1])  # it grows


@pytest.mark.parametrize("kind", ["discard", "error"])
def test_a_failed_step_stops_the_run_with_the_fmu_message_and_resumes(kind, fmu, reference, tmp_path, capfd, small_scenario):
    marker = tmp_path / "fault.marker"
    out = tmp_path / "out"
    with pytest.raises(SlaveError) as err:
        run(scenario(small_scenario, tmp_path, fmu, kind, marker), out, backend="local", quiet=True, plots=False)
    assert str(err.value) == fault_message(kind)
    assert (err.value.instance, err.value.status) == ("vehicle", kind)
    assert err.value.partial.blocks == DONE and err.value.partial.passages == AT
    assert marker.exists()
    assert_kept_completed_blocks(out, reference, f"failed after block {DONE} ({AT:,.0f} passages): {fault_message(kind)}")
    assert (out / "checkpoints" / "latest").read_text() == f"{DONE:08d}"
    # FMI 2.0: after fmi2Discard fmi2Terminate is allowed, after fmi2Error only fmi2FreeInstance
    assert "protocol violation" not in capfd.readouterr().err
    assert_resumes_to_reference(out, reference)
    assert "protocol violation" not in capfd.readouterr().err


def test_a_permanent_fault_stops_the_resumed_run_again_at_the_same_block(fmu, reference, tmp_path, small_scenario):
    """Without a marker the fault is met again: the resume replays to the checkpoint and fails at the same step."""
    out = tmp_path / "out"
    with pytest.raises(SlaveError) as err:
        run(scenario(small_scenario, tmp_path, fmu, "discard"), out, backend="local", quiet=True, plots=False)
    assert str(err.value) == fault_message("discard")
    with pytest.raises(SlaveError) as again:
        resume(out, quiet=True, plots=False)
    assert str(again.value) == fault_message("discard") and again.value.partial.blocks == DONE
    assert_kept_completed_blocks(out, reference, f"failed after block {DONE} ({AT:,.0f} passages): {fault_message('discard')}")


def test_a_fault_before_the_first_checkpoint_resumes_from_the_start(fmu, reference, tmp_path, small_scenario):
    """Checkpoints by time (run.checkpoint_every = 0, every 60 s): a short run fails before its first one.
    No checkpoint is written at the failure (the slaves have stepped into the failed block); the resume
    starts again from the initial state."""
    out = tmp_path / "out"
    with pytest.raises(SlaveError) as err:
        run(scenario(small_scenario, tmp_path, fmu, "error", tmp_path / "fault.marker", checkpoint_every=0), out,
            backend="local", quiet=True, plots=False)
    assert str(err.value) == fault_message("error")
    assert not (out / "checkpoints" / "latest").exists()
    assert_kept_completed_blocks(out, reference, f"failed after block {DONE} ({AT:,.0f} passages): {fault_message('error')}")
    assert_resumes_to_reference(out, reference)


def test_fatal_stops_the_run_and_no_call_follows(fmu, reference, tmp_path, small_scenario):
    out = tmp_path / "out"
    proc = cli("run", scenario(small_scenario, tmp_path, fmu, "fatal", tmp_path / "fault.marker"), "--out", out,
               "--backend", "local", "--quiet", "--no-plots")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert lines == [f"railrough run: failed: {fault_message('fatal')}",
                     f"railrough run: the {DONE} blocks completed (20,000 passages) are in {out / 'results.nc'}"]
    # FaultVehicle aborts on any call after fmi2Fatal (even fmi2FreeInstance): exit 1 shows there was none
    assert "after fmi2Fatal" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert_kept_completed_blocks(out, reference, f"failed after block {DONE} ({AT:,.0f} passages): {fault_message('fatal')}")
    assert_resumes_to_reference(out, reference)


def test_a_hanging_step_is_ended_by_the_step_timeout_and_resumes(fmu, reference, tmp_path, small_scenario):
    out = tmp_path / "out"
    source = scenario(small_scenario, tmp_path, fmu, "hang", tmp_path / "fault.marker", step_timeout_s=2.0)
    start = time.monotonic()
    proc = cli("run", source, "--out", out, "--backend", "local", "--quiet", "--no-plots")
    assert time.monotonic() - start < 40
    assert proc.returncode == 1, proc.stdout + proc.stderr
    status = (f"stopped: vehicle (fmi2DoStep) did not finish block {DONE + 1} within 2 s (run.step_timeout_s); "
              f"it logged: vehicle: injected fault: hang in fmi2DoStep at 20000 passages (fault.kind = 4)")
    assert (f"railrough run: {status}; the {DONE} blocks completed are in {out / 'results.nc'}; "
            f"continue with: railrough run --resume {out}") in proc.stderr.splitlines()
    assert "Traceback" not in proc.stderr
    assert_kept_completed_blocks(out, reference, status)
    # the resumed run keeps the 2 s step timeout: in a subprocess, so that a slow block cannot end this one
    proc = cli("run", "--resume", out, "--quiet", "--no-plots")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    r, got = load(out)
    assert got == "finished"
    for k in ARRAYS:
        np.testing.assert_array_equal(r[k], reference[k], err_msg=k)


@pytest.mark.parametrize("kind, sig", [("crash", signal.SIGABRT), ("kill", signal.SIGKILL)])
def test_a_killed_run_keeps_its_checkpoints_and_records_and_resumes(kind, sig, fmu, reference, tmp_path, small_scenario):
    out = tmp_path / "out"
    proc = cli("run", scenario(small_scenario, tmp_path, fmu, kind, tmp_path / "fault.marker"), "--out", out,
               "--backend", "local", "--quiet", "--no-plots")
    assert proc.returncode == -sig, proc.stdout + proc.stderr  # died of the signal, no Python exit
    assert f"FaultVehicle vehicle: injected fault: {kind} at 20000 passages" in proc.stderr.splitlines()
    assert "Traceback" not in proc.stderr
    assert not (out / "results.nc").exists()
    assert (out / "checkpoints" / "latest").read_text() == f"{DONE:08d}"
    records = RecordLog(out, "records")
    try:
        assert records.count == DONE + 1
        np.testing.assert_array_equal(records.field(records.rows(), "time")[:, 0], [0.0, 10000.0, 20000.0])
    finally:
        records.close()
    assert_resumes_to_reference(out, reference)


def _failing(monkeypatch, cls, when):
    """Make ``cls.compute`` raise RuntimeError("injected fault") once, at the evaluation ``when(self, n)``."""
    original, calls = cls.compute, {"n": 0, "raised": 0}

    def compute(self):
        calls["n"] += 1
        if not calls["raised"] and when(self, calls["n"]):
            calls["raised"] += 1
            raise RuntimeError("injected fault")
        return original(self)

    monkeypatch.setattr(cls, "compute", compute)
    return calls


def test_a_python_slave_raising_in_its_step_stops_the_run_and_resumes(fmu, reference, tmp_path, monkeypatch, small_scenario):
    """ContactWear evaluates its wear once per block, in the block's step: the third evaluation is block 3's."""
    from railrough.fmus.contact_wear import ContactWear

    calls = _failing(monkeypatch, ContactWear, lambda self, n: n == DONE + 1)
    out = tmp_path / "out"
    with pytest.raises(SlaveError) as err:
        run(scenario(small_scenario, tmp_path, fmu, "none"), out, backend="local", quiet=True, plots=False)
    assert calls["raised"] == 1
    message = "contact: fmi2DoStep returned discard: contact: RuntimeError: injected fault"
    assert str(err.value) == message and err.value.partial.blocks == DONE
    assert_kept_completed_blocks(out, reference, f"failed after block {DONE} ({AT:,.0f} passages): {message}")
    assert_resumes_to_reference(out, reference)  # the patch raises once: the resumed run gets past it


def test_a_slave_failing_while_a_block_is_recorded_leaves_that_block_uncounted(small_scenario, fmu, reference, tmp_path,
                                                                                monkeypatch):
    """The store's profile after block 3 fails when the recorder reads it (nothing else reads it first when
    the vehicle's speed is monitored): blocks 1 and 2 are complete, block 3 is not."""
    from railrough.fmus.roughness_store import RoughnessStore

    calls = _failing(monkeypatch, RoughnessStore, lambda self, n: self.state.passages == AT + BLOCK)
    out = tmp_path / "out"
    with pytest.raises(SlaveError) as err:
        run(scenario(small_scenario, tmp_path, fmu, "none", monitor=["vehicle.speed_m_s"]), out, backend="local", quiet=True,
            plots=False)
    assert calls["raised"] == 1
    message = "store: fmi2GetReal returned error: store: RuntimeError: injected fault"
    assert str(err.value) == message
    assert err.value.partial.blocks == DONE and err.value.partial.passages == AT
    r, status = load(out)
    assert status == f"failed after block {DONE} ({AT:,.0f} passages): {message}"
    np.testing.assert_array_equal(r["roughness"], reference["roughness"][:DONE + 1])
    assert (out / "checkpoints" / "latest").read_text() == f"{DONE:08d}"
    done = resume(out, quiet=True, plots=False)
    assert done.finished
    np.testing.assert_array_equal(load(out)[0]["roughness"], reference["roughness"])
