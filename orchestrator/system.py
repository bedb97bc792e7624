"""The co-simulated system: components, connections, parameter values, run settings.

A :class:`System` is built from a scenario TOML (:func:`system_from_scenario`)
and written to / read from an SSP archive (SSP 1.0): ``SystemStructure.ssd``
with the components and connections, ``resources/<Name>.fmu`` and one
parameter set ``resources/<component>.ssv`` per component.  railrough's run
settings and the FMU structure are kept in an annotation of the SSD
(``org.railrough.run``), as JSON.

The scenario file holds the parameter sections of the parameter set (any
subset; the FMUs carry Table 1 as their start values) and an optional
``[run]`` table::

    [run]
    passages = 100000        # total passages (FMI stop time)
    block = 10000            # block size h (passages per communication step)
    algorithm = "gauss-seidel"   # or "jacobi"
    adaptive = false         # adapt h to limit the profile change per block
    max_change_m = 1e-7      # adaptive: largest profile change per block
    min_block = 1
    max_block = 100000
    checkpoint_every = 1     # blocks between checkpoints
    [run.initial]            # initial roughness of the store
    kind = "smooth"          # smooth | csv | random
    file = ""                # csv: path (relative to the scenario file)
    seed = 0
    level_offset_dB = 0.0    # random: ISO 3095 limit + offset
    [run.creepage]           # VehicleCreepage
    file = ""                # CSV schedule over passages (optional)
    interpolation = "previous"
"""

from __future__ import annotations

import json
import tomllib
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

__all__ = [
    "Component", "Connection", "System", "RUN_DEFAULTS", "system_from_scenario",
    "write_ssp", "read_ssp", "default_connections", "ScenarioError",
]

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
ANNOTATION = "org.railrough.run"

RUN_DEFAULTS: dict[str, Any] = {
    "passages": 100_000.0,
    "block": 10_000.0,
    "algorithm": "gauss-seidel",
    "adaptive": False,
    "max_change_m": 1.0e-7,
    "min_block": 1.0,
    "max_block": 100_000.0,
    "checkpoint_every": 1,
    "order": ["track", "contact", "store", "vehicle"],
    "initial": {"kind": "smooth", "file": "", "seed": 0, "level_offset_dB": 0.0},
    "creepage": {"file": "", "interpolation": "previous"},
}

#: Component (instance) names and the FMU each runs.
COMPONENTS = {"store": "RoughnessStore", "track": "TrackDynamics", "contact": "ContactWear",
              "vehicle": "VehicleCreepage"}

_PHYSICS_SECTIONS = ("rail", "pad", "sleeper", "ballast", "damping", "wheel", "contact", "operation", "numerics")


