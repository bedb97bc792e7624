"""``railrough sweep SWEEP.toml``: one co-simulation run per case of a parameter sweep, on dask.distributed."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from ...app.guards import output_folder
from ...app.progress import voice
from ...app.scenarios import shown
from ..main import say

EPILOG = """sweep file (TOML; the format: railrough.orchestrator.app.sweep, README "Parameter sweeps"):
  base = "scenario.toml"                   a scenario file, or inline [base.pad] ... tables; none: Table 1
  [sweep]
  mode = "grid"                            grid (every combination) or zip (the i-th values together)
  backend = "local"                        local (default) or fmu
  [sweep.keys]
  "pad.stiffness_N_m" = [1.0e8, 3.5e8]     any scenario key, [run] included
  "operation.speed_m_s" = [20.0, 40.0]
  [sweep.plot]
  quantity = "band_level@31.5cm"           rms, max_exceedance, band_level@<cm>cm, band_exceedance@<cm>cm
  or [[case]] tables, each setting any keys, instead of [sweep.keys]

examples:
  railrough sweep examples/pad_speed_sweep.toml --out out/pad_speed
  railrough sweep sweep.toml --workers 8                  8 process workers on this machine
  railrough sweep sweep.toml --scheduler tcp://host:8786  an existing dask cluster (shared file system)
  railrough sweep sweep.toml --out out/s --resume         skip finished cases, continue interrupted ones
  railrough sweep sweep.toml --dry-run                    check every case and list them, run nothing

writes OUT/sweep.nc, sweep.csv, sweep.png and a run folder per case (case_000, ...).
exit status: 0 every case finished, 1 a bad sweep file, a bad case or a failed case, 2 usage error.
"""


def _workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{n}: at least 1")
    return n


def register(sub) -> None:
    p = sub.add_parser("sweep", help="a parameter sweep: one co-simulation per case on dask.distributed",
                       description="Run every case of a sweep file (a base scenario and swept keys: a grid, "
                       "zipped lists or a list of cases) as an independent co-simulation on dask.distributed "
                       "(a local cluster of process workers, or an existing cluster), and combine the cases' "
                       "final states into sweep.nc, sweep.csv and sweep.png.",
                       epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep", help="sweep file (TOML)")
    p.add_argument("--out", help="output directory (default out/<name of the sweep file>)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_workers, metavar="N",
                       help="process workers of the local cluster (default: the CPUs, at most one per case)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="address of an existing dask scheduler")
    p.add_argument("--resume", action="store_true", help="skip finished cases, continue interrupted ones")
    p.add_argument("--dry-run", action="store_true", help="check the sweep and every case, list them, run nothing")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary (failed cases still listed)")
    p.set_defaults(func=run)


def run(args) -> int:
    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.sweep import plan, read_sweep, run_sweep

    out = Path(args.out) if args.out else Path("out") / Path(args.sweep).stem
    sweep = read_sweep(args.sweep)  # a SweepError or ScenarioError: every problem, said by cli.main
    if args.dry_run:
        plans = plan(sweep, out)
        for p in plans:
            print(f"{p.name}  " + ", ".join(f"{k} = {v!r}" for k, v in p.coords.items()))
        print(f"{len(plans)} cases ({sweep.mode}), every one valid")
        return 0
    plan(sweep, out)  # every case checked before the folder is touched
    out = output_folder(out)
    from tqdm import tqdm

    hint = f"continue with: railrough sweep {shown(args.sweep)} --out {shown(str(out))} --resume"
    # SIGINT stops the sweep even where the process began with it ignored (a job started in the background
    # of a shell, or by a parent that ignores it): Python then installs no handler of its own
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        result = run_sweep(sweep, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                           quiet=args.quiet,
                           report=None if args.quiet else (lambda line: tqdm.write(f"{voice()}: {line}",
                                                                                   file=sys.stdout)))
    except KeyboardInterrupt:
        say(f"interrupted: the finished cases and the checkpoints of the others are in {shown(str(out))}; {hint}",
            sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGINT, previous)
    if result["plot_error"]:
        say(f"{shown(args.sweep)}: {result['plot_error']}")
    if args.quiet:
        for name, error in result["failed"].items():
            say(f"{name} failed: {error}")
    else:
        where = f"the scheduler at {args.scheduler}" if args.scheduler else f"{result['workers']} worker(s)"
        say(f"{result['cases']} cases, {result['finished']} finished, {len(result['failed'])} failed "
            f"({len(result['skipped'])} finished before, {len(result['resumed'])} resumed; {where}, "
            f"{result['wall_time_s']:.1f} s)")
        written = [result[key] for key in ("netcdf", "csv", "plot") if result[key]]
        if written:
            say(f"wrote in {shown(str(out))}: " + ", ".join(Path(f).name for f in written))
    return 0 if not result["failed"] and not result["plot_error"] else 1
