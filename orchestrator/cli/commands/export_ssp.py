"""``railrough export-ssp SCENARIO.toml --out system.ssp``: the system as an SSP archive."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("export-ssp", help="write a scenario's system (FMUs, connections, parameters) as SSP",
                       description="Build the FMUs for a scenario and write system.ssp: SystemStructure.ssd "
                       "with the components and connections, the FMUs, and one .ssv parameter set per "
                       "component.",
                       epilog="examples:\n  railrough export-ssp scenario.toml --out system.ssp\n"
                              "  railrough export-ssp --out default.ssp      the embedded default",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", nargs="?", help="scenario TOML (default: the embedded default)")
    p.add_argument("--out", default="system.ssp", help="SSP file to write (default system.ssp)")
    p.set_defaults(func=run)


def run(args) -> int:
    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.runner import export_ssp

    print(export_ssp(args.scenario, args.out))  # a ScenarioError, RunError or ArchiveRefused: said by cli.main
    return 0
