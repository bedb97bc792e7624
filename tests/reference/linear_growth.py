"""The linear growth rates of a set of the profile's harmonics: the eigenvalues of the growth loop's Jacobian.

A passage's wear through the track's force and the contact, ``w(r)``, for a roughness of 1 nm in the cosine
and the sine of each harmonic (the wear's change over the smooth rail's, the harmonics' cosine and sine
coefficients); the profile grows by ``dr/dN = -w``, so the eigenvalues of ``-dw/dr`` are the growth rates
[1 per passage] of the modes the harmonics make together (the track's force couples each harmonic to those a
bay harmonic or two away).  Computed by finite differences, independently of the runner's blocks.
"""

from __future__ import annotations

import numpy as np

from railrough.components.contact.wear import passage_wear
from railrough.components.track.interaction import WheelTrackInteraction

__all__ = ["linear_growth"]


def linear_growth(params, harmonics, creepage_long=1e-3, amplitude=1e-9) -> np.ndarray:
    """The growth rates [1 per passage] of the modes of ``harmonics`` (of the scenario's bay and grid), largest
    real part first (complex: a pair of modes turns along the rail)."""
    n = np.asarray(harmonics)
    points = params.numerics.grid_points
    x = np.arange(points) * params.period_m / points
    sim = WheelTrackInteraction(params)

    def wear(r):
        force = np.clip(sim.solve(r).force, 0.0, None)
        return passage_wear(params, force, r, [creepage_long], [0.0], [0.0])

    w0 = wear(np.zeros(points))
    columns = []
    for phase in (0.0, -np.pi / 2):
        for k in n:
            spec = np.fft.rfft(wear(amplitude * np.cos(2 * np.pi * k * x / params.period_m + phase)) - w0)[n]
            columns.append(np.concatenate([spec.real, -spec.imag]) * 2 / points / amplitude)
    rates = np.linalg.eigvals(-np.array(columns).T)
    return rates[np.argsort(-rates.real)]
