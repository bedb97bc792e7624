"""The vehicles over the passages: speed, wheel loads and creepages of each block.

In the paper every passage is the same vehicle: one speed, the static load of
Table 1 and a constant longitudinal creepage (Sheng et al., J. Sound Vib. 293
(2006) Secs. 3-4).  A real line carries many trains, and the spread of speeds
blurs frequency-fixed corrugation.  A block of passages here runs one
:class:`Vehicle` (the speed ``c``, the static load ``W_w`` of each wheel and
Kalker's creepages ``xi_w``, ``eta_w``, ``phi_w``), chosen by

:class:`Timetable`
    a table over the passage count (CSV), held piecewise constant
    (``previous``: the row with the largest ``passages <= t``) or linearly
    interpolated, constant beyond its ends.  Columns, any subset after
    ``passages``: ``speed_m_s``, ``static_load_N[w]``, ``creepage_long[w]``,
    ``creepage_lat[w]``, ``spin[w]``; a missing column keeps the constant
    vehicle's value::

        passages,speed_m_s,creepage_long[1]
        0,40,0.001
        50000,30,0.002

:class:`TrafficMix`
    vehicle types with their shares of the passages.  Each block runs the type
    furthest behind its share (the largest ``share_k t - done_k``, ``t`` the
    passages so far, ``done_k`` those of type ``k``; ties to the first), so
    that the passages of every type follow its share, to within one block.  In
    the linear regime of growth (wear independent of the small roughness) the
    profile is then the share-weighted mean of the single-type profiles, the
    closer the smaller the blocks.
"""

from __future__ import annotations

import math
from dataclasses import make_dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..config import parameter_table as table
from ..config import signal_table as signals
from ..config.tables import TableError, read_timetable

__all__ = ["Vehicle", "Timetable", "TrafficMix", "FIELDS", "mix_from_entries"]

#: The vehicle's per-block quantities of the signal table: name -> (declaration of the range, per wheel).
FIELDS = {s.name: (s.declaration, s.per_wheel) for s in signals.vehicle_signals()}


class _VehicleBase:
    """Methods of :class:`Vehicle` (its fields are the vehicle's per-block quantities of the signal table)."""

    @classmethod
    def of(cls, wheels: int, **values: Any) -> "Vehicle":
        """A checked vehicle; per-wheel values may be given as one scalar for all wheels.

        Raises
        ------
        ValueError
            Naming the quantity (and wheel) outside the range of its declaration.
        """
        problems, out = [], {}
        for name, (key, per_wheel) in FIELDS.items():
            if name not in values:
                raise ValueError(f"vehicle: missing {name}")
            decl = table.by_key(key)
            if per_wheel:
                arr = np.atleast_1d(np.asarray(values[name], dtype=float))
                if arr.size not in (1, wheels) or arr.ndim != 1:
                    problems.append(f"{name}: {arr.size} values for {wheels} wheel(s)")
                    continue
                arr = np.broadcast_to(arr, (wheels,)).copy()
                for w, v in enumerate(arr):
                    problems += decl.check(float(v), label=f"{name}[{w + 1}]")
                out[name] = arr
            else:
                problems += decl.check(float(values[name]), label=name)
                out[name] = float(values[name])
        if problems:
            raise ValueError("; ".join(problems))
        return cls(**out)

    def as_dict(self) -> dict[str, Any]:
        return {name: (getattr(self, name).tolist() if per_wheel else getattr(self, name))
                for name, (_, per_wheel) in FIELDS.items()}


#: What one block of passages runs with (``W`` wheels): a field per quantity of :data:`FIELDS`, a float or
#: an ndarray (W,) per wheel (spin in 1/m).
Vehicle = make_dataclass("Vehicle", [(name, np.ndarray if per_wheel else float)
                                     for name, (_, per_wheel) in FIELDS.items()],
                         bases=(_VehicleBase,), frozen=True)
Vehicle.__module__ = __name__
Vehicle.__doc__ = ("What one block of passages runs with: the vehicle's per-block quantities of the signal "
                   "table (railrough.components.config.signal_table.vehicle_signals), per wheel where they are.")


