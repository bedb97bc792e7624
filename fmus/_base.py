"""Common machinery of the railrough FMUs (pythonfmu ``Fmi2Slave`` adapters).

Every slave declares its variables through :meth:`RailroughSlave.define`:
scalar parameters (``rail.density_kg_m3`` ...), and arrays scalarised with
1-based indices (``roughness[1]`` .. ``roughness[N]``, ``force[w,i]``).

Failures raise.  The FMI interface (:mod:`railrough.fmus.runtime.bridge`,
for the FMUs and the in-process backend alike) turns them into statuses and
messages: a parameter outside its declared range is refused when it is set,
the whole parameter set, the structure and the inputs' start values are
checked when initialisation mode ends (``fmi2Error`` naming the variable, its
value and the allowed range), an input outside its range at a step raises
:class:`InputError` (``fmi2Error``), and a model that cannot complete a step
raises :class:`~railrough.fmus.runtime.bridge.Discarded` or any other
exception (``fmi2Discard``).

Evaluation.  A slave computes its outputs once per change of its inputs
(lazily, when an output is read or at the next step) and once per step of its
state: a feedthrough slave (``STATEFUL = False``: outputs from the current
inputs, e.g. the track forces) keeps its outputs after a step, a stateful one
(the store's profile, the vehicle's passage count) recomputes them.  Setting
an input to the value it has is no change.  Arrays are read and written in
one vectorised operation per call (:meth:`RailroughSlave.read_reals`,
:meth:`RailroughSlave.write_reals`).

FMU state (``fmi2GetFMUstate`` / ``fmi2SerializeFMUstate``) is a JSON document
holding every parameter and input value and the slave's internal arrays
(floats written with ``repr`` round-trip exactly); nothing is pickled.
"""

from __future__ import annotations

import json
import math
from typing import Any, Callable

import numpy as np

from .. import __version__
from ..components.config import parameter_table as table
from ..components.config import signal_table as signals
from ..errors import RailroughError
from ._parameters import describe
from ._pythonfmu import (Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Status, Fmi2Variability, Integer, Real,
                         String)
from .runtime.bridge import Discarded

__all__ = ["RailroughSlave", "InputError", "STATE_FORMAT"]

STATE_FORMAT = "railrough-fmu-state/2"


class InputError(RailroughError, ValueError):
    """An input value outside its allowed range (FMI 2.0 ``fmi2Error``, whatever the call)."""


