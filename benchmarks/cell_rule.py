"""Benchmark of the choices of a cell's moving-load matrices (a script, not a test).

    python benchmarks/cell_rule.py                   5 bays, 20 harmonics per bay, two wheels 1.37 m apart
    python benchmarks/cell_rule.py --bays 10 --per-bay 20

For a cell of bays of 0.6 m with a 5 % spacing scatter (seed 1) at 40 m/s and tolerance 1e-7, against a
reference rule built at 1e-10 with every harmonic checked on every panel and the nodes summed one by one
(railrough.components.track.cell_moving_load), all in the same run, prints:

1. the rule as the matrices are built (every third harmonic checked on 6 bays or more, every second on
   4-5, on each panel those within 16 bay harmonics of zero; first panels one harmonic spacing wide) and
   its variants: every harmonic checked everywhere with panels a quarter spacing wide (the earlier rule),
   the checked harmonics on every panel (no window), every n/2-th, n-th and 2n-th harmonic checked; for each the time of the rule, its nodes and the largest
   difference of the matrices from the reference, relative to their largest entry;
2. the assembly on the first rule with the far harmonics of each interval interpolated
   (railrough.components.track.far_harmonics), against the same nodes summed one by one: times, their ratio,
   and the largest difference of the two.

With ``--refinement``, instead, for one wheel: where the rule's nodes lie (how many above 200 rad/m), and
the nodes of the rule with a floor of 1e-1 instead of 1e-4 on the checked entries' scale and with 16-point
panels instead of 8:

    python benchmarks/cell_rule.py --per-bay 120 --refinement
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from railrough.components.config.cell import Cell
from railrough.components.config.scenario import load_parameters
from railrough.components.track import cell_moving_load as cm
from railrough.components.track.model import TrackModel


class _Setting:
    """Module constants of cell_moving_load changed for a block, restored after it."""

    def __init__(self, **values):
        self.values = values

    def __enter__(self):
        self.saved = {k: getattr(cm, k) for k in self.values}
        for k, v in self.values.items():
            setattr(cm, k, v)

    def __exit__(self, *exc):
        for k, v in self.saved.items():
            setattr(cm, k, v)


def refinement(model, cell, speed, M) -> None:
    print(f"{cell.bays} bays, {M} harmonics, {speed:g} m/s, one wheel, tol 1e-7")
    for name, values in (("as built", {}), ("floor 1e-1", {"_FLOOR": 1e-1}), ("16-point panels", {"_GL_ORDER": 16})):
        with _Setting(**values):
            t0 = time.perf_counter()
            g = cm.build_rule(model, cell, speed, M, 0.0, (0.0,), 1e-7).nodes
        print(f"   {name:16s} {len(g):7d} nodes, {np.count_nonzero(g > 200.0):7d} above 200 rad/m "
              f"({time.perf_counter() - t0:.1f} s)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bays", type=int, default=5)
    ap.add_argument("--per-bay", type=int, default=20, help="harmonics per bay")
    ap.add_argument("--speed", type=float, default=40.0)
    ap.add_argument("--refinement", action="store_true", help="where the nodes lie (see above)")
    args = ap.parse_args()
    n, M, c = args.bays, args.bays * args.per_bay, args.speed
    model = TrackModel.from_parameters(load_parameters())
    cell = Cell.scattered(n, 0.6, 0.05, seed=1)
    if args.refinement:
        refinement(model, cell, c, M)
        return
    seps = (0.0, -1.37, 1.37)
    print(f"{n} bays, {M} harmonics ({0.6 / args.per_bay * 100:.3g} cm), {c:g} m/s, wheels 1.37 m apart, tol 1e-7")
    t0 = time.perf_counter()
    with _Setting(_STRIDE_BAYS=10**9, _POINTS=10**9, _WINDOW=10**9):
        ref, rule_ref = cm.separation_blocks(model, cell, c, M, seps, tol=1e-10)
    print(f"reference (tol 1e-10, every harmonic on every panel, node by node): {time.perf_counter() - t0:.2f} s, "
          f"{len(rule_ref.nodes)} nodes")
    scale = np.abs(ref[0.0]).max()

    def error(blocks):
        return max(np.abs(blocks[d] - ref[d]).max() for d in ref) / scale

    print("1. the rule")
    big = {"_STRIDE": 10**9}
    variants = [(f"every {cm._proxy_stride(n)}. harmonic, panels 2 pi/Lc (as built)", {}),
                ("every harmonic, panels 2 pi/(4 Lc) (earlier)", {"_STRIDE_BAYS": 10**9, "_PANELS_PER_HARMONIC": 4,
                                                                   "_WINDOW": 10**9}),
                ("no window: every checked harmonic on every panel", {"_WINDOW": 10**9}),
                ("every n/2-th harmonic", {"_STRIDE_BAYS": 2, **big}),
                ("every n-th harmonic", {"_STRIDE_BAYS": 1, **big}),
                ("every 2n-th harmonic", {"_STRIDE_BAYS": 0.5, **big})]
    rule = None
    for name, values in variants:
        with _Setting(**values):
            t0 = time.perf_counter()
            r = cm.build_rule(model, cell, c, M, 0.0, seps, 1e-7)
            dt = time.perf_counter() - t0
            blocks, _ = cm.separation_blocks(model, cell, c, M, seps, rule=r, tol=1e-7)
        rule = rule or r
        print(f"   {name:52s} rule {dt:6.2f} s  {len(r.nodes):7d} nodes  matrices differ by {error(blocks):.1e}")
    print("2. the assembly on the first rule")
    t0 = time.perf_counter()
    fast, _ = cm.separation_blocks(model, cell, c, M, seps, rule=rule, tol=1e-7)
    t_fast = time.perf_counter() - t0
    with _Setting(_POINTS=10**9):
        t0 = time.perf_counter()
        slow, _ = cm.separation_blocks(model, cell, c, M, seps, rule=rule, tol=1e-7)
        t_slow = time.perf_counter() - t0
    diff = max(np.abs(fast[d] - slow[d]).max() for d in slow) / np.abs(slow[0.0]).max()
    print(f"   far harmonics interpolated {t_fast:.2f} s; node by node (baseline) {t_slow:.2f} s; "
          f"speed-up x{t_slow / t_fast:.1f}; the two differ by {diff:.1e} of the largest entry")


if __name__ == "__main__":
    main()
