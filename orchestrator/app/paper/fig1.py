"""Fig. 1 of Sheng et al. (2006): vertical receptances of rail, wheel and contact spring.

The rail's point receptance above a sleeper and at mid-span (exact, by the
Floquet transfer-matrix method of :func:`railrough.components.track.receptance.rail_receptance`),
the wheel mass ``1/(M w^2)`` and the contact spring ``1/k_H``.

``fig1.csv``: ``frequency_Hz, rail_above_sleeper_m_N, rail_midspan_m_N,
wheel_m_N, contact_spring_m_N`` (magnitudes), 400 log-spaced frequencies
from 10 Hz to 3 kHz.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railrough.components.track.model import TrackModel
from railrough.components.track.receptance import contact_spring_receptance, rail_receptance, wheel_receptance

from ..style import SINGLE, pyplot, save_png
from .output import save_csv

DESCRIPTION = "vertical receptances: rail above a sleeper and at mid-span, wheel, contact spring"

COLUMNS = ("frequency_Hz", "rail_above_sleeper_m_N", "rail_midspan_m_N", "wheel_m_N",
           "contact_spring_m_N")


def compute(params, n: int = 400) -> np.ndarray:
    """Return the table of ``COLUMNS`` as an array of shape (n, 5)."""
    model = TrackModel.from_parameters(params)
    f = np.geomspace(10.0, 3000.0, n)
    w = 2 * np.pi * f
    return np.column_stack([
        f,
        np.abs(rail_receptance(model, w, 0.0)),
        np.abs(rail_receptance(model, w, 0.5 * model.spacing)),
        np.abs(wheel_receptance(params.wheel.mass_kg, w)),
        np.abs(contact_spring_receptance(params.contact.stiffness_N_m, w)),
    ])


def make(out_dir: Path, params) -> list[Path]:
    """Write ``fig1.csv`` and ``fig1.png`` into ``out_dir``."""
    plt = pyplot()

    table = compute(params)
    csv_path = save_csv(Path(out_dir) / "fig1.csv", ",".join(COLUMNS), table)
    fig, ax = plt.subplots(figsize=SINGLE)
    styles = [("-", "rail, above sleeper"), ("--", "rail, mid-span"), ("-.", "wheel"),
              (":", "contact spring")]
    for col, (ls, label) in enumerate(styles, start=1):
        ax.loglog(table[:, 0], table[:, col], ls, color="k", label=label)
    ax.set_xlabel("Frequency (Hz)")
    ax.set_ylabel("Receptance magnitude (m/N)")
    ax.set_xlim(10, 3000)
    ax.set_ylim(1e-11, 1e-6)
    ax.legend()
    ax.set_title("Vertical receptances (Table 1)")
    png = save_png(fig, Path(out_dir) / "fig1.png")
    return [csv_path, png]
