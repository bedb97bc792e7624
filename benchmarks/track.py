"""Benchmark of the wheel/track interaction operator (a script, not a test).

    python benchmarks/track.py                    one and four wheels, M = 120, 40 m/s
    python benchmarks/track.py --wheels 1 --repeat 3
    python benchmarks/track.py --wheels 4 --harmonics 60 --speed 60

For one wheel and for the paper's four (British Class 87 locomotive: wheels
at 0, 3.3, 10 and 13.3 m), harmonics down to 5 mm wavelength (M = 120) and
the quadrature tolerance of the scenario (1e-7), prints, each against a
baseline measured in this run:

1. the time to build the moving-load matrices
   (railrough.components.track.moving_load: rule over g' >= 0 with the Bloch-wave
   poles of W subtracted, one panel tree shared by the wheel separations);
   baseline: the first method (tests/reference/moving_load_reference.py:
   one adaptive rule over the whole line, no pole subtraction); best of
   --repeat runs of each, alternating; the nodes of both rules and the
   largest difference of the matrices relative to their largest entry;
2. the force fluctuation of both and their largest difference, relative to it;
3. the time per roughness update: two triangular solves with the stored LU
   factors; baseline: a dense solve of the same system without reuse.

With ``--cells``, the interaction operator of one wheel on cells of n bays
built from nothing (railrough.components.track.interaction with
railrough.components.track.cell_moving_load; bays of 0.6 m with a 5 % spacing
scatter, seed 1; --cell-wheels 4: the four wheels of a Class 87) with
--cell-harmonics harmonics per bay (n times as many per cell), for each n
given: the time of its moving-load matrices (the build less its LU) against
the single bay's fast and first methods measured in the same run, the nodes
of the rule, the time of the LU, the peak memory of the whole build (the
matrices integrated into the system, factorised in place), and the time of
one growth block (forces and wear) against one bay's:

    python benchmarks/track.py --cells 1 2 5 10 20 --cell-harmonics 20
    python benchmarks/track.py --cells 2 5 --cell-harmonics 20 --cell-wheels 4
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from railrough.components.track import moving_load
from railrough.components.track.interaction import WheelTrackInteraction
from railrough.components.config.scenario import load_parameters
from railrough.components.track.model import TrackModel

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "reference"))
import moving_load_reference  # noqa: E402  (the tests' reference method)

CLASS87_OFFSETS = [0.0, 3.3, 10.0, 13.3]


class _Given:
    """Operator store handing the interaction a given set of matrices."""

    def __init__(self, matrices):
        self.matrices = matrices

    def get(self, key):
        return self.matrices

    def put(self, key, value):
        pass


def _best(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def case(wheels: int, harmonics: int, speed: float, repeat: int, updates: int) -> None:
    offsets = CLASS87_OFFSETS[:wheels]
    params = load_parameters(overrides={"operation.wheel_offsets_m": offsets, "operation.speed_m_s": speed})
    tol = params.numerics.quadrature_tol
    model = TrackModel.from_parameters(params)
    a = tuple(-np.asarray(offsets, dtype=float))  # load positions: wheels behind the first at a < 0
    seps = np.unique(np.round(np.subtract.outer(a, a), 12))
    print(f"\n{wheels} wheel(s) at {offsets} m, {speed:g} m/s, M = {harmonics} "
          f"(shortest wavelength {params.sleeper.spacing_m / harmonics * 1e3:.1f} mm), tol {tol:g}, "
          f"{len(seps)} separation(s)")

    t_new = t_ref = np.inf
    for _ in range(repeat):
        t, A = _best(lambda: moving_load.moving_receptance_matrices(model, speed, harmonics, a, tol=tol), 1)
        t_new = min(t_new, t)
        t, R = _best(lambda: moving_load_reference.moving_receptance_matrices(model, speed, harmonics, a,
                                                                               tol=tol), 1)
        t_ref = min(t_ref, t)
    rule = moving_load.build_rule(model, speed, harmonics, 0.0, seps, tol)
    first = moving_load_reference.build_rule(model, speed, harmonics, 0.0, seps, tol)
    rows = int(rule.members.sum())
    print(f"1. build matrices: {t_new:8.2f} s   baseline (first method) {t_ref:8.2f} s   "
          f"speed-up x{t_ref / t_new:5.1f}   (same matrices to {np.abs(A - R).max() / np.abs(R).max():.1e})")
    print(f"   nodes: {len(rule.nodes)} on g' >= 0, {rows} rank-update rows over the separations, "
          f"{len(rule.poles.z)} poles of W subtracted; baseline {len(first.nodes)} nodes, "
          f"{len(first.nodes) * len(seps)} rows")

    fast = WheelTrackInteraction(params, harmonics=harmonics, cache=_Given(A))
    ref = WheelTrackInteraction(params, harmonics=harmonics, cache=_Given(R))
    f, f_ref = fast.solve(None).force, ref.solve(None).force
    spread = np.ptp(f_ref, axis=1)
    print(f"2. force fluctuation (max - min): {', '.join(f'{s:.1f}' for s in spread)} N; "
          f"largest difference {np.max(np.abs(f - f_ref).max(axis=1) / spread):.1e} of it")

    rng = np.random.default_rng(0)
    profiles = 1e-6 * rng.standard_normal((updates, fast.N))
    t0 = time.perf_counter()
    for r in profiles:
        fast.solve(r)
    t_lu = (time.perf_counter() - t0) / updates
    n_dense = max(3, updates // 20)
    t0 = time.perf_counter()
    for r in profiles[:n_dense]:
        fast.solve_unfactorised(r)
    t_dense = (time.perf_counter() - t0) / n_dense
    print(f"3. roughness update: {t_lu * 1e3:8.3f} ms   baseline (dense solve, no reuse) "
          f"{t_dense * 1e3:8.3f} ms   speed-up x{t_dense / t_lu:6.1f}   (system size {len(fast.offsets) * 2 * fast.M})")


def _block(params, interaction) -> float:
    """Seconds of one growth block on ``interaction`` from a random 1 um profile: the forces (two triangular
    solves) and every wheel's wear (:func:`passage_wear`), best of 3."""
    from railrough.components.contact.wear import passage_wear

    r = 1e-6 * np.random.default_rng(0).standard_normal(interaction.N)
    w = len(interaction.offsets)
    xi, zero = np.full(w, params.contact.creepage_long), np.zeros(w)
    period = interaction.L if interaction.cell is not None else None
    t, _ = _best(lambda: passage_wear(params, np.maximum(interaction.solve(r).force, 0.0), r, xi, zero, zero,
                                      period_m=period), 3)
    return t


