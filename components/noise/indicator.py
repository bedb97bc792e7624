"""From roughness to noise: wheel roughness, combined and effective roughness, and a track-noise indicator.

Per one-third-octave wavelength band ``j`` (centre ``10^(j/10)`` cycles per
metre, as in :mod:`railrough.components.roughness`):

Wheel roughness
    A band spectrum of the wheel tread, dB re 1 um: the published spectra of
    three tread types (:data:`WHEEL_TYPES`, Commission Directive (EU)
    2015/996, Annex II, Table G-1; ``components/data/cnossos_wheel_roughness.csv``)
    or a CSV of the user's (an EN 15610 measurement: columns
    ``wavelength_cm, level_dB``, the nominal wavelengths of the bands),
    :func:`wheel_roughness`.

Combined roughness
    Wheel and rail roughness excite the contact together and are
    uncorrelated, so their mean squares add (the energy sum):
    ``L_c = 10 lg(10^(L_rail/10) + 10^(L_wheel/10))`` (:func:`combined_level`).
    A band the rail grid does not resolve (no harmonic in it) or the wheel
    spectrum does not cover has no combined level (NaN); a resolved band
    without rail roughness (a smooth rail) contributes no energy.

Effective roughness
    The combined roughness through the contact filter
    (:mod:`railrough.components.contact.filter`): ``L_eff = L_c + A``.

Frequency
    A wavelength ``lambda`` excites ``f = c / lambda`` at the speed ``c``: the
    band centre ``c 10^(j/10)`` Hz (:func:`excited_frequency`).

Track noise indicator (:func:`track_noise_indicator`)
    For a given roughness the rail's vibration at the contact is nearly the
    roughness itself where the track is the more compliant of the wheel and
    the track, and the sound power the rail radiates is proportional to the
    mean-square velocity integrated along the rail, which for a wave decaying
    at ``D`` dB/m is ``|v(0)|^2 / (2 D / 8.686)``: ``W ~ omega^2 r_eff^2 sigma / D``
    (Thompson 2009, Sec. 3.6 and 5.5; Jones, Thompson and Diehl 2006: for a
    given roughness the track's sound power falls as ``10 lg D`` as the decay
    rate ``D`` rises).  Per frequency band, in dB with an arbitrary reference,
    ``L_W = L_eff + 20 lg(f / 1 Hz) - 10 lg(D / 1 dB/m) [+ A-weighting]``, the
    overall level the energy sum over the bands; compared between tracks as a
    difference.  Assumptions: the rail's vibration at the contact point per
    unit effective roughness and the radiation efficiency ``sigma`` do not
    change between the tracks compared (rail receptance above the wheel's and
    the contact spring's; radiation from the rail alone, vertical vibration
    only, no sleeper radiation); ``D`` the vertical decay rate in the band of
    ``f``.

References
----------
Commission Directive (EU) 2015/996, Annex II (CNOSSOS-EU), Sec. 2.3 and
Appendix G (Table G-1, wheel roughness; the contact filter).
EN 15610:2009 (rail and wheel roughness measurement, one-third-octave levels).
D.J. Thompson, Railway Noise and Vibration, Elsevier 2009, Sec. 3.6, 5.5
(track radiation and decay rate), Sec. 5.4 (contact filter).
C.J.C. Jones, D.J. Thompson, R.J. Diehl, "The use of decay rates to analyse
the performance of railway track in rolling noise generation", J. Sound Vib.
293 (2006) 485-495.
N. Vincent, P. Bouvet, D.J. Thompson, P.E. Gautier, "Theoretical optimisation
of track components to reduce rolling noise", J. Sound Vib. 193 (1996) 161-171.
IEC 61672-1:2013 (A-weighting, Annex E).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..data import read_text
from ..roughness import band_centre, nominal_wavelength_cm

__all__ = [
    "WHEEL_TYPES",
    "WheelRoughness",
    "wheel_roughness",
    "levels_for_bands",
    "energy_sum",
    "combined_level",
    "effective_level",
    "excited_frequency",
    "frequency_band",
    "a_weighting_dB",
    "track_noise_indicator",
    "cnossos_contact_filter",
]

#: The published wheel roughness spectra: kind -> column of ``cnossos_wheel_roughness.csv``.
WHEEL_TYPES = {"cast_iron": "cast_iron_dB", "composite": "composite_dB", "disc": "disc_dB"}
_WHEEL_SOURCE = "Commission Directive (EU) 2015/996, Annex II, Table G-1"


@dataclass(frozen=True)
class WheelRoughness:
    """A wheel roughness band spectrum.

    Attributes
    ----------
    j : (B,) int array
        Band indices.
    level_dB : (B,) array
        Levels, dB re 1 um.
    source : str
        Where the spectrum comes from (the table, or the file).
    """

    j: np.ndarray
    level_dB: np.ndarray
    source: str


def _rows(text: str) -> list[tuple[int, list[str]]]:
    out = []
    for number, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        out.append((number, [c.strip() for c in row]))
    return out


def _band_of_cm(cm: float, where: str) -> int:
    """The band whose nominal wavelength is ``cm`` (ValueError naming ``where`` otherwise)."""
    if not (math.isfinite(cm) and cm > 0.0):
        raise ValueError(f"{where}: wavelength {cm!r} cm: must be a positive nominal band wavelength")
    j = int(round(10.0 * math.log10(100.0 / cm)))
    if abs(float(nominal_wavelength_cm(j)) - cm) > 1e-9 * cm:
        raise ValueError(f"{where}: {cm:g} cm is not the nominal wavelength of a one-third-octave band "
                         f"(the nearest is {float(nominal_wavelength_cm(j)):g} cm)")
    return j


def wheel_roughness(kind: str, file: str | Path | None = None) -> WheelRoughness:
    """The wheel roughness of ``kind``: one of :data:`WHEEL_TYPES`, or ``csv`` (``file``).

    A file has a header row ``wavelength_cm,level_dB`` and one row per band (nominal wavelengths in cm,
    as EN 15610 names the bands, e.g. 12.5, 3.15, 0.315; levels in dB re 1 um); lines starting with ``#``
    are comments.

    Raises
    ------
    ValueError
        Naming the file, the line and the value.
    """
    if kind in WHEEL_TYPES:
        rows = _rows(read_text("cnossos_wheel_roughness.csv"))
        header = rows[0][1]
        col = header.index(WHEEL_TYPES[kind])
        j = np.array([_band_of_cm(float(r[0]), "cnossos_wheel_roughness.csv") for _, r in rows[1:]])
        lev = np.array([float(r[col]) for _, r in rows[1:]])
        return WheelRoughness(j=j, level_dB=lev, source=f"{_WHEEL_SOURCE} ({kind.replace('_', ' ')})")
    if kind != "csv":
        raise ValueError(f"wheel roughness kind {kind!r}: must be one of {', '.join(WHEEL_TYPES)}, csv")
    if not file:
        raise ValueError("wheel roughness 'csv' needs a file")
    path = Path(file)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: cannot be read ({getattr(exc, 'strerror', None) or exc})") from None
    rows = _rows(text)
    if not rows or [c.lower() for c in rows[0][1][:2]] != ["wavelength_cm", "level_db"]:
        raise ValueError(f"{path}: expected a header row wavelength_cm,level_dB")
    js, levels = [], []
    for number, row in rows[1:]:
        if len(row) != 2:
            raise ValueError(f"{path}, line {number}: expected 2 columns (wavelength_cm, level_dB), got {len(row)}")
        try:
            cm, level = float(row[0]), float(row[1])
        except ValueError:
            raise ValueError(f"{path}, line {number}: {','.join(row)!r} is not two numbers") from None
        if not math.isfinite(level) or not -100.0 <= level <= 60.0:
            raise ValueError(f"{path}, line {number}: level {row[1]} dB outside the allowed range [-100, 60] dB re 1 um")
        j = _band_of_cm(cm, f"{path}, line {number}")
        if j in js:
            raise ValueError(f"{path}, line {number}: the {cm:g} cm band is given twice")
        js.append(j)
        levels.append(level)
    if not js:
        raise ValueError(f"{path}: no band levels")
    return WheelRoughness(j=np.array(js), level_dB=np.array(levels), source=str(path))


def levels_for_bands(spectrum: WheelRoughness, bands) -> np.ndarray:
    """The spectrum's level in each band ``j`` of ``bands`` (NaN where it gives none)."""
    table = dict(zip(spectrum.j.tolist(), spectrum.level_dB.tolist()))
    return np.array([table.get(int(b), np.nan) for b in np.atleast_1d(bands)], dtype=float)


