"""Parameter sweeps: a base scenario, swept keys, one co-simulation run per case on dask.distributed.

A sweep file (TOML) names a base scenario and the keys that change::

    base = "soft_pad.toml"        # a scenario file, relative to this file; or inline tables
                                  # ([base.pad], [base.run], ...); none: the embedded default (Table 1)
    [sweep]
    mode = "grid"                 # grid: every combination, the first key varying slowest;
                                  # zip: the i-th values of every key together (lists of one length)
    backend = "local"             # local: the slaves in the worker's Python (default); fmu: built FMUs
    plots = false                 # each case's own PNGs (report.png, ...); default false

    [sweep.keys]                  # any scenario key, [run] included, as a quoted dotted key
    "pad.stiffness_N_m" = [1.0e8, 3.5e8, 1.0e9]
    "operation.speed_m_s" = [20.0, 40.0, 60.0]

    [sweep.plot]
    quantity = "band_level@31.5cm"   # rms | max_exceedance | band_level@<cm>cm | band_exceedance@<cm>cm
    x = "operation.speed_m_s"        # the swept key along the axis (default: the first)

or, instead of ``[sweep.keys]``, an explicit list of cases, each setting any keys::

    [[case]]
    "pad.stiffness_N_m" = 1.0e8
    [[case]]
    "operation.speed_m_s" = 60.0
    "run.passages" = 2.0e5

Relative file names in the base scenario file are relative to that file,
those of the sweep file (the swept values) to the sweep file.  Every case is
checked (:func:`railrough.components.config.scenario.load_scenario`) before any run;
a bad sweep file raises :class:`SweepError`, bad cases a
:class:`~railrough.components.config.scenario.ScenarioError` naming the case.

Each case is an independent run (:func:`railrough.orchestrator.app.runner.run`)
in its own folder, one task on dask.distributed: a local cluster of process
workers (one thread each: the FMUs of one process share one interpreter), or
an existing cluster (``scheduler``), whose workers must have railrough
installed and see the output folder at the same path; the workers are warmed
as they join, and an open cluster can serve several sweeps
(:mod:`.sweep_cluster`).  Each finished case's final state is read as it
finishes, while the others run.  A failed case is reported with its error
and does not stop the others.  Output layout::

    OUT/sweep.json     the plan: the sweep file, mode, keys, each case's values and scenario digest (first)
    OUT/case_000/      one run folder per case: scenario.toml, then what ``railrough run`` writes;
                       error.txt (the traceback) if the case failed
    OUT/operators/     the track operators shared by the cases (unless a scenario names run.operator_cache)
    OUT/fmus/          backend fmu: the FMUs, built once per grid and wheel layout
    OUT/sweep.nc       the final state of every case: one dimension per swept key (grid) or ``case``
    OUT/sweep.csv      one row per case: values, status, rms, worst exceedance, band levels, error
    OUT/sweep.png      the plot quantity against the swept keys

The sweep's own files are written to a temporary name and renamed.  With
``resume``, a case whose ``run.json`` says finished (and whose results are
written) is skipped, an interrupted one continues from its latest checkpoint
(:func:`railrough.orchestrator.app.runner.resume`) and one without a checkpoint
starts again; the cases must be those of ``OUT/sweep.json``.  The plot is
redrawn from the finished cases, so a changed ``[sweep.plot]`` is applied by
resuming.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import re
import shutil
import time
import tomllib
import traceback
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import railrough
from railrough.components.config import parameter_table as table
from railrough.components.config.scenario import ScenarioError, dotted_keys, load_scenario, read_scenario, toml_text
from railrough.errors import RailroughError

__all__ = ["SweepError", "Case", "Sweep", "CasePlan", "read_sweep", "plan", "run_case", "run_sweep",
           "QUANTITY_HELP"]

MODES = ("grid", "zip")
BACKENDS = ("local", "fmu")
QUANTITY_HELP = "rms, max_exceedance, band_level@<wavelength>cm or band_exceedance@<wavelength>cm"
#: The most cases one sweep may hold.
MAX_CASES = 100_000
_QUANTITY = re.compile(r"(band_level|band_exceedance)@(\d+(?:\.\d*)?|\.\d+)cm")
_CASE_FOLDER = re.compile(r"case_\d+")
_SWEEP_FILES = ("sweep.json", "sweep.nc", "sweep.csv", "sweep.png")


class SweepError(RailroughError, ValueError):
    """A sweep file or folder that cannot be used; ``problems`` lists every reason, ``source`` names it."""

    def __init__(self, problems: list[str], source: str | Path | None = None):
        self.problems = list(problems)
        self.source = None if source is None else str(source)
        super().__init__(str(self))

    def __str__(self) -> str:
        text = "; ".join(self.problems)
        return f"{self.source}: {text}" if self.source else text


@dataclass(frozen=True)
class Case:
    """One case of a sweep: its stable name and the swept keys it sets (dotted key -> value)."""

    name: str
    values: dict[str, Any]


@dataclass(frozen=True)
class Sweep:
    """A checked sweep file.

    Attributes
    ----------
    source : Path
        The sweep file.
    mode : str
        ``grid``, ``zip`` or ``cases`` (an explicit ``[[case]]`` list).
    keys : tuple of str
        The swept keys, in the order of the file (for ``cases``: as they first appear).
    values : dict
        grid and zip: each key's list of values.
    cases : tuple of Case
        In order; grid: the first key varies slowest.
    base : dict
        The base scenario document, its file names absolute.
    base_name : str
        The base scenario file, ``inline`` or ``default``.
    backend : str
    plots : bool
        Whether each case writes its PNGs.
    quantity : str
        What the sweep's plot shows.
    plot_x : str
        The swept key along the plot's axis.
    """

    source: Path
    mode: str
    keys: tuple[str, ...]
    values: dict[str, list[Any]]
    cases: tuple[Case, ...]
    base: dict[str, Any]
    base_name: str
    backend: str = "local"
    plots: bool = False
    quantity: str = "rms"
    plot_x: str = ""

    @property
    def directory(self) -> Path:
        """The sweep file's folder (relative names of the swept values start here)."""
        return self.source.resolve().parent

    @property
    def shape(self) -> tuple[int, ...]:
        """grid: the number of values of each key; otherwise the number of cases."""
        if self.mode == "grid":
            return tuple(len(self.values[k]) for k in self.keys)
        return (len(self.cases),)


