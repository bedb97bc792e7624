"""Spectra, one-third-octave band levels and the ISO 3095 limit of a periodic roughness profile
(Sheng et al. 2006, Figs. 6-8; EN 15610; ISO 3095).

Spectra
    Harmonic ``n`` of the bay has the wavenumber ``k_n = 2 pi n / L`` (rad/m)
    and the wavelength ``L / n``.  Writing the profile as
    ``r(x) = mean + sum_{n>=1} |r_n| cos(k_n x + phi_n)``, :func:`harmonic_spectrum`
    returns the one-sided amplitude ``|r_n|`` and the level
    ``20 lg(|r_n| / 1 um)`` (Figs. 6-8 of the paper).

    One-third-octave band levels in the style of EN 15610:2009 are
    ``L_j = 10 lg(r_rms,j^2 / r0^2)``, ``r0 = 1 um``, where ``r_rms,j^2`` is the
    mean-square roughness of the harmonics in band ``j``.  Band ``j`` has the
    centre wavenumber (in cycles per metre, i.e. inverse wavelength)
    ``f_j = 10^(j/10) 1/m`` and the edges ``10^((j - 1/2)/10)`` (inclusive) and
    ``10^((j + 1/2)/10)`` (exclusive); harmonic ``n`` belongs to the band that
    contains ``n / L``.  Because the bands tile the axis, the band mean
    squares add up to the mean-square of the profile about its mean (Parseval).

Band names
    A band is named by its nominal wavelength (EN 15610, ISO 3095): ``1 / f_j``
    rounded to the R10 preferred numbers (ISO 3) of the standards' tables,
    :func:`nominal_wavelength_cm`: ``j = 2, 3, 4, 5, ...`` are 63, 50, 40,
    31.5, 25, 20, 16, 12.5, 10, 8, 6.3, 5, 4, 3.15, 2.5, 2, 1.6, 1.25, 1, 0.8,
    0.63 ... cm; 40 cm is ``j = 4`` (``1 / f_4 = 39.8 cm``) and 31.5 cm is
    ``j = 5`` (``1 / f_5 = 31.6 cm``).

Missing levels
    A level is NaN where it is not a number: a band holding no harmonic of the
    grid (with a bay of ``L = 0.6 m`` the 40 cm band lies between the harmonics
    ``n = 1`` and ``n = 2``), and a band or harmonic without any roughness
    (``10 lg 0``, e.g. the smooth rail).  A band level is NaN too below
    :data:`LEVEL_FLOOR_DB` (-80 dB re 1 um: 0.1 nm rms, under half the atomic
    spacing of iron, 0.29 nm): no surface has roughness there, and what a
    continuum model computes there is its solvers' (the contact on the profile
    leaves the wavelengths it wears away at -107 to -133 dB on Table 1's grid,
    numbers that differ by 13 dB from grid to grid, ``docs/contact.md``).  Its
    mean square stays in :attr:`BandLevels.mean_square_m2`.  No level is ever a
    sentinel value (``-inf`` would be one too); :attr:`BandLevels.harmonics`
    tells a band without harmonics from the others.

References
----------
X. Sheng, D.J. Thompson, C.J.C. Jones, G. Xie, S.D. Iwnicki, P. Allen,
S.S. Hsu, "Simulations of roughness initiation and growth on railway rails",
J. Sound Vib. 293 (2006) 819-829.
EN 15610:2009, Railway applications - Noise emission - Rail roughness
measurement related to rolling noise generation.
ISO 3095:2013, Acoustics - Railway applications - Measurement of noise emitted
by railbound vehicles (Fig. 2, limit spectrum of rail roughness).
"""

from __future__ import annotations

import csv
import functools
import io
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..data import read_text
from .profile import as_profile

__all__ = ["R0_M", "LEVEL_FLOOR_DB", "Spectrum", "BandLevels", "harmonic_spectrum", "range_peak_to_valley",
           "band_edges", "band_centre", "nominal_wavelength_cm", "band_of_harmonics", "band_levels",
           "default_bands", "iso3095_limit", "iso3095_limit_for_bands"]

#: Reference roughness of the level scale, 1 um (EN 15610).
R0_M = 1.0e-6
#: The R10 preferred numbers 1, 1.25, ... 8 (ISO 3) in hundredths: the mantissas of the nominal values.
_R10_HUNDREDTHS = (100, 125, 160, 200, 250, 315, 400, 500, 630, 800)


