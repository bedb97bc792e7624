"""``railrough contact-filter``: the contact filter of one contact per wavelength band, by every method."""

from __future__ import annotations

import argparse
import sys

from ...app.guards import output_folder
from ..main import say
from .contact import parameters_with

EPILOG = """examples:
  railrough contact-filter --normal-force 1e5 --wheel-radius 0.575
  railrough contact-filter --normal-force 5e4 --wheel-radius 0.46 --out out/filter --cnossos
  railrough contact-filter --normal-force 8e4 --set contact.transverse_radius_m=0.3 --strips 4

output (with --out): DIR/contact_filter.csv and DIR/contact_filter.png; with --cnossos also
DIR/cnossos_contact_filter.csv (the CNOSSOS-EU table, the DPRS for each of its pairs).
exit status: 0 success, 1 an invalid option value or an output directory that cannot be written, 2 usage error.
"""


def register(sub) -> None:
    p = sub.add_parser(
        "contact-filter",
        help="the contact filter per wavelength band: DPRS, railrough's 2D non-Hertzian contact, CNOSSOS-EU",
        description="The contact filter of a wheel/rail contact (the patch averages roughness of wavelengths near "
        "and below its length) per one-third-octave wavelength band, 200 cm to 0.08 cm: the distributed "
        "point-reacting spring model (Remington and Webb 1996; Ford and Thompson 2006) with the roughness "
        "correlated across the width or in uncorrelated strips, railrough's 2D non-Hertzian normal contact on a "
        "sinusoid of each wavelength, and the linearised elastic half-space; optionally against the CNOSSOS-EU "
        "table.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--normal-force", type=float, required=True, metavar="N", help="wheel load [N], (0, 500000]")
    p.add_argument("--wheel-radius", type=float, default=None, metavar="M",
                   help="rolling radius [m] (default wheel.radius_m of the parameter set)")
    p.add_argument("--strips", type=int, default=8, metavar="N",
                   help="strips across the width for the uncorrelated DPRS, 2..64 (default 8)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter, e.g. contact.transverse_radius_m=0.3 (VALUE parsed as TOML)")
    p.add_argument("--out", default=None, metavar="DIR", help="write contact_filter.csv and .png into DIR")
    p.add_argument("--cnossos", action="store_true",
                   help="also compare the DPRS with the CNOSSOS-EU table for its five load and diameter pairs")
    p.set_defaults(func=run)


def _fail(problems: list[str]) -> int:
    for problem in problems:
        say(problem, sys.stderr)
    return 1


def run(args) -> int:
    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.contact_filter import option_problems

    params, problems = parameters_with(args.set)
    problems += option_problems(args.normal_force, args.wheel_radius, args.strips)
    if problems:
        return _fail(problems)

    out = output_folder(args.out) if args.out else None  # a RunError: one line (cli.main)

    from ...app import contact_filter as cf

    radius = args.wheel_radius if args.wheel_radius is not None else params.wheel.radius_m
    result = cf.filters(params, args.normal_force, radius, args.strips)
    print(cf.table(result))
    comparison = None
    if args.cnossos:
        comparison = cf.cnossos_comparison(params, args.strips)
        print()
        print(cf.cnossos_table(comparison))
    if out is not None:
        try:
            paths = [cf.write_csv(out / "contact_filter.csv", result)]
            if comparison is not None:
                paths.append(cf.write_cnossos_csv(out / "cnossos_contact_filter.csv", comparison))
            paths.append(cf.plot(out / "contact_filter.png", result, comparison and cf.nearest(comparison, result)))
        except OSError as exc:
            return _fail([f"{getattr(exc, 'filename', None) or out}: cannot be written: {exc.strerror or exc}"])
        for path in paths:
            print(path)
    return 0
