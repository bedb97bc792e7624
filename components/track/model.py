"""Periodically supported Timoshenko rail: material laws and dynamic stiffness.

The track of Sheng, Thompson, Jones et al., J. Sound Vib. 293 (2006) Sec. 2,
after Sheng, Jones, Thompson, J. Sound Vib. 282 (2005) 125-149: an infinite
Timoshenko rail with complex moduli on discrete supports every ``L``; each
support is a pad in series with a sleeper mass resting on ballast.

Damping.  The paper's model is hysteretic: a stiffness ``k`` becomes
``k (1 + i eta sgn(omega))``, real at ``omega = 0`` exactly, so that every
response satisfies ``H(-omega) = conj(H(omega))``.  The alternative
``"viscous"`` model uses ``k (1 + i eta omega / omega_ref)``: a dashpot with
the same loss at the reference frequency.  Unlike the hysteretic model its
loss vanishes as ``omega -> 0``, so the mean deflection under a moving
constant load approaches the static deflection; with hysteretic loss (ballast
``eta = 1``) it is smaller.

Sign conventions.  Displacements are positive downwards (in the direction of
the wheel load) and time dependence is ``exp(i omega t)``; a wavenumber
transform is ``u(gamma) = integral u(x) exp(-i gamma x) dx``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.parameters import Parameters

__all__ = ["TrackModel"]

# Laurent coefficients of csc^2(t) - 1/t^2 = sum_k _CSC2[k] t^(2k).
_CSC2 = np.array([1 / 3, 1 / 15, 2 / 189, 1 / 675, 2 / 10395, 1382 / 58046625, 4 / 1403325])


def _csc_sums(theta):
    """``sum_{m != 0} (theta + pi m)^-2`` and ``^-4`` for ``|theta| <= pi/2``.

    Closed forms ``csc^2 - 1/t^2`` and ``csc^4 - (2/3) csc^2 - 1/t^4``, by their
    Taylor series near ``theta = 0`` where the closed forms cancel.
    """
    t = np.asarray(theta, dtype=float)
    small = np.abs(t) < 0.25
    ts = np.where(small, t, 0.0)
    t2 = ts * ts
    # Series: s2 = sum a_k t^2k ; s4 = s2^2 + (2/t^2) s2 - (2/3)(s2 + 1/t^2) + 1/t^4 - 1/t^4 reduced below.
    a = _CSC2
    s2_ser = sum(a[k] * t2**k for k in range(len(a)))
    # csc^4 - (2/3)csc^2 - 1/t^4 with csc^2 = 1/t^2 + s2:  s2^2 + 2 s2 / t^2 - (2/3)/t^2 - (2/3) s2
    # = s2^2 - (2/3) s2 + 2 (s2 - 1/3) / t^2, and (s2 - 1/3)/t^2 = sum_{k>=1} a_k t^(2k-2).
    tail = sum(a[k] * t2 ** (k - 1) for k in range(1, len(a)))
    s4_ser = s2_ser**2 - (2 / 3) * s2_ser + 2 * tail
    tb = np.where(small, 1.0, t)
    csc2 = 1.0 / np.sin(tb) ** 2
    s2_cf = csc2 - 1.0 / tb**2
    s4_cf = csc2**2 - (2 / 3) * csc2 - 1.0 / tb**4
    return np.where(small, s2_ser, s2_cf), np.where(small, s4_ser, s4_cf)


@dataclass(frozen=True)
class TrackModel:
    """Track properties in the form the dynamics needs.

    Parameters
    ----------
    EI, kGA : float
        Bending stiffness ``E I`` and shear stiffness ``kappa G A`` (real parts).
    rhoA, rhoI : float
        Mass per length and rotary inertia per length.
    eta_rail, k_pad, eta_pad, m_sleeper, k_ballast, eta_ballast : float
        Rail loss factor, pad stiffness and loss, sleeper mass, ballast
        stiffness and loss (Table 1).
    spacing : float
        Sleeper spacing ``L``.
    damping : {"hysteretic", "viscous"}
    omega_ref : float
        Reference angular frequency of the viscous model.
    """

    EI: float
    kGA: float
    rhoA: float
    rhoI: float
    eta_rail: float
    k_pad: float
    eta_pad: float
    m_sleeper: float
    k_ballast: float
    eta_ballast: float
    spacing: float
    damping: str = "hysteretic"
    omega_ref: float = 2 * np.pi * 100.0

    @classmethod
    def from_parameters(cls, p: Parameters) -> "TrackModel":
        """Build from a validated parameter set."""
        r = p.rail
        return cls(
            EI=r.youngs_modulus_Pa * r.second_moment_m4,
            kGA=r.shear_coefficient * r.shear_modulus_Pa * r.area_m2,
            rhoA=r.density_kg_m3 * r.area_m2,
            rhoI=r.density_kg_m3 * r.second_moment_m4,
            eta_rail=r.loss_factor,
            k_pad=p.pad.stiffness_N_m,
            eta_pad=p.pad.loss_factor,
            m_sleeper=p.sleeper.mass_kg,
            k_ballast=p.ballast.stiffness_N_m,
            eta_ballast=p.ballast.loss_factor,
            spacing=p.sleeper.spacing_m,
            damping=p.damping.model,
            omega_ref=2 * np.pi * p.damping.reference_frequency_Hz,
        )

    # ---------------------------------------------------------- damping
    def loss(self, eta: float, omega) -> np.ndarray:
        """Complex factor ``1 + i eta sgn(omega)`` (or ``omega/omega_ref`` if viscous)."""
        omega = np.asarray(omega, dtype=float)
        if self.damping == "viscous":
            return 1.0 + 1j * eta * omega / self.omega_ref
        return 1.0 + 1j * eta * np.sign(omega)

    def support_stiffness(self, omega) -> np.ndarray:
        """Dynamic stiffness of one support seen by the rail.

        ``k_s = k_p (k_b - M_s w^2) / (k_p + k_b - M_s w^2)`` with complex
        ``k_p``, ``k_b`` (pad in series with the sleeper mass on ballast).
        """
        omega = np.asarray(omega, dtype=float)
        kp = self.k_pad * self.loss(self.eta_pad, omega)
        kb = self.k_ballast * self.loss(self.eta_ballast, omega)
        ms = self.m_sleeper * omega**2
        return kp * (kb - ms) / (kp + kb - ms)

    def cell_support_stiffness(self, cell, omega) -> np.ndarray:
        """Dynamic stiffness of each support of a :class:`~railrough.components.config.cell.Cell`, shape
        ``(n,) + omega.shape`` [N/m]: :meth:`support_stiffness`'s law with the support's own pad, ballast and
        loss factors."""
        omega = np.asarray(omega, dtype=float)
        ms = self.m_sleeper * omega**2
        out = np.empty((cell.bays,) + omega.shape, dtype=complex)
        for j, (fp, fb, fl) in enumerate(zip(cell.pad_factors, cell.ballast_factors, cell.loss_factors)):
            kp = fp * self.k_pad * self.loss(fl * self.eta_pad, omega)
            kb = fb * self.k_ballast * self.loss(fl * self.eta_ballast, omega)
            out[j] = kp * (kb - ms) / (kp + kb - ms)
        return out

    def beam_moduli(self, omega):
        """Complex ``(E I, kappa G A)`` at angular frequency ``omega``."""
        f = self.loss(self.eta_rail, omega)
        return self.EI * f, self.kGA * f

    # ------------------------------------------------- free Timoshenko beam
    def beam_numerator(self, EI, kGA, omega):
        """Coefficients ``(a, b, c)`` of the free beam's numerator ``a g^4 + b g^2 + c`` in
        :meth:`beam_dynamic_stiffness`, for the moduli ``EI``, ``kGA`` (complex with loss); any dtype."""
        w2 = omega**2
        return EI * kGA, -w2 * (self.rhoI * kGA + self.rhoA * EI), -self.rhoA * w2 * (kGA - self.rhoI * w2)

    def beam_dynamic_stiffness(self, gamma, omega) -> np.ndarray:
        """Free-beam dynamic stiffness ``D(gamma, omega)`` (force per displacement).

        ``D = [EI kGA g^4 - w^2 (rhoI kGA + rhoA EI) g^2 - rhoA w^2 (kGA - rhoI w^2)]
        / (EI g^2 + kGA - rhoI w^2)``; ``gamma`` and ``omega`` broadcast.
        """
        omega = np.asarray(omega, dtype=float)
        EI, kGA = self.beam_moduli(omega)
        g2 = np.asarray(gamma) ** 2
        a, b, c = self.beam_numerator(EI, kGA, omega)
        return (a * g2 * g2 + b * g2 + c) / (EI * g2 + kGA - self.rhoI * omega**2)

    def beam_poles(self, omega):
        """Partial fractions of the free beam: ``1/D = sum_j A_j / (gamma^2 - beta_j^2)``.

        Returns
        -------
        A : ndarray, shape (2, ...)
        beta : ndarray, shape (2, ...)
            Wavenumbers with ``Im(beta) >= 0`` (waves decaying away from a load).
        """
        omega = np.asarray(omega, dtype=float)
        EI, kGA = self.beam_moduli(omega)
        w2 = omega**2
        a, b, c = self.beam_numerator(EI, kGA, omega)
        disc = np.sqrt(b * b - 4 * a * c + 0j)
        # Stable quadratic roots: q = -(b + sgn * sqrt(disc)) / 2 with the larger |q|.
        qp = -(b + disc) / 2
        qm = -(b - disc) / 2
        q = np.where(np.abs(qp) >= np.abs(qm), qp, qm)
        s1 = q / a
        s2 = np.divide(c, q, out=np.zeros_like(q), where=q != 0)
        num1 = EI * s1 + kGA - self.rhoI * w2
        num2 = EI * s2 + kGA - self.rhoI * w2
        A1 = num1 / (a * (s1 - s2))
        A2 = num2 / (a * (s2 - s1))
        beta = np.sqrt(np.stack([s1, s2]) + 0j)
        beta = np.where(beta.imag < 0, -beta, beta)
        return np.stack([A1, A2]), beta

    def lattice_sum(self, q, omega) -> np.ndarray:
        """Floquet lattice sum ``G(q, omega) = (1/L) sum_m 1/D(q + 2 pi m / L, omega)``.

        Closed form from the partial fractions of the beam's Green's function:
        ``(1/L) sum_m 1/(q_m^2 - beta^2) = (i / 2 beta) (1 - z^2) / (1 - 2 z cos qL + z^2)``,
        ``z = exp(i beta L)`` (Sheng, Jones, Thompson 2005).
        """
        A, beta = self.beam_poles(omega)
        z = np.exp(1j * beta * self.spacing)
        cq = np.cos(np.asarray(q) * self.spacing)
        s = (0.5j / beta) * (1 - z * z) / (1 - 2 * z * cq + z * z)
        return (A * s).sum(axis=0)

    def lattice_remainder(self, q, omega, terms: int = 48) -> np.ndarray:
        """Lattice sum without its ``m = 0`` term, ``(1/L) sum_{m != 0} 1/D(q_m, omega)``.

        Needed where ``D(q, omega)`` is small (``q -> 0`` with ``omega -> 0``),
        when ``G - 1/(L D(q))`` would cancel catastrophically.  The two leading
        terms of ``1/D ~ 1/(kGA g^2) + c4/g^4`` are summed in closed form
        (``sum_m (theta + pi m)^-2 = csc^2 theta``) and the rest directly over
        ``|m| <= terms``.  Valid for ``|q| <= pi/L``.
        """
        q = np.asarray(q, dtype=float)
        omega = np.asarray(omega, dtype=float)
        EI, kGA = self.beam_moduli(omega)
        L = self.spacing
        w2 = omega**2
        c4 = (kGA - self.rhoI * w2) / (EI * kGA) + w2 * (self.rhoI * kGA + self.rhoA * EI) / (EI * kGA**2)
        m = np.concatenate([np.arange(-terms, 0), np.arange(1, terms + 1)])
        g = q[..., None] + (2 * np.pi / L) * m
        direct = (1.0 / self.beam_dynamic_stiffness(g, omega[..., None])
                  - 1.0 / (kGA[..., None] * g**2) - c4[..., None] / g**4).sum(axis=-1)
        s2, s4 = _csc_sums(q * L / 2)
        return (direct + (L / 2) ** 2 * s2 / kGA + (L / 2) ** 4 * s4 * c4) / L

    # ------------------------------------------------------- convenience
    @property
    def static_support_stiffness(self) -> float:
        """Series pad/ballast stiffness at zero frequency."""
        return self.k_pad * self.k_ballast / (self.k_pad + self.k_ballast)
