"""Reference method for the moving-load matrices: railrough's first implementation, kept to check the fast one.

The same integrals as :mod:`.moving_load` (Sheng, Jones, Thompson, J. Sound
Vib. 282 (2005); Sheng, Thompson, Jones et al., J. Sound Vib. 293 (2006)
Sec. 2), evaluated as railrough first did: one adaptive Gauss-Legendre rule
(8 points per panel) over the whole wavenumber line, shared by all wheel
separations; a panel is bisected until the two halves agree with it to
``tol`` times the L1 scale of every proxy entry, and the two halves are kept;
the factors are evaluated again at every node for the assembly, one
complex-symmetric rank update ``zsyrk`` per separation.

It is slower (about 5 s for one wheel with 120 harmonics, 100 s for four
wheels) and, for a given ``tol``, more accurate than needed.  Tests compare
the fast method (:mod:`railrough.components.track.moving_load`) against it at a tight
tolerance, and ``benchmarks/track.py`` measures both in the same run.  Nothing in
railrough imports it; it uses railrough's panels
(:mod:`railrough.components.track.quadrature`).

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

import warnings

import numpy as np
from scipy.linalg.blas import zsyrk

from railrough.components.track.model import TrackModel
from railrough.components.track.quadrature import (GL_ORDER, WavenumberRule, bisect_panels, cross_reach, harmonic_range,
                                                   initial_panels, map_panels, separation_weight)

__all__ = ["WavenumberRule", "build_rule", "separation_blocks", "moving_receptance_matrices", "alpha"]

# The cross-wheel proxies of the bisection: every _CROSS_STRIDE-th harmonic.
_CROSS_STRIDE = 6


def _factors(model: TrackModel, gp: np.ndarray, omega0: float, speed: float, m: np.ndarray):
    """Factors of the integrands at nodes ``gp``.

    Returns
    -------
    gm : (K, 2M+1) wavenumbers ``g_m``;  dinv : (K, 2M+1) ``1/D_m``;
    wfac : (K,) ``W = k_s/(1 + k_s G)``;  reg0 : (K,) the ``p = m = 0``
    integrand (both terms combined, without phase):
    ``(1/2pi) (1 + k_s R) / (D_0 (1 + k_s R) + k_s/L)``, ``R = G - 1/(L D_0)``,
    in which the singularities of the two terms at ``D_0 -> 0`` cancel.
    """
    omega = omega0 - gp * speed
    L = model.spacing
    ks = model.support_stiffness(omega)
    gm = gp[:, None] + (2 * np.pi / L) * m[None, :]
    D = model.beam_dynamic_stiffness(gm, omega[:, None])
    dinv = 1.0 / D
    i0 = int(np.flatnonzero(m == 0)[0])
    D0 = D[:, i0]
    near = np.abs(gp) <= np.pi / L
    R = np.empty(len(gp), dtype=complex)
    R[near] = model.lattice_remainder(gp[near], omega[near])
    far = ~near
    R[far] = model.lattice_sum(gp[far], omega[far]) - dinv[far, i0] / L
    one_ksr = 1.0 + ks * R
    wfac = ks * D0 / (D0 * one_ksr + ks / L)
    reg0 = one_ksr / (D0 * one_ksr + ks / L) / (2 * np.pi)
    return gm, dinv, wfac, reg0


def _proxy(model, gp, omega0, speed, m, separations):
    """Integrands of representative entries used to refine the rule.

    For each separation ``d``: the diagonal entries ``p = m`` and the first
    off-diagonal ``p = m + 1`` with the phase ``exp(i g' d)``; last, the
    diagonal for ``d = 0`` (the scale to which cross-wheel entries are held).
    """
    gm, dinv, wfac, reg0 = _factors(model, gp, omega0, speed, m)
    L = model.spacing
    diag = dinv / (2 * np.pi) - wfac[:, None] * dinv * dinv / (2 * np.pi * L)
    i0 = int(np.flatnonzero(m == 0)[0])
    diag[:, i0] = reg0
    off = -wfac[:, None] * dinv[:, 1:] * dinv[:, :-1] / (2 * np.pi * L)
    cols = []
    sub = slice(i0 % _CROSS_STRIDE, None, _CROSS_STRIDE)
    for d in separations:
        ph = separation_weight(gp, d, cross_reach(L, (len(m) - 1) // 2))[:, None]
        if d:
            # The sharp features come from W, common to all m: a subset of m suffices.
            cols += [ph * diag[:, sub], ph * off[:, sub]]
        else:
            cols += [diag, off]
    return np.concatenate(cols + [diag], axis=1)


def build_rule(
    model: TrackModel,
    speed: float,
    harmonics: int,
    omega0: float = 0.0,
    separations=(0.0,),
    tol: float = 1e-7,
    max_depth: int = 40,
) -> WavenumberRule:
    """Build the adaptive wavenumber rule for a set of wheel separations.

    Parameters
    ----------
    model : TrackModel
    speed : float
        Train speed ``c`` [m/s], > 0.
    harmonics : int
        Highest harmonic ``M`` of the matrices.
    omega0 : float
        Base angular frequency ``Omega0`` (0 for the periodic interaction).
    separations : sequence of float
        Distances ``d = b - a`` between observer and load [m]; the integrands
        carry ``exp(i g' d)``.  One rule serves them all.
    tol : float
        Relative tolerance per panel against the L1 scale of each proxy entry
        (cross-wheel entries: against the point-receptance scale).
    max_depth : int
        Bisection depth limit.

    Returns
    -------
    WavenumberRule
    """
    if not speed > 0:
        raise ValueError(f"speed = {speed!r}: must be > 0 m/s")
    seps = tuple(sorted(set(float(d) for d in separations) | {0.0}, key=abs))
    m = harmonic_range(harmonics)
    lo, hi, kind, tails = initial_panels(model.spacing, harmonics, omega0 / speed, seps)
    x, w = np.polynomial.legendre.leggauss(GL_ORDER)
    i0 = harmonics
    n_sub = len(range(i0 % _CROSS_STRIDE, len(m), _CROSS_STRIDE))
    n_off = len(range(i0 % _CROSS_STRIDE, len(m) - 1, _CROSS_STRIDE))
    widths = [n_sub + n_off if d else 2 * len(m) - 1 for d in seps]
    ncheck = sum(widths)
    cross = np.repeat([d != 0 for d in seps], widths)

    def integrate(lo_, hi_, kind_, panels=256):
        out = []
        for i in range(0, len(lo_), panels):
            sl = slice(i, i + panels)
            g, wt = map_panels(lo_[sl], hi_[sl], kind_[sl], x, w, tails[kind_[sl]][:, None])
            vals = _proxy(model, g.ravel(), omega0, speed, m, seps)
            out.append(np.einsum("pk,pkc->pc", wt, vals.reshape(g.shape + (-1,))))
        return np.concatenate(out) if out else np.zeros((0, ncheck + len(m)), dtype=complex)

    lo, hi, kind, converged = bisect_panels(integrate, lo, hi, kind, ncheck, cross, tol, max_depth)
    g, wt = map_panels(lo, hi, kind, x, w, tails[kind][:, None])
    order = np.argsort(g.ravel())
    return WavenumberRule(g.ravel()[order], wt.ravel()[order], len(lo), converged)


def separation_blocks(
    model: TrackModel,
    speed: float,
    harmonics: int,
    separations=(0.0,),
    omega0: float = 0.0,
    rule: WavenumberRule | None = None,
    tol: float = 1e-7,
    chunk: int = 4096,
):
    """Matrices of each separation ``d = b - a`` before the sleeper-position phases.

    Returns
    -------
    blocks : dict float -> ndarray (2M+1, 2M+1)
        ``alpha_{p-m}(Omega0 + m omega_s; a -> b) = exp(2 pi i (p b - m a)/L) B_d[p, m]``.
    rule : WavenumberRule
    """
    seps = sorted(set(float(d) for d in separations), key=abs)
    if rule is None:
        rule = build_rule(model, speed, harmonics, omega0, seps, tol)
        if not rule.converged:
            warnings.warn(f"wavenumber quadrature did not reach tol = {tol:g} "
                          f"(speed {speed:g} m/s, {harmonics} harmonics)", RuntimeWarning,
                          stacklevel=2)
    m = harmonic_range(harmonics)
    nh = len(m)
    L = model.spacing
    sym = {d: np.zeros((nh, nh), dtype=complex, order="F") for d in seps}
    diag = {d: np.zeros(nh, dtype=complex) for d in seps}
    reg00 = dict.fromkeys(seps, 0j)
    for i in range(0, len(rule.nodes), chunk):
        gp = rule.nodes[i:i + chunk]
        _, dinv, wfac, reg0 = _factors(model, gp, omega0, speed, m)
        for d in seps:
            h = rule.weights[i:i + chunk] * separation_weight(gp, d, cross_reach(L, harmonics))
            # sum_k c_k dinv_kp dinv_km is complex-symmetric in (p, m): one rank-K update.
            b = np.asfortranarray(np.sqrt(h * wfac)[:, None] * dinv)
            sym[d] = zsyrk(1.0, b, beta=1.0, c=sym[d], trans=1, overwrite_c=1)
            diag[d] += h @ dinv
            reg00[d] += np.dot(h, reg0)
    blocks = {}
    idx = np.arange(nh)
    for d in seps:
        B = np.triu(sym[d]) + np.triu(sym[d], 1).T
        B *= -1.0 / (2 * np.pi * L)
        B[idx, idx] += diag[d] / (2 * np.pi)
        B[harmonics, harmonics] = reg00[d]
        blocks[d] = B
    return blocks, rule


def moving_receptance_matrices(
    model: TrackModel,
    speed: float,
    harmonics: int,
    offsets=(0.0,),
    omega0: float = 0.0,
    tol: float = 1e-7,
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
        Positions ``a_w`` of the loads at time 0 (wheels behind the first
        have negative ``a``).
    omega0 : float
        Base frequency ``Omega0`` [rad/s].
    tol : float
        Quadrature tolerance.

    Returns
    -------
    ndarray, shape (W, W, 2M+1, 2M+1)
        ``A[v, w, p, m] = alpha_{p-m}(Omega0 + m omega_s; a_w -> a_v)``: the
        displacement harmonic ``p`` at wheel ``v`` per unit force harmonic
        ``m`` of wheel ``w`` [m/N].  One quadrature rule and one symmetric
        rank update per distinct separation ``a_v - a_w``.
    """
    a = np.asarray(offsets, dtype=float)
    m = harmonic_range(harmonics)
    L = model.spacing
    nw = len(a)
    sep = np.round(a[:, None] - a[None, :], 12)
    blocks, _ = separation_blocks(model, speed, harmonics, np.unique(sep), omega0, tol=tol)
    A = np.empty((nw, nw, len(m), len(m)), dtype=complex)
    for v in range(nw):
        for w in range(nw):
            d = float(sep[v, w])
            ph_p = np.exp(2j * np.pi * m * a[v] / L)
            ph_m = np.exp(-2j * np.pi * m * a[w] / L)
            A[v, w] = ph_p[:, None] * blocks[d] * ph_m[None, :]
    return A


def alpha(model: TrackModel, speed: float, omega: float, a: float = 0.0, b: float = 0.0,
          harmonics: int = 20, tol: float = 1e-9) -> np.ndarray:
    """Coefficients ``alpha_n(Omega)`` for ``n = -M..M`` of one load/observer pair.

    Returns
    -------
    ndarray, shape (2M+1,)
        ``alpha_n`` [m/N], index ``n + M``.
    """
    blocks, _ = separation_blocks(model, speed, harmonics, (b - a,), omega, tol=tol)
    n = harmonic_range(harmonics)
    # Column m = 0 (Omega0 itself), rows p = n.
    return np.exp(2j * np.pi * n * b / model.spacing) * blocks[float(b - a)][:, harmonics]
