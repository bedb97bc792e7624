"""Fig. 6 of Sheng et al. (2006): roughness spectrum after 100,000 passages at 20-80 m/s.

One wheel, Table 1, from a smooth rail.  ``fig6.csv``: ``speed_m_s,
wavenumber_rad_m, level_dB`` (20 lg(|r_n| / 1 um) per harmonic of the bay);
in ``fig6.png`` each speed has its colour, and an arrow of its colour, named
with its speed, marks ``2 pi f_pp / c``, the wavenumber of the first
pinned-pinned frequency ``f_pp`` of the track's mid-span receptance at that
speed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .growth import final_spectrum, grow, pinned_pinned_Hz
from ..style import ARROW, NOTE, SINGLE, pyplot, save_png
from .output import save_csv

DESCRIPTION = "roughness spectra after 100,000 passages from a smooth rail at 20, 40, 60, 80 m/s"
SPEEDS = (20.0, 40.0, 60.0, 80.0)


def make(out_dir: Path, params) -> list[Path]:
    plt = pyplot()

    rows = []
    fig, ax = plt.subplots(figsize=SINGLE)
    f_pp = pinned_pinned_Hz(params)
    styles = dict(zip(SPEEDS, ("-", "--", "-.", ":")))
    for i, c in enumerate(SPEEDS):
        ds = grow(Path(out_dir) / "fig6_runs", f"speed_{c:g}", {"operation.speed_m_s": c})
        k, lev = final_spectrum(ds)
        rows.append(np.column_stack([np.full(k.size, c), k, lev]))
        color = f"C{i}"
        ax.semilogx(k, lev, styles[c], color=color, label=f"{c:g} m/s")
        k_pp = 2 * np.pi * f_pp / c
        y = np.interp(k_pp, k, lev)
        ax.annotate(f"{c:g} m/s", xy=(k_pp, y), xytext=(k_pp, y + 14 + 5 * (i % 2)), color=color, **NOTE,
                    arrowprops={**ARROW, "color": color})
    csv = save_csv(Path(out_dir) / "fig6.csv", "speed_m_s,wavenumber_rad_m,level_dB", rows)
    ax.set_xlabel("Wavenumber (rad/m)")
    ax.set_ylabel("Roughness level (dB re 1 µm)")
    ax.legend()
    ax.set_title(f"After 100,000 passages; arrows: pinned-pinned ({f_pp:.0f} Hz) at each speed")
    png = save_png(fig, Path(out_dir) / "fig6.png")
    return [csv, png]