@dataclass(frozen=True)
class CasePlan:
    """A case ready to run: its folder, checked scenario and the values of every swept key.

    Attributes
    ----------
    name : str
    directory : Path
    values : dict
        The swept keys it sets, as the sweep file gives them.
    coords : dict
        Every swept key's value in this case (the base's where the case sets none).
    scenario : str
        Its scenario as TOML (``scenario.toml`` of its folder), file names absolute.
    digest : str
        SHA-256 of ``scenario``.
    structure : dict
        ``grid_points`` and ``wheel_offsets`` (what the FMUs are built for).
    """

    name: str
    directory: Path
    values: dict[str, Any]
    coords: dict[str, Any]
    scenario: str
    digest: str
    structure: dict[str, Any] = field(default_factory=dict)


# ------------------------------------------------------------ the sweep file ----

def _is_scenario_key(key: str) -> bool:
    try:
        table.by_key(key)
        return True
    except KeyError:
        parts = key.split(".")
        return len(parts) > 3 and parts[:2] == ["run", "components"] and all(parts)


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True)


def _known(section: str, doc: Mapping[str, Any], allowed: tuple[str, ...]) -> list[str]:
    return [f"unknown key {table.shown(section + k)}; known: {', '.join(allowed)}" for k in doc if k not in allowed]


def _choice(sweep: Mapping[str, Any], key: str, allowed: tuple[str, ...], default: str) -> tuple[str, list[str]]:
    value = sweep.get(key, default)
    if value not in allowed:
        return default, [f"sweep.{key} = {value!r}: must be {' or '.join(allowed)}"]
    return value, []


def _base(value: Any, directory: Path) -> tuple[dict[str, Any], str, list[str]]:
    """The base document (its file names made absolute), its name, and the problems."""
    if value is None:
        return {}, "default", []
    if isinstance(value, Mapping):
        return copy.deepcopy(dict(value)), "inline", []
    if not isinstance(value, str) or not value:
        return {}, "", [f"base = {value!r}: must be a scenario file name or a table of scenario sections"]
    path = Path(value).expanduser()
    path = path if path.is_absolute() else directory / path
    try:
        document = read_scenario(path)
    except ScenarioError as exc:
        return {}, str(path), [f"base = {value!r}: {p}" for p in exc.problems]
    return _absolute_files(document, path.resolve().parent), str(path), []


