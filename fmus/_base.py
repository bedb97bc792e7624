"""Common machinery of the railrough FMUs (pythonfmu ``Fmi2Slave`` adapters).

Every slave declares its variables through :meth:`RailroughSlave.define`:
scalar parameters (``rail.density_kg_m3`` ...), and arrays scalarised with
1-based indices (``roughness[1]`` .. ``roughness[N]``, ``force[w,i]``).

Failures never escape into the FMI layer.  pythonfmu 0.7 turns a Python
exception raised from any callback into ``fmi2Fatal`` and leaves the instance
in a state where the next call crashes the host process.  So every callback
here catches its exceptions: the message (naming the variable and its value)
is logged with status ``fmi2Error``, the instance is marked failed, and the
next ``fmi2DoStep`` returns ``fmi2Discard`` -- the only non-fatal failure
status a pythonfmu ``do_step`` can return.  Failures in initialisation are
reported the same way at the first step.  A master must treat a discarded
step as an error (the railrough master does).

Evaluation.  A slave computes its outputs once per change of its inputs
(lazily, when an output is read or at the next step) and once per step of its
state: a feedthrough slave (``STATEFUL = False``: outputs from the current
inputs, e.g. the track forces) keeps its outputs after a step, a stateful one
(the store's profile, the vehicle's passage count) recomputes them.  Setting
an input to the value it has is no change.  Arrays are read and written in
one vectorised operation per call (pythonfmu's default is one Python call per
scalar).

FMU state (``fmi2GetFMUstate`` / ``fmi2SerializeFMUstate``) is a JSON document
holding every parameter and input value and the slave's internal arrays
(floats written with ``repr`` round-trip exactly); nothing is pickled.
"""

from __future__ import annotations

import json
import math
from typing import Any, Callable

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Initial, Fmi2Status

import railrough
from railrough.components import parameter_table as table

from ._parameters import describe

__all__ = ["RailroughSlave", "STATE_FORMAT"]

STATE_FORMAT = "railrough-fmu-state/1"


