"""Reference method for the moving-load matrices: the first implementation, kept for comparison.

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
the fast method against it at a tight tolerance, and ``benchmarks/track.py``
measures both in the same run.  Nothing in the simulation calls it.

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
from dataclasses import dataclass

import numpy as np
from scipy.linalg.blas import zsyrk

from .track import TrackModel

__all__ = ["WavenumberRule", "build_rule", "separation_blocks", "moving_receptance_matrices", "alpha"]

_GL_ORDER = 8
_MAX_PANELS = 400_000  # refinement stops (converged=False) rather than exhaust memory
# Cross-wheel integrands (separation d != 0) oscillate as exp(i g' d) and decay
# only as 1/(kGA g'^2) (shear); they are integrated up to the wavenumber of
# harmonic _CROSS_HARMONICS (at least) and tapered to zero over a further quarter.  The truncation error is
# about 1/(kGA reach^2 d): ~1e-6 of the point receptance for Table 1.
_CROSS_HARMONICS = 120
_CROSS_STRIDE = 6


def _cross_reach(L: float, harmonics: int) -> float:
    return 2 * np.pi / L * (max(harmonics, _CROSS_HARMONICS) + 4)


_TAPER = 0.25


def _taper(gp: np.ndarray, reach: float) -> np.ndarray:
    """1 for |g'| <= reach, a cos^2 ramp to 0 at (1 + _TAPER) reach, 0 beyond."""
    t = np.clip((np.abs(gp) - reach) / (_TAPER * reach), 0.0, 1.0)
    return np.where(t < 1.0, np.cos(0.5 * np.pi * t) ** 2, 0.0)


