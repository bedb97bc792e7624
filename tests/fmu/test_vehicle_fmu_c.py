"""The vehicle FMU in C of examples/vehicle_fmu (FMI 2.0 Co-Simulation, without FMU state).

It builds warning-free with gcc for 1 and 2 wheels, passes ``fmpy validate``,
plays the traction/braking rule of its README through ``fmpy.simulate_fmu``,
``FMU2Slave`` and libcosim, and refuses bad calls (unknown value references,
steps that are not > 0, its state functions) with fmi2Error and a logged
message instead of crashing.  The expected creepages are computed here from
the README's rule, written differently from the C code.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Discard,
                       fmi2DoStepStatus, fmi2Error, fmi2FMUstate, fmi2LastSuccessfulTime, fmi2Terminated)
from fmpy.validation import validate_fmu

EXAMPLE = Path(__file__).parents[2] / "examples" / "vehicle_fmu"
DEFAULTS = {"schedule.traction_creepage": 0.002, "schedule.braking_creepage": -0.001,
            "schedule.cycle_passages": 20000.0, "schedule.wheel_lag_passages": 5000.0,
            "schedule.creepage_lat": 0.0, "schedule.spin_1_m": 0.0, "schedule.speed_m_s": 40.0,
            "schedule.static_load_N": 1e5}
#: Value references as the README lists them: parameters 1..8, outputs base + wheel.
PARAMETER_VR = {name: i for i, name in enumerate(DEFAULTS, start=1)}
OUTPUT_BASE = {"creepage_long": 100, "creepage_lat": 200, "spin": 300, "static_load_N": 500}
SPEED_VR = 400


def expected_creepage_long(t: float, w: int, p: dict) -> float:
    """README rule: each cycle is traction for its first half, braking for its second half;
    wheel w is (w-1)*lag passages behind wheel 1; t is the passage count starting the block."""
    position = (t - (w - 1) * p["schedule.wheel_lag_passages"]) % p["schedule.cycle_passages"]  # in [0, cycle)
    return p["schedule.traction_creepage"] if position < p["schedule.cycle_passages"] / 2 \
        else p["schedule.braking_creepage"]


def expected_outputs(t: float, wheels: int, p: dict) -> dict[str, float]:
    out = {"speed_m_s": p["schedule.speed_m_s"]}
    for w in range(1, wheels + 1):
        out[f"creepage_long[{w}]"] = expected_creepage_long(t, w, p)
        out[f"creepage_lat[{w}]"] = p["schedule.creepage_lat"]
        out[f"spin[{w}]"] = p["schedule.spin_1_m"]
        out[f"static_load_N[{w}]"] = p["schedule.static_load_N"]
    return out


def output_vr(name: str) -> int:
    if name == "speed_m_s":
        return SPEED_VR
    kind, wheel = name[:-1].split("[")
    return OUTPUT_BASE[kind] + int(wheel)


def _compiler() -> str | None:
    return next((shutil.which(c) for c in (os.environ.get("CC"), "gcc", "cc") if c and shutil.which(c)), None)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """``{wheels: (fmu path, finished build process)}`` for 1 and 2 wheels."""
    if _compiler() is None:
        pytest.skip("no C compiler found ($CC, gcc or cc): the C vehicle FMU cannot be built")
    out = {}
    for wheels in (1, 2):
        folder = tmp_path_factory.mktemp(f"cvehicle_{wheels}")
        proc = subprocess.run([sys.executable, str(EXAMPLE / "build.py"), "--wheels", str(wheels),
                               "--out", str(folder)], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        out[wheels] = (folder / "CVehicle.fmu", proc)
    return out


class Instance:
    """An FMU2Slave of the built FMU whose log messages are collected in ``messages``."""

    def __init__(self, fmu: Path, unzipped: Path, name: str = "vehicle", guid: str | None = None):
        md = read_model_description(str(fmu))
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[tuple[str, int, str, str]] = []
        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)  # kept alive with the instance
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory
        self.slave = FMU2Slave(guid=guid or md.guid, unzipDirectory=str(unzipped),
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.slave.instantiate(callbacks=self.callbacks)

    def _log(self, env, instance, status, category, message):
        self.messages.append((instance.decode(), status, category.decode(), message.decode()))

    def start(self, values: dict[str, float] | None = None, start_time: float = 0.0) -> "Instance":
        self.slave.setupExperiment(startTime=start_time)
        for name, value in (values or {}).items():
            self.slave.setReal([self.vr[name]], [value])
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        return self

    def get(self, *names: str) -> list[float]:
        return self.slave.getReal([self.vr[n] for n in names])

    def refused(self, call, *args, status: int = fmi2Error) -> str:
        """Call, expect ``status`` and return the one message it logged."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as failed:
            call(*args)
        assert failed.value.status == status
        new = self.messages[before:]
        assert len(new) == 1, new
        instance, logged_status, category, message = new[0]
        assert instance == "vehicle" and logged_status == status
        assert category == ("logStatusError" if status == fmi2Error else "logStatusDiscard")
        return message

    def close(self) -> None:
        self.slave.freeInstance()


