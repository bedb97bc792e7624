"""Vertical interaction of one or several wheels with the periodically supported rail.

Harmonic balance over the sleeper-passing period ``T = L/c`` (Sheng,
Thompson, Jones et al., J. Sound Vib. 293 (2006) Sec. 2; Sheng, Jones,
Thompson, J. Sound Vib. 282 (2005)).  Wheel ``w`` runs at ``x = c t + a_w``
(``a_w = -d_w``, ``d_w`` its offset behind the first wheel); its contact force
is ``F_w(t) = W + sum_{m != 0} F_{w,m} exp(i m omega_s t)``.

Model (displacements positive downwards, roughness ``r`` a height, positive
up): the wheel is a rigid mass, ``M u_w'' = W - F_w``; the contact is the
linearised Hertz spring ``F_w = k_H (u_w - u_r + r)``; the rail displacement
under wheel ``v`` is the moving-load response to all wheels,
``u_{r,v,p} = sum_{w,m} A[v,w,p,m] F_{w,m}`` (:mod:`.moving_load`).  For every
harmonic ``p != 0``:

    F_{v,p} (1/k_H - 1/(M p^2 omega_s^2)) + sum_{w, m != 0} A[v,w,p,m] F_{w,m}
        = r_{v,p} - W sum_w A[v,w,p,0],

the static load on the right giving the parametric excitation and the
roughness harmonics ``r_{v,p}`` under wheel ``v`` the roughness excitation.
The matrix depends only on track, wheels and speed: it is LU-factorised once
and every new roughness costs one pair of triangular solves.
"""

from __future__ import annotations

import hashlib
import json
import time
import warnings
from dataclasses import asdict, dataclass
from typing import Protocol

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from ..config.parameters import Parameters
from .cell_moving_load import moving_receptance_matrices as cell_matrices
from .cell_moving_load import system_blocks
from .model import TrackModel
from .moving_load import moving_receptance_matrices

__all__ = [
    "receptance_system",
    "InteractionResult",
    "LossOfContactWarning",
    "OperatorStore",
    "WheelTrackInteraction",
    "operator_key",
]

_CACHE_VERSION = 2  # 2: a cell's entry is its system and columns m = 0 (WheelTrackInteraction)


class OperatorStore(Protocol):
    """Where a caller keeps moving-load matrices between interactions (memory, disk).

    The interaction reads and writes nothing itself: a caller that wants the
    matrices kept passes a store (e.g.
    :class:`railrough.components.track.operator_cache.OperatorCache`).
    """

    def get(self, key: str) -> np.ndarray | None: ...

    def put(self, key: str, value: np.ndarray) -> None: ...


def operator_key(model: TrackModel, speed: float, harmonics: int, offsets, tol: float, cell=None) -> str:
    """The key of the moving-load matrices: every parameter they depend on, and nothing else.

    They depend on the track (and its cell of several bays, if any), the speed, the harmonics, the wheel
    positions and the quadrature tolerance; not on the wheel load, the wheel mass, the contact stiffness,
    the contact model or the creepages.
    """
    desc = {"v": _CACHE_VERSION, "track": asdict(model), "speed": float(speed), "M": int(harmonics),
            "offsets": [float(v) for v in offsets], "tol": float(tol)}
    if cell is not None:
        desc["cell"] = asdict(cell)
    return hashlib.sha256(json.dumps(desc, sort_keys=True).encode()).hexdigest()[:24]


