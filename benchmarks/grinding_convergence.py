"""Are the grinding-interval study's numbers made by the grid or the block?  Its runs against the same
runs on a finer grid and in smaller blocks.

Run the study (``railrough study grinding-interval --out REF``), then the cases to check again with
one thing changed, for example Table 1's pad at 40 and 80 m/s on 1200 points and in blocks of 5,000::

    printf '[numerics]\\ngrid_points = 1200\\n' > grid1200.toml
    railrough study grinding-interval --out G1200 --scenario grid1200.toml --pads 3.5e8 --speeds 40,80
    railrough study grinding-interval --out B5000 --block 5000 --pads 3.5e8 --speeds 40,80
    python benchmarks/grinding_convergence.py REF G1200 B5000

For every case the others hold: the fastest-growing wavelength, its growth rate, the passages to the
ISO 3095 limit and to the first loss of contact, and the largest difference of the band levels from
63 cm to 1 cm after 10^6 passages, after the reference's last block before the first loss of contact
and after the last block.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def _runs(folder: Path, params):
    from railrough.orchestrator.app.studies import grinding_interval as gi

    out = {}
    for work in sorted((folder / "grinding_interval_runs").glob("sweep_*")) or [folder / "grinding_interval_runs"]:
        if (work / "sweep.json").is_file():
            out.update(gi.collect(work, params)["runs"])
    return out


def _index(run, passages):
    hit = np.flatnonzero(np.isclose(run["passages"], passages))
    return int(hit[0]) if hit.size else None


def _worst(a, b, passages):
    """The largest band difference 63 cm - 1 cm between runs ``a`` and ``b`` after ``passages``, and its band."""
    ia, ib = _index(a, passages), _index(b, passages)
    if ia is None or ib is None:
        return "-"
    cm = a["wavelength_cm"]
    other = dict(zip(np.round(b["wavelength_cm"], 6), b["levels"][ib]))  # the grids' bands by name
    d = np.abs(a["levels"][ia] - np.array([other.get(round(float(c), 6), np.nan) for c in cm]))
    ok = (cm <= 63.0) & (cm >= 1.0) & np.isfinite(d)
    if not ok.any():
        return "-"
    i = np.flatnonzero(ok)[np.argmax(d[ok])]
    return f"{d[i]:.2f} ({cm[i]:g} cm)"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("reference", type=Path)
    p.add_argument("others", type=Path, nargs="+")
    args = p.parse_args(argv)
    from railrough.components.config.scenario import load_parameters

    params = load_parameters()
    ref = _runs(args.reference, params)
    print("| case | run | fastest (cm) | dB/10^6 | to ISO 3095 | to loss of contact | "
          "largest band difference 63 cm-1 cm after 10^6 / the last block in contact / the last block (dB) |")
    print("|---|---|---|---|---|---|---|")
    for other in args.others:
        runs = _runs(other, params)
        for key in sorted(set(runs) & set(ref)):
            a, b = ref[key], runs[key]
            lost = _index(a, a["loss_passages"]) if np.isfinite(a["loss_passages"]) else None
            end = a["passages"][lost - 1] if lost else a["passages"][-1]  # the last block in contact
            last = min(a["passages"][-1], b["passages"][-1])
            diffs = [_worst(a, b, q) for q in (1e6, end, last)]
            label = f"{key[0]:.3g} N/m, {key[1]:g} m/s, {key[2]}"
            for name, r in (("reference", a), (other.name, b)):
                print(f"| {label} | {name} | {100 * r['fastest_wavelength_m']:.2f} | {r['fastest_rate']:.1f} | "
                      f"{r['iso_passages']:,.0f} | {r['loss_passages']:,.0f} | "
                      + (" / ".join(diffs) if r is b else "") + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
