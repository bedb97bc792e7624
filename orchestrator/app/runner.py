"""Running a scenario or an SSP system end to end: build, initialise, step, record, resume.

Output directory layout::

    OUT/system.ssp        the system that was run (FMUs included for the fmu backend)
    OUT/run.json          backend, source, version, notices, set-up and stepping times
    OUT/records.bin/.json the observations, one row per block, appended as they come
    OUT/replay/           the logged inputs of slaves that cannot save their state
    OUT/checkpoints/      the latest checkpoint (slave states, master state, checksums)
    OUT/results.nc        netCDF results (bands named by wavelength_cm, ISO 3095 exceedance per band)
    OUT/summary.csv       one row per block: scalars, the worst exceedance, L_40cm_dB ... per band
    OUT/report.png        one page: final profile, harmonic spectrum, band levels against ISO 3095, rms
    OUT/profiles.png, spectra.png
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
import sys
import time
import traceback
from pathlib import Path
from typing import Any, Callable

import railrough
from railrough.fmus.build_info import build_annotation, structure_of

from ..cosim.archives import Archive, ArchiveRefused
from ..cosim.checkpoints import Checkpointer
from ..cosim.guards import RunError, Watchdog
from ..cosim.master import Master
from ..cosim.slaves import Slave, SlaveError
from ..cosim.ssp import is_ssp
from .fmu_build import build_fmus, fmus_for
from .guards import folder_lock, output_folder, remove_partial, stop_signals
from .limits import Limits
from .progress import phase, voice
from .results import PLOTS, final_figures, write_results
from .scenario_system import system_from_scenario
from .scenarios import shown
from .slaves import open_slaves
from .system import RailroughSystem, observed_roles, read_system, run_settings, write_system

__all__ = ["build_fmus", "load_system", "attach_fmus", "export_ssp", "master_for", "run", "resume", "RunResult", "RunError"]


@dataclasses.dataclass
class RunResult:
    """Paths and figures of a finished, interrupted or failed run (:meth:`as_dict` for JSON).

    Attributes
    ----------
    directory : str
        The run's folder.
    blocks, passages : int, float
        Blocks and passages reached.
    finished : bool
        The run reached its passages.
    backend : str
        ``fmu`` or ``local``.
    setup_time_s, stepping_time_s, wall_time_s, time_per_block_s : float
        Seconds of the set-up, of the stepping, of both, and of a block on average.
    rejected_blocks : int
        Adaptive blocks repeated smaller.
    notices : list of str
        What the run said once (loss of contact, saturation, ...).
    interrupted : str or None
        The signal that stopped the run after its block.
    nothing_to_resume : bool
        ``resume`` of a finished run without more passages.
    results : str or None
        Path of ``results.nc``.
    files : list of str
        Every file the results wrote.
    rms_m, max_exceedance_dB, max_exceedance_band_cm : float
        The final profile's rms, its worst band over the ISO 3095 limit and that band (NaN: none recorded).
    """

    directory: str
    blocks: int | None = None
    passages: float | None = None
    finished: bool = False
    backend: str = ""
    setup_time_s: float = math.nan
    stepping_time_s: float = math.nan
    wall_time_s: float = math.nan
    time_per_block_s: float = math.nan
    rejected_blocks: int = 0
    notices: list[str] = dataclasses.field(default_factory=list)
    interrupted: str | None = None
    nothing_to_resume: bool = False
    results: str | None = None
    files: list[str] = dataclasses.field(default_factory=list)
    rms_m: float = math.nan
    max_exceedance_dB: float = math.nan
    max_exceedance_band_cm: float = math.nan

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def master_for(system: RailroughSystem, slaves: dict[str, Slave], directory: str | Path,
               notice: Callable[[str], None] | None = None, fresh: bool = True) -> Master:
    """The engine's master for a railrough system: its ``[run]`` settings, what it records
    (:func:`~.system.observed_roles`), its warnings, the model's limits."""
    config = system.config()
    config = dataclasses.replace(config, observe=observed_roles(system, slaves, config.observe))
    master = Master(system, config, slaves, directory, notice=notice, fresh=fresh, notices=system.warnings)
    master.observers.append(Limits(master.say))
    return master


