"""FMU parameters from the parameter table.

Each declaration of :mod:`railrough.components.config.parameter_table` becomes the
FMU parameter :attr:`~railrough.components.config.parameter_table.Declaration.fmi`
(``rail.density_kg_m3``; the run settings carried by a slave under their FMU
name, ``initial.kind``) with the table's unit and a description that states
the meaning, the allowed range and the source.  List values
(``operation.wheel_offsets_m``) are scalarised 1-based,
``operation.wheel_offsets_m[1]`` .. (:func:`railrough.components.config.scenario.flatten`).
"""

from __future__ import annotations

from typing import Any, Iterator

from ..components.config import parameter_table as table
from ..components.config.scenario import flatten

__all__ = ["UNITS", "describe", "parameter_items"]

#: SI base-unit exponents of every unit used by the FMUs (FMI 2 ``BaseUnit``).
UNITS: dict[str, dict[str, int]] = {
    "m": {"m": 1}, "N": {"kg": 1, "m": 1, "s": -2}, "1/m": {"m": -1},
    "Pa": {"kg": 1, "m": -1, "s": -2}, "kg": {"kg": 1}, "kg/m3": {"kg": 1, "m": -3},
    "m2": {"m": 2}, "m4": {"m": 4}, "N/m": {"kg": 1, "s": -2}, "Hz": {"s": -1},
    "m/s": {"m": 1, "s": -1}, "kg/(N.m)": {"m": -2, "s": 2}, "s": {"s": 1}, "dB": {}, "1": {},
    "kg.m2": {"kg": 1, "m": 2}, "N.m/rad": {"kg": 1, "m": 2, "s": -2}, "1/N": {"kg": -1, "m": -1, "s": 2},
}


def describe(decl: table.Declaration) -> str:
    """The FMU description of a declared parameter: meaning, allowed values, source."""
    return f"{decl.description}; allowed: {decl.range_text()}; source: {decl.source}"


def parameter_items(document: dict[str, dict[str, Any]]) -> Iterator[tuple[str, Any, str, str]]:
    """``(fmi_name, value, unit, description)`` of every scalar of a physics document."""
    for name, value in flatten(document).items():
        key, _, index = name.partition("[")
        decl = table.by_key(key)
        what = "bay" if decl.section == "cell" else "wheel"
        desc = describe(decl) + (f"; {what} {index.rstrip(']')}" if index else "")
        yield name, float(value) if decl.kind == "reals" else value, decl.unit, desc
