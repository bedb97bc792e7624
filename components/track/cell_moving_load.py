"""Moving harmonic loads on a rail whose period is a cell of several supports: the matrices alpha_n.

The track repeats with the cell length ``Lc`` (:class:`~.cell.Cell`): supports at ``x_j + r Lc``
(``j = 0 .. n-1``) of dynamic stiffness ``k_j``.  A load ``P exp(i Omega t)`` at ``x = c t + a`` gives at the
moving point ``x = c t + b`` the displacement ``P exp(i Omega t) sum_n alpha_n exp(i n omega_c t)``,
``omega_c = 2 pi c / Lc`` (Sheng, Jones, Thompson, J. Sound Vib. 282 (2005) 125-149, for periods of
several supports).  A travelling wave ``exp(i (g x + w t))`` on the periodic track makes the supports'
deflections ``exp(i g x_j) v_j`` with

    (I + Gamma K) v = 1 / D(g, w),   Gamma_jj'(g) = (1/Lc) sum_q exp(2 pi i q (x_j - x_j') / Lc) / D(g_q, w),

``g_q = g + 2 pi q / Lc``, ``K = diag(k_j(w))``.  With ``g = g' + 2 pi m / Lc`` (the Doppler frequency
``w = Omega0 - g' c`` then free of ``m``) the harmonic-balance matrix
``A[p, m] = alpha_{p-m}(Omega0 + m omega_c)`` is

    A[p, m] = exp(2 pi i (p b - m a) / Lc) B_d[p, m],   d = b - a,
    B_d[p, m] = delta_pm (1/2pi) int exp(i g' d) / D_m dg'
                - 1/(2 pi Lc) int exp(i g' d) sum_jj' (e_pj^* / D_p) W_jj'(g') (e_mj / D_m) dg',

``e_mj = exp(2 pi i m x_j / Lc)``, ``W = K (I + Gamma K)^{-1}``: a rank-``n`` product per node where one
support has rank one (:mod:`.moving_load`, to which a cell of one bay reduces).  ``Gamma`` is
summed in closed form from the free rail's partial fractions (``1/D = sum_b A_b / (g^2 - beta_b^2)``),
as two geometric series:

    Gamma_jj' = sum_b A_b (i / 2 beta_b) [ exp(i (beta_b - g') Delta) / (1 - exp(i (beta_b - g') Lc))
                                         + exp(i (beta_b + g') (Lc - Delta)) / (1 - exp(i (beta_b + g') Lc)) ],

``Delta = (x_j - x_j') mod Lc``; every factor is bounded, so the matrix stays well conditioned for any
number of bays.  It is computed without its ``q = 0`` term, ``R = Gamma - 1 1^T / (Lc D_0)``, each
series' first term taken out analytically (:func:`bloch_support_remainder`), and ``W`` and the
``p = m = 0`` entry follow from ``R`` by Sherman-Morrison: that entry is integrated in its regularised
form ``1 / (2 pi (D_0 + t / Lc))``, ``t = 1^T K (I + R K)^{-1} 1``, in which the singularities of the two
terms at ``D_0 -> 0`` cancel (:mod:`.moving_load` does the same for one support).

Quadrature by :mod:`.quadrature`: adaptive Gauss-Legendre panels (initially one harmonic
spacing ``2 pi / Lc`` wide), a breakpoint where the Doppler frequency changes sign, the tails mapped,
cross-wheel integrands tapered beyond a reach.  The bisection checks the diagonal and first off-diagonal
entries of every third harmonic (every second on 4-5 bays, each one on 1-3): the sharp features are those
of ``W``, common to all harmonics, and the error of the matrices grows with the stride of the checked
harmonics, not with the bays (``benchmarks/cell_rule.py``).  The assembly sums the nodes
interval by interval, the harmonics far from an interval's features interpolated from 12 Chebyshev points
(:mod:`.far_harmonics`), so that the product of an interval has an inner dimension ``12 n`` rather than
``n`` times its nodes.  For
``Omega0 = 0`` (the periodic interaction) ``D``, ``Gamma`` and ``K`` at ``(-g', -w)`` are the conjugates
of their values at ``(g', w)``, so the integrand of entry ``(p, m)`` at ``-g'`` is the conjugate of that of
``(-p, -m)`` at ``g'``: the rule covers ``g' >= 0`` and ``B[p, m] = S[p, m] + conj S[-p, -m]``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache
from math import comb, factorial

import numpy as np
from scipy.special import bernoulli

from ..config.cell import Cell
from . import far_harmonics
from .model import TrackModel
from .moving_load import inverse_stiffness
from .quadrature import (GL_ORDER, WavenumberRule, bisect_panels, cross_reach, harmonic_range, initial_panels,
                         map_panels, separation_weight)

__all__ = ["bloch_support_matrix", "bloch_support_remainder", "build_rule", "separation_blocks", "system_blocks",
           "moving_receptance_matrices", "matrices_and_rule", "alpha"]

# The smallest scale an entry is held to, relative to the point receptance's largest (build_rule).
_FLOOR = 1e-4
# The rule checks every (bays // _STRIDE_BAYS)-th harmonic of the cell, at most every _STRIDE-th (_checked).
_STRIDE_BAYS = 2
_STRIDE = 3
# A panel checks the harmonics within this many bay harmonics of zero on its initial panel (_Roots).
_WINDOW = 16
# Initial panels per harmonic spacing 2 pi / Lc.
_PANELS_PER_HARMONIC = 1


def _cross_reach(cell: Cell, harmonics: int) -> float:
    """The cross-wheel reach of a cell (:func:`.quadrature.cross_reach`: that of its bays' harmonics)."""
    return cross_reach(cell.length, harmonics, cell.bays)


_SERIES = 24  # terms of the Bernoulli series of :func:`_phi` (|z| < 1: error below (1/2 pi)^24)


def _bernoulli_polynomials(r: np.ndarray, terms: int = _SERIES) -> np.ndarray:
    """``B_k(r) / k!`` for ``k = 1 .. terms`` (Bernoulli polynomials), shape ``(terms,) + r.shape``."""
    b = bernoulli(terms)
    r = np.asarray(r, dtype=float)
    out = np.empty((terms,) + r.shape)
    for k in range(1, terms + 1):
        out[k - 1] = sum(comb(k, j) * b[j] * r ** (k - j) for j in range(k + 1)) / factorial(k)
    return out


def _exp_separations(zb: np.ndarray, delta: np.ndarray, Lc: float, parts) -> np.ndarray:
    """``exp(z Delta / Lc)`` (K, n, n) for ``zb`` (K, 1, 1).  With ``parts = (row, col, wrap)``,
    ``Delta / Lc = row_j + col_j' + wrap_jj'`` (``wrap`` 0 or 1): ``2 n + 1`` exponentials per node, not ``n^2``,
    where no factor leaves the range of floating point (``|Re z| < 300``)."""
    if parts is None or np.abs(zb.real).max(initial=0.0) >= 300.0:
        return np.exp(zb * (delta / Lc))
    row, col, wrap = parts
    z = zb[:, 0, :]  # (K, 1)
    out = np.exp(z * row)[:, :, None] * np.exp(z * col)[:, None, :]
    out[:, wrap] *= np.exp(z)
    return out


def _phi(u: np.ndarray, delta: np.ndarray, Lc: float, series: np.ndarray, parts=None) -> np.ndarray:
    """``phi(u) = i exp(i u Delta) / (1 - exp(i u Lc)) + 1 / (Lc u)``, regular at ``u = 0``.

    With ``z = i u Lc`` and ``r = Delta / Lc``: ``phi = (i/z) [1 - z exp(z r) / (exp(z) - 1)]
    = -i sum_{k>=1} B_k(r) z^(k-1) / k!`` (the generating function of the Bernoulli polynomials), summed
    where ``|z| < 1`` and taken in closed form elsewhere.  ``u`` (K,), ``delta`` (n, n), ``series`` the
    ``B_k(r)/k!`` of ``delta`` (:func:`_bernoulli_polynomials`), ``parts`` the sum ``delta`` is made of
    (:func:`_exp_separations`); returns (K, n, n).
    """
    z = (1j * Lc * u)[:, None, None]
    small = np.abs(z[:, 0, 0]) < 1.0
    zb = np.where(small[:, None, None], 1.0, z)
    out = (1j / zb) * (1.0 - zb * _exp_separations(zb, delta, Lc, parts) / np.expm1(zb))
    if small.any():  # the series where the closed form cancels
        zs = z[small]
        total = np.zeros(np.broadcast_shapes(zs.shape, delta.shape), dtype=complex)
        for k in range(series.shape[0] - 1, -1, -1):  # Horner in z
            total = total * zs + series[k]
        out[small] = -1j * total
    return out


@lru_cache(maxsize=16)
def _separations(cell: Cell):
    """``Delta = (x_j - x_j') mod Lc``, ``Lc - Delta`` and the Bernoulli series of each (:func:`_phi`)."""
    Lc = cell.length
    x = cell.supports
    delta = np.mod(x[:, None] - x[None, :], Lc)
    rest = Lc - delta
    # x ascending: Delta / Lc = (x_j - x_j') / Lc + [j < j'], (Lc - Delta) / Lc = (x_j' - x_j) / Lc + [j >= j']
    upper = np.triu(np.ones((len(x), len(x)), dtype=bool), 1)
    parts = ((x / Lc, -x / Lc, upper), (-x / Lc, x / Lc, ~upper))
    return delta, rest, _bernoulli_polynomials(delta / Lc), _bernoulli_polynomials(rest / Lc), parts


def _remainder_terms(model: TrackModel, cell: Cell, gp: np.ndarray, omega: np.ndarray) -> np.ndarray:
    A, beta = model.beam_poles(omega)  # (2, K)
    Lc = cell.length
    delta, rest, s_delta, s_rest, (p_delta, p_rest) = _separations(cell)
    out = np.zeros(gp.shape + delta.shape, dtype=complex)
    for Ab, bb in zip(A, beta):
        out += (Ab / (2 * bb))[:, None, None] * (_phi(bb - gp, delta, Lc, s_delta, p_delta)
                                                 + _phi(bb + gp, rest, Lc, s_rest, p_rest))
    return out


#: Below this |omega| [rad/s] the remainder is continued from omega1 and 2 omega1 (bloch_support_remainder).
_OMEGA_SMALL = 1.0


def bloch_support_remainder(model: TrackModel, cell: Cell, gp, omega) -> np.ndarray:
    """``R = Gamma - 1 1^T / (Lc D(g', omega))`` (module notes) at nodes ``gp`` (K,): (K, n, n) [m/N].

    For each partial fraction ``A_b / (g^2 - beta_b^2)`` of ``1/D`` the ``q = 0`` term is taken out of each
    geometric series, ``R = sum_b (A_b / 2 beta_b) [phi_Delta(beta_b - g') + phi_(Lc - Delta)(beta_b + g')]``
    with :func:`_phi` regular: no cancellation where ``D(g')`` vanishes (``g' -> 0`` with ``omega -> 0``).
    The partial fractions themselves cancel as ``omega -> 0`` (the two bending wavenumbers meet at 0 with
    residues of opposite sign growing as ``1/omega``); there ``R``, a function of ``omega^2`` on each side
    of 0 (the loss ``sgn(omega)``), is continued linearly in ``omega^2`` from ``omega1`` and ``2 omega1``,
    ``omega1 = _OMEGA_SMALL`` with the sign of ``omega`` (its second derivative is of the order of the
    track's resonances, so the error is about ``(omega1 / omega_track)^4``).
    """
    gp = np.atleast_1d(np.asarray(gp, dtype=float))
    omega = np.array(np.broadcast_to(np.asarray(omega, dtype=float), gp.shape))
    small = np.abs(omega) < _OMEGA_SMALL
    out = np.empty(gp.shape + (cell.bays, cell.bays), dtype=complex)
    big = ~small
    if big.any():
        out[big] = _remainder_terms(model, cell, gp[big], omega[big])
    if small.any():
        w1 = np.where(omega[small] < 0, -_OMEGA_SMALL, _OMEGA_SMALL)
        r1 = _remainder_terms(model, cell, gp[small], w1)
        r2 = _remainder_terms(model, cell, gp[small], 2 * w1)
        frac = (omega[small] ** 2 - w1**2) / (3 * w1**2)
        out[small] = r1 + (r2 - r1) * frac[:, None, None]
    return out


def bloch_support_matrix(model: TrackModel, cell: Cell, gp, omega) -> np.ndarray:
    """``Gamma(g', omega)`` (module notes) at nodes ``gp`` (K,) and frequencies ``omega`` (K,): (K, n, n) [m/N]."""
    gp = np.atleast_1d(np.asarray(gp, dtype=float))
    omega = np.broadcast_to(np.asarray(omega, dtype=float), gp.shape)
    d0inv = 1.0 / model.beam_dynamic_stiffness(gp, omega)
    return bloch_support_remainder(model, cell, gp, omega) + (d0inv / cell.length)[:, None, None]


def _support_phases(cell: Cell, m: np.ndarray) -> np.ndarray:
    """``e_mj = exp(2 pi i m x_j / Lc)`` (len(m), n)."""
    return np.exp(2j * np.pi * np.outer(m, cell.supports) / cell.length)


def _factors(model: TrackModel, cell: Cell, gp: np.ndarray, omega0: float, speed: float, m: np.ndarray):
    """Factors of the integrands at nodes ``gp``: ``dinv`` (K, 2M+1) ``1/D_m``; ``W`` (K, n, n); ``reg0`` (K,)
    the regularised ``p = m = 0`` integrand; ``E`` (2M+1, n) the phases ``e_mj``.

    ``W = K (I + R K + c 1 1^T K)^-1``, ``c = 1/(Lc D_0)``, by Sherman-Morrison from ``B = I + R K``:
    ``W = K B^-1 - K y z^T / (Lc D_0 + t)``, ``y = B^-1 1``, ``z^T = 1^T K B^-1``, ``t = z^T 1``, stable where
    ``D_0 -> 0``; ``reg0 = 1 / (2 pi (D_0 + t / Lc))``.
    """
    omega = omega0 - gp * speed
    Lc = cell.length
    dinv = inverse_stiffness(model, gp, omega, m * (model.spacing / Lc))
    i0 = int(np.flatnonzero(m == 0)[0])
    D0 = 1.0 / dinv[:, i0]
    k = model.cell_support_stiffness(cell, omega).T  # (K, n)
    R = bloch_support_remainder(model, cell, gp, omega)
    n = cell.bays
    binv = np.linalg.inv(np.eye(n) + R * k[:, None, :])  # (I + R K)^-1
    kb = k[:, :, None] * binv  # K B^-1
    y = binv.sum(axis=2)  # B^-1 1
    zt = kb.sum(axis=1)  # 1^T K B^-1
    t = zt.sum(axis=1)
    W = kb - (k * y)[:, :, None] * zt[:, None, :] / (Lc * D0 + t)[:, None, None]
    reg0 = 1.0 / (2 * np.pi * (D0 + t / Lc))
    E = _support_phases(cell, m)
    # Column m = 0 and row p = 0 of the support term: dinv_p dinv_0 e_p^H W 1 = dinv_p (e_p^H K y) Lc / (Lc D0 + t)
    # and dinv_0 dinv_m 1^T W e_m = dinv_m (z^T e_m) Lc / (Lc D0 + t), free of 1/D0 (W 1 vanishes with D0).
    share = (Lc / (Lc * D0 + t))[:, None]
    return _Factors(dinv, W, reg0, E, k * y * share, zt * share)


@dataclass(frozen=True)
class _Factors:
    """The factors of the integrands at a set of nodes (:func:`_factors`); ``col0`` and ``row0`` (K, n) give
    column ``m = 0`` and row ``p = 0`` of the support term, ``dinv_p (col0 . conj e_p)`` and
    ``dinv_m (row0 . e_m)``."""

    dinv: np.ndarray
    W: np.ndarray
    reg0: np.ndarray
    E: np.ndarray
    col0: np.ndarray
    row0: np.ndarray

    def column(self, p: np.ndarray) -> np.ndarray:
        """Entries ``(p, 0)`` of the support term's integrand at the nodes (K, len(p))."""
        return self.dinv[:, p] * (self.col0 @ self.E[p].conj().T)

    def row(self, m: np.ndarray) -> np.ndarray:
        """Entries ``(0, m)`` (K, len(m))."""
        return self.dinv[:, m] * (self.row0 @ self.E[m].T)

    def column_sum(self, h: np.ndarray) -> np.ndarray:
        """``sum_k h_k`` of column ``m = 0`` of the support term (2M+1,)."""
        return ((self.dinv.T @ (h[:, None] * self.col0)) * self.E.conj()).sum(axis=1)

    def row_sum(self, h: np.ndarray) -> np.ndarray:
        """``sum_k h_k`` of row ``p = 0`` (2M+1,)."""
        return ((self.dinv.T @ (h[:, None] * self.row0)) * self.E).sum(axis=1)


def _checked(harmonics: int, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices ``m + M`` of the proxies: the diagonals of every ``stride``-th harmonic (0 among them) and the
    first off-diagonals ``(m + 1, m)`` of those below ``M``."""
    m = harmonic_range(harmonics)
    diag = np.flatnonzero(m % stride == 0)
    return diag, diag[diag < 2 * harmonics]


def _quadratic_forms(f: _Factors, p: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``e_p^H W e_m`` at the nodes for the pairs ``(p[i], m[i])`` (K, len(p)): ``sum_jl W_jl conj(e_pj) e_ml``,
    one product of the nodes' ``W`` by the pairs' phases."""
    n = f.E.shape[1]
    phases = (f.E[p].conj()[:, :, None] * f.E[m][:, None, :]).reshape(len(p), n * n)
    return f.W.reshape(len(f.W), n * n) @ phases.T


def _proxy(model, cell, gp, omega0, speed, m, separations, harmonics, dg, od):
    """Integrands of the entries that refine the rule: for each separation the diagonals ``p = m`` of the
    harmonics ``dg`` and the first off-diagonals ``(m + 1, m)`` of ``od`` (indices ``m + M``, :func:`_checked`)
    with the phase ``exp(i g' d)``; last, those diagonals for ``d = 0``."""
    Lc = cell.length
    rows = np.union1d(np.union1d(dg, od + 1), [harmonics])  # the harmonics the proxies involve, and 0
    f = _factors(model, cell, gp, omega0, speed, m[rows])
    dg, od, up = (np.searchsorted(rows, i) for i in (dg, od, od + 1))  # positions among rows
    i0 = int(np.searchsorted(rows, harmonics))
    dd = f.dinv[:, dg]
    diag = dd * (1 / (2 * np.pi) - _quadratic_forms(f, dg, dg) * dd / (2 * np.pi * Lc))
    diag[:, dg == i0] = f.reg0[:, None]
    off = _quadratic_forms(f, up, od) * f.dinv[:, up] * f.dinv[:, od]
    off[:, up == i0] = f.row(od[up == i0])  # (p, m) = (0, -1): row p = 0
    off[:, od == i0] = f.column(up[od == i0])  # (p, m) = (1, 0): column m = 0
    off *= -1.0 / (2 * np.pi * Lc)
    cols = []
    for d in separations:
        ph = separation_weight(gp, d, _cross_reach(cell, harmonics))[:, None]
        cols += [ph * diag, ph * off]
    return np.concatenate(cols + [diag], axis=1)


class _Roots:
    """The initial panels of a rule and the window of checked harmonics of each (:func:`build_rule`)."""

    def __init__(self, lo, hi, kind, tails, dk: float, reach: float, harmonics: int):
        self.kinds = {}
        for k in np.unique(kind):
            on = kind == k
            order = np.argsort(lo[on])
            glo, ghi = (map_panels(lo[on][order], hi[on][order], kind[on][order], np.array([e]), np.ones(1),
                             tails[kind[on][order]][:, None])[0][:, 0] for e in (-1.0, 1.0))
            g0, g1 = np.minimum(glo, ghi), np.maximum(glo, ghi)
            first = np.ceil(-reach - g1 / dk)
            last = np.floor(reach - g0 / dk)
            # Beyond the harmonics (the tails, the cross-wheel reach) the window keeps its width inside them:
            # the harmonics whose g_m comes nearest to zero.  A mapped tail, unbounded, gets the width of a
            # panel one harmonic spacing wide.
            span = np.minimum(last - first, min(2 * harmonics, 2 * np.ceil(reach) + 2))
            first = np.clip(first, -harmonics, harmonics - span)
            self.kinds[int(k)] = (lo[on][order], first.astype(int) + harmonics, (first + span).astype(int) + harmonics)

    def most(self, checked: np.ndarray) -> int:
        """The most of the harmonics ``checked`` (indices ``m + M``, ascending) any window holds."""
        return max(int((np.searchsorted(checked, last, "right") - np.searchsorted(checked, first, "left")).max())
                   for _, first, last in self.kinds.values())

    def window(self, lo, hi, kind):
        """First and last checked harmonic (indices ``m + M``) of each panel, those of its root."""
        a, b = np.empty(len(lo), dtype=int), np.empty(len(lo), dtype=int)
        mid = 0.5 * (lo + hi)
        for k, (starts, first, last) in self.kinds.items():
            on = kind == k
            r = np.clip(np.searchsorted(starts, mid[on], "right") - 1, 0, len(starts) - 1)
            a[on], b[on] = first[r], last[r]
        return a, b


@dataclass(frozen=True)
class _Slots:
    """The entries each panel checks (:func:`_window_columns`): ``cols`` (panels, width) their columns among
    the proxies' (``ncols`` in an unused slot); each slot's ``block`` (separation, last the point diagonals)
    and ``kind`` (0 a diagonal of ``dg``, 1 an off-diagonal of ``od``), (width,); ``index`` (panels, width)
    its position in ``dg`` or ``od``."""

    cols: np.ndarray
    block: np.ndarray
    kind: np.ndarray
    index: np.ndarray

    def positions(self, panels, first: tuple[int, int], counts: tuple[int, int]) -> np.ndarray:
        """Each slot's column, for the ``panels`` (an index) of a chunk, among the chunk's proxies
        (:func:`_proxy` of ``counts`` diagonals and off-diagonals from positions ``first``: per separation
        those of ``dg`` then ``od``, then the point diagonals)."""
        index = self.index[panels]
        within = np.where(self.kind == 0, index - first[0], counts[0] + index - first[1])
        return self.block * (counts[0] + counts[1]) + within


def _window_columns(a: np.ndarray, b: np.ndarray, dg: np.ndarray, od: np.ndarray, nseps: int, ncols: int,
                    widths: tuple[int, int]) -> _Slots:
    """The entries of the proxies' columns (:func:`_proxy`: per separation the diagonals ``dg`` and the
    off-diagonals ``od``, then the point diagonals) each panel checks: those of the harmonics (indices
    ``m + M``) in ``[a, b]``, its window; ``widths`` the slots of ``dg`` and ``od`` per block (at least the
    most any window holds)."""
    spans = []
    for h, width in zip((dg, od), widths):
        first = np.searchsorted(h, a, "left")
        count = np.searchsorted(h, b, "right") - first
        if count.max(initial=0) > width:
            raise ValueError(f"a window holds {count.max()} entries, over the {width} slots")
        spans.append((first, count, width))
    cols, block, kind, index = [], [], [], []
    for s in range(nseps + 1):
        for t in ((0, 1) if s < nseps else (0,)):
            first, count, width = spans[t]
            j = np.arange(width)
            idx = first[:, None] + j[None, :]
            offset = s * (len(dg) + len(od)) + t * len(dg)
            cols.append(np.where(j[None, :] < count[:, None], offset + idx, ncols))
            block.append(np.full(len(j), s))
            kind.append(np.full(len(j), t))
            index.append(idx)
    return _Slots(*(np.concatenate(v, axis=-1) for v in (cols, block, kind, index)))


def _proxy_stride(bays: int) -> int:
    return int(max(1, min(bays // _STRIDE_BAYS, _STRIDE)))


def build_rule(model: TrackModel, cell: Cell, speed: float, harmonics: int, omega0: float = 0.0,
               separations=(0.0,), tol: float = 1e-7, max_depth: int = 40) -> WavenumberRule:
    """The adaptive wavenumber rule of a cell for a set of wheel separations (:func:`.quadrature.bisect_panels`
    with the cell's proxies)."""
    if not speed > 0:
        raise ValueError(f"speed = {speed!r}: must be > 0 m/s")
    seps = tuple(sorted(set(float(d) for d in separations) | {0.0}, key=abs))
    m = harmonic_range(harmonics)
    lo, hi, kind, tails = initial_panels(cell.length, harmonics, omega0 / speed, seps, _cross_reach(cell, harmonics),
                                          _PANELS_PER_HARMONIC)
    mirrored = omega0 == 0.0
    if mirrored:  # the integrands at -g' are the conjugates of those of (-p, -m) at g' (separation_blocks)
        half = ((kind == 0) & (lo >= 0.0)) | (kind == 1)
        lo, hi, kind = lo[half], hi[half], kind[half]
    x, w = np.polynomial.legendre.leggauss(GL_ORDER)
    stride = _proxy_stride(cell.bays)
    dg, od = _checked(harmonics, stride)
    width = len(dg) + len(od)
    ncheck = width * len(seps)
    cross = np.repeat([d != 0 for d in seps], width)

    # A panel checks the harmonics whose g' + 2 pi m / Lc comes within _WINDOW bay harmonics of zero on its
    # initial panel (its root: a panel and its halves check the same entries); the others are 0 there, and a
    # panel holds only its own entries (_window_columns).
    roots = _Roots(lo, hi, kind, tails, 2 * np.pi / cell.length, _WINDOW * cell.bays, harmonics)
    ncols = ncheck + len(dg)
    widths = roots.most(dg), roots.most(od)

    def integrate(lo_, hi_, kind_, panels=64):
        a, b = roots.window(lo_, hi_, kind_)
        slots = _window_columns(a, b, dg, od, len(seps), ncols, widths)
        out = np.zeros(slots.cols.shape, dtype=complex)
        order = np.argsort(a, kind="stable")
        for i in range(0, len(lo_), panels):
            sl = order[i:i + panels]
            lo_w, hi_w = a[sl].min(), b[sl].max()
            sub = [(dg >= lo_w) & (dg <= hi_w), (od >= lo_w) & (od <= hi_w)]
            g, wt = map_panels(lo_[sl], hi_[sl], kind_[sl], x, w, tails[kind_[sl]][:, None])
            vals = _proxy(model, cell, g.ravel(), omega0, speed, m, seps, harmonics, dg[sub[0]], od[sub[1]])
            ints = np.matmul(wt[:, None, :], vals.reshape(g.shape + (-1,)))[:, 0]
            pos = slots.positions(sl, (int(np.argmax(sub[0])), int(np.argmax(sub[1]))),
                                  (int(sub[0].sum()), int(sub[1].sum())))
            used = slots.cols[sl] < ncols
            out[sl] = np.where(used, np.take_along_axis(ints, np.where(used, pos, 0), axis=1), 0.0)
        return out, slots.cols

    # Each entry to tol of its own L1 scale, floored at a fraction of the point receptance's: an entry that
    # vanishes (those between harmonics of different bays on a cell of equal bays) is round-off.
    lo, hi, kind, converged = bisect_panels(integrate, lo, hi, kind, ncheck, cross, tol, max_depth, _FLOOR,
                                            ncols)
    g, wt = map_panels(lo, hi, kind, x, w, tails[kind][:, None])
    order = np.argsort(g.ravel())
    return WavenumberRule(g.ravel()[order], wt.ravel()[order], len(lo), converged, tuple(seps), mirrored=mirrored)


#: Intervals of the assembly: at most this many harmonics of the cell wide and this many nodes, their far
#: harmonics interpolated from _POINTS Chebyshev points to _FAR_EPS * tol (:mod:`.far_harmonics`).
_INTERVAL_HARMONICS = 64
_INTERVAL_NODES = 2048
_POINTS = 12
_FAR_EPS = 1e-3
_EXACT_NODES = 256  # nodes per batch of those summed one by one


def _intervals(nodes: np.ndarray, g0: float, width: float, most: int):
    """Slices of the sorted ``nodes``, each at most ``width`` wide and ``most`` long, none across ``g0``."""
    out, i, K = [], 0, len(nodes)
    while i < K:
        j = min(int(np.searchsorted(nodes, nodes[i] + width, "right")), i + most)
        if nodes[i] < g0:
            j = min(j, int(np.searchsorted(nodes, g0, "left")))
        out.append(slice(i, max(j, i + 1)))
        i = max(j, i + 1)
    return out


def _add_support_exact(out: list[np.ndarray], E: np.ndarray, dinv: np.ndarray, W: np.ndarray,
                       weights: list[np.ndarray]) -> None:
    """Add the support term of nodes node by node, with the weights of each separation (``E`` the phases,
    ``dinv`` the ``1/D_m`` at the nodes of the harmonics of ``out``)."""
    nh, n = E.shape
    K = len(dinv)
    lw = np.matmul(E.conj()[None, :, :] * dinv[:, :, None], W)  # (K, p, j')
    right = (E[None, :, :] * dinv[:, :, None]).transpose(0, 2, 1).reshape(K * n, nh)
    for acc, h in zip(out, weights):
        acc += (h[:, None, None] * lw).transpose(1, 0, 2).reshape(nh, K * n) @ right


@dataclass
class _Sums:
    """A separation's sums over the nodes besides its support term: the diagonal ``sum h / D_m``, column
    ``m = 0`` and row ``p = 0`` of the support term, and the regularised ``p = m = 0`` entry (all harmonics)."""

    diag: np.ndarray
    column: np.ndarray
    row: np.ndarray
    reg00: complex = 0j


def _sum_nodes(model: TrackModel, cell: Cell, speed: float, harmonics: int, seps: list[float], omega0: float,
               rule: WavenumberRule, tol: float, acc: list[np.ndarray], rows: np.ndarray) -> dict[float, _Sums]:
    """Add each separation's support term over the rule's nodes to ``acc`` (the harmonics ``rows``, indices
    ``m + M``, of its rows and columns) and return its other sums."""
    m = harmonic_range(harmonics)
    nh, n = len(m), cell.bays
    Lc = cell.length
    sums = {d: _Sums(*(np.zeros(nh, dtype=complex) for _ in range(3))) for d in seps}
    dk = 2 * np.pi / Lc

    def inverse_at(t, harmonics=None):
        mm = m if harmonics is None else m[harmonics]
        return inverse_stiffness(model, t, omega0 - t * speed, mm * (model.spacing / Lc))

    E = _support_phases(cell, m)
    E_rows = E[rows]
    groups = _intervals(rule.nodes, omega0 / speed, _INTERVAL_HARMONICS * dk, _INTERVAL_NODES)
    few = np.concatenate([np.arange(len(rule.nodes))[sl] for sl in groups if sl.stop - sl.start <= 2 * _POINTS]
                         + [np.zeros(0, dtype=int)])
    # Intervals of many nodes, their far harmonics interpolated; the nodes of the others summed one by one.
    batches = [sl for sl in groups if sl.stop - sl.start > 2 * _POINTS]
    batches += [few[i:i + _EXACT_NODES] for i in range(0, len(few), _EXACT_NODES)]
    for sl in batches:
        gp = rule.nodes[sl]
        hs = [rule.weights[sl] * separation_weight(gp, d, _cross_reach(cell, harmonics)) for d in seps]
        live = [i for i, h in enumerate(hs) if h.any()]  # the cross-wheel weights vanish beyond their reach
        live_seps, hs, live_acc = [seps[i] for i in live], [hs[i] for i in live], [acc[i] for i in live]
        if isinstance(sl, slice):
            s = far_harmonics.split(gp, inverse_at, _POINTS, _FAR_EPS * tol)
            f = _factors(model, cell, gp, omega0, speed, m[[harmonics]])  # W, reg0, col0, row0: D_0 alone
            far_harmonics.add_support(live_acc, s.restricted(rows), E_rows, f.W, hs)
            for d, h in zip(live_seps, hs):
                w = far_harmonics.weighted_sums(s, np.column_stack([h, h[:, None] * f.col0, h[:, None] * f.row0]))
                sums[d].diag += w[:, 0]
                sums[d].column += (w[:, 1:1 + n] * E.conj()).sum(axis=1)
                sums[d].row += (w[:, 1 + n:] * E).sum(axis=1)
                sums[d].reg00 += np.dot(h, f.reg0)
            continue
        f = _factors(model, cell, gp, omega0, speed, m)
        _add_support_exact(live_acc, E_rows, f.dinv[:, rows], f.W, hs)
        for d, h in zip(live_seps, hs):
            sums[d].column += f.column_sum(h)
            sums[d].row += f.row_sum(h)
            sums[d].diag += h @ f.dinv
            sums[d].reg00 += np.dot(h, f.reg0)
    return sums


def _finish(B: np.ndarray, rows: np.ndarray, harmonics: int, sums: _Sums, Lc: float, mirrored: bool) -> None:
    """Make ``B_d`` (module notes) of the harmonics ``rows`` in place from its support term ``B`` and its
    other sums; ``rows`` symmetric (``m`` with ``-m``) where the rule is ``mirrored``."""
    j0 = np.flatnonzero(rows == harmonics)
    if j0.size:
        B[:, j0[0]], B[j0[0], :] = sums.column[rows], sums.row[rows]
    B *= -1.0 / (2 * np.pi * Lc)
    idx = np.arange(len(rows))
    B[idx, idx] += sums.diag[rows] / (2 * np.pi)
    if j0.size:
        B[j0[0], j0[0]] = sums.reg00
    if mirrored:
        if not np.array_equal(rows[::-1], 2 * harmonics - rows):
            raise ValueError("the harmonics of a mirrored rule's blocks must hold -m with m")
        _add_mirror(B)


def _add_mirror(B: np.ndarray, rows: int = 256) -> None:
    """``B += B[::-1, ::-1].conj()`` in place, a few rows and their mirrors at a time (no copy of ``B``)."""
    n = len(B)
    for i in range(0, (n + 1) // 2, rows):
        j = min(i + rows, (n + 1) // 2)
        top = B[i:j] + B[n - j:n - i][::-1, ::-1].conj()  # rows i..j-1 and their mirrors n-1-i..n-j
        B[n - j:n - i] = top[::-1, ::-1].conj()
        B[i:j] = top


def _rule_for(model, cell, speed, harmonics, seps, omega0, tol) -> WavenumberRule:
    rule = build_rule(model, cell, speed, harmonics, omega0, seps, tol)
    if not rule.converged:
        warnings.warn(f"wavenumber quadrature did not reach tol = {tol:g} (speed {speed:g} m/s, "
                      f"{harmonics} harmonics of a {cell.bays}-bay cell)", RuntimeWarning, stacklevel=3)
    return rule


def separation_blocks(model: TrackModel, cell: Cell, speed: float, harmonics: int, separations=(0.0,),
                      omega0: float = 0.0, rule: WavenumberRule | None = None, tol: float = 1e-7):
    """The matrices ``B_d`` of each separation ``d = b - a`` (module notes) and the rule.

    Returns
    -------
    blocks : dict float -> ndarray (2M+1, 2M+1)
        ``alpha_{p-m}(Omega0 + m omega_c; a -> b) = exp(2 pi i (p b - m a)/Lc) B_d[p, m]``.
    rule : WavenumberRule
    """
    seps = sorted(set(float(d) for d in separations), key=abs)
    rule = rule if rule is not None else _rule_for(model, cell, speed, harmonics, seps, omega0, tol)
    nh = 2 * harmonics + 1
    rows = np.arange(nh)
    blocks = {d: np.zeros((nh, nh), dtype=complex) for d in seps}
    sums = _sum_nodes(model, cell, speed, harmonics, seps, omega0, rule, tol, [blocks[d] for d in seps], rows)
    for d in seps:
        _finish(blocks[d], rows, harmonics, sums[d], cell.length, rule.mirrored)
    return blocks, rule


def system_blocks(model: TrackModel, cell: Cell, speed: float, harmonics: int, separations, allocate,
                  tol: float = 1e-7) -> tuple[dict, WavenumberRule]:
    """The blocks ``B_d`` of the harmonics ``m != 0`` written into given arrays, for the harmonic balance of
    the periodic interaction (``Omega0 = 0``) without a copy of its size.

    Parameters
    ----------
    separations : sequence of float
        The wheel separations ``d``.
    allocate : callable
        ``allocate()`` returns for each separation an array (2M, 2M) (a view into the system matrix, say)
        that receives ``B_d`` of the harmonics ``m != 0``, its contents overwritten.  It is called once the
        rule is built, so that the rule's bisection and the arrays are not held at once.

    Returns
    -------
    columns : dict float -> ndarray (2M,)
        ``B_d[p, 0]`` for ``p != 0``.
    rule : WavenumberRule
    """
    seps = sorted(set(float(d) for d in separations), key=abs)
    rule = _rule_for(model, cell, speed, harmonics, seps, 0.0, tol)
    into = allocate()
    rows = np.flatnonzero(harmonic_range(harmonics) != 0)
    for d in seps:
        into[d][...] = 0.0
    sums = _sum_nodes(model, cell, speed, harmonics, seps, 0.0, rule, tol, [into[d] for d in seps], rows)
    columns = {}
    for d in seps:
        _finish(into[d], rows, harmonics, sums[d], cell.length, rule.mirrored)
        c = sums[d].column * (-1.0 / (2 * np.pi * cell.length))
        c[harmonics] = sums[d].reg00
        columns[d] = (c + c[::-1].conj())[rows] if rule.mirrored else c[rows]
    return columns, rule


def moving_receptance_matrices(model: TrackModel, cell: Cell, speed: float, harmonics: int, offsets=(0.0,),
                               omega0: float = 0.0, tol: float = 1e-7) -> np.ndarray:
    """Moving-load receptance matrices between all wheels on a cell track.

    Returns
    -------
    ndarray (W, W, 2M+1, 2M+1)
        ``A[v, w, p, m] = alpha_{p-m}(Omega0 + m omega_c; a_w -> a_v)``, harmonics of
        ``omega_c = 2 pi c / Lc`` [m/N] (``offsets`` the positions ``a_w`` at time 0, in the cell's frame).
    """
    return matrices_and_rule(model, cell, speed, harmonics, offsets, omega0, tol)[0]


def matrices_and_rule(model: TrackModel, cell: Cell, speed: float, harmonics: int, offsets=(0.0,),
                      omega0: float = 0.0, tol: float = 1e-7) -> tuple[np.ndarray, WavenumberRule]:
    """:func:`moving_receptance_matrices` and the wavenumber rule they were integrated with."""
    a = np.asarray(offsets, dtype=float)
    m = harmonic_range(harmonics)
    Lc = cell.length
    sep = np.round(a[:, None] - a[None, :], 12)
    blocks, rule = separation_blocks(model, cell, speed, harmonics, np.unique(sep), omega0, tol=tol)
    A = np.empty((len(a), len(a), len(m), len(m)), dtype=complex)
    for d in np.unique(sep):  # each separation's block freed once its pairs are filled
        B = blocks.pop(float(d))
        for v, w in zip(*np.nonzero(sep == d)):
            A[v, w] = (np.exp(2j * np.pi * m * a[v] / Lc)[:, None] * B * np.exp(-2j * np.pi * m * a[w] / Lc)[None, :])
        del B
    return A, rule


def alpha(model: TrackModel, cell: Cell, speed: float, omega: float, a: float = 0.0, b: float = 0.0,
          harmonics: int = 20, tol: float = 1e-9) -> np.ndarray:
    """``alpha_n(Omega)`` for ``n = -M..M`` of one load/observer pair on a cell track [m/N], index ``n + M``."""
    blocks, _ = separation_blocks(model, cell, speed, harmonics, (b - a,), omega, tol=tol)
    n = harmonic_range(harmonics)
    return np.exp(2j * np.pi * n * b / cell.length) * blocks[float(b - a)][:, harmonics]
