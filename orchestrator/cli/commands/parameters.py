"""``railrough parameters``: every scenario key with its unit, default, allowed range and source."""

from __future__ import annotations

import argparse

from ...app.scenarios import reference


def register(sub) -> None:
    p = sub.add_parser(
        "parameters",
        help="list every scenario key: unit, default, allowed range, source (Markdown or TOML)",
        description="Print the parameter table: every key of a scenario's physics sections and of [run], "
        "with unit, default, allowed range, source and meaning.",
        epilog="examples:\n  railrough parameters                      the reference (docs/parameters.md)\n"
               "  railrough parameters --toml > mine.toml   the default scenario, to edit",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--toml", action="store_true", help="the default scenario as TOML instead")
    p.set_defaults(func=run)


def run(args) -> int:
    print(reference(toml=args.toml), end="")
    return 0
