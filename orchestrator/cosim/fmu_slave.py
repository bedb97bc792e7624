"""Any FMI 2.0 co-simulation FMU as a :class:`~.slaves.Slave`, through fmpy.

:class:`FmuSlave` checks the archive as untrusted before fmpy reads any of it
(:mod:`.archives`; fmpy reads the checked, extracted copy), refuses FMUs it
cannot run (FMI 1.0 or 3.0, Model Exchange only, a model identifier that is
not a C identifier) with :class:`~.slaves.FmuRefused`, and reads variables,
capabilities and output dependencies from the model description.

An application may refuse FMUs it knows it cannot run (e.g. of an old build
of its own) with a check of their model description, :func:`add_model_check`,
without the engine knowing them.

FMU instances not yet freed at exit are terminated and freed before the
interpreter shuts down, so that an FMU a script left alive still ends as
FMI 2.0 expects (``fmi2Terminate``, ``fmi2FreeInstance``).
"""

from __future__ import annotations

import atexit
import re
import tempfile
import weakref
from pathlib import Path
from typing import Callable
from xml.etree import ElementTree as ET

import numpy as np

from .archives import Archive, ArchiveRefused
from .slaves import FmuRefused, Refs, Slave, SlaveError, Variable

__all__ = ["FmuSlave", "add_model_check"]

_STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]

#: Checks of a model description before an FMU is loaded: root -> what is wrong, or None.
_MODEL_CHECKS: list[Callable[[ET.Element], str | None]] = []


def add_model_check(check: Callable[[ET.Element], str | None]) -> None:
    """Refuse FMUs whose model description ``check(root)`` finds wrong (once per check).

    The problem it returns follows the component's name and the FMU's path in
    the :class:`~.slaves.FmuRefused` message.
    """
    if check not in _MODEL_CHECKS:
        _MODEL_CHECKS.append(check)


def _check_fmu(name: str, fmu: str | Path, md, root: ET.Element) -> None:
    """Refuse FMUs this master cannot run, naming the component (``root``: the model description)."""
    if md.fmiVersion != "2.0":
        raise FmuRefused(f"{name}: {fmu} is an FMI {md.fmiVersion} FMU; the master runs FMI 2.0 "
                         "co-simulation FMUs")
    if md.coSimulation is None:
        raise FmuRefused(f"{name}: {fmu} has no co-simulation interface (Model Exchange only); "
                         "the master runs FMI 2.0 co-simulation FMUs")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", md.coSimulation.modelIdentifier or ""):
        raise FmuRefused(f"{name}: {fmu} has the modelIdentifier {md.coSimulation.modelIdentifier!r}, which is "
                         "not a C identifier (it names the binary to load)")
    for check in _MODEL_CHECKS:
        problem = check(root)
        if problem:
            raise FmuRefused(f"{name}: {fmu} {problem}")


