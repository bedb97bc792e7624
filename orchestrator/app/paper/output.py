"""CSV tables of the paper figures (their PNGs are drawn in the style of :mod:`railrough.orchestrator.app.style`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def save_csv(path: Path, header: str, rows) -> Path:
    """Write a numeric table (one array or a list of row blocks) with a header line.

    A note after the column names (``"a,b  # note"``) stays on the header line with its commas made
    semicolons, so that a CSV reader finds as many names as columns.
    """
    names, sep, note = header.partition("  # ")
    header = names + sep + note.replace(",", ";")
    table = np.vstack(rows) if isinstance(rows, list) else np.asarray(rows)
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.8e")
    return Path(path)