def energy_sum(*levels_dB) -> np.ndarray:
    """``10 lg sum 10^(L/10)`` element-wise [dB]; NaN where any level is NaN."""
    power = sum(10.0 ** (np.asarray(lev, dtype=float) / 10.0) for lev in levels_dB)
    return 10.0 * np.log10(power)


def combined_level(rail_dB, wheel_dB, rail_resolved=None) -> np.ndarray:
    """Combined (rail + wheel) roughness per band [dB re 1 um] (module notes).

    Parameters
    ----------
    rail_dB : array
        Rail band levels (NaN: no level).
    wheel_dB : array
        Wheel band levels (NaN: the spectrum does not cover the band).
    rail_resolved : bool array, optional
        Where the rail's grid resolves the band (a harmonic in it); there a NaN rail level is a smooth
        rail (no energy).  Default: every band resolved.
    """
    rail = np.asarray(rail_dB, dtype=float)
    wheel = np.broadcast_to(np.asarray(wheel_dB, dtype=float), rail.shape)
    resolved = np.ones(rail.shape, bool) if rail_resolved is None else np.broadcast_to(rail_resolved, rail.shape)
    p_rail = np.where(np.isnan(rail), 0.0, 10.0 ** (np.where(np.isnan(rail), 0.0, rail) / 10.0))
    total = p_rail + 10.0 ** (wheel / 10.0)
    with np.errstate(divide="ignore"):
        out = np.where(total > 0.0, 10.0 * np.log10(np.where(total > 0.0, total, 1.0)), np.nan)
    return np.where(resolved & ~np.isnan(wheel), out, np.nan)


