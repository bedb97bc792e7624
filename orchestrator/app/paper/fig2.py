"""Fig. 2 of Sheng et al. (2006): wheel/rail force on a smooth rail at 20, 40 and 80 m/s.

One wheel on the periodically supported rail (Table 1), parametric excitation
only, by the harmonic balance of :class:`railrough.components.track.interaction.WheelTrackInteraction`.

``fig2a.csv``: ``speed_m_s, frequency_Hz, force_amplitude_N``, one row per
harmonic ``n >= 1`` of the sleeper-passing frequency up to 3 kHz, with the
force ``W + sum_n A_n cos(n w_s t + phi_n)`` and ``A_n`` the amplitude.
``fig2b.csv``: ``speed_m_s, x_m, dynamic_force_N`` (force minus static
load) at the grid positions of one bay (x = 0 and 0.6 m above sleepers).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railrough.components.track.interaction import WheelTrackInteraction

from ..style import DOUBLE, pyplot, save_png
from .output import save_csv

DESCRIPTION = "wheel/rail force on a smooth rail at 20, 40, 80 m/s: (a) spectrum, (b) over one bay"

SPEEDS_M_S = (20.0, 40.0, 80.0)
F_MAX_HZ = 3000.0


def compute(params, speeds=SPEEDS_M_S):
    """Return ``{speed: InteractionResult}`` for a single wheel on a smooth rail."""
    single = params.replace(**{"operation.wheel_offsets_m": [0.0]})
    return {c: WheelTrackInteraction(single, speed=c).solve(None) for c in speeds}


def tables(results):
    """Rows of ``fig2a.csv`` and ``fig2b.csv`` as arrays."""
    a_rows, b_rows = [], []
    for c, res in results.items():
        M = (res.harmonics.shape[1] - 1) // 2
        f = res.frequency_Hz[M + 1:]
        amp = res.amplitudes()[0]
        keep = f <= F_MAX_HZ
        a_rows.append(np.column_stack([np.full(keep.sum(), c), f[keep], amp[keep]]))
        b_rows.append(np.column_stack([np.full(res.x.size, c), res.x,
                                       res.force[0] - res.harmonics[0, M].real]))
    return np.vstack(a_rows), np.vstack(b_rows)


def make(out_dir: Path, params) -> list[Path]:
    """Write ``fig2a.csv``, ``fig2b.csv`` and ``fig2.png`` into ``out_dir``."""
    plt = pyplot()

    results = compute(params)
    ta, tb = tables(results)
    pa = save_csv(Path(out_dir) / "fig2a.csv", "speed_m_s,frequency_Hz,force_amplitude_N", ta)
    pb = save_csv(Path(out_dir) / "fig2b.csv", "speed_m_s,x_m,dynamic_force_N", tb)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=DOUBLE)
    styles = {20.0: "-", 40.0: "--", 80.0: "-."}
    for c in results:
        sa = ta[ta[:, 0] == c]
        sb = tb[tb[:, 0] == c]
        ls = styles.get(c, "-")
        ax1.loglog(sa[:, 1], sa[:, 2], ls, marker=".", color="k", label=f"{c:g} m/s")
        ax2.plot(sb[:, 1], sb[:, 2] / 1e3, ls, color="k", label=f"{c:g} m/s")
    ax1.set_xlabel("Frequency (Hz)")
    ax1.set_ylabel("Force amplitude (N)")
    ax1.set_xlim(10, F_MAX_HZ)
    ax1.legend()
    ax1.set_title("(a) Spectrum (harmonics of the sleeper-passing frequency)")
    ax2.set_xlabel("Position in the sleeper bay x (m)")
    ax2.set_ylabel("Dynamic force (kN)")
    ax2.set_xlim(0, params.sleeper.spacing_m)
    ax2.legend()
    ax2.set_title("(b) Position history (sleepers at 0 and 0.6 m)")
    png = save_png(fig, Path(out_dir) / "fig2.png")
    return [pa, pb, png]
