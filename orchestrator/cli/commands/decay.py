"""``railrough decay [SCENARIO.toml] --out DIR``: the vertical track decay rate of the modelled track.

The figures per band (:mod:`railrough.orchestrator.app.decay`): writes
``decay.csv`` and ``decay.png`` and prints the table.
"""

from __future__ import annotations

import argparse

from ...app.guards import output_folder
from ...app.scenarios import load_scenario

EPILOG = """examples:
  railrough decay                                   the embedded default (the paper's Table 1)
  railrough decay examples/soft_pad.toml --out out/soft
  railrough decay scenario.toml --out out/decay --points-per-band 96

output: DIR/decay.csv (one row per band) and DIR/decay.png.
exit status: 0 success, 1 an invalid scenario or an output directory that cannot be written, 2 usage error.
"""



def _points(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: not an integer") from None
    if not 2 <= value <= 2000:
        raise argparse.ArgumentTypeError(f"{value}: outside the allowed range [2, 2000]")
    return value


def register(sub) -> None:
    p = sub.add_parser(
        "decay",
        help="vertical track decay rate per band: Bloch waves and EN 15461, against ISO 3095",
        description="The vertical track decay rate of the scenario's track (default: the paper's "
        "Table 1) in one-third-octave bands from 100 Hz to 5 kHz, from the rail's least attenuated "
        "Bloch wave and by EN 15461 (Formula 1 on its 29 positions, reference at mid-span and above "
        "a sleeper), against the ISO 3095:2013 vertical lower limit.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", nargs="?", default=None, metavar="SCENARIO.toml",
                   help="scenario TOML (default: the embedded Table 1)")
    p.add_argument("--out", default="out/decay", help="output directory, created if missing (default out/decay)")
    p.add_argument("--points-per-band", type=_points, default=48, metavar="N",
                   help="frequencies per band for the band averages, 2..2000 (default 48)")
    p.set_defaults(func=run)


def run(args) -> int:
    params = load_scenario(args.scenario).parameters()  # a ScenarioError or RunError: one line (cli.main)
    out = output_folder(args.out)

    # the command's work, loaded when it runs: --help and the light commands load no numpy
    from ...app.decay import decay_rates, plot, table, write_csv

    rates = decay_rates(params, args.points_per_band)
    paths = [write_csv(out / "decay.csv", rates), plot(out / "decay.png", rates)]  # an OSError: one line
    print(table(rates))
    for path in paths:
        print(path)
    return 0
