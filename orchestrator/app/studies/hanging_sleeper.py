"""A sleeper that hangs: what one soft support in ten does to the forces and to the roughness growth.

Real sleepers lose their ballast (voids, hanging sleepers): the sleeper then hangs from the rail pad, its mass on
the pad, nothing under it.  The study takes a cell of ``BAYS`` equal bays (Table 1's, 0.6 m;
:class:`~railrough.components.config.cell.Cell`) whose first support is on Table 1's ballast (the single bay repeated),
on ballast ten times softer (``VOIDED``), or hanging (ballast factor 0), and grows the roughness from a smooth
rail: one wheel at 40 m/s, 100,000 passages in blocks of 10,000, Carter, wavelengths down to ``MIN_WAVELENGTH_M``
(3 cm; about 11 s for each cell's moving loads, ``docs/track.md``).

It compares, with the track on its ballast, the contact force on the smooth rail (its peak-to-peak over each bay),
the roughness rms over each bay after the passages, and the one-third-octave band levels over the cell (NaN on
ballast where the bay holds no harmonic: the single bay's bands).  Files:
``hanging_sleeper_bays.csv`` (``case, bay, force_ptp_N, rms_um``; bay 1 starts at the varied support, case 0 on
ballast, 1 voided, 2 hanging), ``hanging_sleeper_bands.csv`` (``case, wavelength_cm, level_dB``) and
``hanging_sleeper.png``; the command prints the figures.  The operators are kept in the study folder's cache.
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

DESCRIPTION = ("one sleeper in ten on soft ballast or hanging: the contact force bay by bay and the roughness "
               "growth against the track on its ballast")
BAYS = 10
SPEED_M_S = 40.0
PASSAGES = 100_000
BLOCKS = 10
MIN_WAVELENGTH_M = 0.03
VOIDED = 0.1
#: case -> ballast factor of the first support (1: the track's own).
CASES = {"on ballast": 1.0, "voided": VOIDED, "hanging": 0.0}


def cell_for(ballast: float, bays: int, spacing: float):
    """The cell of a case: equal bays, the first support on ``ballast`` times the track's ballast."""
    return Cell.uniform(bays, spacing) if ballast == 1.0 else Cell(
        (spacing,) * bays, (), (ballast,) + (1.0,) * (bays - 1))


def _per_bay(values: np.ndarray, bays: int) -> np.ndarray:
    return values.reshape(bays, -1)


def compute(out_dir: Path, params, bays: int = BAYS, min_wavelength_m: float = MIN_WAVELENGTH_M,
            passages: float = PASSAGES, blocks: int = BLOCKS) -> dict[str, Any]:
    p = loop.one_wheel(params, SPEED_M_S, min_wavelength_m)
    cache = OperatorCache(Path(out_dir) / "hanging_sleeper_runs" / "operators")
    L = p.sleeper.spacing_m
    out = {}
    for i, (case, ballast) in enumerate(CASES.items(), start=1):
        with phase(f"case {i} of {len(CASES)}, {case}: the cell's moving loads and {passages:,.0f} passages"):
            sim = WheelTrackInteraction(p, cell=cell_for(ballast, bays, L), cache=cache)
            force = sim.solve(np.zeros(sim.N)).force[0]
            r = loop.grow(p, sim, passages, blocks)
        cm, level = loop.cell_levels(r, bays, L, equal=ballast == 1.0)
        out[case] = {"force_ptp": np.ptp(_per_bay(force, bays), axis=1),
                     "rms_bay": np.sqrt(np.mean(_per_bay(r, bays) ** 2, axis=1)), "rms": rms(r),
                     "cm": cm, "level": level}
    return {"cases": out, "bays": bays, "min_wavelength_m": min_wavelength_m}


#: The bands printed: the cell's period and half of it, two bands longer than a bay, the sleeper-passing
#: wavelength and its harmonics, and the band of the first pinned-pinned frequency at 40 m/s (3.7 cm).
REPORTED_CM = (630.0, 315.0, 100.0, 80.0, 63.0, 31.5, 20.0, 4.0)


def make(out_dir: Path, params, settings: dict[str, Any] | None = None, **kwargs) -> list[Path]:
    """The study's files (module notes).  ``params`` holds a scenario's physics; its ``settings`` are not used:
    the study sets its own runs."""
    r = compute(out_dir, loop.paper_contact(params, settings), **kwargs)
    out, cases, n = Path(out_dir), r["cases"], r["bays"]
    index = {case: i for i, case in enumerate(CASES)}
    bays = save_csv(out / "hanging_sleeper_bays.csv", "case,bay,force_ptp_N,rms_um  # case: 0 on ballast, 1 voided, "
                    "2 hanging; bay 1 starts at the varied support",
                    [np.column_stack([np.full(n, index[c]), np.arange(1, n + 1), v["force_ptp"], v["rms_bay"] * 1e6])
                     for c, v in cases.items()])
    bands = save_csv(out / "hanging_sleeper_bands.csv", "case,wavelength_cm,level_dB  # case: 0 on ballast, 1 voided, "
                     "2 hanging", [np.column_stack([np.full(v["cm"].size, index[c]), v["cm"], v["level"]])
                                   for c, v in cases.items()])
    plt = pyplot()
    fig, (a_bays, a_bands) = plt.subplots(1, 2, figsize=WIDE)
    for i, (case, v) in enumerate(cases.items()):
        a_bays.plot(np.arange(1, n + 1), v["rms_bay"] * 1e6, "o-", color=f"C{i}" if i else "k", label=case)
        shown = v["cm"] >= 100.0 * r["min_wavelength_m"]
        a_bands.plot(v["cm"][shown], v["level"][shown], "o-", ms=3, color=f"C{i}" if i else "k", label=case)
    a_bays.set_xlabel("bay (1: from the varied support)")
    a_bays.set_ylabel("rms roughness over the bay (µm)")
    a_bays.set_title(f"{PASSAGES:,} passages at {SPEED_M_S:g} m/s, {n}-bay cell", fontsize="small")
    wavelength_axis(a_bands, cases["on ballast"]["cm"][cases["on ballast"]["cm"] >= 100.0 * r["min_wavelength_m"]])
    a_bands.set_ylabel("band level re 1 µm (dB)")
    for ax in (a_bays, a_bands):
        ax.legend(fontsize="x-small")
    png = save_png(fig, out / "hanging_sleeper.png")
    ref = cases["on ballast"]
    for case, v in cases.items():
        at = [loop.band_at(v["cm"], v["level"], c) for c in REPORTED_CM]
        levels = ", ".join(f"{c:g} cm " + (f"{x:+.1f}" if np.isfinite(x) else "none") for c, x in zip(REPORTED_CM, at))
        print(f"{case}: force peak-to-peak {v['force_ptp'][0]:.0f} N in bay 1, {np.median(v['force_ptp'][1:]):.0f} N "
              f"(median) in the others; rms x{v['rms'] / ref['rms']:.2f} of on ballast, bay 1 {v['rms_bay'][0] * 1e6:.3f}"
              f" um, bay {n} {v['rms_bay'][-1] * 1e6:.3f} um, the others {np.median(v['rms_bay'][1:-1]) * 1e6:.3f} um "
              f"(median); band levels {levels} dB")
    return [bays, bands, png]
