"""SSP 1.0 archives of a system (:func:`write_ssp`, :func:`read_ssp`).

``SystemStructure.ssd`` holds the components, connectors and connections;
the FMUs lie under ``resources/``, one parameter set
``resources/<component>.ssv`` per component, and the files that parameters
name (:attr:`~.system.System.files`) under
``resources/files/<component>/``, their values written relative to the
archive.  Reading extracts the FMUs and those files and gives such a
parameter the extracted file's path.  The ``DefaultExperiment`` carries the
stop time and any annotations, which are handed through as text by their
type (the engine gives them no meaning; an application reads its own).

An archive is read as untrusted (:mod:`.archives`): a refused entry raises
:class:`~.archives.ArchiveRefused`; an archive that is not an SSP at all
raises :class:`SspError`.
"""

from __future__ import annotations

import shutil
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from .archives import Archive
from .guards import RunError
from .system import Component, Connection, System

__all__ = ["Ssp", "SspError", "write_ssp", "is_ssp", "read_ssp", "file_members", "FILES"]

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
#: Where the files that parameters name lie in the archive.
FILES = "resources/files"


class SspError(RunError):
    """An archive that is not a usable SSP; ``problems`` lists every reason, ``source`` names it."""

    def __init__(self, problems: list[str], source: str | Path | None = None):
        self.problems = list(problems)
        self.source = None if source is None else str(source)
        super().__init__(f"{self.source}: {'; '.join(self.problems)}" if self.source else "; ".join(self.problems))


@dataclass
class Ssp:
    """What an SSP archive holds besides the system.

    Attributes
    ----------
    system : System
        Components (FMU paths of the extracted files), connections, parameters.
    annotations : dict
        The text of each annotation of the default experiment, by its type.
    stop_time : float or None
        The default experiment's stop time.
    entries : set of str
        Every entry of the archive.
    extract_to : Path
        The folder the FMUs and files were extracted into.
    """

    system: System
    annotations: dict[str, str] = field(default_factory=dict)
    stop_time: float | None = None
    entries: set[str] = field(default_factory=set)
    extract_to: Path | None = None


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


def _read_ssv(root: ET.Element) -> dict[str, Any]:
    out = {}
    for p in root.iter(_q(SSV, "Parameter")):
        child = list(p)[0]
        kind, value = child.tag.split("}")[1], child.get("value")
        out[p.get("name")] = {"Real": float, "Integer": int, "Boolean": lambda v: v == "true",
                              "String": str}[kind](value)
    return out


def file_members(system: System) -> dict[str, tuple[Path, str]]:
    """``component.parameter`` -> (the file it names, its entry in the archive), for the files given."""
    out = {}
    for comp in system.components:
        for key in system.files:
            owner, _, name = key.partition(".")
            if owner == comp.name and comp.parameters.get(name):
                local = Path(comp.parameters[name])
                out[key] = (local, f"{FILES}/{comp.name}/{local.name}")
    return out


