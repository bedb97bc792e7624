"""The 2D steady rolling contact of a wheel on a smooth profile, solved in the continuum (Gauss-Chebyshev).

On one patch ``[b1, b2] = [c - w, c + w]`` about the wheel the normal pressure
of the half-plane pair solves (Johnson 1985, eq. 2.25b differentiated)

    (2 / (pi E*)) * integral p(s) / (x - s) ds = h0'(x),    h0(x) = x^2 / (2R) - r(x),

and with ``x = c + w t`` and ``h0'(c + w t) = sum_k a_k T_k(t)`` (Chebyshev
coefficients) the solution bounded at both edges is

    p = (E* / 2) sqrt(1 - t^2) sum_{k>=1} a_k U_{k-1}(t),   with a_0 = 0 and P = pi E* w a_1 / 4

(the finite Hilbert transform of ``sqrt(1 - t^2) U_{k-1}`` is ``pi T_k``; Muskhelishvili;
Erdogan and Gupta 1972).  The two conditions fix the patch's centre and
half-length for the load per width ``P``: the edges move continuously with the
load and the profile.

Steady rolling with longitudinal creepage ``xi`` (Carter's theorem for any
pressure, Johnson section 8.2): the traction on the wheel is
``q = sigma mu p - q*`` with ``sigma = -sgn(xi)``, ``q*`` supported on the
adhesion zone ``[e, b2]`` at the leading edge, where the slip
``s / V = xi + H q`` vanishes.  There ``q* / (sigma mu)`` is the bounded
pressure of the same profile tilted by ``xi / (sigma mu)``: with the coefficients
``a'_k`` of ``h0'`` on ``[e, b2]``, the adhesion zone is where
``a'_0 = |xi| / mu``, and ``F_x' = sigma mu (P - P*)`` with
``P* = pi E* w' a'_1 / 4``.  In the slip zone ``[b1, e]`` (``t' < -1`` on the
adhesion zone's scale)

    s / V = xi + sigma mu (h0'(x) - sum_{k>=1} a'_k rho^k),   rho = t' + sqrt(t'^2 - 1),

from the transform of ``sqrt(1 - t^2) U_{k-1}`` outside ``[-1, 1]``.  On the
Hertz profile ``h0' = x / R`` all of it is Carter's solution exactly.  The
frictional power per unit area over the speed is ``mu p |s| / V`` in slip,
zero in stick.

A patch whose pressure would turn negative, or a profile that touches the
wheel elsewhere too, is not one patch: :func:`contacts` reports it and the
caller solves it on panels (:mod:`.steady2d`).

References
----------
F. Erdogan, G.D. Gupta, On the numerical solution of singular integral equations,
Q. Appl. Math. 29 (1972) 525-534.
K.L. Johnson, *Contact Mechanics*, 1985, sections 2.7 and 8.2.
N.I. Muskhelishvili, *Singular integral equations*, 1953, section 88.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass, fields

import numpy as np

__all__ = ["ProfileSlope", "Patches", "contacts", "profile_slope", "forget_reused"]

#: Gauss-Chebyshev nodes of the patch's and the adhesion zone's expansions
NODES = 32
#: Newton iterations allowed for the patch and for the adhesion zone
ITERATIONS = 30
#: points on each side of the patch where the deformed gap must stay open
GAP_CHECKS = 16
#: profiles and patches kept for the next call on the same profile and loads (a wheelset's loop solves the
#: contact of one passage again for each of its creepages; the normal contact does not depend on them)
REUSED = 4

_slopes: OrderedDict = OrderedDict()
_patches: OrderedDict = OrderedDict()


def _key(*parts) -> bytes:
    digest = hashlib.sha1()
    for part in parts:
        digest.update(np.ascontiguousarray(part).tobytes() if isinstance(part, np.ndarray) else repr(part).encode())
    return digest.digest()


def _kept(store: OrderedDict, key: bytes, make):
    """``store[key]``, made by ``make()`` if absent; the store keeps the :data:`REUSED` last used."""
    if key in store:
        store.move_to_end(key)
        return store[key]
    value = store[key] = make()
    if len(store) > REUSED:
        store.popitem(last=False)
    return value


def forget_reused() -> None:
    """Empty the profiles and patches kept for reuse (a benchmark timing a first call)."""
    _slopes.clear()
    _patches.clear()


def profile_slope(roughness, period: float) -> "ProfileSlope":
    """The :class:`ProfileSlope` of ``roughness``: the same object for the same profile and period while it is
    among the :data:`REUSED` last asked for (the tables are read only)."""
    r = np.asarray(roughness, dtype=float)
    return _kept(_slopes, _key(r, float(period)), lambda: ProfileSlope(r, period))


class ProfileSlope:
    """``r'(x)`` and ``r''(x)`` of a periodic profile at any point: its trigonometric interpolant's
    derivatives sampled ``oversample`` times finer than the grid, between the samples cubic (Keys)."""

    def __init__(self, roughness, period: float, oversample: int = 16):
        r = np.asarray(roughness, dtype=float)
        N = r.size
        M = N * oversample
        spec = np.fft.rfft(r)
        k = 2.0 * np.pi * np.arange(spec.size) / period
        if N % 2 == 0:
            spec[-1] *= 0.5  # the Nyquist harmonic split between its two images, as in wear.fourier_refine
        full = np.zeros(M // 2 + 1, dtype=complex)
        full[: spec.size] = spec
        kk = np.zeros(M // 2 + 1)
        kk[: spec.size] = k
        self.h = period / M
        self.period = float(period)
        self.key = _key(r, float(period), oversample)
        self.d1 = np.fft.irfft(1j * kk * full, n=M) * oversample
        self.d2 = np.fft.irfft(-(kk ** 2) * full, n=M) * oversample
        # Keys' cubic convolution (a = -1/2, exact for cubics) on each interval [x_i, x_i+1] as a polynomial
        # in the fraction f of it, c0 + f (c1 + f (c2 + f c3)), from the samples i - 1 .. i + 2; the table
        # wraps half a period on either side, so that points near the period need no modulo
        coefficients = []
        for v in (self.d1, self.d2):
            p0, p1, p2, p3 = (np.roll(v, 1 - j) for j in range(4))
            coefficients.append(np.stack([p1, 0.5 * (p2 - p0), p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3,
                                          0.5 * (p3 - p0) + 1.5 * (p1 - p2)], axis=1))  # (M, 4)
        both = np.concatenate(coefficients, axis=1)  # (M, 8): r' then r''
        self._wrap = M // 2
        wrapped = np.concatenate([both[-self._wrap:], both, both[: self._wrap]])
        self._tables = {"d1": np.ascontiguousarray(wrapped[:, :4]), "d2": np.ascontiguousarray(wrapped[:, 4:]),
                        "both": wrapped}

    def _rows(self, key, x):
        """The table rows of the intervals holding ``x`` and the fraction ``f`` of each interval."""
        t = np.asarray(x, dtype=float) * (1.0 / self.h)
        i = np.floor(t)
        f = t - i
        k = i.astype(np.intp)
        M = self.d1.size
        if k.size and (k.min() < -self._wrap or k.max() >= M + self._wrap):
            k = np.mod(k, M)
        k += self._wrap
        return np.take(self._tables[key], k, axis=0), f

    def _cubic(self, key, x):
        c, f = self._rows(key, x)
        return c[..., 0] + f * (c[..., 1] + f * (c[..., 2] + f * c[..., 3]))

    def slope(self, x):
        """``r'(x)``."""
        return self._cubic("d1", x)

    def curvature(self, x):
        """``r''(x)``."""
        return self._cubic("d2", x)

    def both(self, x):
        """``r'(x)`` and ``r''(x)`` (one gather of both tables)."""
        c, f = self._rows("both", x)
        return (c[..., 0] + f * (c[..., 1] + f * (c[..., 2] + f * c[..., 3])),
                c[..., 4] + f * (c[..., 5] + f * (c[..., 6] + f * c[..., 7])))