def cells(bays: list[int], per_bay: int, speed: float, wheels: int = 1) -> None:
    import tracemalloc

    from railrough.components.config.cell import Cell

    params = load_parameters(overrides={"operation.wheel_offsets_m": CLASS87_OFFSETS[:wheels],
                                        "operation.speed_m_s": speed})
    model = TrackModel.from_parameters(params)
    tol = params.numerics.quadrature_tol
    offsets = tuple(-d for d in CLASS87_OFFSETS[:wheels])
    t_fast, A1 = _best(lambda: moving_load.moving_receptance_matrices(model, speed, per_bay, offsets, tol=tol), 2)
    t_ref, _ = _best(lambda: moving_load_reference.moving_receptance_matrices(model, speed, per_bay, offsets,
                                                                             tol=tol), 2)
    block1 = _block(params, WheelTrackInteraction(params, harmonics=per_bay, cache=_Given(A1)))
    print(f"cells, {wheels} wheel(s) at {speed:g} m/s, {per_bay} harmonics per bay "
          f"({params.sleeper.spacing_m / per_bay * 100:.3g} cm), tol {tol:g}; one bay: fast method {t_fast:.2f} s, "
          f"first method {t_ref:.2f} s, a growth block {block1 * 1e3:.1f} ms")
    for n in bays:
        cell = Cell.scattered(n, 0.6, 0.05, seed=1) if n > 1 else Cell((0.6,))
        tracemalloc.start()
        t0 = time.perf_counter()
        interaction = WheelTrackInteraction(params, harmonics=per_bay * n, cell=cell)  # built from nothing
        dt = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        ops = dt - interaction.factorisation_s
        block = _block(params, interaction)
        print(f"  {n:3d} bays, {per_bay * n:5d} harmonics: matrices {ops:8.2f} s = {ops / t_ref:7.1f} x the first "
              f"method on one bay, {ops / t_fast:8.1f} x the fast one; {interaction.rule_nodes} nodes; "
              f"LU {interaction.factorisation_s:.2f} s; peak memory {peak / 2**30:.2f} GiB (matrices and the "
              f"factorised operator); a growth block {block * 1e3:.1f} ms = {block / block1:.1f} x one bay's")
        del interaction


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--wheels", type=int, nargs="+", default=[1, 4], choices=[1, 2, 3, 4])
    ap.add_argument("--harmonics", type=int, default=120)
    ap.add_argument("--speed", type=float, default=40.0)
    ap.add_argument("--repeat", type=int, default=2, help="runs of each method, alternating (the fastest is kept)")
    ap.add_argument("--updates", type=int, default=200)
    ap.add_argument("--cells", type=int, nargs="+", default=None, metavar="N", help="bays per cell (see above)")
    ap.add_argument("--cell-harmonics", type=int, default=20, help="harmonics per bay of the cells")
    ap.add_argument("--cell-wheels", type=int, default=1, choices=[1, 4], help="one wheel, or the four of a Class 87")
    args = ap.parse_args()
    if args.cells:
        cells(args.cells, args.cell_harmonics, args.speed, args.cell_wheels)
        return
    for wheels in args.wheels:
        case(wheels, args.harmonics, args.speed, args.repeat, args.updates)


if __name__ == "__main__":
    main()
