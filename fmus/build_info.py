"""What an FMU built by railrough says of its build (the ``Tool name="railrough"`` annotation).

:func:`build_annotation` reads the vendor annotation that the FMU build writes
into ``modelDescription.xml`` (the model, the railrough version and the
structure), from a model description already parsed by the caller;
:func:`structure_of` turns it into the structure of
:func:`.registry.slave_class`; :func:`old_build_problem` says why an FMU of an
old railrough build cannot run.
"""

from __future__ import annotations

import json
from typing import Any
from xml.etree import ElementTree as ET

from .. import __version__

__all__ = ["build_annotation", "structure_of", "old_build_problem"]

#: The structure keys of a build annotation -> the keyword of :func:`.registry.slave_class`.
_STRUCTURE = {"GRID_POINTS": "grid_points", "WHEELS": "wheels", "WHEEL_OFFSETS": "wheel_offsets",
              "BAYS": "bays", "BAND_FIRST": "band_first", "BAND_LAST": "band_last"}


def build_annotation(root: ET.Element) -> dict[str, Any] | None:
    """The ``Tool name="railrough"`` build annotation of a parsed model description, or None."""
    for tool in root.iter("Tool"):
        build = tool.find("Build")
        if tool.get("name") == "railrough" and build is not None:
            out: dict[str, Any] = {**build.attrib, "model": root.get("modelName")}
            if "structure" in out:
                out["structure"] = json.loads(out["structure"])
            return out
    return None


def structure_of(build: dict[str, Any]) -> dict[str, Any]:
    """The slave class's structure recorded in a build annotation (only what it records)."""
    built = build.get("structure", {})
    out = {key: built[name] for name, key in _STRUCTURE.items() if built.get(name) is not None}
    if "grid_points" in out:  # GRID_POINTS covers the period, grid_points is per bay
        out["grid_points"] = int(out["grid_points"]) // int(out.get("bays", 1))
    return out


#: The first release whose FMUs run on railrough's own binary and carry their code.
SELF_CONTAINED = (0, 3)


def old_build_problem(root: ET.Element) -> str | None:
    """Why an FMU of an old railrough build cannot run (``root``: its model description), or None."""
    if root.get("author") != "railrough":
        return None
    build = build_annotation(root)
    if build is None:
        return (f"was built by railrough {root.get('version')} and imports its old top-level modules "
                f"(fmus.*); rebuild it with `railrough build-fmus` (railrough {__version__})")
    try:
        release = tuple(int(p) for p in str(build.get("version", "")).split(".")[:2])
    except ValueError:
        release = (0, 0)
    if release < SELF_CONTAINED:
        return (f"was built by railrough {build.get('version')} on pythonfmu's binary and runs the railrough "
                f"installed where it is loaded; rebuild it with `railrough build-fmus` (railrough {__version__})")
    return None