def _absolute_files(document: dict[str, Any], directory: Path) -> dict[str, Any]:
    """``document`` with its relative file and folder names (``[run]``) made absolute from ``directory``."""
    out = copy.deepcopy(document)
    run = out.get("run")
    if not isinstance(run, dict):
        return out

    def absolute(name: Any) -> Any:
        if not isinstance(name, str) or not name:
            return name
        p = Path(name).expanduser()
        return str(p if p.is_absolute() else (directory / p).resolve())

    for d in table.RUN:
        node: Any = run
        parts = d.key.split(".")[1:]
        for p in parts[:-1]:
            node = node.get(p) if isinstance(node, dict) else None
        if not isinstance(node, dict) or parts[-1] not in node:
            continue
        if d.kind in ("path", "folder"):
            node[parts[-1]] = absolute(node[parts[-1]])
        elif d.kind == "components" and isinstance(node[parts[-1]], dict):
            for entry in node[parts[-1]].values():
                if isinstance(entry, dict) and "fmu" in entry:
                    entry["fmu"] = absolute(entry["fmu"])
    return out


def _keys(doc: Any, label: str) -> tuple[dict[str, Any], list[str]]:
    if not isinstance(doc, Mapping):
        return {}, [f"{label} must be a table of scenario keys, got {type(doc).__name__}"]
    flat = dotted_keys(doc)
    problems = [f"{label}.{k!r}: not a scenario key (railrough parameters lists them)"
                for k in flat if not _is_scenario_key(k)]
    return flat, problems


def _quantity(plot: Mapping[str, Any]) -> tuple[str, list[str]]:
    q = plot.get("quantity", "rms")
    if q in ("rms", "max_exceedance") or (isinstance(q, str) and _QUANTITY.fullmatch(q)):
        return q, []
    return "rms", [f"sweep.plot.quantity = {q!r}: must be {QUANTITY_HELP}"]