def load_system(source: str | Path | None, work: Path | None, backend: str, fmu_dir: str | Path | None = None,
                overrides: dict[str, Any] | None = None, quiet: bool = True, fmus: bool = True) -> RailroughSystem:
    """The system of a scenario TOML, an SSP archive (extracted into ``work/ssp``), or the embedded default
    (None); ``fmus``: find the FMUs of railrough's components (:func:`attach_fmus`)."""
    if source is not None and str(source).endswith(".ssp"):
        system = read_system(source, work / "ssp")
        system.run = run_settings(system.run, overrides)
        return system
    system = system_from_scenario(source, overrides=overrides)
    if fmus:
        attach_fmus(system, backend, fmu_dir, quiet)
    return system


def attach_fmus(system: RailroughSystem, backend: str, fmu_dir: str | Path | None = None, quiet: bool = True) -> None:
    """Point railrough's components at their FMUs: those of ``fmu_dir``, else (backend ``fmu``) the cache's,
    built there once per version and structure."""
    ours = [comp for comp in system.components if comp.model is not None]
    if ours and (backend == "fmu" or fmu_dir):
        if fmu_dir:
            directory = Path(fmu_dir).resolve()
            _check_built_for(directory, [c.model for c in ours], system.structure, fmu_dir)
        else:
            with phase("the FMUs (built once per version and structure, then from the cache)", quiet):
                directory = fmus_for(system.structure)
        for comp in ours:
            comp.fmu = str(directory / f"{comp.model}.fmu")


def _structure_text(grid_points: Any, offsets: Any, bays: int = 1) -> str:
    offsets = [float(v) for v in offsets or [0.0]]
    wheels = f"{len(offsets)} wheel{'s' if len(offsets) > 1 else ''}"
    cell = f" per bay over {bays} bays" if bays != 1 else ""
    return f"{grid_points} grid points{cell} and {wheels}" + (
        f" (offsets {', '.join(f'{v:g}' for v in offsets)} m)" if len(offsets) > 1 else "")


def _check_built_for(directory: Path, models: list[str], structure: dict[str, Any], given: str | Path) -> None:
    """Refuse, in one line, FMUs of ``directory`` (``--fmus``) that railrough built for another structure."""
    for model in models:
        try:
            with Archive(directory / f"{model}.fmu") as archive:
                build = build_annotation(archive.read_xml("modelDescription.xml"))
        except (OSError, KeyError, ArchiveRefused):
            continue  # opening the FMU says what is wrong with it
        built = structure_of(build) if build else {}
        if not built:
            continue
        wanted = (int(structure["grid_points"]), [float(v) for v in structure["wheel_offsets"]],
                  int(structure.get("bays", 1)))
        have = (int(built.get("grid_points", 0)), [float(v) for v in built.get("wheel_offsets", [0.0])],
                int(built.get("bays", 1)))
        if have != wanted:
            offsets = ",".join(f"{v:g}" for v in wanted[1])
            bays = f" --bays {wanted[2]}" if wanted[2] != 1 else ""
            raise RunError(f"--fmus {shown(str(given))}: {model}.fmu was built for {_structure_text(*have)}, the "
                           f"scenario has {_structure_text(*wanted)}; rebuild them with: railrough build-fmus --out "
                           f"{shown(str(given))} --grid-points {wanted[0]} --wheel-offsets {offsets}{bays} (or leave "
                           "out --fmus: the FMUs of each structure are built once into the cache)")


def _variables(slaves: dict[str, Any]) -> dict[str, dict[str, tuple[str, str]]]:
    return {name: {v.name: (v.causality, v.type) for v in slave.variables.values()
                   if v.causality in ("input", "output")} for name, slave in slaves.items()}