@pytest.fixture(scope="module")
def unzipped(built, tmp_path_factory):
    return {w: Path(extract(str(fmu), str(tmp_path_factory.mktemp(f"unzipped_{w}")))) for w, (fmu, _) in
            built.items()}


@pytest.fixture
def open_instance(built, unzipped):
    opened = []

    def make(wheels: int = 2, **kwargs) -> Instance:
        inst = Instance(built[wheels][0], unzipped[wheels], **kwargs)
        opened.append(inst)
        return inst

    yield make
    for inst in opened:
        inst.close()


# ----------------------------------------------------------------- building --

def test_it_builds_without_warnings_and_holds_the_binary_and_the_description(built):
    for wheels, (fmu, proc) in built.items():
        assert proc.stderr.strip() == "", f"gcc -Wall -Wextra -pedantic said:\n{proc.stderr}"
        assert Path(proc.stdout.strip()) == fmu
        assert sorted(zipfile.ZipFile(fmu).namelist()) == ["binaries/linux64/CVehicle.so", "modelDescription.xml"]
    # The FMI headers come from fmpy at build time; the example does not carry copies.
    assert not list(EXAMPLE.glob("fmi*.h"))


def test_it_exports_the_fmi_functions_and_nothing_else(unzipped):
    if shutil.which("nm") is None:
        pytest.skip("no nm to list the exported symbols")
    nm = subprocess.run(["nm", "-D", "--defined-only", str(unzipped[1] / "binaries/linux64/CVehicle.so")],
                        capture_output=True, text=True, check=True).stdout
    exported = {line.split()[-1] for line in nm.splitlines() if line.split()[1:2] == ["T"]}
    header = (Path(__import__("fmpy").__file__).parent / "c-code" / "fmi2Functions.h").read_text()
    model_exchange = {"fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
                      "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
                      "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates"}
    declared = {line.split()[-1].rstrip(";") for line in header.splitlines() if line.strip().startswith("FMI2_Export")}
    assert len(declared) == 44 and model_exchange < declared
    assert exported == declared - model_exchange


