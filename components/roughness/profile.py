"""A rail roughness profile on the grid, its growth by blocks of passages, and the store's state
(Sheng et al. 2006, Sec. 4).

The roughness ``r(x)`` is sampled on one sleeper bay ``0 <= x < L`` at ``N``
equally spaced points ``x_i = i L / N`` and is periodic in ``L`` (the paper's
assumption).  Heights are in metres; positive ``r`` is material above the mean
rail surface.

Growth
    A block of ``h`` passages with a wear depth per passage ``w(x)`` changes the
    profile to ``r - h w`` and the mean is then removed, as in the paper
    ("the mean wear of the rail has been removed from these results",
    Sec. 4.1): :func:`integrate_block`.

References
----------
Sheng et al. (2006), EN 15610 and ISO 3095: :mod:`.bands`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..config.signal_table import MAX_HEIGHT_M as _MAX_HEIGHT_M
from ..config.tables import read_profile

__all__ = ["RoughnessState", "as_profile", "remove_mean", "integrate_block", "rms", "smooth_profile",
           "profile_from_csv", "grid", "MAX_HEIGHT_M"]


def grid(points: int, length_m: float) -> np.ndarray:
    """The positions ``x_i = i L / N``, ``i = 0 .. N-1`` (m)."""
    return np.arange(points) * (length_m / points)


def as_profile(roughness: Any, name: str = "roughness") -> np.ndarray:
    r = np.asarray(roughness, dtype=float)
    if r.ndim != 1 or r.size < 2:
        raise ValueError(f"{name}: expected a 1-D array of at least 2 points, got shape {r.shape}")
    bad = np.flatnonzero(~np.isfinite(r))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{i}] = {float(r[i])!r} is not finite")
    return r


def remove_mean(roughness: Any) -> np.ndarray:
    """Return the profile minus its mean (a new array)."""
    r = as_profile(roughness)
    return r - r.mean()


def integrate_block(roughness: Any, wear: Any, passages: float, relaxation: Any = None) -> np.ndarray:
    """Roughness after a block of ``passages`` passages with constant wear per passage.

    ``r_new = r - h w``, then the mean is removed (paper, Sec. 4.1).  With ``relaxation``, the
    part of the wear that is the contact's own response to each harmonic of the profile,
    ``w_n = T_n r_n + ...``, is integrated implicitly (backward Euler on it, the rest explicit):

        r_n' = (r_n - h (w_n - T_n r_n)) / (1 + h T_n).

    A contact wears short wavelengths away in fewer passages than a block holds (``Re T_n > 0``,
    docs/contact.md "Blocks and the contact's own damping"); explicit, such a harmonic would grow
    once ``|1 - h T_n| > 1``.  Only harmonics with ``Re T_n > 0`` are treated so.

    Parameters
    ----------
    roughness : (N,) array
        Profile at the start of the block [m].
    wear : (N,) array
        Rail wear depth per passage [m]; positive removes material.
    passages : float
        Block size ``h`` (number of passages, >= 0).
    relaxation : (N // 2,) complex array, optional
        ``T_n`` for the harmonics ``n = 1 .. N // 2`` [1 per passage]: the wear per passage of the
        contact's response to a unit harmonic ``n`` of the profile (``rfft`` convention).

    Returns
    -------
    (N,) array
        The new profile [m], zero mean.
    """
    r = as_profile(roughness)
    w = as_profile(wear, "wear")
    if w.shape != r.shape:
        raise ValueError(f"wear has {w.size} points, roughness has {r.size}")
    h = float(passages)
    if not math.isfinite(h) or h < 0.0:
        raise ValueError(f"passages = {passages!r}: must be finite and >= 0")
    if relaxation is None:
        new = r - h * w
        return new - new.mean()
    T = np.asarray(relaxation, dtype=complex)
    if T.shape != (r.size // 2,):
        raise ValueError(f"relaxation has {T.size} harmonics, the profile {r.size // 2}")
    T = np.where(T.real > 0.0, T, 0.0)
    if r.size % 2 == 0:
        T[-1] = T[-1].real  # the Nyquist harmonic is real
    rh, wh = np.fft.rfft(r), np.fft.rfft(w)
    out = np.zeros_like(rh)
    out[1:] = (rh[1:] - h * (wh[1:] - T * rh[1:])) / (1.0 + h * T)
    return np.fft.irfft(out, n=r.size)


def rms(roughness: Any) -> float:
    """Root-mean-square of the profile about its mean [m]."""
    r = as_profile(roughness)
    return float(np.sqrt(np.mean((r - r.mean()) ** 2)))


def smooth_profile(points: int) -> np.ndarray:
    """A perfectly smooth rail: zeros."""
    return np.zeros(int(points))


#: Largest height a profile file may hold [m] (the signal table's bound of the roughness): measured rail
#: roughness and corrugation are micrometres to tenths of a millimetre.
MAX_HEIGHT_M = _MAX_HEIGHT_M


def profile_from_csv(path: str | Path, points: int, length_m: float) -> np.ndarray:
    """Read a profile and put it on the grid, mean removed.

    The file holds either one column ``roughness_m`` with exactly ``points``
    values (at ``x_i = i L / N``), or two columns ``x_m, roughness_m``
    (any number of rows, positions inside ``[0, L)``), linearly interpolated
    with period ``L``.  Lines starting with ``#`` are comments; a first row
    that is not numeric is a header.  Heights lie within ``+-``
    :data:`MAX_HEIGHT_M`.

    Raises
    ------
    ValueError
        Naming the file and the line or value (:func:`railrough.components.config.tables.read_profile`, the
        check the scenario check makes too).
    """
    data = read_profile(path, points, length_m).data
    if data.shape[1] == 1:
        return remove_mean(data[:, 0])
    x, r = data[:, 0], data[:, 1]
    xg = grid(points, length_m)
    out = np.interp(xg, x, r, period=length_m)
    return remove_mean(out)


class RoughnessState:
    """The evolving profile and the passages so far (the store's state).

    Parameters
    ----------
    profile : (N,) array
        Initial profile [m]; its mean is removed.
    length_m : float
        Sleeper bay ``L``.
    passages : float
        Passages already made (0 for a new rail).
    """

    def __init__(self, profile: Any, length_m: float, passages: float = 0.0):
        self.profile = remove_mean(profile)
        self.length_m = float(length_m)
        self.passages = float(passages)

    def advance(self, wear: Any, passages: float, relaxation: Any = None) -> np.ndarray:
        """Apply a block of ``passages`` passages with wear per passage ``wear`` (:func:`integrate_block`)."""
        self.profile = integrate_block(self.profile, wear, passages, relaxation)
        self.passages += float(passages)
        return self.profile

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready copy of the state (floats round-trip exactly)."""
        return {"profile": self.profile.tolist(), "length_m": self.length_m, "passages": self.passages}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "RoughnessState":
        state = cls.__new__(cls)
        state.profile = as_profile(data["profile"], "profile").copy()
        state.length_m = float(data["length_m"])
        state.passages = float(data["passages"])
        return state
