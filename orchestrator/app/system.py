"""railrough's system: the engine's system with the ``[run]`` settings, and its SSP annotation.

:class:`RailroughSystem` is a :class:`~railrough.orchestrator.cosim.system.System`
with what railrough keeps beside it: the complete, checked ``[run]``
settings, the structure its FMUs are built for, the scenario as written and
the warnings of the scenario check.  :meth:`RailroughSystem.config` maps the
``[run]`` settings onto the engine's
:class:`~railrough.orchestrator.cosim.config.RunConfig` (FMI time counts
passages: ``run.passages`` is the stop time, ``run.block`` the step).

SSP (:func:`write_system`, :func:`read_system`): the engine's archive, with
railrough's settings as JSON in the annotation ``org.railrough.run`` of the
default experiment (file paths of ``[run]`` relative to the archive).  An SSP
without that annotation runs with the default settings and the stop time of
its ``DefaultExperiment``, and records every output of every component (as
fmpy does), the roles of railrough's results found by the components' models
(:func:`observed_roles`).  Component instances renamed in the SSD keep their
configuration, matched by their FMU file or else by the model their FMU
runs; an annotation entry that matches no component is refused, naming it
and the components present.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import railrough
from railrough.components.config import parameter_table as table
from railrough.components.config import signal_table as signals
from railrough.components.config.parameters import RunSettings, merge, run_settings_from_document
from railrough.components.config.scenario import ScenarioError, check_run

from ..cosim.config import RunConfig
from ..cosim.observers import every_output
from ..cosim.slaves import model_description
from ..cosim.ssp import SspError, file_members, read_ssp, write_ssp
from ..cosim.system import Component, System

__all__ = ["RailroughSystem", "run_settings", "run_config", "write_system", "read_system", "observed_roles",
           "component_models", "ANNOTATION", "LABELS"]

ANNOTATION = "org.railrough.run"

#: RunConfig field -> the ``[run]`` key it comes from (how messages name it).
LABELS = {"stop_time": "run.passages", "step_size": "run.block", "algorithm": "run.algorithm",
          "order": "run.order", "adaptive": "run.adaptive", "max_change": "run.max_change_m",
          "max_relative_change": "run.max_relative_change", "min_step": "run.min_block",
          "max_step": "run.max_block", "monitor": "run.monitor",
          "observe": "run.observe", "checkpoint_every": "run.checkpoint_every",
          "checkpoint_seconds": "run.checkpoint_seconds", "step_timeout_s": "run.step_timeout_s",
          "record_steps": "run.record_blocks"}


@dataclass
class RailroughSystem(System):
    """A system with railrough's settings (see the module notes).

    Attributes
    ----------
    run : dict
        Complete, checked ``[run]`` settings.
    structure : dict
        Grid points and wheel offsets railrough's FMUs are built for (for
        building them and for in-process slaves without an FMU file).
    scenario : dict
        The scenario as written (for the record).
    warnings : list of str
        Where the scenario nears a limit of the model (the master says them once).
    annotated : bool
        The system carries railrough's settings (a scenario's, or an SSP with
        :data:`ANNOTATION`); without them every output is recorded.
    observe : list of str
        ``component.variable`` targets a user names: only these are recorded
        (each as a role of its own name).
    """

    name: str = "railrough"
    run: dict[str, Any] = field(default_factory=dict)
    structure: dict[str, Any] = field(default_factory=dict)
    scenario: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    annotated: bool = True
    observe: list[str] = field(default_factory=list)

    @property
    def settings_record(self) -> RunSettings:
        """:attr:`run` as its typed record (:class:`railrough.components.config.parameters.RunSettings`)."""
        return run_settings_from_document(self.run)

    def config(self) -> RunConfig:
        """The engine's run configuration of :attr:`run`."""
        return run_config(self.settings_record)

    def settings(self) -> dict[str, Any]:
        return {"run": self.run, "structure": self.structure, "scenario": self.scenario, "files": self.files,
                "warnings": self.warnings, "annotated": self.annotated, "observe": list(self.observe),
                "components": {c.name: {"model": c.model, "fmu": Path(c.fmu).name if c.fmu else None}
                               for c in self.components}, "railrough": railrough.__version__}


