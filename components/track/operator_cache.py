"""A store for the moving-load matrices: in memory, and optionally in a folder on disk.

The matrices of :mod:`railrough.components.track.moving_load` cost up to seconds
to build (several wheels, many harmonics) and depend only on the track, the
speed, the harmonics, the wheel positions and the quadrature tolerance
(:func:`railrough.components.track.interaction.operator_key`), so runs that differ
in anything else (wheel load, contact model, creepages, passages) can share
them.  The physics never opens this store itself: a caller passes it to
:class:`railrough.components.track.interaction.WheelTrackInteraction`.

On disk each matrix is ``<directory>/moving_receptance_<key>.npy`` (numpy's
format without pickle), written to a temporary name and renamed, so that a
crash or two processes writing at once never leave a partial file.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from pathlib import Path

import numpy as np

__all__ = ["OperatorCache"]


class OperatorCache:
    """Moving-load matrices by key, in memory (the ``memory`` latest) and in ``directory``.

    Parameters
    ----------
    directory : path, optional
        Folder of the on-disk cache (created when first written); None: memory only.
    memory : int
        Number of matrices kept in memory (least recently used dropped first).
    """

    def __init__(self, directory: str | os.PathLike | None = None, memory: int = 8):
        self.directory = None if directory is None else Path(directory)
        self.memory = int(memory)
        self._held: OrderedDict[str, np.ndarray] = OrderedDict()
        self.hits = self.misses = 0

    def _path(self, key: str) -> Path:
        return self.directory / f"moving_receptance_{key}.npy"

    def get(self, key: str) -> np.ndarray | None:
        """The matrix of ``key``, or None if neither memory nor disk holds it."""
        if key in self._held:
            self._held.move_to_end(key)
            self.hits += 1
            return self._held[key]
        if self.directory is not None and self._path(key).is_file():
            try:
                value = np.load(self._path(key), allow_pickle=False)
            except (OSError, ValueError):
                value = None  # unreadable: rebuilt and rewritten
            if value is not None:
                self.hits += 1
                self._hold(key, value)
                return value
        self.misses += 1
        return None

    def put(self, key: str, value: np.ndarray) -> None:
        """Keep ``value`` under ``key`` in memory and, if there is a directory, on disk."""
        self._hold(key, value)
        if self.directory is None:
            return
        self.directory.mkdir(parents=True, exist_ok=True)
        tmp = self._path(key).with_suffix(f".{os.getpid()}.tmp")
        with open(tmp, "wb") as fh:
            np.save(fh, value, allow_pickle=False)
        os.replace(tmp, self._path(key))

    def _hold(self, key: str, value: np.ndarray) -> None:
        self._held[key] = value
        self._held.move_to_end(key)
        while len(self._held) > self.memory:
            self._held.popitem(last=False)