class Timetable:
    """Vehicles over the passage count, from rows (see the module notes).

    Parameters
    ----------
    passages : (R,) array
        Strictly increasing passage counts of the rows.
    columns : mapping name -> (R,) array or (R, W) array
        Any of :data:`FIELDS` (per-wheel ones with W columns).
    base : Vehicle
        The values of the columns not given.
    interpolation : {"previous", "linear"}
    """

    def __init__(self, passages, columns: Mapping[str, Any], base: Vehicle, interpolation: str = "previous"):
        t = np.atleast_1d(np.asarray(passages, dtype=float))
        if t.size == 0 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
            raise ValueError("passages: must be finite and strictly increasing")
        if interpolation not in ("previous", "linear"):
            raise ValueError(f"interpolation = {interpolation!r}: must be 'previous' or 'linear'")
        wheels = base.static_load_N.size
        self.columns = {}
        for name, values in columns.items():
            if name not in FIELDS:
                raise ValueError(f"column {name!r}: not one of {', '.join(FIELDS)}")
            arr = np.asarray(values, dtype=float)
            shape = (t.size, wheels) if FIELDS[name][1] else (t.size,)
            if arr.shape != shape:
                raise ValueError(f"{name}: shape {arr.shape}, expected {shape}")
            self.columns[name] = arr
        self.passages, self.base, self.interpolation = t, base, interpolation
        self.rows = []  # every row a valid vehicle, checked once
        for row in range(t.size):
            values = base.as_dict()
            values.update({k: v[row] for k, v in self.columns.items()})
            try:
                self.rows.append(Vehicle.of(wheels, **values))
            except ValueError as exc:
                raise ValueError(f"row {row + 1} (passages {t[row]:g}): {exc}") from None

    @classmethod
    def from_csv(cls, path: str | Path, base: Vehicle, interpolation: str = "previous") -> "Timetable":
        """Read a timetable CSV (header required; ``#`` comments allowed; module notes give the columns).

        Raises
        ------
        ValueError
            Naming the file and the row or column that is wrong.
        """
        path = Path(path)
        wheels = base.static_load_N.size
        checked = read_timetable(path, wheels)
        header, data = checked.header, checked.data
        col = {h: i for i, h in enumerate(header)}
        columns = {}
        for name, (_, per_wheel) in FIELDS.items():
            names = [f"{name}[{w}]" for w in range(1, wheels + 1)] if per_wheel else [name]
            if names[0] in col:
                columns[name] = (np.column_stack([data[:, col[n]] for n in names]) if per_wheel
                                 else data[:, col[name]])
        try:
            return cls(data[:, 0], columns, base, interpolation)
        except ValueError as exc:
            raise TableError(path, str(exc)) from None

    def at(self, passages: float) -> Vehicle:
        """The vehicle of the block starting at passage count ``passages``."""
        t = float(passages)
        if self.interpolation == "previous" or self.passages.size == 1:
            return self.rows[max(int(np.searchsorted(self.passages, t, side="right")) - 1, 0)]
        values = self.base.as_dict()
        for name, arr in self.columns.items():
            if arr.ndim == 1:
                values[name] = float(np.interp(t, self.passages, arr))
            else:
                values[name] = np.array([np.interp(t, self.passages, arr[:, w]) for w in range(arr.shape[1])])
        return Vehicle.of(self.base.static_load_N.size, **values)


class TrafficMix:
    """Vehicle types with shares of the passages (see the module notes).

    Parameters
    ----------
    vehicles : sequence of Vehicle
    shares : sequence of float
        Positive, summing to 1.
    done : sequence of float, optional
        Passages already run by each type (a resumed state).
    """

    def __init__(self, vehicles: Sequence[Vehicle], shares: Sequence[float], done: Sequence[float] | None = None):
        shares = [float(s) for s in shares]
        if not vehicles or len(vehicles) != len(shares):
            raise ValueError("traffic mix: one share per vehicle type, at least one type")
        if not all(math.isfinite(s) and s > 0.0 for s in shares) or abs(sum(shares) - 1.0) > 1e-9:
            raise ValueError(f"traffic mix: shares {shares} must be > 0 and sum to 1")
        self.vehicles, self.shares = list(vehicles), shares
        self.done = [0.0] * len(shares) if done is None else [float(d) for d in done]

    def choose(self) -> int:
        """The type of the next block: the one furthest behind its share."""
        t = sum(self.done)
        deficits = [s * t - d for s, d in zip(self.shares, self.done)]
        return max(range(len(deficits)), key=lambda k: (deficits[k], -k))

    def current(self) -> Vehicle:
        return self.vehicles[self.choose()]

    def advance(self, passages: float) -> None:
        """The block of ``passages`` passages runs the chosen type."""
        self.done[self.choose()] += float(passages)


def mix_from_entries(entries: Sequence[Mapping[str, Any]], base: Vehicle) -> TrafficMix:
    """A :class:`TrafficMix` from the tables of a scenario's ``run.traffic.mix``.

    Each entry holds ``share`` and any of the fields (:data:`FIELDS`: per-wheel
    values as one scalar or one per wheel); the rest are ``base``'s.
    """
    wheels = base.static_load_N.size
    vehicles, shares = [], []
    for i, entry in enumerate(entries, start=1):
        values = base.as_dict()
        for key, value in entry.items():
            if key in ("share", "name"):
                continue
            if key not in FIELDS:
                raise ValueError(f"traffic mix entry {i}: unknown key {key!r}")
            values[key] = value
        try:
            vehicles.append(Vehicle.of(wheels, **values))
        except ValueError as exc:
            raise ValueError(f"traffic mix entry {i}: {exc}") from None
        shares.append(entry.get("share", math.nan))
    return TrafficMix(vehicles, shares)
