"""The one declaration of every signal (railrough.components.config.signal_table) and what follows from it."""

import math

import numpy as np
import pytest

from railrough.components.config import parameter_table as table
from railrough.components.config import signal_table as signals
from railrough.components.config.scenario import load_scenario
from railrough.components.vehicle import traffic
from railrough.fmus.registry import slave_class

N, W = 48, 2
OFFSETS = (0.0, 2.7)


def _slave(model):
    return slave_class(model, grid_points=N, wheel_offsets=OFFSETS)(instance_name="s")


def _variables(slave):
    return {v.name: v for v in slave.vars.values()}


@pytest.mark.parametrize("model", signals.MODELS)
def test_each_fmu_has_the_signals_it_produces_and_consumes_with_their_units(model):
    slave = _slave(model)
    variables = _variables(slave)
    counts = slave.counts()
    for sig in signals.SIGNALS:
        if sig.kind == "parameter":
            continue
        mine = model in sig.consumers or sig.producer == model
        names = sig.elements(counts)
        assert all((n in variables) == mine for n in names), (model, sig.name)
        if not mine:
            continue
        expected = "input" if model in sig.consumers else ("calculatedParameter" if sig.kind == "calculated"
                                                          else "output")
        for n in names:
            var = variables[n]
            assert var.causality.name == expected, n
            assert slave.units.get(n, "1") in (sig.unit, "") or sig.unit == "1", n
        if expected == "input":
            assert all(variables[n].start == table.signal_start(sig) for n in names), sig.name


def test_inputs_and_outputs_of_the_system_match_one_to_one():
    """Every consumed signal has exactly one producer among the FMUs, which outputs it."""
    for sig in signals.SIGNALS:
        for model in sig.consumers:
            assert sig.producer in signals.MODELS and sig.producer != model
            assert sig in signals.outputs_of(sig.producer)


def test_the_vehicle_quantities_come_from_the_table_everywhere():
    names = [s.name for s in signals.vehicle_signals()]
    assert names == ["speed_m_s", "static_load_N", "creepage_long", "creepage_lat", "spin"]
    assert list(traffic.FIELDS) == names and list(table.MIX_FIELDS) == names
    assert traffic.FIELDS["spin"] == ("contact.spin_1_m", True) and traffic.FIELDS["speed_m_s"][1] is False
    sc = load_scenario(None, {"operation.wheel_offsets_m": list(OFFSETS), "contact.spin_1_m": 0.25,
                              "operation.speed_m_s": 33.0})
    assert sc.vehicle() == {"speed_m_s": 33.0, "static_load_N": [1e5, 1e5], "creepage_long": [0.001, 0.001],
                            "creepage_lat": [0.0, 0.0], "spin": [0.25, 0.25]}
    vehicle = _variables(_slave("VehicleCreepage"))
    assert {n for n in vehicle if n.startswith("vehicle.")} == {
        "vehicle.speed_m_s", *(f"vehicle.{s}[{w}]" for s in names[1:] for w in (1, 2))}
    track = _variables(_slave("TrackDynamics"))
    assert "operation.speed_m_s" not in track and "wheel.static_load_N" not in track  # one route: the inputs
    assert track["speed_m_s"].start == 40.0 and track["static_load_N[2]"].start == 1e5


def test_a_mix_key_of_an_earlier_layout_is_refused_with_its_new_name():
    problems = table.by_key("run.traffic.mix").check([{"share": 1.0, "spin_1_m": 0.1}])
    assert problems == ["unknown key run.traffic.mix[1].spin_1_m (now spin); known: share, name, speed_m_s, "
                        "static_load_N, creepage_long, creepage_lat, spin"]


def test_the_observed_roles_are_declared_from_the_table():
    roles = {d.key.removeprefix("run.observe."): d.default for d in table.RUN if d.key.startswith("run.observe.")}
    assert roles == {s.result: s.observed_as for s in signals.observed()}
    assert roles["roughness"] == "store.roughness" and roles["wear"] == "store.wear"
    assert roles["speed_m_s"] == "track.speed_m_s" and roles["period"] == "store.period"


@pytest.mark.parametrize("name, inside, outside", [
    ("speed_m_s", 150.0, 0.0), ("static_load_N", 5e5, -1.0), ("roughness", -1e-3, 1.0000001e-3),
    ("wear", 1e-6, -2e-6), ("spin", -20.0, 20.5), ("force", 5e7, -5.1e7)])
