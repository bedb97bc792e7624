"""What a plain FMI user sees of a bad value: fmpy alone, debug logging off (the issue's probes)."""

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks

PROBES = [
    ("TrackDynamics", {"pad.stiffness_N_m": 1e3}, "fmi2SetReal",
     "TrackDynamics: ValueError: parameter pad.stiffness_N_m = 1000.0: outside the allowed range [1e6, 1e11]"),
    ("RoughnessStore", {"numerics.grid_points": 65}, "fmi2SetInteger",
     "RoughnessStore: ValueError: parameter numerics.grid_points = 65: this FMU was built for 64 points per bay "
     "(structural); rebuild it with --grid-points"),
    ("TrackDynamics", {"cell.bays": 3}, "fmi2SetInteger",
     "TrackDynamics: ValueError: parameter cell.bays = 3: this FMU was built for a period of 1 bay(s) "
     "(structural); rebuild it with --bays"),
    ("TrackDynamics", {"speed_m_s": -5.0}, "fmi2ExitInitializationMode",
     "TrackDynamics: initialisation failed: InputError: input speed_m_s = -5.0 m/s: outside the allowed range "
     "[1, 150]"),
    ("TrackDynamics", {"roughness[3]": 0.01}, "fmi2ExitInitializationMode",
     "TrackDynamics: initialisation failed: InputError: input roughness[3] = 0.01 m: outside the allowed range "
     "[-0.001, 0.001]"),
    ("ContactWear", {"static_load_N[1]": -1.0}, "fmi2ExitInitializationMode",
     "ContactWear: initialisation failed: InputError: input static_load_N[1] = -1.0 N: outside the allowed range "
     "(0, 5e5]"),
    ("VehicleCreepage", {"traffic.interpolation": "cubic"}, "fmi2SetString",
     "VehicleCreepage: ValueError: parameter traffic.interpolation = 'cubic': must be one of previous, linear"),
    ("WheelsetDynamics", {"wheelset.axle_stiffness_N_m_rad": 1.0}, "fmi2SetReal",
     "WheelsetDynamics: ValueError: parameter wheelset.axle_stiffness_N_m_rad = 1.0: outside the allowed range "
     "[10000, 1e10]"),
]


@pytest.mark.parametrize("model, start, call, message", PROBES)
def test_simulate_fmu_raises_and_the_logger_names_the_variable_the_value_and_the_range(fmu_dir, model, start,
                                                                                     call, message):
    log = []
    with pytest.raises(Exception, match=f"{call} failed with status 3"):
        simulate_fmu(str(fmu_dir / f"{model}.fmu"), start_values=start, debug_logging=False,
                     logger=lambda env, name, status, category, text: log.append((status, category.decode(),
                                                                                 text.decode())))
    assert log == [(3, "logStatusError", message)]


def test_an_input_out_of_range_at_a_step_is_an_error_the_logger_hears_of(fmu_dir, tmp_path):
    fmu = str(fmu_dir / "RoughnessStore.fmu")
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, text: log.append(
        (status, text.decode())))
    callbacks.allocateMemory, callbacks.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu, str(tmp_path / "u")),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="store")
    slave.instantiate(callbacks=callbacks, loggingOn=False)
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(0.0, 10.0)
        wear = np.zeros(64)
        wear[6] = 3e-6
        slave.setReal([vr[f"wear[{i}]"] for i in range(1, 65)], wear.tolist())
        with pytest.raises(FMICallException) as err:
            slave.doStep(10.0, 10.0)
        assert err.value.status == 3
        assert log == [(3, "store: InputError: input wear[7] = 3e-06 m: outside the allowed range [-1e-06, 1e-06]")]
    finally:
        slave.freeInstance()
    assert logger is not None


def test_null_arguments_are_refused_with_an_error_not_a_crash(fmu_dir, tmp_path):
    fmu = str(fmu_dir / "RoughnessStore.fmu")
    md = read_model_description(fmu)
    log = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, text: log.append(
        text.decode()))
    callbacks.allocateMemory, callbacks.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu, str(tmp_path / "u")),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="store")
    slave.instantiate(callbacks=callbacks, loggingOn=False)
    try:
        for call, args in (("fmi2GetReal", (None, 3, None)), ("fmi2SetReal", (None, 2, None)),
                           ("fmi2GetString", (None, 1, None)), ("fmi2GetFMUstate", (None,))):
            with pytest.raises(FMICallException) as err:
                getattr(slave, call)(slave.component, *args)
            assert err.value.status == 3 and log[-1].startswith(f"{call}: the argument ") and "NULL" in log[-1]
    finally:
        slave.freeInstance()
    assert logger is not None
