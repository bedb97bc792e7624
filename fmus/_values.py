"""Setting and reading an FMU's values: parameters one by one, inputs and outputs as whole arrays per call, the
outputs computed when an input changed.

A part of :class:`~railrough.fmus._base.RailroughSlave`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["Values"]


class Values:
    """The values of a slave's variables, read and written by value reference."""

    def _set_param(self, name: str, value: Any) -> None:
        old = self._params[name]
        try:
            if isinstance(old, float):
                value = float(value)
            elif isinstance(old, int):
                if isinstance(value, float) and not value.is_integer():
                    raise ValueError(value)
                value = int(value)
            else:
                value = str(value)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"parameter {name} = {value!r}: expected a {type(old).__name__}") from None
        check = self._checks.get(name)
        problems = self._structure_problems(name, value) + (check(value) if check is not None else [])
        if problems:
            raise ValueError("; ".join(problems))
        self._params[name] = value
        self._dirty = True

    def _set_input(self, arr: np.ndarray, idx: tuple[int, ...], value: Any) -> None:
        try:
            value = float(value)
        except (TypeError, ValueError):
            value = math.nan
        if not _same(arr[idx], value):
            arr[idx] = value
            self._dirty = self._dirty or not self.STATEFUL
            self._unchecked = True

    def _set_scalar_input(self, name: str, value: Any) -> None:
        try:
            value = float(value)
        except (TypeError, ValueError):
            value = math.nan
        if not _same(self._scalars[name], value):
            self._scalars[name] = value
            self._dirty = self._dirty or not self.STATEFUL
            self._unchecked = True

    def _output(self, getter):
        self._refresh()
        return getter()

    def _output_scalar(self, name):
        self._refresh()
        return self._scalars[name]

    def _refresh(self) -> None:
        """Recompute the outputs if an input changed (direct feedthrough).

        In initialisation mode the outputs are computed from the current
        parameters (so that a master can propagate initial values).
        """
        if not self._dirty:
            return
        if self._in_init:
            self._ensure_initialised()
        if not self._initialised:
            return
        self.check_inputs()
        self.compute()
        self._dirty = False

    def _plan(self, refs: np.ndarray) -> tuple:
        """How to read or write the Real references ``refs`` at once.

        ``(groups, others, outputs, inputs)``: ``groups`` are (positions, array
        number, flat index) of array elements, ``others`` (position, reference)
        of scalars; ``outputs``/``inputs``: some reference is an output / all are
        inputs.  Kept per reference list: a master asks for the same lists every
        block.
        """
        key = refs.tobytes()
        plan = self._plans.get(key)
        if plan is not None:
            return plan
        refs = refs.astype(np.int64)
        if refs.size and (refs.max() >= self._vr_real.size or not self._vr_real[refs].all()):
            bad = [int(r) for r in refs if r >= self._vr_real.size or not self._vr_real[r]]
            raise KeyError(f"value reference {bad[0]} is not a Real variable of {type(self).__name__}")
        numbers = self._vr_array_np[refs]
        groups = []
        for number in np.unique(numbers[numbers >= 0]):
            pos = np.flatnonzero(numbers == number)
            index = self._vr_index_np[refs[pos]]
            if np.array_equal(index, np.arange(index[0], index[0] + index.size)):
                index = slice(int(index[0]), int(index[0]) + index.size)
            if np.array_equal(pos, np.arange(pos[0], pos[0] + pos.size)):
                pos = slice(int(pos[0]), int(pos[0]) + pos.size)
            groups.append((pos, int(number), index))
        others = [(int(p), int(refs[p])) for p in np.flatnonzero(numbers < 0)]
        plan = (groups, others, bool(self._vr_output_np[refs].any()), bool(self._vr_input_np[refs].all()))
        if len(self._plans) < 256:
            self._plans[key] = plan
        return plan

    def read_reals(self, refs: np.ndarray, out: np.ndarray) -> None:
        """Write the values of the Real references ``refs`` into ``out`` (outputs brought up to date)."""
        groups, others, outputs, _ = self._plan(refs)
        if outputs:
            self._refresh()
        for pos, number, index in groups:
            out[pos] = self._flat[number][index]
        for pos, vr in others:
            out[pos] = float(self.vars[vr].getter())

    def write_reals(self, refs: np.ndarray, values: np.ndarray) -> None:
        """Set the Real references ``refs`` to ``values`` (inputs at once; parameters one by one)."""
        groups, others, _, inputs = self._plan(refs)
        if not inputs:
            for vr, value in zip(refs.tolist(), values.tolist()):
                var = self.vars[vr]
                if var.setter is None:
                    raise ValueError(f"{var.name} is a {var.causality.name}: it cannot be set")
                var.setter(value)
            return
        for pos, number, index in groups:
            flat, part = self._flat[number], values[pos]
            if not np.array_equal(flat[index], part):
                flat[index] = part
                self._dirty = self._dirty or not self.STATEFUL
                self._unchecked = True
        for pos, vr in others:
            self.vars[vr].setter(float(values[pos]))

    def read_array(self, vrs) -> np.ndarray:
        """The values of Real references as a new array."""
        refs = np.asarray(vrs, dtype=np.uint32)
        out = np.empty(refs.size)
        self.read_reals(refs, out)
        return out

    def get_real(self, vrs):
        return self.read_array(vrs).tolist()

    def set_real(self, vrs, values):
        self.write_reals(np.asarray(vrs, dtype=np.uint32), np.asarray(values, dtype=float))


def _same(a: float, b: float) -> bool:
    return a == b or (a != a and b != b)