@dataclass(frozen=True)
class Spectrum:
    """Harmonic spectrum of a periodic profile, harmonics ``n = 1 .. N//2``.

    Attributes
    ----------
    n : (M,) int array
        Harmonic numbers.
    wavenumber_rad_m : (M,) array
        ``k_n = 2 pi n / L``.
    wavelength_m : (M,) array
        ``L / n``.
    amplitude : (M,) complex array
        ``r_n`` with ``r(x) = mean + sum Re(r_n e^{i k_n x})``.
    amplitude_m : (M,) array
        ``|r_n|`` [m].
    mean_square_m2 : (M,) array
        Contribution of each harmonic to the mean square: ``|r_n|^2/2``
        (``|r_n|^2`` for the Nyquist harmonic of an even grid, whose phase is
        fixed by the sampling).
    level_dB : (M,) array
        ``20 lg(|r_n| / 1 um)``; NaN where ``r_n = 0``.
    """

    n: np.ndarray
    wavenumber_rad_m: np.ndarray
    wavelength_m: np.ndarray
    amplitude: np.ndarray
    amplitude_m: np.ndarray
    mean_square_m2: np.ndarray
    level_dB: np.ndarray


#: The lowest band level that is roughness [dB re 1 um]: 0.1 nm rms (module notes, "Missing levels").
LEVEL_FLOOR_DB = -80.0


def _level(power_ratio: np.ndarray, floor_dB: float = -np.inf) -> np.ndarray:
    """``10 lg`` of a power ratio; NaN where there is no power, or below ``floor_dB`` (module notes)."""
    positive = power_ratio > 0.0
    level = np.where(positive, 10.0 * np.log10(np.where(positive, power_ratio, 1.0)), np.nan)
    return np.where(level >= floor_dB, level, np.nan)


def harmonic_spectrum(roughness: Any, length_m: float) -> Spectrum:
    """Amplitude and level of every harmonic of the bay (see module notes)."""
    r = as_profile(roughness)
    npts = r.size
    c = np.fft.rfft(r) / npts
    n = np.arange(1, c.size)
    amp = 2.0 * c[1:]
    ms = 0.5 * np.abs(amp) ** 2
    if npts % 2 == 0:
        # Nyquist harmonic: r = |c| cos(pi i) contributes |c|^2 to the mean square.
        amp[-1] = c[-1]
        ms[-1] = abs(c[-1]) ** 2
    absamp = np.abs(amp)
    return Spectrum(
        n=n,
        wavenumber_rad_m=2.0 * np.pi * n / length_m,
        wavelength_m=length_m / n,
        amplitude=amp,
        amplitude_m=absamp,
        mean_square_m2=ms,
        level_dB=_level((absamp / R0_M) ** 2),
    )


#: Samples per shortest wavelength of a range on which :func:`range_peak_to_valley` finds the extremes
#: (a sinusoid's sampled peak-to-valley then errs by at most 1 - cos(pi / 64), 0.12 %).
PTV_SAMPLES = 64