class RailroughSlave(Fmi2Slave):
    """Base of the railrough slaves.

    Subclasses set the structural class attributes (fixed when the FMU is
    built) and implement :meth:`define`, :meth:`initialise`,
    :meth:`compute` (outputs from inputs, may be called lazily) and
    :meth:`advance` (the step).
    """

    #: Grid points over the period (structural): ``numerics.grid_points`` per bay times :attr:`BAYS`.
    GRID_POINTS: int = 600
    #: Sleeper bays in the period (structural): ``cell.bays``, 1 for the paper's single bay.
    BAYS: int = 1
    #: Number of wheels (structural).
    WHEELS: int = 1
    #: The FMU (model) name in the signal table (:mod:`railrough.components.config.signal_table`).
    MODEL: str = ""
    #: True if the outputs come from a state that a step advances and that the inputs change only
    #: through the step (the store's profile); False for a feedthrough slave whose outputs depend
    #: on its inputs only (the track's forces).  Written into ModelStructure.
    STATEFUL: bool = True

    author = "railrough"
    license = "MIT"
    version = __version__

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.units: dict[str, str] = {}
        self._params: dict[str, Any] = {}
        self._checks: dict[str, Callable[[Any], list[str]]] = {}
        self._arrays: dict[str, np.ndarray] = {}
        self._input_arrays: list[str] = []
        self._input_scalars: list[str] = []
        self._scalars: dict[str, Any] = {}
        self._dirty = True
        self._initialised = False
        self._in_init = False
        self._init_params: dict[str, Any] | None = None
        self._declared: dict[str, table.Declaration] = {}
        self._signals: dict[str, signals.Signal] = {}
        self._param_declarations: dict[str, table.Declaration] = {}
        self._flat: list[np.ndarray] = []  # flat views of the arrays, by array number
        self._vr_array: list[int] = []  # per value reference: array number, -1 if not an array element
        self._vr_index: list[int] = []  # per value reference: index in the flat array
        self._vr_output: list[bool] = []  # per value reference: an output (computed lazily)
        self._plans: dict[bytes, tuple] = {}
        self.define()
        self._vr_array_np = np.asarray(self._vr_array, dtype=int)
        self._vr_index_np = np.asarray(self._vr_index, dtype=int)
        self._vr_output_np = np.asarray(self._vr_output, dtype=bool)
        self._vr_real = np.array([isinstance(v, Real) for v in self.vars.values()], dtype=bool)
        self._vr_input_np = np.array([v.causality == Fmi2Causality.input for v in self.vars.values()], dtype=bool)

    # ------------------------------------------------------ declaring ----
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
        self.parameter(name, value, decl.unit, describe(decl), check=lambda v, d=decl, n=name: _declared_problems(
            d, n, v))
        self._declared[name] = decl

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
            problems += _declared_problems(decl, name, self._params[name])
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
        """Elements per index of a shape: wheels ``w``, points ``i``, bands ``b``, harmonics ``n``."""
        return {"w": self.WHEELS, "i": self.GRID_POINTS, "b": 0, "n": self.GRID_POINTS // 2}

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

    # -------------------------------------------------------- setters ----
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

    # -------------------------------------------------------- getters ----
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

    _unchecked = True  # an input changed since the last check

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

    # -------------------------------------------------- FMI callbacks ----
    def _ensure_initialised(self) -> None:
        if self._initialised and self._init_params == self._params:
            return
        self._initialised = False
        self.initialise()
        self._initialised = True
        self._init_params = dict(self._params)
        self._dirty = True

    def enter_initialization_mode(self):
        self._in_init = True

    def exit_initialization_mode(self):
        """The parameters are final: every one checked, the model set up, the inputs' start values checked."""
        self._in_init = False
        self._ensure_initialised()
        self.check_inputs()

    def do_step(self, current_time: float, step_size: float) -> bool:
        """The communication step; raises :class:`InputError` for an input out of range, and
        :class:`~railrough.fmus.runtime.bridge.Discarded` if the model cannot complete it."""
        if not (math.isfinite(step_size) and step_size >= 0.0):
            raise ValueError(f"communication step size = {step_size!r} passages: must be >= 0")
        self.check_inputs()
        try:
            self._refresh()
            self.advance(float(current_time), float(step_size))
        except (InputError, Discarded):
            raise
        except Exception as exc:  # noqa: BLE001 - a model that cannot complete the step
            raise Discarded(_text(exc)) from exc
        if self.STATEFUL:
            self._dirty = True
        return True

    def terminate(self):
        pass

    # ---------------------------------------------------- real arrays ----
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

    # ---------------------------------------------------------- state ----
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

    # ------------------------------------------------------ interface ----
    def define(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def initialise(self) -> None:
        """Called when leaving initialisation mode (parameters are final)."""

    def compute(self) -> None:
        """Outputs from the current inputs and state."""

    def advance(self, time: float, passages: float) -> None:
        """The communication step ``[time, time + passages]``."""


def _declared_problems(decl: table.Declaration, name: str, value: Any) -> list[str]:
    """Problems of the FMU parameter ``name`` carrying the declared setting ``decl``."""
    if decl.kind == "mix":
        try:
            value = json.loads(value)
        except ValueError as exc:
            return [f"parameter {name}: not JSON: {exc}"]
    return decl.check(value, label=f"parameter {name}")


def _same(a: float, b: float) -> bool:
    return a == b or (a != a and b != b)


def _text(exc: BaseException) -> str:
    text = str(exc)
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
