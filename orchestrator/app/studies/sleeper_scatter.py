"""Sleeper spacing and pad stiffness that scatter: does the growth of the single-bay picture survive?

The paper's track repeats with one bay; real sleepers are a few per cent apart from their nominal spacing
and pads age unequally.  The study grows the roughness from a smooth rail (Table 1, one wheel at 40 m/s,
100,000 passages in blocks of 10,000, Carter) on cells of ``BAYS`` bays (:class:`~railrough.components.config.cell.
Cell`) whose spacing scatters by 0, 2, 5 and 10 % (pads equal), and whose pad stiffness scatters by 10, 20
and 40 % (bays equal), three seeds each (``Cell.scattered``, a normal scatter, the cell as long as its bays at
the nominal spacing).  Wavelengths down to ``MIN_WAVELENGTH_M`` (3 cm): the sleeper-passing wavelength and its
harmonics, and the first pinned-pinned frequency at 40 m/s (1069 Hz: 3.7 cm), at a cost of about 25 s per
cell (``docs/track.md``, "Cells of several bays").

It compares, with the equal cell (the single bay repeated), the one-third-octave band levels (every band of
63 cm and shorter now holds harmonics of the cell) and the rms.  Files: ``sleeper_scatter_bands.csv``
(``kind, scatter, seed, wavelength_cm, level_dB``; kind 0 spacing, 1 pad), ``sleeper_scatter.csv`` (the
differences per scatter, averaged over the seeds) and ``sleeper_scatter.png``; the command prints the
figures.  The operators are kept in the study folder's cache.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.config.cell import Cell
from railrough.components.roughness import rms
from railrough.components.track.interaction import WheelTrackInteraction
from railrough.components.track.operator_cache import OperatorCache

from ..paper.output import save_csv
from ..progress import phase
from ..style import WIDE, pyplot, save_png, wavelength_axis
from . import _loop as loop

DESCRIPTION = ("sleeper spacing scattered by 0-10 % and pad stiffness by 10-40 % on a 10-bay cell: the growth "
               "at the sleeper-passing wavelengths and near the pinned-pinned frequency")
BAYS = 10
SPEED_M_S = 40.0
PASSAGES = 100_000
BLOCKS = 10
MIN_WAVELENGTH_M = 0.03
SPACING_SCATTER = (0.0, 0.02, 0.05, 0.10)
PAD_SCATTER = (0.10, 0.20, 0.40)
SEEDS = (1, 2, 3)
#: The bands reported: two bands longer than a bay, the sleeper-passing wavelength and its harmonics, the bands
#: a single bay leaves empty, and the band of the first pinned-pinned frequency at 40 m/s (3.7 cm).
REPORTED_CM = (100.0, 80.0, 63.0, 50.0, 40.0, 31.5, 25.0, 20.0, 4.0)


def cell_for(kind: str, scatter: float, seed: int, spacing: float, bays: int = BAYS):
    """The cell of a case; None for no scatter (the single bay, repeated over the cell)."""
    if scatter == 0.0:
        return None
    if kind == "spacing":
        return Cell.scattered(bays, spacing, spacing_sd=scatter, seed=seed)
    return Cell.scattered(bays, spacing, pad_sd=scatter, seed=seed)


def grow_on(params, cell, cache, bays: int = BAYS, passages: float = PASSAGES, blocks: int = BLOCKS) -> np.ndarray:
    """The profile over the cell after the study's passages from a smooth rail (``cell`` None: the single
    bay's, repeated ``bays`` times, whose harmonics between the bay's are exactly 0)."""
    if cell is None:
        return np.tile(loop.grow(params, WheelTrackInteraction(params, cache=cache), passages, blocks), bays)
    return loop.grow(params, WheelTrackInteraction(params, cell=cell, cache=cache), passages, blocks)


def compute(out_dir: Path, params, spacing=SPACING_SCATTER,
            pads=PAD_SCATTER, seeds=SEEDS, bays: int = BAYS, min_wavelength_m: float = MIN_WAVELENGTH_M,
            passages: float = PASSAGES, blocks: int = BLOCKS) -> dict[str, Any]:
    p = loop.one_wheel(params, SPEED_M_S, min_wavelength_m)
    cache = OperatorCache(Path(out_dir) / "sleeper_scatter_runs" / "operators")
    L = p.sleeper.spacing_m
    runs = {}
    cases = [("spacing", s, seed) for s in spacing for seed in (seeds if s else seeds[:1])]
    cases += [("pad", s, seed) for s in pads for seed in seeds]
    for i, (kind, s, seed) in enumerate(cases, start=1):
        cell = cell_for(kind, s, seed, L, bays)
        with phase(f"cell {i} of {len(cases)}, {kind} scatter {s:.0%} (seed {seed}): moving loads and growth"):
            r = grow_on(p, cell, cache, bays, passages, blocks)
        cm, level = loop.cell_levels(r, bays, L, equal=cell is None)
        runs[(kind, s, seed)] = {"cm": cm, "level": level, "rms": rms(r)}
    reference = runs[("spacing", 0.0, seeds[0])]
    summary = []
    for kind, values in (("spacing", [s for s in spacing if s]), ("pad", list(pads))):
        for s in values:
            members = [runs[(kind, s, seed)] for seed in seeds]
            diff = np.array([m["level"] - reference["level"] for m in members])
            power = np.mean([10.0 ** (m["level"] / 10.0) for m in members], axis=0)
            summary.append({"kind": kind, "scatter": s, "cm": reference["cm"], "mean_dB": diff.mean(axis=0),
                            "min_dB": diff.min(axis=0), "max_dB": diff.max(axis=0),
                            "level_dB": 10.0 * np.log10(power),
                            "rms_ratio": np.mean([m["rms"] for m in members]) / reference["rms"]})
    return {"runs": runs, "reference": reference, "summary": summary, "min_wavelength_m": min_wavelength_m}


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    """The study's files (module notes).  ``params`` holds a scenario's physics; its ``settings`` (the [run]
    table among them) are not used: the study sets its own runs."""
    r = compute(out_dir, loop.paper_contact(params, settings), **kwargs)
    out = Path(out_dir)
    kinds = {"spacing": 0, "pad": 1}
    rows = [np.column_stack([np.full(v["cm"].size, kinds[k]), np.full(v["cm"].size, s), np.full(v["cm"].size, seed),
                             v["cm"], v["level"]]) for (k, s, seed), v in r["runs"].items()]
    bands = save_csv(out / "sleeper_scatter_bands.csv", "kind,scatter,seed,wavelength_cm,level_dB  # kind: 0 spacing, "
                     "1 pad", rows)
    ref = r["reference"]
    table = []
    for s in r["summary"]:
        table.append([kinds[s["kind"]], s["scatter"], s["rms_ratio"]]
                     + [loop.band_at(s["cm"], s["mean_dB"], c) for c in REPORTED_CM])
    csv = save_csv(out / "sleeper_scatter.csv", "kind,scatter,rms_ratio," + ",".join(f"dL_{c:g}cm_dB" for c in REPORTED_CM)
                   + "  # kind: 0 spacing, 1 pad; level differences from the equal cell, mean over the seeds",
                   np.array(table))
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=WIDE, sharey=True)
    shown = ref["cm"] >= 100.0 * r["min_wavelength_m"]  # wavelengths the forces hold
    for ax, kind in zip(axes, ("spacing", "pad")):
        ax.plot(ref["cm"][shown], ref["level"][shown], "o-", color="k", label="equal bays (the single bay repeated)")
        for i, s in enumerate(x for x in r["summary"] if x["kind"] == kind):
            ax.plot(s["cm"][shown], s["level_dB"][shown], "o-", color=f"C{i}", ms=3,
                    label=f"{s['scatter']:.0%} {kind} scatter (the seeds' mean power)")
        wavelength_axis(ax, ref["cm"][shown])
        ax.set_title(f"{'Sleeper spacing' if kind == 'spacing' else 'Pad stiffness'} scatter, {BAYS}-bay cell, "
                     f"{PASSAGES:,} passages at {SPEED_M_S:g} m/s", fontsize="small")
        ax.legend(fontsize="x-small")
    axes[0].set_ylabel("band level re 1 µm (dB)")
    png = save_png(fig, out / "sleeper_scatter.png")
    print(f"equal cell: rms {ref['rms'] * 1e6:.3f} µm; band levels "
          + ", ".join(f"{c:g} cm {loop.band_at(ref['cm'], ref['level'], c):+.1f}" for c in REPORTED_CM) + " dB")
    for s in r["summary"]:
        parts = []
        for c in REPORTED_CM:
            if np.isfinite(loop.band_at(ref["cm"], ref["level"], c)):
                mean, low, high = (loop.band_at(s["cm"], s[k], c) for k in ("mean_dB", "min_dB", "max_dB"))
                parts.append(f"{c:g} cm {mean:+.1f} [{low:+.1f}, {high:+.1f}]")
            else:
                parts.append(f"{c:g} cm at {loop.band_at(s['cm'], s['level_dB'], c):+.1f} dB (none on equal bays)")
        print(f"{s['scatter']:.0%} {s['kind']} scatter: rms x{s['rms_ratio']:.3f}; band level change (mean [min, max] "
              f"over the seeds, dB): " + ", ".join(parts))
    return [bands, csv, png]
