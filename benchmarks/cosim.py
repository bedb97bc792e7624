"""Wall time of a co-simulation block: FMUs through fmpy, the same slaves in-process, the physics alone.

Runs the same scenario with the ``fmu`` and the ``local`` backend in one
process (FMUs prebuilt, so building is not timed; the one-off initialisation,
including the factorisation of the track operator, is reported separately)
and times one track solve plus one wear evaluation called directly on the
runs' initial profile, the work a Gauss-Seidel block cannot avoid (a mean over as
many evaluations as the run has blocks, the fastest of the repeats, as for
the runs).  Prints the time
per block of each and the ratios (goals: fmu/local <= 1.1, local/physics
<= 1.3).

    python benchmarks/cosim.py                       Table 1, 600 points, 20 blocks of 1,000
    python benchmarks/cosim.py --grid-points 300 --blocks 40
    python benchmarks/cosim.py --calls               also: each FMI call of an FMU block, timed
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path


def physics_block(grid_points: int, repeat: int) -> float:
    """Mean time of one solve plus one wear evaluation on the runs' initial profile (s), over ``repeat``
    in a row: a mean like the blocks' (whose run is also timed over many blocks)."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.wear import passage_wear
    from railrough.components.roughness import initial_roughness
    from railrough.components.track.interaction import WheelTrackInteraction

    params = load_parameters(overrides=_numerics(grid_points))
    sim = WheelTrackInteraction(params)
    r = initial_roughness(**INITIAL, points=grid_points, length_m=params.sleeper.spacing_m)  # as the runs start
    t0 = time.perf_counter()
    for _ in range(repeat):
        force = sim.solve(r).force
        passage_wear(params, force, r, [1e-3], [0.0], [0.0])
    return (time.perf_counter() - t0) / repeat


def timed_calls(run_block) -> list[tuple[str, str, int, float, float]]:
    """Time every FMI call of the FMU backend while ``run_block()`` runs: rows (instance, call,
    values, calls, seconds) per (instance, call), the most costly first."""
    from railrough.orchestrator.cosim.fmu_slave import FmuSlave

    stats: dict[tuple[str, str, int], list[float]] = {}
    original = FmuSlave._call

    def call(self, name, fn, *args, **kwargs):
        t0 = time.perf_counter()
        try:
            return original(self, name, fn, *args, **kwargs)
        finally:
            size = args[2] if len(args) > 2 and isinstance(args[2], int) else 0
            row = stats.setdefault((self.name, name, size), [0, 0.0])
            row[0] += 1
            row[1] += time.perf_counter() - t0

    FmuSlave._call = call
    try:
        run_block()
    finally:
        FmuSlave._call = original
    return sorted(((*k, *v) for k, v in stats.items()), key=lambda r: -r[4])


#: The runs' initial profile (and the one the physics alone is timed on).
INITIAL = {"kind": "random", "seed": 1, "level_offset_dB": -20.0}


def _numerics(grid_points: int) -> dict:
    return {"numerics.grid_points": grid_points,
            "numerics.min_wavelength_m": max(0.005, 0.6 / ((grid_points - 1) // 2))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grid-points", type=int, default=600)
    p.add_argument("--blocks", type=int, default=20)
    p.add_argument("--block", type=float, default=1_000.0)
    p.add_argument("--repeat", type=int, default=3, help="runs per backend, alternating (the fastest is kept)")
    p.add_argument("--algorithm", default="gauss-seidel", choices=("gauss-seidel", "jacobi"))
    p.add_argument("--calls", action="store_true", help="then time each FMI call of an FMU run")
    args = p.parse_args(argv)

    from railrough.orchestrator.app.fmu_build import build_fmus
    from railrough.orchestrator.app.runner import master_for
    from railrough.orchestrator.app.scenario_system import system_from_scenario
    from railrough.orchestrator.app.slaves import open_slaves

    numerics = _numerics(args.grid_points)
    doc = {"numerics": {k.split(".")[1]: v for k, v in numerics.items()},
           "run": {"passages": args.blocks * args.block, "block": args.block, "algorithm": args.algorithm,
                   "initial": INITIAL}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        build_fmus(tmp / "fmus", {"grid_points": args.grid_points})
        print(f"build FMUs (N = {args.grid_points}): {time.perf_counter() - t0:.2f} s")
        rows = {}
        for backend in ("local", "fmu") * args.repeat:
            system = system_from_scenario(doc, fmu_dir=tmp / "fmus" if backend == "fmu" else None)
            t0 = time.perf_counter()
            slaves = open_slaves(system, backend, tmp / backend)
            master = master_for(system, slaves, tmp / backend)
            master.initialise()
            t_init = time.perf_counter() - t0
            t0 = time.perf_counter()
            master.run()
            t_run = time.perf_counter() - t0
            master.terminate()
            per_block = t_run / master.state.block
            if backend not in rows or per_block < rows[backend][1]:
                rows[backend] = (t_init, per_block)
            print(f"{backend:5s}: initialisation {t_init:7.3f} s   {master.state.block} blocks {t_run:7.3f} s   "
                  f"{1e3 * per_block:8.2f} ms per block")
        direct = min(physics_block(args.grid_points, args.blocks) for _ in range(args.repeat))
        print(f"one track solve + one wear evaluation, called directly: {1e3 * direct:.2f} ms")
        print(f"fmu / local time per block        = {rows['fmu'][1] / rows['local'][1]:.2f}  (goal <= 1.1)")
        print(f"local block / solve + wear        = {rows['local'][1] / direct:.2f}  (goal <= 1.3)")
        if args.calls:
            system = system_from_scenario(doc, fmu_dir=tmp / "fmus")
            slaves = open_slaves(system, "fmu", tmp / "calls")
            master = master_for(system, slaves, tmp / "calls")
            master.initialise()
            rows_calls = timed_calls(master.run)
            blocks = master.state.block
            master.terminate()
            print(f"FMI calls of one FMU block (mean over {blocks} blocks):")
            total = 0.0
            for name, call, size, count, seconds in rows_calls:
                total += seconds
                values = f"{size:5d} values" if size else " " * 12
                print(f"  {name:10s} {call:16s} {values} {count / blocks:5.2f} per block "
                      f"{1e6 * seconds / count:8.0f} us per call")
            print(f"  all calls: {1e3 * total / blocks:.2f} ms per block")
    return 0


if __name__ == "__main__":
    sys.exit(main())
