"""The ``railrough`` command line.

Every module in :mod:`railrough.orchestrator.cli.commands` contributes one subcommand by a
``register(subparsers)`` function that adds its parser and sets ``func`` (a
callable taking the parsed namespace and returning the exit code).  The
command modules import their work lazily, inside ``func``: ``railrough
--help`` and ``railrough validate`` load no physics.

One voice: every line the command says begins ``railrough COMMAND:``
(:func:`say`; the application's notices, progress lines and stop signals
too, :func:`railrough.orchestrator.app.progress.speak_as`), and what cannot
be used is raised by the commands as a :class:`~railrough.errors.RailroughError`
and said here, one line per problem, in the same words for every command;
any other error is a defect, said with its traceback and the request to
report it.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import re
import sys
import traceback

import railrough
from railrough.errors import RailroughError, problems_of

from ..app.progress import speak_as, voice
from ..app.scenarios import shown
from . import commands

EPILOG = """examples:
  railrough run                            the default scenario (the paper's Table 1)
  railrough validate scenario.toml         check a scenario file
  railrough paper fig2 --out out/          reproduce Fig. 2 of the paper
  railrough decay --out out/decay          track decay rate per band (Bloch, EN 15461, ISO 3095)
  railrough sweep examples/pad_speed_sweep.toml --out out/pad_speed
                                           a parameter sweep, the cases in parallel on dask.distributed
  railrough study speed-spread --out out/spread
                                           a study beyond the paper
  railrough parameters                     every scenario key, unit, default and range

exit status: 0 success, 1 failure (an invalid scenario, a failed run), 2 usage error, 130 stopped by a signal.
"""


class Parser(argparse.ArgumentParser):
    """argparse, reading ``-1e5`` as a (negative) value of an option, not as an option: the value then gets
    the range message of its key (argparse itself knows only ``-1`` and ``-.5``)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="railrough",
        description="Rail roughness and corrugation growth by co-simulation.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"railrough {railrough.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


def say(text: str, stream=None) -> None:
    """One line in the command's voice: ``railrough COMMAND: text``."""
    print(f"{voice()}: {text}", file=stream or sys.stdout, flush=True)


def _partial(exc: BaseException) -> None:
    partial = getattr(exc, "partial", None)
    if partial:
        say(f"the {partial.blocks} blocks completed ({partial.passages:,.0f} passages) are in "
            f"{partial.results}")


def _lines(exc: RailroughError) -> list[str]:
    """The lines that say ``exc``: one per problem, after its file's name where it names one, else after its
    lead (``refused: ``; ``failed: `` for a run that stopped with results)."""
    source = getattr(exc, "source", None)
    lead = exc.lead or ("failed: " if getattr(exc, "partial", None) else "")
    return [f"{shown(source)}: {p}" if source else lead + p for p in problems_of(exc)]


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2

    speak_as(args.command)
    try:
        return int(args.func(args) or 0)
    except RailroughError as exc:  # what railrough cannot use or do: every problem, one line each
        for line in _lines(exc):
            say(line)
        _partial(exc)
        return 1
    except KeyboardInterrupt:
        say("interrupted", sys.stderr)
        return 130
    except OSError as exc:  # a path that cannot be read or written: one line, never a traceback
        where = shown(exc.filename) if exc.filename else ""
        say(f"{where}{': ' if where else ''}{exc.strerror or exc}")
        return 1
    except Exception:  # noqa: BLE001 - anything else is a defect of railrough, not of what it was given
        traceback.print_exc()
        say(f"this is a defect of railrough {railrough.__version__}, not of its input: please report it with "
            "the traceback above and the command that gave it", sys.stderr)
        return 1
    finally:
        speak_as(None)


def entry() -> None:
    """The ``railrough`` command: :func:`main`, and its exit status."""
    sys.exit(main())


if __name__ == "__main__":
    entry()