def _separation_weight(gp: np.ndarray, d: float, L: float, harmonics: int) -> np.ndarray:
    """``exp(i g' d)``, tapered beyond the cross-wheel reach when ``d != 0``."""
    ph = np.exp(1j * gp * d)
    return ph * _taper(gp, _cross_reach(L, harmonics)) if d else ph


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
        ph = _separation_weight(gp, d, L, (len(m) - 1) // 2)[:, None]
        if d:
            # The sharp features come from W, common to all m: a subset of m suffices.
            cols += [ph * diag[:, sub], ph * off[:, sub]]
        else:
            cols += [diag, off]
    return np.concatenate(cols + [diag], axis=1)


def _map(lo, hi, kind, x, w, tail):
    """Nodes and weights of Gauss-Legendre on panels, with tail mappings.

    ``kind`` 0: identity on [lo, hi]; +1/-1: ``g' = +-tail/u`` for u in [lo, hi].
    """
    half = 0.5 * (hi - lo)
    mid = 0.5 * (hi + lo)
    t = mid[:, None] + half[:, None] * x[None, :]
    wt = half[:, None] * w[None, :]
    sgn = kind[:, None].astype(float)
    mapped = sgn != 0
    safe = np.where(mapped, t, 1.0)
    g = np.where(mapped, sgn * tail / safe, t)
    jac = np.where(mapped, tail / safe**2, 1.0)
    return g, wt * jac


def _initial_panels(L, harmonics, g0, separations, reach=None, per_harmonic=4):
    """Panels of width ``2 pi / (per_harmonic L)`` over the harmonics' core (and ``(1 + _TAPER) reach`` for the
    cross-wheel integrands, ``reach`` by default :func:`_cross_reach`), a breakpoint at ``g0``, and the two
    mapped tails."""
    dk = 2 * np.pi / L
    core = dk * (harmonics + 4)
    h0 = dk / per_harmonic
    dmax = max(abs(d) for d in separations)
    if dmax:
        h0 = min(h0, 2 * np.pi / dmax)
        core = max(core, (1 + _TAPER) * (_cross_reach(L, harmonics) if reach is None else reach))
    edges = list(np.linspace(-core, core, int(np.ceil(2 * core / h0)) + 1))
    if abs(g0) < core:
        # The breakpoint replaces any grid edge it (nearly) coincides with.
        edges = [e for e in edges if abs(e - g0) > 1e-6 * h0] + [g0]
    else:
        x, reach = core, 2 * abs(g0)
        while x < reach:
            x = min(2 * x, reach)
            edges.append(np.sign(g0) * x)
        edges.append(g0)
    edges = np.unique(np.array(edges))
    lo, hi, kind = list(edges[:-1]), list(edges[1:]), [0] * (len(edges) - 1)
    for side in (1, -1):
        u = 1.0
        while u > 1e-6:
            lo.append(u / 4)
            hi.append(u)
            kind.append(side)
            u /= 4
    tails = np.array([0.0, edges[-1], -edges[0]])  # indexed by kind (-1 -> last)
    return np.array(lo), np.array(hi), np.array(kind), tails


#: Bytes of the temporaries of one pass of :func:`bisect_panels` over a level's panels.
_BISECT_BYTES = 64 * 2**20


def bisect_panels(integrate, lo, hi, kind, ncheck: int, cross: np.ndarray, tol: float, max_depth: int,
                  floor: float = 0.0, ncols: int | None = None):
    """Bisect panels until each agrees with its two halves (the adaptive rule of :func:`build_rule`).

    ``integrate(lo, hi, kind)`` gives each panel's integrals of the ``ncheck`` proxy entries followed by the
    point receptance's diagonal, (panels, ncols); or, where a panel holds only some of the ``ncols``
    entries (the others vanish there), a pair ``(values, columns)`` of shape (panels, width): the integrals
    and the entries they belong to, ``ncols`` in an unused slot.  A panel's halves hold its entries.  A
    panel is kept when every proxy's change is within ``tol`` times its L1 scale; a cross-wheel proxy
    (``cross``) is held to at least ``1e-3`` of the point receptance's largest L1 scale, every proxy to at
    least ``floor`` of it.  Returns the kept panels ``lo, hi, kind`` and whether every one converged
    (False: the depth or panel limit was reached somewhere).
    """
    whole, cols = _integrals(integrate(lo, hi, kind))
    ncols = whole.shape[1] if cols is None else ncols
    accepted = []
    l1_accepted = np.zeros(ncols)
    converged = True
    rows = max(1, _BISECT_BYTES // (16 * max(whole.shape[1], 1)))  # the panels of one pass over temporaries
    for depth in range(max_depth + 1):
        mid = 0.5 * (lo + hi)
        left, _ = _integrals(integrate(lo, mid, kind))
        right, _ = _integrals(integrate(mid, hi, kind))
        # The change of each panel's proxies and the halves' L1, a few panels at a time: the level's
        # integrals (whole, left, right) are the only arrays of its size.
        err = np.empty((len(lo), whole.shape[1] if cols is not None else ncheck))
        l1 = np.zeros(ncols)
        for i in range(0, len(lo), rows):
            sl = slice(i, i + rows)
            if cols is None:
                err[sl] = np.abs((left[sl, :ncheck] + right[sl, :ncheck]) - whole[sl, :ncheck])
            else:
                err[sl] = np.abs((left[sl] + right[sl]) - whole[sl])
            l1 += _column_sums(np.abs(left[sl]) + np.abs(right[sl]), None if cols is None else cols[sl], ncols)
        whole = None  # freed before the next level's is made
        l1 += l1_accepted
        scale = np.maximum(l1[:ncheck], floor * l1[ncheck:].max())
        scale[cross] = np.maximum(scale[cross], 1e-3 * l1[ncheck:].max())
        bound = tol * np.maximum(scale, 1e-300)
        if cols is None:
            ok = (err <= bound[None, :]).all(axis=1)
        else:  # the point receptance's diagonal and unused slots are not checked
            ok = (err <= np.concatenate([bound, np.full(ncols + 1 - ncheck, np.inf)])[cols]).all(axis=1)
        del err
        if depth == max_depth or len(lo) + np.count_nonzero(~ok) > _MAX_PANELS:
            converged = bool(ok.all())
            ok[:] = True
        accepted += [(lo[ok], mid[ok], kind[ok]), (mid[ok], hi[ok], kind[ok])]
        l1_accepted += _column_sums(np.abs(left[ok]) + np.abs(right[ok]), None if cols is None else cols[ok], ncols)
        bad = ~ok
        if not bad.any():
            break
        lo = np.concatenate([lo[bad], mid[bad]])
        hi = np.concatenate([mid[bad], hi[bad]])
        kind = np.concatenate([kind[bad], kind[bad]])
        whole = np.concatenate([left[bad], right[bad]])
        if cols is not None:
            cols = np.concatenate([cols[bad], cols[bad]])
        del left, right
    lo, hi, kind = (np.concatenate([a[i] for a in accepted]) for i in range(3))
    return lo, hi, kind, converged


def _integrals(result):
    """``(values, columns)`` of an ``integrate`` result, ``columns`` None where dense (:func:`bisect_panels`)."""
    return result if isinstance(result, tuple) else (result, None)


def _column_sums(values: np.ndarray, cols: np.ndarray | None, ncols: int) -> np.ndarray:
    """Each entry's sum over the panels of ``values`` (panels, width), their columns ``cols`` or dense."""
    if cols is None:
        return values.sum(axis=0)
    return np.bincount(cols.ravel(), weights=values.ravel(), minlength=ncols + 1)[:ncols]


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
    m = _harmonic_range(harmonics)
    lo, hi, kind, tails = _initial_panels(model.spacing, harmonics, omega0 / speed, seps)
    x, w = np.polynomial.legendre.leggauss(_GL_ORDER)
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
            g, wt = _map(lo_[sl], hi_[sl], kind_[sl], x, w, tails[kind_[sl]][:, None])
            vals = _proxy(model, g.ravel(), omega0, speed, m, seps)
            out.append(np.einsum("pk,pkc->pc", wt, vals.reshape(g.shape + (-1,))))
        return np.concatenate(out) if out else np.zeros((0, ncheck + len(m)), dtype=complex)

    lo, hi, kind, converged = bisect_panels(integrate, lo, hi, kind, ncheck, cross, tol, max_depth)
    g, wt = _map(lo, hi, kind, x, w, tails[kind][:, None])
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
    m = _harmonic_range(harmonics)
    nh = len(m)
    L = model.spacing
    sym = {d: np.zeros((nh, nh), dtype=complex, order="F") for d in seps}
    diag = {d: np.zeros(nh, dtype=complex) for d in seps}
    reg00 = dict.fromkeys(seps, 0j)
    for i in range(0, len(rule.nodes), chunk):
        gp = rule.nodes[i:i + chunk]
        _, dinv, wfac, reg0 = _factors(model, gp, omega0, speed, m)
        for d in seps:
            h = rule.weights[i:i + chunk] * _separation_weight(gp, d, L, harmonics)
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
    m = _harmonic_range(harmonics)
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
    n = _harmonic_range(harmonics)
    # Column m = 0 (Omega0 itself), rows p = n.
    return np.exp(2j * np.pi * n * b / model.spacing) * blocks[float(b - a)][:, harmonics]
