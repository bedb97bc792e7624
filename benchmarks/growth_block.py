"""Cost of one growth block of the default scenario: the contact on the profile against Carter's, one run.

A block is what the co-simulation does per block of passages: the wheel/track forces for
the profile (``WheelTrackInteraction.solve``), the wear of one passage (``passage_wear``), and
the store's update (``integrate_block``; steady2d with the contact's own response, measured
once per speed and loads by ``wear_relaxation``).  Timed on the smooth rail and on profiles of
the default run's growth (Table 1 at 40 m/s, grown with steady2d), best of ``--repeat``; the
ratio steady2d / carter is the figure (goal: at most 2).  Then the same through the
co-simulation: ``railrough run --backend local`` of 500,000 passages in blocks of 10,000 with
each model (a process each, the run's own stepping time), per block.

    python benchmarks/growth_block.py [--repeat 7] [--points 600]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np


def _profiles(params, sim, passages=(0, 1_000_000, 3_000_000), block=10_000):
    """The default run's profile after ``passages`` (grown here with steady2d, blocks of ``block``)."""
    from railrough.components.contact.wear import passage_wear, wear_relaxation
    from railrough.components.roughness import integrate_block

    N = params.period_points
    T = wear_relaxation(params, [params.contact.creepage_long], [0.0], [0.0], model="steady2d")
    r = np.zeros(N)
    out, done = {}, 0
    for target in passages:
        while done < target:
            F = np.maximum(sim.solve(r).force, 0.0)
            w = passage_wear(params, F, r, [params.contact.creepage_long], [0.0], [0.0], model="steady2d")
            r = integrate_block(r, w, block, T)
            done += block
        out[target] = r.copy()
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=7)
    p.add_argument("--points", type=int, default=600)
    args = p.parse_args(argv)
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.chebyshev2d import forget_reused
    from railrough.components.contact.wear import passage_wear, wear_relaxation
    from railrough.components.roughness import integrate_block
    from railrough.components.track.interaction import WheelTrackInteraction

    warnings.simplefilter("ignore")
    params = load_parameters(overrides={"numerics.grid_points": args.points})
    sim = WheelTrackInteraction(params)
    xi = [params.contact.creepage_long]
    t0 = time.perf_counter()
    T = wear_relaxation(params, xi, [0.0], [0.0], model="steady2d")
    print(f"wear_relaxation (once per speed and loads): {time.perf_counter() - t0:.3f} s")
    print("profile       carter block   steady2d block   ratio")
    for passages, r in _profiles(params, sim).items():
        best = {}
        for model in ("carter", "steady2d"):
            times = []
            for _ in range(args.repeat):
                forget_reused()  # a block's contact meets a new profile: nothing kept
                t = time.perf_counter()
                F = np.maximum(sim.solve(r).force, 0.0)
                try:
                    w = passage_wear(params, F, r, xi, [0.0], [0.0], model=model)
                except ValueError:
                    times = [float("nan")]
                    break
                integrate_block(r, w, 10_000, T if model == "steady2d" else None)
                times.append(time.perf_counter() - t)
            best[model] = min(times)
        print(f"{passages:>9,d}   {best['carter'] * 1e3:10.1f} ms   {best['steady2d'] * 1e3:12.1f} ms   "
              f"{best['steady2d'] / best['carter']:5.2f}")
    print("\nthrough the co-simulation (railrough run --backend local, 500,000 passages, 50 blocks)")
    per_block = {model: _cosim_block(model) for model in ("carter", "steady2d")}
    for model, t in per_block.items():
        print(f"   {model:9s} {t * 1e3:7.1f} ms per block")
    print(f"   ratio steady2d / carter: {per_block['steady2d'] / per_block['carter']:.2f}")
    return 0


def _cosim_block(model: str) -> float:
    """Stepping time per block of a 50-block local run of Table 1 with ``model`` (run.json's own timing)."""
    import json
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory(prefix="railrough_block_") as tmp:
        scenario = Path(tmp) / "s.toml"
        scenario.write_text(f'[contact]\nmodel = "{model}"\n[run]\npassages = 5e5\nblock = 1e4\n')
        out = Path(tmp) / "out"
        subprocess.run([sys.executable, "-m", "railrough.orchestrator.cli", "run", str(scenario), "--backend",
                        "local", "--out", str(out), "--quiet", "--no-plots"], check=True)
        info = json.loads((out / "run.json").read_text())
    return float(info["stepping_time_s"]) / float(info["blocks"])


if __name__ == "__main__":
    raise SystemExit(main())