def export_ssp(source: str | Path | None, out: str | Path, work: Path | None = None) -> Path:
    """Write the system of a scenario as an SSP archive with its FMUs and the files it names."""
    given = out
    out = output_folder(Path(out).expanduser().parent, given=given) / Path(out).name
    if out.is_dir():
        raise RunError(f"--out {shown(str(given))}: a folder; give --out the file name of the SSP archive")
    if out.exists() and not is_ssp(out):
        raise RunError(f"--out {shown(str(given))}: a file that is not an SSP archive; it is left as it is: give "
                       "another name, or remove it first")
    work = Path(work).resolve() if work else out.parent / f".{out.stem}_build"
    work.mkdir(parents=True, exist_ok=True)
    try:
        system = load_system(source, work, "fmu")
        slaves = open_slaves(system, "fmu", work)
        try:
            write_system(system, out, _variables(slaves))
        finally:
            for s in slaves.values():
                s.terminate()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out


def _write_json(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str))
    os.replace(tmp, path)


def _settings(master: Master, info: dict[str, Any], status: str) -> dict[str, Any]:
    return {**master.system.settings(), "backend": info["backend"], "notices": master.notices, "status": status,
            "sources": master.recorder.sources, "units": master.recorder.units}


def _save(master: Master, out: Path, info: dict[str, Any], status: str, plots: bool, parameters: bool,
          quiet: bool = True, result: RunResult | None = None) -> str:
    """Write the results of the blocks recorded so far; returns the path of results.nc.  ``result`` gets the
    files written (``files``) and the final state's figures (:func:`~.results.final_figures`)."""
    params = master.parameter_values() if parameters else {}
    recorder = master.recorder
    with phase("writing the results", quiet or recorder.count < 1000):
        files = write_results(out, recorder.log, recorder.constants, params, _settings(master, info, status),
                              plots=plots and master.state.block > 0, last=recorder.pending)
    if result is not None:
        result.files = [str(f) for f in files]
        for key, value in final_figures(recorder.log, recorder.constants, last=recorder.pending).items():
            setattr(result, key, value)
    return str(out / "results.nc")


def _resume_hint(out: Path) -> str:
    return f"continue with: railrough run --resume {shown(str(out))}"


