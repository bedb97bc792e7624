"""The linear growth of a scenario's profile on several grids: does the grid set the growth rate?

For each grid of ``--points``: the eigenvalues of the Jacobian of a passage's wear (through the track's force
and the contact) over the bay's harmonics ``--harmonics FIRST LAST`` (``tests/reference/linear_growth.py``),
and the fastest mode's growth rate in dB per 10^6 passages.  No blocks, no run: the rate the runs grow at
while the profile is small.

    python benchmarks/linear_growth.py [SCENARIO] [--harmonics 10 30] [--points 600 1200 2400]

Default: Table 1 (the default contact at 40 m/s), harmonics 10-29 (6-2.1 cm, about the pinned-pinned band).
``examples/fastsim_20ms.toml --harmonics 26 44``: FASTSIM's fastest band at 20 m/s.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "reference"))
from linear_growth import linear_growth  # noqa: E402  (the tests' reference method)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", nargs="?", default=None)
    p.add_argument("--harmonics", type=int, nargs=2, default=[10, 30], metavar=("FIRST", "LAST"))
    p.add_argument("--points", type=int, nargs="+", default=[600, 1200, 2400])
    args = p.parse_args(argv)
    from railrough.components.config.scenario import load_parameters

    params = load_parameters(args.scenario) if args.scenario else load_parameters()
    harmonics = np.arange(*args.harmonics)
    print(f"{params.contact.model} at {params.operation.speed_m_s:g} m/s, harmonics {harmonics[0]}-{harmonics[-1]} "
          f"of the bay ({params.period_m / harmonics[0] * 100:.2f}-{params.period_m / harmonics[-1] * 100:.2f} cm)")
    for n in args.points:
        t0 = time.perf_counter()
        rate = linear_growth(params.replace(**{"numerics.grid_points": n}), harmonics)[0]
        print(f"  {n} points: fastest mode {rate.real * 1e6 * 20 / np.log(10):+.2f} dB per 10^6 passages "
              f"({time.perf_counter() - t0:.1f} s)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
