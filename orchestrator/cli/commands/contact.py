"""``railrough contact``: evaluate one steady wheel/rail contact and print JSON."""

from __future__ import annotations

import argparse
import json
import sys
import tomllib

from ...app.contact import MODELS, option_problems
from ...app.scenarios import ScenarioError, default, load_scenario, saturation_warning
from ..main import say

EXAMPLES = """examples:
  railrough contact --model carter --normal-force 1e5
  railrough contact --model fastsim --normal-force 8e4 --creepage-lat 5e-4 --spin 0.1
  railrough contact --model transient2d --normal-force 1e5 --set contact.friction_coefficient=0.25
"""


def register(sub) -> None:
    p = sub.add_parser(
        "contact",
        help="evaluate one steady contact (patch, forces, adhesion, wear) as JSON",
        description="Solve one steady rolling contact on the smooth rail with the default "
        "parameter set (Table 1) and print a_m, b_m, p0_Pa, Fx_N, Fy_N (on the wheel), "
        "adhesion_fraction and wear_per_passage_m (centre line, one passage) as JSON.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--model", choices=MODELS, default=None,
                   help="tangential contact model (default: contact.model of the parameter set)")
    p.add_argument("--normal-force", type=float, required=True, metavar="N",
                   help="normal force [N], > 0")
    p.add_argument("--creepage-long", type=float, default=None, metavar="XI",
                   help="longitudinal creepage (default contact.creepage_long)")
    p.add_argument("--creepage-lat", type=float, default=None, metavar="ETA",
                   help="lateral creepage (default contact.creepage_lat; FASTSIM only)")
    p.add_argument("--spin", type=float, default=None, metavar="PHI",
                   help="spin creepage [1/m] (default contact.spin_1_m; FASTSIM only)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter, e.g. contact.width_m=0.02 (VALUE parsed as TOML)")
    p.set_defaults(func=run)


def _parse_overrides(items: list[str]) -> tuple[dict, list[str]]:
    out, problems = {}, []
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or "." not in key:
            problems.append(f"--set {item!r}: expected SECTION.KEY=VALUE")
            continue
        try:
            value = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        out[key] = value
    return out, problems


def scenario_with(items: list[str]):
    """The default scenario with the ``--set`` overrides ``items``, its parameter set, and every problem (the
    scenario and the parameters None if invalid)."""
    overrides, problems = _parse_overrides(items)
    sc = params = None
    try:
        sc = load_scenario(None, overrides)
        params = sc.parameters()
    except ScenarioError as exc:
        problems += exc.problems
    return sc, params, problems


def parameters_with(items: list[str]):
    """The default parameter set with the ``--set`` overrides ``items``, and every problem (None if invalid)."""
    _, params, problems = scenario_with(items)
    return params, problems


def run(args) -> int:
    sc, params, problems = scenario_with(args.set)
    model = args.model or (params.contact.model if params else default("contact.model"))
    problems += option_problems(args.normal_force, model, {"creepage_long": args.creepage_long,
                                                           "creepage_lat": args.creepage_lat, "spin": args.spin})
    if problems:
        for problem in problems:
            say(problem)
        return 2
    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.contact import steady_contact

    if args.creepage_long is not None:
        warning = saturation_warning(sc.physics, args.creepage_long, args.normal_force, "--creepage-long")
    else:
        warning = saturation_warning(sc.physics, sc.physics["contact"]["creepage_long"], args.normal_force)
    if warning:
        say(f"warning: {warning}", sys.stderr)
    try:
        result = steady_contact(params, args.normal_force, args.creepage_long, args.creepage_lat,
                                args.spin, model=model)
    except ValueError as exc:
        say(str(exc))
        return 2
    print(json.dumps({"model": model, **result}, indent=2))
    return 0