def is_ssp(path: str | Path) -> bool:
    """Whether ``path`` is a zip archive holding ``SystemStructure.ssd`` (what :func:`write_ssp` may replace)."""
    try:
        with zipfile.ZipFile(path) as zf:
            return "SystemStructure.ssd" in zf.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def write_ssp(system: System, path: str | Path, variables: dict[str, dict[str, tuple[str, str]]],
              annotations: dict[str, str] | None = None, stop_time: float | None = None) -> Path:
    """Write the system as an SSP archive (FMUs and the files its parameters name included).

    ``variables[component][name] = (causality, type)`` lists each component's
    connectable variables (from its model description); connectors are
    written for the connected ones.  ``annotations`` (type -> text) go into
    the default experiment with ``stop_time``.
    """
    ET.register_namespace("ssd", SSD)
    ET.register_namespace("ssc", SSC)
    ET.register_namespace("ssv", SSV)
    path = Path(path)
    root = ET.Element(_q(SSD, "SystemStructureDescription"), {"version": "1.0", "name": system.name})
    sysel = ET.SubElement(root, _q(SSD, "System"), {"name": system.name})
    elements = ET.SubElement(sysel, _q(SSD, "Elements"))
    used: dict[str, set[str]] = {c.name: set() for c in system.components}
    for con in system.connections:
        used[con.source].add(con.output)
        used[con.target].add(con.input)
    sources: dict[str, str] = {}  # FMU file -> its entry in the archive
    files = file_members(system)
    params: dict[str, dict[str, Any]] = {}
    for comp in system.components:
        # Without an FMU file (a model run by name) the source names the model's FMU, not included.
        entry = (sources.setdefault(str(Path(comp.fmu).resolve()), f"resources/{Path(comp.fmu).name}")
                 if comp.fmu else f"resources/{comp.model}.fmu")
        params[comp.name] = dict(comp.parameters)
        for key, (_, member) in files.items():
            owner, _, name = key.partition(".")
            if owner == comp.name:
                params[comp.name][name] = member
        el = ET.SubElement(elements, _q(SSD, "Component"), {
            "name": comp.name, "type": "application/x-fmu-sharedlibrary", "source": entry})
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
    experiment = {"startTime": "0.0"}
    if stop_time is not None:
        experiment["stopTime"] = repr(float(stop_time))
    exp = ET.SubElement(root, _q(SSD, "DefaultExperiment"), experiment)
    if annotations:
        anns = ET.SubElement(exp, _q(SSC, "Annotations"))
        for kind, text in annotations.items():
            ET.SubElement(anns, _q(SSC, "Annotation"), {"type": kind}).text = text
    ET.indent(root)
    tmp = path.with_suffix(".ssp.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ET.tostring(root, encoding="UTF-8", xml_declaration=True))
        for comp in system.components:
            zf.writestr(f"resources/{comp.name}.ssv", _ssv(Component(comp.name, parameters=params[comp.name])))
        for fmu, entry in sources.items():
            zf.write(fmu, entry)
        for local, member in files.values():
            zf.write(local, member)
    tmp.replace(path)
    return path


def read_ssp(path: str | Path, extract_to: str | Path) -> Ssp:
    """Read an SSP archive; its FMUs and files are extracted below ``extract_to``.

    A String parameter whose value is an entry under ``resources/files/``
    names a file: the file is extracted, the parameter gets its path and is
    listed in :attr:`~.system.System.files`.
    """
    path, extract_to = Path(path), Path(extract_to)
    try:
        archive = Archive(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise SspError([f"not an SSP archive: {exc}"], path) from None
    with archive:
        names = set(archive.names)
        if "SystemStructure.ssd" not in names:
            raise SspError(["no SystemStructure.ssd: not an SSP archive"], path)
        root = archive.read_xml("SystemStructure.ssd")
        if extract_to.exists():
            shutil.rmtree(extract_to)
        extract_to.mkdir(parents=True)
        comps, files = [], []
        for el in root.iter(_q(SSD, "Component")):
            source = el.get("source")
            fmu = None
            if source in names:
                archive.extract(extract_to, [source])
                fmu = str(extract_to / source)
            params: dict[str, Any] = {}
            for b in el.iter(_q(SSD, "ParameterBinding")):
                if b.get("source") in names:
                    params.update(_read_ssv(archive.read_xml(b.get("source"))))
            for name, member in params.items():
                if isinstance(member, str) and member.startswith(FILES + "/"):
                    if member not in names:
                        raise SspError([f"{el.get('name')}.{name} = {member!r}: no such file in the archive"], path)
                    archive.extract(extract_to, [member])
                    params[name] = str(extract_to / member)
                    files.append(f"{el.get('name')}.{name}")
            comps.append(Component(el.get("name"), None, fmu, params))
        cons = [Connection(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
                           c.get("endConnector")) for c in root.iter(_q(SSD, "Connection"))]
        stop = None
        for exp in root.iter(_q(SSD, "DefaultExperiment")):
            stop = exp.get("stopTime")
        annotations = {ann.get("type"): ann.text or "" for ann in root.iter(_q(SSC, "Annotation"))}
    system = System(comps, cons, files, root.get("name") or "system")
    return Ssp(system, annotations, None if stop is None else float(stop), names, extract_to)
