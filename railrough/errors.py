"""The one family of errors railrough raises on purpose.

Every error that railrough raises for something it cannot use or cannot do
(a value out of its range, a file it cannot read, a system it refuses, a run
that cannot go on) is a :class:`RailroughError`; each keeps its standard
base too (``ValueError`` for a bad value, ``RuntimeError`` for a run), so
that callers catching those still catch it.  The command line says any
``RailroughError`` in one line per problem and anything else as a bug, with
its traceback.  The module belongs to no layer: every layer may import it,
and it imports nothing.
"""

from __future__ import annotations

__all__ = ["RailroughError", "Problem", "problems_of"]


class RailroughError(Exception):
    """An error railrough raises on purpose.

    Attributes
    ----------
    lead : str
        What the command line puts before each line of it (``"refused: "``, ``"failed: "``); empty by
        default.
    problems : list of str, optional
        Set by the subclasses that collect every reason (a scenario's, a sweep file's); otherwise the
        message is the one problem.
    source : path, optional
        The file the problems are in, where a subclass names one.
    """

    lead = ""


class Problem(str):
    """One problem's line, and what it is about: the parameter (or input) it names, the value refused and
    what is allowed (a range ``[1e6, 1e11]``, choices, a kind of value).

    A ``str``, so that every caller that prints, joins or compares problems keeps doing so; a caller that
    needs the parts reads :attr:`parameter`, :attr:`value` and :attr:`allowed` (None where the check has
    none to give).
    """

    parameter: str | None
    value: object
    allowed: str | None

    def __new__(cls, text: str, parameter: str | None = None, value: object = None, allowed: str | None = None):
        self = super().__new__(cls, text)
        self.parameter, self.value, self.allowed = parameter, value, allowed
        return self


def problems_of(error: BaseException) -> list[str]:
    """The lines of ``error``: its ``problems`` if it lists them, else its message."""
    problems = getattr(error, "problems", None)
    return [str(p) for p in problems] if problems else [str(error)]
