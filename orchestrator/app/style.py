"""The one look of every railrough figure: fonts, sizes, grid, line widths, output.

Every PNG the package writes (a run's ``report.png``, ``profiles.png`` and
``spectra.png``, the paper figures ``fig1`` ... ``fig8``, ``decay.png``) is
drawn through :func:`pyplot`, which selects the non-interactive Agg backend and
installs :data:`STYLE`, and written by :func:`save_png`.  Figure code chooses
what to draw (data, colours, line styles that tell curves apart), never how
large or thick: figure sizes are the constants below, the ISO 3095 limit is
drawn with :data:`LIMIT`, an earlier state for comparison with
:data:`EARLIER`, an arrow that points at a feature with :data:`ARROW`.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["STYLE", "SINGLE", "DOUBLE", "WIDE", "PAGE", "DPI", "LIMIT", "EARLIER", "ARROW", "pyplot", "save_png",
           "wavelength_axis", "MAX_LABELS", "NOTE", "MARK", "OVER"]

#: matplotlib rcParams of every figure.
STYLE: dict[str, object] = {
    "font.family": ["DejaVu Sans"],
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 9.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "legend.fontsize": 8.0,
    "figure.titlesize": 11.0,
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.0,
    "lines.markersize": 3.5,
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.linewidth": 0.3,
    "grid.color": "0.7",
    "legend.framealpha": 0.85,
    "image.cmap": "viridis",
}
#: Figure sizes in inches: one panel; two panels stacked; two side by side; the A4 landscape page of a report.
SINGLE = (6.4, 4.6)
DOUBLE = (6.4, 7.6)
WIDE = (11.0, 4.5)
PAGE = (11.69, 8.27)
#: Resolution of the PNGs (dots per inch).
DPI = 120
#: Line of the ISO 3095 limit in every figure that shows it.
LIMIT = {"color": "tab:red", "linewidth": 1.8}
#: Line of an earlier state (the initial profile, spectrum or band levels) behind the current one.
EARLIER = {"color": "0.6", "linewidth": 0.8}
#: Arrow of an annotation that points at a feature (``arrowprops``), and its text.
ARROW = {"arrowstyle": "->", "linewidth": 0.8}
NOTE = {"fontsize": "x-small", "ha": "center"}
#: A line that marks a place on an axis (a resonance's wavenumber) among the results' lines.
MARK = {"color": "tab:red", "linewidth": 1.0, "linestyle": (0, (4, 2)), "zorder": 0}
#: A curve drawn again over another it equals (open markers, no line).
OVER = {"linestyle": "none", "marker": "o", "markersize": 4, "markerfacecolor": "none", "markevery": 3}


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend with :data:`STYLE` installed."""
    # matplotlib, loaded when a figure is drawn
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(STYLE)
    return plt


def save_png(fig, path: Path) -> Path:
    """Lay out, write at :data:`DPI` (to a temporary name, then renamed) and close ``fig``."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    fig.tight_layout()
    fig.savefig(tmp, dpi=DPI, format="png")
    pyplot().close(fig)
    os.replace(tmp, path)
    return path


#: The most labelled ticks of a wavelength axis: beyond, every other band is labelled (the R5 series of
#: nominal wavelengths, 63, 40, 25, 16, 10 ... cm), the others ticked.
MAX_LABELS = 14


def wavelength_axis(ax, wavelengths_cm, label: str = "one-third-octave band, nominal wavelength (cm)") -> None:
    """A logarithmic wavelength axis, long wavelengths left, ticked at the bands' nominal wavelengths.

    Parameters
    ----------
    ax : matplotlib Axes
    wavelengths_cm : sequence of float
        The nominal wavelengths of the bands shown [cm]; each is a tick, labelled as the standards
        name it (40, 31.5, ... 0.315), every other one when there are more than :data:`MAX_LABELS`.
    label : str
        The axis label (the harmonic spectrum of a report shares the band panel's axis).
    """
    # matplotlib, loaded when a figure is drawn
    from matplotlib.ticker import FixedLocator, NullFormatter

    ticks = sorted({float(v) for v in wavelengths_cm if v > 0}, reverse=True)
    step = 1 if len(ticks) <= MAX_LABELS else 2
    ax.set_xscale("log")
    ax.set_xticks(ticks[::step])
    ax.set_xticklabels([f"{v:g}" for v in ticks[::step]], rotation=0 if step > 1 else 90)
    ax.xaxis.set_minor_locator(FixedLocator([v for i, v in enumerate(ticks) if i % step]))
    ax.xaxis.set_minor_formatter(NullFormatter())
    if ticks:
        ax.set_xlim(ticks[0] * 1.12, ticks[-1] / 1.12)
    ax.set_xlabel(label)