def _nodes(n: int):
    theta = (np.arange(n) + 0.5) * np.pi / n
    return np.cos(theta), np.cos(np.outer(np.arange(n), theta))  # t_j, T_k(t_j)


def _coefficients(values, Tk):
    """Chebyshev coefficients of the values at the Gauss-Chebyshev nodes (rows: positions)."""
    n = Tk.shape[1]
    a = values @ Tk.T * (2.0 / n)
    a[:, 0] *= 0.5
    return a


@dataclass(frozen=True)
class Patches:
    """One patch per wheel position, and its steady rolling solution.

    Attributes
    ----------
    ok : ndarray (K,) of bool
        One patch, pressure >= 0, the gap open around it, the adhesion zone found and consistent.
    centre, half_length : ndarray (K,) [m]
        ``c``, ``w`` of the patch about the wheel.
    force_per_width : ndarray (K,) [N/m]
        ``F_x'`` on the wheel.
    stick_start : ndarray (K,) [m]
        ``e``: the rear end of the adhesion zone (``b1`` in full slip), about the wheel.
    full_slip : ndarray (K,) of bool
    The remaining fields are the expansions :meth:`work` integrates.
    """

    ok: np.ndarray
    centre: np.ndarray
    half_length: np.ndarray
    force_per_width: np.ndarray
    stick_start: np.ndarray
    full_slip: np.ndarray
    a: np.ndarray
    a_stick: np.ndarray
    stick_centre: np.ndarray
    stick_half_length: np.ndarray
    creepage: np.ndarray
    sigma: np.ndarray
    mu: float
    e_star: float
    wheel_x: np.ndarray
    profile: "ProfileSlope"
    radius: float

    def subset(self, rows) -> "Patches":
        """The patches of ``rows`` only."""
        K = self.ok.size
        return Patches(**{f.name: (v[rows] if isinstance(v, np.ndarray) and v.ndim and v.shape[0] == K else v)
                          for f in fields(self) for v in [getattr(self, f.name)]})

    def h0_slope(self, xr):
        """``h0'`` at ``xr`` (K, m) about each wheel."""
        return xr / self.radius - self.profile.slope(self.wheel_x[:, None] + xr)

    def work(self, lo, hi, points: int = 6) -> np.ndarray:
        """The frictional work per unit area over the speed, ``mu p |s| / V`` [Pa], integrated over
        the intervals ``[lo, hi]`` (K, M) about each wheel: [Pa m].

        Each interval is cut to the slip zone ``[b1, e]`` and integrated by Gauss-Legendre, so the
        work moves continuously with the patch's edge and the adhesion zone's.
        """
        b1 = self.centre - self.half_length
        front = np.where(self.full_slip, self.centre + self.half_length, self.stick_start)
        a_ = np.maximum(np.asarray(lo, dtype=float), b1[:, None])
        b_ = np.minimum(np.asarray(hi, dtype=float), front[:, None])
        span = np.where((self.creepage != 0.0)[:, None], np.clip(b_ - a_, 0.0, None), 0.0)  # no slip: no work
        gx, gw = np.polynomial.legendre.leggauss(points)
        out = np.zeros(span.shape)
        row, col = np.nonzero(span > 0.0)  # only the intervals that hold some of the slip zone
        if row.size == 0:
            return out
        sp = span[row, col]
        xg = (a_[row, col] + 0.5 * sp)[:, None] + 0.5 * sp[:, None] * gx[None, :]
        tau = (xg - self.centre[row, None]) / self.half_length[row, None]
        p = np.maximum(0.5 * self.e_star * _pressure_at(self.a[row], tau), 0.0)
        h0s = xg / self.radius - self.profile.slope(self.wheel_x[row, None] + xg)
        s = _slip(self.creepage[row, None], self.sigma[row, None], self.mu, xg, h0s, self.a_stick[row],
                  self.stick_centre[row], self.stick_half_length[row], self.full_slip[row])
        out[row, col] = (self.mu * p * np.abs(s)) @ gw * 0.5 * sp
        return out


