"""``railrough run [SCENARIO.toml|system.ssp]``: co-simulate roughness growth."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ...app.scenarios import check, read_scenario, shown
from ...cosim.guards import INTERRUPTED
from ..main import say

EPILOG = """examples:
  railrough run                                 the default: Table 1, one wheel at 40 m/s, smooth
                                                rail, 100,000 passages in blocks of 10,000
  railrough run scenario.toml --out out/soft    a scenario (parameter sections + [run])
  railrough run system.ssp --backend local      an exported system, slaves in-process
  railrough run --algorithm jacobi --adaptive --max-change 5e-8
  railrough run --resume out/run                continue an interrupted run
  railrough run --resume out/run --passages 2e5 continue a finished run to 200,000 passages
  railrough run other.ssp --observe train.speed_m_s --observe rail.roughness
                                                record these variables only
"""


#: What ``--resume`` takes besides the folder; every other option is the run's own, set when it started.
RESUME_TAKES = ("passages", "quiet", "no_plots", "stop_after", "json")
#: The options of a new run, by destination (each refused with --resume, by name).
OPTIONS = {"source": "a scenario or system file", "out": "--out", "backend": "--backend", "fmus": "--fmus",
           "block": "--block", "algorithm": "--algorithm", "adaptive": "--adaptive", "max_change_m": "--max-change",
           "max_relative_change": "--max-relative-change", "checkpoint_every": "--checkpoint-every",
           "observe": "--observe"}


def register(sub) -> None:
    p = sub.add_parser("run", help="co-simulate roughness growth (FMUs through fmpy, or in-process)",
                       description="Run the roughness-growth co-simulation of a scenario TOML file, an "
                       "exported SSP system, or the embedded default, and write results.nc, "
                       "summary.csv and plots to the output directory.",
                       epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("source", nargs="?", help="scenario TOML or system.ssp (default: the embedded default)")
    p.add_argument("--out", help="output directory (default out/run)")
    p.add_argument("--backend", choices=("fmu", "local"),
                   help="fmu: built FMUs through fmpy (default); local: the same slave classes in-process")
    p.add_argument("--fmus", help="directory of prebuilt FMUs (default: built once into the cache)")
    p.add_argument("--passages", type=float, help="total passages (with --resume: continue the run to this total)")
    p.add_argument("--block", type=float, help="passages per block (initial size if adaptive)")
    p.add_argument("--algorithm", choices=("gauss-seidel", "jacobi"))
    p.add_argument("--adaptive", action="store_true", default=None, help="adapt the block size")
    p.add_argument("--max-change", type=float, dest="max_change_m", help="adaptive: profile change per block [m]")
    p.add_argument("--max-relative-change", type=float, dest="max_relative_change",
                   help="adaptive: also take a block whose profile change is at most this fraction of the profile")
    p.add_argument("--checkpoint-every", type=int, help="blocks between checkpoints")
    p.add_argument("--observe", action="append", metavar="COMPONENT.VARIABLE",
                   help="record this variable (an array by its name) instead of the system's own; repeatable")
    p.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its latest checkpoint "
                   "(a finished one with --passages, to a larger total); takes --passages, --quiet, --no-plots, "
                   "--json only")
    p.add_argument("--stop-after", type=int, metavar="BLOCKS", help=argparse.SUPPRESS)
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no notices, no summary")
    p.add_argument("--json", action="store_true", help="print the run's figures as JSON instead of the summary")
    p.set_defaults(func=run)


#: The options that set a run setting: destination -> (option, key of the parameter table).
SETTINGS = {"passages": ("--passages", "run.passages"), "block": ("--block", "run.block"),
            "algorithm": ("--algorithm", "run.algorithm"), "adaptive": ("--adaptive", "run.adaptive"),
            "max_change_m": ("--max-change", "run.max_change_m"),
            "max_relative_change": ("--max-relative-change", "run.max_relative_change"),
            "checkpoint_every": ("--checkpoint-every", "run.checkpoint_every")}


def _refused_with_resume(args) -> list[str]:
    return [shown(args.source) if dest == "source" else name for dest, name in OPTIONS.items()
            if getattr(args, dest, None) not in (None, False)]


def _option_problems(args) -> list[str]:
    """The run settings given as options, each against its key's range, named by its option."""
    return [p for dest, (option, key) in SETTINGS.items() if getattr(args, dest, None) is not None
            for p in check(key, getattr(args, dest), option)]


def summary(result) -> list[str]:
    """The lines that close a run (a :class:`~railrough.orchestrator.app.runner.RunResult`): what it did, its
    final state in rounded figures, the files it wrote."""
    done = "finished" if result.finished else "stopped"
    lines = [f"{done}: {result.passages:,.0f} passages in {result.blocks} blocks, "
             f"{result.wall_time_s:.1f} s ({result.setup_time_s:.1f} s set-up)"]
    state = []
    if math.isfinite(result.rms_m):
        state.append(f"rms roughness {result.rms_m * 1e6:.3g} µm")
    worst = result.max_exceedance_dB
    if math.isfinite(worst):
        side = "above" if worst > 0 else "under"
        state.append(f"worst band {result.max_exceedance_band_cm:g} cm, {abs(worst):.1f} dB {side} the "
                     "ISO 3095 limit")
    if state:
        lines.append("final state: " + "; ".join(state))
    if result.files:
        folder = Path(result.files[0]).parent
        lines.append(f"wrote in {folder}: " + ", ".join(Path(f).name for f in result.files))
    return lines


def run(args) -> int:
    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.runner import resume
    from ...app.runner import run as run_system

    if args.source and args.source.endswith(".toml") and not args.resume:
        try:
            is_sweep = "sweep" in read_scenario(args.source)
        except Exception:  # noqa: BLE001 - the run's own check says what is wrong with the file
            is_sweep = False
        if is_sweep:
            say(f"{shown(args.source)}: a sweep file; run it with: railrough sweep {shown(args.source)}")
            return 1
    problems = _option_problems(args)
    if problems:
        for problem in problems:
            say(problem)
        return 1
    if args.resume:
        refused = _refused_with_resume(args)
        if refused:
            say(f"--resume continues the run in {shown(args.resume)} as it was set up; it takes none of "
                f"{', '.join(refused)} (start a new run with them; --passages continues a finished run)")
            return 2
        result = resume(args.resume, quiet=args.quiet, max_blocks=args.stop_after, plots=not args.no_plots,
                        passages=args.passages)
        if result.nothing_to_resume:
            say(f"--resume {shown(args.resume)}: the run finished at {result.passages:,.0f} passages; "
                "nothing to resume (give --passages with a larger total to continue it)")
            return 0
    else:
        overrides = {k: getattr(args, k) for k in SETTINGS if getattr(args, k, None) is not None}
        result = run_system(args.source, args.out or "out/run", backend=args.backend or "fmu", fmu_dir=args.fmus,
                            overrides=overrides, quiet=args.quiet, max_blocks=args.stop_after,
                            plots=not args.no_plots, observe=args.observe)
    if result.interrupted:
        say(f"interrupted ({result.interrupted}) after block {result.blocks} "
            f"({result.passages:,.0f} passages): the results so far are in {result.results}; "
            f"continue with: railrough run --resume {shown(result.directory)}")
        return INTERRUPTED
    if args.json:
        print(json.dumps(result.as_dict(), indent=2))
    elif not args.quiet:
        for line in summary(result):
            say(line)
    return 0 if result.finished or args.stop_after else 1
