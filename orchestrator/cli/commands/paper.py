"""``railrough paper FIG --out DIR``: reproduce a figure of the paper.

Each module ``orchestrator/app/paper/figN.py`` defines ``DESCRIPTION`` and
``make(out_dir: Path, params) -> list[Path]`` (CSV files and a PNG).
"""

from __future__ import annotations

import argparse
import ast
import importlib
from importlib import resources

from ...app import paper
from ...app.guards import output_folder
from ...app.scenarios import load_scenario


def _figures() -> dict[str, str]:
    """Figure name -> its ``DESCRIPTION``, read from the module source (nothing imported)."""
    out = {}
    for entry in resources.files(paper).iterdir():
        name = entry.name.removesuffix(".py")
        if entry.name.endswith(".py") and name.startswith("fig") and name[3:].isdigit():
            tree = ast.parse(entry.read_text())
            out[name] = next(ast.literal_eval(node.value) for node in tree.body
                             if isinstance(node, ast.Assign) and
                             any(getattr(t, "id", None) == "DESCRIPTION" for t in node.targets))
    return dict(sorted(out.items(), key=lambda kv: int(kv[0][3:])))


def register(sub) -> None:
    figs = _figures()
    listing = "\n".join(f"  {name}: {text}" for name, text in figs.items())
    p = sub.add_parser(
        "paper",
        help="reproduce a figure of Sheng et al. (2006) as CSV + PNG",
        description="Reproduce a figure of the paper with the embedded Table 1 "
        "parameters (or a scenario's).\n\nfigures:\n" + listing,
        epilog="example:\n  railrough paper fig2 --out out/",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("figure", choices=list(figs), help="which figure")
    p.add_argument("--out", default=".", help="output directory (created if missing)")
    p.add_argument("--scenario", default=None, help="scenario TOML overriding Table 1")
    p.set_defaults(func=run)


def run(args) -> int:
    params = load_scenario(args.scenario).parameters()  # a ScenarioError or RunError: one line (cli.main)
    out = output_folder(args.out)
    module = importlib.import_module(f"{paper.__name__}.{args.figure}")
    for path in module.make(out, params):
        print(path)
    return 0
