"""The contact filter: how the wheel/rail contact patch averages roughness, per wavelength band.

A point contact would follow every wavelength of the roughness.  A patch of
length ``2a`` averages the roughness of wavelengths near and below ``2a``:
the wheel's approach to the rail, the "equivalent roughness" that excites the
wheel and the track, is a weighted mean of the roughness under the patch.
The contact filter is the ratio of the equivalent to the actual roughness, in
power, per one-third-octave wavelength band: ``A = 10 lg <|H(k)|^2>`` dB
(0 dB for wavelengths much longer than the patch, negative for shorter
ones).  Here ``k = 2 pi / lambda`` and ``a`` the patch half-length along the
rail.

Distributed point-reacting springs (DPRS)
    Remington and Webb (1996) replace the elastic bodies by a bed of
    independent springs over the contact; the bed's approach is half the
    Hertzian approach (so that its contact area is the Hertzian one) and its
    stiffness gives the static load.  Ford and Thompson (2006) reduce it to
    one line of roughness along the rail (a "2D DPRS"): with the roughness
    uniform across the width, the bed integrated across the ellipse gives a
    force per unit length ``K u^(3/2)``, ``u`` the local overlap on the
    centre line.  For small roughness the approach follows the roughness
    weighted by ``sqrt(1 - x^2/a^2)``, whose transform is
    ``H = 2 J1(ka) / (ka)`` (:func:`dprs_response`): the filter of a
    circular patch with roughness fully correlated across it (Remington 1987).
    With the roughness uncorrelated across the width, the patch is cut into
    strips of equal width, each with its own roughness of the same spectrum:
    a linear spring bed averages each strip over its own chord ``2 a_i``,
    ``H_i = sin(k a_i)/(k a_i)``, weighted by the strip's share of the area,
    and the powers of independent strips add:
    ``|H|^2 = sum_i w_i^2 H_i^2``.  Independent strips at long wavelengths
    are a bound, not a rail: there ``|H|^2 -> sum w_i^2`` (about ``-10 lg N``
    for ``N`` strips), where measured lines are correlated.
    :func:`dprs_equivalent_roughness` solves the nonlinear bed (contact lost
    where the overlap is negative) for large roughness, which Ford and
    Thompson found the 2D DPRS to handle.

The elastic half-space, linearised
    For small roughness on a fixed contact area, the reciprocal theorem makes
    the approach at constant load the mean of the roughness weighted by the
    pressure under a rigid flat punch of the contact's shape.  Under an
    elliptical punch that pressure, ``1/sqrt(1 - x^2/a^2 - y^2/b^2)``,
    integrated across the width is uniform along the rail: ``H = sin(ka)/(ka)``
    (roughness correlated across the width; Boussinesq's half-space, the
    reference Ford and Thompson compare the 2D DPRS with).  Under the 2D
    strip punch of a line contact (plane strain, uniform across the width)
    it is ``1/sqrt(1 - x^2/a^2)``: ``H = J0(ka)`` (:func:`rigid_punch_response`).

railrough's own 2D non-Hertzian contact
    :func:`nonhertz_response` puts a sinusoid of each wavelength under the
    2D normal contact of :mod:`railrough.components.contact.nonhertz`
    (half-plane, force per width ``F/2b``) at several phases, at constant
    load, and takes the first harmonic of the approach: at constant load the
    approach changes by ``dF/k_H`` where a contact held at constant approach
    changes its force by ``dF``, and for a point contact (no patch) it
    changes by the roughness itself, so the ratio is the force fluctuation
    relative to that of a point contact.  Small amplitudes keep the contact
    linear; it tends to ``J0(ka)`` (the strip punch) with ``a`` the line
    contact's half-length.

Band values: the mean of ``|H|^2`` over the band in wavenumber (midpoint
rule, :func:`band_filter`), as for a roughness spectrum flat within the band.

References
----------
J.P. Remington, "Wheel/rail rolling noise, I: Theoretical analysis", J.
Acoust. Soc. Am. 81 (1987) 1805-1823 (the averaging filter ``2 J1(ka)/ka``).
P.J. Remington, J.D. Webb, "Estimation of wheel/rail interaction forces in the
contact area due to roughness", J. Sound Vib. 193 (1996) 83-102 (DPRS).
R.A.J. Ford, D.J. Thompson, "Simplified contact filters in wheel/rail noise
prediction", J. Sound Vib. 293 (2006) 807-818 (the 2D DPRS; within 3 dB of a
Boussinesq analysis per one-third-octave band).
D.J. Thompson, Railway Noise and Vibration, Elsevier 2009, Sec. 5.4 (contact
filter).
K.L. Johnson, Contact Mechanics, Cambridge 1985, Sec. 3.8 (elliptical flat
punch) and 2.8 (2D flat punch).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import j0, j1

from ..roughness import band_edges, nominal_wavelength_cm
from .hertz import hertz_ellipse, hertz_line
from .nonhertz import line_contact

__all__ = [
    "METHODS",
    "ContactFilter",
    "dprs_response",
    "strip_layout",
    "rigid_punch_response",
    "nonhertz_response",
    "dprs_equivalent_roughness",
    "dprs_sinusoid_response",
    "band_wavenumbers",
    "band_filter",
    "contact_filter",
]

#: The methods of :func:`contact_filter`.
METHODS = ("dprs", "dprs_uncorrelated", "nonhertz", "elastic_ellipse", "elastic_strip")


def _sinc(x: np.ndarray) -> np.ndarray:
    return np.sinc(np.asarray(x) / np.pi)


def _jinc(x: np.ndarray) -> np.ndarray:
    """``2 J1(x)/x`` with its limit 1 at 0."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-8
    return np.where(small, 1.0 - x**2 / 8.0, 2.0 * j1(np.where(small, 1.0, x)) / np.where(small, 1.0, x))


