"""Frictional-work wear of the rail: one passage of the wheels over a sleeper bay.

Eq. (1)/(2) of Sheng et al. (J. Sound Vib. 293, 2006): the loss of height of
the rail at x per wheel passage is

    dz(x) = (K / rho) * integral over the passage of |q(x, t) s(x, t)| dt,

K the wear constant [kg/(N m)], rho the rail density, q the tangential
traction and s the local slip velocity.  In steady rolling the frictional
power equals ``-V (xi Fx + eta Fy + phi Mz)``; for pure longitudinal
creepage the wear along a line equals ``(K/rho) |xi|`` times the tangential
force per unit width on that line (DESIGN.md, section 2).

Four tangential models (``params.contact.model``):

``steady2d``
    Quasi-steady on the actual profile: at each wheel position the 2D
    half-plane normal contact on the rail profile under the wheel and the
    steady rolling traction for that pressure, one patch solved in the
    continuum (:mod:`railrough.components.contact.chebyshev2d`; on the Hertz
    profile it is Carter's solution), a patch in pieces on panels
    (:mod:`railrough.components.contact.steady2d`); no curvature enters, so
    no finite profile makes it fail.  The default.
``carter``
    Quasi-steady: at each wheel position the Hertz line contact with
    1/R_eff = 1/R_wheel - r''(x), force per width F/(2b), Carter's closed
    form (:mod:`railrough.components.contact.carter`): the paper's contact,
    fast, and the check of ``steady2d`` on a Hertz patch.
``transient2d``
    Kalker's transient 2D theory on a rail-fixed grid
    (:mod:`railrough.components.contact.transient2d`), each rail point followed
    through the varying patch; the non-Hertzian normal solution is used
    where the rail is nearly as concave as the wheel is convex
    (1/R_eff < 0.25/R_wheel, including 1/R_eff <= 0).
``fastsim``
    The Hertz ellipse (wheel radius, rail transverse radius) and FASTSIM on
    the centre line y = 0 (:mod:`railrough.components.contact.fastsim`), with
    longitudinal, lateral creepage and spin.

The 2D models use the longitudinal creepage only.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..config import parameter_table as _table
from . import carter as _carter
from .elastic import elastic_from_params
from .fastsim import fastsim
from .fastsim_profile import profile_fastsim
from .hertz import hertz_ellipse, hertz_line, patch_curvature
from .nonhertz import line_contact
from .chebyshev2d import ProfileSlope, profile_slope
from .chebyshev2d import contacts as chebyshev_contacts
from .steady2d import WindowOverflow, steady_contacts
from .transient2d import rolling_2d

__all__ = [
    "MODELS",
    "ALONG_MODELS",
    "PassageContact",
    "passage_contact",
    "passage_wear",
    "wear_relaxation",
    "own_response",
    "saturation_creepage",
    "creep_slope",
    "fastsim_wear_rate_map",
    "low_pass",
    "shortest_wavelength",
    "steady_contact",
]

MODELS = ("steady2d", "carter", "transient2d", "fastsim")
#: the models that take a longitudinal creepage varying along the passage (one per wheel and grid point) and
#: give the tangential force per wheel and grid point (:func:`passage_contact`)
ALONG_MODELS = ("steady2d", "carter")

#: sub-elements across the patch for the quasi-steady line integrals
LINE_ELEMENTS = 200
#: fastsim: elements per Hertz half-length of the static load along the centre line: the wear within 0.1 %
#: of FASTSIM on the exact ellipse, and the linear growth of the fastest harmonics at 20 m/s within 1 % of
#: that on 320 (40: 4 % under it; ``python benchmarks/fastsim_profile.py``, sections 2 and 6)
FASTSIM_POINTS_PER_HALF_LENGTH = 120
#: fastsim: half-width of the window that moves with the wheel, in Hertz half-lengths of the largest force
#: (widened where the patch reaches its end)
FASTSIM_WINDOW_HALF_LENGTHS = 1.4
#: fastsim: the widest window, in Hertz half-lengths of the static load
FASTSIM_WIDEST_WINDOW = 20.0
#: fastsim: the shortest wavelength it sees and wears, in Hertz half-lengths of the static load (the
#: patch length): its elastic foundation couples no two points, and its own response grows the
#: wavelengths shorter than about the half-length at a rate rising with the wavenumber
#: (benchmarks/fastsim_profile.py), which a half-space damps (steady2d).  Its wear is the band-limited
#: projection: where a wheel is off the rail it may ring by a few per cent of the mean
FASTSIM_SHORTEST_HALF_LENGTHS = 2.0
#: rail points per Hertz half-length of the transient model
TRANSIENT_POINTS_PER_HALF_LENGTH = 20
#: steady2d on panels (a patch in pieces): panels per Hertz half-length of the static load (the
#: first-order error of the traction is then about 1.4 % of Carter's on a Hertzian pressure, docs/contact.md)
STEADY_POINTS_PER_HALF_LENGTH = 32
#: steady2d: half-width of the window that moves with the wheel, in Hertz half-lengths of the largest force
#: (widened where a contact reaches its end)
STEADY_WINDOW_HALF_LENGTHS = 1.4
#: steady2d: the initial contact set is where the gap is within this many times a^2/(2R) of its least
#: value (a the Hertz half-length of the force)
STEADY_INITIAL_OVERLAP = 1.0
#: steady2d: wheel positions per grid cell (the midpoint rule in the wheel's position)
STEADY_POSITIONS = 2
#: steady2d on panels: the widest window, in Hertz half-lengths of the static load
STEADY_WIDEST_WINDOW = 8.0
#: steady2d: wheel positions solved at once (bounds the memory of a batch)
STEADY_BATCH = 512
#: transient model: below this fraction of 1/R_wheel the relative curvature
#: 1/R_eff is taken as non-Hertzian (the normal pressure is then solved on the profile)
NONHERTZ_CURVATURE_FRACTION = 0.25
#: transient model: wheel advance per time step in rail cells (1: the patch edges keep
#: their position relative to the grid, which gives the smoothest steady solution)
TRANSIENT_STEP_CELLS = 1.0


# ------------------------------------------------------------- inputs -----

def _check_inputs(params, force, roughness, creepage_long, creepage_lat, spin, model, points=None):
    model = params.contact.model if model is None else model
    if model not in MODELS:
        raise ValueError(f"model = {model!r}: must be one of {', '.join(MODELS)}")
    N = int(params.numerics.grid_points if points is None else points)
    F = np.asarray(force, dtype=float)
    if F.ndim == 1:
        F = F[None, :]
    if F.ndim != 2 or F.shape[1] != N:
        raise ValueError(f"force: expected shape (wheels, {N}) [N], got {np.shape(force)}")
    if not np.all(np.isfinite(F)):
        raise ValueError("force: must be finite")
    if np.any(F < 0.0):
        w, i = np.argwhere(F < 0.0)[0]
        raise ValueError(
            f"force[{w}, {i}] = {F[w, i]:.6g} N: normal force must be >= 0 "
            "(allowed range [0, inf); clip a loss of contact to 0)"
        )
    r = np.asarray(roughness, dtype=float)
    if r.shape != (N,):
        raise ValueError(f"roughness: expected shape ({N},) [m], got {np.shape(roughness)}")
    if not np.all(np.isfinite(r)):
        raise ValueError("roughness: must be finite")
    W = F.shape[0]
    creep = []
    for name, v in (("creepage_long", creepage_long), ("creepage_lat", creepage_lat), ("spin", spin)):
        arr = np.asarray(v, dtype=float)
        if arr.ndim == 0:
            arr = np.full(W, float(arr))
        along = name == "creepage_long" and arr.shape == (W, N)
        if arr.shape != (W,) and not along:
            shapes = f"({W},) (one value per wheel)" + (f" or ({W}, {N}) (per wheel and grid point)"
                                                         if name == "creepage_long" else "")
            raise ValueError(f"{name}: expected shape {shapes}, got {np.shape(v)}")
        problems = _creepage_problems(name, arr)
        if problems:
            raise ValueError("; ".join(problems))
        if along and np.all(arr == arr[:, :1]):
            arr = arr[:, 0].copy()  # the same along the passage: one value per wheel
        if arr.ndim == 2 and model not in ALONG_MODELS:
            raise ValueError(f"creepage_long: varies along the passage, which model {model!r} does not take "
                             f"(models {', '.join(ALONG_MODELS)} do)")
        creep.append(arr)
    return model, F, r, creep[0], creep[1], creep[2]


#: The declaration of the allowed range of each creepage (the parameter table's).
CREEPAGE_DECLARATIONS = {"creepage_long": "contact.creepage_long", "creepage_lat": "contact.creepage_lat",
                         "spin": "contact.spin_1_m"}


def _creepage_problems(name, values):
    """Problems of creepages against the table's range, naming the first element outside it (1-based: wheel
    ``w``, or wheel and grid point ``w,i``)."""
    decl = _table.by_key(CREEPAGE_DECLARATIONS[name])
    v = np.atleast_1d(values)
    lo, hi, lo_open, hi_open = decl.bounds()
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(v) & ((v > lo) if lo_open else (v >= lo)) & ((v < hi) if hi_open else (v <= hi))
    if ok.all():
        return []
    idx = tuple(int(i) for i in np.argwhere(~ok)[0])
    return decl.check(float(v[idx]), label=f"{name}[{','.join(str(i + 1) for i in idx)}]")


def _hertz_positions(params, F_w, kappa, model):
    """Per-position Hertz parameters for one wheel; kappa = 1/R_eff [1/m]."""
    el = elastic_from_params(params)
    on = F_w > 0.0
    bad = on & ~(kappa > 0.0)
    if bad.any() and model != "transient2d":
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"roughness: the rail curvature at grid point {i} gives 1/R_eff = {kappa[i]:.4g} 1/m <= 0 "
            f"(1/R_eff = 1/R_wheel - r''(x)); no Hertzian contact exists there. Use model 'transient2d' "
            "(non-Hertzian normal contact) or a smoother profile"
        )
    return el, on, bad


# ------------------------------------------------------------ deposit -----

def _cumulative_at(elem_wear, t):
    """The wear's cumulative sum over the elements (K, n + 1, from the trailing edge) and, at the element
    coordinates ``t`` (K, M; clipped to [0, n]), the element each lies in, the fraction of it, and the
    cumulative sum at that element's two edges."""
    n = elem_wear.shape[1]
    cum = np.concatenate([np.zeros((elem_wear.shape[0], 1)), np.cumsum(elem_wear, axis=1)], axis=1)
    i0 = np.minimum(np.floor(t).astype(int), n - 1)
    return cum, i0, t - i0, np.take_along_axis(cum, i0, axis=1), np.take_along_axis(cum, i0 + 1, axis=1)


