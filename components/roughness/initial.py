"""Initial roughness profiles: smooth, from a file, or random with prescribed band levels
(Sheng et al. 2006, Sec. 4).

Initial roughness
    Smooth (zero), a profile from a CSV file (periodically interpolated onto the
    grid), or a random profile whose band levels equal prescribed levels
    exactly (seeded, reproducible): :func:`initial_roughness`.

References
----------
Sheng et al. (2006), EN 15610 and ISO 3095: :mod:`.bands`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import numpy as np

from .bands import R0_M, band_centre, band_of_harmonics, iso3095_limit
from .profile import profile_from_csv, smooth_profile

__all__ = ["random_profile", "initial_roughness"]


def random_profile(
    points: int,
    length_m: float,
    levels_dB: Mapping[int, float],
    seed: int,
) -> np.ndarray:
    """A random periodic profile whose band levels equal ``levels_dB`` exactly.

    Every harmonic ``1 <= n < N/2`` gets a uniformly random phase and a
    Rayleigh-distributed amplitude; the amplitudes of each band are then
    scaled so that the band's mean square equals ``r0^2 10^(L_j/10)``.  Bands
    not in ``levels_dB`` get no energy.  The Nyquist harmonic is left at zero
    (its phase is not free).

    Parameters
    ----------
    points, length_m : grid
    levels_dB : mapping of band index ``j`` to level (dB re 1 um)
    seed : int
        Seed of :func:`numpy.random.default_rng`; equal seeds give equal profiles.

    Raises
    ------
    ValueError
        If a prescribed band contains no harmonic ``1 <= n < N/2`` of the grid.
    """
    rng = np.random.default_rng(int(seed))
    nmax = (points - 1) // 2
    n = np.arange(1, nmax + 1)
    phase = rng.uniform(0.0, 2.0 * np.pi, n.size)
    amp = rng.rayleigh(1.0, n.size)
    jn = band_of_harmonics(n, length_m)
    scaled = np.zeros(n.size)
    for j, level in levels_dB.items():
        sel = jn == int(j)
        if not np.any(sel):
            raise ValueError(
                f"band {j} (centre {band_centre(j):.4g} 1/m) contains no harmonic of a "
                f"{points}-point grid over {length_m} m"
            )
        target = R0_M**2 * 10.0 ** (float(level) / 10.0)
        current = 0.5 * np.sum(amp[sel] ** 2)
        scaled[sel] = amp[sel] * math.sqrt(target / current)
    c = np.zeros(points // 2 + 1, dtype=complex)
    c[1 : nmax + 1] = 0.5 * scaled * np.exp(1j * phase) * points
    return np.fft.irfft(c, n=points)


def initial_roughness(
    kind: str,
    points: int,
    length_m: float,
    *,
    file: str | Path | None = None,
    seed: int = 0,
    levels_dB: Mapping[int, float] | None = None,
    level_offset_dB: float = 0.0,
) -> np.ndarray:
    """Initial profile by kind: ``"smooth"``, ``"csv"`` (``file``) or ``"random"``.

    For ``"random"`` the band levels default to the ISO 3095 limit
    (for the bands the grid resolves below the Nyquist harmonic);
    ``level_offset_dB`` is added to every prescribed band level.
    """
    if kind == "smooth":
        return smooth_profile(points)
    if kind == "csv":
        if not file:
            raise ValueError("initial roughness 'csv' needs a file")
        return profile_from_csv(file, points, length_m)
    if kind == "random":
        if levels_dB is None:
            jl, _, lev = iso3095_limit()
            nmax = (points - 1) // 2
            have = set(band_of_harmonics(np.arange(1, nmax + 1), length_m).tolist())
            levels_dB = {int(j): float(v) for j, v in zip(jl, lev) if int(j) in have}
        shifted = {int(j): float(v) + float(level_offset_dB) for j, v in levels_dB.items()}
        return random_profile(points, length_m, shifted, seed)
    raise ValueError(f"initial roughness kind {kind!r}: must be one of smooth, csv, random")


# ----------------------------------------------------------- the state ----

