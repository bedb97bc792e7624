"""railrough's slaves: the engine's backends, railrough's in-process one, its FMUs' loading hooks.

Importing this module

- registers the backend ``local`` (:func:`open_local`): an FMU built by
  railrough (known by its build annotation, :func:`railrough_build`) runs as
  its slave class in this process
  (:class:`railrough.fmus.inprocess.InProcessSlave`), a component without an
  FMU file as the slave class its ``model`` names; any other FMU runs through
  fmpy as in the engine's ``fmu`` backend;
- installs on the engine's FMU loading the refusal of FMUs of an old
  railrough build (:func:`railrough.fmus.build_info.old_build_problem`).

The engine's slave classes and errors are named here too: this is how
railrough runs them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from railrough.fmus import build_info, inprocess

from ..cosim import fmu_slave
from ..cosim.archives import ArchiveRefused
from ..cosim.backends import open_fmu, register_backend
from ..cosim.fmu_slave import FmuSlave
from ..cosim.algorithms import Links
from ..cosim.master import prepare_slaves
from ..cosim.slaves import FmuRefused, InstanceSlave, Slave, SlaveError, model_description
from ..cosim.system import Component, System

__all__ = ["open_local", "open_slaves", "railrough_build", "FmuSlave", "FmuRefused", "Slave", "SlaveError",
           "LOCAL"]

#: The name of the in-process backend.
LOCAL = "local"


def railrough_build(fmu: str | Path) -> dict[str, Any] | None:
    """The ``Tool name="railrough"`` build annotation of an FMU file, or None if it has none."""
    return build_info.build_annotation(model_description(fmu))


def open_local(component: Component, unzip_dir: str | Path | None = None,
               structure: dict[str, Any] | None = None, **options: Any) -> Slave:
    """The in-process backend (module notes); ``structure`` serves a component without an FMU file."""
    if component.fmu is None:
        model = component.model or component.name
        return InstanceSlave(component.name, inprocess.InProcessSlave(component.name, model, structure or {}))
    try:
        build = railrough_build(component.fmu)
    except ArchiveRefused:
        raise
    except Exception as exc:  # noqa: BLE001 - any unreadable archive is refused the same way (as the engine does)
        raise FmuRefused(f"{component.name}: {component.fmu} is not a readable FMU: {exc}") from None
    if build is None:
        return open_fmu(component, unzip_dir)
    built = build_info.structure_of(build) or (structure or {})
    return InstanceSlave(component.name, inprocess.InProcessSlave(component.name, build["model"], built))


def open_slaves(system: System, backend: str, work_dir: Path | None = None) -> dict[str, Slave]:
    """One slave per component of a railrough system (its structure for the in-process backend).

    The connections of optional signals whose producer does not declare them (another tool's FMU in a
    component's place) are left out, and said among the system's warnings
    (:func:`~.scenario_system.drop_absent_optional`); every other connection is checked as the engine does.
    """
    # railrough's signal table, read when a system is opened: a host that imports this module for FmuSlave
    # alone loads nothing of railrough's components
    from .scenario_system import drop_absent_optional, optional_connection

    full = list(system.connections)
    system.connections = [c for c in full if not optional_connection(c)]
    try:
        slaves = prepare_slaves(system, backend, work_dir, structure=getattr(system, "structure", {}))
    finally:
        system.connections = full
    try:
        for label in drop_absent_optional(system, slaves):
            notice = f"{label}: not declared by the FMU in its place; its consumers keep their start values"
            if notice not in system.warnings:
                system.warnings.append(notice)
        Links(system.connections, slaves)
    except Exception:
        for s in slaves.values():
            s.terminate()
        raise
    return slaves


register_backend(LOCAL, open_local)
fmu_slave.add_model_check(build_info.old_build_problem)
