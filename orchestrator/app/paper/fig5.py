"""Fig. 5 of Sheng et al. (2006): roughness growth from a smooth rail at 20 and 40 m/s.

One wheel, Table 1, Carter contact, 100,000 passages in blocks of 10,000
(co-simulation, in-process slaves).  ``fig5.csv``: ``speed_m_s, passages,
x_m, roughness_m`` (mean wear removed) after every block; ``fig5.png`` with
the smooth-rail dynamic force of Fig. 2(b) for comparison (own scale).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railrough.components.track.interaction import WheelTrackInteraction

from ..style import DOUBLE, pyplot, save_png
from .growth import grow
from .output import save_csv

DESCRIPTION = "roughness growth from a smooth rail at 20 and 40 m/s, profile after every 10,000 passages"
SPEEDS = (20.0, 40.0)


def make(out_dir: Path, params) -> list[Path]:
    plt = pyplot()

    rows, runs = [], {}
    for c in SPEEDS:
        ds = grow(Path(out_dir) / "fig5_runs", f"speed_{c:g}", {"operation.speed_m_s": c})
        runs[c] = ds
        x = ds["x"].values
        for k in range(1, ds.sizes["block"]):
            rows.append(np.column_stack([np.full(x.size, c), np.full(x.size, ds["passages"].values[k]),
                                         x, ds["roughness"].values[k]]))
    csv = save_csv(Path(out_dir) / "fig5.csv", "speed_m_s,passages,x_m,roughness_m", rows)
    fig, axes = plt.subplots(2, 1, figsize=DOUBLE)
    for ax, (c, ds), tag in zip(axes, runs.items(), "ab"):
        x = ds["x"].values
        for k in range(1, ds.sizes["block"]):
            ax.plot(x, ds["roughness"].values[k] * 1e6, "-", color="k")
        force = WheelTrackInteraction(params, speed=c).solve(None).force[0]
        dyn = force - force.mean()
        scale = np.abs(ds["roughness"].values[-1]).max() / np.abs(dyn).max() * 1e6
        ax.plot(x, dyn * scale, "--", color="0.4", label="normal load (not to scale)")
        ax.set_xlabel("Position in the sleeper bay x (m)")
        ax.set_ylabel("Roughness (µm)")
        ax.set_xlim(0, params.sleeper.spacing_m)
        ax.legend(loc="lower right")
        ax.set_title(f"({tag}) {c:g} m/s: profile after each 10,000 passages")
    png = save_png(fig, Path(out_dir) / "fig5.png")
    return [csv, png]
