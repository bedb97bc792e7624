"""Carter's closed-form 2D steady rolling contact (partial slip).

A cylinder rolls in +x over a half-plane of the same material; the contact
strip is ``-a <= x <= a`` with Hertz pressure ``p = p0 sqrt(1 - x^2/a^2)``
(rail material enters at the leading edge x = +a).  For a longitudinal
creepage xi below saturation the adhesion zone lies at the leading edge,
``a - 2c <= x <= a``, and the tangential traction on the wheel is

    q(x) = -sgn(xi) mu p0 [ sqrt(1 - x^2/a^2) - (c/a) sqrt(1 - (x - d)^2/c^2) ],

with ``d = a - c``, the second term only in the adhesion zone (slip zone:
q = -sgn(xi) mu p).  Creepage and force:

    |xi| = (2 mu p0 / E*) (1 - c/a) = (mu a / R) (1 - c/a),
    Fx' = -sgn(xi) mu P (1 - (c/a)^2)       (force per unit width).

The local slip velocity of the wheel relative to the rail in the slip zone is

    s(x) = sgn(xi) V (2 mu p0 / (a E*)) sqrt((x - d)^2 - c^2),

largest at the trailing edge.  At and beyond saturation (c = 0) the whole
strip slides with ``|s|/V = |xi| - (2 mu p0/E*) x/a``.

References
----------
F.W. Carter, On the action of a locomotive driving wheel, Proc. R. Soc.
London A 112 (1926) 151-157.
K.L. Johnson, *Contact Mechanics*, 1985, section 8.2 (eqs. 8.39-8.44).
E.A.H. Vollebregt, CONTACT user guide, 2D Carter example (cksi = -2.4e-4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CarterContact", "carter", "carter_frictional_power_density"]


@dataclass(frozen=True)
class CarterContact:
    """Carter's steady 2D solution for one contact.

    Attributes
    ----------
    a, p0 : float
        Hertz half-length [m] and peak pressure [Pa].
    mu, creepage, e_star : float
        Friction coefficient, longitudinal creepage xi, contact modulus [Pa].
    c : float
        Half-length of the adhesion zone [m] (0 in full slip).
    """

    a: float
    p0: float
    mu: float
    creepage: float
    e_star: float
    c: float

    @property
    def d(self) -> float:
        """Centre of the adhesion zone ``a - c`` [m]."""
        return self.a - self.c

    @property
    def saturation_creepage(self) -> float:
        """``2 mu p0 / E* = mu a / R``: the creepage of full slip."""
        return 2.0 * self.mu * self.p0 / self.e_star

    @property
    def adhesion_fraction(self) -> float:
        """Adhesion length over patch length, ``c/a``."""
        return self.c / self.a

    @property
    def force_per_width(self) -> float:
        """Fx' = -sgn(xi) mu P (1 - (c/a)^2) [N/m] (force on the wheel)."""
        P = 0.5 * np.pi * self.a * self.p0
        return -np.sign(self.creepage) * self.mu * P * (1.0 - (self.c / self.a) ** 2)

    def pressure(self, x):
        """Hertz pressure at x [Pa] (0 outside the strip)."""
        u = np.asarray(x, dtype=float) / self.a
        return self.p0 * np.sqrt(np.clip(1.0 - u * u, 0.0, None))

    def traction(self, x):
        """Tangential traction on the wheel at x [Pa]."""
        x = np.asarray(x, dtype=float)
        q = self.mu * self.pressure(x)
        if self.c > 0.0:
            v = (x - self.d) / self.c
            q = q - self.mu * self.p0 * (self.c / self.a) * np.sqrt(np.clip(1.0 - v * v, 0.0, None))
        return -np.sign(self.creepage) * q

    def slip_velocity(self, x, speed):
        """Slip velocity of the wheel relative to the rail at x [m/s] (0 in adhesion and outside)."""
        x = np.asarray(x, dtype=float)
        s = _slip_over_speed(x / self.a, self.c / self.a, abs(self.creepage), self.saturation_creepage)
        return np.sign(self.creepage) * speed * s


def _slip_over_speed(u, gamma, abs_xi, xi_sat):
    """|s|/V at x = u a for the adhesion ratio gamma = c/a (0 beyond saturation)."""
    u = np.asarray(u, dtype=float)
    inside = np.abs(u) <= 1.0
    partial = xi_sat * np.sqrt(np.clip((u - 1.0 + gamma) ** 2 - gamma**2, 0.0, None))
    full = np.clip(abs_xi - xi_sat * u, 0.0, None)
    s = np.where(gamma > 0.0, np.where(u <= 1.0 - 2.0 * gamma, partial, 0.0), full)
    return np.where(inside, s, 0.0)


def carter(a, p0, mu, creepage, e_star) -> CarterContact:
    """Carter's solution for a strip of half-length a and peak pressure p0.

    Parameters
    ----------
    a : float
        Hertz half-length [m], > 0.
    p0 : float
        Peak pressure [Pa], > 0.
    mu : float
        Coefficient of friction, > 0.
    creepage : float
        Longitudinal creepage xi (dimensionless).
    e_star : float
        Contact modulus [Pa].

    Returns
    -------
    CarterContact
    """
    for name, v in (("a", a), ("p0", p0), ("mu", mu), ("e_star", e_star)):
        if not (np.isfinite(v) and v > 0.0):
            raise ValueError(f"{name} = {v!r}: must be > 0, allowed range (0, inf)")
    if not np.isfinite(creepage):
        raise ValueError(f"creepage = {creepage!r}: must be finite")
    xi_sat = 2.0 * mu * p0 / e_star
    c = a * max(0.0, 1.0 - abs(creepage) / xi_sat)
    return CarterContact(a=float(a), p0=float(p0), mu=float(mu), creepage=float(creepage),
                         e_star=float(e_star), c=float(c))


def carter_frictional_power_density(u, a, p0, mu, creepage, e_star):
    """Frictional power per unit area over the speed, ``|q s| / V`` [Pa].

    Vectorised: ``u`` (..., n) positions in units of a (x = u a); ``a``,
    ``p0`` broadcast against ``u[..., :1]``.  Used to integrate the wear
    of Eq. (1) of Sheng et al. (2006) in the quasi-steady Carter model.
    """
    a = np.asarray(a, dtype=float)
    p0 = np.asarray(p0, dtype=float)
    xi_sat = 2.0 * mu * p0 / e_star
    gamma = np.clip(1.0 - abs(creepage) / xi_sat, 0.0, None)
    s = _slip_over_speed(u, gamma, abs(creepage), xi_sat)
    q = mu * p0 * np.sqrt(np.clip(1.0 - u * u, 0.0, None))
    return q * s
