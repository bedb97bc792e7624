"""The engine's guards (:mod:`railrough.orchestrator.cosim.guards`) in railrough's words.

The output folder is given by ``--out`` (a run to continue by ``--resume``),
the lock is ``OUT/.railrough.lock`` and held by a railrough run, and what the
stop signals say begins with the command's voice (``railrough run:``,
:func:`railrough.orchestrator.app.progress.voice`).
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Callable

from ..cosim.guards import INTERRUPTED, FolderLock, RunError, StopSignals
from ..cosim.guards import output_folder as _output_folder
from .progress import voice

__all__ = ["output_folder", "folder_lock", "stop_signals", "RunError", "INTERRUPTED", "LOCK", "remove_partial"]

#: The lock file of a run folder.
LOCK = ".railrough.lock"


def output_folder(path: str | Path, create: bool = True, option: str = "--out",
                  given: str | Path | None = None) -> Path:
    """The resolved output folder given by ``option`` (``--out``), created if ``create``, known to be writable;
    ``given``: what the user gave when it is not the folder (an archive's file name)."""
    return _output_folder(path, create, option=option, given=given)


def folder_lock(folder: Path) -> FolderLock:
    """One railrough run per folder (``OUT/.railrough.lock``)."""
    return FolderLock(folder, LOCK, "railrough run", "wait for it to end or give another --out")


def remove_partial(folder: Path) -> None:
    """Remove the files a stop at once left half written in a run folder (``*.tmp``; checkpoints being
    written): what a resume would ignore anyway."""
    folder = Path(folder)
    for tmp in [*folder.glob("*.tmp"), *folder.glob(".*.tmp"), *folder.glob("checkpoints/*.tmp"),
                *folder.glob("checkpoints/.*.tmp")]:
        try:
            if tmp.is_dir():
                shutil.rmtree(tmp, ignore_errors=True)
            else:
                tmp.unlink(missing_ok=True)
        except OSError:
            pass


def stop_signals(hint: str = "", cleanup: Callable[[], None] | None = None) -> StopSignals:
    """SIGINT and SIGTERM stop a run after its current block; a second stops it at once, after ``cleanup``,
    saying ``hint`` (how to continue).  Each line begins with the command's voice."""
    return StopSignals(prefix=voice(), hint=hint, cleanup=cleanup)