def strip_layout(strips: int) -> tuple[np.ndarray, np.ndarray]:
    """Strips of equal width across an ellipse: each strip's half-chord ``a_i/a`` and area share ``w_i``.

    Strip ``i`` of ``N`` has its centre at ``y_i = b (-1 + (2i + 1)/N)``, the half-chord
    ``a_i = a sqrt(1 - y_i^2/b^2)`` (midpoint) and the share ``w_i = a_i / sum a_j``.
    """
    n = int(strips)
    if n < 1:
        raise ValueError(f"strips = {strips!r}: must be >= 1")
    y = -1.0 + (2.0 * np.arange(n) + 1.0) / n
    half = np.sqrt(1.0 - y**2)
    return half, half / half.sum()


def dprs_response(wavenumber, half_length: float, strips: int | None = None) -> np.ndarray:
    """``|H(k)|^2`` of the linearised DPRS (module notes).

    Parameters
    ----------
    wavenumber : array
        ``k = 2 pi / lambda`` [rad/m].
    half_length : float
        Patch half-length ``a`` along the rail [m] (the Hertz ellipse's).
    strips : int, optional
        None: roughness fully correlated across the width, ``(2 J1(ka)/ka)^2``.
        ``N``: ``N`` uncorrelated strips, ``sum w_i^2 sinc^2(k a_i)``.
    """
    ka = np.asarray(wavenumber, dtype=float) * float(half_length)
    if strips is None:
        return _jinc(ka) ** 2
    half, w = strip_layout(strips)
    return np.tensordot(w**2, _sinc(np.multiply.outer(half, ka)) ** 2, axes=(0, 0))


def rigid_punch_response(wavenumber, half_length: float, shape: str = "ellipse") -> np.ndarray:
    """``|H(k)|^2`` of the linearised elastic half-space (module notes).

    ``shape = "ellipse"``: the 3D elliptical contact, roughness correlated across the width,
    ``sinc^2(ka)``; ``"strip"``: the 2D line contact (plane strain), ``J0(ka)^2``.
    """
    ka = np.asarray(wavenumber, dtype=float) * float(half_length)
    if shape == "ellipse":
        return _sinc(ka) ** 2
    if shape == "strip":
        return j0(ka) ** 2
    raise ValueError(f"shape = {shape!r}: must be ellipse or strip")


