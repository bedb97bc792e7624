"""One steady wheel/rail contact of a parameter set (``railrough contact``), without co-simulation.

:func:`option_problems` checks the command's options against the parameter
table; :func:`steady_contact` solves the contact with the tangential model
given (:func:`railrough.components.contact.wear.steady_contact`).
"""

from __future__ import annotations

import math
from typing import Any

from .scenarios import check, choices

__all__ = ["MODELS", "RANGES", "USED_BY", "option_problems", "steady_contact"]

MODELS = choices("contact.model")
#: Options checked against the range of a parameter of the table.
RANGES = {"creepage_long": "contact.creepage_long", "creepage_lat": "contact.creepage_lat",
          "spin": "contact.spin_1_m"}
#: Options that only some models use.
USED_BY = {"creepage_lat": ("fastsim",), "spin": ("fastsim",)}


def option_problems(normal_force: float, model: str, options: dict[str, float | None]) -> list[str]:
    """What is wrong with the normal force and the creepage options (``options``: by :data:`RANGES` key)."""
    problems = []
    if not (math.isfinite(normal_force) and normal_force > 0.0):
        problems.append(f"--normal-force = {normal_force!r}: outside the allowed range (0, inf), finite")
    for dest, key in RANGES.items():
        value = options.get(dest)
        if value is None:
            continue
        option = "--" + dest.replace("_", "-")
        problems += check(key, value, option)
        if dest in USED_BY and model not in USED_BY[dest]:
            problems.append(f"{option} = {value!r}: the {model} model ignores it; it is used by "
                            f"{', '.join(USED_BY[dest])} (--model {USED_BY[dest][0]})")
    return problems


def steady_contact(params, normal_force: float, creepage_long: float | None, creepage_lat: float | None,
                   spin: float | None, model: str) -> dict[str, Any]:
    """The steady contact's patch, forces, adhesion and wear (raises ValueError for a contact it cannot solve)."""
    # the contact models (numpy), loaded when a contact is solved: `railrough contact` checks its options without them
    from railrough.components.contact.wear import steady_contact as solve

    return solve(params, normal_force, creepage_long, creepage_lat, spin, model=model)
