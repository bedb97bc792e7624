"""Wall time of one 4-case sweep on 1 and on 2 process workers (goal: >= 1.6x on 2).

The cases: rail pad stiffness 3.5e8 and 1e9 N/m x speed 30 and 40 m/s,
Table 1 otherwise, on a grid of N points (default 300), 10 blocks of 1,000
passages from a random profile, in-process slaves.  The operator cache of
each sweep starts empty and the four cases share no operator, so each case
builds its own track operator.  Two ways, each on 1 and on 2 workers:

- cold: ``run_sweep`` as ``railrough sweep`` runs it, starting its own local
  cluster (process workers, warmed as they join) and stopping it, and
  writing sweep.nc, .csv and .png;
- warm: the same sweep on a cluster started and warmed once and kept open
  over the sweeps (``run_sweep(..., cluster=SweepCluster(n))``, as a
  library user or ``--scheduler`` has it).

The time of the cases alone (from submitting them to the last one's end)
and the workers' warming are printed too.  The baseline, measured in the
same run before and after the sweeps, is what the machine gives two
independent processes: the throughput of two processes of pure-Python
arithmetic side by side against one alone (2.0 on two free cores).  On a
machine shared with other jobs the sweep cannot be faster than that; the
load average is printed too.

    python benchmarks/sweep.py
    python benchmarks/sweep.py --grid-points 200 --repeat 3
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

SWEEP = """
[base.numerics]
grid_points = {n}
min_wavelength_m = {lam!r}
[base.run]
passages = {passages!r}
block = {block!r}
[base.run.initial]
kind = "random"
seed = 1
level_offset_dB = -20.0

[sweep]
mode = "grid"
[sweep.keys]
"pad.stiffness_N_m" = [3.5e8, 1.0e9]
"operation.speed_m_s" = [30.0, 40.0]
[sweep.plot]
quantity = "rms"
"""


def _arithmetic(n: int) -> float:
    t0 = time.perf_counter()
    total = 0
    for i in range(n):
        total += i
    return time.perf_counter() - t0


def machine_speedup(n: int = 10_000_000) -> float:
    """Throughput of two processes of arithmetic side by side over one alone (2.0: two free cores)."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        pool.map(_arithmetic, [1000, 1000])  # both processes up before timing
        t0 = time.perf_counter()
        pool.apply(_arithmetic, (n,))
        alone = time.perf_counter() - t0
        t0 = time.perf_counter()
        pool.map(_arithmetic, [n, n], chunksize=1)
        both = time.perf_counter() - t0
    return 2.0 * alone / both


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grid-points", type=int, default=300)
    p.add_argument("--blocks", type=int, default=10)
    p.add_argument("--block", type=float, default=1_000.0)
    p.add_argument("--repeat", type=int, default=1, help="sweeps per worker count, alternating (the fastest kept)")
    args = p.parse_args(argv)

    from railrough.orchestrator.app.sweep import read_sweep, run_sweep
    from railrough.orchestrator.app.sweep_cluster import SweepCluster

    n = args.grid_points
    text = SWEEP.format(n=n, lam=max(0.005, 0.6 / ((n - 1) // 2)), passages=args.blocks * args.block,
                        block=args.block)
    print(f"{os.cpu_count()} CPUs; load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    ceiling = [machine_speedup()]
    print(f"two independent processes side by side: {ceiling[0]:.2f}x the throughput of one")
    best: dict[tuple[str, int], dict] = {}

    def keep(way: str, workers: int, result: dict) -> None:
        assert result["finished"] == 4, result["failed"]
        print(f"{way}, {workers} worker(s): {result['wall_time_s']:5.2f} s (cluster start {result['cluster_start_s']:.2f} s, "
              f"cases {result['cases_time_s']:.2f} s, results {result['results_time_s']:.2f} s)")
        if (way, workers) not in best or result["wall_time_s"] < best[way, workers]["wall_time_s"]:
            best[way, workers] = result

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sweep.toml"
        path.write_text(text)
        sweep = read_sweep(path)
        for k, workers in enumerate((1, 2) * args.repeat):
            keep("cold", workers, run_sweep(sweep, Path(tmp) / f"cold{workers}_{k}", workers=workers, quiet=True))
        for workers in (1, 2):
            with SweepCluster(workers) as cluster:
                warm = ", ".join(f"{v:.2f}" for v in cluster.warm_times().values())
                print(f"a cluster of {workers} worker(s) kept open: started and warmed in {cluster.start_s:.2f} s "
                      f"(imports per worker {warm} s)")
                for k in range(args.repeat + 1):  # the first sweep on it is the one a cold sweep pays
                    keep("warm", workers, run_sweep(sweep, Path(tmp) / f"warm{workers}_{k}", cluster=cluster,
                                                    quiet=True))
    ceiling.append(machine_speedup())
    print(f"two independent processes side by side, after: {ceiling[1]:.2f}x; "
          f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    for way in ("cold", "warm"):
        whole = best[way, 1]["wall_time_s"] / best[way, 2]["wall_time_s"]
        cases = best[way, 1]["cases_time_s"] / best[way, 2]["cases_time_s"]
        print(f"{way}: 4 cases, N = {n}, {args.blocks} blocks of {args.block:g}: speed-up on 2 workers {whole:.2f}x "
              f"(the cases alone {cases:.2f}x; goal >= 1.6x); the machine gave two processes "
              f"{min(ceiling):.2f}-{max(ceiling):.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
