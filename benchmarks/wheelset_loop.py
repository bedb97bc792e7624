"""Cost of one passage with the wheelset's loop against the same passage at constant creepage, one run.

Table 1's track at ``--speed``, a rail 10 dB under the ISO 3095 limit (seed 1) under the track's forces
for it, one wheel: the wear of one passage by the contact on the profile at a constant creepage
(``passage_wear``), and with the wheel on a wheelset of ``components/vehicle/wheelset.py``'s defaults
(``wheelset_passage``, the opposite rail smooth), best of ``--repeat`` each; printed per mean creepage:
both times, their ratio (the goal is 2), the loop's contact evaluations and the largest creepage
fluctuation along the passage.  ``--check``: the loop against the same wheelset stepped in time by an ODE
solver (the case of ``tests/unit/test_wheelset.py``: Carter's force law on a normal force varying along
the passage, 0.2 % of traction at 30 m/s), and the open loop's error beside it.

    python benchmarks/wheelset_loop.py [--speed 40] [--repeat 5] [--creepages 0.001 0.003] [--check]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.chebyshev2d import forget_reused
from railrough.components.contact.wear import passage_wear
from railrough.components.roughness import band_of_harmonics, iso3095_limit_for_bands, random_profile
from railrough.components.track.interaction import WheelTrackInteraction
from railrough.components.vehicle.wheelset import Wheelset, wheelset_passage


def _check() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "unit"))
    from test_wheelset import WS, _carter_law, _time_stepped  # the tests' case and their ODE stepping

    from railrough.components.vehicle.wheelset import closed_loop, creepage_fluctuation, creepage_gain

    V, L, xi0, N0, points = 30.0, 0.6, -0.002, 6.0e4, 120
    law = _carter_law()(lambda x: N0 * (1 + 0.2 * np.sin(2 * np.pi * 3 * x / L + 0.4)
                                        + 0.05 * np.cos(2 * np.pi * 11 * x / L)))
    static = _carter_law()(lambda x: np.full_like(x, N0))
    slope = (static(np.zeros(1), xi0 + 1e-7)[0] - static(np.zeros(1), xi0)[0]) / 1e-7
    x = np.arange(points) * L / points
    gain = creepage_gain(WS, V, L, points, "smooth", opposite_slope=slope)
    loop = closed_loop(lambda xi: law(x, xi), gain, xi0, points, tol=1e-13)
    _, stepped = _time_stepped(WS, V, L, law, xi0, opposite_slope=slope)
    peak = np.max(np.abs(stepped))
    open_loop = creepage_fluctuation(gain, law(x, np.full(points, xi0)))
    error = np.max(np.abs(loop.creepage - xi0 - stepped)) / peak
    print(f"against the time-stepped wheelset: largest |dxi| {peak:.3e}, the loop's error {error:.2e} of it "
          f"({loop.iterations} evaluations), the open loop's {np.max(np.abs(open_loop - stepped)) / peak:.2f}")


def _best(fn, repeat: int):
    """The best time of ``repeat`` calls, each on a contact that has kept nothing (a block's first call)."""
    times, out = [], None
    for _ in range(repeat):
        forget_reused()
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--speed", type=float, default=40.0)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--creepages", type=float, nargs="+", default=[0.001, 0.003])
    p.add_argument("--check", action="store_true", help="the loop against an ODE solver's time-stepping")
    args = p.parse_args(argv)
    warnings.simplefilter("ignore")
    if args.check:
        _check()
    params = load_parameters(overrides={"operation.speed_m_s": args.speed})
    N, L = params.period_points, params.period_m
    held = sorted(set(band_of_harmonics(np.arange(1, N // 2), L).tolist()) & set(range(5, 26)))
    r = random_profile(N, L, dict(zip(held, (iso3095_limit_for_bands(np.array(held)) - 10.0).tolist())), seed=1)
    force = np.maximum(WheelTrackInteraction(params).solve(r).force, 0.0)
    ws = Wheelset(radius_m=params.wheel.radius_m)
    print(f"{args.speed:g} m/s, wheelset torsion {ws.torsional_frequency_Hz:.1f} Hz")
    print("creepage   constant   with the wheelset   ratio   evaluations   largest |dxi| / xi")
    for xi in args.creepages:
        t_const, _ = _best(lambda: passage_wear(params, force, r, [xi], [0.0], [0.0]), args.repeat)
        t_loop, res = _best(lambda: wheelset_passage(params, force, r, [xi], [0.0], [0.0], ws), args.repeat)
        swing = float(np.max(np.abs(res.creepage[0] / xi - 1.0)))
        print(f"{xi:8.4f}   {t_const * 1e3:6.1f} ms   {t_loop * 1e3:9.1f} ms        {t_loop / t_const:5.2f}   "
              f"{int(res.iterations[0]):11d}   {swing:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
