"""Declaring an FMU's variables: parameters from the parameter table, signals from the signal table, scalarised
arrays (``roughness[1]`` .. ``roughness[N]``, ``force[w,i]``) with their value references.

A part of :class:`~railrough.fmus._base.RailroughSlave`.
"""

from __future__ import annotations

import json
from typing import Any, Callable

import numpy as np

from ..components.config import parameter_table as table
from ..components.config import signal_table as signals
from ._checks import declared_problems
from ._parameters import describe
from ._pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Variability, Integer, Real, String

__all__ = ["Declarations"]


class Declarations:
    """The variables of a slave: declared in :meth:`~railrough.fmus._base.RailroughSlave.define`."""

    def register_variable(self, var, nested: bool = True, array: int = -1, index: int = 0) -> None:
        super().register_variable(var, nested=nested)
        self._vr_array.append(array)
        self._vr_index.append(index)
        self._vr_output.append(var.causality in (Fmi2Causality.output, Fmi2Causality.calculatedParameter))

    def parameter(self, name: str, value: Any, unit: str, description: str,
                  check: Callable[[Any], list[str]] | None = None,
                  declaration: table.Declaration | None = None) -> None:
        """A scalar parameter (causality parameter, variability fixed).

        ``check(value)`` lists the problems of a value (empty: allowed); a
        value with problems is refused when it is set.
        """
        self._params[name] = value
        if check is not None:
            self._checks[name] = check
        if declaration is not None:
            self._param_declarations[name.partition("[")[0]] = declaration
        getter = lambda n=name: self._params[n]
        setter = lambda v, n=name: self._set_param(n, v)
        kw = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                  description=description, getter=getter, setter=setter)
        if isinstance(value, bool):
            raise TypeError(name)
        if isinstance(value, int):
            var = Integer(name, **kw)
        elif isinstance(value, float):
            var = Real(name, **kw)
            self.units[name] = unit
        elif isinstance(value, str):
            var = String(name, **kw)
        else:
            raise TypeError(f"{name}: unsupported parameter type {type(value).__name__}")
        self.register_variable(var, nested=False)

    def declared_parameter(self, key: str, value: Any = None, name: str | None = None,
                           declaration: str | None = None) -> None:
        """A parameter of the parameter table (unit, description, range from its declaration).

        ``key`` is the table key, ``name`` the FMU name (default the
        declaration's), ``value`` the start value (default the table's).
        A value outside the declared range is refused when it is set, and
        :meth:`check_declared` checks them all again before any work.
        """
        decl = table.by_key(declaration or key)
        name = name or decl.fmi
        value = decl.default if value is None else value
        if decl.kind == "real":
            value = float(value)
        elif decl.kind == "mix":
            value = json.dumps(value)  # a list of tables travels as JSON text
        self.parameter(name, value, decl.unit, describe(decl), check=lambda v, d=decl, n=name: declared_problems(
            d, n, v))
        self._declared[name] = decl

    def array(self, name: str, shape: tuple[int, ...], causality: str, unit: str,
              description: Callable[[tuple[int, ...]], str] | str, start: float = 0.0) -> np.ndarray:
        """Scalarised real array; ``causality`` is input, output or calculatedParameter."""
        arr = np.full(shape, float(start))
        self._arrays[name] = arr
        number = len(self._flat)
        self._flat.append(arr.reshape(-1))
        if causality == "input":
            self._input_arrays.append(name)
        for flat, idx in enumerate(np.ndindex(*shape)):
            label = f"{name}[{','.join(str(i + 1) for i in idx)}]"
            text = description(idx) if callable(description) else description
            self._register_real(label, causality, unit, text,
                                getter=lambda a=arr, i=idx: float(a[i]),
                                setter=(lambda v, a=arr, i=idx: self._set_input(a, i, v))
                                if causality == "input" else None, array=number, index=flat, start=start)
        return arr

    def scalar(self, name: str, causality: str, unit: str, description: str,
               value: float | bool = 0.0) -> None:
        """A scalar real (or boolean) output or input."""
        self._scalars[name] = value
        if causality == "input":
            self._input_scalars.append(name)
        getter = lambda n=name: self._output_scalar(n)
        setter = (lambda v, n=name: self._set_scalar_input(n, v)) if causality == "input" else None
        if isinstance(value, bool):
            var = Boolean(name, causality=Fmi2Causality.output, variability=Fmi2Variability.discrete,
                          description=description, getter=getter)
            self.register_variable(var, nested=False)
        else:
            self._register_real(name, causality, unit, description, getter, setter, start=value)

    def counts(self) -> dict[str, int]:
        """Elements per index of a shape: wheels ``w``, points ``i``, bands ``b``, harmonics ``n``, bays ``s``."""
        return {"w": self.WHEELS, "i": self.GRID_POINTS, "b": 0, "n": self.GRID_POINTS // 2, "s": self.BAYS}

    def describe_element(self, signal: signals.Signal, index: tuple[int, ...]) -> str:
        """The FMU description of one element of a signal (override to add to it)."""
        return signal.describe(index)

    def signal(self, name: str) -> np.ndarray | None:
        """The variable(s) of a declared signal: an input if this FMU consumes it, else an output
        (a calculated parameter for ``kind`` calculated); its unit, shape, description and, for an
        input, start value and range come from the signal table.  Returns the array (None for a scalar)."""
        sig = signals.by_name(name)
        causality = "input" if self.MODEL in sig.consumers else (
            "calculatedParameter" if sig.kind == "calculated" else "output")
        if self.MODEL not in sig.consumers and sig.producer != self.MODEL:
            raise ValueError(f"{self.MODEL} neither produces nor consumes the signal {name}")
        self._signals[name] = sig
        unit = "" if sig.unit == "1" else sig.unit
        start = table.signal_start(sig) if causality == "input" else (False if sig.kind == "boolean" else 0.0)
        if sig.shape == "scalar":
            self.scalar(name, causality, unit, self.describe_element(sig, ()), value=start)
            return None
        counts = self.counts()
        shape = tuple(counts[k] for k in signals.SHAPES[sig.shape])
        return self.array(name, shape, causality, unit, lambda idx, s=sig: self.describe_element(s, idx), start=start)

    def declare_signals(self) -> dict[str, np.ndarray | None]:
        """Every signal this FMU consumes or produces, by the signal table, in its order (:meth:`signal`);
        returns the arrays by name (None for scalars)."""
        return {sig.name: self.signal(sig.name) for sig in signals.SIGNALS
                if sig.kind != "parameter" and (self.MODEL in sig.consumers or sig.producer == self.MODEL)}

    def _register_real(self, name, causality, unit, description, getter, setter, array=-1, index=0, start=0.0):
        if causality == "input":
            var = Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                       description=description, getter=getter, setter=setter, start=float(start))
        elif causality == "output":
            var = Real(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                       initial=Fmi2Initial.calculated, description=description,
                       getter=lambda g=getter: self._output(g))
        elif causality == "calculatedParameter":
            var = Real(name, causality=Fmi2Causality.calculatedParameter, variability=Fmi2Variability.fixed,
                       initial=Fmi2Initial.calculated, description=description,
                       getter=lambda g=getter: self._output(g))
        else:
            raise ValueError(causality)
        if unit:
            self.units[name] = unit
        self.register_variable(var, nested=False, array=array, index=index)
