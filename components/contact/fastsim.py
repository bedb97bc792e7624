"""FASTSIM: Kalker's simplified theory of rolling contact on the Hertz ellipse.

The surface is an elastic foundation, displacement = flexibility x traction,
with one flexibility per creepage chosen so that the linear theory is
reproduced exactly (Kalker 1990, section 3.5):

    L1 = 8a / (3 C11 G),  L2 = 8a / (3 C22 G),  L3 = pi a sqrt(a/b) / (4 G C23).

Each strip y of the ellipse (half-length ``a_y = a sqrt(1 - y^2/b^2)``) is
traversed from the leading edge x = a_y towards the trailing edge (the
contact rolls in +x).  Over a step dx the traction on the wheel changes by
``-dx (xi/L1 - phi y/L3, eta/L2 + phi x/L3)`` while it sticks; where this
exceeds the parabolic bound ``g = mu p``, ``p = (2F/(pi a b))(1 - x^2/a^2 -
y^2/b^2)``, it slides with ``q = g qh/|qh|`` and the slip velocity of the
wheel relative to the rail is ``s = -V L (qh - q)/dx`` (L the creepage
weighted flexibility of Kalker 1982), so that q opposes s.

Everything is vectorised over a batch of contacts and over the strips; the
only Python loop runs over the elements of a strip.

References
----------
J.J. Kalker, A fast algorithm for the simplified theory of rolling contact,
Vehicle System Dynamics 11 (1982) 1-13.
J.J. Kalker, *Three-dimensional elastic bodies in rolling contact*, 1990.
A. Johansson, wear with FASTSIM (ref. [24] of Sheng et al. 2006): local wear
``K q s dt / rho`` per element.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kalker import kalker_coefficients

__all__ = ["FastsimResult", "fastsim", "flexibilities", "weighted_flexibility", "fastsim_loop"]


def flexibilities(a, b, G, nu):
    """Kalker's flexibilities L1, L2, L3 [m/Pa] for semi-axes a (rolling), b."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    L1 = 8.0 * a / (3.0 * c11 * G)
    L2 = 8.0 * a / (3.0 * c22 * G)
    L3 = np.pi * a * np.sqrt(a / b) / (4.0 * G * c23)
    return L1, L2, L3


def weighted_flexibility(L1, L2, L3, a, b, xi, eta, phi):
    """The creepage-weighted flexibility L of Kalker (1982) [m/Pa]."""
    c = np.sqrt(a * b)
    num = np.abs(xi) * L1 + np.abs(eta) * L2 + np.abs(phi) * c * L3
    den = np.sqrt(xi**2 + eta**2 + (phi * c) ** 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0.0, num / np.where(den > 0, den, 1.0), L1)


@dataclass(frozen=True)
class FastsimResult:
    """FASTSIM solution for a batch of contacts (batch shape B).

    Attributes
    ----------
    fx, fy, mz : ndarray (B,)
        Tangential forces [N] and spin moment [N m] on the wheel.
    adhesion_fraction : ndarray (B,)
        Area fraction of the ellipse in adhesion.
    frictional_power : ndarray (B,)
        Frictional power ``sum -q.s dA`` [W] (q the mean traction of the
        element's step; in steady rolling equal to ``-V(xi Fx + eta Fy + phi Mz)``).
    x, y : ndarray (B, ny, nx)
        Element centres [m] (x rolling, leading edge at x = a_y).
    area : ndarray (B, ny)
        Element area of each strip [m^2].
    traction, slip : ndarray (B, ny, nx, 2) or None
        Traction on the wheel [Pa] and slip velocity of the wheel relative
        to the rail [m/s] per element (``fields=True``).
    stick : ndarray (B, ny, nx) of bool or None
    power_density : ndarray (B, ny, nx) or None
        Frictional power per unit area [W/m^2]; the local wear rate is
        ``K * power_density / rho`` (Eq. 2 of Sheng et al. 2006).
    """

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    adhesion_fraction: np.ndarray
    frictional_power: np.ndarray
    x: np.ndarray | None
    y: np.ndarray | None
    area: np.ndarray
    traction: np.ndarray | None
    slip: np.ndarray | None
    stick: np.ndarray | None
    power_density: np.ndarray | None = None