def _deposit(N, h, k_idx, half_length, elem_wear):
    """Spread per-position line wear onto the periodic rail grid, as the rail cells' means.

    ``elem_wear[k, e]`` is the wear a rail point receives while it crosses
    element e (ordered from the trailing edge x = -a_k to the leading edge
    x = +a_k, equal elements, the wear uniform in each) of the patch of the
    wheel at grid position ``k_idx[k]``.  The wheel dwells on the cell
    ``[x_k - h/2, x_k + h/2]`` and the grid value is the mean over the rail's
    cell ``[x_i - h/2, x_i + h/2]``: the grid point ``x_i = x_k + j h`` receives
    the line wear weighted by the hat ``max(0, 1 - |x' - j h| / h)`` (the two
    cells' boxes convolved), computed exactly from the wear's second
    antiderivative.  The point value at ``x_i`` instead (one box) moves a sharp
    feature of the wear, such as the start of sliding, to a grid point's cell
    edge, by up to h/2: with Carter's patch the wear's response to a 3 cm
    harmonic then changed sign from 1200 to 600 points.  Indices wrap around the bay.
    """
    K, n = elem_wear.shape
    if K == 0:
        return np.zeros(N)
    J = int(math.ceil(float(half_length.max()) / h)) + 1
    j = np.arange(-J, J + 1)
    points = np.arange(-J - 1, J + 2) * h
    a = half_length[:, None]
    width = 2.0 * a / n
    t = (points[None, :] + a) / width
    cum, i0, frac, c0, c1 = _cumulative_at(elem_wear, np.clip(t, 0.0, n))
    # the second antiderivative at the element edges, then at the grid's points (linear past the patch)
    second = np.concatenate([np.zeros((K, 1)), np.cumsum(0.5 * (cum[:, :-1] + cum[:, 1:]), axis=1)], axis=1) * width
    at = (np.take_along_axis(second, i0, axis=1) + width * (frac * c0 + 0.5 * frac**2 * (c1 - c0))
          + np.clip(t - n, 0.0, None) * width * cum[:, -1:])
    # (the work is never negative, nor is its hat's share: what the differences leave below 0 is round-off)
    contrib = np.maximum((at[:, 2:] - 2.0 * at[:, 1:-1] + at[:, :-2]) / h, 0.0)
    idx = (k_idx[:, None] + j[None, :]) % N
    return np.bincount(idx.ravel(), weights=contrib.ravel(), minlength=N)


