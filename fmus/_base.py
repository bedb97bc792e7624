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

import math
from typing import Any, Callable

import numpy as np

from .. import __version__
from ..components.config import parameter_table as table
from ..components.config import signal_table as signals
from ._checks import Checks, InputError
from ._declarations import Declarations
from ._pythonfmu import Fmi2Causality, Fmi2Slave, Real
from ._state import STATE_FORMAT, State
from ._values import Values
from .runtime.bridge import Discarded

__all__ = ["RailroughSlave", "InputError", "STATE_FORMAT"]


class RailroughSlave(Declarations, Checks, Values, State, Fmi2Slave):
    """Base of the railrough slaves: its variables declared (:class:`~._declarations.Declarations`), its values
    checked (:class:`~._checks.Checks`), set and read (:class:`~._values.Values`), saved and restored
    (:class:`~._state.State`), and the FMI calls that drive them.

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

    # ------------------------------------------------------ interface ----
    def define(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def initialise(self) -> None:
        """Called when leaving initialisation mode (parameters are final)."""

    def compute(self) -> None:
        """Outputs from the current inputs and state."""

    def advance(self, time: float, passages: float) -> None:
        """The communication step ``[time, time + passages]``."""






def _text(exc: BaseException) -> str:
    text = str(exc)
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
