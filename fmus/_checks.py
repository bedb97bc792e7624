"""Checking an FMU's values: parameters against the parameter table, inputs against the signal table, the
structure against the build.

A part of :class:`~railrough.fmus._base.RailroughSlave`.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from ..components.config import parameter_table as table
from ..errors import RailroughError
from ._pythonfmu import Fmi2Causality

__all__ = ["Checks", "InputError", "declared_problems"]


class InputError(RailroughError, ValueError):
    """An input value outside its allowed range (FMI 2.0 ``fmi2Error``, whatever the call)."""


class Checks:
    """Every value a slave holds, checked against its declaration."""

    _unchecked = True  # an input changed since the last check

    def ranges(self) -> dict[str, tuple[float, float, bool, bool]]:
        """The allowed range of each numeric parameter and input that has one: (lowest, highest, lower
        open, upper open), from the parameter table and the signal table (for the model description)."""
        out = {}
        for name, decl in self._declared.items():
            if decl.kind in ("real", "integer"):
                out[name] = decl.bounds()
        for vr, var in self.vars.items():
            base, _, index = var.name.partition("[")
            if var.name in out:
                continue
            if var.causality == Fmi2Causality.input and base in self._signals:
                out[var.name] = table.signal_bounds(self._signals[base])
            elif var.causality == Fmi2Causality.parameter and base in self._param_declarations:
                decl = self._param_declarations[base]
                if decl.kind in ("real", "integer", "reals"):
                    out[var.name] = decl.bounds()
        return out

    def check_declared(self) -> None:
        """Raise ValueError listing every declared parameter outside its allowed range."""
        problems = []
        for name, decl in self._declared.items():
            problems += declared_problems(decl, name, self._params[name])
        if problems:
            raise ValueError("; ".join(problems))

    def check_structure(self) -> None:
        """The grid size and the bays are structural: their parameters must keep the values the FMU was
        built for."""
        for name in ("numerics.grid_points", "cell.bays"):
            problems = self._structure_problems(name, self._params.get(name))
            if problems:
                raise ValueError(problems[0])

    def _structure_problems(self, name: str, value: Any) -> list[str]:
        per_bay = self.GRID_POINTS // self.BAYS
        if name == "numerics.grid_points" and value is not None and value != per_bay:
            return [f"parameter numerics.grid_points = {value!r}: this FMU was built for {per_bay} points per "
                    "bay (structural); rebuild it with --grid-points"]
        if name == "cell.bays" and value is not None and value != self.BAYS:
            return [f"parameter cell.bays = {value!r}: this FMU was built for a period of {self.BAYS} bay(s) "
                    "(structural); rebuild it with --bays"]
        return []

    def check_inputs(self) -> None:
        """Raise :class:`InputError` naming the first input element not finite or outside the range of
        its signal (:mod:`railrough.components.config.signal_table`).

        Checks only after an input changed (a block reads its inputs once).
        """
        if not self._unchecked:
            return
        values = [(name, np.asarray(self._scalars[name], dtype=float).reshape(1), True)
                  for name in self._input_scalars]
        values += [(name, self._arrays[name], False) for name in self._input_arrays]
        for name, arr, scalar in values:
            sig = self._signals.get(name)
            lo, hi, lo_open, hi_open = table.signal_bounds(sig) if sig is not None else (-math.inf, math.inf, True, True)
            with np.errstate(invalid="ignore"):
                ok = np.isfinite(arr) & ((arr > lo) if lo_open else (arr >= lo)) & ((arr < hi) if hi_open else (arr <= hi))
            if ok.all():
                continue
            idx = tuple(int(i) for i in np.argwhere(~ok)[0])
            label = name if scalar else f"{name}[{','.join(str(i + 1) for i in idx)}]"
            value = float(arr[idx])
            problems = table.check_signal(sig, value, label) if sig is not None else [f"input {label} = {value!r} is not finite"]
            raise InputError(problems[0])
        self._unchecked = False


def declared_problems(decl: table.Declaration, name: str, value: Any) -> list[str]:
    """Problems of the FMU parameter ``name`` carrying the declared setting ``decl``."""
    if decl.kind == "mix":
        try:
            value = json.loads(value)
        except ValueError as exc:
            return [f"parameter {name}: not JSON: {exc}"]
    return decl.check(value, label=f"parameter {name}")
