"""``railrough study NAME --out DIR``: a study beyond the paper (CSV + PNG).

Each module ``orchestrator/app/studies/NAME.py`` (``speed-spread`` is
``speed_spread.py``) defines ``DESCRIPTION`` and ``make(out_dir, params,
settings, **options)``, and may define ``OPTIONS``: ``(flag, type, help)``
triples of its own command-line options (type ``int``, ``float``, ``str``,
or ``floats`` / ``strs`` for comma-separated lists), passed to ``make`` by
name (``--limits`` as ``limits``) when given.
"""

from __future__ import annotations

import argparse
import ast
import importlib
from importlib import resources

from ...app import studies
from ...app.guards import output_folder
from ...app.scenarios import dotted_keys, load_scenario
from ...cosim.guards import RunError


def _literal(tree, name: str, default=None):
    return next((ast.literal_eval(node.value) for node in tree.body if isinstance(node, ast.Assign)
                 and any(getattr(t, "id", None) == name for t in node.targets)), default)


def _studies() -> dict[str, tuple[str, tuple]]:
    """Study name -> its ``DESCRIPTION`` and ``OPTIONS``, read from the module source (nothing imported)."""
    out = {}
    for entry in resources.files(studies).iterdir():
        if entry.name.endswith(".py") and not entry.name.startswith("_"):
            tree = ast.parse(entry.read_text())
            out[entry.name.removesuffix(".py").replace("_", "-")] = (_literal(tree, "DESCRIPTION"),
                                                                     tuple(_literal(tree, "OPTIONS", ())))
    return dict(sorted(out.items()))


def _list_of(kind):
    def parse(text: str):
        try:
            return [kind(v) for v in text.split(",") if v.strip()]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated {kind.__name__} values") from None
    return parse


_TYPES = {"int": int, "float": float, "str": str, "floats": _list_of(float), "strs": _list_of(str)}


def register(sub) -> None:
    found = _studies()
    listing = "\n".join(f"  {name}: {text}" for name, (text, _) in found.items())
    p = sub.add_parser("study", help="run a study beyond the paper (co-simulation runs side by side; CSV + PNG)",
                       description="Run a study with the embedded Table 1 parameters (or a scenario's).\n\n"
                                   "studies:\n" + listing,
                       epilog="example:\n  railrough study speed-spread --out out/spread",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", choices=list(found), help="which study")
    p.add_argument("--out", default=".", help="output directory (created if missing)")
    p.add_argument("--scenario", default=None, help="scenario TOML overriding Table 1 (its [run] too)")
    owners: dict[str, list[str]] = {}
    declared: dict[str, tuple[str, str]] = {}  # flag -> (type, help) of the first study that declares it
    for name, (_, options) in found.items():
        for flag, kind, text in options:
            owners.setdefault(flag, []).append(name)
            declared.setdefault(flag, (kind, text))
    for flag, (kind, text) in declared.items():
        p.add_argument(flag, type=_TYPES[kind], default=None, help=f"{', '.join(owners[flag])}: {text}")
    p.set_defaults(func=run, study_options={name: [f for f, _, _ in options] for name, (_, options) in found.items()})


def run(args) -> int:
    sc = load_scenario(args.scenario)  # a ScenarioError or RunError: one line (cli.main)
    out = output_folder(args.out)
    module = importlib.import_module(f"{studies.__name__}.{args.study.replace('-', '_')}")
    given = {flag: getattr(args, flag.lstrip("-").replace("-", "_")) for flag in
             {f for fs in args.study_options.values() for f in fs}}
    own = set(args.study_options[args.study])
    foreign = sorted(f for f, v in given.items() if v is not None and f not in own)
    if foreign:
        raise RunError(f"{', '.join(foreign)} belongs to another study ({args.study}'s options: "
                       f"{', '.join(sorted(own)) or 'none'})")
    options = {f.lstrip("-").replace("-", "_"): v for f, v in given.items() if v is not None}
    for path in module.make(out, sc.parameters(), dotted_keys(sc.given), **options):
        print(path)
    return 0