def _pressure_series(a, tau):
    """``sqrt(1 - t^2) sum_{k>=1} a_k U_{k-1}(t)`` at the points ``tau`` (m,), the same for every row of ``a``."""
    n = a.shape[1]
    basis = np.empty((n - 1, tau.size))  # U_{k-1}(tau), k = 1 .. n - 1
    basis[0] = 1.0
    if n > 2:
        basis[1] = 2.0 * tau
    for k in range(2, n - 1):
        basis[k] = 2.0 * tau * basis[k - 1] - basis[k - 2]
    return (a[:, 1:] @ basis) * np.sqrt(np.clip(1.0 - tau * tau, 0.0, None))[None, :]


def _outside_series(a, t):
    """``sum_{k>=1} a_k rho^k`` with ``rho = t - sgn(t) sqrt(t^2 - 1)`` for ``|t| >= 1`` (K, m)."""
    rho = t - np.sign(t) * np.sqrt(np.clip(t * t - 1.0, 0.0, None))
    out = np.zeros(np.broadcast_shapes(np.shape(t), (a.shape[0], 1)))
    for k in range(a.shape[1] - 1, 0, -1):  # Horner in rho, in place
        out += a[:, k:k + 1]
        out *= rho
    return out


def contacts(slope: ProfileSlope, wheel_x, force_per_width, radius: float, e_star: float, creepage,
             mu: float, nodes: int = NODES) -> Patches:
    """The patch and steady rolling contact of the wheel at each position ``wheel_x`` (K,) [m].

    ``force_per_width`` (K,) [N/m] > 0; ``radius`` the wheel's [m]; the profile is ``slope``'s;
    ``creepage`` one longitudinal creepage for every position, or one per position (K,).  The normal
    contact, which the creepage does not change, is taken from the :data:`REUSED` last solved where the
    profile, positions and loads are the same (a copy: the result is a fresh solution's to the bit).
    """
    X = np.asarray(wheel_x, dtype=float)
    P = np.asarray(force_per_width, dtype=float)
    K = X.size
    xi = np.broadcast_to(np.asarray(creepage, dtype=float), (K,))
    t, Tk = _nodes(nodes)

    def h0_slope(xr):  # xr relative to the wheel, (K, m)
        return xr / radius - slope.slope(X[:, None] + xr)

    c, w, a, ok = (v.copy() for v in _kept(_patches, _key(slope.key, X, P, float(radius), float(e_star), nodes),
                                           lambda: _normal(slope, X, P, radius, e_star, nodes)))

    # --- the adhesion zone [e, b2]: a'_0 = |xi| / mu ---
    b1, b2 = c - w, c + w
    target = np.abs(xi) / mu
    sigma = -np.sign(xi)
    rolling = xi != 0.0

    lo, hi = b1.copy(), b2.copy()  # f(b1) = a_0 - target < 0; f(b2) = h0'(b2) - target
    full = (h0_slope(b2[:, None])[:, 0] - target <= 0.0) | ~rolling  # no adhesion zone to find
    # Carter's adhesion half-width for the patch's a_1 (w / R on the Hertz profile): c / w = 1 - target / a_1
    ratio = np.clip(1.0 - target / np.maximum(a[:, 1], 1e-300), 1e-6, 1.0 - 1e-6)
    e = np.where(full, b1, b2 - 2.0 * w * ratio)
    rows = np.flatnonzero(~full)
    for _ in range(ITERATIONS):
        if rows.size == 0:
            break
        er = e[rows]
        cc, ww = 0.5 * (er + b2[rows]), 0.5 * (b2[rows] - er)
        xs = cc[:, None] + ww[:, None] * t[None, :]
        d1, d2 = slope.both(X[rows, None] + xs)
        f = (xs / radius - d1).mean(axis=1) - target[rows]
        df = 0.5 * ((1.0 / radius - d2) * (1.0 - t[None, :])).mean(axis=1)
        lo[rows] = np.where(f < 0.0, er, lo[rows])
        hi[rows] = np.where(f >= 0.0, er, hi[rows])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = er - f / df
        inside = np.isfinite(step) & (step >= lo[rows]) & (step <= hi[rows])
        e[rows] = np.where(inside, step, 0.5 * (lo[rows] + hi[rows]))
        rows = rows[(np.abs(f) > 1e-12 * np.maximum(target[rows], 1e-300)) & (np.abs(e[rows] - er) > 1e-13 * w[rows])]
    ok[rows] = False
    cc, ww = 0.5 * (e + b2), 0.5 * (b2 - e)
    xs = cc[:, None] + ww[:, None] * t[None, :]
    a_st = np.where(full[:, None], 0.0, _coefficients(h0_slope(xs), Tk))
    # the corrective traction is a pressure of the tilted profile on the adhesion zone: >= 0 there
    p_star = _pressure_series(a_st, t)
    ok &= full | np.all(p_star >= -1e-9 * np.abs(p_star).max(axis=1, keepdims=True), axis=1)
    P_star = np.pi * e_star * ww * a_st[:, 1] / 4.0
    Fx = np.where(rolling, sigma * mu * (P - P_star), 0.0)

    if rolling.any():
        # the slip runs the creepage's way over the slip zone (checked at Chebyshev points of it)
        span = np.where(full, 2.0 * w, e - b1)
        xs = b1[:, None] + 0.5 * span[:, None] * (1.0 + t[None, :])
        s = _slip(xi[:, None], sigma[:, None], mu, xs, h0_slope(xs), a_st, cc, ww, full)
        ok &= ~rolling | np.all(s * np.sign(xi)[:, None] >= -1e-6 * np.abs(xi)[:, None], axis=1)
    return Patches(ok, c, w, Fx, e, full, a, a_st, cc, ww, xi.copy(), sigma, float(mu), float(e_star),
                   X, slope, float(radius))