def receptance_system(A: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """The receptance part of the harmonic balance (W n, W n): ``A[v, w]`` of the harmonics ``keep`` (n of
    them) in block ``(v, w)``, C-ordered."""
    nw, n = A.shape[0], int(keep.sum())
    S = np.empty((nw * n, nw * n), dtype=complex)
    for v in range(nw):
        for w in range(nw):
            S[v * n:(v + 1) * n, w * n:(w + 1) * n] = A[v, w][np.ix_(keep, keep)]
    return S


class LossOfContactWarning(RuntimeWarning):
    """The linearised contact force became <= 0 somewhere in the bay."""


@dataclass(frozen=True)
class InteractionResult:
    """Contact forces over one sleeper bay.

    Attributes
    ----------
    x : ndarray (N,)
        Rail positions ``i L / N`` [m], 0 above a sleeper.
    force : ndarray (W, N)
        Normal contact force of wheel ``w`` when it is at rail position ``x_i`` [N].
    harmonics : ndarray (W, 2M+1) complex
        Position harmonics ``F_w(x) = sum_m harmonics[w, m+M] exp(2 pi i m x / L)``
        [N]; the ``m = 0`` entry is the static load.
    frequency_Hz : ndarray (2M+1,)
        ``m c / L`` for ``m = -M..M``.
    loss_of_contact : bool
        True if any force is <= 0 (the linear model is then outside its range).
    min_force_N : float
    """

    x: np.ndarray
    force: np.ndarray
    harmonics: np.ndarray
    frequency_Hz: np.ndarray
    loss_of_contact: bool
    min_force_N: float

    def amplitudes(self) -> np.ndarray:
        """One-sided amplitudes ``A_n`` (n >= 1) of ``F = W + sum A_n cos(n w_s t + phi_n)``, shape (W, M)."""
        M = (self.harmonics.shape[1] - 1) // 2
        return 2.0 * np.abs(self.harmonics[:, M + 1:])


class WheelTrackInteraction:
    """Wheel/track interaction operator for one speed, factorised once.

    Parameters
    ----------
    params : Parameters
        Track (rail, pad, sleeper, ballast, damping), wheel, contact
        stiffness, speed and wheel offsets, grid and harmonics.
    speed : float, optional
        Overrides ``params.operation.speed_m_s``.
    harmonics : int, optional
        Overrides ``params.harmonics`` (``floor(L / min_wavelength_m)``).
    cache : OperatorStore, optional
        Where to look up and keep the moving-load matrices (keyed by
        :func:`operator_key`); default: computed, not kept.
    cell : Cell, optional
        The track repeats with this cell of several bays (:class:`~.cell.Cell`; default the scenario's,
        :meth:`~.parameters.Parameters.track_cell`, None for one bay) instead of one bay: the
        period ``L`` is the cell's length, the grid keeps the point spacing of
        ``numerics.grid_points`` per ``sleeper.spacing_m`` (``N = round(Lc / h)``), the harmonics are those
        down to ``numerics.min_wavelength_m`` over the cell, and the matrices come from
        :mod:`.cell_moving_load`.

    Notes
    -----
    Building costs one adaptive wavenumber quadrature and one dense LU of
    size ``W * 2M``; :meth:`solve` then costs two triangular solves and an FFT.
    """

    def __init__(self, params: Parameters, speed: float | None = None,
                 harmonics: int | None = None, cache: OperatorStore | None = None, cell=None):
        self.params = params
        self.model = TrackModel.from_parameters(params)
        self.cell = cell if cell is not None else params.track_cell()
        self.speed = float(speed if speed is not None else params.operation.speed_m_s)
        if not self.speed > 0:
            raise ValueError(f"speed = {self.speed!r}: must be > 0 m/s")
        cell = self.cell
        if cell is None:
            self.L, self.N = self.model.spacing, params.numerics.grid_points
            default_harmonics = params.harmonics
        else:
            self.L = cell.length
            self.N = int(round(cell.length / (self.model.spacing / params.numerics.grid_points)))
            default_harmonics = int(np.floor(cell.length / params.numerics.min_wavelength_m + 1e-9))
        self.M = int(harmonics if harmonics is not None else default_harmonics)
        if not 1 <= self.M < self.N / 2:
            raise ValueError(f"harmonics = {self.M}: must lie in [1, {(self.N - 1) // 2}] "
                             f"for {self.N} grid points over the period")
        self.offsets = -np.asarray(params.operation.wheel_offsets_m, dtype=float)
        self.W = params.wheel.static_load_N  # default static load of every wheel
        self.x = np.arange(self.N) * self.L / self.N
        self.omega_s = 2 * np.pi * self.speed / self.L
        m = np.arange(-self.M, self.M + 1)
        self._m, self._keep = m, m != 0
        self.rule_nodes: int | None = None  # nodes of a cell's wavenumber rule, when built here
        self.factorisation_s = 0.0  # seconds of the LU factorisation
        if cell is None:
            self.receptances = self._receptances(cache)
            self._assemble()
        else:
            self.receptances = None  # the cell's system is built in place (_assemble_cell)
            self._assemble_cell(cache)

    # ------------------------------------------------------------ build
    def _receptances(self, cache: OperatorStore | None) -> np.ndarray:
        tol = self.params.numerics.quadrature_tol
        key = operator_key(self.model, self.speed, self.M, self.offsets, tol, self.cell)
        A = cache.get(key) if cache is not None else None
        if A is None:
            if self.cell is None:
                A = moving_receptance_matrices(self.model, self.speed, self.M, tuple(self.offsets), tol=tol)
            else:
                A = cell_matrices(self.model, self.cell, self.speed, self.M, tuple(self.offsets), tol=tol)
            if cache is not None:
                cache.put(key, A)
        return A

    def _assemble(self) -> None:
        A, keep = self.receptances, self._keep
        nw, n = len(self.offsets), int(keep.sum())
        S = self._add_own(receptance_system(A, keep))
        self._factorise(S)
        # Parametric excitation of a unit static load on each wheel w, through the m = 0 column.
        self._rhs_unit_load = -A[:, :, keep, self.M].transpose(1, 0, 2).reshape(nw, nw * n)

    def _assemble_cell(self, cache: OperatorStore | None) -> None:
        """The cell's system without the receptances: the blocks of each wheel separation are integrated
        into the system matrix itself (:func:`.cell_moving_load.system_blocks`), which is then factorised in
        place.  A ``cache`` keeps the receptance part of the system with the columns ``m = 0`` below it."""
        tol = self.params.numerics.quadrature_tol
        key = operator_key(self.model, self.speed, self.M, self.offsets, tol, self.cell)
        nw, n = len(self.offsets), int(self._keep.sum())
        P = cache.get(key) if cache is not None else None
        if P is None:
            P = self._cell_receptance_system()
            if cache is not None:
                cache.put(key, P)
        S = P[:nw * n] if cache is None else P[:nw * n].copy()  # the cached part is not factorised
        self._rhs_unit_load = -P[nw * n:].copy()
        self._factorise(self._add_own(S))

    def _cell_receptance_system(self) -> np.ndarray:
        """The receptance part of the cell's system (W 2M, W 2M) stacked on the columns ``m = 0`` of the
        receptances (W, W 2M): ``P[v n + i, w n + j] = A[v, w, p_i, p_j]``, ``P[W n + w, v n + i] =
        A[v, w, p_i, 0]`` (``p`` the harmonics ``!= 0``)."""
        nw, n, L = len(self.offsets), int(self._keep.sum()), self.L
        a = self.offsets
        sep = np.round(a[:, None] - a[None, :], 12)
        first = {}
        for v in range(nw):
            for w in range(nw):
                first.setdefault(float(sep[v, w]), (v, w))
        system = []

        def allocate():  # once the rule is built
            system.append(np.empty((nw * n + nw, nw * n), dtype=complex))
            return {d: block(*vw) for d, vw in first.items()}

        block = lambda v, w: system[0][v * n:(v + 1) * n, w * n:(w + 1) * n]  # noqa: E731
        columns, rule = system_blocks(self.model, self.cell, self.speed, self.M, list(first), allocate,
                                      self.params.numerics.quadrature_tol)
        P = system[0]
        self.rule_nodes = len(rule.nodes)
        phase = np.exp(2j * np.pi * self._m[self._keep][None, :] * a[:, None] / L)  # (W, 2M)
        for v in range(nw):  # the pairs that share a separation first, from its block still without phases
            for w in range(nw):
                d = float(sep[v, w])
                if (v, w) != first[d]:
                    np.multiply(block(*first[d]), phase[v][:, None], out=block(v, w))
                    block(v, w)[...] *= phase[w].conj()[None, :]
                P[nw * n + w, v * n:(v + 1) * n] = phase[v] * columns[d]
        for d, (v, w) in first.items():
            block(v, w)[...] *= phase[v][:, None] * phase[w].conj()[None, :]
        return P

    def _add_own(self, S: np.ndarray) -> np.ndarray:
        """Each wheel's contact spring and inverse wheel receptance added to the diagonal of ``S``, in place."""
        nw = len(self.offsets)
        mp = self._m[self._keep]
        own = 1.0 / self.params.contact.stiffness_N_m \
            - 1.0 / (self.params.wheel.mass_kg * (mp * self.omega_s) ** 2)
        S[np.arange(len(S)), np.arange(len(S))] += np.tile(own, nw)
        return S

    def _factorise(self, S: np.ndarray) -> None:
        """LU factors of ``S`` (C-ordered) in place: those of ``S^T``, whose memory is Fortran-ordered, and
        the solves transposed."""
        t0 = time.perf_counter()
        self._lu = lu_factor(S.T, overwrite_a=True, check_finite=False)
        self.factorisation_s = time.perf_counter() - t0

    def system_matrix(self) -> np.ndarray:
        """The matrix of the harmonic balance (W 2M, W 2M): the receptances of harmonics ``m != 0`` between
        the wheels, with each wheel's contact spring and inverse wheel receptance on the diagonal.  A cell's
        is built anew (its receptances are not kept)."""
        if self.receptances is None:
            return self._add_own(self._cell_receptance_system()[:len(self.offsets) * int(self._keep.sum())])
        return self._add_own(receptance_system(self.receptances, self._keep))

    # ------------------------------------------------------------ solve
    def roughness_harmonics(self, roughness: np.ndarray) -> np.ndarray:
        """Harmonics ``r_{v,p}`` of the roughness under each wheel, shape (W, 2M+1)."""
        r = np.asarray(roughness, dtype=float)
        if r.shape != (self.N,):
            raise ValueError(f"roughness has shape {r.shape}: expected ({self.N},) "
                             "(the grid's values over one period: numerics.grid_points per bay)")
        if not np.all(np.isfinite(r)):
            raise ValueError("roughness contains non-finite values")
        spec = np.fft.fft(r) / self.N
        rp = spec[self._m % self.N]
        return rp[None, :] * np.exp(2j * np.pi * self._m[None, :] * self.offsets[:, None] / self.L)

    def static_loads(self, static_load=None) -> np.ndarray:
        """The static load of each wheel [N], shape (W,): ``static_load`` (a scalar or one per wheel)
        or, if None, ``params.wheel.static_load_N`` for every wheel."""
        nw = len(self.offsets)
        loads = np.broadcast_to(np.asarray(self.W if static_load is None else static_load, dtype=float), (nw,))
        if not np.all(np.isfinite(loads) & (loads > 0.0)):
            raise ValueError(f"static_load = {loads.tolist()} N: each must be finite and > 0")
        return loads

    def solve(self, roughness: np.ndarray | None = None, static_load=None) -> InteractionResult:
        """Contact forces for a roughness profile (``None``: smooth rail).

        Parameters
        ----------
        roughness : ndarray (N,), optional
            Rail height over one bay at ``x_i = i L / N`` [m], periodic in ``L``.
        static_load : float or ndarray (W,), optional
            Static load of the wheels [N]; default ``params.wheel.static_load_N``.
            The operator does not depend on it (it only scales the parametric excitation).

        Returns
        -------
        InteractionResult
            Warns :class:`LossOfContactWarning` if any force is <= 0.
        """
        loads = self.static_loads(static_load)
        return self._result(lu_solve(self._lu, self._rhs(roughness, loads), trans=1, check_finite=False), loads)

    def solve_unfactorised(self, roughness: np.ndarray | None = None, static_load=None) -> InteractionResult:
        """The same solution by a fresh dense solve (reference for benchmarks and tests)."""
        loads = self.static_loads(static_load)
        return self._result(np.linalg.solve(self.system_matrix(), self._rhs(roughness, loads)), loads)

    def _rhs(self, roughness, loads) -> np.ndarray:
        """Parametric excitation plus, if given, the roughness harmonics under each wheel."""
        rhs = loads @ self._rhs_unit_load
        if roughness is None:
            return rhs
        return rhs + self.roughness_harmonics(roughness)[:, self._keep].reshape(-1)

    def _result(self, sol: np.ndarray, loads: np.ndarray) -> InteractionResult:
        nw, M = len(self.offsets), self.M
        F = np.zeros((nw, 2 * M + 1), dtype=complex)
        F[:, self._keep] = sol.reshape(nw, -1)
        F[:, M] = loads
        # Time harmonics -> position harmonics of the wheel's own rail position.
        Fx = F * np.exp(-2j * np.pi * self._m[None, :] * self.offsets[:, None] / self.L)
        spec = np.zeros((nw, self.N), dtype=complex)
        spec[:, self._m % self.N] = Fx
        force = np.fft.ifft(spec, axis=1).real * self.N
        fmin = float(force.min())
        lost = fmin <= 0.0
        if lost:
            w, i = np.unravel_index(np.argmin(force), force.shape)
            warnings.warn(
                f"loss of contact: wheel {w + 1} force {fmin:.4g} N at x = {self.x[i]:.4f} m; "
                "the linearised contact model is not valid there", LossOfContactWarning,
                stacklevel=3)
        return InteractionResult(self.x.copy(), force, Fx, self._m * self.speed / self.L, lost, fmin)