def _execute(master: Master, out: Path, info: dict[str, Any], quiet: bool, max_blocks: int | None,
             plots: bool, setup_s: float, stop) -> RunResult:
    # tqdm, loaded when progress is shown
    from tqdm import tqdm

    def timed_out() -> None:  # in the watchdog's thread: the slaves are stuck, do not call them
        busy = [(name, slave) for name, slave in master.slaves.items() if slave.busy]
        what = busy[0][0] if busy else master.links.current or "a component"
        call = f" ({busy[0][1].busy})" if busy else ""
        said = busy[0][1].pending_messages() if busy else []
        status = (f"stopped: {what}{call} did not finish block {master.state.block + 1} within "
                  f"{master.config.step_timeout_s:g} s (run.step_timeout_s)"
                  + (f"; it logged: {'; '.join(said)}" if said else ""))
        path = _save(master, out, info, status, plots=False, parameters=False)
        print(f"{voice()}: {status}; the {master.state.block} blocks completed are in {path}; "
              f"{_resume_hint(out)}", file=sys.stderr, flush=True)

    watchdog = Watchdog(master.config.step_timeout_s, timed_out)
    master.guard = watchdog.guard
    bar = tqdm(total=master.stop, initial=master.state.time, unit="passage", unit_scale=True,
               disable=quiet, desc=voice(), leave=not quiet)
    start = time.perf_counter()
    blocks_before = master.state.block
    failure = None
    try:
        master.run(progress=bar.update, max_blocks=max_blocks, should_stop=stop)
    except SlaveError as exc:
        failure = exc
    except Exception as exc:  # noqa: BLE001 - a defect anywhere still keeps the completed blocks

        (out / "error.log").write_text(traceback.format_exc())
        failure = RunError(f"{type(exc).__name__}: {exc} (the traceback is in {out / 'error.log'})")
    finally:
        bar.close()
        watchdog.close()
    stepping = time.perf_counter() - start
    steps = max(1, master.state.block - blocks_before)
    interrupted = stop.requested if stop.requested and not master.finished() and failure is None else None
    if interrupted:
        master.checkpoint_if_new()
    result = RunResult(directory=str(out), blocks=master.state.block, passages=master.state.time,
                       setup_time_s=setup_s, stepping_time_s=stepping, wall_time_s=setup_s + stepping,
                       finished=master.finished(), backend=info["backend"], time_per_block_s=stepping / steps,
                       rejected_blocks=master.state.rejected, notices=list(master.notices),
                       interrupted=interrupted)
    _write_json(out / "run.json", {**info, "notices": master.notices, "setup_time_s": setup_s,
                                   "stepping_time_s": stepping, "blocks": master.state.block,
                                   "passages": master.state.time, "finished": master.finished(),
                                   "interrupted": interrupted})
    if master.finished():
        master.checkpoint_if_new()  # the end: a finished run continues from here to a larger total (--passages)
        result.results = _save(master, out, info, "finished", plots, parameters=True, quiet=quiet, result=result)
    elif failure is not None:
        # A failed run keeps the blocks completed before the failure (status attribute).
        result.results = _save(master, out, info, f"failed after block {master.state.block} "
                                  f"({master.state.time:,.0f} passages): {failure}",
                                  plots, parameters=False, result=result)
        failure.partial = result
        raise failure
    elif interrupted:
        result.results = _save(master, out, info, f"interrupted after block {master.state.block} "
                                  f"({interrupted}); {_resume_hint(out)}", plots, parameters=True, result=result)
    return result


def _notice(quiet: bool) -> Callable[[str], None] | None:
    return None if quiet else (lambda message: print(f"{voice()}: {message}", file=sys.stderr))


def run(source: str | Path | None, out: str | Path, backend: str = "fmu", fmu_dir: str | Path | None = None,
        overrides: dict[str, Any] | None = None, quiet: bool = False, max_blocks: int | None = None,
        plots: bool = True, observe: list[str] | None = None) -> RunResult:
    """Run a scenario TOML, an SSP archive or the default; write the results to ``out``.

    ``observe``: ``component.variable`` targets to record instead of the
    system's own (:func:`~.system.observed_roles`).

    SIGINT and SIGTERM stop the run after the current block: a checkpoint and
    the results so far are written, and the result says ``interrupted``.

    Raises
    ------
    RunError
        The output folder cannot be used (a file, not writable, in use by another run).
    """
    t0 = time.perf_counter()
    archive = source is not None and str(source).endswith(".ssp")
    # A scenario is checked (its files too) before the output folder is touched, and both before any FMU is built.
    # FMUs given (--fmus) are checked then too; those of the cache are built when the folder is held.
    system = None if archive else load_system(source, None, backend, fmu_dir, overrides, quiet, fmus=bool(fmu_dir))
    out = output_folder(out)
    with folder_lock(out), stop_signals(_resume_hint(out), lambda: remove_partial(out)) as stop:
        if archive:
            system = load_system(source, out, backend, fmu_dir, overrides, quiet)
        elif not fmu_dir:
            attach_fmus(system, backend, None, quiet)
        if observe:
            system.observe = list(observe)
        for stale in ("checkpoints", "replay", "records.bin", "records.json", "results.nc", "summary.csv",
                      "error.log") + PLOTS:
            target = out / stale
            if target.is_dir():
                shutil.rmtree(target)
            elif target.exists():
                target.unlink()
        slaves = open_slaves(system, backend, out)
        master = None
        try:
            ssp = out / "system.ssp"
            if source is None or Path(source).resolve() != ssp.resolve():
                write_system(system, ssp, _variables(slaves))
            info = {"backend": backend, "source": str(source) if source else None, "system": "system.ssp",
                    "railrough": railrough.__version__}
            _write_json(out / "run.json", info)
            master = master_for(system, slaves, out, notice=_notice(quiet))
            with phase("initialising (parameters, track operators)", quiet):
                master.initialise()
            return _execute(master, out, info, quiet, max_blocks, plots, time.perf_counter() - t0, stop)
        finally:
            (master.terminate() if master else [s.terminate() for s in slaves.values()])


