"""railrough's system of a scenario: five components, their connections and parameters.

The master runs any system; this module builds the one a scenario describes
(``docs/architecture.md``)::

    vehicle --creepages, speed, loads--> contact
    vehicle --speed, loads-------------> track
    vehicle --speed, loads, creepages--> wheelset --creepage gains--> contact
    store --roughness--> track --force--> contact --wear--> store
    store --roughness--------------------> contact

Components ``store`` (RoughnessStore), ``track`` (TrackDynamics), ``contact``
(ContactWear), ``vehicle`` (VehicleCreepage) and ``wheelset`` (WheelsetDynamics); the connections are the
signal table's (:mod:`railrough.components.config.signal_table`: each signal from
its producer to each of its consumers, element by element).  Every
parameter is bound explicitly: the physics set for the track and the
contact (but for the vehicle's per-block quantities, which reach them from
the vehicle), the profile's period and grid and the initial roughness for
the store, the vehicle's constants and traffic for the vehicle.  The
scenario is checked first (:func:`railrough.components.config.scenario.load_scenario`,
the one check).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from railrough.components.config import parameter_table as table
from railrough.components.config import signal_table as signals
from railrough.components.config.scenario import Scenario, ScenarioError, load_scenario

from ..cosim.system import Component, Connection
from .system import RailroughSystem

__all__ = ["COMPONENTS", "system_from_scenario", "connections", "optional_connection", "drop_absent_optional"]

#: Component (instance) name -> the railrough FMU it runs.
COMPONENTS = {instance: model for model, instance in signals.INSTANCES.items()}


def connections(grid_points: int, wheels: int) -> list[Connection]:
    """The connections of railrough's system for ``grid_points`` points and ``wheels`` wheels: every
    signal of the signal table from its producer to each consumer, element by element."""
    counts = {"i": grid_points, "w": wheels, "n": grid_points // 2}
    out = []
    for sig in signals.SIGNALS:
        names = sig.elements(counts) if sig.consumers else []
        for consumer in sig.consumers:
            src, dst = signals.INSTANCES[sig.producer], signals.INSTANCES[consumer]
            out.extend(Connection(src, name, dst, name) for name in names)
    return out


def _run_values(sc: Scenario, section: str) -> dict[str, Any]:
    """The run settings of ``section`` (``run.initial``) by their FMU names (``initial.kind``)."""
    out = {}
    for d in table.section_of(section):
        value = sc.run_value(d.key)
        out[d.fmi] = json.dumps(value) if d.kind == "mix" else value
    return out


def system_from_scenario(scenario: dict[str, Any] | str | Path | None = None,
                         fmu_dir: str | Path | None = None,
                         overrides: dict[str, Any] | None = None) -> RailroughSystem:
    """The system of a scenario (a TOML path, a parsed document, or None for the default).

    ``overrides`` are run settings (e.g. from the command line, ``{"passages": 2e4}``)
    applied last.  The whole scenario is checked first
    (:class:`railrough.components.config.scenario.ScenarioError`).
    """
    sc = load_scenario(scenario, {f"run.{k}": v for k, v in (overrides or {}).items()})
    flat = sc.flat_physics()
    offsets = [float(v) for v in sc.physics["operation"]["wheel_offsets_m"]]
    n, w, bays = sc.physics["numerics"]["grid_points"], len(offsets), sc.physics["cell"]["bays"]
    store = {k: flat[k] for k in ("sleeper.spacing_m", "numerics.grid_points", "cell.bays")}
    store.update(_run_values(sc, "run.initial"))
    vehicle = _run_values(sc, "run.traffic")
    for name, value in sc.vehicle().items():
        if isinstance(value, list):
            vehicle.update({f"vehicle.{name}[{a}]": v for a, v in enumerate(value, start=1)})
        else:
            vehicle[f"vehicle.{name}"] = value
    per_block = {s.declaration for s in signals.vehicle_signals()}
    physics = {k: v for k, v in flat.items() if k.partition("[")[0] not in per_block}  # the vehicle's inputs
    track = {**physics, "cache.directory": sc.settings.operator_cache}
    params = {"store": store, "track": track, "contact": dict(physics), "vehicle": vehicle, "wheelset": dict(physics)}
    fmu_dir = Path(fmu_dir) if fmu_dir else None
    comps = [Component(name, model, str(fmu_dir / f"{model}.fmu") if fmu_dir else None, params[name])
             for name, model in COMPONENTS.items()]
    files = [f"store.{table.by_key('run.initial.file').fmi}", f"vehicle.{table.by_key('run.traffic.timetable').fmi}"]
    system = RailroughSystem(comps, connections(n * bays, w), files, run=sc.run,
                             structure={"grid_points": n, "wheels": w, "wheel_offsets": offsets, "bays": bays},
                             scenario=sc.given,
                             warnings=list(sc.warnings))
    replace(system, sc.settings.components)
    return system


def replace(system: RailroughSystem, components: dict[str, dict[str, Any]]) -> None:
    """Run components as other FMUs (``run.components``): their file and their parameters.

    Raises
    ------
    ScenarioError
        Naming a component the system does not have.
    """
    names = [c.name for c in system.components]
    unknown = [name for name in components if name not in names]
    if unknown:
        raise ScenarioError([f"{table.shown(f'run.components.{name}')}: no such component; the system has "
                             f"{', '.join(names)}"
                             for name in unknown])
    for name, entry in components.items():
        comp = system.component(name)
        comp.model, comp.fmu, comp.parameters = None, entry["fmu"], dict(entry.get("parameters", {}))
        system.files = [f for f in system.files if not f.startswith(f"{name}.")]


def optional_connection(connection: Connection) -> bool:
    """A connection of an optional signal of the signal table (one another tool's producer may lack)."""
    try:
        return signals.by_name(connection.output.partition("[")[0]).optional
    except KeyError:
        return False


def drop_absent_optional(system, slaves: dict) -> list[str]:
    """Drop the connections of optional signals (:attr:`~railrough.components.config.signal_table.Signal.optional`)
    whose producer does not declare them (another tool's FMU in a component's place): their consumers keep the
    start value.  Returns the signals dropped, as ``component.name``."""
    kept, dropped = [], []
    for c in system.connections:
        if optional_connection(c) and c.source in slaves and c.output not in slaves[c.source].variables:
            label = f"{c.source}.{c.output.partition('[')[0]}"
            if label not in dropped:
                dropped.append(label)
            continue
        kept.append(c)
    system.connections = kept
    return dropped
