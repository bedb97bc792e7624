"""Built FMUs shared by the test modules (built once per process and structure)."""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path


@functools.lru_cache(maxsize=None)
def built_fmus(grid_points: int = 64, wheels: int = 1, names: tuple[str, ...] | None = None) -> Path:
    """Directory holding <Name>.fmu for the given structure."""
    from fmus.build import build_fmus

    out = Path(tempfile.mkdtemp(prefix=f"railrough_fmus_n{grid_points}_w{wheels}_"))
    build_fmus(out, grid_points=grid_points, wheels=wheels, names=names)
    return out
