"""Append-only logs of fixed-size records: the run's observations and the replay of stateless FMUs.

A log is two files: ``NAME.json`` describing the fields (name -> number of
float64 values) and ``NAME.bin`` holding one row per record, appended as it
comes and flushed to the operating system.  Its cost per record and the
memory it takes do not grow with the records already written; a checkpoint
stores only the number of rows it covers, and a resumed run cuts the log
back to that number (:meth:`RecordLog.truncate`), so a crash can never leave
a record that a resume would trust.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

__all__ = ["RecordLog"]


class RecordLog:
    """Rows of named float64 fields in ``directory/name.bin``.

    Parameters
    ----------
    directory : path
    name : str
    fields : dict name -> size, optional
        The layout of a new log (the existing log's header is kept and checked
        otherwise).
    """

    def __init__(self, directory: str | Path, name: str, fields: dict[str, int] | None = None):
        self.directory = Path(directory)
        self.path = self.directory / f"{name}.bin"
        header = self.directory / f"{name}.json"
        if fields is None:
            fields = json.loads(header.read_text())["fields"]
        elif header.exists() and json.loads(header.read_text())["fields"] != fields:
            raise ValueError(f"{header}: the log holds other fields than this run records")
        self.fields = {k: int(v) for k, v in fields.items()}
        self.width = sum(self.fields.values())
        self.offsets: dict[str, slice] = {}
        start = 0
        for k, size in self.fields.items():
            self.offsets[k] = slice(start, start + size)
            start += size
        self.directory.mkdir(parents=True, exist_ok=True)
        if not header.exists():
            tmp = header.with_suffix(".json.tmp")
            tmp.write_text(json.dumps({"fields": self.fields, "dtype": "<f8"}))
            os.replace(tmp, header)
        self._fh = open(self.path, "ab")

    @property
    def count(self) -> int:
        """Complete rows in the file."""
        self._fh.flush()
        return os.path.getsize(self.path) // (8 * self.width) if self.width else 0

    def row(self, values: dict[str, object]) -> np.ndarray:
        """One row of ``values`` as the log holds it (missing fields: NaN)."""
        row = np.full(self.width, np.nan)
        for k, v in values.items():
            row[self.offsets[k]] = np.ravel(np.asarray(v, dtype=float))
        return row

    def append(self, values: dict[str, object]) -> None:
        """Write one row; every field must be given with its size (missing fields: NaN)."""
        self._fh.write(self.row(values).astype("<f8").tobytes())
        self._fh.flush()

    def truncate(self, count: int) -> None:
        """Keep the first ``count`` rows only (a resume cuts back to its checkpoint)."""
        self._fh.flush()
        self._fh.truncate(int(count) * 8 * self.width)
        self._fh.seek(0, os.SEEK_END)

    def rows(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Rows ``start:stop`` as an array (read from the file, not kept)."""
        stop = self.count if stop is None else min(stop, self.count)
        if stop <= start or not self.width:
            return np.zeros((0, self.width))
        with open(self.path, "rb") as fh:
            fh.seek(start * 8 * self.width)
            data = np.frombuffer(fh.read((stop - start) * 8 * self.width), dtype="<f8")
        return data.reshape(stop - start, self.width)

    def field(self, rows: np.ndarray, name: str) -> np.ndarray:
        """One field of rows read by :meth:`rows`, shape (rows, size)."""
        return rows[:, self.offsets[name]]

    def close(self) -> None:
        self._fh.close()