def read_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file (module notes).

    Raises
    ------
    SweepError
        Listing every problem of the file, each naming the key and what is allowed.
    """
    path = Path(path)
    if not path.is_file():
        raise SweepError(["no such file" if not path.exists() else "not a file"], path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise SweepError(["not a text file"], path) from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError([f"not valid TOML: {exc}"], path) from None
    directory = path.resolve().parent
    problems = _known("", doc, ("base", "sweep", "case"))
    sweep = doc.get("sweep", {})
    if not isinstance(sweep, Mapping):
        problems.append(f"[sweep] must be a table, got {type(sweep).__name__}")
        sweep = {}
    problems += _known("sweep.", sweep, ("mode", "backend", "plots", "keys", "plot"))
    base, base_name, more = _base(doc.get("base"), directory)
    problems += more
    backend, more = _choice(sweep, "backend", BACKENDS, "local")
    problems += more
    plots = sweep.get("plots", False)
    if not isinstance(plots, bool):
        problems.append(f"sweep.plots = {plots!r}: must be true or false")
    plot = sweep.get("plot", {})
    if not isinstance(plot, Mapping):
        problems.append(f"[sweep.plot] must be a table, got {type(plot).__name__}")
        plot = {}
    problems += _known("sweep.plot.", plot, ("quantity", "x"))
    quantity, more = _quantity(plot)
    problems += more

    listed = doc.get("case")
    mode = "cases" if listed is not None else sweep.get("mode", "grid")
    values: dict[str, list[Any]] = {}
    cases: list[dict[str, Any]] = []
    if "keys" in sweep and listed is not None:
        problems.append("give [sweep.keys] or [[case]] tables, not both")
    elif "keys" not in sweep and listed is None:
        problems.append("nothing to sweep: give [sweep.keys] (lists of values) or [[case]] tables")
    elif listed is not None:
        mode = "cases"
        if "mode" in sweep:
            problems.append("sweep.mode: only with [sweep.keys] ([[case]] tables list the cases themselves)")
        if not isinstance(listed, list) or not listed or not all(isinstance(c, Mapping) for c in listed):
            problems.append("case: must be [[case]] tables of scenario keys")
        else:
            for i, entry in enumerate(listed, start=1):
                flat, more = _keys(entry, f"case[{i}]")
                problems += more
                if not flat:
                    problems.append(f"case[{i}]: sets no key (the base alone is one case: set any key of it)")
                cases.append(flat)
    else:
        mode, more = _choice(sweep, "mode", MODES, "grid")
        problems += more
        values, more = _keys(sweep["keys"], "sweep.keys")
        problems += more
        if not values and not more:
            problems.append("sweep.keys: no key to sweep")
        for key, v in values.items():
            if not isinstance(v, list) or not v:
                problems.append(f"sweep.keys.{key!r} = {v!r}: must be a non-empty list of the key's values")
            elif mode == "grid":
                seen = [_canonical(x) for x in v]
                twice = sorted({s for s in seen if seen.count(s) > 1})
                if twice:
                    problems.append(f"sweep.keys.{key!r}: lists {', '.join(twice)} more than once "
                                    "(each value of a grid key once)")
        lengths = {k: len(v) for k, v in values.items() if isinstance(v, list)}
        if mode == "zip" and len(set(lengths.values())) > 1:
            problems.append("sweep.mode = 'zip': the keys need lists of one length; got "
                            + ", ".join(f"{k}: {n}" for k, n in lengths.items()))
        count = math.prod(lengths.values()) if mode == "grid" else max(lengths.values(), default=0)
        if count > MAX_CASES:
            problems.append(f"sweep.keys: {count} cases; at most {MAX_CASES}")
        if not problems:
            if mode == "grid":
                cases = [dict(zip(values, combo)) for combo in itertools.product(*values.values())]
            else:
                cases = [dict(zip(values, combo)) for combo in zip(*values.values())]
    if len(cases) > MAX_CASES:
        problems.append(f"{len(cases)} cases: at most {MAX_CASES}")
    keys = tuple(values) if mode != "cases" else tuple(dict.fromkeys(k for c in cases for k in c))
    plot_x = plot.get("x", keys[0] if keys else "")
    if keys and plot_x not in keys:
        problems.append(f"sweep.plot.x = {plot_x!r}: must be one of the swept keys: {', '.join(keys)}")
    if problems:
        raise SweepError(problems, path)
    width = max(3, len(str(len(cases) - 1)))
    named = tuple(Case(f"case_{i:0{width}d}", c) for i, c in enumerate(cases))
    return Sweep(path, mode, keys, values, named, base, base_name, backend, plots, quantity, plot_x)


# ------------------------------------------------------------ the plan ----

def _coordinate(sc, key: str, values: Mapping[str, Any]) -> Any:
    """The value of a swept key in a checked scenario (reals as floats); a file name as the case gives it."""
    try:
        d = table.by_key(key)
    except KeyError:
        d = None
    if key in values and (d is None or d.kind in ("path", "folder")):
        return values[key]
    if key.startswith("run."):
        try:
            value = sc.run_value(key)
        except (KeyError, TypeError):
            return values.get(key)
    else:
        section, _, name = key.partition(".")
        value = sc.physics[section][name]
    if d is not None and d.kind == "real" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _as_written(sc) -> dict[str, Any]:
    """The document a scenario gives, its file and folder names as resolved (absolute)."""
    doc = copy.deepcopy(sc.given)
    run = doc.get("run", {})
    for d in table.RUN:
        node: Any = run
        parts = d.key.split(".")[1:]
        for p in parts[:-1]:
            node = node.get(p, {}) if isinstance(node, dict) else {}
        if not isinstance(node, dict) or parts[-1] not in node:
            continue
        if d.kind in ("path", "folder"):
            node[parts[-1]] = sc.run_value(d.key)
        elif d.kind == "components":
            for name, entry in node[parts[-1]].items():
                entry["fmu"] = sc.run["components"][name]["fmu"]
    return doc


def _describe(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in values.items())


def plan(sweep: Sweep, out: str | Path) -> list[CasePlan]:
    """Check every case and give each its folder in ``out`` and its scenario.

    Cases that name no operator cache share ``out/operators``.

    Raises
    ------
    ScenarioError
        Every problem of every case, each naming its case and values; a problem of every case
        once, naming the base.
    """
    out = Path(out).resolve()
    found: list[tuple[Case, list[str]]] = []
    plans = []
    for case in sweep.cases:
        try:
            sc = load_scenario(sweep.base, case.values, base_dir=sweep.directory)
            if not sc.run["operator_cache"]:
                sc = load_scenario(sweep.base, {**case.values, "run.operator_cache": str(out / "operators")},
                                   base_dir=sweep.directory)
        except ScenarioError as exc:
            found.append((case, exc.problems))
            continue
        text = toml_text(_as_written(sc))
        if tomllib.loads(text) != _as_written(sc):
            raise ScenarioError([f"{case.name}: its scenario cannot be written as TOML"], sweep.source)
        coords = {k: _coordinate(sc, k, case.values) for k in sweep.keys}
        structure = {"grid_points": sc.physics["numerics"]["grid_points"],
                     "wheel_offsets": [float(v) for v in sc.physics["operation"]["wheel_offsets_m"]],
                     "bays": sc.physics["cell"]["bays"]}
        plans.append(CasePlan(case.name, out / case.name, dict(case.values), coords, text,
                              hashlib.sha256(text.encode()).hexdigest(), structure))
    if found:
        common = set.intersection(*(set(p) for _, p in found)) if len(found) == len(sweep.cases) > 1 else set()
        problems = [f"base ({sweep.base_name}): {p}" for p in found[0][1] if p in common]
        for case, case_problems in found:
            problems += [f"{case.name} ({_describe(case.values)}): {p}" for p in case_problems if p not in common]
        raise ScenarioError(problems, sweep.source)
    return plans


# ------------------------------------------------------------ one case (on a worker) ----

def _finished(directory: Path) -> bool:
    """Whether the run in ``directory`` finished and its results are written."""
    try:
        info = json.loads((directory / "run.json").read_text())
    except (OSError, ValueError):
        return False
    return bool(info.get("finished")) and (directory / "results.nc").is_file()


def _error_text(exc: BaseException) -> str:
    # the runs' machinery, loaded when cases run: `railrough sweep --dry-run` loads no numpy
    from ..cosim.slaves import SlaveError

    text = str(exc) if isinstance(exc, (SlaveError, ScenarioError)) else f"{type(exc).__name__}: {exc}"
    return " ".join(text.split())


def run_case(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Run (or continue) one case; the task each worker runs.

    Parameters
    ----------
    spec : mapping
        ``name``, ``directory`` (holding ``scenario.toml``), ``backend``, ``fmu_dir`` (or None),
        ``plots`` and ``resume`` (continue from the latest checkpoint if there is one; a damaged
        checkpoint, :class:`~railrough.orchestrator.cosim.checkpoints.CheckpointError`, starts it again).

    Returns
    -------
    dict
        ``case``, ``status`` (``finished`` or ``failed``), ``error`` (one line, empty if none),
        ``start`` (``new`` or ``resumed``) and ``wall_time_s``; a failure's traceback is in
        ``error.txt`` of the case's folder.
    """
    # the runs' machinery, loaded when cases run: `railrough sweep --dry-run` loads no numpy
    from ..cosim.checkpoints import Checkpointer, CheckpointError
    from .runner import resume, run

    out = Path(spec["directory"])
    t0 = time.perf_counter()
    latest = Checkpointer(out, 0).latest() if spec.get("resume") else None
    start = "resumed" if latest is not None and latest.is_dir() else "new"
    report = {"case": spec["name"], "status": "failed", "error": "", "start": start}
    (out / "error.txt").unlink(missing_ok=True)

    def afresh():
        return run(out / "scenario.toml", out, backend=spec["backend"], fmu_dir=spec.get("fmu_dir"),
                   quiet=True, plots=spec["plots"])

    try:
        if start == "resumed":
            try:
                result = resume(out, quiet=True, plots=spec["plots"])
            except CheckpointError:
                report["start"] = "new"  # a damaged checkpoint is never trusted: the case starts again
                result = afresh()
        else:
            result = afresh()
        if result.finished:
            report["status"] = "finished"
        else:
            report["error"] = f"stopped after block {result.blocks} without finishing"
    except Exception as exc:  # noqa: BLE001 - every failure of a case is reported, the others go on
        report["error"] = _error_text(exc)
        (out / "error.txt").write_text(traceback.format_exc())
    report["wall_time_s"] = time.perf_counter() - t0
    return report


