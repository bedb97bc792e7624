"""Progress of the phases that take more than a moment: no silent waits.

:func:`phase` shows one line while a phase runs (building the FMUs, the
track operators of the initialisation, replaying a resumed run, writing the
results): its name and the seconds it has taken so far, refreshed by a
background thread, then the time it took.  The blocks themselves have their
own bar (:mod:`railrough.orchestrator.app.runner`).  Everything goes to standard
error; ``quiet`` shows nothing.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager

__all__ = ["phase", "voice", "speak_as"]

#: Seconds between refreshes of a phase line.
REFRESH = 0.5
_VOICE = "railrough"


def speak_as(command: str | None) -> None:
    """Every line of railrough's from now on begins ``railrough COMMAND:`` (the command line sets it)."""
    global _VOICE
    _VOICE = f"railrough {command}" if command else "railrough"


def voice() -> str:
    """How railrough's lines begin: ``railrough`` or ``railrough COMMAND`` (:func:`speak_as`)."""
    return _VOICE


@contextmanager
def phase(label: str, quiet: bool = False, stream=None):
    """Show ``railrough COMMAND: <label> ... <s> s`` while the body runs (module notes)."""
    if quiet:
        yield
        return
    stream = stream or sys.stderr
    start = time.monotonic()
    done = threading.Event()
    live = stream.isatty() if hasattr(stream, "isatty") else False

    def show(final: bool = False) -> None:
        text = f"{voice()}: {label} ... {time.monotonic() - start:.0f} s"
        if live:
            stream.write("\r" + text + ("\n" if final else ""))
        elif final:
            stream.write(text + "\n")
        stream.flush()

    def refresh() -> None:
        while not done.wait(REFRESH):
            show()

    if not live:
        stream.write(f"{voice()}: {label} ...\n")
        stream.flush()
    thread = threading.Thread(target=refresh, name="railrough-progress", daemon=True)
    if live:
        thread.start()
    try:
        yield
    finally:
        done.set()
        if live:
            thread.join()
        show(final=True)
