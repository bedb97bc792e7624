"""``railrough validate SCENARIO.toml``: every problem of a scenario, physics and ``[run]`` alike."""

from __future__ import annotations

import argparse
import tempfile

from ...app.scenarios import ScenarioError, load_scenario, read_scenario, shown
from ..main import say

EPILOG = """examples:
  railrough validate examples/soft_pad.toml
  railrough validate a.toml b.toml          several files, each checked
  railrough validate examples/pad_speed_sweep.toml
                                            a sweep file: its base and every case

exit status:
  0  every scenario (or sweep) is valid (warnings, if any, say where it nears a limit of the model)
  1  a scenario or sweep is invalid or cannot be read (each problem is printed: key, value, allowed range)
  2  usage error (wrong options)

The keys, their units and allowed ranges: docs/parameters.md (railrough parameters).
"""


def register(sub) -> None:
    p = sub.add_parser(
        "validate",
        help="check scenario files: every section, every value, every problem at once",
        description="Check scenario TOML files (merged over the embedded defaults, the paper's Table 1): "
        "the physics sections and the [run] settings, file paths included. Prints every problem with the "
        "key, the value and the allowed range; nothing is computed. A sweep file (with a [sweep] table, "
        "see railrough sweep) is checked as its base and every one of its cases.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("files", nargs="+", metavar="SCENARIO.toml", help="scenario TOML file(s)")
    p.set_defaults(func=run)


def run(args) -> int:
    status = 0
    for name in args.files:
        try:
            if "sweep" in read_scenario(name):
                say(f"{shown(name)}: {_check_sweep(name)}")
                continue
            sc = load_scenario(name)
        except ScenarioError as exc:  # a sweep's problems too
            for problem in exc.problems:
                say(f"{shown(name)}: {problem}")
            status = 1
        else:
            for warning in sc.warnings:
                say(f"{shown(name)}: warning: {warning}")
            say(f"{shown(name)}: valid")
    return status


def _check_sweep(name: str) -> str:
    """The sweep file's base and every case through the scenario check (nothing written or run)."""
    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.sweep import SweepError, plan, read_sweep

    try:
        sweep = read_sweep(name)
        with tempfile.TemporaryDirectory() as out:
            cases = len(plan(sweep, out))
    except SweepError as exc:
        raise ScenarioError(exc.problems, exc.source) from None
    return f"valid sweep, {cases} cases ({sweep.mode}; `railrough sweep {name} --dry-run` lists them)"