# ------------------------------------------------------------ the sweep ----

def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _plan_document(sweep: Sweep, plans: list[CasePlan]) -> dict[str, Any]:
    return {"railrough": railrough.__version__, "sweep": str(sweep.source.resolve()), "mode": sweep.mode,
            "keys": list(sweep.keys), "values": sweep.values, "base": sweep.base_name, "backend": sweep.backend,
            "cases": [{"name": p.name, "values": p.values, "coords": p.coords, "digest": p.digest}
                      for p in plans]}


def _check_resumable(out: Path, plans: list[CasePlan]) -> None:
    try:
        before = json.loads((out / "sweep.json").read_text())
    except (OSError, ValueError):
        raise SweepError(["no sweep to resume here (no readable sweep.json); run it without --resume"], out) from None
    old = {c["name"]: c["digest"] for c in before.get("cases", [])}
    new = {p.name: p.digest for p in plans}
    if old != new:
        changed = sorted(n for n in set(old) | set(new) if old.get(n) != new.get(n))
        shown = ", ".join(changed[:5]) + (", ..." if len(changed) > 5 else "")
        raise SweepError([f"the sweep started here has other cases ({shown} differ); run it without --resume "
                          "to start again, or choose another --out"], out)


def _clear(out: Path) -> None:
    """Remove an earlier sweep's case folders and files from ``out`` (the operator cache and FMUs stay)."""
    if not out.is_dir():
        return
    for entry in out.iterdir():
        if entry.is_dir() and _CASE_FOLDER.fullmatch(entry.name):
            shutil.rmtree(entry)
        elif entry.name in _SWEEP_FILES:
            entry.unlink()


