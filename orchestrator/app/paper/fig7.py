"""Fig. 7 of Sheng et al. (2006): effect of the rail pad stiffness at 40 m/s.

One wheel, 100,000 passages from a smooth rail with pads of 3.5e8 and
0.7e8 N/m.  ``fig7a.csv``: ``pad_stiffness_N_m, x_m, roughness_m``;
``fig7b.csv``: ``pad_stiffness_N_m, wavenumber_rad_m, level_dB``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .growth import final_spectrum, grow, pinned_pinned_Hz
from ..style import DOUBLE, MARK, pyplot, save_png
from ..sweep_results import value_text
from .output import save_csv

DESCRIPTION = "rail pad stiffness 3.5e8 vs 0.7e8 N/m at 40 m/s: profile and spectrum after 100,000 passages"
PADS = (3.5e8, 0.7e8)
SPEED = 40.0


def make(out_dir: Path, params) -> list[Path]:
    plt = pyplot()

    rows_a, rows_b = [], []
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=DOUBLE)
    for kp, ls in zip(PADS, ("-", "--")):
        ds = grow(Path(out_dir) / "fig7_runs", f"pad_{kp:g}",
                  {"operation.speed_m_s": SPEED, "pad.stiffness_N_m": kp})
        x = ds["x"].values
        r = ds["roughness"].values[-1]
        k, lev = final_spectrum(ds)
        rows_a.append(np.column_stack([np.full(x.size, kp), x, r]))
        rows_b.append(np.column_stack([np.full(k.size, kp), k, lev]))
        label = value_text("pad.stiffness_N_m", kp)
        ax1.plot(x, r * 1e6, ls, color="k", label=label)
        ax2.semilogx(k, lev, ls, color="k", label=label)
    f_pp = pinned_pinned_Hz(params)
    k_pp = 2 * np.pi * f_pp / SPEED
    ax2.axvline(k_pp, **MARK, label=f"pinned-pinned {f_pp:.0f} Hz at {SPEED:g} m/s ({k_pp:.0f} rad/m)")
    pa = save_csv(Path(out_dir) / "fig7a.csv", "pad_stiffness_N_m,x_m,roughness_m", rows_a)
    pb = save_csv(Path(out_dir) / "fig7b.csv", "pad_stiffness_N_m,wavenumber_rad_m,level_dB", rows_b)
    ax1.set_xlabel("Position in the sleeper bay x (m)")
    ax1.set_ylabel("Roughness (µm)")
    ax1.set_xlim(0, params.sleeper.spacing_m)
    ax1.set_title("(a) Rail roughness after 100,000 passages at 40 m/s")
    ax2.set_xlabel("Wavenumber (rad/m)")
    ax2.set_ylabel("Roughness level (dB re 1 µm)")
    ax2.set_title("(b) Spectrum")
    for ax in (ax1, ax2):
        ax.legend()
    png = save_png(fig, Path(out_dir) / "fig7.png")
    return [pa, pb, png]
