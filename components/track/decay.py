"""Vertical track decay rate: from the rail's Bloch waves and by EN 15461.

The track decay rate (TDR) is the attenuation of rail vibration with distance
from the excitation, in dB/m, per one-third-octave band.  ISO 3095:2013
(6.2.6, Fig. 3) sets lower limits for a track on which pass-by noise of
rolling stock is measured; EN 15461:2008+A1:2010 says how it is measured.
Here it is computed for the modelled track (the periodically supported
Timoshenko rail of :mod:`railrough.components.track.model`) in two ways.

From the Bloch waves
    On the periodic track the free vibration is a sum of Bloch waves
    ``P(x) exp(i q x)`` (``P`` of period ``L``).  The two waves that decay in
    ``+x`` have ``Im q > 0`` (:func:`railrough.components.track.receptance.bloch_wavenumbers`,
    ``exp(i q L)`` the eigenvalues of the transfer matrix over one period);
    over whole periods a wave's amplitude falls by ``exp(-Im(q) L)``, so its
    decay rate is ``20 lg(e) Im q = 8.686 Im q`` dB/m, the same at every
    position in the bay.  The far field is the least attenuated of the two
    (:func:`bloch_decay_rates`, first column): that is "the" Bloch decay rate.
    The other is the near field (the evanescent bending wave, tens of dB/m)
    and only propagates above the second cut-on of the Timoshenko rail,
    ``sqrt(kGA / rho I) / 2 pi`` (5.1 kHz for Table 1).

    Band value (:func:`bloch_band_rates`).  A single wave excited by a unit
    force has ``|A(x)|^2 = |A(0)|^2 exp(-2 Im(q) x)`` and the squared response
    integrated along the rail is ``|A(0)|^2 / (2 Im q)`` -- the quantity that
    sets the radiated power and that EN 15461 estimates.  Averaged over the
    frequencies of a band the same way as the standard averages its transfer
    functions, the band value is the harmonic mean of the decay rate weighted
    by the squared point receptance at the reference position,
    ``DR_band = <|A(0)|^2> / <|A(0)|^2 / DR(f)>``.  So for a response that
    is exactly one Bloch wave the two computations give the same band value,
    and where they differ the difference is physics (a second wave, the
    periodic modulation within a bay, the finite grid), not averaging.  A plain
    mean of ``DR(f)`` would be dominated by the highest rates in the band,
    which radiate least.

By EN 15461 (:func:`en15461_decay_rate`)
    Formula 1 of EN 15461 (Annex A derives it),
    ``DR = 4.343 / sum_n (|A(x_n)|^2 / |A(x_0)|^2) dx_n`` dB/m, from the
    one-third-octave band values ``|A(x_n)|^2`` of the transfer functions
    between the reference position ``x_0`` and the positions ``x_n`` along
    the rail (clause 6.7, Fig. 2: the accelerometer at mid-span, the hammer
    at 0, 1/4, 1/2, ... 2 1/2, 3, 3 1/2, 4, 5, 6, 7, 8, 10, 12, 16, 20, 24,
    30, 36, 42, 48, 54 and 66 sleeper spans from it, 29 positions); each
    position stands for the rail from halfway to its neighbours, the first
    from 0 and the last symmetrically about itself (A.2,
    :func:`en15461_intervals`).  By reciprocity the load is put at the
    reference and the response read at the positions
    (:func:`railrough.components.track.receptance.transfer_receptances`).  The band
    value of ``|A|^2`` is its mean over the band in linear frequency (the
    lines of an FFT analyser), here by the midpoint rule
    (:func:`band_frequencies`).  The standard puts the reference at mid-span;
    the same grid with the reference above a sleeper is computed too (its
    whole-span positions are then all above sleepers).

Assumptions of the formula: a single wave decaying exponentially from the
reference, and a grid long enough to capture it (its floor
``4.343 / x_max``, Formula 2, 0.11 dB/m for 0.6 m sleepers; a rate below
twice the floor is an upper bound only).

References
----------
EN 15461:2008+A1:2010, Railway applications - Noise emission -
Characterisation of the dynamic properties of track sections for pass by
noise measurements (Formula 1, Annex A, clause 6.7 and Fig. 2).  The grid of
Fig. 2 as transcribed in the MIT-licensed ``phonometry`` package
(``environment/sources/track_decay.py``, J.M. Requena Plens), the same as in
the ``rolland`` track-vibration package.
ISO 3095:2013, Acoustics - Railway applications - Measurement of noise
emitted by railbound vehicles (6.2.6, Fig. 3: lower limits of the decay rate).
D.J. Thompson, Railway Noise and Vibration, Elsevier 2009, Sec. 3.6 and 5.5
(decay rates of waves on the track; the formula's single-wave assumption).
C.J.C. Jones, D.J. Thompson, R.J. Diehl, "The use of decay rates to analyse
the performance of railway track in rolling noise generation", J. Sound Vib.
293 (2006) 485-495.
D.J. Thompson, W. Sun, M. Toward et al., "Comparison of methods for
estimating track decay rate" (University of Southampton, eprints 506978):
the EN 15461 rate is higher than that of the principal wave; a reference
above a sleeper instead of at mid-span can differ a lot.
Mead, J. Sound Vib. 190 (1996) 495-524 (waves in periodic structures).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass

import numpy as np

from ..data import read_text
from ..roughness import band_centre, band_edges
from .model import TrackModel
from .receptance import bloch_wavenumbers, transfer_receptances

__all__ = [
    "DB_PER_NEPER",
    "EN15461_CONSTANT_DB",
    "EN15461_SPANS",
    "Bands",
    "DecayRates",
    "third_octave_bands",
    "nominal_frequency",
    "band_frequencies",
    "band_mean",
    "en15461_positions",
    "en15461_intervals",
    "en15461_decay_rate",
    "en15461_floor",
    "bloch_decay_rates",
    "bloch_band_rates",
    "track_decay_rates",
    "iso3095_decay_limit",
    "iso3095_vertical_limit_for",
]

#: dB per neper of amplitude, ``20 lg e`` = 8.686: a wave ``exp(i q x)`` decays ``8.686 Im q`` dB/m.
DB_PER_NEPER = 20.0 / math.log(10.0)
#: ``10 lg e`` as EN 15461 prints it in Formula 1 (half of 8.686: the sum is of squared amplitudes).
EN15461_CONSTANT_DB = 4.343
#: EN 15461 clause 6.7 and Fig. 2: the 29 positions, in sleeper spans from the reference (accelerometer).
EN15461_SPANS = (
    0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5,
    3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0,
    10.0, 12.0, 16.0, 20.0, 24.0, 30.0, 36.0, 42.0, 48.0, 54.0, 66.0,
)

#: Preferred (R10) mantissas of the nominal one-third-octave frequencies (IEC 61260-1, ISO 266).
_R10 = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


# ------------------------------------------------------------- bands ----

@dataclass(frozen=True)
class Bands:
    """One-third-octave frequency bands (base 10, IEC 61260-1).

    Attributes
    ----------
    j : (B,) int array
        Band index: exact centre ``10^(j/10)`` Hz (``j = 20`` is 100 Hz), the
        same convention as the wavenumber bands of :mod:`railrough.components.roughness`.
    nominal_Hz : (B,) array
        Nominal centre frequencies (100, 125, 160, ... Hz).
    centre_Hz, lower_Hz, upper_Hz : (B,) arrays
        Exact centre and edges ``10^((j -+ 1/2)/10)`` Hz.
    """

    j: np.ndarray
    nominal_Hz: np.ndarray
    centre_Hz: np.ndarray
    lower_Hz: np.ndarray
    upper_Hz: np.ndarray


def nominal_frequency(j) -> np.ndarray:
    """Nominal centre frequency [Hz] of band ``j``: the R10 preferred number nearest ``10^(j/10)``."""
    jj = np.asarray(j, dtype=int)
    mant = np.array(_R10)[np.mod(jj, 10)]
    return mant * 10.0 ** np.floor_divide(jj, 10).astype(float)


def third_octave_bands(f_min_Hz: float = 100.0, f_max_Hz: float = 5000.0) -> Bands:
    """The one-third-octave bands whose nominal centres lie in ``[f_min_Hz, f_max_Hz]``.

    The default, 100 Hz to 5 kHz, is the range EN 15461 (6.6) asks for: 18 bands.
    """
    if not 0.0 < f_min_Hz <= f_max_Hz:
        raise ValueError(f"bands: need 0 < f_min_Hz <= f_max_Hz, got {f_min_Hz!r}, {f_max_Hz!r}")
    j = np.arange(int(math.floor(10 * math.log10(f_min_Hz))) - 1, int(math.ceil(10 * math.log10(f_max_Hz))) + 2)
    nominal = nominal_frequency(j)
    keep = (nominal >= f_min_Hz * (1 - 1e-9)) & (nominal <= f_max_Hz * (1 + 1e-9))
    j = j[keep]
    lo, hi = band_edges(j)
    return Bands(j=j, nominal_Hz=nominal[keep], centre_Hz=band_centre(j), lower_Hz=lo, upper_Hz=hi)


def band_frequencies(bands: Bands, points: int) -> np.ndarray:
    """Sample frequencies [Hz], shape ``(B, points)``: midpoints of ``points`` equal parts of each band.

    The band mean of a quantity over linear frequency, ``(1/(f_u - f_l)) int g df``,
    is then the plain mean of its samples (midpoint rule): :func:`band_mean`.
    """
    if int(points) < 1:
        raise ValueError(f"points per band = {points!r}: must be >= 1")
    t = (np.arange(int(points)) + 0.5) / int(points)
    return bands.lower_Hz[:, None] + t[None, :] * (bands.upper_Hz - bands.lower_Hz)[:, None]


def band_mean(values: np.ndarray) -> np.ndarray:
    """Band means of samples taken at :func:`band_frequencies` (the last axis is the samples of a band)."""
    return np.mean(values, axis=-1)


# ---------------------------------------------------------- EN 15461 ----

def en15461_positions(spacing_m: float) -> np.ndarray:
    """The 29 distances of EN 15461 Fig. 2 [m] from the reference, for sleeper spacing ``spacing_m``."""
    if not spacing_m > 0.0:
        raise ValueError(f"sleeper spacing = {spacing_m!r}: must be > 0")
    return np.asarray(EN15461_SPANS) * spacing_m


def en15461_intervals(distances) -> np.ndarray:
    """The length of rail ``dx_n`` each position stands for (EN 15461 A.2).

    From halfway to the previous position to halfway to the next; the first
    (the reference, at 0) from 0, the last symmetrically about itself.
    """
    x = np.asarray(distances, dtype=float)
    if x.ndim != 1 or x.size < 2 or x[0] != 0.0 or np.any(np.diff(x) <= 0.0):
        raise ValueError("EN 15461 positions: need at least two, the first at 0 m, strictly increasing")
    mid = 0.5 * (x[1:] + x[:-1])
    lower = np.concatenate([[0.0], mid])
    upper = np.concatenate([mid, [x[-1] + 0.5 * (x[-1] - x[-2])]])
    return upper - lower


def en15461_decay_rate(distances, mean_square) -> np.ndarray:
    """EN 15461 Formula 1: ``DR = 4.343 / sum_n (|A(x_n)|^2 / |A(x_0)|^2) dx_n`` [dB/m].

    Parameters
    ----------
    distances : (N,) array_like
        Positions [m] from the reference, the first 0 (:func:`en15461_positions`).
    mean_square : (N, ...) array_like
        Band values ``|A(x_n)|^2`` of the transfer functions (any unit: only
        ratios to the first row enter), one row per position.

    Returns
    -------
    ndarray, shape ``mean_square.shape[1:]``
    """
    a2 = np.asarray(mean_square, dtype=float)
    dx = en15461_intervals(distances)
    if a2.shape[0] != dx.size:
        raise ValueError(f"EN 15461: {a2.shape[0]} rows of responses for {dx.size} positions")
    if np.any(~np.isfinite(a2)) or np.any(a2[0] <= 0.0):
        raise ValueError("EN 15461: band values must be finite and the reference one positive")
    ratio = a2 / a2[0]
    return EN15461_CONSTANT_DB / np.tensordot(dx, ratio, axes=(0, 0))


def en15461_floor(distances) -> float:
    """EN 15461 Formula 2: the least rate the grid can measure, ``4.343 / x_max`` [dB/m]."""
    return EN15461_CONSTANT_DB / float(np.asarray(distances, dtype=float)[-1])


# -------------------------------------------------------- Bloch waves ----

def bloch_decay_rates(model: TrackModel, omega) -> np.ndarray:
    """Decay rates [dB/m] of the two Bloch waves decaying in ``+x``, least attenuated first.

    ``8.686 Im q`` for the wavenumbers of
    :func:`railrough.components.track.receptance.bloch_wavenumbers` (``exp(i q L)``
    the eigenvalues of the transfer matrix over one period, ``Im q > 0``).

    Returns
    -------
    ndarray, shape ``omega.shape + (2,)``
        ``[..., 0]`` the far-field (least attenuated) wave, ``[..., 1]`` the other.
    """
    q = bloch_wavenumbers(model, np.atleast_1d(np.asarray(omega, dtype=float)))
    rates = np.sort(DB_PER_NEPER * q.imag, axis=-1)
    return rates.reshape(np.shape(omega) + (2,))


def bloch_band_rates(rates, weights) -> np.ndarray:
    """Band values of a decay rate: ``<w> / <w / DR>`` over the samples of each band (last axis).

    With ``w = |A(0)|^2`` at each frequency this is what EN 15461 gives for a
    response that is a single exponentially decaying wave of rate ``DR(f)``
    integrated to infinity (module notes).
    """
    r = np.asarray(rates, dtype=float)
    w = np.asarray(weights, dtype=float)
    return band_mean(w) / band_mean(w / r)


# ------------------------------------------------------------ the track ----

@dataclass(frozen=True)
class DecayRates:
    """Vertical decay rates of a track per one-third-octave band.

    Attributes
    ----------
    bands : Bands
    bloch_dB_per_m : (B,) array
        Far-field (least attenuated) Bloch wave, band value weighted by the
        squared mid-span point receptance (:func:`bloch_band_rates`).
    bloch_near_dB_per_m : (B,) array
        The other Bloch wave decaying in ``+x``, the same band average.
    en15461_midspan_dB_per_m : (B,) array
        EN 15461 Formula 1, reference (accelerometer) at mid-span: the standard.
    en15461_sleeper_dB_per_m : (B,) array
        The same grid with the reference above a sleeper.
    far_drop_midspan_dB, far_drop_sleeper_dB : (B,) arrays
        Band level of the reference response over that at the last position
        (EN 15461 6.7 asks for at least 10 dB).
    floor_dB_per_m : float
        EN 15461 Formula 2, ``4.343 / x_max``.
    iso3095_limit_dB_per_m : (B,) array
        ISO 3095:2013 vertical lower limit (NaN below 250 Hz, where it sets none).
    points_per_band : int
    """

    bands: Bands
    bloch_dB_per_m: np.ndarray
    bloch_near_dB_per_m: np.ndarray
    en15461_midspan_dB_per_m: np.ndarray
    en15461_sleeper_dB_per_m: np.ndarray
    far_drop_midspan_dB: np.ndarray
    far_drop_sleeper_dB: np.ndarray
    floor_dB_per_m: float
    iso3095_limit_dB_per_m: np.ndarray
    points_per_band: int


def _band_mean_square(model: TrackModel, omega: np.ndarray, x_ref: float, distances: np.ndarray) -> np.ndarray:
    """``<|A(x_n)|^2>`` per band, shape ``(N, B)``, for the load at ``x_ref`` and responses at ``x_ref + x_n``."""
    h = transfer_receptances(model, omega.ravel(), x_ref, x_ref + distances)  # (B*P, N)
    a2 = np.abs(h.reshape(omega.shape + (distances.size,))) ** 2  # (B, P, N)
    return band_mean(np.moveaxis(a2, -1, 0))


def track_decay_rates(model: TrackModel, f_min_Hz: float = 100.0, f_max_Hz: float = 5000.0,
                      points_per_band: int = 48) -> DecayRates:
    """Vertical decay rates of the modelled track by both methods (module notes).

    Parameters
    ----------
    model : TrackModel
    f_min_Hz, f_max_Hz : float
        Range of nominal band centres; default the 100 Hz - 5 kHz of EN 15461.
    points_per_band : int
        Frequencies per band (midpoint rule in linear frequency).
    """
    bands = third_octave_bands(f_min_Hz, f_max_Hz)
    f = band_frequencies(bands, points_per_band)  # (B, P)
    omega = 2.0 * np.pi * f
    x = en15461_positions(model.spacing)
    mid = _band_mean_square(model, omega, 0.5 * model.spacing, x)
    slp = _band_mean_square(model, omega, 0.0, x)
    # Weights of the Bloch band value: the squared point receptance at the mid-span reference.
    h0 = transfer_receptances(model, omega.ravel(), 0.5 * model.spacing, [0.5 * model.spacing])[:, 0]
    weight = np.abs(h0.reshape(omega.shape)) ** 2
    rates = bloch_decay_rates(model, omega)  # (B, P, 2)
    return DecayRates(
        bands=bands,
        bloch_dB_per_m=bloch_band_rates(rates[..., 0], weight),
        bloch_near_dB_per_m=bloch_band_rates(rates[..., 1], weight),
        en15461_midspan_dB_per_m=en15461_decay_rate(x, mid),
        en15461_sleeper_dB_per_m=en15461_decay_rate(x, slp),
        far_drop_midspan_dB=10.0 * np.log10(mid[0] / mid[-1]),
        far_drop_sleeper_dB=10.0 * np.log10(slp[0] / slp[-1]),
        floor_dB_per_m=en15461_floor(x),
        iso3095_limit_dB_per_m=iso3095_vertical_limit_for(bands.nominal_Hz),
        points_per_band=int(points_per_band),
    )


# ------------------------------------------------------------ ISO 3095 ----

def iso3095_decay_limit() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ISO 3095:2013 lower limits of the decay rate (``components/data/iso3095_decay_limit.csv``).

    Returns
    -------
    frequency_Hz, vertical_dB_per_m, lateral_dB_per_m : (B,) arrays
        Nominal band centres 250 Hz - 5 kHz and the limits (Fig. 3, curves A and B).
    """
    text = read_text("iso3095_decay_limit.csv")
    rows = [[c.strip() for c in r] for r in csv.reader(io.StringIO(text))
            if r and not r[0].lstrip().startswith("#")]
    header, data = rows[0], rows[1:]
    if header != ["frequency_Hz", "vertical_dB_per_m", "lateral_dB_per_m"]:
        raise ValueError(f"iso3095_decay_limit.csv: unexpected header {header}")
    table = np.array([[float(c) for c in r] for r in data])
    return table[:, 0], table[:, 1], table[:, 2]


def iso3095_vertical_limit_for(nominal_Hz) -> np.ndarray:
    """The vertical limit of each nominal band centre (NaN where ISO 3095 sets none)."""
    f, vertical, _ = iso3095_decay_limit()
    out = np.full(np.shape(nominal_Hz), np.nan)
    for i, fn in enumerate(np.atleast_1d(nominal_Hz)):
        match = np.flatnonzero(np.isclose(f, fn, rtol=1e-6))
        if match.size:
            out.flat[i] = vertical[match[0]]
    return out
