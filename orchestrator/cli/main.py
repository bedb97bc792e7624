"""The ``railrough`` command line.

Every module in :mod:`railrough.orchestrator.cli.commands` contributes one subcommand by a
``register(subparsers)`` function that adds its parser and sets ``func`` (a
callable taking the parsed namespace and returning the exit code).  The
command modules import their work lazily, inside ``func``: ``railrough
--help`` and ``railrough validate`` load no physics.

One voice: every line the command says begins ``railrough COMMAND:``
(:func:`say`; the application's notices, progress lines and stop signals
too, :func:`railrough.orchestrator.app.progress.speak_as`), and what cannot
be used is raised by the commands and said here, one line per problem, in
the same words for every command.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import re
import sys

import railrough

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
    from ..app.progress import voice

    print(f"{voice()}: {text}", file=stream or sys.stdout, flush=True)


def _partial(exc: BaseException) -> None:
    partial = getattr(exc, "partial", None)
    if partial:
        say(f"the {partial['blocks']} blocks completed ({partial['passages']:,.0f} passages) are in "
            f"{partial['results']}")


#: The engine's refusals and failures (module, class) and how a line of each begins; a module that is not
#: loaded raised nothing (so that the light commands load no numpy to name them).
_ENGINE = (("railrough.orchestrator.cosim.algorithms", "SystemRefused", "refused: "),
           ("railrough.orchestrator.cosim.slaves", "FmuRefused", "refused: "),
           ("railrough.orchestrator.cosim.archives", "ArchiveRefused", "archive refused: "),
           ("railrough.orchestrator.cosim.slaves", "SlaveError", "failed: "))


def _said(exc: BaseException) -> list[str] | None:
    """The lines of an error the command says (one per problem), or None for an error it does not know."""
    for module, name, lead in _ENGINE:
        cls = getattr(sys.modules.get(module), name, None)
        if cls is not None and isinstance(exc, cls):
            return [lead + p for p in getattr(exc, "problems", None) or [str(exc)]]
    problems = getattr(exc, "problems", None)  # a sweep file's problems (SweepError)
    if problems is not None and isinstance(exc, ValueError):
        source = getattr(exc, "source", None)
        from ..app.scenarios import shown

        return [f"{shown(source)}: {p}" if source else p for p in problems]
    from ..cosim.guards import RunError

    if isinstance(exc, RunError):
        return [f"failed: {exc}" if getattr(exc, "partial", None) else str(exc)]
    return None


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    from ..app.progress import speak_as
    from ..app.scenarios import ParameterError, shown
    from ..cosim.guards import RunError

    speak_as(args.command)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:  # a scenario or system file that cannot be used, every problem
        source = getattr(exc, "source", None)
        for problem in exc.problems:
            say(f"{shown(source)}: {problem}" if source else problem)
        return 1
    except (RunError, ValueError, RuntimeError) as exc:
        said = _said(exc)
        if said is None:
            raise
        for line in said:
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
    finally:
        speak_as(None)


def entry() -> None:
    """The ``railrough`` command: :func:`main`, and its exit status."""
    sys.exit(main())


if __name__ == "__main__":
    entry()
