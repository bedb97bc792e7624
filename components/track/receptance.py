"""Stationary receptances of the periodically supported rail, exactly.

Transfer-matrix (Floquet/Bloch) method: the rail is cut at the load point;
each half is a semi-infinite periodic structure whose state must lie in the
span of the two Bloch waves that decay away from the load.  The Bloch waves
are the eigenvectors of the transfer matrix over one period started at the
load point.  No truncation of the track is made, and ``omega = 0`` (the
static deflection) is included.

State vector ``y = [w, psi, M, Q]`` (deflection, section rotation, bending
moment, shear force) of a Timoshenko beam with ``Q = kGA (w' - psi)`` and
``M = EI psi'``: ``w' = psi + Q/kGA``, ``psi' = M/EI``,
``M' = -Q - rhoI w^2 psi``, ``Q' = -rhoA w^2 w - p``.  A point load ``P`` makes
``Q`` jump by ``-P``; a support makes it jump by ``+k_s w``.

References
----------
Sheng, Jones, Thompson, J. Sound Vib. 282 (2005) 125-149;
Mead, J. Sound Vib. 190 (1996) 495-524 (wave propagation in periodic structures).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from .model import TrackModel

__all__ = [
    "rail_receptance",
    "transfer_receptances",
    "bloch_wavenumbers",
    "wheel_receptance",
    "contact_spring_receptance",
]


def _scaled_field_matrix(model: TrackModel, omega: np.ndarray) -> np.ndarray:
    """First-order system matrix in scaled state ``[w, L psi, L^2 M/EI0, L^3 Q/EI0]``."""
    EI, kGA = model.beam_moduli(omega)
    L, EI0 = model.spacing, model.EI
    w2 = omega**2
    A = np.zeros(omega.shape + (4, 4), dtype=complex)
    s = np.array([1.0, L, L * L / EI0, L**3 / EI0])
    # A_hat = S A S^-1, entries A_ij * s_i / s_j.
    A[..., 0, 1] = 1.0 * s[0] / s[1]
    A[..., 0, 3] = (1.0 / kGA) * s[0] / s[3]
    A[..., 1, 2] = (1.0 / EI) * s[1] / s[2]
    A[..., 2, 1] = -model.rhoI * w2 * s[2] / s[1]
    A[..., 2, 3] = -1.0 * s[2] / s[3]
    A[..., 3, 0] = -model.rhoA * w2 * s[3] / s[0]
    return A


class _Transfer:
    """Scaled transfer matrices of one frequency array (vectorised)."""

    def __init__(self, model: TrackModel, omega):
        self.model = model
        self.omega = np.atleast_1d(np.asarray(omega, dtype=float))
        self.A = _scaled_field_matrix(model, self.omega)
        ks = model.support_stiffness(self.omega)
        self.S = np.broadcast_to(np.eye(4, dtype=complex), self.omega.shape + (4, 4)).copy()
        self.S[..., 3, 0] = ks * model.spacing**3 / model.EI
        self.q_scale = model.spacing**3 / model.EI
        self._fields: dict[float, np.ndarray] = {}

    def field(self, length: float) -> np.ndarray:
        """Field transfer matrix over ``length`` (kept: one ``expm`` per distinct length)."""
        key = round(float(length), 12)
        out = self._fields.get(key)
        if out is None:
            if key == 0.0:
                out = np.broadcast_to(np.eye(4, dtype=complex), self.A.shape).copy()
            else:
                out = expm(self.A * key)
            self._fields[key] = out
        return out

    def period(self, x0: float) -> np.ndarray:
        """Map of the state over one period started just right of ``x0`` in ``[0, L)``."""
        return self.field(x0) @ self.S @ self.field(self.model.spacing - x0)

    def propagate(self, y: np.ndarray, x_from: float, x_to: float) -> np.ndarray:
        """Carry a state from ``x_from`` to ``x_to`` (either direction) across supports."""
        L = self.model.spacing
        if x_to == x_from:
            return y
        forward = x_to > x_from
        Sinv = self.S.copy()
        Sinv[..., 3, 0] *= -1
        x = x_from
        if not forward and abs(x / L - round(x / L)) < 1e-12:
            # A state at a support is the state just right of it: going back, undo the support first.
            y = np.einsum("...ij,...j->...i", Sinv, y)
        while (x_to - x) * (1 if forward else -1) > 1e-15:
            if forward:
                nxt = (np.floor(x / L + 1e-12) + 1) * L
                step = min(nxt, x_to)
                y = np.einsum("...ij,...j->...i", self.field(step - x), y)
                if step == nxt and step < x_to:
                    y = np.einsum("...ij,...j->...i", self.S, y)
            else:
                nxt = (np.ceil(x / L - 1e-12) - 1) * L
                step = max(nxt, x_to)
                y = np.einsum("...ij,...j->...i", self.field(step - x), y)
                if step == nxt and step > x_to:
                    y = np.einsum("...ij,...j->...i", Sinv, y)
            x = step
        return y


def _split_bloch(M: np.ndarray):
    lam, vec = np.linalg.eig(M)
    order = np.argsort(np.abs(lam), axis=-1)
    lam = np.take_along_axis(lam, order, axis=-1)
    vec = np.take_along_axis(vec, order[..., None, :], axis=-1)
    return lam, vec[..., :, :2], vec[..., :, 2:]


def _check_load(model: TrackModel, x_load: float) -> None:
    L = model.spacing
    if not 0.0 <= x_load < L:
        raise ValueError(f"x_load = {x_load!r}: must lie in [0, {L:g}) (one sleeper bay)")


def _load_solution(tr: _Transfer, x_load: float):
    """Bloch factors, decaying and growing waves and their amplitudes for a unit load at ``x_load``."""
    lam, decaying, growing = _split_bloch(tr.period(x_load))
    # [decaying, -growing] c = jump of the state across the load (Q by -P, P = 1).
    lhs = np.concatenate([decaying, -growing], axis=-1)
    rhs = np.zeros(tr.omega.shape + (4,), dtype=complex)
    rhs[..., 3] = -tr.q_scale
    c = np.linalg.solve(lhs, rhs[..., None])[..., 0]
    return lam, decaying, growing, c


def _deflection(tr: _Transfer, solution, x_load: float, x_response: float) -> np.ndarray:
    """Deflection at ``x_response`` of the load solution, one value per frequency."""
    lam, decaying, growing, c = solution
    L = tr.model.spacing
    if x_response == x_load:
        return np.einsum("...ij,...j->...i", decaying, c[..., :2])[..., 0]
    # Whole periods by the Bloch factors lambda^j (exact, and free of the
    # growing waves that a repeated transfer would excite by rounding),
    # the rest of the way by the transfer matrices.
    ahead = x_response > x_load
    periods = int(np.floor(abs(x_response - x_load) / L + 1e-12))
    modes = decaying if ahead else growing
    factor = lam[..., :2] ** periods if ahead else lam[..., 2:] ** (-periods)
    y = np.einsum("...ij,...j->...i", modes, factor * (c[..., :2] if ahead else c[..., 2:]))
    start = x_load + (periods * L if ahead else -periods * L)
    if abs(x_response - start) <= 1e-12 * L:
        return y[..., 0]
    return tr.propagate(y, start, x_response)[..., 0]


def rail_receptance(model: TrackModel, omega, x_load: float, x_response=None) -> np.ndarray:
    """Receptance of the rail to a stationary harmonic point load [m/N].

    Parameters
    ----------
    model : TrackModel
    omega : array_like
        Angular frequencies [rad/s]; ``0`` gives the static flexibility.
    x_load : float
        Load position in the bay, ``0 <= x_load < L`` (0 is above a sleeper).
    x_response : float, optional
        Response position (any real ``x``); default the load point.

    Returns
    -------
    ndarray of complex
        ``w(x_response) / P`` for each frequency.
    """
    _check_load(model, x_load)
    tr = _Transfer(model, omega)
    x = x_load if x_response is None else float(x_response)
    out = _deflection(tr, _load_solution(tr, x_load), x_load, x)
    return out.reshape(np.shape(omega)) if np.ndim(omega) else out[0]


def transfer_receptances(model: TrackModel, omega, x_load: float, x_responses) -> np.ndarray:
    """Receptances from one load position to many response positions [m/N].

    The same values as :func:`rail_receptance` for each response position, from
    one Bloch solution of the load and field transfer matrices computed once
    per distinct remaining length (a grid of quarter bays needs a handful).

    Parameters
    ----------
    model : TrackModel
    omega : array_like
        Angular frequencies [rad/s].
    x_load : float
        Load position in the bay, ``0 <= x_load < L``.
    x_responses : array_like
        Response positions (any real ``x``), shape ``(n,)``.

    Returns
    -------
    ndarray of complex, shape ``omega.shape + (n,)``
        ``w(x_responses[k]) / P``.
    """
    _check_load(model, x_load)
    positions = np.atleast_1d(np.asarray(x_responses, dtype=float))
    if positions.ndim != 1:
        raise ValueError(f"x_responses: one-dimensional positions expected, got shape {positions.shape}")
    tr = _Transfer(model, omega)
    solution = _load_solution(tr, x_load)
    out = np.stack([_deflection(tr, solution, x_load, float(x)) for x in positions], axis=-1)
    return out.reshape(np.shape(omega) + positions.shape)


def bloch_wavenumbers(model: TrackModel, omega) -> np.ndarray:
    """Complex Bloch wavenumbers of the two waves decaying in +x.

    From the eigenvalues ``lambda = exp(i q L)`` (``|lambda| < 1``, so
    ``Im q > 0``) of the transfer matrix over one period.

    Returns
    -------
    ndarray, shape (..., 2)
    """
    tr = _Transfer(model, omega)
    lam, _, _ = _split_bloch(tr.period(0.0))
    return -1j * np.log(lam[..., :2]) / model.spacing


def wheel_receptance(mass: float, omega) -> np.ndarray:
    """Receptance of a rigid wheel mass, ``-1/(M omega^2)`` [m/N]."""
    omega = np.asarray(omega, dtype=float)
    return -1.0 / (mass * omega**2)


def contact_spring_receptance(stiffness: float, omega) -> np.ndarray:
    """Receptance of the linearised contact spring, ``1/k_H`` at every frequency."""
    return np.full(np.shape(omega), 1.0 / stiffness, dtype=complex)