def _normal(slope: ProfileSlope, X, P, radius: float, e_star: float, nodes: int):
    """The patch of each position without the creepage: its centre ``c`` and half-length ``w`` about the wheel,
    the pressure's Chebyshev coefficients ``a`` and whether one patch holds (``ok``), as :func:`contacts`."""
    K = X.size
    t, Tk = _nodes(nodes)

    def h0_slope(xr):  # xr relative to the wheel, (K, m)
        return xr / radius - slope.slope(X[:, None] + xr)

    # --- the patch: a_0 = 0, pi E* w a_1 / 4 = P (Newton on c, w; the rows not yet settled) ---
    c = np.zeros(K)
    w = np.sqrt(4.0 * P * radius / (np.pi * e_star))
    ok = np.ones(K, dtype=bool)
    rows = np.arange(K)
    s = np.pi * e_star / 4.0
    for _ in range(ITERATIONS):
        cr, wr = c[rows], w[rows]
        xr = cr[:, None] + wr[:, None] * t[None, :]
        d1, d2 = slope.both(X[rows, None] + xr)
        g1, g2 = xr / radius - d1, 1.0 / radius - d2
        a0 = g1.mean(axis=1)
        a1 = (g1 * t).mean(axis=1) * 2.0
        J11, J12 = g2.mean(axis=1), (g2 * t).mean(axis=1)
        J21, J22 = s * wr * 2.0 * (g2 * t).mean(axis=1), s * (a1 + wr * 2.0 * (g2 * t * t).mean(axis=1))
        F2 = s * wr * a1 - P[rows]
        det = J11 * J22 - J12 * J21
        with np.errstate(divide="ignore", invalid="ignore"):
            dc = (a0 * J22 - F2 * J12) / det
            dw = (J11 * F2 - J21 * a0) / det
        bad = ~np.isfinite(dc) | ~np.isfinite(dw)
        dc, dw = np.where(bad, 0.0, dc), np.where(bad, 0.0, dw)
        # damped: the half-length stays positive, the centre moves at most half of it
        clipped = (np.abs(dw) > 0.5 * wr) | (np.abs(dc) > 0.5 * wr)
        dw = np.clip(dw, -0.5 * wr, 0.5 * wr)
        dc = np.clip(dc, -0.5 * wr, 0.5 * wr)
        c[rows], w[rows] = cr - dc, wr - dw
        ok[rows[bad]] = False
        settled = bad | ((np.abs(dc) < 1e-11 * wr) & (np.abs(dw) < 1e-11 * wr) & ~clipped)
        rows = rows[~settled]
        if rows.size == 0:
            break
    ok[rows] = False  # no single patch: its Newton iteration does not settle
    xr = c[:, None] + w[:, None] * t[None, :]
    a = _coefficients(h0_slope(xr), Tk)
    # the pressure at the nodes and the gap beyond the edges
    p_nodes = 0.5 * e_star * _pressure_series(a, t)
    ok &= np.all(p_nodes >= -1e-9 * np.abs(p_nodes).max(axis=1, keepdims=True), axis=1)
    ok &= _gap_open(a, c, w, h0_slope)

    return c, w, a, ok