def nonhertz_response(wavenumber, force_per_width: float, wheel_radius: float, e_star: float,
                      amplitude: float | None = None, phases: int = 4,
                      points_per_wavelength: int = 16) -> np.ndarray:
    """``|H(k)|^2`` from the 2D non-Hertzian normal contact on a sinusoid (module notes).

    Parameters
    ----------
    wavenumber : array
        ``k`` [rad/m].
    force_per_width : float
        Load per width ``F/2b`` [N/m].
    wheel_radius : float
        Rolling radius [m].
    e_star : float
        Contact modulus [Pa].
    amplitude : float, optional
        Sinusoid amplitude [m]; default ``1e-4 a^2/(2R)`` (linear contact).
    phases : int
        Phases of the sinusoid under the wheel (>= 3), equally spaced over one wavelength.
    points_per_wavelength : int
        Panels per wavelength (at most ``a/100`` wide).

    Returns
    -------
    array
        ``(2 |mean_m delta_m e^{-i phi_m}| / amplitude)^2``, the first harmonic of the approach.
    """
    k = np.atleast_1d(np.asarray(wavenumber, dtype=float))
    a = float(hertz_line(force_per_width, 1.0 / wheel_radius, e_star)[0])
    amp = 1e-4 * a * a / (2.0 * wheel_radius) if amplitude is None else float(amplitude)
    phi = 2.0 * np.pi * np.arange(phases) / phases
    out = np.empty(k.size)
    for i, kk in enumerate(k.ravel()):
        dx = min(2.0 * np.pi / kk / points_per_wavelength, a / 100.0)
        half = int(np.ceil(1.3 * a / dx))
        x = (np.arange(-half, half + 1)) * dx
        base = x * x / (2.0 * wheel_radius)
        delta = np.array([line_contact(x, base - amp * np.cos(kk * x + p), force_per_width, e_star).approach
                          for p in phi])
        out[i] = (2.0 * abs(np.mean(delta * np.exp(-1j * phi))) / amp) ** 2
    return out.reshape(np.shape(wavenumber))


# ------------------------------------------------------------ the nonlinear DPRS ----

def _solve_approach(gap: np.ndarray, power: float, weight: np.ndarray, target: float) -> np.ndarray:
    """The approach ``d`` of each row of ``gap`` (..., W) with ``sum weight (d - gap)_+^power = target``."""
    lo = gap.min(axis=-1)
    hi = lo + 4.0 * (np.ptp(gap, axis=-1) + 1e-12)
    # grow hi until it carries the load (the force increases with d)
    for _ in range(200):
        f = np.sum(weight * np.maximum(hi[..., None] - gap, 0.0) ** power, axis=-1)
        if np.all(f >= target):
            break
        hi = np.where(f < target, lo + 2.0 * (hi - lo), hi)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        f = np.sum(weight * np.maximum(mid[..., None] - gap, 0.0) ** power, axis=-1)
        lo, hi = np.where(f < target, mid, lo), np.where(f < target, hi, mid)
    return 0.5 * (lo + hi)


