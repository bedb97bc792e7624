"""``railrough build-fmus --out DIR [SCENARIO.toml]``: build the five FMUs into DIR/<Name>.fmu."""

from __future__ import annotations

import argparse
import subprocess

from ...app.guards import RunError, output_folder
from ...app.scenarios import MAX_WHEELS, load_scenario, structure_problems
from ..main import say

EPILOG = """examples:
  railrough build-fmus --out fmus/
  railrough build-fmus --out fmus4/ --wheels 4     Class 87 offsets 0, 3.3, 10, 13.3 m
  railrough build-fmus --out f/ --grid-points 300 --wheel-offsets 0,2.5
  railrough build-fmus examples/class87_four_wheels.toml --out f87/    the structure of a scenario
  railrough build-fmus --out f10/ --bays 10        a period of 10 sleeper bays (cell.bays)

The grid size, the bays of the period and the wheels are structural: the FMUs' variables depend on them.
"""


def register(sub) -> None:
    p = sub.add_parser("build-fmus", help="build the RoughnessStore, TrackDynamics, ContactWear, "
                       "VehicleCreepage and WheelsetDynamics FMUs",
                       description="Build the FMUs (pythonfmu) with a fixed grid size, number of wheels and bays "
                       "(structural) and complete their model descriptions (units, initial unknowns, the "
                       "railrough version).",
                       epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", nargs="?", help="scenario TOML whose grid and wheels to build for (checked)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--grid-points", type=int, help="points per sleeper bay (default: the parameter set's)")
    p.add_argument("--wheels", type=int, help="number of wheels (default 1; 4: the Class 87 offsets)")
    p.add_argument("--wheel-offsets", help="comma-separated wheel offsets in m, first 0")
    p.add_argument("--bays", type=int, help="sleeper bays in the period (cell.bays; default 1)")
    p.set_defaults(func=run)


def _offsets(text: str | None) -> tuple[list[float] | None, list[str]]:
    if text is None:
        return None, []
    try:
        return [float(v) for v in text.split(",")], []
    except ValueError:
        return None, [f"--wheel-offsets = {text!r}: expected comma-separated numbers in m"]


def run(args) -> int:
    offsets, problems = _offsets(args.wheel_offsets)
    grid, wheels, bays = args.grid_points, args.wheels, args.bays
    if args.scenario is not None:
        overrides = {"numerics.grid_points": grid, "operation.wheel_offsets_m": offsets, "cell.bays": bays}
        sc = load_scenario(args.scenario, {k: v for k, v in overrides.items() if v is not None})  # said by cli.main
        grid, offsets = sc.physics["numerics"]["grid_points"], sc.physics["operation"]["wheel_offsets_m"]
        bays = sc.physics["cell"]["bays"]
    problems += structure_problems(grid, offsets, bays)
    if wheels is not None and not 1 <= wheels <= MAX_WHEELS:
        problems.append(f"--wheels = {wheels}: outside the allowed range [1, {MAX_WHEELS}]")
    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.fmu_build import build_command

    try:
        output_folder(args.out)
    except RunError as exc:
        problems.append(str(exc))
    if problems:
        for problem in problems:
            say(problem)
        return 1
    return subprocess.run(build_command(args.out, grid, wheels, offsets, bays)).returncode
