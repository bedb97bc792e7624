"""The railrough FMUs by name, with their structure fixed at build time.

:func:`slave_class` makes the concrete slave class of an FMU for a grid size,
number of wheels and bays of the period; the FMU build writes a script defining the same class,
and the orchestrator's in-process ("local") backend loads this function by
name to run the same classes without FMI binaries.
"""

from __future__ import annotations

import hashlib
import importlib
from typing import Sequence

__all__ = ["FMU_NAMES", "slave_class", "built_slave", "structure_defaults", "module_name"]

#: FMU name -> (module relative to this package, class) of its slave.
FMU_NAMES: dict[str, tuple[str, str]] = {
    "RoughnessStore": (".roughness_store", "RoughnessStore"),
    "TrackDynamics": (".track_dynamics", "TrackDynamics"),
    "ContactWear": (".contact_wear", "ContactWear"),
    "VehicleCreepage": (".vehicle_creepage", "VehicleCreepage"),
    "WheelsetDynamics": (".wheelset_dynamics", "WheelsetDynamics"),
}

#: Wheel offsets of the paper's four-wheel case (Class 87: bogie wheelbase 3.3 m, bogie centres 10 m).
CLASS87_OFFSETS_M = (0.0, 3.3, 10.0, 13.3)


def structure_defaults(grid_points: int | None = None, wheels: int | None = None,
                       wheel_offsets: Sequence[float] | None = None, bays: int | None = None) -> dict:
    """Complete structural settings from the defaults of the parameter set: ``grid_points`` per bay,
    the wheel offsets, the ``bays`` of the period (``cell.bays``), and the bands of the period's grid."""
    # the installed physics, loaded when a structure is completed: a host that runs FMUs imports this
    # registry and must not load the physics the FMUs carry copies of
    from ..components import roughness as rg
    from ..components.config.parameters import default_document

    doc = default_document()
    n = int(grid_points or doc["numerics"]["grid_points"])
    if wheel_offsets is not None:
        offsets = tuple(float(v) for v in wheel_offsets)
    else:
        default = tuple(float(v) for v in doc["operation"]["wheel_offsets_m"])
        w = int(wheels or len(default))
        if w == len(default):
            offsets = default
        elif w == len(CLASS87_OFFSETS_M):
            offsets = CLASS87_OFFSETS_M
        else:
            raise ValueError(f"--wheels {w}: give the offsets with --wheel-offsets")
    if wheels is not None and int(wheels) != len(offsets):
        raise ValueError(f"--wheels {wheels} but {len(offsets)} wheel offsets")
    nb = int(bays or doc["cell"]["bays"])
    length = nb * float(doc["sleeper"]["spacing_m"])
    jb = rg.band_of_harmonics([1, nb * n // 2], length)
    return {"grid_points": n, "wheels": len(offsets), "wheel_offsets": offsets, "bays": nb,
            "band_first": int(jb[0]), "band_last": int(jb[1])}


def class_attributes(structure: dict) -> dict:
    bays = int(structure.get("bays", 1))
    return {
        "GRID_POINTS": int(structure["grid_points"]) * bays,
        "BAYS": bays,
        "WHEELS": int(structure["wheels"]),
        "WHEEL_OFFSETS": tuple(float(v) for v in structure["wheel_offsets"]),
        "BAND_FIRST": int(structure["band_first"]),
        "BAND_LAST": int(structure["band_last"]),
    }


def module_name(name: str, structure: dict) -> str:
    """Unique script module name of an FMU (all pythonfmu FMUs share one interpreter)."""
    offsets = ",".join(repr(float(v)) for v in structure["wheel_offsets"])
    digest = hashlib.sha1(offsets.encode()).hexdigest()[:8]
    bays = int(structure.get("bays", 1))
    cell = f"_b{bays}" if bays != 1 else ""
    return f"railrough_fmu_{name.lower()}_n{structure['grid_points']}{cell}_w{structure['wheels']}_{digest}"


def slave_class(name: str, **structure):
    """The concrete slave class of FMU ``name`` for the given structure."""
    if name not in FMU_NAMES:
        raise KeyError(f"unknown FMU {name!r}; known: {', '.join(FMU_NAMES)}")
    mod, cls = FMU_NAMES[name]
    base = getattr(importlib.import_module(mod, __package__), cls)
    full = structure_defaults(structure.get("grid_points"), structure.get("wheels"),
                              structure.get("wheel_offsets"), structure.get("bays"))
    for key in ("band_first", "band_last"):
        if key in structure:
            full[key] = structure[key]
    return type(name, (base,), {**class_attributes(full), "__module__": module_name(name, full)})


_BUILT: dict[str, type] = {}


def built_slave(name: str, **structure):
    """The slave class an FMU runs (``runtime.json``: this factory and the FMU's structure), made once."""
    key = repr((name, sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in structure.items())))
    if key not in _BUILT:
        _BUILT[key] = slave_class(name, **structure)
    return _BUILT[key]
