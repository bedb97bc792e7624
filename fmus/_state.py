"""An FMU's state (``fmi2GetFMUstate`` / ``fmi2SerializeFMUstate``): a JSON document holding every parameter and
input value and the slave's internal arrays (floats written with ``repr`` round-trip exactly); nothing is pickled.

A part of :class:`~railrough.fmus._base.RailroughSlave`.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

__all__ = ["State", "STATE_FORMAT"]

STATE_FORMAT = "railrough-fmu-state/2"


class State:
    """Saving and restoring a slave."""

    def internal_state(self) -> dict[str, Any]:
        """JSON-ready internal state beyond parameters and inputs (override)."""
        return {}

    def restore_internal_state(self, data: dict[str, Any]) -> None:
        """Inverse of :meth:`internal_state` (override)."""

    def save_state(self) -> bytes:
        """The FMU state as JSON bytes (``fmi2GetFMUstate``)."""
        return json.dumps({
            "format": STATE_FORMAT,
            "model": type(self).__name__,
            "grid_points": self.GRID_POINTS,
            "wheels": self.WHEELS,
            "bays": self.BAYS,
            "parameters": dict(self._params),
            "inputs": {n: self._arrays[n].tolist() for n in self._input_arrays},
            "scalars": dict(self._scalars),
            "initialised": self._initialised,
            "internal": self.internal_state(),
        }).encode("utf-8")

    def restore_state(self, data: bytes) -> None:
        """Set the state of :meth:`save_state` (``fmi2SetFMUstate``); ValueError if it is not one of this FMU."""
        try:
            state = json.loads(bytes(data).decode("utf-8"))
        except ValueError:
            state = None
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            found = state.get("format") if isinstance(state, dict) else None
            raise ValueError(f"not a state of this FMU: format = {found!r}, expected {STATE_FORMAT!r}")
        if (state["model"], state["grid_points"], state["wheels"], state.get("bays", 1)) != (
                type(self).__name__, self.GRID_POINTS, self.WHEELS, self.BAYS):
            raise ValueError(
                f"state of {state['model']} with {state['grid_points']} points over {state.get('bays', 1)} "
                f"bay(s) and {state['wheels']} wheels cannot be restored into {type(self).__name__} "
                f"with {self.GRID_POINTS} points over {self.BAYS} bay(s) and {self.WHEELS} wheels")
        for name, value in state["parameters"].items():
            if name not in self._params:
                raise ValueError(f"unknown parameter {name} in the state")
            self._set_param(name, value)
        for name, values in state["inputs"].items():
            arr = np.asarray(values, dtype=float)
            if arr.shape != self._arrays[name].shape:
                raise ValueError(f"input {name} has shape {arr.shape} in the state")
            self._arrays[name][...] = arr
        self._scalars.update(state["scalars"])
        self._unchecked = True
        if state["initialised"]:
            self._ensure_initialised()  # again only if the parameters differ from those in use
        else:
            self._initialised = False
        self.restore_internal_state(state["internal"])
        self._dirty = True
