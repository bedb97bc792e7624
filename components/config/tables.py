"""Numeric CSV tables that users give: initial profiles and timetables, read and checked strictly.

Every problem is a :class:`TableError` (a :class:`ValueError`) whose message
starts with the file's path and names the line (and column) that is wrong:
not text, rows of unequal length, a value that is not a number, a value that
is NaN or infinite, a value outside its declared range, a profile that does
not fit the grid, a timetable whose columns or passages are wrong.  Lines
starting with ``#`` are comments; a first line that is not numeric is a
header.

The checks of a file's content are here, once: the scenario check
(:func:`railrough.components.config.scenario.load_scenario`, so ``railrough
validate`` and every command before any work) and the FMUs that read the
files (:func:`railrough.components.roughness.profile_from_csv`,
:meth:`railrough.components.vehicle.traffic.Timetable.from_csv`) call the same
readers.  Pure Python (no numpy): the scenario check of the light commands
reads the files too.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ...errors import RailroughError
from . import parameter_table as table
from . import signal_table as signals

__all__ = ["TableError", "NumericTable", "read_numeric_table", "read_profile", "read_timetable",
           "timetable_columns"]


class TableError(RailroughError, ValueError):
    """A table file that cannot be used: ``path``, and ``problem`` (where in the file and what is wrong)."""

    def __init__(self, path: str | Path, problem: str):
        self.path, self.problem = Path(path), problem
        super().__init__(f"{table.shown(path)}: {problem}")


class NumericTable:
    """``header`` (None if the file has none), ``rows`` (lists of finite floats) and ``lines`` (the line of each
    row in the file); ``data`` is the rows as a numpy array (rows x columns)."""

    def __init__(self, header: list[str] | None, rows: list[list[float]], lines: list[int]):
        self.header, self.rows, self.lines = header, rows, lines

    @property
    def data(self):
        import numpy as np  # for the values only: the scenario check reads a table's text without numpy

        return np.array(self.rows, dtype=float).reshape(len(self.rows), -1)

    def column(self, j: int) -> list[float]:
        return [row[j] for row in self.rows]


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_numeric_table(path: str | Path, header: bool | None = None) -> NumericTable:
    """Read a table of finite numbers (module notes).

    Parameters
    ----------
    path : path
    header : bool, optional
        True: the first line is a header; False: none; None: a first line
        that is not numeric is one.

    Raises
    ------
    TableError
        Naming the file and the line.
    """
    path = Path(path)

    def fail(problem: str) -> TableError:
        return TableError(path, problem)

    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise fail("not a text file (UTF-8)") from None
    except OSError as exc:
        raise fail(f"cannot be read: {exc.strerror or exc}") from None
    reader = csv.reader(io.StringIO(text))
    lines = []
    try:
        for row in reader:
            if row and any(c.strip() for c in row) and not row[0].lstrip().startswith("#"):
                lines.append((reader.line_num, row))
    except csv.Error as exc:
        raise fail(f"line {reader.line_num}: not CSV ({exc})") from None
    names = None
    if lines and (header or (header is None and any(_number(c) is None for c in lines[0][1]))):
        names = [c.strip() for c in lines[0][1]]
        lines = lines[1:]
    if not lines:
        raise fail("no data rows")
    width = len(names) if names else len(lines[0][1])
    rows = []
    for i, row in lines:
        if len(row) != width:
            raise fail(f"line {i} has {len(row)} values, expected {width}")
        values = []
        for j, cell in enumerate(row, start=1):
            v = _number(cell)
            if v is None:
                raise fail(f"line {i}, column {j}: {cell.strip()!r} is not a number")
            if not math.isfinite(v):
                raise fail(f"line {i}, column {j}: {cell.strip()!r} is not finite")
            values.append(v)
        rows.append(values)
    return NumericTable(names, rows, [i for i, _ in lines])


def _num(v: float) -> str:
    return f"{v:g}" if float(f"{v:g}") == v else repr(v)


def read_profile(path: str | Path, points: int, length_m: float) -> NumericTable:
    """A checked initial profile for a grid of ``points`` points over ``length_m``.

    One column (``roughness_m``, exactly ``points`` heights at ``x_i = i L / N``)
    or two (``x_m, roughness_m``: positions increasing strictly inside
    ``[0, L)``); every height within ``+-`` the roughness bound of the signal
    table (:data:`~railrough.components.config.signal_table.MAX_HEIGHT_M`).

    Raises
    ------
    TableError
        Naming the file, and the line and column where there is one.
    """
    data = read_numeric_table(path)
    path = Path(path)
    columns = len(data.rows[0])
    if columns not in (1, 2):
        raise TableError(path, f"{columns} columns, expected 1 (roughness_m) or 2 (x_m, roughness_m)")
    bound = signals.MAX_HEIGHT_M
    for line, row in zip(data.lines, data.rows):
        if abs(row[-1]) > bound:
            raise TableError(path, f"line {line}, column {columns}: height {_num(row[-1])} m outside the allowed "
                                   f"range [-{bound:g}, {bound:g}] m (heights in metres)")
    if columns == 1:
        if len(data.rows) != points:
            raise TableError(path, f"{len(data.rows)} heights, the grid has {points} points "
                                   "(numerics.grid_points): give one height per grid point, or two columns "
                                   "x_m, roughness_m")
        return data
    before = None
    for line, (x, _) in zip(data.lines, data.rows):
        if not 0.0 <= x < length_m:
            raise TableError(path, f"line {line}, column 1: position {_num(x)} m outside the bay [0, {length_m:g}) m "
                                   "(sleeper.spacing_m)")
        if before is not None and x <= before:
            raise TableError(path, f"line {line}, column 1: position {_num(x)} m does not increase "
                                   f"(the line before has {_num(before)} m)")
        before = x
    return data


def timetable_columns(wheels: int) -> list[str]:
    """The columns a timetable may have after ``passages``, for ``wheels`` wheels."""
    out = []
    for s in signals.vehicle_signals():
        out += [f"{s.name}[{w}]" for w in range(1, wheels + 1)] if s.per_wheel else [s.name]
    return out


def read_timetable(path: str | Path, wheels: int) -> NumericTable:
    """A checked timetable for ``wheels`` wheels: a header ``passages, ...`` (:func:`timetable_columns`),
    passages increasing strictly, every wheel's column of a per-wheel quantity or none, every value in the
    range of its quantity's declaration.

    Raises
    ------
    TableError
        Naming the file, and the line and column where there is one.
    """
    data = read_numeric_table(path, header=True)
    path = Path(path)
    header = data.header
    if header[0] != "passages":
        raise TableError(path, f"the first column must be 'passages', not {header[0]!r}")
    known = timetable_columns(wheels)
    unknown = [h for h in header[1:] if h not in known]
    if unknown:
        raise TableError(path, f"unknown column(s) {', '.join(table.shown(h) for h in unknown)} for {wheels} "
                               f"wheel(s); known: passages, {', '.join(known)}")
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:
        raise TableError(path, f"column(s) {', '.join(twice)} given more than once")
    for s in signals.vehicle_signals():
        if s.per_wheel:
            names = [f"{s.name}[{w}]" for w in range(1, wheels + 1)]
            missing = [n for n in names if n not in header]
            if len(missing) not in (0, wheels):
                raise TableError(path, f"columns {', '.join(missing)} missing (give every wheel or none)")
    decls = {h: table.by_key(signals.by_name(h.partition("[")[0]).declaration) for h in header[1:]}
    before = None
    for line, row in zip(data.lines, data.rows):
        if before is not None and row[0] <= before:
            raise TableError(path, f"line {line}, column 1: passages {_num(row[0])} does not increase "
                                   f"(the line before has {_num(before)})")
        before = row[0]
        for j, name in enumerate(header[1:], start=2):
            found = decls[name].check(row[j - 1], label=name)
            if found:
                raise TableError(path, f"line {line}, column {j}: {found[0]}")
    return data