def _as_batch(name, v, positive=False):
    arr = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite")
    if positive and np.any(arr <= 0.0):
        raise ValueError(f"{name} = {arr[arr <= 0].ravel()[:3].tolist()}: must be > 0, allowed range (0, inf)")
    return arr


def fastsim(a, b, normal_force, xi, eta=0.0, phi=0.0, *, mu, G, nu, speed=1.0,
            nx=50, ny=50, y_over_b=None, fields=True) -> FastsimResult:
    """Solve the steady rolling contact of a batch of Hertz ellipses by FASTSIM.

    Parameters
    ----------
    a, b : float or array (B,)
        Semi-axes in the rolling and lateral direction [m].
    normal_force : float or array (B,)
        Normal force [N], > 0.
    xi, eta, phi : float or array (B,)
        Longitudinal, lateral creepage (dimensionless) and spin [1/m].
    mu : float or array (B,)
        Coefficient of friction.
    G, nu : float
        Shear modulus [Pa] and Poisson's ratio.
    speed : float
        Rolling speed V [m/s] (scales the slip velocities only).
    nx, ny : int
        Elements per strip and number of strips.
    y_over_b : array (ny,), optional
        Strip centres in units of b (default: ny equal strips).  Use
        ``[0.0]`` for the centre line alone (forces then refer to a strip
        of width 2b/ny with ny = 1 and are not meaningful).
    fields : bool
        Keep the element fields (traction, slip, stick, x, y).

    Returns
    -------
    FastsimResult
    """
    a = _as_batch("a", a, positive=True)
    b = _as_batch("b", b, positive=True)
    fn = _as_batch("normal_force", normal_force, positive=True)
    xi, eta, phi = (_as_batch(n, v) for n, v in (("xi", xi), ("eta", eta), ("phi", phi)))
    mu = _as_batch("mu", mu, positive=True)
    if int(nx) < 1 or int(ny) < 1:
        raise ValueError(f"nx = {nx!r}, ny = {ny!r}: must be >= 1")
    a, b, fn, xi, eta, phi, mu = np.broadcast_arrays(a, b, fn, xi, eta, phi, mu)
    shape = a.shape
    a, b, fn, xi, eta, phi, mu = (np.atleast_1d(v).ravel() for v in (a, b, fn, xi, eta, phi, mu))
    L1, L2, L3 = flexibilities(a, b, G, nu)
    L = weighted_flexibility(L1, L2, L3, a, b, xi, eta, phi)
    if y_over_b is None:
        yb = -1.0 + (2.0 * np.arange(ny) + 1.0) / ny
        dy = (2.0 * b / ny)[:, None]
    else:
        yb = np.asarray(y_over_b, dtype=float)
        if np.any(np.abs(yb) >= 1.0):
            raise ValueError("y_over_b: strips must lie inside the ellipse, |y/b| < 1")
        ny = yb.size
        dy = (2.0 * b / ny)[:, None]
    nx = int(nx)
    col = lambda v: v[:, None]  # noqa: E731  (B,) -> (B, 1)
    y = col(b) * yb[None, :]                      # (B, ny)
    ay = col(a) * np.sqrt(1.0 - yb**2)[None, :]   # (B, ny)
    dx = 2.0 * ay / nx
    p0p = 2.0 * fn / (np.pi * a * b)              # parabolic peak with the same force
    gmax = col(mu * p0p) * (ay / col(a)) ** 2     # bound at the strip centre
    wx = col(xi / L1) - col(phi / L3) * y         # rigid slip / flexibility
    eta_l2 = col(eta / L2)
    phi_l3 = col(phi / L3)
    Lc = col(L)
    qx = np.zeros_like(ay)
    qy = np.zeros_like(ay)
    fx = np.zeros_like(ay)
    fy = np.zeros_like(ay)
    pw = np.zeros_like(ay)
    stick_area = np.zeros_like(ay)
    B = a.size
    if fields:
        T = np.empty((B, ny, nx, 2))
        S = np.empty((B, ny, nx, 2))
        ST = np.empty((B, ny, nx), dtype=bool)
        PD = np.empty((B, ny, nx))
        X = np.empty((B, ny, nx))
    # per step: qh = q - step * (wx, eta/L2 + phi x_mid/L3); x = c_i a_y with
    # c_i = 1 - (2i + 1)/nx, so the bound is gmax (1 - c_i^2) and x_mid = cm a_y
    wyc = eta_l2 * dx            # constant part of the lateral increment per full step
    wyx = phi_l3 * ay * dx       # spin part, times cm
    wxd = wx * dx
    kslip = (0.5 * speed) * Lc / dx  # dens = kslip / f * ((q_old + q) . (qh - q)), f = step/dx
    mzc = np.zeros_like(ay)
    c_prev = 1.0
    for i in range(nx):
        ci = 1.0 - (2.0 * i + 1.0) / nx
        f = 0.5 if i == 0 else 1.0
        cm = 0.5 * (c_prev + ci)
        qhx = qx - f * wxd
        qhy = qy - f * (wyc + cm * wyx)
        mag2 = qhx * qhx + qhy * qhy
        g = gmax * (1.0 - ci * ci)
        slide = mag2 > g * g
        scale = np.where(slide, g / np.sqrt(np.where(slide, mag2, 1.0)), 1.0)
        nqx = qhx * scale
        nqy = qhy * scale
        dens = (kslip / f) * ((qx + nqx) * (qhx - nqx) + (qy + nqy) * (qhy - nqy))
        qx, qy = nqx, nqy
        fx += qx
        fy += qy
        mzc += ci * qy
        pw += dens
        stick_area += ~slide
        if fields:
            T[:, :, i, 0] = qx
            T[:, :, i, 1] = qy
            S[:, :, i, 0] = (-speed / dx / f) * Lc * (qhx - qx)
            S[:, :, i, 1] = (-speed / dx / f) * Lc * (qhy - qy)
            ST[:, :, i] = ~slide
            X[:, :, i] = ci * ay
            PD[:, :, i] = dens
        c_prev = ci
    mz = ay * mzc - y * fx
    area = dx * dy
    red = lambda f: (f * area).sum(axis=1).reshape(shape)  # noqa: E731
    total_area = area.sum(axis=1) * nx
    res = FastsimResult(
        fx=red(fx), fy=red(fy), mz=red(mz),
        adhesion_fraction=((stick_area * area).sum(axis=1) / total_area).reshape(shape),
        frictional_power=red(pw),
        x=X if fields else None,
        y=np.broadcast_to(y[:, :, None], (B, ny, nx)) if fields else None,
        area=area,
        traction=T if fields else None,
        slip=S if fields else None,
        stick=ST if fields else None,
        power_density=PD if fields else None,
    )
    return res