class ScenarioError(ValueError):
    """A scenario or system file that cannot be used; ``problems`` lists why."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("; ".join(self.problems))


@dataclass
class Component:
    name: str
    slave: str
    fmu: str | None = None
    parameters: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    source: str
    output: str
    target: str
    input: str


@dataclass
class System:
    components: list[Component]
    connections: list[Connection]
    structure: dict[str, Any]
    run: dict[str, Any]
    scenario: dict[str, Any] = field(default_factory=dict)

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"no component {name!r}")

    def settings(self) -> dict[str, Any]:
        return {"run": self.run, "structure": self.structure, "scenario": self.scenario,
                "slaves": {c.name: c.slave for c in self.components}}


def default_connections(grid_points: int, wheels: int) -> list[Connection]:
    """store -> track, contact; track -> contact; vehicle -> contact; contact -> store."""
    n, w = grid_points, wheels
    cons = []
    for i in range(1, n + 1):
        cons.append(Connection("store", f"roughness[{i}]", "track", f"roughness[{i}]"))
    for a in range(1, w + 1):
        for i in range(1, n + 1):
            cons.append(Connection("track", f"force[{a},{i}]", "contact", f"force[{a},{i}]"))
    for i in range(1, n + 1):
        cons.append(Connection("store", f"roughness[{i}]", "contact", f"roughness[{i}]"))
    for kind in ("creepage_long", "creepage_lat", "spin"):
        for a in range(1, w + 1):
            cons.append(Connection("vehicle", f"{kind}[{a}]", "contact", f"{kind}[{a}]"))
    for i in range(1, n + 1):
        cons.append(Connection("contact", f"wear[{i}]", "store", f"wear[{i}]"))
    return cons


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _flatten_physics(doc: dict[str, Any]) -> dict[str, Any]:
    flat = {}
    for section, values in doc.items():
        if section == "run":
            continue
        if not isinstance(values, dict):
            raise ScenarioError([f"[{section}] must be a table"])
        for key, value in values.items():
            name = f"{section}.{key}"
            if isinstance(value, list):
                for i, v in enumerate(value):
                    flat[f"{name}[{i + 1}]"] = v
            else:
                flat[name] = value
    return flat


def system_from_scenario(scenario: dict[str, Any] | str | Path | None = None,
                         fmu_dir: str | Path | None = None,
                         overrides: dict[str, Any] | None = None) -> System:
    """The system of a scenario (a TOML path, a parsed document, or None for the default).

    ``overrides`` are run settings (e.g. from the command line) applied last.
    """
    base_dir = Path.cwd()
    if scenario is None:
        doc: dict[str, Any] = {}
    elif isinstance(scenario, dict):
        doc = scenario
    else:
        path = Path(scenario)
        try:
            doc = tomllib.loads(path.read_text())
        except OSError as exc:
            raise ScenarioError([f"{path}: cannot be read: {exc.strerror}"]) from None
        except tomllib.TOMLDecodeError as exc:
            raise ScenarioError([f"{path}: not valid TOML: {exc}"]) from None
        base_dir = path.resolve().parent
    problems = [f"unknown section [{s}]" for s in doc if s not in _PHYSICS_SECTIONS and s != "run"]
    if problems:
        raise ScenarioError(problems)
    run = _merge(RUN_DEFAULTS, doc.get("run", {}))
    run = _merge(run, overrides or {})
    problems = [f"run.{k}: unknown setting" for k in run if k not in RUN_DEFAULTS]
    for sub in ("initial", "creepage"):
        problems += [f"run.{sub}.{k}: unknown setting" for k in run[sub] if k not in RUN_DEFAULTS[sub]]
    if run["algorithm"] not in ("gauss-seidel", "jacobi"):
        problems.append(f"run.algorithm = {run['algorithm']!r}: must be gauss-seidel or jacobi")
    for key in ("passages", "block", "max_change_m", "min_block", "max_block"):
        v = run[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            problems.append(f"run.{key} = {v!r}: must be a number > 0")
    if not isinstance(run["checkpoint_every"], int) or run["checkpoint_every"] < 1:
        problems.append(f"run.checkpoint_every = {run['checkpoint_every']!r}: must be an integer >= 1")
    if problems:
        raise ScenarioError(problems)
    for key in ("passages", "block", "max_change_m", "min_block", "max_block"):
        run[key] = float(run[key])
    for sub in ("initial", "creepage"):
        if run[sub].get("file"):
            run[sub]["file"] = str((base_dir / run[sub]["file"]).resolve())

    physics = {s: v for s, v in doc.items() if s != "run"}
    flat = _flatten_physics(physics)
    offsets = physics.get("operation", {}).get("wheel_offsets_m")
    n = physics.get("numerics", {}).get("grid_points")
    structure = {"grid_points": n, "wheels": len(offsets) if offsets else None,
                 "wheel_offsets": [float(v) for v in offsets] if offsets else None}

    store = {k: flat[k] for k in ("sleeper.spacing_m", "numerics.grid_points") if k in flat}
    store.update({f"initial.{k}": v for k, v in run["initial"].items()})
    vehicle = {f"schedule.{k}": v for k, v in run["creepage"].items()}
    wheels = structure["wheels"] or 1
    for kind, key in (("creepage_long", "contact.creepage_long"), ("creepage_lat", "contact.creepage_lat"),
                      ("spin", "contact.spin_1_m")):
        if key in flat:
            for a in range(1, wheels + 1):
                vehicle[f"schedule.{kind}[{a}]"] = flat[key]
    fmu_dir = Path(fmu_dir) if fmu_dir else None
    comps = []
    for name, slave in COMPONENTS.items():
        params = {"store": store, "vehicle": vehicle}.get(name, dict(flat))
        fmu = str(fmu_dir / f"{slave}.fmu") if fmu_dir else None
        comps.append(Component(name, slave, fmu, params))
    return System(comps, [], structure, run, physics)


# ------------------------------------------------------------------ SSP ----

def _q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


def _ssv(component: Component) -> bytes:
    root = ET.Element(_q(SSV, "ParameterSet"), {"version": "1.0", "name": component.name})
    params = ET.SubElement(root, _q(SSV, "Parameters"))
    for name, value in component.parameters.items():
        p = ET.SubElement(params, _q(SSV, "Parameter"), {"name": name})
        if isinstance(value, bool):
            ET.SubElement(p, _q(SSV, "Boolean"), {"value": str(value).lower()})
        elif isinstance(value, int):
            ET.SubElement(p, _q(SSV, "Integer"), {"value": str(value)})
        elif isinstance(value, float):
            ET.SubElement(p, _q(SSV, "Real"), {"value": repr(value)})
        else:
            ET.SubElement(p, _q(SSV, "String"), {"value": str(value)})
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _read_ssv(data: bytes) -> dict[str, Any]:
    root = ET.fromstring(data)
    out = {}
    for p in root.iter(_q(SSV, "Parameter")):
        child = list(p)[0]
        kind, value = child.tag.split("}")[1], child.get("value")
        out[p.get("name")] = {"Real": float, "Integer": int, "Boolean": lambda v: v == "true",
                              "String": str}[kind](value)
    return out


def write_ssp(system: System, path: str | Path, variables: dict[str, dict[str, tuple[str, str]]]) -> Path:
    """Write the system as an SSP archive.

    ``variables[component][name] = (causality, type)`` lists each component's
    connectable variables (from its model description); connectors are
    written for the connected ones.
    """
    ET.register_namespace("ssd", SSD)
    ET.register_namespace("ssc", SSC)
    ET.register_namespace("ssv", SSV)
    path = Path(path)
    root = ET.Element(_q(SSD, "SystemStructureDescription"), {"version": "1.0", "name": "railrough"})
    sysel = ET.SubElement(root, _q(SSD, "System"), {"name": "railrough"})
    elements = ET.SubElement(sysel, _q(SSD, "Elements"))
    used: dict[str, set[str]] = {c.name: set() for c in system.components}
    for con in system.connections:
        used[con.source].add(con.output)
        used[con.target].add(con.input)
    for comp in system.components:
        el = ET.SubElement(elements, _q(SSD, "Component"), {
            "name": comp.name, "type": "application/x-fmu-sharedlibrary",
            "source": f"resources/{comp.slave}.fmu"})
        conns = ET.SubElement(el, _q(SSD, "Connectors"))
        for name, (causality, kind) in variables[comp.name].items():
            if name in used[comp.name]:
                c = ET.SubElement(conns, _q(SSD, "Connector"), {"name": name, "kind": causality})
                ET.SubElement(c, _q(SSC, kind))
        binds = ET.SubElement(el, _q(SSD, "ParameterBindings"))
        ET.SubElement(binds, _q(SSD, "ParameterBinding"), {"source": f"resources/{comp.name}.ssv"})
    cons = ET.SubElement(sysel, _q(SSD, "Connections"))
    for con in system.connections:
        ET.SubElement(cons, _q(SSD, "Connection"), {
            "startElement": con.source, "startConnector": con.output,
            "endElement": con.target, "endConnector": con.input})
    exp = ET.SubElement(root, _q(SSD, "DefaultExperiment"),
                        {"startTime": "0.0", "stopTime": repr(float(system.run["passages"]))})
    ann = ET.SubElement(ET.SubElement(exp, _q(SSC, "Annotations")), _q(SSC, "Annotation"), {"type": ANNOTATION})
    ann.text = json.dumps(system.settings(), sort_keys=True)
    ET.indent(root)
    tmp = path.with_suffix(".ssp.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ET.tostring(root, encoding="UTF-8", xml_declaration=True))
        done = set()
        for comp in system.components:
            zf.writestr(f"resources/{comp.name}.ssv", _ssv(comp))
            if comp.slave not in done and comp.fmu:
                zf.write(comp.fmu, f"resources/{comp.slave}.fmu")
                done.add(comp.slave)
    tmp.replace(path)
    return path


def read_ssp(path: str | Path, extract_to: str | Path) -> System:
    """Read an SSP archive written by :func:`write_ssp`; FMUs are extracted to ``extract_to``."""
    path, extract_to = Path(path), Path(extract_to)
    try:
        zf = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise ScenarioError([f"{path}: not an SSP archive: {exc}"]) from None
    with zf:
        root = ET.fromstring(zf.read("SystemStructure.ssd"))
        extract_to.mkdir(parents=True, exist_ok=True)
        comps = []
        for el in root.iter(_q(SSD, "Component")):
            source = el.get("source")
            fmu = None
            if source in zf.namelist():
                zf.extract(source, extract_to)
                fmu = str(extract_to / source)
            params: dict[str, Any] = {}
            for b in el.iter(_q(SSD, "ParameterBinding")):
                params.update(_read_ssv(zf.read(b.get("source"))))
            slave = Path(source).stem
            comps.append(Component(el.get("name"), slave, fmu, params))
        cons = [Connection(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
                           c.get("endConnector")) for c in root.iter(_q(SSD, "Connection"))]
        settings = None
        for ann in root.iter(_q(SSC, "Annotation")):
            if ann.get("type") == ANNOTATION:
                settings = json.loads(ann.text)
        if settings is None:
            raise ScenarioError([f"{path}: no {ANNOTATION} annotation (not written by railrough)"])
    return System(comps, cons, settings["structure"], settings["run"], settings.get("scenario", {}))