class RailroughSlave(Fmi2Slave):
    """Base of the railrough slaves.

    Subclasses set the structural class attributes (fixed when the FMU is
    built) and implement :meth:`define`, :meth:`initialise`,
    :meth:`compute` (outputs from inputs, may be called lazily) and
    :meth:`advance` (the step).
    """

    #: Grid points per sleeper bay (structural).
    GRID_POINTS: int = 600
    #: Number of wheels (structural).
    WHEELS: int = 1
    #: True if the outputs come from a state that a step advances and that the inputs change only
    #: through the step (the store's profile); False for a feedthrough slave whose outputs depend
    #: on its inputs only (the track's forces).  Written into ModelStructure.
    STATEFUL: bool = True

    author = "railrough"
    license = "MIT"
    version = railrough.__version__

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.units: dict[str, str] = {}
        self._params: dict[str, Any] = {}
        self._arrays: dict[str, np.ndarray] = {}
        self._input_arrays: list[str] = []
        self._input_scalars: list[str] = []
        self._scalars: dict[str, Any] = {}
        self._failure: str | None = None
        self._dirty = True
        self._initialised = False
        self._in_init = False
        self._init_params: dict[str, Any] | None = None
        self._declared: dict[str, table.Declaration] = {}
        self._flat: list[np.ndarray] = []  # flat views of the arrays, by array number
        self._vr_array: list[int] = []  # per value reference: array number, -1 if not an array element
        self._vr_index: list[int] = []  # per value reference: index in the flat array
        self._vr_output: list[bool] = []  # per value reference: an output (computed lazily)
        self._fast: dict[tuple, tuple | None] = {}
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

    def parameter(self, name: str, value: Any, unit: str, description: str) -> None:
        """A scalar parameter (causality parameter, variability fixed)."""
        self._params[name] = value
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
        The value is checked by :meth:`check_declared` before any work.
        """
        decl = table.by_key(declaration or key)
        name = name or decl.fmi
        value = decl.default if value is None else value
        if decl.kind == "real":
            value = float(value)
        elif decl.kind == "mix":
            value = json.dumps(value)  # a list of tables travels as JSON text
        self.parameter(name, value, decl.unit, describe(decl))
        self._declared[name] = decl

    def check_declared(self) -> None:
        """Raise ValueError listing every declared parameter outside its allowed range."""
        problems = []
        for name, decl in self._declared.items():
            value = self._params[name]
            if decl.kind == "mix":
                try:
                    value = json.loads(value)
                except ValueError as exc:
                    problems.append(f"parameter {name}: not JSON: {exc}")
                    continue
            problems += decl.check(value, label=f"parameter {name}")
        if problems:
            raise ValueError("; ".join(problems))

    def check_structure(self) -> None:
        """The grid size is structural: its parameter must keep the value the FMU was built for."""
        if self._params.get("numerics.grid_points", self.GRID_POINTS) != self.GRID_POINTS:
            raise ValueError(
                f"parameter numerics.grid_points = {self._params['numerics.grid_points']!r}: this FMU "
                f"was built for {self.GRID_POINTS} points (structural); rebuild with --grid-points")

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
                                if causality == "input" else None, array=number, index=flat)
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
            self._register_real(name, causality, unit, description, getter, setter)

    def _register_real(self, name, causality, unit, description, getter, setter, array=-1, index=0):
        if causality == "input":
            var = Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                       description=description, getter=getter, setter=setter, start=0.0)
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
                value = int(value)
            else:
                value = str(value)
        except Exception:  # noqa: BLE001 - never raise into the FMI layer
            self._fail(f"parameter {name} = {value!r}: wrong type")
            return
        self._params[name] = value
        self._dirty = True

    def _set_input(self, arr: np.ndarray, idx: tuple[int, ...], value: Any) -> None:
        try:
            value = float(value)
        except Exception:  # noqa: BLE001
            value = math.nan
        if not _same(arr[idx], value):
            arr[idx] = value
            self._dirty = self._dirty or not self.STATEFUL
            self._unchecked = True

    def _set_scalar_input(self, name: str, value: Any) -> None:
        try:
            value = float(value)
        except Exception:  # noqa: BLE001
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
        if not self._dirty or self._failure:
            return
        if self._in_init:
            try:
                self._ensure_initialised()
            except Exception as exc:  # noqa: BLE001
                self._fail(f"initialisation failed: {_text(exc)}")
                return
        if not self._initialised:
            return
        try:
            self.check_inputs()
            self.compute()
            self._dirty = False
        except Exception as exc:  # noqa: BLE001
            self._fail(_text(exc))

    # ------------------------------------------------------- failures ----
    def _fail(self, message: str) -> None:
        if self._failure is None:
            self._failure = message
        try:
            self.log(f"{self.instance_name}: {message}", Fmi2Status.error)
        except Exception:  # noqa: BLE001
            pass

    #: Allowed range of each input by its base name: (lowest, highest, unit); absent: any finite value.
    INPUT_LIMITS: dict[str, tuple[float, float, str]] = {}

    _unchecked = True  # an input changed since the last check

    def check_inputs(self) -> None:
        """Raise ValueError naming the first input element that is not finite or outside its range.

        Checks only after an input changed (a block reads its inputs once).
        """
        if not self._unchecked:
            return
        values = [(name, np.asarray(self._scalars[name], dtype=float).reshape(1), True)
                  for name in self._input_scalars]
        values += [(name, self._arrays[name], False) for name in self._input_arrays]
        for name, arr, scalar in values:
            lo, hi, unit = self.INPUT_LIMITS.get(name, (-math.inf, math.inf, ""))
            if math.isinf(lo) and math.isinf(hi):
                if np.isfinite(arr).all():
                    continue
            elif ((arr >= lo) & (arr <= hi)).all():  # NaN fails both comparisons
                continue
            bad = np.argwhere(~(np.isfinite(arr) & (arr >= lo) & (arr <= hi)))
            if bad.size:
                idx = tuple(int(i) for i in bad[0])
                label = name if scalar else f"{name}[{','.join(str(i + 1) for i in idx)}]"
                value = float(arr[idx])
                if not math.isfinite(value):
                    raise ValueError(f"input {label} = {value!r} is not finite")
                raise ValueError(f"input {label} = {value!r} {unit}: outside the allowed range [{lo:g}, {hi:g}]")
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
        self._in_init = False
        try:
            self._ensure_initialised()
        except Exception as exc:  # noqa: BLE001
            self._fail(f"initialisation failed: {_text(exc)}")

    def do_step(self, current_time: float, step_size: float) -> bool:
        try:
            if self._failure is None and not self._initialised:
                self._fail("doStep before initialisation")
            if self._failure is not None:
                self.log(f"{self.instance_name}: {self._failure}", Fmi2Status.error)
                return False
            if not (math.isfinite(step_size) and step_size >= 0.0):
                raise ValueError(f"communication step size = {step_size!r} passages: must be >= 0")
            self.check_inputs()
            self._refresh()
            if self._failure is not None:
                return False
            self.advance(float(current_time), float(step_size))
            if self.STATEFUL:
                self._dirty = True
            return True
        except Exception as exc:  # noqa: BLE001
            self._fail(_text(exc))
            return False

    # ------------------------------------------ guarded get/set calls ----
    # pythonfmu raises TypeError/KeyError for a wrong type or value reference;
    # an exception must not reach the FMI layer (see the module notes).
    def _guard(self, call: str, fn, vrs, *args, default=None):
        try:
            return fn(self, vrs, *args)
        except Exception as exc:  # noqa: BLE001
            self._fail(f"{call}({list(vrs)[:5]}...): {_text(exc)}")
            return default

    def _plan(self, vrs, holder=None):
        """How to read or write the Real references ``vrs`` at once, or None (then pythonfmu's way).

        ``(groups, others, outputs, inputs)``: ``groups`` are (positions, array
        number, flat index) of array elements, ``others`` (position, reference)
        of scalars; ``outputs``/``inputs``: some reference is an output / all are
        inputs.  Kept per reference list (on ``holder`` if given): a master asks
        for the same lists every block.
        """
        if holder is not None:
            cache = holder.__dict__.setdefault("_railrough_plan", {})
            if id(self) not in cache:
                cache[id(self)] = self._plan(vrs)
            return cache[id(self)]
        try:
            key = tuple(vrs)
        except TypeError:
            return None
        if key in self._fast:
            return self._fast[key]
        plan = None
        try:
            refs = np.asarray(key, dtype=int)
            if refs.size and refs.min() >= 0 and self._vr_real[refs].all():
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
        except (IndexError, ValueError, TypeError):
            plan = None
        if len(self._fast) < 256:
            self._fast[key] = plan
        return plan

    def read_array(self, vrs, holder=None) -> np.ndarray | None:
        """The values of Real references as a numpy array (outputs up to date), or None."""
        plan = self._plan(vrs, holder)
        if plan is None:
            return None
        groups, others, outputs, _ = plan
        if outputs:
            self._refresh()
        out = np.empty(len(vrs))
        for pos, number, index in groups:
            out[pos] = self._flat[number][index]
        for pos, vr in others:
            out[pos] = float(self.vars[vr].getter())
        return out

    def get_real(self, vrs):
        values = self.read_array(vrs)
        if values is not None:
            return values.tolist()
        return self._guard("fmi2GetReal", Fmi2Slave.get_real, vrs, default=[math.nan] * len(vrs))

    def get_integer(self, vrs):
        return self._guard("fmi2GetInteger", Fmi2Slave.get_integer, vrs, default=[0] * len(vrs))

    def get_boolean(self, vrs):
        return self._guard("fmi2GetBoolean", Fmi2Slave.get_boolean, vrs, default=[False] * len(vrs))

    def get_string(self, vrs):
        return self._guard("fmi2GetString", Fmi2Slave.get_string, vrs, default=[""] * len(vrs))

    def set_real(self, vrs, values, holder=None):
        plan = self._plan(vrs, holder)
        if plan is not None and plan[3]:
            groups, others, _, _ = plan
            try:
                new = np.asarray(values, dtype=float)
            except (TypeError, ValueError):
                new = None
            if new is not None and new.shape == (len(vrs),):
                for pos, number, index in groups:
                    flat, part = self._flat[number], new[pos]
                    if not np.array_equal(flat[index], part):
                        flat[index] = part
                        self._dirty = self._dirty or not self.STATEFUL
                        self._unchecked = True
                for pos, vr in others:
                    self.vars[vr].setter(float(new[pos]))
                return
        self._guard("fmi2SetReal", Fmi2Slave.set_real, vrs, values)

    def set_integer(self, vrs, values):
        self._guard("fmi2SetInteger", Fmi2Slave.set_integer, vrs, values)

    def set_boolean(self, vrs, values):
        self._guard("fmi2SetBoolean", Fmi2Slave.set_boolean, vrs, values)

    def set_string(self, vrs, values):
        self._guard("fmi2SetString", Fmi2Slave.set_string, vrs, values)

    # ---------------------------------------------------------- state ----
    def internal_state(self) -> dict[str, Any]:
        """JSON-ready internal state beyond parameters and inputs (override)."""
        return {}

    def restore_internal_state(self, data: dict[str, Any]) -> None:
        """Inverse of :meth:`internal_state` (override)."""

    def _get_fmu_state(self) -> dict[str, Any]:
        try:
            return {
                "format": STATE_FORMAT,
                "model": type(self).__name__,
                "grid_points": self.GRID_POINTS,
                "wheels": self.WHEELS,
                "parameters": dict(self._params),
                "inputs": {n: self._arrays[n].tolist() for n in self._input_arrays},
                "scalars": {k: v for k, v in self._scalars.items()},
                "initialised": self._initialised,
                "failure": self._failure,
                "internal": self.internal_state(),
            }
        except Exception as exc:  # noqa: BLE001
            self._fail(f"cannot save the FMU state: {_text(exc)}")
            return {"format": "invalid", "reason": _text(exc)}

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        try:
            if state.get("format") != STATE_FORMAT:
                raise ValueError(f"not a railrough FMU state: format = {state.get('format')!r}")
            if (state["model"], state["grid_points"], state["wheels"]) != (
                    type(self).__name__, self.GRID_POINTS, self.WHEELS):
                raise ValueError(
                    f"state of {state['model']} with {state['grid_points']} points and "
                    f"{state['wheels']} wheels cannot be restored into {type(self).__name__} "
                    f"with {self.GRID_POINTS} points and {self.WHEELS} wheels")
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
            self._failure = state["failure"]
            self._unchecked = True
            if state["initialised"]:
                self._ensure_initialised()  # again only if the parameters differ from those in use
            else:
                self._initialised = False
            self.restore_internal_state(state["internal"])
            self._dirty = True
        except Exception as exc:  # noqa: BLE001
            self._fail(f"cannot restore the FMU state: {_text(exc)}")

    @staticmethod
    def _fmu_state_to_bytes(state: dict[str, Any]) -> bytes:
        return json.dumps(state).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(state: bytes) -> dict[str, Any]:
        try:
            data = json.loads(bytes(state).decode("utf-8"))
            return data if isinstance(data, dict) else {"format": "invalid"}
        except Exception:  # noqa: BLE001
            return {"format": "invalid"}

    # ------------------------------------------------------ interface ----
    def define(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def initialise(self) -> None:
        """Called when leaving initialisation mode (parameters are final)."""

    def compute(self) -> None:
        """Outputs from the current inputs and state."""

    def advance(self, time: float, passages: float) -> None:
        """The communication step ``[time, time + passages]``."""


def _same(a: float, b: float) -> bool:
    return a == b or (a != a and b != b)


def _text(exc: BaseException) -> str:
    text = str(exc)
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