def fastsim_loop(a, b, normal_force, xi, eta, phi, *, mu, G, nu, speed=1.0, nx=50, ny=50):
    """Plain per-element Python implementation of :func:`fastsim` for one contact.

    The reference for the vectorised version (tests) and the baseline of
    ``benchmarks/contact.py``.  Returns ``(fx, fy, mz, frictional_power)``.
    """
    L1, L2, L3 = (float(v) for v in flexibilities(a, b, G, nu))
    L = float(weighted_flexibility(L1, L2, L3, a, b, xi, eta, phi))
    p0p = 2.0 * normal_force / (np.pi * a * b)
    fx = fy = mz = pw = 0.0
    dy = 2.0 * b / ny
    for j in range(ny):
        yb = -1.0 + (2.0 * j + 1.0) / ny
        y = b * yb
        ay = a * (1.0 - yb * yb) ** 0.5
        dx = 2.0 * ay / nx
        gmax = mu * p0p * (ay / a) ** 2
        qx = qy = 0.0
        x_prev = ay
        for i in range(nx):
            x_i = ay * (1.0 - (2.0 * i + 1.0) / nx)
            step = x_prev - x_i
            xm = 0.5 * (x_prev + x_i)
            qhx = qx - step * (xi / L1 - phi * y / L3)
            qhy = qy - step * (eta / L2 + phi * xm / L3)
            g = gmax * (1.0 - (x_i / ay) ** 2)
            mag = (qhx * qhx + qhy * qhy) ** 0.5
            qx_old, qy_old = qx, qy
            if mag > g:
                qx, qy = qhx * g / mag, qhy * g / mag
            else:
                qx, qy = qhx, qhy
            sx = -speed * L * (qhx - qx) / step
            sy = -speed * L * (qhy - qy) / step
            dA = dx * dy
            fx += qx * dA
            fy += qy * dA
            mz += (x_i * qy - y * qx) * dA
            pw += -0.5 * ((qx_old + qx) * sx + (qy_old + qy) * sy) * dA
            x_prev = x_i
    return fx, fy, mz, pw