def _deposit_point_values(N, h, k_idx, half_length, elem_wear):
    """As :func:`_deposit`, but the grid value is the point value at ``x_i``: the rail point ``x_k + j h``
    receives the line wear over ``x' in [j h - h/2, j h + h/2]`` (one box).

    The convention of the quasi-steady 2D contact (``steady2d``), in both its paths: the continuum's
    work over each position's dwell and the panels' here, kept so that the default's figures are those
    measured.  What makes the default's growth depend on the grid is elsewhere: both positions of a cell
    take the force of the cell's grid point (``docs/contact.md``, "Wear").
    """
    K, n = elem_wear.shape
    if K == 0:
        return np.zeros(N)
    J = int(math.ceil(float(half_length.max()) / h)) + 1
    j = np.arange(-J, J + 1)
    edges = (np.arange(-J, J + 2) - 0.5) * h
    a = half_length[:, None]
    _, _, frac, c0, c1 = _cumulative_at(elem_wear, np.clip((edges[None, :] + a) / (2.0 * a) * n, 0.0, n))
    contrib = np.diff(c0 + frac * (c1 - c0), axis=1)
    idx = (k_idx[:, None] + j[None, :]) % N
    return np.bincount(idx.ravel(), weights=contrib.ravel(), minlength=N)


def _deposit_points(N, h, k_idx, offset, wear):
    """Spread wear done at points onto the periodic rail grid, as the grid's quadratic B-spline of it.

    ``wear[k, e]`` is done at ``offset[k, e]`` [m] from the grid point ``k_idx[k]`` the wheel stands on.
    The wheel dwells on its cell ``[x_k - h/2, x_k + h/2]`` (a box of width h) and the grid value weights
    the rail by the grid's hat (half-width h): together the quadratic B-spline of the grid, so a point's
    wear goes to its three nearest grid points.  Its transfer is ``sinc^3(k h / 2)``, which
    :func:`fastsim_point_values` divides out.  Of the kernels narrower, the point value at x_i (the box
    alone) puts a point's wear on one grid point, its place lost by up to h/2; the hat (the rail cell's
    mean) keeps the place but folds the wear's sharp features (the start of sliding moving with the
    roughness) onto the grid's harmonics: on 600 points it turned the response to a 1.7 cm harmonic by
    0.013 rad against 2400, and the fastest-growing harmonics grew 12 % slower; this one by 0.002 rad.
    Indices wrap around the bay.
    """
    K = np.shape(wear)[0]
    if K == 0:
        return np.zeros(N)
    t = np.asarray(offset, dtype=float) / h
    j0 = np.rint(t)
    f = t - j0
    idx = np.asarray(k_idx)[:, None] + j0.astype(int)
    w = np.asarray(wear, dtype=float)
    out = np.zeros(N)
    for shift, weight in ((-1, 0.5 * (0.5 - f) ** 2), (0, 0.75 - f * f), (1, 0.5 * (0.5 + f) ** 2)):
        out += np.bincount(((idx + shift) % N).ravel(), weights=(w * weight).ravel(), minlength=N)
    return out


def fastsim_point_values(spread, period, shortest) -> np.ndarray:
    """The grid's point values of FASTSIM's wear, band-limited to wavelengths of ``shortest`` [m] and longer.

    ``spread`` is the wear as :func:`_deposit_points` spreads it; its harmonic n of N is divided by that
    spreading's transfer ``sinc^3(pi n / N)`` (at most 1.04 below the cut of Table 1's grid) and the
    harmonics shorter than ``shortest`` are removed (:func:`low_pass`).
    """
    v = np.asarray(spread, dtype=float)
    N = v.size
    spec = np.fft.rfft(v)
    n = np.arange(spec.size)
    spec[n * shortest > period] = 0.0
    spec /= np.sinc(n / N) ** 3
    return np.fft.irfft(spec, n=N)


# ------------------------------------------------------------- models -----

def _at(xi, k_idx):
    """The creepage at the positions ``k_idx``: the wheel's one value, or its values along the passage."""
    return xi[k_idx] if np.ndim(xi) else xi


def _carter_wheel(params, F_w, kappa, xi, N, h, wear_too=True):
    """Wear and tangential force [N] (N,) of one wheel by Carter's line contact at each position."""
    el, on, _ = _hertz_positions(params, F_w, kappa, "carter")
    k_idx = np.flatnonzero(on)
    force = np.zeros(N)
    if k_idx.size == 0 or np.all(xi == 0.0):
        return np.zeros(N), force
    P = F_w[k_idx] / params.contact.width_m
    a, p0 = hertz_line(P, kappa[k_idx], el.e_star)
    mu = params.contact.friction_coefficient
    x_k = _at(xi, k_idx)
    gamma = np.clip(1.0 - np.abs(x_k) * el.e_star / (2.0 * mu * p0), 0.0, None)  # c / a (Carter)
    force[k_idx] = -np.sign(x_k) * mu * F_w[k_idx] * (1.0 - gamma**2)
    if not wear_too:
        return np.zeros(N), force
    n = LINE_ELEMENTS
    u = -1.0 + (2.0 * np.arange(n) + 1.0) / n  # element midpoints, trailing edge first
    dens = _carter.carter_frictional_power_density(
        u[None, :], a[:, None], p0[:, None], mu, np.reshape(x_k, (-1, 1)) if np.ndim(x_k) else x_k, el.e_star
    )  # |q s| / V [Pa]
    kr = params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3
    elem = kr * dens * (2.0 * a[:, None] / n)
    return _deposit(N, h, k_idx, a, elem), force