def _fmus(out: Path, plans: list[CasePlan]) -> dict[str, Path]:
    """The FMUs of each structure (built once, into ``out/fmus/<digest>``), by case name."""
    # the runs' machinery, loaded when cases run: `railrough sweep --dry-run` loads no numpy
    from .fmu_build import build_fmus

    by_case = {}
    for p in plans:
        text = json.dumps({"version": railrough.__version__, **p.structure}, sort_keys=True)
        directory = out / "fmus" / hashlib.sha256(text.encode()).hexdigest()[:16]
        if not (directory / "built.json").is_file():
            if directory.exists():
                shutil.rmtree(directory)
            build_fmus(directory, p.structure)
            _write_atomic(directory / "built.json", text)
        by_case[p.name] = directory
    return by_case


@contextmanager
def _cluster(cluster, workers: int, scheduler: str | None):
    """The open ``cluster`` as it is (left open), else a new :class:`~.sweep_cluster.SweepCluster`, closed after;
    a scheduler that cannot be reached is a :class:`SweepError`."""
    # the runs' machinery, loaded when cases run: `railrough sweep --dry-run` loads no numpy
    from .sweep_cluster import SweepCluster, SweepClusterError

    if cluster is not None:
        yield cluster
        return
    try:
        opened = SweepCluster(workers, scheduler).__enter__()
    except SweepClusterError as exc:
        raise SweepError(exc.problems, exc.source) from None
    try:
        yield opened
    finally:
        opened.close()


class SweepResult(dict):
    """What a sweep did: ``directory``, ``cases``, ``finished``, ``failed`` (name -> error), ``skipped``,
    ``resumed``, ``workers``, the times ``wall_time_s`` (all), ``cluster_start_s`` (connecting or starting
    the workers), ``cases_time_s`` (from submitting the cases to the last one's end) and
    ``results_time_s`` (the combined files), the files ``netcdf``, ``csv``, ``plot`` and ``plot_error``."""


