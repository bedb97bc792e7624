"""FASTSIM on the rail's profile: the simplified theory's normal and tangential contact on the centre line.

Kalker's simplified theory treats the surface as an elastic foundation for the
normal as for the tangential problem (Kalker 1990, section 3.5): the pressure
is proportional to the interpenetration,

    p(x, y) = (delta - z(x, y))_+ / L_n,

which on the Hertz geometry is FASTSIM's parabolic pressure.  Here the
separation carries the rail's longitudinal profile r(x) under the wheel at x_k,

    z(x, y) = x^2 / (2 R) - (r(x_k + x) - r(x_k)) + y^2 / (2 R_y),

so a patch exists on any finite profile: it shortens on a crest, lengthens in
a hollow and falls into pieces where the profile has several crests under the
wheel; a concave rail (1/R_eff <= 0), where no Hertz ellipse exists, is one
more profile.  The foundation's constants come from the Hertz ellipse of the
same force on the smooth rail (semi-axes a0, b0): ``delta0 = a0^2 / (2 R)``,
``R_y = b0^2 / (2 delta0)`` and ``L_n = pi a0 b0 delta0 / (2 F)``, so that on
the smooth rail the patch is that ellipse and the pressure FASTSIM's; the
tangential flexibilities are Kalker's for that ellipse
(:func:`railrough.components.contact.fastsim.flexibilities`).  This follows the
non-elliptic FASTSIM of Kik & Piotrowski (1996), whose patch is the
interpenetration region of a reduced (virtual) penetration; here the
reduction is the calibration on the smooth rail's ellipse.

Across the rail the integral of ``(c - y^2/(2 R_y))_+`` is
``(4/3) sqrt(2 R_y) c^(3/2)``: the force ``F = (4/3) sqrt(2 R_y)/L_n
integral (delta - z(x, 0))_+^(3/2) dx`` fixes delta (Newton's steps from
above: the integral is convex and increasing in delta).  The tangential problem is FASTSIM on the centre line y = 0
(:mod:`railrough.components.contact.fastsim`), marched from the leading edge of
a window that moves with the wheel, the traction bound ``mu p(x, 0)``; where
the pressure is zero the traction is zero.  The wear is the frictional work
per element (Eq. (1)-(2) of Sheng et al. 2006).  Each step of the march runs
from one element's centre to the next; where sliding starts inside it (the
trial traction and the bound, both linear between the centres, meet), it
slides from that point and that traction on, and its work is placed in the
middle of the part that slides: the work's place converges at second order
in the element, where the element's centre would be half an element off.

References
----------
J.J. Kalker, *Three-dimensional elastic bodies in rolling contact*, 1990.
J. Kik, J. Piotrowski, A fast, approximate method to calculate normal load at
contact between wheel and rail and creep forces during rolling, 2nd Mini
Conference on Contact Mechanics and Wear of Rail/Wheel Systems, Budapest 1996.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fastsim import flexibilities, weighted_flexibility
from .hertz import hertz_ellipse

__all__ = ["ProfileFastsim", "Foundation", "foundation", "approach", "profile_fastsim"]

#: Newton steps for the approach at most (about 10 from the bracket), and the step that ends them, relative
#: to the smooth rail's approach
APPROACH_STEPS = 60
APPROACH_TOLERANCE = 1e-13


@dataclass(frozen=True)
class Foundation:
    """The elastic foundation calibrated on the smooth rail's Hertz ellipse (per contact, shape (K,)).

    Attributes
    ----------
    a0, b0 : ndarray
        Semi-axes of the smooth rail's ellipse [m] (rolling, lateral).
    lateral_radius : ndarray
        ``R_y`` [m]: the lateral radius of the separation that makes the smooth patch that ellipse.
    compliance : ndarray
        ``L_n`` [m/Pa]: interpenetration per unit pressure.
    delta0 : ndarray
        The approach on the smooth rail, ``a0^2 / (2 R)`` [m].
    """

    a0: np.ndarray
    b0: np.ndarray
    lateral_radius: np.ndarray
    compliance: np.ndarray
    delta0: np.ndarray

    def force_factor(self) -> np.ndarray:
        """``(4/3) sqrt(2 R_y) / L_n``: the force per ``integral (delta - z)_+^(3/2) dx`` [N/m^(5/2)]."""
        return (4.0 / 3.0) * np.sqrt(2.0 * self.lateral_radius) / self.compliance


def foundation(force, wheel_radius, transverse_radius, e_star) -> Foundation:
    """The foundation of each normal force on the smooth rail (see the module's notes)."""
    F = np.asarray(force, dtype=float)
    ell = hertz_ellipse(F, 1.0 / wheel_radius, 1.0 / transverse_radius, e_star)
    a0, b0 = np.asarray(ell.a, dtype=float), np.asarray(ell.b, dtype=float)
    delta0 = a0**2 / (2.0 * wheel_radius)
    return Foundation(a0=a0, b0=b0, lateral_radius=b0**2 / (2.0 * delta0),
                      compliance=np.pi * a0 * b0 * delta0 / (2.0 * F), delta0=delta0)


def approach(gap, force, found: Foundation, dx) -> np.ndarray:
    """The approach delta [m] per row of ``gap`` (K, n) [m] that carries ``force`` (K,) [N].

    ``gap`` is the centre line's separation z(x, 0) at the centres of elements of length ``dx``.  The load
    ``sum (delta - z)_+^(3/2)`` is convex and increasing in delta: Newton's steps from a delta above the root
    stay above it and converge (by a third of the distance while the load is a power of it, quadratically
    near the root).
    """
    target = np.asarray(force, dtype=float) / (found.force_factor() * dx)
    lo = gap.min(axis=1)

    def load(delta):
        c = np.clip(delta[:, None] - gap, 0.0, None)
        root = np.sqrt(c)
        return (c * root).sum(axis=1), 1.5 * root.sum(axis=1)

    delta = lo + found.delta0
    short = load(delta)[0] < target
    while short.any():
        delta = np.where(short, lo + 2.0 * (delta - lo), delta)
        short = load(delta)[0] < target
    for _ in range(APPROACH_STEPS):
        value, slope = load(delta)
        step = (value - target) / slope
        delta = delta - step
        if np.all(np.abs(step) <= APPROACH_TOLERANCE * found.delta0):
            break
    return delta


@dataclass(frozen=True)
class ProfileFastsim:
    """FASTSIM on the centre line of a batch of patches on the profile (K rows, n elements, trailing edge first).

    Attributes
    ----------
    pressure : ndarray (K, n)
        Centre-line pressure p(x, 0) [Pa].
    traction : ndarray (K, n)
        Longitudinal traction on the wheel [Pa].
    power_density : ndarray (K, n)
        Frictional power per unit area [W/m^2]; the wear of a rail point crossing an element is
        ``(K/rho) power_density dx / V``: the work of the march from the centre of element e + 1 to
        that of e (the traction times the slip, sliding from where the trial traction meets the bound).
    work_offset : ndarray (K, n)
        Where that work is done [m], from the centre of element e towards the leading edge (0 to dx):
        the middle of the part of the interval that slides.
    approach : ndarray (K,)
        The approach delta [m] (relative to the profile under the wheel).
    """

    pressure: np.ndarray
    traction: np.ndarray
    power_density: np.ndarray
    work_offset: np.ndarray
    approach: np.ndarray

    def touches_window(self) -> np.ndarray:
        """Rows whose pressure reaches the window's first or last element (a wider window is needed)."""
        return (self.pressure[:, 0] > 0.0) | (self.pressure[:, -1] > 0.0)


def profile_fastsim(gap, force, xi, eta, phi, *, wheel_radius, transverse_radius, e_star, G, nu, mu,
                    dx, speed) -> ProfileFastsim:
    """Normal and tangential contact of a batch of wheel positions on the profile.

    Parameters
    ----------
    gap : ndarray (K, n)
        ``x^2/(2R) - (r(x_k + x) - r(x_k))`` [m] at the element centres ``x`` of a window of ``n``
        elements of length ``dx`` [m], ordered by increasing x (the trailing edge first).
    force : ndarray (K,)
        Normal force [N], > 0.
    xi, eta, phi : float or ndarray (K,)
        Longitudinal and lateral creepage, spin [1/m].
    wheel_radius, transverse_radius : float
        The wheel's rolling radius and the rail head's transverse radius [m].
    e_star, G, nu, mu : float
        Contact modulus, shear modulus [Pa], Poisson's ratio, coefficient of friction.
    dx : float
        Element length [m].
    speed : float
        Rolling speed [m/s].

    Returns
    -------
    ProfileFastsim
    """
    gap = np.asarray(gap, dtype=float)
    K, n = gap.shape
    F = np.asarray(force, dtype=float)
    found = foundation(F, wheel_radius, transverse_radius, e_star)
    delta = approach(gap, F, found, dx)
    p = np.clip(delta[:, None] - gap, 0.0, None) / found.compliance[:, None]
    xi, eta, phi = (np.broadcast_to(np.asarray(v, dtype=float), (K,)) for v in (xi, eta, phi))
    L1, L2, L3 = flexibilities(found.a0, found.b0, G, nu)
    L = weighted_flexibility(L1, L2, L3, found.a0, found.b0, xi, eta, phi)
    # x from the patch's centre of pressure: the point about which the spin turns
    x = (np.arange(n) - 0.5 * (n - 1)) * dx
    x = x[None, :] - ((p * x[None, :]).sum(axis=1) / p.sum(axis=1))[:, None]
    wx = dx * xi / L1
    wy = dx * eta / L2
    wyx = dx * phi / L3
    kslip = 0.5 * speed * L / dx
    g = mu * p
    qx = np.zeros(K)
    qy = np.zeros(K)
    # per element: the traction after the step and the trial traction of the step (x, y)
    traction = np.zeros((K, n))
    side = np.zeros((K, n))
    trial_x = np.zeros((K, n))
    trial_y = np.zeros((K, n))
    dens = np.zeros((K, n))
    u = delta[:, None] - gap
    # the march from the centre of element e + 1 to that of e; upstream of the window, no contact
    u_up = _upstream(u, -1.0)
    entering = (u_up <= 0.0) & (u > 0.0)
    f = np.where(entering, u / np.where(entering, u - u_up, 1.0), 1.0)
    for e in range(n - 1, -1, -1):
        # a patch (or a piece of one) that begins inside the interval: the rigid slip from its edge (where
        # u = delta - z crosses zero) on
        qhx = qx - f[:, e] * wx
        qhy = qy - f[:, e] * (wy + wyx * (x[:, e] + 0.5 * f[:, e] * dx))
        mag = np.hypot(qhx, qhy)
        scale = np.where(mag > g[:, e], g[:, e] / np.where(mag > 0.0, mag, 1.0), 1.0)
        nqx, nqy = qhx * scale, qhy * scale
        dens[:, e] = kslip * ((qx + nqx) * (qhx - nqx) + (qy + nqy) * (qhy - nqy))
        qx, qy = nqx, nqy
        traction[:, e], side[:, e] = qx, qy
        trial_x[:, e], trial_y[:, e] = qhx, qhy
    tau, leaving = _sliding_start(u, u_up, entering, np.hypot(trial_x, trial_y), g)
    # where sliding starts inside an interval, it slides from the traction there (on the stick line) on
    dens += kslip[:, None] * tau * ((trial_x - _upstream(traction, 0.0)) * (trial_x - traction)
                                    + (trial_y - _upstream(side, 0.0)) * (trial_y - side))
    # the work's place: the middle of the part of the interval that slides, from the centre of e
    span = u_up / np.where(leaving, u_up - u, 1.0)
    offset = np.where(leaving, (1.0 - 0.5 * span) * dx, 0.5 * (1.0 - tau) * f * dx)
    return ProfileFastsim(pressure=p, traction=traction, power_density=dens, work_offset=offset, approach=delta)


def _upstream(a, fill):
    """The values at the element upstream (e + 1) of each element; ``fill`` beyond the window's leading end."""
    return np.concatenate([a[:, 1:], np.full((a.shape[0], 1), fill, dtype=a.dtype)], axis=1)


def _sliding_start(u, u_up, entering, trial, g):
    """Where sliding starts inside the march's intervals, and the intervals a patch ends in.

    In the interval from the centre of element e + 1 (in stick) to that of e (sliding), the trial traction's
    magnitude and the bound are both taken linear: they meet at the fraction ``tau`` of the interval from
    its upstream end (0 where the interval slid from its start: the patch slides from its edge, or slid
    before).  Returns ``tau`` (K, n) and ``leaving`` (K, n): the patch ends inside the interval.
    """
    inside = u > 0.0
    slip = trial > g
    q_up = _upstream(np.minimum(trial, g), 0.0)  # |q| after the step before
    g_up = _upstream(g, 0.0)
    slid = _upstream(slip & inside, False)
    leaving = (u_up > 0.0) & ~inside
    rise = (trial - q_up) - (g - g_up)
    onset = slip & ~slid & ~entering & ~leaving & (rise > 0.0)
    tau = np.where(onset, np.clip((g_up - q_up) / np.where(onset, rise, 1.0), 0.0, 1.0), 0.0)
    return tau, leaving
