"""What keeps a run safe from its surroundings: its folder, a second run, signals, a hanging FMU.

:func:`output_folder`
    The output folder, created and checked for writing before any work; a
    path that is a file or cannot be written is refused in one line.
:class:`FolderLock`
    One run per folder: an advisory lock (``flock``) on a file in the folder
    (``OUT/.cosim.lock`` unless the application names another) held for the run.  The kernel releases it when the process ends, however
    it ends, so a killed run never leaves it stuck; a second run on the same
    folder is refused, naming the process that holds it.
:class:`StopSignals`
    SIGINT (Ctrl-C) and SIGTERM ask the run to stop at the next block
    boundary: no exception is raised inside an FMU (which pythonfmu would
    turn into ``fmi2Fatal`` and a crash) or inside a checkpoint being
    written.  A second signal ends the process at once (exit 130); whatever
    it interrupts is either complete or ignored by a resume (checkpoints are
    renamed into place, the record log is cut back to the checkpoint).
:class:`Watchdog`
    A block that does not finish within the step timeout (an FMU that
    hangs in a call) cannot be interrupted from Python; the watchdog thread
    then saves what the completed blocks recorded, says which component and
    which FMI call did not return and what it logged in that call, and ends
    the process (exit 1).  The run resumes from its last checkpoint.
"""

from __future__ import annotations

import errno
import os
import signal
import sys
import tempfile
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

from railrough.errors import RailroughError

__all__ = ["RunError", "output_folder", "FolderLock", "StopSignals", "Watchdog", "INTERRUPTED"]

#: Exit status of a run stopped by SIGINT or SIGTERM.
INTERRUPTED = 130


class RunError(RailroughError, RuntimeError):
    """A run that cannot start or go on; the message is one line naming the path or component."""


def _shown(text: str) -> str:
    """A name as typed where it prints on one line, else quoted with its escapes (a message stays one line)."""
    return text if text.isprintable() else repr(text)


def _file_above(path: Path) -> Path | None:
    """The nearest of ``path`` and its parents that exists and is not a folder, or None."""
    for p in (path, *path.parents):
        if p.exists():
            return None if p.is_dir() else p
    return None


def output_folder(path: str | Path, create: bool = True, option: str | None = None,
                  given: str | Path | None = None) -> Path:
    """The resolved output folder, created if ``create``, known to be writable.

    ``option``: how the user gives the folder (e.g. ``--out``), and ``given``:
    what the user gave when it is not the folder itself (the file an archive
    is written to); every message starts with them as typed, ``--out
    afile.txt: ...``, so that each command says the same of the same path.

    Raises
    ------
    RunError
        If the path is a file, lies inside a file, cannot be created or cannot be written.
    """
    path = Path(path).expanduser()
    lead = _shown(str(given if given is not None else path))
    lead = f"{option} {lead}" if option else lead
    inside = "" if given is None else f" {_shown(str(path))}"
    blocker = _file_above(path)
    if blocker == path and given is None:
        raise RunError(f"{lead}: a file, not a folder")
    if blocker is not None:
        raise RunError(f"{lead}: {_shown(str(blocker))} is a file, not a folder")
    path = path.resolve()
    if not path.exists():
        if not create:
            raise RunError(f"{lead}: no such folder")
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RunError(f"{lead}: cannot create the folder{inside}: {exc.strerror or exc}") from None
    try:
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        # An existing folder that answers "no such file" to a new file (/proc, /sys) takes no files at all.
        reason = "it takes no new files" if exc.errno == errno.ENOENT else exc.strerror or str(exc)
        raise RunError(f"{lead}: cannot write in the folder{inside}: {reason}") from None
    return path


class FolderLock:
    """Exclusive use of a run folder for as long as the lock is held (module notes).

    ``name``: the lock file; ``what``: the kind of run that holds it and
    ``advice``: what to do instead, both for the message of a refusal.
    """

    def __init__(self, folder: Path, name: str = ".cosim.lock", what: str = "run",
                 advice: str = "wait for it to end or use another folder"):
        self.path = Path(folder) / name
        self.what, self.advice = what, advice
        self._fh = None

    def __enter__(self) -> "FolderLock":
        import fcntl  # POSIX only, loaded where a folder is locked

        fh = open(self.path, "a+")
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "unknown"
            fh.close()
            raise RunError(f"{self.path.parent}: in use by another {self.what} (process {holder}); "
                           f"{self.advice}") from None
        fh.seek(0)
        fh.truncate()
        fh.write(str(os.getpid()))
        fh.flush()
        self._fh = fh
        return self

    def __exit__(self, *exc) -> None:
        if self._fh is not None:
            self._fh.close()  # closing releases the flock
            self._fh = None


class StopSignals:
    """Turn SIGINT and SIGTERM into a request to stop at the next block (module notes).

    ``message`` says what happens (default: a line on standard error), each line
    beginning with ``prefix``.  A second signal first calls ``cleanup()`` (to
    remove what it interrupted half written; its errors are ignored), then
    says ``hint`` (how to continue) with its line.
    """

    def __init__(self, message: Callable[[str], None] | None = None, prefix: str = "cosim", hint: str = "",
                 cleanup: Callable[[], None] | None = None):
        self.requested: str | None = None
        self.prefix, self.hint, self.cleanup = prefix, hint, cleanup
        self._message = message or (lambda text: print(text, file=sys.stderr, flush=True))
        self._previous: dict[int, object] = {}

    def _handle(self, signum, frame) -> None:
        name = signal.Signals(signum).name
        if self.requested is not None:
            try:
                if self.cleanup is not None:
                    self.cleanup()
            finally:
                self._message(f"{self.prefix}: {name} again: stopping now" + (f"; {self.hint}" if self.hint else ""))
                os._exit(INTERRUPTED)
        self.requested = name
        self._message(f"{self.prefix}: {name}: stopping after the current block (again to stop at once)")

    def __call__(self) -> bool:
        return self.requested is not None

    def __enter__(self) -> "StopSignals":
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()


class Watchdog:
    """Ends the process if a guarded section outlasts ``seconds`` (module notes); 0: no limit.

    ``on_timeout()`` runs in the watchdog's thread while the guarded code is
    stuck: it must not call into the slaves.
    """

    def __init__(self, seconds: float, on_timeout: Callable[[], None]):
        self.seconds = float(seconds)
        self.on_timeout = on_timeout
        self._deadline: float | None = None
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()

    def _watch(self) -> None:
        while not self._stop.wait(min(0.5, self.seconds / 20)):
            with self._lock:
                late = self._deadline is not None and time.monotonic() > self._deadline
            if late:
                try:
                    self.on_timeout()
                finally:
                    os._exit(1)

    @contextmanager
    def guard(self):
        """Guard one section (a block)."""
        if not self.seconds:
            yield
            return
        if self._thread is None:
            self._thread = threading.Thread(target=self._watch, name="cosim-watchdog", daemon=True)
            self._thread.start()
        with self._lock:
            self._deadline = time.monotonic() + self.seconds
        try:
            yield
        finally:
            with self._lock:
                self._deadline = None

    def close(self) -> None:
        self._stop.set()
