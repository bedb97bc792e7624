"""Building railrough's FMUs: once per build and structure into the cache (:func:`fmus_for`), or into a
folder of the user's (``railrough build-fmus``, :func:`build_command`: ``python -m railrough.fmus.build``).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any, Sequence

from railrough.fmus.build import cached_fmus

__all__ = ["build_command", "build_fmus", "fmus_for"]


def build_command(out: str | Path, grid_points: int | None = None, wheels: int | None = None,
                  wheel_offsets: Sequence[float] | None = None, bays: int | None = None) -> list[str]:
    """The command that builds the five FMUs into ``out`` for the structure given (defaults otherwise)."""
    cmd = [sys.executable, "-m", "railrough.fmus.build", "--out", str(out)]
    for flag, value in (("--grid-points", grid_points), ("--wheels", wheels),
                        ("--wheel-offsets", ",".join(repr(float(v)) for v in wheel_offsets) if wheel_offsets else None),
                        ("--bays", bays if bays and bays != 1 else None)):
        if value is not None:
            cmd += [flag, str(value)]
    return cmd


def build_fmus(out: Path, structure: dict[str, Any], quiet: bool = True) -> Path:
    """Build the FMUs for ``structure`` (grid points, and wheel offsets or a number of wheels) into ``out``."""
    offsets = structure.get("wheel_offsets") or None
    cmd = build_command(out, structure.get("grid_points") or None,
                        None if offsets else structure.get("wheels") or None, offsets, structure.get("bays"))
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"building the FMUs failed:\n{proc.stdout}{proc.stderr}")
    return Path(out)


def fmus_for(structure: dict[str, Any], cache: str | Path | None = None) -> Path:
    """The folder of the FMUs of ``structure`` in the cache, built there if this build has none yet
    (:func:`railrough.fmus.build.cached_fmus`)."""
    offsets = structure.get("wheel_offsets") or None
    return cached_fmus(structure.get("grid_points") or None, None if offsets else structure.get("wheels") or None,
                       offsets, cache, structure.get("bays"))
