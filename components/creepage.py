"""Per-wheel creepage schedules over passages.

The wear of a passage depends on the longitudinal creepage ``xi``, the lateral
creepage ``eta`` and the spin ``phi`` [1/m] of each wheel (Kalker's symbols;
Sheng et al. 2006, Sec. 3).  In the paper they are constants of the scenario
(Table 1).  A schedule lets them change with the passage count (e.g. from a
vehicle-dynamics simulation): a table of rows ``passages, xi_1.., eta_1..,
phi_1..`` held piecewise constant ("previous": the row with the largest
``passages <= t``) or linearly interpolated, constant beyond the ends.

CSV layout (header required, ``#`` comments allowed)::

    passages,creepage_long[1],creepage_lat[1],spin[1],creepage_long[2],...
    0,0.001,0,0
    50000,0.002,0,0
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = ["CreepageSchedule"]

_KINDS = ("creepage_long", "creepage_lat", "spin")


class CreepageSchedule:
    """Creepages of ``W`` wheels as a function of the passage count.

    Parameters
    ----------
    passages : (R,) array
        Strictly increasing passage counts of the rows.
    creepage_long, creepage_lat, spin : (R, W) arrays
        Values of each row and wheel (spin in 1/m).
    interpolation : {"previous", "linear"}
    """

    def __init__(self, passages, creepage_long, creepage_lat, spin, interpolation: str = "previous"):
        t = np.atleast_1d(np.asarray(passages, dtype=float))
        tables = [np.asarray(a, dtype=float) for a in (creepage_long, creepage_lat, spin)]
        tables = [a.reshape(t.size, -1) if a.ndim < 2 else a for a in tables]
        wheels = tables[0].shape[1]
        for name, a in zip(_KINDS, tables):
            if a.shape != (t.size, wheels):
                raise ValueError(f"{name}: shape {a.shape}, expected ({t.size}, {wheels})")
            bad = np.argwhere(~np.isfinite(a))
            if bad.size:
                r, w = bad[0]
                raise ValueError(f"{name}[{w + 1}] at row {r + 1} = {float(a[r, w])!r} is not finite")
        if t.size == 0 or np.any(~np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
            raise ValueError("passages: must be finite and strictly increasing")
        if interpolation not in ("previous", "linear"):
            raise ValueError(f"interpolation = {interpolation!r}: must be 'previous' or 'linear'")
        self.passages = t
        self.tables = dict(zip(_KINDS, tables))
        self.interpolation = interpolation
        self.wheels = wheels

    @classmethod
    def constant(cls, wheels: int, creepage_long: float | Sequence[float],
                 creepage_lat: float | Sequence[float], spin: float | Sequence[float]) -> "CreepageSchedule":
        """The same values at every passage (scalars apply to all wheels)."""
        row = [np.broadcast_to(np.asarray(v, dtype=float), (wheels,)).reshape(1, wheels)
               for v in (creepage_long, creepage_lat, spin)]
        return cls([0.0], *row)

    @classmethod
    def from_csv(cls, path: str | Path, wheels: int, interpolation: str = "previous") -> "CreepageSchedule":
        """Read a schedule table (module notes give the layout)."""
        text = Path(path).read_text()
        rows = [r for r in csv.reader(io.StringIO(text)) if r and not r[0].lstrip().startswith("#")]
        if len(rows) < 2:
            raise ValueError(f"{path}: needs a header and at least one row")
        header = [h.strip() for h in rows[0]]
        try:
            data = np.array([[float(c) for c in r] for r in rows[1:]])
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc
        col = {h: i for i, h in enumerate(header)}
        if "passages" not in col:
            raise ValueError(f"{path}: missing column 'passages'")
        tables = []
        for kind in _KINDS:
            cols = []
            for w in range(1, wheels + 1):
                name = f"{kind}[{w}]"
                if name not in col:
                    raise ValueError(f"{path}: missing column {name!r}")
                cols.append(data[:, col[name]])
            tables.append(np.column_stack(cols))
        return cls(data[:, col["passages"]], *tables, interpolation=interpolation)

    def at(self, passages: float) -> dict[str, np.ndarray]:
        """The creepages (each shape (W,)) at passage count ``passages``."""
        t = float(passages)
        out = {}
        if self.interpolation == "previous" or self.passages.size == 1:
            i = max(int(np.searchsorted(self.passages, t, side="right")) - 1, 0)
            for k, a in self.tables.items():
                out[k] = a[i].copy()
        else:
            for k, a in self.tables.items():
                out[k] = np.array([np.interp(t, self.passages, a[:, w]) for w in range(self.wheels)])
        return out
