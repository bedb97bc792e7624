"""Moving harmonic loads on the periodically supported rail: coefficients alpha_n.

A load ``P exp(i Omega t)`` moving at speed ``c`` at ``x = c t + a`` gives, at
the moving point ``x = c t + b``, the displacement
``u = P exp(i Omega t) sum_n alpha_n(Omega) exp(i n omega_s t)``,
``omega_s = 2 pi c / L`` (Sheng, Jones, Thompson, J. Sound Vib. 282 (2005)),

    alpha_n = delta_n0 (1/2pi) int exp(i g (b-a)) / D(g, w) dg
              - 1/(2 pi L) int k_s(w) exp(-i g a) exp(i (g + 2 pi n/L) b)
                / [D(g, w) D(g + 2 pi n/L, w) (1 + k_s G(g, w))] dg,

with the Doppler frequency ``w = Omega - g c``.

The harmonic balance of the wheel/track interaction needs the matrix
``A[p, m] = alpha_{p-m}(Omega0 + m omega_s)`` for ``p, m = -M..M``.  Writing
``g = g' + 2 pi m / L`` makes the Doppler frequency ``w = Omega0 - g' c``
independent of ``m``, so every entry is an integral over the same variable
``g'`` of a product of a factor of ``m`` and a factor of ``p``:

    A[p, m] = delta_pm (1/2pi) int exp(i g_m (b-a)) / D_m dg'
              - 1/(2 pi L) int V_p(g') W(g') U_m(g') dg',

``g_j = g' + 2 pi j / L``, ``D_j = D(g_j, w)``, ``U_m = exp(-i g_m a) / D_m``,
``V_p = exp(i g_p b) / D_p``, ``W = k_s / (1 + k_s G)``.  One quadrature rule in
``g'`` therefore gives the whole matrix as a single matrix product.  The rule
is built adaptively (Gauss-Legendre panels bisected until the integrals of
proxy entries agree to a relative tolerance), with a breakpoint where the
Doppler frequency changes sign (``sgn(omega)`` of the hysteretic loss) and
the two tails mapped onto finite intervals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .track import TrackModel

__all__ = ["WavenumberRule", "build_rule", "moving_receptance_matrices", "alpha"]

_GL_ORDER = 8


@dataclass(frozen=True)
class WavenumberRule:
    """Quadrature nodes and weights in the shifted wavenumber ``g'`` [rad/m].

    Attributes
    ----------
    nodes, weights : ndarray
        ``int f(g') dg' ~= sum weights * f(nodes)``.
    panels : int
        Number of accepted panels.
    converged : bool
        False if the bisection stopped at its depth limit somewhere.
    """

    nodes: np.ndarray
    weights: np.ndarray
    panels: int
    converged: bool


def _harmonic_range(harmonics: int) -> np.ndarray:
    return np.arange(-harmonics, harmonics + 1)


def _factors(model: TrackModel, gp: np.ndarray, omega0: float, speed: float, m: np.ndarray):
    """Doppler frequency, ``1/D_m`` (K x 2M+1) and ``W`` (K) at nodes ``gp``."""
    omega = omega0 - gp * speed
    ks = model.support_stiffness(omega)
    G = model.lattice_sum(gp, omega)
    gm = gp[:, None] + (2 * np.pi / model.spacing) * m[None, :]
    dinv = 1.0 / model.beam_dynamic_stiffness(gm, omega[:, None])
    wfac = ks / (1.0 + ks * G)
    return gm, dinv, wfac


def _proxy(model, gp, omega0, speed, m, offsets):
    """Integrands of representative entries, used to refine the rule."""
    gm, dinv, wfac = _factors(model, gp, omega0, speed, m)
    L = model.spacing
    c1 = 1.0 / (2 * np.pi)
    c2 = -1.0 / (2 * np.pi * L)
    cols = [c1 * dinv + c2 * wfac[:, None] * dinv * dinv,
            c2 * wfac[:, None] * dinv[:, 1:] * dinv[:, :-1]]
    stride = max(1, len(m) // 32)
    for i, ai in enumerate(offsets):
        for j, aj in enumerate(offsets):
            if i == j:
                continue
            sub = slice(None, None, stride)
            ph = np.exp(1j * gm[:, sub] * (aj - ai))
            cols.append(ph * (c1 * dinv[:, sub] + c2 * wfac[:, None] * dinv[:, sub] ** 2))
    return np.concatenate(cols, axis=1)


def _map(lo, hi, kind, x, w, tail_start):
    """Nodes and weights of Gauss-Legendre on panels, with tail mappings.

    ``kind`` 0: identity on [lo, hi]; +1/-1: ``g' = +-tail/u`` for u in [lo, hi].
    """
    half = 0.5 * (hi - lo)
    mid = 0.5 * (hi + lo)
    t = mid[:, None] + half[:, None] * x[None, :]
    wt = half[:, None] * w[None, :]
    tail = tail_start
    sgn = kind[:, None].astype(float)
    mapped = sgn != 0
    g = np.where(mapped, sgn * tail / np.where(mapped, t, 1.0), t)
    jac = np.where(mapped, tail / np.where(mapped, t, 1.0) ** 2, 1.0)
    return g, wt * jac


def build_rule(
    model: TrackModel,
    speed: float,
    harmonics: int,
    omega0: float = 0.0,
    offsets=(0.0,),
    tol: float = 1e-7,
    max_depth: int = 40,
) -> WavenumberRule:
    """Build the adaptive wavenumber rule for the moving-load matrices.

    Parameters
    ----------
    model : TrackModel
    speed : float
        Train speed ``c`` [m/s], > 0.
    harmonics : int
        Highest harmonic ``M`` of the matrices.
    omega0 : float
        Base angular frequency ``Omega0`` (0 for the periodic interaction).
    offsets : sequence of float
        Load/observation positions ``a`` of the wheels [m].
    tol : float
        Relative tolerance per panel against the L1 scale of each proxy entry.
    max_depth : int
        Bisection depth limit.

    Returns
    -------
    WavenumberRule
    """
    if speed <= 0:
        raise ValueError(f"speed = {speed!r}: must be > 0 m/s")
    m = _harmonic_range(harmonics)
    L = model.spacing
    dk = 2 * np.pi / L
    gamma_core = dk * (harmonics + 4)
    g0 = omega0 / speed
    span = max(abs(o) for o in offsets) if len(offsets) > 1 else 0.0
    h0 = min(dk / 8, np.pi / max(span, 1e-9) / 2)
    edges = list(np.linspace(-gamma_core, gamma_core, int(np.ceil(2 * gamma_core / h0)) + 1))
    reach = gamma_core
    if abs(g0) < gamma_core:
        edges.append(g0)
    else:
        reach = 2 * abs(g0)
        x = gamma_core
        side = np.sign(g0)
        while x < reach:
            x = min(2 * x, reach)
            edges.append(side * x)
        edges.append(g0)
    edges = np.unique(np.array(edges))
    lo = list(edges[:-1])
    hi = list(edges[1:])
    kind = [0] * len(lo)
    lo_edge, hi_edge = edges[0], edges[-1]
    # Tails: g' = +-T/u with u in (0, 1]; panels geometric towards u = 0.
    tails = {1: hi_edge, -1: -lo_edge}
    for side in (1, -1):
        u = 1.0
        while u > 1e-6:
            lo.append(u / 4)
            hi.append(u)
            kind.append(side)
            u /= 4
    lo, hi, kind = np.array(lo), np.array(hi), np.array(kind)
    tail_arr = np.array([0.0, tails[1], tails[-1]])  # index by kind (-1 -> last)

    x, w = np.polynomial.legendre.leggauss(_GL_ORDER)
    proxy = lambda g: _proxy(model, g, omega0, speed, m, offsets)  # noqa: E731

    def integrate(lo_, hi_, kind_):
        g, wt = _map(lo_, hi_, kind_, x, w, tail_arr[kind_][:, None])
        vals = _chunked(proxy, g.ravel()).reshape(g.shape + (-1,))
        return np.einsum("pk,pkc->pc", wt, vals)

    whole = integrate(lo, hi, kind)
    acc_lo, acc_hi, acc_kind, acc_int = [], [], [], []
    converged = True
    for depth in range(max_depth + 1):
        mid = 0.5 * (lo + hi)
        left = integrate(lo, mid, kind)
        right = integrate(mid, hi, kind)
        fine = left + right
        err = np.abs(fine - whole)
        scale = np.abs(fine).sum(axis=0)
        if acc_int:
            scale = scale + np.abs(np.concatenate(acc_int)).sum(axis=0)
        scale = np.maximum(scale, 1e-300)
        ok = np.all(err <= tol * scale[None, :], axis=1)
        if depth == max_depth:
            converged = bool(ok.all())
            ok[:] = True
        for arr, add in ((acc_lo, [lo[ok], mid[ok]]), (acc_hi, [mid[ok], hi[ok]]),
                         (acc_kind, [kind[ok], kind[ok]])):
            arr.extend(add)
        acc_int.extend([left[ok], right[ok]])
        bad = ~ok
        if not bad.any():
            break
        lo = np.concatenate([lo[bad], mid[bad]])
        hi = np.concatenate([mid[bad], hi[bad]])
        kind = np.concatenate([kind[bad], kind[bad]])
        whole = np.concatenate([left[bad], right[bad]])
    lo, hi, kind = np.concatenate(acc_lo), np.concatenate(acc_hi), np.concatenate(acc_kind)
    g, wt = _map(lo, hi, kind, x, w, tail_arr[kind][:, None])
    order = np.argsort(g.ravel())
    return WavenumberRule(g.ravel()[order], wt.ravel()[order], len(lo), converged)


def _chunked(fun, g, chunk=2048):
    out = [fun(g[i:i + chunk]) for i in range(0, len(g), chunk)]
    return np.concatenate(out, axis=0)


def moving_receptance_matrices(
    model: TrackModel,
    speed: float,
    harmonics: int,
    offsets=(0.0,),
    omega0: float = 0.0,
    rule: WavenumberRule | None = None,
    tol: float = 1e-7,
    chunk: int = 2048,
) -> np.ndarray:
    """Moving-load receptance matrices between all wheels.

    Parameters
    ----------
    model : TrackModel
    speed : float
        ``c`` [m/s].
    harmonics : int
        ``M``: harmonics ``-M..M`` of ``omega_s = 2 pi c / L``.
    offsets : sequence of float
        Positions ``a_w`` of the loads relative to the first wheel at time 0
        (wheels behind the first have negative ``a``).
    omega0 : float
        Base frequency ``Omega0`` [rad/s].
    rule : WavenumberRule, optional
        Reuse a rule built by :func:`build_rule`.

    Returns
    -------
    ndarray, shape (W, W, 2M+1, 2M+1)
        ``A[v, w, p, m] = alpha_{p-m}(Omega0 + m omega_s; a_w -> a_v)``: the
        displacement harmonic ``p`` at wheel ``v`` per unit force harmonic
        ``m`` of wheel ``w`` [m/N].
    """
    offsets = np.asarray(offsets, dtype=float)
    if rule is None:
        rule = build_rule(model, speed, harmonics, omega0, tuple(offsets), tol)
    m = _harmonic_range(harmonics)
    nw, nh = len(offsets), len(m)
    L = model.spacing
    big = np.zeros((nw * nh, nw * nh), dtype=complex)
    diag = np.zeros((nw, nw, nh), dtype=complex)
    for i in range(0, len(rule.nodes), chunk):
        gp = rule.nodes[i:i + chunk]
        h = rule.weights[i:i + chunk]
        gm, dinv, wfac = _factors(model, gp, omega0, speed, m)
        ph = np.exp(1j * gm[None, :, :] * offsets[:, None, None])  # (W, K, H)
        V = (ph * dinv[None]).transpose(1, 0, 2).reshape(len(gp), nw * nh)
        U = ((h * wfac)[None, :, None] * dinv[None] / ph).transpose(1, 0, 2).reshape(len(gp), nw * nh)
        big += V.T @ U
        rel = ph[:, None, :, :] / ph[None, :, :, :]  # exp(i g_m (a_v - a_w))
        diag += np.einsum("k,vwkh,kh->vwh", h, rel, dinv)
    A = (-1.0 / (2 * np.pi * L)) * big.reshape(nw, nh, nw, nh).transpose(0, 2, 1, 3)
    idx = np.arange(nh)
    A[:, :, idx, idx] += diag / (2 * np.pi)
    return A


def alpha(model: TrackModel, speed: float, omega: float, a: float = 0.0, b: float = 0.0,
          harmonics: int = 20, tol: float = 1e-9) -> np.ndarray:
    """Coefficients ``alpha_n(Omega)`` for ``n = -M..M`` of one load/observer pair.

    Returns
    -------
    ndarray, shape (2M+1,)
        ``alpha_n`` [m/N], index ``n + M``.
    """
    A = moving_receptance_matrices(model, speed, harmonics, offsets=(a, b), omega0=omega, tol=tol)
    # Column m = 0 (Omega0 itself), rows p = n, load a (index 0) -> observer b (index 1).
    return A[1, 0, :, harmonics]