def run_settings(run: dict[str, Any], overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Complete, checked run settings: ``run`` (e.g. from an SSP) with ``overrides`` over the defaults."""
    merged = merge(merge(table.default_run(), run), overrides or {})
    problems = check_run(merged)
    if problems:
        raise ScenarioError(problems)
    return merged


def run_config(run: RunSettings) -> RunConfig:
    """The engine's configuration of the typed ``[run]`` settings."""
    return RunConfig(stop_time=run.passages, step_size=run.block, algorithm=run.algorithm, order=run.order,
                     adaptive=run.adaptive, max_change=run.max_change_m,
                     max_relative_change=run.max_relative_change, min_step=run.min_block,
                     max_step=run.max_block, monitor=run.monitor, observe=dataclasses.asdict(run.observe),
                     checkpoint_every=run.checkpoint_every, checkpoint_seconds=run.checkpoint_seconds,
                     step_timeout_s=run.step_timeout_s, record_steps=run.record_blocks, labels=LABELS)


# ------------------------------------------------------------------ SSP ----

def write_system(system: RailroughSystem, path: str | Path,
                 variables: dict[str, dict[str, tuple[str, str]]]) -> Path:
    """Write the system as an SSP archive with railrough's settings in :data:`ANNOTATION`."""
    members = {str(Path(local).resolve()): member for local, member in file_members(system).values()}
    settings = system.settings()
    settings["run"] = _map_run_paths(settings["run"], lambda v: members.get(str(Path(v).resolve()), v))
    settings["run"]["components"] = {}  # the archive holds the components themselves
    return write_ssp(system, path, variables, {ANNOTATION: json.dumps(settings, sort_keys=True)},
                     stop_time=system.run["passages"])


def read_system(path: str | Path, extract_to: str | Path) -> RailroughSystem:
    """Read an SSP archive (its FMUs and files extracted below ``extract_to``) with railrough's settings.

    Raises
    ------
    ScenarioError
        An archive that is not an SSP, or settings that do not check.
    """
    try:
        ssp = read_ssp(path, extract_to)
    except SspError as exc:
        raise ScenarioError(exc.problems, exc.source) from None
    settings: dict[str, Any] = json.loads(ssp.annotations[ANNOTATION]) if ANNOTATION in ssp.annotations else {}
    comps = ssp.system.components
    renamed = _renamed(settings.get("components", {}), comps, path)
    run = _map_run_paths(dict(settings.get("run", {})),
                         lambda v: str(ssp.extract_to / v) if v in ssp.entries else v)
    if "passages" not in run and ssp.stop_time is not None:
        run["passages"] = ssp.stop_time
    system = RailroughSystem(comps, ssp.system.connections, ssp.system.files, run=run_settings(_rename(run, renamed)),
                             structure=settings.get("structure", {}), scenario=settings.get("scenario", {}),
                             warnings=list(settings.get("warnings", [])),
                             annotated=ANNOTATION in ssp.annotations and bool(settings.get("annotated", True)),
                             observe=[_rename_target(t, renamed) for t in settings.get("observe", [])])
    known = {renamed.get(k, k): v for k, v in settings.get("components", {}).items()}
    for comp in system.components:
        comp.model = (known.get(comp.name) or {}).get("model")
    return system


def _map_run_paths(run: dict[str, Any], fn: Callable[[str], str]) -> dict[str, Any]:
    """``run`` with every non-empty file-path setting mapped by ``fn`` (a new nested dict)."""
    run = json.loads(json.dumps(run))
    for d in table.RUN:
        if d.kind != "path":
            continue
        node = run
        parts = d.key.split(".")[1:]
        for p in parts[:-1]:
            node = node.get(p, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict) and node.get(parts[-1]):
            node[parts[-1]] = fn(node[parts[-1]])
    return run


def _fmu_model(comp: Component) -> str | None:
    """The model an FMU runs (its ``modelName``), or None without a readable FMU."""
    try:
        return model_description(comp.fmu).get("modelName") if comp.fmu else None
    except Exception:  # noqa: BLE001 - an unreadable FMU is refused when it is opened, with its reason
        return None


def _renamed(annotated: dict[str, Any], components: list[Component], source: str | Path) -> dict[str, str]:
    """Instances renamed in the SSD since the annotation was written: matched by their FMU file, else by the
    model their FMU runs; :class:`ScenarioError` for an entry that matches no component."""
    present = {c.name for c in components}
    out: dict[str, str] = {}
    missing = [old for old in annotated if old not in present]
    for old in missing:
        info = annotated[old] or {}
        free = [c for c in components if c.name not in annotated and c.name not in out.values()]
        same = [c.name for c in free if info.get("fmu") and c.fmu and Path(c.fmu).name == info["fmu"]]
        if len(same) != 1 and info.get("model"):
            same = [c.name for c in free if _fmu_model(c) == info["model"]]
        if len(same) == 1:
            out[old] = same[0]
    unresolved = [old for old in missing if old not in out]
    if unresolved:
        raise ScenarioError([
            f"annotation {ANNOTATION} names the component {old!r} (model {annotated[old].get('model')}, FMU "
            f"{annotated[old].get('fmu')}), which is not in the system and runs in none of its components: "
            f"{', '.join(sorted(present))}" for old in unresolved], source)
    return out


def component_models(system: System) -> dict[str, str | None]:
    """The model each component runs: railrough's slave class, else its FMU's ``modelName``."""
    return {c.name: c.model or _fmu_model(c) for c in system.components}


def observed_roles(system: RailroughSystem, slaves: dict[str, Any], observe: dict[str, str]) -> dict[str, str]:
    """What a run of ``system`` records: role -> ``component.variable``.

    The targets a user named (:attr:`RailroughSystem.observe`), each its own role; else, with railrough's
    settings, ``observe`` (``run.observe``); else every output of every component, with the roles of
    railrough's results (``roughness``, ``speed_m_s``, ...; the signal table's) where one component runs the
    model that records them, so that the results and the plots are made.
    """
    if system.observe:
        return {target: target for target in system.observe}
    if system.annotated:
        return dict(observe)
    models = component_models(system)
    roles: dict[str, str] = {}
    for sig in signals.observed():
        runs = [name for name, model in models.items() if model == (sig.observed_at or sig.producer)]
        if len(runs) == 1 and (sig.kind == "parameter" or sig.name in {v.partition("[")[0] for v in
                                                                        slaves[runs[0]].variables}):
            roles[sig.result] = f"{runs[0]}.{sig.name}"
    taken = set(roles.values())
    roles.update({role: target for role, target in every_output(slaves).items() if target not in taken})
    return roles


def _rename_target(target: str, renamed: dict[str, str]) -> str:
    component, dot, rest = target.partition(".")
    return f"{renamed.get(component, component)}{dot}{rest}"


def _rename(run: dict[str, Any], renamed: dict[str, str]) -> dict[str, Any]:
    """The run settings with the component names of ``renamed`` replaced (observe, monitor, order)."""
    if not renamed:
        return run
    run = dict(run)
    if "observe" in run:
        run["observe"] = {k: _rename_target(v, renamed) for k, v in run["observe"].items()}
    for key in ("monitor",):
        if key in run:
            run[key] = [_rename_target(v, renamed) for v in run[key]]
    if "order" in run:
        run["order"] = [renamed.get(v, v) for v in run["order"]]
    return run
