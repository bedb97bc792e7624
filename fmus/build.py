"""Build the railrough FMUs: ``railrough build-fmus --out DIR``.

For each FMU a small script defining the concrete slave class (structure
fixed: grid points, wheels, wheel offsets, bands) is written under a unique
module name and packaged by pythonfmu.  The FMU's ``modelDescription.xml`` is
then completed with what pythonfmu does not write: ``UnitDefinitions``, the
``unit`` of every real variable and ``ModelStructure/InitialUnknowns``.

The FMUs run the slave classes of this package inside the importing Python
process: they need an environment where ``railrough`` is installed.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import zipfile
from pathlib import Path
from typing import Iterable, Sequence
from xml.etree import ElementTree as ET

from railrough import __version__

from . import registry
from ._parameters import UNITS

__all__ = ["build_fmus", "complete_model_description"]

_SCRIPT = '''"""{name} FMU of railrough {version} (written by railrough build-fmus)."""
try:
    from {module} import {cls} as _{cls}Base
except ImportError as exc:
    _MESSAGE = ("the {name} FMU runs the Python package railrough {version} in the Python environment that "
                "loads it; install it there (pip install railrough=={version}, or pip install . in its "
                f"source folder): {{exc}}")
    import sys as _sys

    print(_MESSAGE, file=_sys.stderr)  # a host that logs nothing still shows why
    raise ImportError(_MESSAGE) from exc

# pythonfmu 0.7 releases one reference to this module's namespace each time it
# looks the slave class up (once per fmi2Instantiate).  Hold a few references
# and add one per instance so that the namespace is never freed.
_NAMESPACE_REFERENCES = [globals()] * 4


class {name}(_{cls}Base):
    GRID_POINTS = {GRID_POINTS}
    WHEELS = {WHEELS}
    WHEEL_OFFSETS = {WHEEL_OFFSETS!r}
    BAND_FIRST = {BAND_FIRST}
    BAND_LAST = {BAND_LAST}

    def __init__(self, **kwargs):
        _NAMESPACE_REFERENCES.append(globals())
        super().__init__(**kwargs)
'''

#: The vendor annotation naming the railrough build of an FMU (read by the master).
TOOL = "railrough"
#: One block of the default scenario: what ``fmpy simulate X.fmu`` runs.
DEFAULT_EXPERIMENT = {"startTime": "0.0", "stopTime": "10000.0", "stepSize": "10000.0"}
REQUIREMENT = ("Runs in a Python environment with the package railrough {version} installed "
               "(pip install railrough=={version}).")


def build_fmus(out: str | Path, grid_points: int | None = None, wheels: int | None = None,
               wheel_offsets: Sequence[float] | None = None,
               names: Iterable[str] | None = None) -> list[Path]:
    """Build the FMUs into ``out/<Name>.fmu`` and return their paths."""
    import pythonfmu
    from pythonfmu import FmuBuilder

    if not FmuBuilder.has_binary():
        # pythonfmu embeds a copy of its Python part in every FMU and puts the FMU's resources first on
        # sys.path when the FMU is instantiated: imported from there it has no binaries to build with.
        raise RuntimeError(
            f"pythonfmu was imported from {Path(pythonfmu.__file__).parent}, which holds no FMU binary for "
            "this platform (an FMU's embedded copy, loaded when an FMU ran in this process before pythonfmu "
            "was imported): build the FMUs in a fresh process (`railrough build-fmus`) or import pythonfmu "
            "before running FMUs")
    structure = registry.structure_defaults(grid_points, wheels, wheel_offsets)
    attrs = registry.class_attributes(structure)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in names or registry.FMU_NAMES:
        cls = registry.slave_class(name, **structure)
        with tempfile.TemporaryDirectory(prefix="railrough_build_") as tmp:
            script = Path(tmp) / f"{registry.module_name(name, structure)}.py"
            module, cls_name = registry.FMU_NAMES[name]
            script.write_text(_SCRIPT.format(name=name, module=module, cls=cls_name, version=__version__,
                                             **attrs))
            FmuBuilder.build_FMU(script, dest=tmp, canGetAndSetFMUstate=True, canSerializeFMUstate=True)
            built = Path(tmp) / f"{name}.fmu"
            target = out / f"{name}.fmu"
            complete_model_description(built, cls(instance_name="build").units,
                                       {"version": __version__, "package": module, "structure": attrs,
                                        "stateful": cls.STATEFUL})
            shutil.move(str(built), target)
        paths.append(target)
    return paths


def complete_model_description(fmu: Path, units: dict[str, str], build: dict | None = None) -> None:
    """Complete a built FMU's model description in place.

    Adds what pythonfmu does not write: unit definitions and the unit of every
    real variable, ``ModelStructure/InitialUnknowns``, a ``DefaultExperiment``
    (one block of passages), the requirement in the description, and a
    vendor annotation ``Tool name="railrough"`` recording the railrough
    version, the slave's module and the structure (``build``).
    """
    with zipfile.ZipFile(fmu) as zf:
        members = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    root = ET.fromstring(members["modelDescription.xml"])
    used = sorted({u for u in units.values() if u and u != "1"})
    defs = ET.Element("UnitDefinitions")
    for u in used:
        unit = ET.SubElement(defs, "Unit", name=u)
        ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in UNITS[u].items()})
    children = list(root)
    pos = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
    root.insert(pos, defs)
    if build is not None:
        root.set("description", f"{root.get('description', '')}. {REQUIREMENT.format(version=build['version'])}")
        children = list(root)
        pos = next(i for i, c in enumerate(children) if c.tag == "ModelVariables")
        vendor = ET.Element("VendorAnnotations")
        tool = ET.SubElement(vendor, "Tool", name=TOOL)
        ET.SubElement(tool, "Build", version=build["version"], package=build["package"],
                      structure=json.dumps(build["structure"], sort_keys=True))
        root.insert(pos, vendor)
        root.insert(pos, ET.Element("DefaultExperiment", DEFAULT_EXPERIMENT))
    initial = []
    for index, var in enumerate(root.find("ModelVariables"), start=1):
        u = units.get(var.get("name"))
        real = var.find("Real")
        if real is not None and u and u != "1":
            real.set("unit", u)
        if var.get("causality") in ("output", "calculatedParameter") and var.get("initial") in (None, "calculated",
                                                                                                 "approx"):
            initial.append(index)
    structure = root.find("ModelStructure")
    if build is not None and build.get("stateful"):
        # The outputs of a stateful slave (profile, passage count) do not depend on its inputs
        # within a step: masters may read them before setting its inputs (FMI 2.0 Sec. 2.2.8).
        for unknown in structure.iter("Unknown"):
            unknown.set("dependencies", "")
    if initial:
        node = ET.SubElement(structure, "InitialUnknowns")
        for index in initial:
            ET.SubElement(node, "Unknown", index=str(index))
    ET.indent(root)
    members["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    tmp.replace(fmu)


def main(argv: list[str] | None = None) -> int:
    """``python -m railrough.fmus.build --out DIR [--grid-points N] [--wheels W] [--wheel-offsets a,b,..]``."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m railrough.fmus.build", description="Build the railrough FMUs.")
    p.add_argument("--out", required=True)
    p.add_argument("--grid-points", type=int)
    p.add_argument("--wheels", type=int)
    p.add_argument("--wheel-offsets", help="comma-separated offsets in m, first 0")
    p.add_argument("--only", action="append", help="build only this FMU (repeatable)")
    args = p.parse_args(argv)
    offsets = [float(v) for v in args.wheel_offsets.split(",")] if args.wheel_offsets else None
    try:
        paths = build_fmus(args.out, args.grid_points, args.wheels, offsets, args.only)
    except (ValueError, KeyError) as exc:
        print(f"build-fmus: {exc}")
        return 1
    except OSError as exc:
        print(f"build-fmus: {exc.filename or args.out}: {exc.strerror or exc}")
        return 1
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