def test_an_input_is_checked_against_the_range_of_its_signal(name, inside, outside):
    sig = signals.by_name(name)
    assert table.check_signal(sig, inside, name) == []
    assert table.check_signal(sig, outside, name) == [f"input {name} = {outside!r} {sig.unit}: outside the allowed range "
                                        f"{table.signal_range_text(sig)}"]
    assert table.check_signal(sig, math.nan, name) == [f"input {name} = nan is not finite"]
    slave = _slave(sig.consumers[0])
    arr = slave._arrays.get(name)
    if arr is None:
        slave._scalars[name] = outside
    else:
        arr.reshape(-1)[-1] = outside
    slave._unchecked = True
    with pytest.raises(ValueError, match="outside the allowed range"):
        slave.check_inputs()


def test_no_zero_means_not_given():
    """A speed or a load of 0 is refused as an input: the vehicle supplies them, always."""
    track = _slave("TrackDynamics")
    track._scalars["speed_m_s"] = 0.0
    track._unchecked = True
    with pytest.raises(ValueError, match=r"input speed_m_s = 0.0 m/s: outside the allowed range \[1, 150\]"):
        track.check_inputs()
    contact = _slave("ContactWear")
    contact.static_load[1] = 0.0
    contact._unchecked = True
    with pytest.raises(ValueError, match=r"input static_load_N\[2\] = 0.0 N"):
        contact.check_inputs()
    assert np.all(_slave("ContactWear").static_load == 1e5)


ADDED = '''
import dataclasses, json, sys
from railrough.components.config import signal_table as signals
# A new quantity the vehicle supplies per block: the friction coefficient of each wheel, for the contact.
signals.SIGNALS = signals.SIGNALS + (signals.Signal(
    "friction_coefficient", "1", "wheel", signals.VEHICLE, (signals.CONTACT,), "friction coefficient of wheel {w}",
    declaration="contact.friction_coefficient", result="friction_coefficient", observed_at=signals.CONTACT),)
signals._BY_NAME["friction_coefficient"] = signals.SIGNALS[-1]
from railrough.components.config import parameter_table as table
from railrough.components.vehicle import traffic
from railrough.components.config.scenario import load_scenario
from railrough.fmus.registry import slave_class
from railrough.orchestrator.app.scenario_system import connections
from railrough.orchestrator.app.results import ROLES

sc = load_scenario(None, {"contact.friction_coefficient": 0.25})
vehicle = {v.name: v for v in slave_class("VehicleCreepage")(instance_name="v").vars.values()}
contact = {v.name: v for v in slave_class("ContactWear")(instance_name="c").vars.values()}
mix = traffic.mix_from_entries([{"share": 1.0, "friction_coefficient": 0.4}], traffic.Vehicle.of(1, **sc.vehicle()))
print(json.dumps({
    "fields": "friction_coefficient" in traffic.FIELDS, "mix_key": "friction_coefficient" in table.MIX_FIELDS,
    "scenario": sc.vehicle()["friction_coefficient"], "mix": mix.current().friction_coefficient.tolist(),
    "vehicle_output": vehicle["friction_coefficient[1]"].causality.name,
    "vehicle_parameter": vehicle["vehicle.friction_coefficient[1]"].getter(),
    "contact_input": contact["friction_coefficient[1]"].causality.name,
    "contact_parameter": "contact.friction_coefficient" in contact,
    "connected": [(c.source, c.target) for c in connections(64, 1) if c.output == "friction_coefficient[1]"],
    "observed": table.by_key("run.observe.friction_coefficient").default, "result": ROLES["friction_coefficient"][:2],
}))
'''


def test_a_quantity_added_to_the_table_reaches_the_fmus_the_traffic_the_system_and_the_results():
    """The single declaration at work: one Signal more, and the vehicle outputs it (with its parameter), the
    contact takes it as an input (no parameter beside), the system connects them, timetables, mixes and the
    scenario's vehicle carry it, and the results record it -- with no other change."""
    import json
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", ADDED], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = json.loads(proc.stdout.splitlines()[-1])
    assert got == {"fields": True, "mix_key": True, "scenario": [0.25], "mix": [0.4], "vehicle_output": "output",
                   "vehicle_parameter": 0.3, "contact_input": "input", "contact_parameter": False,
                   "connected": [["vehicle", "contact"]], "observed": "contact.friction_coefficient",
                   "result": ["friction_coefficient", "wheel"]}