def _run_info(out: Path) -> dict[str, Any]:
    path = out / "run.json"
    lead = f"--resume {shown(str(out))}"
    if not path.is_file():
        raise RunError(f"{lead}: holds no railrough run (no run.json); start one with railrough run --out "
                       f"{shown(str(out))}")
    try:
        info = json.loads(path.read_text())
        if not isinstance(info, dict) or "backend" not in info or "system" not in info:
            raise ValueError("not a run description")
    except (OSError, ValueError) as exc:
        raise RunError(f"{lead}: run.json is not a readable run description ({exc})") from None
    if not (out / info["system"]).is_file():
        raise RunError(f"{lead}: the run's system {info['system']} is missing; start the run again")
    return info


def resume(out: str | Path, quiet: bool = False, max_blocks: int | None = None, plots: bool = True,
           passages: float | None = None) -> RunResult:
    """Continue the run in ``out`` from its latest checkpoint (module notes of the command: ``--resume``).

    ``passages``: a new total, more than the checkpoint's; a finished run (which checkpoints its end)
    continues to it.  Without it a finished run is left as it is: the result says ``nothing_to_resume``.
    A run without a checkpoint starts again from its beginning, and says so.

    Raises
    ------
    RunError
        ``out`` holds no run, or ``passages`` is not more than the passages of the checkpoint.
    """
    t0 = time.perf_counter()
    out = output_folder(out, create=False, option="--resume")
    info = _run_info(out)
    with folder_lock(out), stop_signals(_resume_hint(out), lambda: remove_partial(out)) as stop:
        latest = Checkpointer(out, 0).latest()
        has = latest is not None and latest.exists()
        at = Checkpointer.read(latest)[0] if has else {"time": 0.0, "block": 0}
        if info.get("finished") and passages is None:
            return RunResult(directory=str(out), finished=True, nothing_to_resume=True, blocks=info.get("blocks"),
                             passages=info.get("passages"), results=str(out / "results.nc"))
        if passages is not None and passages <= float(at["time"]):
            raise RunError(f"--passages {passages:g}: not more than the {float(at['time']):g} passages of the run's "
                           f"latest checkpoint (block {at['block']}) in {shown(str(out))}")
        system = read_system(out / info["system"], out / "ssp")
        if passages is not None:
            system.run = run_settings(system.run, {"passages": float(passages)})
        slaves = open_slaves(system, info["backend"], out)
        try:
            if passages is not None:
                write_system(system, out / info["system"], _variables(slaves))
            master = master_for(system, slaves, out, notice=_notice(quiet), fresh=not has)
        except Exception:
            for s in slaves.values():
                s.terminate()
            raise
        try:
            if not has:
                master.say("no checkpoint in the run's folder: the run starts again from its beginning")
            elif passages is not None:
                master.say(f"continuing from block {at['block']} ({float(at['time']):g} passages) to "
                           f"{float(passages):g} passages")
            with phase("initialising (parameters, track operators)", quiet):
                master.initialise()
            if has:
                with phase(f"restoring the checkpoint of block {int(latest.name)}"
                           + (" and replaying " + ", ".join(master.replay) if master.replay else ""), quiet):
                    master.restore(latest)
            return _execute(master, out, info, quiet, max_blocks, plots, time.perf_counter() - t0, stop)
        finally:
            master.terminate()