def test_the_build_script_refuses_a_bad_wheel_count(tmp_path):
    proc = subprocess.run([sys.executable, str(EXAMPLE / "build.py"), "--wheels", "0", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode != 0 and "--wheels 0" in proc.stderr
    assert not (tmp_path / "CVehicle.fmu").exists()


@pytest.mark.parametrize("wheels", [1, 2])
def test_fmpy_validate_finds_no_problem(built, wheels):
    assert validate_fmu(str(built[wheels][0])) == []


@pytest.mark.parametrize("wheels", [1, 2])
def test_the_model_description_declares_what_the_readme_says(built, wheels):
    md = read_model_description(str(built[wheels][0]))
    cs = md.coSimulation
    assert md.fmiVersion == "2.0" and cs.modelIdentifier == "CVehicle" and md.modelExchange is None
    assert cs.canGetAndSetFMUstate is False and cs.canSerializeFMUstate is False
    assert cs.canHandleVariableCommunicationStepSize is True
    by_name = {v.name: v for v in md.modelVariables}
    outputs = sorted(expected_outputs(0.0, wheels, DEFAULTS))
    assert sorted(by_name) == sorted([*DEFAULTS, *outputs])
    for name, start in DEFAULTS.items():
        v = by_name[name]
        assert (v.valueReference, v.causality, float(v.start)) == (PARAMETER_VR[name], "parameter", start)
        assert v.description
    assert {n: by_name[n].variability for n in DEFAULTS if by_name[n].variability == "fixed"} == {
        "schedule.cycle_passages": "fixed", "schedule.wheel_lag_passages": "fixed"}
    for name in outputs:
        v = by_name[name]
        assert (v.valueReference, v.causality, v.variability, v.start) == (output_vr(name), "output", "discrete", None)
        assert v.description
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["speed_m_s"] == "m/s" and units["spin[1]"] == "1/m" and units[f"static_load_N[{wheels}]"] == "N"
    assert units["schedule.cycle_passages"] == "passage" and units["creepage_long[1]"] is None
    assert {u.name for u in md.unitDefinitions} == {"passage", "1/m", "m/s", "N"}
    assert len(md.outputs) == len(md.initialUnknowns) == len(outputs)
    assert float(md.defaultExperiment.stopTime) == 2 * DEFAULTS["schedule.cycle_passages"]


def test_the_parameters_start_in_the_binary_where_the_description_says(open_instance):
    inst = open_instance(2).start()
    for v in inst.md.modelVariables:
        if v.causality == "parameter":
            assert inst.get(v.name) == [float(v.start)], v.name


# ------------------------------------------------------------- the pattern --

CASES = {
    # wheels, start values, step: no communication point falls on a phase boundary of any wheel
    "one wheel, defaults, 7000-passage steps": (1, {}, 7000.0),
    "two wheels, lag 3300, other values": (2, {"schedule.wheel_lag_passages": 3300.0,
                                               "schedule.traction_creepage": 0.003,
                                               "schedule.braking_creepage": -0.0015,
                                               "schedule.creepage_lat": 4e-4, "schedule.spin_1_m": 0.25,
                                               "schedule.speed_m_s": 30.0, "schedule.static_load_N": 8e4}, 7000.0),
    "two wheels, cycle 9000, lag 1234, 2100-passage steps": (2, {"schedule.cycle_passages": 9000.0,
                                                                  "schedule.wheel_lag_passages": 1234.0}, 2100.0),
}


@pytest.mark.parametrize("case", CASES)
def test_simulate_fmu_with_fixed_steps_plays_the_traction_braking_pattern(built, case):
    wheels, values, step = CASES[case]
    params = {**DEFAULTS, **values}
    stop = 9 * step
    result = simulate_fmu(str(built[wheels][0]), start_time=0.0, stop_time=stop, output_interval=step,
                          start_values=values)
    assert list(result["time"]) == [k * step for k in range(10)]
    seen = set()
    for row in result:
        for name, value in expected_outputs(row["time"], wheels, params).items():
            assert row[name] == value, (name, row["time"])
        seen |= {row[f"creepage_long[{w}]"] for w in range(1, wheels + 1)}
    assert seen == {params["schedule.traction_creepage"], params["schedule.braking_creepage"]}


def test_the_phases_by_hand_for_two_wheels():
    """The README's example, written out: t = 0, 7000, ... 63000; cycle 20000, lag 3300."""
    p = {**DEFAULTS, "schedule.wheel_lag_passages": 3300.0}
    t_, b_ = "TB"
    wheel1 = [t_, t_, b_, t_, t_, b_, t_, t_, b_, t_]
    wheel2 = [b_, t_, b_, b_, t_, b_, b_, t_, b_, b_]
    label = {p["schedule.traction_creepage"]: "T", p["schedule.braking_creepage"]: "B"}
    for k in range(10):
        assert [label[expected_creepage_long(7000.0 * k, w, p)] for w in (1, 2)] == [wheel1[k], wheel2[k]]


def test_simulate_fmu_two_wheels_by_hand(built):
    result = simulate_fmu(str(built[2][0]), stop_time=63000.0, output_interval=7000.0,
                          start_values={"schedule.wheel_lag_passages": 3300.0})
    letters = {0.002: "T", -0.001: "B"}
    assert "".join(letters[v] for v in result["creepage_long[1]"]) == "TTBTTBTTBT"
    assert "".join(letters[v] for v in result["creepage_long[2]"]) == "BTBBTBBTBB"


def test_variable_steps_and_the_phase_boundaries(open_instance):
    inst = open_instance(2).start()
    t = 0.0
    for h in [1234.5, 8765.5, 2500.0, 0.25, 7499.75, 333.0, 11111.0, 4000.0]:
        inst.slave.doStep(t, h)
        t += h
        assert inst.slave.getRealStatus(fmi2LastSuccessfulTime) == t
        assert inst.get("creepage_long[1]", "creepage_long[2]") == [
            expected_creepage_long(t, w, DEFAULTS) for w in (1, 2)], t
    # On a boundary the new phase applies; up to 1e-9 half cycles before it counts as on it.
    for start, wheel1 in [(10000.0, -0.001), (20000.0, 0.002), (9999.5, 0.002), (19999.99999999, 0.002),
                          (19999.999, -0.001), (5000.0, 0.002)]:
        inst = open_instance(1).start(start_time=start)
        assert inst.get("creepage_long[1]") == [wheel1], start


def test_two_instances_are_independent(open_instance):
    a, b = open_instance(1).start(), open_instance(1).start({"schedule.traction_creepage": 0.005})
    a.slave.doStep(0.0, 15000.0)
    assert a.get("creepage_long[1]") == [-0.001] and b.get("creepage_long[1]") == [0.005]
    assert b.slave.getRealStatus(fmi2LastSuccessfulTime) == 0.0


def test_a_tunable_parameter_applies_from_the_next_block_read(open_instance):
    inst = open_instance(1).start()
    inst.slave.doStep(0.0, 1000.0)
    inst.slave.setReal([inst.vr["schedule.traction_creepage"], inst.vr["schedule.static_load_N"]], [0.004, 9e4])
    assert inst.get("creepage_long[1]", "static_load_N[1]") == [0.004, 9e4]


def test_libcosim_runs_it(built):
    libcosim = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    ns = 10**9  # libcosim counts nanoseconds; one "second" is one passage
    ex = libcosim.CosimExecution.from_step_size(step_size=7000 * ns)
    index = ex.add_local_slave(CosimLocalSlave(fmu_path=str(built[2][0]), instance_name="vehicle"))
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(index)}
    assert ex.real_initial_value(index, refs["schedule.wheel_lag_passages"], 3300.0)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    p = {**DEFAULTS, "schedule.wheel_lag_passages": 3300.0}
    for k in range(1, 6):
        assert ex.step(1)
        assert observer.last_real_values(index, [refs["creepage_long[1]"], refs["creepage_long[2]"]]) == [
            expected_creepage_long(7000.0 * k, w, p) for w in (1, 2)]


# -------------------------------------------------------- refusing cleanly --

@pytest.mark.parametrize("vr", [0, 9, 100, 103, 200, 203, 303, 399, 401, 500, 503, 7777])
def test_an_unknown_value_reference_is_an_error_that_changes_nothing(open_instance, vr):
    inst = open_instance(2).start()
    message = inst.refused(inst.slave.getReal, [101, vr])
    assert message == f"fmi2GetReal: no Real variable has value reference {vr}"
    message = inst.refused(inst.slave.setReal, [1, vr], [0.5, 1.0])
    assert f"value reference {vr}" in message
    assert inst.get("schedule.traction_creepage") == [0.002]  # all or nothing
    inst.slave.doStep(0.0, 100.0)  # still usable


def test_setting_an_output_a_fixed_parameter_late_or_a_bad_value_is_refused(open_instance):
    inst = open_instance(2).start()
    assert "creepage_long[2] (value reference 102) is not a parameter" in inst.refused(
        inst.slave.setReal, [102], [0.1])
    assert "schedule.cycle_passages (value reference 3) is a fixed parameter" in inst.refused(
        inst.slave.setReal, [3], [1000.0])
    fresh = open_instance(2)
    fresh.slave.setupExperiment(startTime=0.0)
    assert "schedule.cycle_passages = 0 is not allowed" in fresh.refused(fresh.slave.setReal, [3], [0.0])
    assert "schedule.speed_m_s = -1 is not allowed" in fresh.refused(fresh.slave.setReal, [7], [-1.0])
    assert "is not allowed" in fresh.refused(fresh.slave.setReal, [1], [math.nan])


def test_there_are_no_integer_boolean_or_string_variables(open_instance):
    inst = open_instance(1).start()
    for call, args, kind in [(inst.slave.getInteger, ([1],), "Integer"), (inst.slave.getBoolean, ([1],), "Boolean"),
                             (inst.slave.getString, ([1],), "String"), (inst.slave.setInteger, ([1], [1]), "Integer"),
                             (inst.slave.setBoolean, ([1], [True]), "Boolean"),
                             (inst.slave.setString, ([1], ["a"]), "String")]:
        assert f"no {kind} variable has value reference 1" in inst.refused(call, *args)
    assert inst.slave.getInteger([]) == []


@pytest.mark.parametrize("h, word", [(-7000.0, "negative"), (0.0, "zero"), (math.inf, "not finite")])
def test_a_step_that_is_not_positive_is_an_error_and_reset_recovers(open_instance, h, word):
    inst = open_instance(2).start()
    inst.slave.doStep(0.0, 7000.0)
    message = inst.refused(inst.slave.doStep, 7000.0, h)
    assert message.startswith("fmi2DoStep: communicationStepSize = ") and word in message
    # The instance is in the error state: values can be read for diagnosis, nothing else.
    assert inst.slave.getRealStatus(fmi2LastSuccessfulTime) == 7000.0
    assert inst.get("creepage_long[1]") == [0.002]
    assert "must not be called in state Error" in inst.refused(inst.slave.doStep, 7000.0, 1000.0)
    assert "fmi2Terminate must not be called in state Error" in inst.refused(inst.slave.terminate)
    inst.slave.reset()
    inst.start()
    inst.slave.doStep(0.0, 14000.0)
    assert inst.get("creepage_long[1]") == [-0.001]


def test_a_communication_point_other_than_its_time_is_an_error(open_instance):
    inst = open_instance(1).start()
    inst.slave.doStep(0.0, 7000.0)
    message = inst.refused(inst.slave.doStep, 0.0, 7000.0)
    assert "currentCommunicationPoint = 0 passages but this FMU is at 7000" in message


def test_calls_out_of_order_are_refused(open_instance):
    inst = open_instance(1)
    assert "fmi2GetReal must not be called in state Instantiated" in inst.refused(inst.slave.getReal, [101])
    assert "fmi2DoStep must not be called in state Instantiated" in inst.refused(inst.slave.doStep, 0.0, 1.0)
    inst.start()
    assert "fmi2SetupExperiment must not be called in state Step Complete" in inst.refused(
        inst.slave.setupExperiment, None, 0.0)
    inst.slave.terminate()
    assert "fmi2DoStep must not be called in state Terminated" in inst.refused(inst.slave.doStep, 0.0, 1.0)
    assert inst.get("speed_m_s") == [40.0]


def test_the_state_functions_fail_cleanly_and_change_nothing(open_instance):
    inst = open_instance(2).start()
    inst.slave.doStep(0.0, 7000.0)
    no_state = "this FMU cannot get or set its state"
    assert f"fmi2GetFMUstate: {no_state}" in inst.refused(inst.slave.getFMUstate)
    state = fmi2FMUstate()
    assert f"fmi2SetFMUstate: {no_state}" in inst.refused(inst.slave.setFMUstate, state)
    assert f"fmi2FreeFMUstate: {no_state}" in inst.refused(inst.slave.freeFMUstate, state)
    assert f"fmi2SerializedFMUstateSize: {no_state}" in inst.refused(inst.slave.serializeFMUstate, state)
    assert f"fmi2DeSerializeFMUstate: {no_state}" in inst.refused(inst.slave.deSerializeFMUstate, b"\0" * 8)
    inst.slave.doStep(7000.0, 7000.0)
    assert inst.get("creepage_long[1]") == [-0.001]


def test_what_it_does_not_provide_is_refused(open_instance):
    inst = open_instance(1).start()
    assert "providesDirectionalDerivative" in inst.refused(inst.slave.getDirectionalDerivative, [101], [1], [1.0])
    assert "maxOutputDerivativeOrder" in inst.refused(inst.slave.getRealOutputDerivatives, [101], [1])
    assert "no inputs" in inst.refused(inst.slave.setRealInputDerivatives, [1], [1], [0.0])
    assert "fmi2Pending" in inst.refused(inst.slave.cancelStep)
    assert "fmi2DoStepStatus is not provided" in inst.refused(inst.slave.getStatus, fmi2DoStepStatus,
                                                               status=fmi2Discard)
    assert inst.slave.getBooleanStatus(fmi2Terminated) is False


def test_a_wrong_guid_is_refused_at_instantiation(built, unzipped):
    with pytest.raises(Exception, match="Failed to instantiate"):
        Instance(built[1][0], unzipped[1], guid="{00000000-0000-0000-0000-000000000000}")
    # The 2-wheel binary is not the 1-wheel FMU: their guids differ.
    assert read_model_description(str(built[1][0])).guid != read_model_description(str(built[2][0])).guid


def test_debug_logging_traces_calls(open_instance):
    inst = open_instance(1).start()
    inst.slave.setDebugLogging(True, ["logCalls"])
    inst.slave.doStep(0.0, 250.0)
    assert inst.messages[-1] == ("vehicle", 0, "logCalls", "fmi2DoStep: 250 passages from 0")
    inst.slave.setDebugLogging(False, [])
    inst.slave.doStep(250.0, 250.0)
    assert len(inst.messages) == 1
    assert 'unknown log category "logEverything"' in inst.refused(inst.slave.setDebugLogging, True, ["logEverything"])


@pytest.mark.parametrize("wheels", [1, 2])
def test_the_c_vehicle_supplies_the_vehicle_quantities_of_the_signal_table(built, fault_fmu, wheels):
    """An FMU from another tool declares its own variables; what railrough connects to are the signal
    table's vehicle quantities, so every one of them must be an output of the vehicles in C, with the
    table's unit and one element per wheel where the table says so (and a quantity added to the table
    fails here until the C vehicles supply it)."""
    from railrough.components.config import signal_table as signals

    for fmu, w in ((built[wheels][0], wheels), (fault_fmu, 1)):
        md = read_model_description(str(fmu))
        outputs = {v.name: v for v in md.modelVariables if v.causality == "output"}
        for sig in signals.vehicle_signals():
            for name in sig.elements({"w": w}):
                assert name in outputs, (fmu.name, name)
                assert (outputs[name].unit or "1") == sig.unit, (fmu.name, name)
        assert {n.partition("[")[0] for n in outputs} == {s.name for s in signals.vehicle_signals()}, fmu.name
