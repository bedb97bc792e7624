"""A cell of the track: several sleeper bays of their own lengths, supports of their own properties.

The paper assumes every bay the same (Sheng, Thompson, Jones et al., J. Sound Vib. 293 (2006) Sec. 2). A
:class:`Cell` is a period of the track holding ``n >= 1`` bays: support ``j`` sits at ``x_j`` (``x_0 = 0``,
then the bay lengths added up), with its pad and ballast stiffness scaled by factors of its own and its
loss factors by another; a ballast factor 0 is a hanging sleeper (its mass hangs from the pad, nothing
under it; a gap that closes under load is a nonlinear contact, outside a frequency-domain model).  The
track is periodic in the cell length ``Lc``, so the wavenumber/Floquet method applies with ``Lc`` in place
of ``L`` (Sheng, Jones, Thompson, J. Sound Vib. 282 (2005) 125-149, treat periods of several supports).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import RailroughError

__all__ = ["Cell", "CellError", "MAX_BAYS"]

#: The most bays of a cell.
MAX_BAYS = 200
#: The range of a bay's length [m] and of a support's factors.
BAY_RANGE_M = (0.2, 2.0)
PAD_FACTOR_RANGE = (0.01, 100.0)
BALLAST_FACTOR_RANGE = (0.0, 100.0)
LOSS_FACTOR_RANGE = (0.0, 10.0)


class CellError(RailroughError, ValueError):
    """A cell that cannot be built: ``problems``, one line each naming the quantity and its allowed range."""

    def __init__(self, problems: list[str]):
        super().__init__("; ".join(problems))
        self.problems = problems


def _check(name: str, values: tuple[float, ...], n: int, lo: float, hi: float, problems: list[str]) -> None:
    if len(values) != n:
        problems.append(f"{name}: {len(values)} values for {n} supports; give one per support")
        return
    for j, v in enumerate(values):
        if not (np.isfinite(v) and lo <= v <= hi):
            shown = repr(v) if len(repr(v)) <= 13 else f"{v:.12g}"  # a computed bay's round-off left out
            problems.append(f"{name}[{j}] = {shown}: outside the allowed range [{lo:g}, {hi:g}]")


@dataclass(frozen=True)
class Cell:
    """Bays and supports of one period of the track.

    Attributes
    ----------
    bays_m : tuple of float
        Length of each bay [m]: bay ``j`` runs from support ``j`` to support ``j + 1`` (the last to the
        first support of the next cell).
    pad_factors, ballast_factors : tuple of float
        Factor on the pad's and on the ballast's stiffness of each support (1: the track's own; ballast 0:
        a hanging sleeper).
    loss_factors : tuple of float
        Factor on the pad's and the ballast's loss factors of each support (1: the track's own).
    """

    bays_m: tuple[float, ...]
    pad_factors: tuple[float, ...] = ()
    ballast_factors: tuple[float, ...] = ()
    loss_factors: tuple[float, ...] = ()

    def __post_init__(self):
        bays = tuple(float(b) for b in self.bays_m)
        n = len(bays)
        problems: list[str] = []
        if not 1 <= n <= MAX_BAYS:
            problems.append(f"bays_m: {n} bays; a cell has 1 to {MAX_BAYS}")
        _check("bays_m", bays, n, *BAY_RANGE_M, problems)
        factors = {}
        for name, limits in (("pad_factors", PAD_FACTOR_RANGE), ("ballast_factors", BALLAST_FACTOR_RANGE),
                             ("loss_factors", LOSS_FACTOR_RANGE)):
            given = getattr(self, name)
            value = tuple(float(v) for v in given) if len(given) else (1.0,) * n
            _check(name, value, n, *limits, problems)
            factors[name] = value
        if problems:
            raise CellError(problems)
        object.__setattr__(self, "bays_m", bays)
        for name, value in factors.items():
            object.__setattr__(self, name, value)

    @classmethod
    def uniform(cls, bays: int, spacing: float) -> "Cell":
        """``bays`` equal bays of ``spacing`` [m], every support the track's own."""
        return cls((float(spacing),) * int(bays))

    @classmethod
    def scattered(cls, bays: int, spacing: float, spacing_sd: float = 0.0, pad_sd: float = 0.0,
                  seed: int = 0, bay_factors=(), pad_factors=(), ballast_factors=(), loss_factors=()) -> "Cell":
        """``bays`` bays of mean length ``spacing`` [m] with a relative standard deviation ``spacing_sd``, and
        pad stiffness factors with a relative standard deviation ``pad_sd`` (both normal, drawn from numpy's
        generator of ``seed``; a draw beyond half or one and a half times the mean clipped there first, the pad
        factors clipped to their range), about given ones.

        ``bay_factors`` (each bay's length relative to ``spacing``) and ``pad_factors`` are the means the
        scatter multiplies (empty: every one 1); ``ballast_factors`` and ``loss_factors`` are taken as they are
        (empty: 1).  The bays are rescaled to the mean ``spacing`` exactly, so the cell is ``bays`` times
        ``spacing`` long.

        Raises
        ------
        CellError
            If a list has not one value per bay, or a bay falls outside :data:`BAY_RANGE_M` (a mean near the
            range's ends).
        """
        given = {"bay_factors": bay_factors, "pad_factors": pad_factors}
        wrong = [f"{k}: {len(v)} values for {bays} bays; give one per bay, or none" for k, v in given.items()
                 if len(v) not in (0, bays)]
        if wrong:
            raise CellError(wrong)
        base = np.asarray(bay_factors, dtype=float) if len(bay_factors) else np.ones(bays)
        rng = np.random.default_rng(seed)
        lengths = spacing * base * np.clip(1.0 + spacing_sd * rng.standard_normal(bays), 0.5, 1.5)
        lengths = lengths * (bays * spacing / lengths.sum())
        pad_base = np.asarray(pad_factors, dtype=float) if len(pad_factors) else np.ones(bays)
        pads = np.clip(pad_base * (1.0 + pad_sd * rng.standard_normal(bays)), *PAD_FACTOR_RANGE)
        return cls(tuple(lengths), tuple(pads), tuple(ballast_factors), tuple(loss_factors))

    @property
    def bays(self) -> int:
        return len(self.bays_m)

    @property
    def length(self) -> float:
        """The cell length ``Lc`` [m]."""
        return float(sum(self.bays_m))

    @property
    def supports(self) -> np.ndarray:
        """Support positions ``x_j`` in ``[0, Lc)`` [m]."""
        return np.concatenate([[0.0], np.cumsum(self.bays_m)[:-1]])
