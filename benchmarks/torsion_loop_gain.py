"""The driven wheelset's loop gain ``|G_n dF/dxi|`` per harmonic of the passage: where the creepage loop of
``railrough study torsion`` is strongest (docs/vehicle.md, "At metro speeds, on a cell of three bays").

``G_n`` the wheel's creepage per unit tangential force at harmonic ``n`` (``creepage_gain``, the study's
``DRIVE``, the opposite rail smooth), ``dF/dxi`` Carter's creep slope at the static load and the mean
creepage (0 beyond saturation).  Printed per speed and creepage: the four largest gains between 5 and 400 Hz
and the gain at the given frequencies.

    python benchmarks/torsion_loop_gain.py [--bays 3] [--speeds 10 20] [--creepages 0.003] [--at 133.3 266.7]
"""

from __future__ import annotations

import argparse

import numpy as np

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.wear import creep_slope
from railrough.components.vehicle.wheelset import Wheelset, creepage_gain
from railrough.orchestrator.app.studies.torsion import DRIVE


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bays", type=int, default=3)
    p.add_argument("--speeds", type=float, nargs="+", default=[10.0, 20.0])
    p.add_argument("--creepages", type=float, nargs="+", default=[0.003])
    p.add_argument("--at", type=float, nargs="+", default=[133.3, 266.7])
    args = p.parse_args(argv)
    params = load_parameters(overrides={"cell.bays": args.bays}).replace(**DRIVE)
    wheelset = Wheelset.of(params)
    points = params.period_points
    for speed in args.speeds:
        for xi in args.creepages:
            slope = float(creep_slope(params, params.wheel.static_load_N, xi))
            gain = np.abs(creepage_gain(wheelset, speed, params.period_m, points, "smooth", slope) * slope)
            f = np.arange(gain.size) * speed / params.period_m
            band = np.flatnonzero((f > 5.0) & (f < 400.0))
            top = band[np.argsort(gain[band])[::-1][:4]]
            at = [gain[int(np.argmin(np.abs(f - q)))] for q in args.at]
            print(f"{speed:g} m/s, creepage {100 * xi:g} %: dF/dxi {slope:.4g} N; largest "
                  + ", ".join(f"{gain[k]:.2f} at {f[k]:.1f} Hz" for k in top) + "; at "
                  + ", ".join(f"{q:g} Hz {g:.2f}" for q, g in zip(args.at, at)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