class FmuSlave(Slave):
    """An FMU instance through :class:`fmpy.fmi2.FMU2Slave`."""

    def __init__(self, name: str, fmu: str | Path, unzip_dir: str | Path | None = None):
        # fmpy, loaded when an FMU is opened: importing the engine stays light
        from fmpy import calloc, free, read_model_description
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

        self.name = name
        try:
            with Archive(fmu) as archive:
                root = archive.read_xml("modelDescription.xml")
                version = root.get("fmiVersion")
                if version != "2.0":
                    raise FmuRefused(f"{name}: {fmu} is an FMI {version} FMU; the master runs FMI 2.0 "
                                     "co-simulation FMUs")
                unzipped = archive.extract(unzip_dir if unzip_dir else tempfile.mkdtemp(prefix="cosim_fmu_"))
            # The extracted modelDescription.xml is the one just parsed with DOCTYPE refused.
            self.md = read_model_description(str(unzipped))
        except (FmuRefused, ArchiveRefused):
            raise
        except Exception as exc:  # noqa: BLE001 - any unreadable archive is refused the same way
            raise FmuRefused(f"{name}: {fmu} is not a readable FMU: {exc}") from None
        _check_fmu(name, fmu, self.md, root)
        cs = self.md.coSimulation
        self.can_get_state = bool(cs.canGetAndSetFMUstate)
        self.can_serialize_state = bool(cs.canGetAndSetFMUstate and cs.canSerializeFMUstate)
        self.variables = {
            v.name: Variable(v.name, v.valueReference, v.type, v.causality or "local", v.variability or "",
                             v.unit or (v.declaredType.unit if v.declaredType else None), v.start,
                             v.description or "")
            for v in self.md.modelVariables}
        self._feedthrough = {u.variable.name: (u.dependencies is None or bool(u.dependencies))
                             for u in self.md.outputs}
        self.units = {n: v.unit for n, v in self.variables.items()}
        self.unzip_dir = str(unzipped)
        self.messages: list[str] = []

        def logger(env, instance, status, category, message):
            self.messages.append(message.decode("utf-8", "replace"))

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = callbacks
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=cs.modelIdentifier, instanceName=name)
        self._call("fmi2Instantiate", self.fmu.instantiate, callbacks=callbacks, loggingOn=True)
        _LIVE.add(self)

    def _call(self, call: str, fn, *args, **kwargs):
        # fmpy, loaded when an FMU is opened: importing the engine stays light
        from fmpy.fmi1 import FMICallException

        start = self._call_start = len(self.messages)
        self.busy = call
        try:
            return fn(*args, **kwargs)
        except FMICallException as exc:
            label = _STATUS[exc.status] if 0 <= exc.status < len(_STATUS) else str(exc.status)
            if label == "fatal":
                self._fatal = True  # FMI 2.0: no further call to any instance of the FMU
            elif label == "error":
                self._error = True  # FMI 2.0: then only fmi2Get*, fmi2Reset and fmi2FreeInstance
            raise SlaveError(self.name, call, label, self.messages[start:]) from None
        except Exception as exc:  # noqa: BLE001 - e.g. fmi2Instantiate returning NULL
            raise SlaveError(self.name, call, "error", self.messages[start:] + [str(exc)]) from None
        finally:
            self.busy = None

    def pending_messages(self) -> list[str]:
        """What the FMU logged in the call in progress (read from another thread when it hangs)."""
        return self.messages[self._call_start:] if self.busy else []

    _call_start = 0
    _freed = False

    def setup(self, start: float = 0.0, stop: float | None = None) -> None:
        self._call("fmi2SetupExperiment", self.fmu.setupExperiment, None, start, stop)
        self._call("fmi2EnterInitializationMode", self.fmu.enterInitializationMode)

    def exit_initialization(self) -> None:
        self._changed()
        self._call("fmi2ExitInitializationMode", self.fmu.exitInitializationMode)
        self._initialised = True

    _initialised = False
    _fatal = False
    _error = False

    def _set_typed(self, kind, vrs, vals):
        self._changed()
        if kind == "Real":
            self._call("fmi2SetReal", self.fmu.setReal, vrs, [float(v) for v in vals])
        elif kind in ("Integer", "Enumeration"):
            self._call("fmi2SetInteger", self.fmu.setInteger, vrs, [int(v) for v in vals])
        elif kind == "Boolean":
            self._call("fmi2SetBoolean", self.fmu.setBoolean, vrs, [bool(v) for v in vals])
        else:
            self._call("fmi2SetString", self.fmu.setString, vrs, [str(v) for v in vals])

    def _get_typed(self, kind, vrs):
        fn = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger, "Enumeration": self.fmu.getInteger,
              "Boolean": self.fmu.getBoolean, "String": self.fmu.getString}[kind]
        values = self._call(f"fmi2Get{kind}", fn, vrs)
        return [v.decode() if isinstance(v, bytes) else v for v in values]

    def _read_real(self, refs: Refs) -> np.ndarray:
        if refs.size:
            self._call("fmi2GetReal", self.fmu.fmi2GetReal, self.fmu.component, refs.c_vrs, refs.size, refs.c_buf)
        return refs.buf.copy()

    def set_refs(self, refs: Refs, values) -> None:
        self._changed()
        if refs.size:
            refs.buf[:] = np.ravel(values)
            self._call("fmi2SetReal", self.fmu.fmi2SetReal, self.fmu.component, refs.c_vrs, refs.size, refs.c_buf)

    def do_step(self, t: float, h: float) -> None:
        self._changed()
        self._call("fmi2DoStep", self.fmu.doStep, t, h)

    def get_state(self) -> bytes:
        if not self.can_serialize_state:
            return super().get_state()
        state = self._call("fmi2GetFMUstate", self.fmu.getFMUstate)
        try:
            return bytes(self._call("fmi2SerializeFMUstate", self.fmu.serializeFMUstate, state))
        finally:
            self._call("fmi2FreeFMUstate", self.fmu.freeFMUstate, state)

    def set_state(self, data: bytes) -> None:
        if not self.can_serialize_state:
            return super().set_state(data)
        self._changed()
        state = self._call("fmi2DeSerializeFMUstate", self.fmu.deSerializeFMUstate, bytes(data))
        try:
            self._call("fmi2SetFMUstate", self.fmu.setFMUstate, state)
        finally:
            self._call("fmi2FreeFMUstate", self.fmu.freeFMUstate, state)

    def terminate(self) -> None:
        """End the instance as FMI 2.0 allows after what happened to it.

        After ``fmi2Fatal`` no call at all (not even ``fmi2FreeInstance``);
        after ``fmi2Error`` only ``fmi2FreeInstance``; otherwise
        ``fmi2Terminate`` if it was initialised (also after a discarded
        step), then ``fmi2FreeInstance``.
        """
        # fmpy, loaded when an FMU is opened: importing the engine stays light
        from fmpy.fmi1 import FMICallException

        if self._fatal or self._freed:
            return
        self._freed = True
        _LIVE.discard(self)
        try:
            if self._initialised and not self._error:
                self.fmu.terminate()
        except FMICallException:
            pass  # the FMU refused to terminate: it is freed all the same
        finally:
            self.fmu.freeInstance()


#: Instances not yet freed: an FMU left alive until the interpreter shuts down can corrupt the heap
#: there (an FMU that runs Python frees Python objects after the interpreter is gone), so they are ended first.
_LIVE: "weakref.WeakSet[FmuSlave]" = weakref.WeakSet()


@atexit.register
def _terminate_live() -> None:
    for slave in list(_LIVE):
        try:
            slave.terminate()
        except Exception:  # noqa: BLE001 - shutting down: nothing is left to report to
            pass