def _fastsim_wheel(params, F_w, roughness, xi, eta, phi, N, h, V, static_load):
    """Wear (N,) of one wheel by FASTSIM on the profile's patch at each position (:mod:`.fastsim_profile`)."""
    el = elastic_from_params(params)
    on = F_w > 0.0
    k_idx = np.flatnonzero(on)
    if k_idx.size == 0:
        return np.zeros(N)
    R = params.wheel.radius_m
    Rt = params.contact.transverse_radius_m
    a_static = _fastsim_half_length(params, static_load)
    m = max(1, int(math.ceil(h / (a_static / FASTSIM_POINTS_PER_HALF_LENGTH))))
    dx = h / m
    shortest = FASTSIM_SHORTEST_HALF_LENGTHS * a_static
    fine = fourier_refine(low_pass(roughness, N * h, shortest), m)
    S = fine.size
    reach = FASTSIM_WINDOW_HALF_LENGTHS * float(np.max(hertz_ellipse(F_w[k_idx], 1.0 / R, 1.0 / Rt, el.e_star).a))
    kr = params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3
    wear = np.zeros(N)
    todo = np.arange(k_idx.size)
    while todo.size:
        half = int(math.ceil(reach / dx))
        offsets = np.arange(-half, half + 1)
        k = k_idx[todo]
        gap = (offsets * dx)[None, :] ** 2 / (2.0 * R) - (fine[(k[:, None] * m + offsets[None, :]) % S]
                                                          - fine[(k * m) % S][:, None])
        res = profile_fastsim(gap, F_w[k], xi, eta, phi, wheel_radius=R, transverse_radius=Rt,
                              e_star=el.e_star, G=el.shear_modulus_Pa, nu=el.poisson_ratio,
                              mu=params.contact.friction_coefficient, dx=dx, speed=V)
        wider = res.touches_window()
        if wider.any() and (half + 1) * dx > FASTSIM_WIDEST_WINDOW * a_static:
            i = int(k[np.flatnonzero(wider)[0]])
            raise ValueError(f"roughness: the FASTSIM patch of the wheel at grid point {i} reaches beyond "
                             f"{FASTSIM_WIDEST_WINDOW:g} static half-lengths ({(half + 1) * dx:.4g} m) of the "
                             "wheel: the profile carries the wheel far from its position (a profile of "
                             "millimetres under the wheel)")
        done = ~wider
        elem = kr * res.power_density[done] * dx / V
        wear += _deposit_points(N, h, k[done], offsets * dx + res.work_offset[done], elem)
        todo = todo[wider]
        reach *= 1.5
    # the wear too: harmonics the contact does not see but the track does would close a loop through the
    # track's force alone (measured: the first harmonic under the cut grew by 12 dB in 500,000 passages)
    return fastsim_point_values(wear, N * h, shortest)


def low_pass(values, period, shortest) -> np.ndarray:
    """The periodic grid values without their harmonics of wavelength shorter than ``shortest`` [m]."""
    spec = np.fft.rfft(values)
    n = np.arange(spec.size)
    spec[n * shortest > period] = 0.0
    return np.fft.irfft(spec, n=np.size(values))


def shortest_wavelength(params, static_load, model=None) -> float:
    """The shortest wavelength the wear of ``model`` holds [m]: FASTSIM's patch length at the largest
    static load (it sees and wears no shorter one), 0 for the other models (all the grid's)."""
    model = params.contact.model if model is None else model
    if model != "fastsim":
        return 0.0
    return FASTSIM_SHORTEST_HALF_LENGTHS * _fastsim_half_length(params, float(np.max(static_load)))


def _fastsim_half_length(params, static_load: float) -> float:
    """The smooth rail's Hertz semi-axis along the rail at ``static_load`` [m]: FASTSIM's unit of length."""
    el = elastic_from_params(params)
    return float(hertz_ellipse(static_load, 1.0 / params.wheel.radius_m, 1.0 / params.contact.transverse_radius_m,
                               el.e_star).a)