def effective_level(combined_dB, filter_dB) -> np.ndarray:
    """Effective roughness: the combined level plus the contact filter [dB]."""
    return np.asarray(combined_dB, dtype=float) + np.asarray(filter_dB, dtype=float)


def excited_frequency(speed_m_s, bands) -> np.ndarray:
    """``f = c / lambda`` at each band centre ``10^(j/10)`` 1/m [Hz] (``speed_m_s`` broadcast against bands)."""
    return np.multiply.outer(np.asarray(speed_m_s, dtype=float), band_centre(np.atleast_1d(bands)))


def frequency_band(f_Hz) -> np.ndarray:
    """The one-third-octave frequency band ``n`` (exact centre ``10^(n/10)`` Hz) holding each ``f`` (NaN for a
    frequency that is not a positive number)."""
    f = np.asarray(f_Hz, dtype=float)
    ok = np.isfinite(f) & (f > 0.0)
    return np.where(ok, np.floor(10.0 * np.log10(np.where(ok, f, 1.0)) + 0.5), np.nan)


def a_weighting_dB(f_Hz) -> np.ndarray:
    """The A-weighting of IEC 61672-1:2013 (Annex E, E.6) at ``f`` [dB]."""
    f2 = np.asarray(f_Hz, dtype=float) ** 2
    c1, c2, c3, c4 = 20.598997**2, 107.65265**2, 737.86223**2, 12194.217**2
    ra = c4 * f2**2 / ((f2 + c1) * np.sqrt((f2 + c2) * (f2 + c3)) * (f2 + c4))
    return 20.0 * np.log10(ra) + 2.000


def track_noise_indicator(effective_dB, frequency_Hz, decay_dB_per_m, a_weighted: bool = False):
    """The track's radiated sound power per band and overall, in dB of an arbitrary reference (module notes).

    Parameters
    ----------
    effective_dB : array (..., B)
        Effective roughness per band [dB re 1 um].
    frequency_Hz : array (..., B)
        The frequency each band excites.
    decay_dB_per_m : array (..., B)
        The vertical track decay rate at that frequency [dB/m].
    a_weighted : bool
        Add the A-weighting at ``frequency_Hz``.

    Returns
    -------
    per_band : array (..., B)
        ``L_eff + 20 lg f - 10 lg D (+ A)`` [dB]; NaN where any input is NaN.
    overall : array (...)
        Energy sum over the bands with a value [dB]; NaN if none.
    """
    f = np.asarray(frequency_Hz, dtype=float)
    level = (np.asarray(effective_dB, dtype=float) + 20.0 * np.log10(f)
             - 10.0 * np.log10(np.asarray(decay_dB_per_m, dtype=float)))
    if a_weighted:
        level = level + a_weighting_dB(f)
    power = np.where(np.isnan(level), 0.0, 10.0 ** (np.where(np.isnan(level), 0.0, level) / 10.0))
    total = power.sum(axis=-1)
    with np.errstate(divide="ignore"):
        overall = np.where(np.isnan(level).all(axis=-1), np.nan, 10.0 * np.log10(np.where(total > 0, total, 1.0)))
    return level, overall


def cnossos_contact_filter() -> tuple[np.ndarray, dict[tuple[float, float], np.ndarray]]:
    """The contact filter table of CNOSSOS-EU (``components/data/cnossos_contact_filter.csv``, its header gives
    the source): band indices ``j`` and ``{(wheel load N, wheel diameter m): levels dB}``."""
    rows = _rows(read_text("cnossos_contact_filter.csv"))
    header = rows[0][1]
    j = np.array([_band_of_cm(float(r[0]), "cnossos_contact_filter.csv") for _, r in rows[1:]])
    out = {}
    for col, name in enumerate(header[1:], start=1):
        load, diameter = name.removeprefix("F").split("_D")
        key = (float(load.removesuffix("kN")) * 1e3, float(diameter.removesuffix("mm")) * 1e-3)
        out[key] = np.array([float(r[col]) for _, r in rows[1:]])
    return j, out