def range_peak_to_valley(roughness: Any, length_m: float, ranges_m: Sequence[tuple[float, float]]) -> np.ndarray:
    """Peak-to-valley height of the profile filtered to each wavelength range, as the longitudinal
    profile acceptance after reprofiling judges it (EN 13231-3 wavelength ranges, e.g. 10-30 mm).

    The filter is the ideal band-pass of the periodic profile: the harmonics ``n`` whose wavelength
    ``L / n`` lies in ``[lo, hi)``.  The filtered profile is evaluated (by zero-padding its spectrum)
    on at least :data:`PTV_SAMPLES` points per ``lo``, and its peak-to-valley height is its maximum
    minus its minimum over the period: on one periodic bay every measuring window sees the same
    profile.

    Parameters
    ----------
    roughness : array (..., N)
        Profiles over the period ``length_m`` [m] (any leading dimensions: blocks).
    length_m : float
        The period ``L`` [m].
    ranges_m : sequence of (lo, hi)
        Wavelength ranges [m], ``0 < lo < hi``.

    Returns
    -------
    ndarray (..., len(ranges_m))
        Peak-to-valley height [m] per range; NaN for a range that holds no harmonic of the grid.
    """
    r = np.asarray(roughness, dtype=float)
    if r.ndim < 1 or r.shape[-1] < 2 or not np.all(np.isfinite(r)):
        raise ValueError(f"roughness: expected finite profiles of at least 2 points, got shape {r.shape}")
    if not (np.isfinite(length_m) and length_m > 0.0):
        raise ValueError(f"length_m = {length_m!r}: must be a positive length")
    N = r.shape[-1]
    spec = np.fft.rfft(r, axis=-1)
    n = np.arange(spec.shape[-1])
    with np.errstate(divide="ignore"):
        wavelength = np.where(n > 0, length_m / np.maximum(n, 1), np.inf)
    if N % 2 == 0:
        spec[..., -1] *= 0.5  # the Nyquist harmonic split between its two images on the finer grid
    out = np.full(r.shape[:-1] + (len(ranges_m),), np.nan)
    for i, (lo, hi) in enumerate(ranges_m):
        if not (0.0 < lo < hi):
            raise ValueError(f"ranges_m[{i}] = ({lo!r}, {hi!r}): must have 0 < lo < hi")
        edge = 1.0 - 1e-9  # a harmonic on an edge (L / n = lo or hi to round-off) is the upper range's
        keep = (wavelength >= lo * edge) & (wavelength < hi * edge) & (n > 0)
        if not keep.any():
            continue
        M = max(N, int(np.ceil(PTV_SAMPLES * length_m / lo)))
        M += M % 2
        full = np.zeros(r.shape[:-1] + (M // 2 + 1,), dtype=complex)
        full[..., : spec.shape[-1]] = np.where(keep, spec, 0.0)
        filtered = np.fft.irfft(full, n=M, axis=-1) * (M / N)
        out[..., i] = filtered.max(axis=-1) - filtered.min(axis=-1)
    return out


def band_centre(j: Any) -> np.ndarray:
    """Centre wavenumber ``10^(j/10)`` of band ``j`` in cycles per metre (1/wavelength)."""
    return 10.0 ** (np.asarray(j, dtype=float) / 10.0)


def nominal_wavelength_cm(j: Any) -> np.ndarray | float:
    """Nominal wavelength of band ``j`` in cm, as EN 15610 and ISO 3095 name the bands.

    The centre wavelength ``1 / f_j = 10^((20 - j)/10)`` cm rounded to the R10
    preferred number of its decade: 40 cm for ``j = 4``, 31.5 cm for ``j = 5``,
    3.15 cm for ``j = 15``, 0.315 cm for ``j = 25`` (module notes).

    Parameters
    ----------
    j : int or array of int
        Band indices (any integers).

    Returns
    -------
    float or array
        The nominal wavelengths [cm], each the float nearest its decimal value.
    """
    e = 20 - np.asarray(j, dtype=int)
    mantissa = np.array(_R10_HUNDREDTHS)[np.mod(e, 10)]
    power = np.floor_divide(e, 10) - 2
    up = 10.0 ** np.maximum(power, 0)
    down = 10.0 ** np.maximum(-power, 0)
    out = mantissa * up / down
    return float(out) if out.ndim == 0 else out


def band_edges(j: Any) -> tuple[np.ndarray, np.ndarray]:
    """Lower (inclusive) and upper (exclusive) edges of band ``j`` in cycles per metre."""
    jj = np.asarray(j, dtype=float)
    return 10.0 ** ((jj - 0.5) / 10.0), 10.0 ** ((jj + 0.5) / 10.0)


def band_of_harmonics(n: Any, length_m: float) -> np.ndarray:
    """Band index ``j`` of harmonics ``n`` (the band containing ``n / L``)."""
    f = np.asarray(n, dtype=float) / length_m
    j = np.floor(10.0 * np.log10(f) + 0.5).astype(int)
    # Guard the edges against rounding in log10: enforce lo <= f < hi.
    lo, hi = band_edges(j)
    j = np.where(f < lo, j - 1, j)
    lo, hi = band_edges(j)
    j = np.where(f >= hi, j + 1, j)
    return j


@dataclass(frozen=True)
class BandLevels:
    """One-third-octave band levels.

    Attributes
    ----------
    j : (B,) int array
        Band indices; centre ``10^(j/10)`` cycles/m.
    nominal_wavelength_cm : (B,) array
        The band's name: its nominal wavelength (:func:`nominal_wavelength_cm`).
    centre_wavenumber_1_m : (B,) array
        Centre wavenumber (cycles per metre).
    centre_wavelength_m : (B,) array
        ``1 / centre``.
    mean_square_m2 : (B,) array
        Mean-square roughness of the harmonics in each band.
    harmonics : (B,) int array
        Number of harmonics of the bay inside each band.
    level_dB : (B,) array
        ``10 lg(r_rms^2 / r0^2)``; NaN for a band without harmonics, without roughness, below
        :data:`LEVEL_FLOOR_DB` or reaching below the wear's shortest wavelength.
    """

    j: np.ndarray
    nominal_wavelength_cm: np.ndarray
    centre_wavenumber_1_m: np.ndarray
    centre_wavelength_m: np.ndarray
    mean_square_m2: np.ndarray
    harmonics: np.ndarray
    level_dB: np.ndarray


def default_bands(points: int, length_m: float) -> np.ndarray:
    """The bands covering every harmonic ``n = 1 .. N//2`` of the grid."""
    jb = band_of_harmonics([1, points // 2], length_m)
    return np.arange(jb[0], jb[1] + 1)


def band_levels(roughness: Any, length_m: float, bands: Sequence[int] | None = None,
                spectrum: Spectrum | None = None, shortest_m: float = 0.0) -> BandLevels:
    """One-third-octave band levels of a periodic profile (see module notes).

    Parameters
    ----------
    roughness : (N,) array
        Profile [m].
    length_m : float
        Period ``L`` [m].
    bands : sequence of int, optional
        Band indices ``j``; default: all bands containing harmonics of the grid.
    spectrum : Spectrum, optional
        The profile's :func:`harmonic_spectrum`, if the caller has it already.
    shortest_m : float
        The shortest wavelength the wear that made the profile holds [m] (the contact's
        ``shortest_wavelength``; 0: all): a band reaching below it is NaN.
    """
    spec = harmonic_spectrum(roughness, length_m) if spectrum is None else spectrum
    harmonics = int(spec.n[-1]) if spec.n.size else 0
    if bands is None:
        jb = band_of_harmonics([1, harmonics], length_m)
        bands = range(jb[0], jb[1] + 1)
    j, band, inside, count, nominal, centre = _band_plan(harmonics, float(length_m),
                                                         tuple(int(b) for b in np.asarray(bands).ravel()))
    ms = np.bincount(band, weights=spec.mean_square_m2[inside], minlength=j.size)
    level = _level(ms / R0_M**2, LEVEL_FLOOR_DB)
    if shortest_m > 0.0:
        level = np.where(band_edges(j)[1] > 1.0 / shortest_m, np.nan, level)
    return BandLevels(
        j=j,
        nominal_wavelength_cm=nominal,
        centre_wavenumber_1_m=centre,
        centre_wavelength_m=1.0 / centre,
        mean_square_m2=ms,
        harmonics=count,
        level_dB=level,
    )


@functools.lru_cache(maxsize=64)
def _band_plan(harmonics: int, length_m: float, bands: tuple[int, ...]):
    """Which band each harmonic ``n = 1 .. harmonics`` falls in: ``(j, band, inside, count, nominal,
    centre)``, the same for every profile on the grid (read-only arrays, kept per grid and bands)."""
    j = np.asarray(bands, dtype=int)
    jh = band_of_harmonics(np.arange(1, harmonics + 1), length_m)
    order = np.argsort(j, kind="stable")
    pos = np.minimum(np.searchsorted(j[order], jh), max(j.size - 1, 0))
    inside = (j[order][pos] == jh) if j.size else np.zeros(jh.size, dtype=bool)
    band = order[pos[inside]]  # the position in ``bands`` of each harmonic's band
    count = np.bincount(band, minlength=j.size)
    nominal = np.asarray(nominal_wavelength_cm(j), dtype=float).reshape(j.shape)
    out = (j, band, inside, count, nominal, band_centre(j))
    for a in out:
        a.flags.writeable = False
    return out


# ------------------------------------------------------------ ISO 3095 ----

def _read_table(text: str) -> list[list[str]]:
    rows = []
    for row in csv.reader(io.StringIO(text)):
        if not row or row[0].lstrip().startswith("#"):
            continue
        rows.append([c.strip() for c in row])
    return rows


def iso3095_limit() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ISO 3095:2013 rail roughness limit (``components/data/iso3095_limit.csv``).

    Returns
    -------
    j : (B,) int array
        Band index (centre ``10^(j/10)`` cycles/m) of each nominal wavelength.
    wavelength_m : (B,) array
        Nominal centre wavelength (checked against :func:`nominal_wavelength_cm`).
    level_dB : (B,) array
        Limit level, dB re 1 um.
    """
    text = read_text("iso3095_limit.csv")
    rows = _read_table(text)
    header, data = rows[0], rows[1:]
    if header[:2] != ["wavelength_cm", "level_dB_re_1um"]:
        raise ValueError(f"iso3095_limit.csv: unexpected header {header}")
    cm = np.array([float(r[0]) for r in data])
    lev = np.array([float(r[1]) for r in data])
    j = np.rint(10.0 * np.log10(100.0 / cm)).astype(int)
    named = np.asarray(nominal_wavelength_cm(j))
    if not np.array_equal(named, cm):
        k = int(np.flatnonzero(named != cm)[0])
        raise ValueError(f"iso3095_limit.csv: {data[k][0]} cm is not the nominal wavelength of a band "
                         f"(band {j[k]} is {named[k]:g} cm)")
    return j, cm * 1.0e-2, lev


def iso3095_limit_for_bands(bands: Sequence[int]) -> np.ndarray:
    """The limit level of each band ``j`` (NaN where ISO 3095 gives none)."""
    jl, _, lev = iso3095_limit()
    table = dict(zip(jl.tolist(), lev.tolist()))
    return np.array([table.get(int(b), np.nan) for b in bands])


# ------------------------------------------------------ initial profiles ----

