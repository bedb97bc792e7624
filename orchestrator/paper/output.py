"""Files of the paper figures: CSV tables and PNGs (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: Path) -> Path:
    """Lay out, write at 120 dpi and close ``fig``."""
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    pyplot().close(fig)
    return Path(path)


def save_csv(path: Path, header: str, rows) -> Path:
    """Write a numeric table (one array or a list of row blocks) with a header line."""
    table = np.vstack(rows) if isinstance(rows, list) else np.asarray(rows)
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.8e")
    return Path(path)
