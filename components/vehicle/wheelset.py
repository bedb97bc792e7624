"""Rotational dynamics of a wheelset driven by the tangential forces of its wheels.

The wheelset turns about its axle: wheel 1 rolls on the modelled rail, wheel 2 on the opposite one, joined
by the axle's torsional stiffness ``k_t`` and damping ``c_t``; a drive (motor rotor and gears, or a brake
disc), referred to the axle through its gear stage (inertia ``i^2 J_m``, coupling stiffness ``i^2 k_m``),
may sit beside wheel 2.  The rail's tangential force ``F`` on a wheel (along the travel, the sign of the
contact models: opposite to the creepage) acts at the wheel's radius ``R``: its torque on the wheel is
``-R F``.  With the wheelset's rotation ``Omega = Omega_0 + theta'`` the longitudinal creepage is
``xi = (V - Omega R) / V``, so a fluctuation of the rotation is one of the creepage,
``delta xi = -R theta' / V``.

The wheel passes the period ``Lc`` of the track in ``Lc / V``: a quantity along the passage is periodic in
time, and its harmonic ``n`` (wavenumber ``2 pi n / Lc``) is a harmonic of the frequency
``omega_n = 2 pi n V / Lc`` (the footing of the track's own response, Sheng et al. 2006 Sec. 2).  The
wheelset responds per harmonic through its mobility ``Y(omega) = i omega (K + i omega C - omega^2 M)^-1``
(:meth:`Wheelset.mobility`); the mean creepage (traction or braking) is the operating point and the mean
torque is the drive's or the brake's, so harmonic 0 carries no fluctuation.  The creepage fluctuation of
wheel 1 per unit fluctuation of its tangential force is then ``G_n = (R^2 / V) (Y_11 + s Y_12)``
(:func:`creepage_gain`): ``s = 1`` when the opposite rail is the same as the modelled one (both wheels feel
the same force), ``s = 0`` when it is smooth, where wheel 2's force follows its creepage only, by the
contact's creep slope ``dF/dxi`` at the operating point: a damper ``R^2 |dF/dxi| / V`` on wheel 2.

A wheel on its rail is damped the same way by its own creep force, ``R^2 |dF/dxi| / V``
(``dF/dxi < 0``): the loop of creepage and force is stable below saturation and is closed by
:func:`closed_loop`.

The two-wheel torsional mode has ``f_0 = (1 / 2 pi) sqrt(k_t (J_1 + J_2) / (J_1 J_2))`` and the damping
ratio ``zeta = c_t / (2 sqrt(k_t J_1 J_2 / (J_1 + J_2)))``.  The torsional modes of driven and braked
wheelsets are among the constant-frequency mechanisms that fix the wavelength of corrugation (Grassie,
Proc. IMechE F 223 (2009) 581-596; Grassie and Kalousek, Proc. IMechE F 207 (1993) 57-68).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.sparse.linalg import LinearOperator, gmres

from ...errors import RailroughError
from ..config import parameter_table as _table
from ..contact.wear import ALONG_MODELS, creep_slope, passage_contact

__all__ = ["Wheelset", "WheelsetError", "OPPOSITE", "creepage_gain", "creepage_fluctuation", "closed_loop",
           "LoopResult", "WheelsetPassage", "loop_passage", "wheelset_passage", "wheel_gains"]

#: The largest creepage a contact takes (the parameter table's range of contact.creepage_long).
MAX_CREEPAGE = float(_table.by_key("contact.creepage_long").bounds()[1])
#: The loop's last change that still closes it when its steps stall, as a part of the largest creepage
#: (:func:`closed_loop`): the wear per passage then errs by about twice that part.
STALL = 1e-3
#: What the opposite rail is: the same as the modelled one, or smooth (:func:`creepage_gain`).
OPPOSITE = ("smooth", "same")


class WheelsetError(RailroughError, ValueError):
    """A wheelset or a loop that cannot be built: ``problems`` name the quantity, its value and its range."""

    def __init__(self, problems: list[str]):
        super().__init__("; ".join(problems))
        self.problems = problems


@dataclass(frozen=True)
class Wheelset:
    """The rotational degrees of freedom of a wheelset (module notes).

    Attributes
    ----------
    radius_m : float
        Rolling radius ``R`` of both wheels [m].
    wheel_inertia_kg_m2 : float
        Polar moment of inertia of each wheel with its half of the axle, ``J_1 = J_2`` [kg m^2].
    axle_stiffness_N_m_rad : float
        Torsional stiffness ``k_t`` of the axle between the wheels [N m/rad].
    axle_damping_ratio : float
        Damping ratio ``zeta`` of the two-wheel torsional mode (sets ``c_t``).
    drive_inertia_kg_m2 : float
        Inertia of the drive referred to the axle, ``i^2 J_m`` [kg m^2]; 0: no drive.
    drive_stiffness_N_m_rad : float
        Torsional stiffness of the drive's coupling referred to the axle, ``i^2 k_m`` [N m/rad], between
        the drive and wheel 2.
    drive_damping_ratio : float
        Damping ratio of the drive's coupling (on the drive against a fixed axle).
    """

    radius_m: float = 0.575
    wheel_inertia_kg_m2: float = 110.0
    axle_stiffness_N_m_rad: float = 5.5e6
    axle_damping_ratio: float = 0.02
    drive_inertia_kg_m2: float = 0.0
    drive_stiffness_N_m_rad: float = 0.0
    drive_damping_ratio: float = 0.0

    def __post_init__(self):
        problems = []
        for name, lo in (("radius_m", 0.0), ("wheel_inertia_kg_m2", 0.0), ("axle_stiffness_N_m_rad", 0.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > lo):
                problems.append(f"wheelset.{name} = {v!r}: must be finite and > 0")
        for name in ("axle_damping_ratio", "drive_inertia_kg_m2", "drive_stiffness_N_m_rad", "drive_damping_ratio"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                problems.append(f"wheelset.{name} = {v!r}: must be finite and >= 0")
        if self.drive_inertia_kg_m2 > 0.0 and not self.drive_stiffness_N_m_rad > 0.0:
            problems.append(f"wheelset.drive_stiffness_N_m_rad = {self.drive_stiffness_N_m_rad!r}: a drive "
                            f"(drive_inertia_kg_m2 = {self.drive_inertia_kg_m2!r}) needs a coupling stiffness > 0")
        if problems:
            raise WheelsetError(problems)

    @classmethod
    def of(cls, params) -> "Wheelset":
        """The wheelset of a parameter set: ``[wheelset]`` and the wheel's radius."""
        w = params.wheelset
        return cls(params.wheel.radius_m, w.wheel_inertia_kg_m2, w.axle_stiffness_N_m_rad, w.axle_damping_ratio,
                   w.drive_inertia_kg_m2, w.drive_stiffness_N_m_rad, w.drive_damping_ratio)

    @property
    def has_drive(self) -> bool:
        return self.drive_inertia_kg_m2 > 0.0

    @property
    def axle_damping_N_m_s_rad(self) -> float:
        """``c_t = 2 zeta sqrt(k_t J_1 J_2 / (J_1 + J_2))``."""
        J = self.wheel_inertia_kg_m2
        return 2.0 * self.axle_damping_ratio * math.sqrt(self.axle_stiffness_N_m_rad * J / 2.0)

    @property
    def torsional_frequency_Hz(self) -> float:
        """Undamped eigenfrequency of the two wheels twisting the axle (no drive, no creep)."""
        J = self.wheel_inertia_kg_m2
        return math.sqrt(self.axle_stiffness_N_m_rad * 2.0 / J) / (2.0 * math.pi)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, damping and stiffness matrices ``M, C, K`` of ``(theta_1, theta_2[, theta_drive])``."""
        J, k, c = self.wheel_inertia_kg_m2, self.axle_stiffness_N_m_rad, self.axle_damping_N_m_s_rad
        n = 3 if self.has_drive else 2
        M, C, K = (np.zeros((n, n)) for _ in range(3))
        M[0, 0] = M[1, 1] = J
        twist = np.array([[1.0, -1.0], [-1.0, 1.0]])
        K[:2, :2] += k * twist
        C[:2, :2] += c * twist
        if self.has_drive:
            Jd, kd = self.drive_inertia_kg_m2, self.drive_stiffness_N_m_rad
            cd = 2.0 * self.drive_damping_ratio * math.sqrt(kd * Jd)
            M[2, 2] = Jd
            K[np.ix_([1, 2], [1, 2])] += kd * twist
            C[np.ix_([1, 2], [1, 2])] += cd * twist
        return M, C, K

    def mobility(self, omega, wheel_dampers=(0.0, 0.0)) -> np.ndarray:
        """Angular velocity per torque, ``Y(omega) = i omega (K + i omega C - omega^2 M)^-1``, shape
        ``omega.shape + (n, n)`` [rad/(s N m)], for ``omega != 0``; ``wheel_dampers`` [N m s/rad] are added on
        the wheels (their rails' creep damping, ``R^2 |dF/dxi| / V``)."""
        M, C, K = self.matrices()
        C = C.copy()
        C[0, 0] += wheel_dampers[0]
        C[1, 1] += wheel_dampers[1]
        w = np.asarray(omega, dtype=float)[..., None, None]
        return 1j * w * np.linalg.inv(K + 1j * w * C - w * w * M)


def _checked_loop_inputs(speed: float, period_m: float, opposite: str) -> None:
    problems = []
    if not (math.isfinite(speed) and speed > 0.0):
        problems.append(f"speed = {speed!r} m/s: must be finite and > 0")
    if not (math.isfinite(period_m) and period_m > 0.0):
        problems.append(f"period_m = {period_m!r} m: must be finite and > 0")
    if opposite not in OPPOSITE:
        problems.append(f"opposite = {opposite!r}: must be one of {', '.join(OPPOSITE)}")
    if problems:
        raise WheelsetError(problems)


def creepage_gain(wheelset: Wheelset, speed: float, period_m: float, points: int, opposite: str = "smooth",
                  opposite_slope: float = 0.0) -> np.ndarray:
    """``G_n`` for the harmonics ``n = 0 .. points // 2`` of the period: wheel 1's creepage fluctuation per unit
    fluctuation of its tangential force [1/N] (module notes; ``G_0 = 0``).

    ``opposite_slope`` is ``dF/dxi`` of wheel 2 at the operating point [N] (negative below saturation), used
    when the opposite rail is smooth.
    """
    _checked_loop_inputs(speed, period_m, opposite)
    n = np.arange(points // 2 + 1)
    omega = 2.0 * math.pi * n[1:] * speed / period_m
    R = wheelset.radius_m
    damper = R * R * abs(float(opposite_slope)) / speed if opposite == "smooth" else 0.0
    Y = wheelset.mobility(omega, (0.0, damper))
    s = 1.0 if opposite == "same" else 0.0
    G = np.zeros(n.size, dtype=complex)
    G[1:] = R * R / speed * (Y[:, 0, 0] + s * Y[:, 0, 1])
    return G


def creepage_fluctuation(gain: np.ndarray, force) -> np.ndarray:
    """Wheel 1's creepage fluctuation along the passage (N,) from its tangential force along it (N,) [N], by
    the gains of :func:`creepage_gain` (the force's mean carries none)."""
    F = np.asarray(force, dtype=float)
    if F.ndim != 1 or F.size // 2 + 1 != gain.size:
        raise WheelsetError([f"force: shape {F.shape}, the gains are for {gain.size} harmonics (N // 2 + 1)"])
    return np.fft.irfft(gain * np.fft.rfft(F), n=F.size)


@dataclass(frozen=True)
class LoopResult:
    """The closed loop of creepage and tangential force along a passage.

    Attributes
    ----------
    creepage : (N,) array
        Wheel 1's creepage along the passage (the mean one plus its fluctuation).
    force : (N,) array
        Its tangential force there [N] (the contact's, for that creepage).
    iterations : int
        The loop's contact evaluations, the first and the slope's among them.
    change : float
        The last iteration's largest change of the creepage.
    """

    creepage: np.ndarray
    force: np.ndarray
    iterations: int
    change: float


def closed_loop(tangential_force: Callable[[np.ndarray], np.ndarray], gain: np.ndarray, creepage,
                points: int, tol: float = 1e-9, max_iterations: int = 40, slope_step: float = 1e-6) -> LoopResult:
    """Solve ``delta xi = G [F(xi_0 + delta xi)]`` along the passage to ``tol`` (absolute creepage).

    ``tangential_force(xi)`` is the contact's force of wheel 1 at each of the ``points`` grid points for the
    creepage ``xi`` (N,) there; ``creepage`` is ``xi_0``, one value or one per grid point (a creepage the
    vehicle varies along the passage, to which the wheelset's response adds).  Newton steps on the residual
    ``r = delta xi - G F`` with the Jacobian ``I - G k(x)``, ``k(x) = dF/dxi`` of each position (a finite
    difference of ``slope_step``), taken at the operating point and taken again where a step has not
    shrunk the change by a factor of 3 (a slope that changes along the way: a patch that saturates at some
    positions); a step that makes the change grow is halved.  Each step's linear system is solved without
    the contact, by GMRES preconditioned with the mean slope (diagonal per harmonic, ``1 - G_n mean(k)``).
    Where the steps stall (a force that is not smooth in the creepage: patches in pieces past a loss of
    contact) the loop is taken as closed when its last change is at most :data:`STALL` of the largest
    creepage (``LoopResult.change`` says how far).
    """
    N = int(points)
    if N // 2 + 1 != gain.size:
        raise WheelsetError([f"points = {points!r}: the gains are for {gain.size} harmonics (N // 2 + 1)"])
    base = np.array(np.broadcast_to(np.asarray(creepage, dtype=float), (N,)))
    if not np.all(np.isfinite(base)):
        raise WheelsetError([f"creepage: {base[~np.isfinite(base)][0]!r} is not finite"])
    F = np.asarray(tangential_force(base), dtype=float)
    if not np.any(gain):
        return LoopResult(base, F, 1, 0.0)
    sign = 1.0 if base.mean() >= 0.0 else -1.0

    def slopes(at, force):
        return (np.asarray(tangential_force(at + sign * slope_step), dtype=float) - force) / (sign * slope_step)

    k = slopes(base, F)
    evaluations = 2
    dxi = np.zeros(N)
    change, previous = math.inf, math.inf
    for _ in range(max_iterations):
        update = _chord_step(gain, k, dxi - creepage_fluctuation(gain, F))
        change = float(np.max(np.abs(update)))
        if change > previous:
            update, change = 0.5 * update, 0.5 * change
        dxi = dxi - update
        F = np.asarray(tangential_force(base + dxi), dtype=float)
        evaluations += 1
        if change <= tol:
            return LoopResult(base + dxi, F, evaluations, change)
        if change > previous / 3.0:
            k = slopes(base + dxi, F)
            evaluations += 1
        previous = change
    if change <= STALL * float(np.max(np.abs(base))):
        # a force that is not smooth in the creepage (patches in pieces past a loss of contact): the steps
        # stop at its noise; taken as it is when that is a small part of the creepage (the change is reported)
        return LoopResult(base + dxi, F, evaluations, change)
    raise WheelsetError([f"the creepage and force loop did not converge to {tol:g} in {max_iterations} "
                         f"steps (last change {change:.3g}): the wheelset is near an unstable point (the creep "
                         "slope changes sign along the passage, or the loop's gain exceeds one)"])


def _chord_step(gain: np.ndarray, slopes: np.ndarray, residual: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    """``s`` of ``s - G (k s) = r`` (``k`` the creep slopes, (N,)), by GMRES preconditioned with the mean
    slope's ``P = 1 - G mean(k)`` (diagonal per harmonic).  The operator is invertible for any creep slopes
    ``k <= 0`` of a passive wheelset (``Re G >= 0``), also where they vary along the passage far more than
    their mean (a patch that slides at some positions): a fixed-point iteration on ``P`` would diverge there."""
    N = residual.size
    precondition = 1.0 - gain * float(slopes.mean())

    def solve_p(v):
        return np.fft.irfft(np.fft.rfft(v) / precondition, n=N)

    def apply(s):  # (I - G k) P^-1 s
        x = solve_p(s)
        return x - np.fft.irfft(gain * np.fft.rfft(slopes * x), n=N)

    operator = LinearOperator((N, N), matvec=apply, dtype=float)
    scale = max(float(np.max(np.abs(residual))), 1e-300)
    y, info = gmres(operator, residual / scale, rtol=tol, atol=0.0, restart=min(N, 60), maxiter=20)
    if info != 0:
        raise WheelsetError([f"the loop's linear system did not converge (GMRES: {info}): the wheelset is near an "
                             "unstable point"])
    return solve_p(y) * scale


@dataclass(frozen=True)
class WheelsetPassage:
    """One passage of wheels on wheelsets that respond to their tangential forces.

    Attributes
    ----------
    wear : (N,) array
        The rail's wear per passage [m], summed over the wheels.
    creepage : (W, N) array
        Each wheel's longitudinal creepage at each grid point (the closed loop's).
    traction : (W, N) array
        Its tangential force there [N].
    iterations : (W,) int array
        The loop's contact evaluations per wheel (:func:`closed_loop`).
    """

    wear: np.ndarray
    creepage: np.ndarray
    traction: np.ndarray
    iterations: np.ndarray


def loop_passage(params, force, roughness, creepage_long, creepage_lat, spin, gains, model: str | None = None,
                 speed: float | None = None, static_load=None, tol: float = 1e-9) -> WheelsetPassage:
    """The wear of one passage with each wheel's creepage and tangential force closed along the passage by its
    wheelset's gains (:func:`closed_loop`; the contact of
    :func:`~railrough.components.contact.wear.passage_contact`).

    ``creepage_long`` (W,) or (W, N): each wheel's creepage, constant or as the vehicle varies it along the
    passage; ``gains`` (W, N // 2 + 1) complex: each wheel's ``G_n`` (:func:`creepage_gain`; a row of zeros is
    a rigid wheelset, whose creepage the contact takes as it is).
    """
    model = params.contact.model if model is None else model
    if model not in ALONG_MODELS:
        raise WheelsetError([f"model = {model!r}: a wheelset's loop needs a contact model of "
                             f"{', '.join(ALONG_MODELS)} (the force along the passage)"])
    F = np.atleast_2d(np.asarray(force, dtype=float))
    W, N = F.shape
    V = float(params.operation.speed_m_s if speed is None else speed)
    loads = np.broadcast_to(np.asarray(params.wheel.static_load_N if static_load is None else static_load,
                                       dtype=float), (W,))
    xi = np.asarray(creepage_long, dtype=float)
    base = np.array(np.broadcast_to(xi[:, None] if xi.ndim == 1 else xi, (W, N)))
    lat = np.broadcast_to(np.asarray(creepage_lat, dtype=float), (W,))
    sp = np.broadcast_to(np.asarray(spin, dtype=float), (W,))
    G = np.asarray(gains, dtype=complex)
    if G.shape != (W, N // 2 + 1):
        raise WheelsetError([f"gains: shape {G.shape}, expected ({W}, {N // 2 + 1}): the wheels and the harmonics "
                             "0 .. N // 2"])
    iterations = np.ones(W, dtype=int)

    def traction(w, x):
        # a step of the loop may overshoot the creepages a contact takes (|xi| <= 1): beyond them the patch
        # slides whole, and the force is the one at their end
        return passage_contact(params, F[w:w + 1], roughness, np.clip(x, -MAX_CREEPAGE, MAX_CREEPAGE)[None, :],
                               lat[w:w + 1], sp[w:w + 1], model, V, loads[w:w + 1], wear=False).traction[0]

    for w in range(W):
        if np.any(G[w]):
            loop = closed_loop(lambda x, w=w: traction(w, x), G[w], base[w], N, tol=tol)
            base[w], iterations[w] = np.clip(loop.creepage, -MAX_CREEPAGE, MAX_CREEPAGE), loop.iterations
    result = passage_contact(params, F, roughness, base, lat, sp, model, V, loads)
    return WheelsetPassage(result.wear, base, result.traction, iterations)


def wheelset_passage(params, force, roughness, creepage_long, creepage_lat, spin, wheelset: Wheelset,
                     opposite: str = "smooth", model: str | None = None, speed: float | None = None,
                     static_load=None, tol: float = 1e-9) -> WheelsetPassage:
    """The wear of one passage with each wheel on a wheelset of its own (:class:`Wheelset`): the gains of
    :func:`creepage_gain` and :func:`loop_passage`; ``creepage_long`` (W,) is each wheel's mean creepage
    (traction or braking).  Wheel 2 of a wheelset on a smooth opposite rail is damped by the creep slope of
    the contact on a smooth rail at the wheel's static load and mean creepage (Carter's,
    :func:`~railrough.components.contact.wear.creep_slope`; the contact on the profile gives Carter's force
    on a smooth rail within 0.2 %, tests/unit/test_contact_along.py)."""
    F = np.atleast_2d(np.asarray(force, dtype=float))
    W, N = F.shape
    V = float(params.operation.speed_m_s if speed is None else speed)
    loads = np.broadcast_to(np.asarray(params.wheel.static_load_N if static_load is None else static_load,
                                       dtype=float), (W,))
    xi0 = np.broadcast_to(np.asarray(creepage_long, dtype=float), (W,))
    gains = wheel_gains(params, wheelset, opposite, V, loads, xi0, N)
    return loop_passage(params, F, roughness, xi0, creepage_lat, spin, gains, model, V, loads, tol)


def wheel_gains(params, wheelset: Wheelset, opposite: str, speed: float, loads, creepages, points: int) -> np.ndarray:
    """Each wheel's gains ``G_n`` (W, points // 2 + 1) for its static load and mean creepage
    (:func:`creepage_gain`; on a smooth opposite rail the other wheel's damper from Carter's creep slope,
    :func:`~railrough.components.contact.wear.creep_slope`)."""
    return np.array([creepage_gain(wheelset, speed, params.period_m, points, opposite,
                                   float(creep_slope(params, load, xi)) if opposite == "smooth" else 0.0)
                     for load, xi in zip(loads, creepages)])
