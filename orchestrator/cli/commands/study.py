"""``railrough study NAME --out DIR``: a study beyond the paper (CSV + PNG).

Each module ``orchestrator/app/studies/NAME.py`` (``speed-spread`` is
``speed_spread.py``) defines ``DESCRIPTION`` and ``make(out_dir, params,
settings)``.
"""

from __future__ import annotations

import argparse
import ast
import importlib
from importlib import resources

from ...app import studies


def _studies() -> dict[str, str]:
    """Study name -> its ``DESCRIPTION``, read from the module source (nothing imported)."""
    out = {}
    for entry in resources.files(studies).iterdir():
        if entry.name.endswith(".py") and not entry.name.startswith("_"):
            tree = ast.parse(entry.read_text())
            out[entry.name.removesuffix(".py").replace("_", "-")] = next(
                ast.literal_eval(node.value) for node in tree.body if isinstance(node, ast.Assign)
                and any(getattr(t, "id", None) == "DESCRIPTION" for t in node.targets))
    return dict(sorted(out.items()))


def register(sub) -> None:
    found = _studies()
    listing = "\n".join(f"  {name}: {text}" for name, text in found.items())
    p = sub.add_parser("study", help="run a study beyond the paper (co-simulation runs side by side; CSV + PNG)",
                       description="Run a study with the embedded Table 1 parameters (or a scenario's).\n\n"
                                   "studies:\n" + listing,
                       epilog="example:\n  railrough study speed-spread --out out/spread",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", choices=list(found), help="which study")
    p.add_argument("--out", default=".", help="output directory (created if missing)")
    p.add_argument("--scenario", default=None, help="scenario TOML overriding Table 1 (its [run] too)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ...app.guards import output_folder
    from ...app.scenarios import dotted_keys, load_scenario

    sc = load_scenario(args.scenario)  # a ScenarioError or RunError: one line (cli.main)
    out = output_folder(args.out)
    module = importlib.import_module(f"{studies.__name__}.{args.study.replace('-', '_')}")
    for path in module.make(out, sc.parameters(), dotted_keys(sc.given)):
        print(path)
    return 0