def fourier_refine(values, factor: int) -> np.ndarray:
    """The periodic profile sampled ``factor`` times finer by trigonometric interpolation (zero-padded FFT).

    The grid's Nyquist harmonic is split evenly between its two images, so the refined
    profile passes through the given points.
    """
    v = np.asarray(values, dtype=float)
    N = v.size
    if factor == 1:
        return v.copy()
    spec = np.fft.rfft(v)
    out = np.zeros(N * factor // 2 + 1, dtype=complex)
    out[: spec.size] = spec
    if N % 2 == 0:
        out[N // 2] *= 0.5
    return np.fft.irfft(out, n=N * factor) * factor


def _steady_wheel(params, F_w, roughness, xi, N, h, static_load, wear_too=True):
    """Wear and tangential force [N] (N,) of one wheel by the quasi-steady 2D contact on the profile.

    Each position's patch is solved in the continuum (:mod:`.chebyshev2d`); a patch in pieces, or
    a profile that touches the wheel elsewhere too, on panels (:mod:`.steady2d`).  The force at a grid
    point is the mean of its cell's positions.
    """
    on = F_w > 0.0
    k_idx = np.flatnonzero(on)
    force = np.zeros(N)
    if k_idx.size == 0 or np.all(xi == 0.0):
        return np.zeros(N), force
    el = elastic_from_params(params)
    width = params.contact.width_m
    R = params.wheel.radius_m
    mu = params.contact.friction_coefficient
    kr = params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3
    slope = profile_slope(roughness, N * h)
    # STEADY_POSITIONS wheel positions per grid cell, each dwelling on its share d = h / J of the cell
    # (the midpoint rule in the wheel's position), with the force of the cell's grid point.  The rail
    # point x_k + j h receives the work of the patch between x_k + j h - position -+ d / 2.
    J = STEADY_POSITIONS
    d = h / J
    K = k_idx.size
    # every position of every cell solved at once: rows i K .. (i + 1) K - 1 are position i
    position = np.repeat(((np.arange(J) + 0.5) / J - 0.5) * h, K)
    cells = np.tile(k_idx, J)
    x_k = _at(xi, k_idx)
    res = chebyshev_contacts(slope, cells * h + position, np.tile(F_w[k_idx], J) / width, R, el.e_star,
                             np.tile(x_k, J) if np.ndim(x_k) else x_k, mu)
    bad = ~res.ok.reshape(J, K).all(axis=0)
    good = np.flatnonzero(np.tile(~bad, J))
    wear = np.zeros(N)
    force[k_idx[~bad]] = width * res.force_per_width.reshape(J, K).mean(axis=0)[~bad]
    if good.size and wear_too:
        sub = res.subset(good)
        reach = float(np.max(np.abs(sub.centre) + sub.half_length)) + h
        j = np.arange(-int(math.ceil(reach / h)), int(math.ceil(reach / h)) + 1)
        lo = j[None, :] * h - position[good][:, None] - 0.5 * d
        work = sub.work(lo, lo + d)
        idx = (cells[good][:, None] + j[None, :]) % N
        wear += np.bincount(idx.ravel(), weights=kr * work.ravel(), minlength=N)
    if bad.any():
        # the cells where one patch does not hold at some position: solved on panels
        panel_wear, panel_force = _panel_wheel(params, F_w, k_idx[bad], roughness, xi, N, h, static_load)
        wear += panel_wear
        force[k_idx[bad]] = panel_force
    return wear, force


def _panel_wheel(params, F_w, k_idx, roughness, xi, N, h, static_load):
    """Wear (N,) and tangential force [N] at the positions ``k_idx`` of the wheel by the 2D contact on panels
    (:mod:`.steady2d`)."""
    el = elastic_from_params(params)
    width = params.contact.width_m
    R = params.wheel.radius_m
    # the panels from the static load's Hertz patch, the window from the largest force's: both change
    # seldom from block to block, so the window's operators are reused (steady2d.window_operators)
    a_static = float(hertz_line(static_load / width, 1.0 / R, el.e_star)[0])
    a_k, _ = hertz_line(np.maximum(F_w[k_idx], 1e-3 * static_load) / width, 1.0 / R, el.e_star)
    m = max(1, int(math.ceil(h / (a_static / STEADY_POINTS_PER_HALF_LENGTH))))
    dx = h / m
    fine = fourier_refine(roughness, m)
    S = fine.size
    reach = STEADY_WINDOW_HALF_LENGTHS * max(float(a_k.max()), a_static)
    kr = params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3
    wear = np.zeros(N)
    force = np.zeros(k_idx.size)
    todo = np.arange(k_idx.size)
    while todo.size:
        # a window wide enough for most positions; the positions whose patch reaches its end again wider
        half = 8 * int(math.ceil((reach / dx + 2) / 8))
        offsets = np.arange(-half, half + 1)
        x = offsets * dx
        elem = np.empty((todo.size, 2 * half))
        wider = []
        for start in range(0, todo.size, STEADY_BATCH):
            rows = todo[start:start + STEADY_BATCH]
            k = k_idx[rows]
            gap = x[None, :] ** 2 / (2.0 * R) - (fine[(k[:, None] * m + offsets[None, :]) % S]
                                                 - fine[(k * m) % S][:, None])
            try:
                res = steady_contacts(gap, F_w[k] / width, _at(xi, k), params.contact.friction_coefficient,
                                      el.e_star, dx, initial_overlap=STEADY_INITIAL_OVERLAP * a_k[rows] ** 2 / (2.0 * R))
            except WindowOverflow as exc:
                if reach > STEADY_WIDEST_WINDOW * a_static:
                    raise
                wider.append(rows[exc.rows])
                keep = np.setdiff1d(np.arange(rows.size), exc.rows)
                elem[start + keep] = exc.solved.work * dx
                force[rows[keep]] = width * exc.solved.force_per_width
                elem[start + exc.rows] = 0.0
                continue
            elem[start:start + rows.size] = res.work * dx
            force[rows] = width * res.force_per_width
        done = np.setdiff1d(todo, np.concatenate(wider)) if wider else todo
        sel = np.searchsorted(todo, done)
        # the elements span [x_j, x_j+1], j = 0 .. n - 2
        wear += _deposit_point_values(N, h, k_idx[done], np.full(done.size, half * dx), kr * elem[sel])
        todo = np.concatenate(wider) if wider else np.zeros(0, dtype=int)
        reach *= 1.5  # a profile that carries the patch far from the wheel: a wider window
    return wear, force


def _periodic_interp(values, pos, L):
    N = values.size
    t = (pos / L * N) % N
    i0 = np.floor(t).astype(int) % N
    f = t - np.floor(t)
    return (1.0 - f) * values[i0] + f * values[(i0 + 1) % N]


def _transient_wheel(params, F_w, kappa, roughness, xi, N, h, V,
                     points_per_half_length=None, normal="hertz", period=None):
    if points_per_half_length is None:
        points_per_half_length = TRANSIENT_POINTS_PER_HALF_LENGTH
    el, on, _ = _hertz_positions(params, F_w, kappa, "transient2d")
    if not on.any() or xi == 0.0:
        return np.zeros(N)
    L = params.sleeper.spacing_m if period is None else period
    width = params.contact.width_m
    mu = params.contact.friction_coefficient
    R = params.wheel.radius_m
    # where the rail is nearly as concave as the wheel is convex (R_eff > 4 R,
    # including 1/R_eff <= 0) the contact no longer follows Hertz: the
    # non-Hertzian normal solution on the rough profile is used there
    k_min = NONHERTZ_CURVATURE_FRACTION / R
    bad = on & (kappa < k_min)
    a_k, _ = hertz_line(np.where(on, F_w, 1.0) / width, np.maximum(kappa, k_min), el.e_star)
    a_min = float(a_k[on].min())
    a_max = float(a_k[on].max())
    m = max(1, int(math.ceil(h / (a_min / points_per_half_length))))
    dx = h / m
    # wheel advance per time step (one rail cell by default: the scheme of
    # transient2d, dt = dx / V)
    step = TRANSIENT_STEP_CELLS * dx
    n_warm = int(math.ceil(10.0 * a_max / step))
    S = N * m
    steps = np.arange(-n_warm, int(math.ceil(L / step)))
    centres = steps * step
    Fc = _periodic_interp(F_w, centres, L)
    kc = _periodic_interp(kappa, centres, L)
    pad = int(math.ceil(1.5 * a_max / dx)) + 3
    i0 = int(math.ceil(n_warm * step / dx)) + pad
    n_rail = i0 + S + pad
    x0 = -i0 * dx
    count = (centres >= 0.0) & (centres < L)
    use_nonhertz = normal == "nonhertz" or bool(bad.any())
    if use_nonhertz:
        X = x0 + dx * np.arange(n_rail)
        r_rail = _periodic_interp(roughness, X, L)
        hw = int(math.ceil(1.4 * a_max / dx)) + 2
        P_c = Fc / width

        def pressure(n, Xr):
            p = np.zeros(Xr.size)
            if P_c[n] <= 0.0:
                return p
            c = centres[n]
            ic = int(round((c - x0) / dx))
            sl = slice(max(ic - hw, 0), min(ic + hw + 1, Xr.size))
            if normal == "hertz" and kc[n] >= k_min:
                a, p0 = hertz_line(P_c[n], kc[n], el.e_star)
                u = (Xr[sl] - c) / a
                p[sl] = p0 * np.sqrt(np.clip(1.0 - u * u, 0.0, None))
                return p
            xs = Xr[sl]
            gap = (xs - c) ** 2 / (2.0 * R) - (r_rail[sl] - _periodic_interp(roughness, np.array([c]), L)[0])
            init = last_active[sl] if last_active.any() else None
            p[sl] = line_contact(xs, gap, P_c[n], el.e_star, initial_active=init).pressure
            last_active[:] = p > 0.0
            return p

        last_active = np.zeros(n_rail, dtype=bool)

        # the loaded region may be long (several contact zones): keep the kernel
        # positive definite over the search window
        ref = max(width, (2 * hw + 1) * dx)
        res = rolling_2d(x0, dx, n_rail, centres, xi, mu=mu, e_star=el.e_star, speed=V,
                         ref_length=ref, pressure=pressure, count=count)
    else:
        onc = Fc > 0.0
        a_c, p0_c = hertz_line(np.where(onc, Fc, 1.0) / width, np.where(onc, kc, 1.0), el.e_star)
        a_c = np.where(onc, a_c, 0.0)
        p0_c = np.where(onc, p0_c, 0.0)
        res = rolling_2d(x0, dx, n_rail, centres, xi, mu=mu, e_star=el.e_star, speed=V,
                         ref_length=width, half_length=a_c, p0=p0_c, count=count)
    # fold the rail-fixed work onto one periodic bay (fine grid), then onto the N grid
    fine = np.zeros(S)
    np.add.at(fine, (np.arange(n_rail) - i0) % S, res.work)
    lag = np.arange(-m, m + 1)
    wts = (1.0 - np.abs(lag) / m) / m if m > 1 else np.array([0.0, 1.0, 0.0])
    coarse = np.zeros(N)
    base = np.arange(N) * m
    for l, wgt in zip(lag, wts):
        if wgt:
            coarse += wgt * fine[(base + l) % S]
    return params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3 * coarse


@dataclass(frozen=True)
class PassageContact:
    """What one passage of the wheels does at the contact.

    Attributes
    ----------
    wear : ndarray (N,) [m]
        Wear depth per passage at each grid point, summed over the wheels (:func:`passage_wear`).
    traction : ndarray (W, N) [N] or None
        The tangential force on wheel ``w`` when it stands at grid point ``i`` (the sign of the contact
        models: opposite to the creepage; 0 where the wheel is off the rail), for the models of
        :data:`ALONG_MODELS`; None for the others.
    """

    wear: np.ndarray
    traction: np.ndarray | None


def passage_wear(params, force, roughness, creepage_long, creepage_lat, spin, model=None, speed=None,
                 static_load=None, period_m=None):
    """Rail wear depth along the bay after one passage of all wheels.

    Parameters
    ----------
    params : Parameters
        The parameter set (contact, rail density, wheel radius, speed,
        sleeper spacing L, grid points N).
    force : array (W, N) [N]
        Normal force of wheel w when it is at rail grid position
        ``x_i = i L / N`` (x = 0 above a sleeper; periodic bay).  >= 0;
        zero means no contact.
    roughness : array (N,) [m]
        Rail profile height, up positive.
    creepage_long : array (W,) or (W, N)
        Longitudinal creepage of each wheel (dimensionless), or of each wheel when it stands at each grid
        point (a vehicle whose creepage varies along the passage; models :data:`ALONG_MODELS`).
    creepage_lat : array (W,)
        Lateral creepage of each wheel (dimensionless).
    spin : array (W,) [1/m]
        Spin creepage of each wheel.
    model : {"steady2d", "carter", "transient2d", "fastsim"}, optional
        Tangential contact model; default ``params.contact.model``.
    speed : float, optional
        Rolling speed [m/s] (transient2d, fastsim); default ``params.operation.speed_m_s``.
    static_load : float or array (W,), optional
        Static wheel loads [N] (the scale of the force floor of the patch-curvature
        iteration); default ``params.wheel.static_load_N``.
    period_m : float, optional
        The period of the grid [m] when it is not one sleeper bay (a cell of several bays,
        :class:`~railrough.components.config.cell.Cell`): the grid is then the ``N`` points of ``roughness``
        over it; default the scenario's period, ``params.period_m`` over ``params.period_points`` (one bay,
        or its ``[cell]``).

    Returns
    -------
    ndarray (N,) [m]
        Wear depth per passage at each grid position, positive = material
        removed, summed over the wheels.  The patch of a wheel near x = 0
        extends into the neighbouring bay: its wear wraps around
        (:attr:`PassageContact.wear` of :func:`passage_contact`).

    Raises
    ------
    ValueError
        Naming the parameter: wrong shapes, negative forces, creepages out
        of range, an unknown model, or (carter, fastsim) a rail curvature
        for which no Hertzian contact exists (steady2d and transient2d
        solve the normal contact on the profile and have no such limit).

    Notes
    -----
    Eq. (1)/(2) of Sheng et al. (2006).  The 2D models (steady2d, carter,
    transient2d) use the longitudinal creepage only; the patch has the
    constant width ``params.contact.width_m``.
    """
    return passage_contact(params, force, roughness, creepage_long, creepage_lat, spin, model, speed,
                           static_load, period_m).wear


def passage_contact(params, force, roughness, creepage_long, creepage_lat, spin, model=None, speed=None,
                    static_load=None, period_m=None, wear: bool = True) -> PassageContact:
    """The wear of one passage and the wheels' tangential forces along it (parameters and errors as
    :func:`passage_wear`); ``wear`` False: the forces only (the wear is then None; models of
    :data:`ALONG_MODELS`)."""
    points = params.period_points if period_m is None else np.size(roughness)
    model, F, r, xi, eta, phi = _check_inputs(params, force, roughness, creepage_long,
                                              creepage_lat, spin, model, points)
    N = r.size
    period = params.period_m if period_m is None else float(period_m)
    h = period / N
    V = _checked_positive("speed", params.operation.speed_m_s if speed is None else speed, "m/s")
    loads = np.broadcast_to(np.asarray(params.wheel.static_load_N if static_load is None else static_load,
                                       dtype=float), (F.shape[0],))
    for w, load in enumerate(loads):
        _checked_positive(f"static_load[{w + 1}]", load, "N")
    if not wear and model not in ALONG_MODELS:
        raise ValueError(f"wear = False: the forces alone are those of models {', '.join(ALONG_MODELS)}, not {model!r}")
    total = np.zeros(N)
    traction = np.zeros(F.shape) if model in ALONG_MODELS else None
    el = elastic_from_params(params)
    for w in range(F.shape[0]):
        if model == "steady2d":
            wheel_wear, traction[w] = _steady_wheel(params, F[w], r, xi[w], N, h, loads[w], wear)
            total += wheel_wear
            continue
        if model == "fastsim":
            total += _fastsim_wheel(params, F[w], r, xi[w], eta[w], phi[w], N, h, V, loads[w])
            continue
        # The rail's curvature averaged over the patch; two fixed-point passes
        # (the patch length depends on the curvature).
        fpw = np.maximum(F[w], 1e-9 * loads[w]) / params.contact.width_m
        kappa = np.full(N, 1.0 / params.wheel.radius_m)
        for _ in range(2):
            a, _ = hertz_line(fpw, kappa, el.e_star)
            kappa = patch_curvature(params.wheel.radius_m, r, h, a)
            if not np.all(kappa > 0):
                break  # no Hertzian patch somewhere: reported below (or non-Hertzian model)
        if model == "carter":
            wheel_wear, traction[w] = _carter_wheel(params, F[w], kappa, xi[w], N, h, wear)
            total += wheel_wear
        else:
            total += _transient_wheel(params, F[w], kappa, r, xi[w], N, h, V, period=period)
    return PassageContact(total if wear else None, traction)


#: models whose own response to the profile :func:`wear_relaxation` measures and the store integrates
#: implicitly: steady2d, which damps roughness shorter than the patch (Carter and FASTSIM make it grow
#: there, transient2d has memory: their blocks stay explicit)
RELAXED_MODELS = ("steady2d",)
#: height of the single-point profile whose wear :func:`wear_relaxation` measures [m]
RELAXATION_PROBE_M = 1e-9


def wear_relaxation(params, creepage_long, creepage_lat, spin, model=None, speed=None, static_load=None,
                    period_m=None, points=None) -> np.ndarray:
    """What the store integrates implicitly: :func:`own_response` for the models of
    :data:`RELAXED_MODELS`, else zero (the blocks explicit).  Parameters as :func:`own_response`."""
    model = params.contact.model if model is None else model
    N = int(params.period_points if points is None else points)
    if model not in RELAXED_MODELS:
        return np.zeros(N // 2, dtype=complex)
    return own_response(params, creepage_long, creepage_lat, spin, model, speed, static_load, period_m, points)


def own_response(params, creepage_long, creepage_lat, spin, model=None, speed=None, static_load=None,
                 period_m=None, points=None) -> np.ndarray:
    """The contact's own response to each harmonic of the profile: ``T_n`` [1 per passage].

    The wear per passage of the wheels at their static loads on a smooth rail, and on a rail
    raised by ``RELAXATION_PROBE_M`` at one grid point: the difference, transformed, is the
    response ``w_n = T_n r_n`` at constant force (the contact is shift-invariant there), for the
    harmonics ``n = 1 .. N // 2`` (``rfft`` convention).  ``Re T_n > 0`` is a harmonic the contact
    wears away by itself.

    Parameters are those of :func:`passage_wear` (``points``: the grid's, default the scenario's).
    """
    model = params.contact.model if model is None else model
    N = int(params.period_points if points is None else points)
    loads = np.broadcast_to(np.asarray(params.wheel.static_load_N if static_load is None else static_load,
                                       dtype=float), (np.size(np.atleast_1d(creepage_long)),))
    force = np.repeat(loads[:, None], N, axis=1)
    probe = np.zeros(N)
    i0 = N // 3
    probe[i0] = RELAXATION_PROBE_M
    common = dict(model=model, speed=speed, static_load=loads, period_m=period_m)
    base = passage_wear(params, force, np.zeros(N), creepage_long, creepage_lat, spin, **common)
    raised = passage_wear(params, force, probe, creepage_long, creepage_lat, spin, **common)
    n = np.arange(1, N // 2 + 1)
    shift = np.exp(2j * np.pi * n * i0 / N)  # the probe's transform is RELAXATION_PROBE_M exp(-2 pi i n i0 / N)
    return np.fft.rfft(raised - base)[1:] * shift / RELAXATION_PROBE_M


def saturation_creepage(params, force) -> np.ndarray:
    """The creepage at which the whole patch slides, per wheel and position: ``mu a / R`` (Carter).

    The Hertz line contact of each force on the smooth rail (``a^2 = 4 P R / (pi E*)``,
    ``P = F / 2b``); Johnson (1985) eq. 8.44.  Positions without contact get inf.

    Parameters
    ----------
    params : Parameters
    force : array (W, N) [N]

    Returns
    -------
    ndarray (W, N)
    """
    F = np.atleast_2d(np.asarray(force, dtype=float))
    out = np.full(F.shape, np.inf)
    on = F > 0.0
    if on.any():
        # a grows as sqrt(F): one Hertz solution at the unit load per width scales to every force
        a1 = _unit_half_length(params.wheel.radius_m, elastic_from_params(params).e_star)
        a = a1 * np.sqrt(F[on] / params.contact.width_m)
        out[on] = params.contact.friction_coefficient * a / params.wheel.radius_m
    return out


def creep_slope(params, force, creepage) -> np.ndarray:
    """``dF_x/dxi`` [N] of the contact on the smooth rail (Carter): ``-2 mu F gamma / xi_s``, ``gamma = 1 -
    |xi| / xi_s`` the adhesion fraction, ``xi_s`` of :func:`saturation_creepage`; 0 in full slip.  Negative:
    the tangential force opposes the creepage (Johnson 1985, eq. 8.44).  ``force``, ``creepage`` broadcast."""
    F = np.asarray(force, dtype=float)
    xi_s = saturation_creepage(params, np.atleast_2d(F)).reshape(np.shape(F))
    gamma = np.clip(1.0 - np.abs(np.asarray(creepage, dtype=float)) / xi_s, 0.0, None)
    return -2.0 * params.contact.friction_coefficient * F * gamma / xi_s


@functools.lru_cache(maxsize=16)
def _unit_half_length(radius_m: float, e_star: float) -> float:
    """Hertz half-length at 1 N/m of a wheel of ``radius_m`` on a flat rail (:func:`hertz_line`)."""
    return float(hertz_line(1.0, 1.0 / radius_m, e_star)[0])


def _checked_positive(name, value, unit):
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} = {value!r} {unit}: must be finite and > 0")
    return v


# ------------------------------------------------------ single contacts ----

def _steady_inputs(params, normal_force, creepage_long, creepage_lat, spin):
    """Check the normal force; creepages default to the parameter set's."""
    if not (np.isfinite(normal_force) and normal_force > 0):
        raise ValueError(f"normal_force = {normal_force!r}: must be > 0 N, allowed range (0, inf)")
    c = params.contact
    return (c.creepage_long if creepage_long is None else float(creepage_long),
            c.creepage_lat if creepage_lat is None else float(creepage_lat),
            c.spin_1_m if spin is None else float(spin))


def fastsim_wear_rate_map(params, normal_force, creepage_long=None, creepage_lat=None, spin=None,
                          curvature_x=None, nx=60, ny=60):
    """Local wear-rate map over the Hertz ellipse by FASTSIM (paper Fig. 4(a)).

    Parameters
    ----------
    params : Parameters
    normal_force : float [N], > 0
    creepage_long, creepage_lat, spin : float, optional
        Default: the values of ``params.contact``.
    curvature_x : float, optional
        Longitudinal relative curvature [1/m]; default 1/R_wheel.
    nx, ny : int
        Elements per strip and strips.

    Returns
    -------
    x, y : ndarray (ny, nx) [m]
        Element centres (x rolling direction, leading edge at +a).
    rate : ndarray (ny, nx) [m/s]
        Wear rate ``K q s / rho`` (Eq. 2 of Sheng et al. 2006 per unit time).
    result : FastsimResult
    """
    c = params.contact
    xi, eta, phi = _steady_inputs(params, normal_force, creepage_long, creepage_lat, spin)
    el = elastic_from_params(params)
    kx = 1.0 / params.wheel.radius_m if curvature_x is None else curvature_x
    ell = hertz_ellipse(normal_force, kx, 1.0 / c.transverse_radius_m, el.e_star)
    res = fastsim(float(ell.a), float(ell.b), normal_force, xi, eta, phi, mu=c.friction_coefficient,
                  G=el.shear_modulus_Pa, nu=el.poisson_ratio, speed=params.operation.speed_m_s,
                  nx=nx, ny=ny)
    rate = c.wear_constant_kg_N_m / params.rail.density_kg_m3 * res.power_density[0]
    return res.x[0], res.y[0], rate, res


def steady_contact(params, normal_force, creepage_long=None, creepage_lat=None, spin=None, model=None):
    """One steady contact on the smooth rail: patch, forces, adhesion and wear.

    Parameters
    ----------
    params : Parameters
    normal_force : float [N], > 0
    creepage_long, creepage_lat, spin : float, optional
        Default: the values of ``params.contact``.
    model : str, optional
        Default ``params.contact.model``.

    Returns
    -------
    dict
        ``a_m, b_m`` (semi-axes; 2D: Hertz half-length and half the width),
        ``p0_Pa``, ``Fx_N, Fy_N`` (on the wheel), ``adhesion_fraction``
        (2D: adhesion length / patch length; FASTSIM: area fraction) and
        ``wear_per_passage_m`` (centre line, one passage).
    """
    c = params.contact
    model = c.model if model is None else model
    if model not in MODELS:
        raise ValueError(f"model = {model!r}: must be one of {', '.join(MODELS)}")
    xi, eta, phi = _steady_inputs(params, normal_force, creepage_long, creepage_lat, spin)
    problems = [p for name, v in (("creepage_long", xi), ("creepage_lat", eta), ("spin", phi))
                for p in _creepage_problems(name, v)]
    if problems:
        raise ValueError("; ".join(problems))
    el = elastic_from_params(params)
    N = params.period_points
    force = np.full((1, N), float(normal_force))
    flat = np.zeros(N)
    wear = passage_wear(params, force, flat, [xi], [eta], [phi], model=model)
    out = {}
    if model == "fastsim":
        ell = hertz_ellipse(normal_force, 1.0 / params.wheel.radius_m, 1.0 / c.transverse_radius_m, el.e_star)
        res = fastsim(float(ell.a), float(ell.b), normal_force, xi, eta, phi, mu=c.friction_coefficient,
                      G=el.shear_modulus_Pa, nu=el.poisson_ratio, speed=params.operation.speed_m_s,
                      nx=100, ny=100, fields=False)
        out.update(a_m=float(ell.a), b_m=float(ell.b), p0_Pa=float(ell.p0), Fx_N=float(res.fx),
                   Fy_N=float(res.fy), adhesion_fraction=float(res.adhesion_fraction))
    else:
        P = normal_force / c.width_m
        a, p0 = hertz_line(P, 1.0 / params.wheel.radius_m, el.e_star)
        a, p0 = float(a), float(p0)
        if model == "carter":
            sol = _carter.carter(a, p0, c.friction_coefficient, xi, el.e_star)
            fxw, adh = sol.force_per_width, sol.adhesion_fraction
        elif model == "steady2d":
            res = chebyshev_contacts(ProfileSlope(np.zeros(N), params.period_m), np.zeros(1), np.array([P]),
                                     params.wheel.radius_m, el.e_star, xi, c.friction_coefficient)
            a = float(res.half_length[0])
            fxw = float(res.force_per_width[0])
            adh = 0.0 if res.full_slip[0] else float((res.centre[0] + a - res.stick_start[0]) / (2.0 * a))
        else:
            dx = a / 40.0
            S = int(math.ceil(10.0 * a / dx))
            res = rolling_2d(-2.0 * a, dx, S + int(4 * a / dx) + 4, np.arange(S) * dx, xi,
                             mu=c.friction_coefficient, e_star=el.e_star, speed=params.operation.speed_m_s,
                             ref_length=c.width_m, half_length=a, p0=p0)
            fxw, adh = float(res.force_per_width[-1]), float(res.adhesion_fraction[-1])
        out.update(a_m=a, b_m=0.5 * c.width_m, p0_Pa=p0, Fx_N=float(fxw * c.width_m), Fy_N=0.0,
                   adhesion_fraction=float(adh))
    out["wear_per_passage_m"] = float(np.mean(wear))
    return out