def run_sweep(sweep: Sweep, out: str | Path, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, quiet: bool = False,
              report: Callable[[str], None] | None = None, cluster=None) -> SweepResult:
    """Run every case of ``sweep`` into ``out`` and write the combined results (module notes).

    Parameters
    ----------
    sweep : Sweep
    out : path
        The sweep's folder.
    workers : int, optional
        Process workers of the local cluster (default: the CPUs, at most one per case to run).
    scheduler : str, optional
        Address of an existing dask scheduler (instead of a local cluster).
    resume : bool
        Skip the finished cases of an earlier sweep in ``out``, continue the interrupted ones.
    quiet : bool
        No progress bar.
    report : callable, optional
        Called with a line for each failed case as it fails.
    cluster : SweepCluster, optional
        An open cluster (:class:`~.sweep_cluster.SweepCluster`) to run the cases on, kept open after
        the sweep (``workers`` and ``scheduler`` are then not used): several sweeps on one cluster pay
        its start and its workers' warming once.

    Raises
    ------
    ScenarioError
        A case that does not pass the scenario check (before any run).
    SweepError
        ``resume`` of a folder without this sweep; a scheduler that cannot be reached.
    """
    # the runs' machinery, loaded when cases run: `railrough sweep --dry-run` loads no numpy
    from tqdm import tqdm

    from .sweep_results import final_state, write_results

    t0 = time.perf_counter()
    out = Path(out).resolve()
    plans = plan(sweep, out)
    if resume:
        _check_resumable(out, plans)
    else:
        _clear(out)
    out.mkdir(parents=True, exist_ok=True)
    _write_atomic(out / "sweep.json", json.dumps(_plan_document(sweep, plans), indent=2, default=str))
    for p in plans:
        p.directory.mkdir(exist_ok=True)
        if not (p.directory / "scenario.toml").is_file():
            _write_atomic(p.directory / "scenario.toml", p.scenario)

    done = {p.name for p in plans if resume and _finished(p.directory)}
    todo = [p for p in plans if p.name not in done]
    fmus = _fmus(out, todo) if sweep.backend == "fmu" else {}
    reports: dict[str, dict[str, Any]] = {name: {"case": name, "status": "finished", "error": "", "start": "done"}
                                          for name in done}
    used = 0
    timing = {"cluster_start_s": 0.0, "cases_time_s": 0.0}
    if todo:
        used = max(1, min(workers or os.cpu_count() or 1, len(todo)))
        specs = [{"name": p.name, "directory": str(p.directory), "backend": sweep.backend,
                  "fmu_dir": str(fmus[p.name]) if p.name in fmus else None, "plots": sweep.plots,
                  "resume": resume} for p in todo]
        bar = tqdm(total=len(plans), initial=len(done), unit="case", desc="sweep", disable=quiet, leave=not quiet)
        token = uuid.uuid4().hex[:8]
        try:
            t_start = time.perf_counter()
            with _cluster(cluster, used, scheduler) as opened:
                from distributed import as_completed

                client = opened.client
                used = opened.workers if cluster is not None else used
                timing["cluster_start_s"] = time.perf_counter() - t_start
                t_cases = time.perf_counter()
                futures = client.map(run_case, specs, key=[f"railrough-{s['name']}-{token}" for s in specs],
                                     pure=False)
                names = {f.key: s["name"] for f, s in zip(futures, specs)}
                reports_dirs = {s["name"]: s["directory"] for s in specs}
                try:
                    for future in as_completed(futures, loop=client.loop):
                        name = names[future.key]
                        if future.status == "finished":
                            reports[name] = future.result()
                            if reports[name]["status"] == "finished":  # read while the others run
                                reports[name]["final"] = final_state(Path(reports_dirs[name]))
                        else:
                            exc = future.exception()
                            reports[name] = {"case": name, "status": "failed", "start": "new",
                                             "error": f"its worker failed: {_error_text(exc)}"}
                        if reports[name]["status"] != "finished" and report:
                            report(f"{name} failed: {reports[name]['error']}")
                        bar.update(1)
                        bar.set_postfix(failed=sum(r["status"] != "finished" for r in reports.values()))
                    timing["cases_time_s"] = time.perf_counter() - t_cases
                finally:
                    client.cancel(futures)
        finally:
            bar.close()
    t_results = time.perf_counter()
    files = write_results(sweep, plans, reports, out)
    timing["results_time_s"] = time.perf_counter() - t_results
    status, errors = files.pop("status"), files.pop("errors")
    failed = {n: errors[n] for n in sorted(status) if status[n] != "finished"}
    return SweepResult(directory=str(out), cases=len(plans), finished=len(plans) - len(failed), failed=failed,
                       skipped=sorted(done), resumed=sorted(n for n, r in reports.items() if r["start"] == "resumed"),
                       workers=used, scheduler=scheduler, wall_time_s=time.perf_counter() - t0, **timing, **files)
