"""The growth loop of a run, in-process, for the studies that compute variants of it.

A block of passages: the contact forces of the current profile (the interaction operator), each wheel's wear
at its rail position (:func:`railrough.components.contact.wear.passage_wear`), summed, then the profile
lowered by the block's wear (:func:`railrough.components.roughness.integrate_block`): the order of the
co-simulation's components (track, contact, store).  A study changes one step (``place``) or the operator's
period (a cell of several bays) and nothing else.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["grow"]


def grow(params, interaction, passages: float, blocks: int, place: Callable[[int, np.ndarray], np.ndarray] | None = None,
         initial: np.ndarray | None = None) -> np.ndarray:
    """The profile after ``passages`` passages (of all the wheels) in ``blocks`` equal blocks.

    Parameters
    ----------
    params : Parameters
    interaction : WheelTrackInteraction
        The operator (its grid, period and wheels).
    passages : float
    blocks : int
    place : callable, optional
        ``place(w, wear_w) -> wear`` of wheel ``w`` as it is added to the block's wear (default: where it is).
    initial : ndarray, optional
        The profile at the start (default: smooth).
    """
    from railrough.components.contact.wear import passage_wear
    from railrough.components.roughness import integrate_block

    period = interaction.L if interaction.cell is not None else None
    r = np.zeros(interaction.N) if initial is None else np.asarray(initial, dtype=float).copy()
    xi = np.full(1, params.contact.creepage_long)
    zero = np.zeros(1)
    for _ in range(blocks):
        force = interaction.solve(r).force
        wear = np.zeros(interaction.N)
        for w in range(force.shape[0]):
            own = passage_wear(params, force[w:w + 1], r, xi, zero, zero, period_m=period)
            wear += place(w, own) if place is not None else own
        r = integrate_block(r, wear, passages / blocks)
    return r