def dprs_equivalent_roughness(roughness, positions, half_length: float, wheel_radius: float,
                              strips: int | None = None, points: int = 400) -> np.ndarray:
    """The nonlinear DPRS: the wheel's approach at each position over a rough rail, minus the smooth one.

    Parameters
    ----------
    roughness : callable
        ``roughness(x)`` -> heights [m] at the rail positions ``x`` (any shape); with ``strips``,
        ``roughness(x, i)`` of strip ``i``.
    positions : array (M,)
        Wheel positions along the rail [m].
    half_length : float
        Hertz half-length ``a`` of the patch along the rail [m].
    wheel_radius : float
        Rolling radius ``R`` [m]; the bed's approach on the smooth rail is ``a^2/(2R)`` (half the Hertzian
        approach of a sphere of that radius), its width the Hertz ellipse's.
    strips : int, optional
        None: one line across the whole width (force per length ``K u^(3/2)``); ``N``: uncorrelated strips
        of linear springs.
    points : int
        Points across the patch (the window spans the overlap of the roughest position).

    Returns
    -------
    array (M,)
        Equivalent roughness [m]: the smooth rail's approach minus the approach at ``x0``, so that a
        wavelength much longer than the patch gives the roughness itself (up positive).
    """
    x0 = np.atleast_1d(np.asarray(positions, dtype=float))
    a, R = float(half_length), float(wheel_radius)
    d_w = a * a / (2.0 * R)
    grid = np.linspace(-1.0, 1.0, 2 * (points // 2) + 1)
    ds = grid[1] - grid[0]
    if strips is None:
        lines = [(0.0, None)]
        power = 1.5
    else:
        half, _ = strip_layout(strips)
        y = -1.0 + (2.0 * np.arange(strips) + 1.0) / strips
        lines = [(d_w * yi * yi, i) for i, yi in enumerate(y)]
        power = 1.0

    def gaps(scale: float, rough: bool):
        s = scale * grid
        out = []
        for offset, i in lines:
            g = s * s / (2.0 * R) + offset
            if rough:
                xs = x0[:, None] + s[None, :]
                g = g - (roughness(xs) if i is None else roughness(xs, i))
            else:
                g = np.broadcast_to(g, (x0.size, s.size))
            out.append(g)
        return np.stack(out, axis=1)  # (M, lines, W)

    # the window: the overlap of the roughest position, the smooth patch widened by the roughness
    probe = np.abs(roughness(x0[:, None] + a * grid[None, :]) if strips is None else
                   np.max([np.abs(roughness(x0[:, None] + a * grid[None, :], i)) for i in range(strips)], axis=0))
    scale = np.sqrt(2.0 * R * (d_w + 4.0 * float(probe.max()))) * 1.05
    w = np.tile(np.full(grid.size, ds * scale), len(lines))
    smooth = gaps(scale, False).reshape(x0.size, -1)
    target = float(np.sum(w * np.maximum(d_w - smooth[0], 0.0) ** power))
    d = _solve_approach(gaps(scale, True).reshape(x0.size, -1), power, w, target)
    return _solve_approach(smooth, power, w, target) - d


def dprs_sinusoid_response(wavenumber, half_length: float, wheel_radius: float, amplitude: float | None = None,
                           strips: int | None = None, phases: int = 8, points: int = 400) -> np.ndarray:
    """``|H(k)|^2`` of the nonlinear DPRS from a sinusoid of each wavenumber (the first harmonic of
    :func:`dprs_equivalent_roughness`; with ``strips``, each strip rough alone and the powers added)."""
    k = np.atleast_1d(np.asarray(wavenumber, dtype=float))
    a = float(half_length)
    amp = 1e-4 * a * a / (2.0 * wheel_radius) if amplitude is None else float(amplitude)
    x0 = np.arange(phases) / phases
    out = np.empty(k.size)
    for n, kk in enumerate(k.ravel()):
        pos = x0 * 2.0 * np.pi / kk
        if strips is None:
            eq = dprs_equivalent_roughness(lambda x: amp * np.cos(kk * x), pos, a, wheel_radius, points=points)
            out[n] = (2.0 * abs(np.mean(eq * np.exp(-2j * np.pi * x0))) / amp) ** 2
        else:
            total = 0.0
            for i in range(strips):
                eq = dprs_equivalent_roughness(lambda x, j, i=i: amp * np.cos(kk * x) * (j == i), pos, a,
                                               wheel_radius, strips=strips, points=points)
                total += (2.0 * abs(np.mean(eq * np.exp(-2j * np.pi * x0))) / amp) ** 2
            out[n] = total
    return out.reshape(np.shape(wavenumber))


# ------------------------------------------------------------ band values ----

def band_wavenumbers(j, points_per_band: int = 16) -> np.ndarray:
    """``k`` [rad/m] at the midpoints of ``points_per_band`` equal parts of each band ``j`` (B, P)."""
    lo, hi = band_edges(np.atleast_1d(np.asarray(j)))
    t = (np.arange(points_per_band) + 0.5) / points_per_band
    return 2.0 * np.pi * (lo[:, None] + t[None, :] * (hi - lo)[:, None])


def band_filter(response, j, points_per_band: int = 16) -> np.ndarray:
    """``10 lg`` of the band mean of ``response(k)`` (``|H|^2``) for each band ``j`` [dB]."""
    k = band_wavenumbers(j, points_per_band)
    return 10.0 * np.log10(np.mean(response(k), axis=-1))


@dataclass(frozen=True)
class ContactFilter:
    """A contact filter per one-third-octave wavelength band.

    Attributes
    ----------
    j : (B,) int array
        Band indices (centre ``10^(j/10)`` cycles per metre).
    nominal_wavelength_cm : (B,) array
        The bands' names.
    level_dB : (B,) array
        ``10 lg <|H|^2>`` per band (<= 0 but for round-off).
    method : str
        One of :data:`METHODS`.
    half_length_m : float
        Patch half-length along the rail the method uses (the Hertz ellipse's, or the line contact's for
        ``nonhertz`` and ``elastic_strip``).
    normal_force_N, wheel_radius_m : float
        The contact's load and rolling radius.
    """

    j: np.ndarray
    nominal_wavelength_cm: np.ndarray
    level_dB: np.ndarray
    method: str
    half_length_m: float
    normal_force_N: float
    wheel_radius_m: float


def contact_filter(method: str, j, normal_force: float, wheel_radius: float, transverse_radius: float,
                   e_star: float, contact_width: float, strips: int = 8,
                   points_per_band: int | None = None) -> ContactFilter:
    """The contact filter per band ``j`` of a contact of load ``normal_force`` [N] and rolling radius
    ``wheel_radius`` [m] on a rail head of ``transverse_radius`` [m] (the 3D Hertz ellipse), or, for
    ``nonhertz`` and ``elastic_strip``, the 2D line contact of width ``contact_width`` [m].

    ``method``: ``dprs`` (correlated across the width), ``dprs_uncorrelated`` (``strips`` strips),
    ``nonhertz`` (railrough's 2D non-Hertzian contact), ``elastic_ellipse``, ``elastic_strip`` (the
    linearised half-space, module notes).  ``points_per_band``: 64 by default, 12 for ``nonhertz``.
    """
    jj = np.atleast_1d(np.asarray(j, dtype=int))
    if method in ("nonhertz", "elastic_strip"):
        a = float(hertz_line(normal_force / contact_width, 1.0 / wheel_radius, e_star)[0])
    elif method in ("dprs", "dprs_uncorrelated", "elastic_ellipse"):
        a = float(hertz_ellipse(normal_force, 1.0 / wheel_radius, 1.0 / transverse_radius, e_star).a)
    else:
        raise ValueError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    if method == "dprs":
        fn = lambda k: dprs_response(k, a)  # noqa: E731
    elif method == "dprs_uncorrelated":
        fn = lambda k: dprs_response(k, a, strips)  # noqa: E731
    elif method == "elastic_ellipse":
        fn = lambda k: rigid_punch_response(k, a, "ellipse")  # noqa: E731
    elif method == "elastic_strip":
        fn = lambda k: rigid_punch_response(k, a, "strip")  # noqa: E731
    else:
        fn = lambda k: nonhertz_response(k, normal_force / contact_width, wheel_radius, e_star)  # noqa: E731
    ppb = points_per_band or (12 if method == "nonhertz" else 64)
    return ContactFilter(j=jj, nominal_wavelength_cm=np.asarray(nominal_wavelength_cm(jj), dtype=float).reshape(jj.shape),
                         level_dB=band_filter(fn, jj, ppb), method=method, half_length_m=a,
                         normal_force_N=float(normal_force), wheel_radius_m=float(wheel_radius))
