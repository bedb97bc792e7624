"""Build the railrough FMUs: ``railrough build-fmus --out DIR``.

Each FMU is a pythonfmu slave class with its structure fixed (grid points,
wheels, wheel offsets, bands), packaged with railrough's own FMI binary
(:mod:`railrough.fmus.runtime`):

- ``modelDescription.xml``: pythonfmu's description of the class, completed
  with what pythonfmu does not write (``UnitDefinitions`` and every real's
  unit, ``ModelStructure/InitialUnknowns``, a ``DefaultExperiment``, the
  requirements, and the ``Tool name="railrough"`` annotation of the build);
- ``binaries/linux64/<Name>.so``: the binary, compiled once per build;
- ``resources/``: the code the FMU runs under a private package name
  (:mod:`railrough.fmus.runtime.embed`) and the module that loads it,
  ``runtime.json`` (the slave, the requirements, the build's Python) and
  ``runtime.txt`` (what the binary reads: that module, and the Python library
  and interpreter to start in a host without Python).

An FMU is self-contained: the Python that loads it needs numpy and scipy, not
railrough.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shutil
import site
import sys
import sysconfig
import tempfile
import uuid
import zipfile
from pathlib import Path
from typing import Iterable, Sequence
from xml.etree import ElementTree as ET

from .. import __version__
from . import registry
from ._parameters import UNITS
from ._pythonfmu import __version__ as PYTHONFMU_VERSION
from .runtime import compile as native
from .runtime import embed
from .runtime.bridge import RUNTIME_FILE, RUNTIME_JSON

__all__ = ["build_fmus", "cached_fmus", "cache_root", "complete_model_description", "TOOL", "DEFAULT_EXPERIMENT"]

#: The vendor annotation naming the railrough build of an FMU (read by the master).
TOOL = "railrough"
#: One block of the default scenario: what ``fmpy simulate X.fmu`` runs.
DEFAULT_EXPERIMENT = {"startTime": "0.0", "stopTime": "10000.0", "stepSize": "10000.0"}
REQUIREMENT = ("Runs in a Python (CPython >= 3.10) with the packages {requires}; the FMU carries the "
               "railrough {version} code it runs.")
MODEL_OPTIONS = {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True, "needsExecutionTool": True,
                 "canHandleVariableCommunicationStepSize": True}


def build_fmus(out: str | Path, grid_points: int | None = None, wheels: int | None = None,
               wheel_offsets: Sequence[float] | None = None,
               names: Iterable[str] | None = None, bays: int | None = None) -> list[Path]:
    """Build the FMUs into ``out/<Name>.fmu`` and return their paths (``grid_points`` per bay, ``bays`` in
    the period)."""
    structure = registry.structure_defaults(grid_points, wheels, wheel_offsets, bays)
    attrs = registry.class_attributes(structure)
    folder = native.platform_folder()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = embed.package_files()
    package = embed.package_name(files)
    paths = []
    with tempfile.TemporaryDirectory(prefix="railrough_build_") as tmp:
        binary = native.compile_binary(Path(tmp) / "fmi2_python.so").read_bytes()
        for name in names or registry.FMU_NAMES:
            cls = registry.slave_class(name, **structure)
            slave = cls(instance_name="build")
            guid = f"{{{uuid.uuid4()}}}"
            slave.guid = guid.strip("{}")
            root = slave.to_xml(MODEL_OPTIONS)
            root.set("guid", guid)
            root.set("generationTool", f"railrough {__version__} (pythonfmu {PYTHONFMU_VERSION})")
            root.find("CoSimulation").set("modelIdentifier", name)
            complete_model_description(root, slave.units, ranges=slave.ranges(), build={
                "version": __version__, "package": f"railrough.fmus{registry.FMU_NAMES[name][0]}", "structure": attrs,
                "stateful": cls.STATEFUL})
            runtime = {
                "model": name, "guid": guid, "railrough": __version__, "pythonfmu": PYTHONFMU_VERSION,
                "slave": f"{package}.fmus.registry:built_slave",
                "arguments": {"name": name, **{k: list(v) if isinstance(v, tuple) else v
                                               for k, v in structure.items()}},
                "requires": list(embed.REQUIREMENTS), "python": sys.version.split()[0],
                "site": _site_folders(),
            }
            paths.append(_write_fmu(out / f"{name}.fmu", root, binary, folder, files, package, runtime))
    return paths


def cache_root(cache: str | Path | None = None) -> Path:
    """The folder of railrough's caches: ``cache``, else ``$RAILROUGH_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/railrough``, else ``~/.cache/railrough``."""
    if cache:
        return Path(cache)
    if os.environ.get("RAILROUGH_CACHE_DIR"):
        return Path(os.environ["RAILROUGH_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "railrough"


def build_key(structure: dict) -> dict:
    """What an FMU build depends on: the code it carries, the binary's source, the Python it records
    for hosts without one, and the structure."""
    files = embed.package_files()
    return {"package": embed.package_name(files),
            "binary": hashlib.sha256(native.SOURCE.read_bytes() + " ".join(native.CFLAGS).encode()).hexdigest(),
            "python": sys.executable, "libpython": _libpython(),
            "structure": registry.class_attributes(structure)}


def cached_fmus(grid_points: int | None = None, wheels: int | None = None,
                wheel_offsets: Sequence[float] | None = None, cache: str | Path | None = None,
                bays: int | None = None) -> Path:
    """The folder of the four FMUs of a structure, built once per build (:func:`build_key`) and reused.

    The FMUs are built into a temporary folder of the cache and renamed into
    place, so that a build stopped half-way or two builds at once leave a
    complete folder or none.
    """
    structure = registry.structure_defaults(grid_points, wheels, wheel_offsets, bays)
    key = build_key(structure)
    text = json.dumps(key, sort_keys=True)
    folder = cache_root(cache) / "fmus" / hashlib.sha256(text.encode()).hexdigest()[:16]
    def complete() -> bool:
        return (folder / "built.json").is_file() and all((folder / f"{n}.fmu").is_file() for n in registry.FMU_NAMES)

    if complete():
        return folder
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    try:
        build_fmus(tmp, structure["grid_points"], wheel_offsets=structure["wheel_offsets"], bays=structure["bays"])
        (tmp / "built.json").write_text(text)
        if complete():
            return folder  # another build completed it meanwhile: keep that one
        if folder.exists():
            shutil.rmtree(folder)  # a folder left incomplete
        os.replace(tmp, folder)
    except OSError:
        if not complete():  # not another build's complete folder
            raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return folder


def _site_folders() -> list[str]:
    folders = list(site.getsitepackages())
    user = site.getusersitepackages()
    return [f for f in folders + [user] if Path(f).is_dir()]


def _libpython() -> str:
    """The shared Python library of this interpreter (for hosts without Python), or ''."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return ""
    name = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY") or ""
    path = Path(sysconfig.get_config_var("LIBDIR") or "") / name
    return str(path) if name and path.is_file() else ""


def _write_fmu(target: Path, root: ET.Element, binary: bytes, folder: str, files: dict[str, bytes], package: str,
               runtime: dict) -> Path:
    ET.indent(root)
    name = runtime["model"]
    boot, source = embed.boot_module(package)
    lines = [f"bridge={boot}", f"libpython={_libpython()}", f"executable={sys.executable}"]
    tmp = target.with_suffix(".fmu.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("modelDescription.xml", ET.tostring(root, encoding="UTF-8", xml_declaration=True))
        zf.writestr(f"binaries/{folder}/{name}.so", binary)
        zf.writestr(f"resources/{RUNTIME_FILE}", "\n".join(lines) + "\n")
        zf.writestr(f"resources/{RUNTIME_JSON}", json.dumps(runtime, indent=1, sort_keys=True))
        zf.writestr(f"resources/{boot}.py", source)
        for rel, data in files.items():
            zf.writestr(f"resources/{package}/{rel}", data)
    tmp.replace(target)
    return target


def _limit(bound: float, is_open: bool, towards: float) -> str | None:
    """An FMI ``min``/``max`` for a bound: itself if closed, the next number inside if open, None if infinite."""
    if math.isinf(bound):
        return None
    return repr(float(math.nextafter(bound, towards)) if is_open else float(bound))


def complete_model_description(root: ET.Element, units: dict[str, str], build: dict | None = None,
                               ranges: dict[str, tuple[float, float, bool, bool]] | None = None) -> None:
    """Complete a model description written by pythonfmu, in place.

    Adds what pythonfmu does not write: unit definitions and the unit of every
    real variable, the ``min`` and ``max`` of every parameter and input with a
    declared range (``ranges``: an open bound as the next number inside it),
    ``ModelStructure/InitialUnknowns``, a ``DefaultExperiment``
    (one block of passages), the requirements in the description, and a
    vendor annotation ``Tool name="railrough"`` recording the railrough
    version, the slave's module and the structure (``build``).
    """
    used = sorted({u for u in units.values() if u and u != "1"})
    defs = ET.Element("UnitDefinitions")
    for u in used:
        unit = ET.SubElement(defs, "Unit", name=u)
        ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in UNITS[u].items()})
    children = list(root)
    pos = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
    root.insert(pos, defs)
    if build is not None:
        requirement = REQUIREMENT.format(requires=", ".join(embed.REQUIREMENTS), version=build["version"])
        root.set("description", f"{root.get('description', '')}. {requirement}")
        for old in root.findall("DefaultExperiment"):
            root.remove(old)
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
        numeric = real if real is not None else var.find("Integer")
        if numeric is not None and ranges and var.get("name") in ranges:
            lo, hi, lo_open, hi_open = ranges[var.get("name")]
            for attr, text in (("min", _limit(lo, lo_open, math.inf)), ("max", _limit(hi, hi_open, -math.inf))):
                if text is not None:
                    numeric.set(attr, text if real is not None else str(int(float(text)) + (
                        1 if attr == "min" and lo_open else -1 if attr == "max" and hi_open else 0)))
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


def main(argv: list[str] | None = None) -> int:
    """``python -m railrough.fmus.build --out DIR [--grid-points N] [--wheels W] [--wheel-offsets a,b,..]
    [--bays B]``."""
    p = argparse.ArgumentParser(prog="python -m railrough.fmus.build", description="Build the railrough FMUs.")
    p.add_argument("--out", required=True)
    p.add_argument("--grid-points", type=int)
    p.add_argument("--wheels", type=int)
    p.add_argument("--wheel-offsets", help="comma-separated offsets in m, first 0")
    p.add_argument("--bays", type=int, help="sleeper bays in the period (cell.bays; grid points are per bay)")
    p.add_argument("--only", action="append", help="build only this FMU (repeatable)")
    args = p.parse_args(argv)
    offsets = [float(v) for v in args.wheel_offsets.split(",")] if args.wheel_offsets else None
    try:
        paths = build_fmus(args.out, args.grid_points, args.wheels, offsets, args.only, args.bays)
    except (ValueError, KeyError, native.BuildError) as exc:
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
