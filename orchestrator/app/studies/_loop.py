"""The growth loop of a run, in-process, for the studies that compute variants of it.

A block of passages: the contact forces of the current profile (the interaction operator), each wheel's wear
at its rail position (:func:`railrough.components.contact.wear.passage_wear`), summed, then the profile
lowered by the block's wear (:func:`railrough.components.roughness.integrate_block`): the order of the
co-simulation's components (track, contact, store).  A study changes one step (``place``) or the operator's
period (a cell of several bays) and nothing else.  Beside it, what the studies of cells share: the parameter
set of one wheel (:func:`one_wheel`) and the band levels over a cell (:func:`cell_levels`, :func:`band_at`).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from railrough.components.contact.wear import RELAXED_MODELS, passage_wear, wear_relaxation
from railrough.components.roughness import band_levels, integrate_block

from ..paper.growth import PAPER_CONTACT

__all__ = ["grow", "own_damping", "paper_contact", "one_wheel", "cell_levels", "band_at"]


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
    period = interaction.L if interaction.cell is not None else None
    r = np.zeros(interaction.N) if initial is None else np.asarray(initial, dtype=float).copy()
    xi = np.full(1, params.contact.creepage_long)
    zero = np.zeros(1)
    relaxation = own_damping(params, interaction, place)
    for _ in range(blocks):
        force = interaction.solve(r).force
        wear = np.zeros(interaction.N)
        for w in range(force.shape[0]):
            own = passage_wear(params, force[w:w + 1], r, xi, zero, zero, period_m=period)
            wear += place(w, own) if place is not None else own
        r = integrate_block(r, wear, passages / blocks, relaxation)
    return r


def own_damping(params, interaction, place: Callable[[int, np.ndarray], np.ndarray] | None = None):
    """What the store of a run integrates implicitly (:func:`~railrough.components.contact.wear.wear_relaxation`),
    for the wheels of ``interaction`` as ``place`` adds their wear: ``sum_w P_w T_w``, with ``P_w`` the transform
    of ``place`` (linear and shift-invariant: a shift of the wheel's wear).  None for an explicit model."""
    if params.contact.model not in RELAXED_MODELS:
        return None
    N, wheels = interaction.N, interaction.offsets.size
    period = interaction.L if interaction.cell is not None else None
    xi, zero = np.full(1, params.contact.creepage_long), np.zeros(1)
    T = wear_relaxation(params, xi, zero, zero, period_m=period, points=N)
    if place is None:
        return wheels * T
    unit = np.zeros(N)
    unit[0] = 1.0
    return sum(np.fft.rfft(place(w, unit))[1:] for w in range(wheels)) * T


def paper_contact(params, settings=None):
    """``params`` with the paper's contact (:data:`~railrough.orchestrator.app.paper.growth.PAPER_CONTACT`) unless
    the scenario's ``settings`` name one: the studies whose figures are those of the paper's model."""
    return params if "contact.model" in (settings or {}) else params.replace(**PAPER_CONTACT)


def one_wheel(params, speed: float, min_wavelength_m: float):
    """The parameter set of a study's runs: one wheel at ``speed`` [m/s], harmonics down to ``min_wavelength_m``."""
    return params.replace(**{"operation.speed_m_s": speed, "numerics.min_wavelength_m": min_wavelength_m,
                             "operation.wheel_offsets_m": [0.0]})


def cell_levels(profile: np.ndarray, bays: int, spacing: float, equal: bool):
    """The one-third-octave bands over a cell of ``bays`` bays of mean ``spacing`` [m]: their nominal wavelengths
    [cm] and levels [dB].  For ``equal`` bays (the single bay repeated) only the bay's harmonics hold roughness:
    each band takes the bay's own level, NaN where the bay has no harmonic (the others' round-off is no level)."""
    b = band_levels(profile, bays * spacing)
    if not equal:
        return b.nominal_wavelength_cm, b.level_dB
    own = band_levels(profile[: profile.size // bays], spacing)
    by_name = dict(zip(np.round(own.nominal_wavelength_cm, 6), own.level_dB))
    return b.nominal_wavelength_cm, np.array([by_name.get(round(c, 6), np.nan) for c in b.nominal_wavelength_cm])


def band_at(cm: np.ndarray, values: np.ndarray, wanted: float) -> float:
    """The value of the band of nominal wavelength ``wanted`` [cm], NaN if there is none."""
    hit = np.flatnonzero(np.isclose(cm, wanted))
    return float(values[hit[0]]) if hit.size else float("nan")
