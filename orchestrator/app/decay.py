"""The vertical track decay rate of a scenario's track (``railrough decay``), without co-simulation.

Per one-third-octave band (100 Hz - 5 kHz): the decay rate of the rail's
least attenuated Bloch wave and the EN 15461 rate from transfer receptances
with the reference at mid-span (the standard) and above a sleeper, against
the ISO 3095:2013 lower limit (:mod:`railrough.components.track.decay`; method and
figures in docs/track.md): :func:`decay_rates`, then ``decay.csv``
(:func:`write_csv`), ``decay.png`` (:func:`plot`) and the printed table
(:func:`table`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railrough.components.track.decay import track_decay_rates
from railrough.components.track.model import TrackModel

from .paper.output import save_csv
from .style import LIMIT, SINGLE, pyplot, save_png

__all__ = ["COLUMNS", "decay_rates", "write_csv", "table", "plot"]

COLUMNS = ("frequency_Hz", "bloch_dB_per_m", "bloch_near_dB_per_m", "en15461_midspan_dB_per_m",
           "en15461_sleeper_dB_per_m", "iso3095_vertical_limit_dB_per_m", "far_drop_midspan_dB",
           "far_drop_sleeper_dB")


def decay_rates(params, points_per_band: int):
    """The decay rates of the track of ``params`` (:func:`railrough.components.track.decay.track_decay_rates`)."""
    return track_decay_rates(TrackModel.from_parameters(params), points_per_band=points_per_band)


def _columns(rates):
    return np.column_stack([rates.bands.nominal_Hz, rates.bloch_dB_per_m, rates.bloch_near_dB_per_m,
                            rates.en15461_midspan_dB_per_m, rates.en15461_sleeper_dB_per_m,
                            rates.iso3095_limit_dB_per_m, rates.far_drop_midspan_dB, rates.far_drop_sleeper_dB])


def write_csv(path: Path, rates) -> Path:
    """``decay.csv``: one row per band, the :data:`COLUMNS` (the limit NaN below 250 Hz)."""
    return save_csv(path, ",".join(COLUMNS), _columns(rates))


def table(rates) -> str:
    """The figures as a Markdown table (what the command prints)."""
    lines = ["| band (Hz) | Bloch (dB/m) | EN 15461, mid-span (dB/m) | EN 15461, above sleeper (dB/m) "
             "| ISO 3095 limit (dB/m) | meets the limit (Bloch / EN mid-span) |",
             "|---|---|---|---|---|---|"]
    for f, b, m, s, lim in zip(rates.bands.nominal_Hz, rates.bloch_dB_per_m, rates.en15461_midspan_dB_per_m,
                               rates.en15461_sleeper_dB_per_m, rates.iso3095_limit_dB_per_m):
        if math.isnan(lim):
            limit, meets = "-", "-"
        else:
            limit, meets = f"{lim:.2f}", f"{'yes' if b >= lim else 'no'} / {'yes' if m >= lim else 'no'}"
        lines.append(f"| {f:g} | {b:.2f} | {m:.2f} | {s:.2f} | {limit} | {meets} |")
    lines.append(f"EN 15461 floor 4.343/x_max = {rates.floor_dB_per_m:.3f} dB/m; "
                 f"{rates.points_per_band} frequencies per band")
    return "\n".join(lines)


def plot(path: Path, rates) -> Path:
    """``decay.png``: both decay rates per band and the ISO 3095 limit, log scale, bands equidistant."""
    plt = pyplot()
    x = np.arange(rates.bands.nominal_Hz.size)
    fig, ax = plt.subplots(figsize=SINGLE)
    ax.semilogy(x, rates.bloch_dB_per_m, "o-", color="k", label="least attenuated Bloch wave")
    ax.semilogy(x, rates.en15461_midspan_dB_per_m, "s--", color="tab:blue", mfc="none",
                label="EN 15461, reference at mid-span")
    ax.semilogy(x, rates.en15461_sleeper_dB_per_m, "^:", color="tab:green", mfc="none",
                label="EN 15461, reference above a sleeper")
    ax.stairs(rates.iso3095_limit_dB_per_m, np.arange(x.size + 1) - 0.5, baseline=None, **LIMIT,
              label="ISO 3095:2013 lower limit (vertical), per band")
    ax.axhline(rates.floor_dB_per_m, color="0.5", ls="-.", label="EN 15461 floor 4.343/x_max")
    ax.set_xticks(x)
    ax.set_xticklabels([f"{f:g}" for f in rates.bands.nominal_Hz], rotation=60)
    ax.set_xlabel("One-third-octave band centre frequency (Hz)")
    ax.set_ylabel("Vertical track decay rate (dB/m)")
    ax.set_ylim(0.05, 100.0)
    ax.legend(loc="upper right")
    ax.set_title("Vertical track decay rate")
    return save_png(fig, path)