def _slip(creepage, sigma, mu, xr, h0s, a_st, cc, ww, full):
    """``s / V = xi + sigma mu (h0' - H q* / (sigma mu))`` in the slip zone, ``H q*`` from the adhesion
    zone's expansion (none in full slip)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ts = np.where(full[:, None], -1.0, np.minimum((xr - cc[:, None]) / ww[:, None], -1.0))
    return creepage + sigma * mu * (h0s - _outside_series(a_st, ts))


def _pressure_at(a, tau):
    """``sqrt(1 - t^2) sum_{k>=1} a_k U_{k-1}(t)`` at points ``tau`` (K, m) of each row (Clenshaw)."""
    n = a.shape[1]
    two_tau = 2.0 * tau
    b1 = np.zeros_like(tau)
    b2 = np.zeros_like(tau)
    for k in range(n - 1, 0, -1):  # b_k = a_k + 2 tau b_k+1 - b_k+2, in place: b2 takes b_k
        b2 *= -1.0
        b2 += a[:, k:k + 1]
        b2 += two_tau * b1
        b1, b2 = b2, b1
    return np.sqrt(np.clip(1.0 - tau * tau, 0.0, None)) * b1


def _gap_open(a, c, w, h0_slope):
    """The deformed gap stays open from each edge out to three half-lengths: its slope
    ``h0' - sum a_k rho^k`` integrated outwards (trapezoidal) stays positive."""
    K = c.size
    out = np.ones(K, dtype=bool)
    # points spaced as (1 + s^2): dense near the edge, where the gap opens as d^(3/2)
    s = np.linspace(0.0, 1.0, GAP_CHECKS + 1)[1:]
    dist = 2.0 * s * s  # in half-lengths beyond the edge
    for side in (1.0, -1.0):
        tt = side * (1.0 + dist)[None, :] * np.ones((K, 1))
        xr = c[:, None] + w[:, None] * tt
        gap_slope = h0_slope(xr) - _outside_series(a, tt)
        steps = np.diff(np.concatenate([np.zeros((K, 1)), w[:, None] * dist[None, :]], axis=1), axis=1)
        slopes = np.concatenate([np.zeros((K, 1)), gap_slope], axis=1)
        gap = side * np.cumsum(0.5 * (slopes[:, 1:] + slopes[:, :-1]) * steps, axis=1)
        out &= np.all(gap > 0.0, axis=1)
    return out
