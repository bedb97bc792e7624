"""Receptances of a rail on any finite set of discrete supports, by the support reactions solved directly.

An infinite free Timoshenko rail on supports at positions ``x_j`` of dynamic
stiffness ``k_j(omega)``, loaded by a harmonic point load at ``x_0``: its
deflection is the free rail's response to the load less its responses to the
support reactions,

    w(x) = P G(x - x_0) - sum_j G(x - x_j) k_j w(x_j),

so the deflections at the supports solve ``(I + C K) w_s = P g``, with
``C_ij = G(x_i - x_j)``, ``K = diag(k_j)`` and ``g_i = G(x_i - x_0)``.  The
free rail's Green's function follows from the partial fractions of the
free-beam dynamic stiffness (:meth:`TrackModel.beam_poles`,
``1/D = sum_j A_j / (gamma^2 - beta_j^2)``):

    G(x) = (1/2 pi) int exp(i gamma x) / D(gamma) d gamma = sum_j A_j i exp(i beta_j |x|) / (2 beta_j),

with ``Im beta_j > 0``.  Nothing here is periodic: the supports may have any
spacings and any stiffnesses (a truncated lattice of a periodic track, a
track with one hanging sleeper), which makes this an independent check of
the Floquet and transfer-matrix receptances (:mod:`.receptance`): the
waves a load sends along a damped track decay, and a lattice a few decay
lengths long gives the infinite track's receptance near its middle.

References
----------
Sheng, Jones, Thompson, J. Sound Vib. 282 (2005) 125-149 (the free beam's
Green's function and the support reactions of a periodic track).
"""

from __future__ import annotations

import numpy as np

from .model import TrackModel

__all__ = ["free_rail_receptance", "lattice_receptances"]


def free_rail_receptance(model: TrackModel, omega, dx) -> np.ndarray:
    """``G(dx)``: deflection of the free rail at distance ``dx`` from a unit harmonic point load [m/N].

    ``omega`` (F,) and ``dx`` (...) broadcast to ``(F, ...)``; ``omega`` must not be 0 (the free rail
    has no static flexibility).
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if np.any(omega == 0.0):
        raise ValueError("omega = 0: the free rail has no static receptance; give omega != 0")
    A, beta = model.beam_poles(omega)  # (2, F)
    dx = np.abs(np.asarray(dx, dtype=float))
    shape = (1,) * dx.ndim
    A = A.reshape(A.shape + shape)
    beta = beta.reshape(beta.shape + shape)
    return (A * 0.5j * np.exp(1j * beta * dx) / beta).sum(axis=0)


def lattice_receptances(model: TrackModel, omega, supports, stiffness, x_load: float, x_responses) -> np.ndarray:
    """Receptances ``w(x_responses) / P`` of the rail on the supports given, loaded at ``x_load`` [m/N].

    Parameters
    ----------
    model : TrackModel
        The rail (its moduli, density and loss); its own supports are not used.
    omega : array_like (F,)
        Angular frequencies [rad/s], none 0.
    supports : array_like (S,)
        Support positions [m].
    stiffness : array_like (S, F) or callable
        Dynamic stiffness of each support at each frequency [N/m], or
        ``stiffness(omega) -> (S, F)``.
    x_load : float
        Load position [m].
    x_responses : array_like (R,)
        Response positions [m].

    Returns
    -------
    ndarray (F, R) of complex
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    xs = np.asarray(supports, dtype=float)
    xr = np.atleast_1d(np.asarray(x_responses, dtype=float))
    k = stiffness(omega) if callable(stiffness) else np.asarray(stiffness)
    k = np.broadcast_to(k, (xs.size, omega.size)).T  # (F, S)
    C = free_rail_receptance(model, omega, xs[:, None] - xs[None, :])  # (F, S, S)
    g = free_rail_receptance(model, omega, xs - x_load)  # (F, S)
    system = np.eye(xs.size)[None] + C * k[:, None, :]
    ws = np.linalg.solve(system, g[..., None])[..., 0]  # deflections at the supports
    direct = free_rail_receptance(model, omega, xr - x_load)  # (F, R)
    through = free_rail_receptance(model, omega, xr[:, None] - xs[None, :])  # (F, R, S)
    return direct - np.einsum("frs,fs->fr", through, k * ws)
