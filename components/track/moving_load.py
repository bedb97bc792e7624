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
``g'`` therefore gives the whole matrix as one complex-symmetric rank update
(BLAS ``syrk``) per wheel separation ``d = b - a``.

Quadrature (the integrals are those above; only their evaluation is chosen):

* Symmetry.  For ``Omega0 = 0`` (the periodic interaction)
  ``D(-g, -w) = conj D(g, w)``, and the same for ``k_s`` and ``G``, so the
  integrand of entry ``(p, m)`` at ``-g'`` is the conjugate of that of
  ``(-p, -m)`` at ``g'``: the rule covers ``g' >= 0`` and
  ``B[p, m] = S[p, m] + conj S[-p, -m]``.  Otherwise it covers the line, with
  a breakpoint where the Doppler frequency changes sign (``sgn(omega)`` of the
  hysteretic loss).  The tails are mapped onto finite intervals.
* Poles of ``W``.  The sharp features of every integrand are the poles of
  ``W`` in ``g'``: the Bloch waves of the periodic track met by the Doppler
  line.  They are the zeros of a quadratic in ``cos(g' L)`` (Newton's method),
  their residues come from a contour integral of ``W``.  Each pole near the
  real axis is subtracted on an interval around it,
  ``s(g') = res exp(i g' d) / [D_p(g*) D_m(g*) (g' - g*)]``, and its exact
  integral (a logarithm or exponential integrals) less the rule's sum of it
  is added: a rank-one term of the form of a node's, one more row of the
  rank update.  The rule integrates the smooth rest.
* Adaptive rule.  Gauss-Legendre panels (8 points), initially ``2 pi/L``
  wide, are bisected until the rule of a panel agrees with the rule on its
  two halves to ``tol/4`` times the L1 scale of each proxy entry; the panel's
  own rule is kept.  The proxies of a panel are the diagonal and first
  off-diagonal entries of the harmonics whose ``g_m`` passes near zero on it.
  Each separation keeps its own panels of one bisection tree: a cross-wheel
  integrand oscillates as ``exp(i g' d)`` and needs panels of a few radians
  of phase, the point receptance does not.
* Assembly.  The factors are evaluated once per kept node, for all
  harmonics; one complex-symmetric rank update per separation.

The first method (one rule over the line, no pole subtraction) is kept in
``tests/reference/moving_load_reference.py`` to check this one.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.special import exp1

from .model import TrackModel
from .quadrature import (GL_ORDER, MAX_PANELS, TAPER, WavenumberRule, cross_reach, harmonic_range, map_panels,
                         separation_weight, with_tails)

__all__ = ["build_rule", "separation_blocks", "moving_receptance_matrices", "alpha"]

# Proxy entries of a panel: the harmonics whose g_m passes within this many
# harmonics of zero on it (see _Proxies).
_CHECK_WINDOW = 8
# A panel over which exp(i g' d) turns by more than this is bisected untested.
_MAX_PHASE = 4 * np.pi
# A panel is kept when its estimated error is below _SAFETY * tol times the
# entry's L1 scale; the matrices then err by less than tol (tol/5 to tol/2 seen).
_SAFETY = 0.25
# Poles of W subtracted: those within _POLE_DEPTH * 2 pi/L of the real axis;
# for a separation d only where |d Im g*| <= _POLE_PHASE (exp(i g* d) moderate).
_POLE_DEPTH = 0.2
_POLE_PHASE = 30.0
_CONTOUR = 32  # points of the contour integral giving a pole's residue
_ROWS = 64  # nodes per block in the evaluation of 1/D (cache-sized temporaries)


def _loss(model: TrackModel, eta: float, omega, sign):
    """Loss factor ``1 + i eta sgn(omega)`` continued from a segment where ``sgn(omega) = sign``.

    ``sign`` None: the model's own law at real ``omega``.  The viscous law
    ``1 + i eta omega / omega_ref`` is analytic and ignores ``sign``.
    """
    if sign is None:
        return model.loss(eta, omega)
    if model.damping == "viscous":
        return 1.0 + 1j * eta * np.asarray(omega) / model.omega_ref
    return np.full(np.shape(omega), 1.0 + 1j * eta * sign)


def inverse_stiffness(model: TrackModel, gp, omega, m, sign=None) -> np.ndarray:
    """``1 / D(g' + 2 pi m / L, omega)`` at nodes ``gp`` for harmonics ``m`` (n,) or (len(gp), n); ``m`` need
    not be whole (``m L / Lc`` gives the harmonics of a period ``Lc``).

    The free-beam dynamic stiffness of :meth:`TrackModel.beam_dynamic_stiffness`
    (numerator and denominator quadratic in ``g^2``), evaluated in blocks of
    nodes small enough for the temporaries to stay in cache.  With ``sign``,
    ``gp`` and ``omega`` may be complex (:func:`_loss`).
    """
    loss = _loss(model, model.eta_rail, omega, sign)
    EI, kGA = model.EI * loss, model.kGA * loss
    a, b, c = model.beam_numerator(EI, kGA, omega)
    f = kGA - model.rhoI * omega**2
    shift = (2 * np.pi / model.spacing) * np.asarray(m, dtype=float)
    shift = np.broadcast_to(shift, (len(gp), shift.shape[-1]))
    out = np.empty(shift.shape, dtype=complex)
    for i in range(0, len(gp), _ROWS):
        s = slice(i, i + _ROWS)
        t = gp[s, None] + shift[s]
        t *= t
        num = a[s, None] * t
        num += b[s, None]
        num *= t
        num += c[s, None]
        den = EI[s, None] * t
        den += f[s, None]
        np.divide(den, num, out=out[s])
    return out


def _support_factors(model: TrackModel, gp: np.ndarray, omega: np.ndarray, d0inv: np.ndarray):
    """``W = k_s/(1 + k_s G)`` and the regularised ``p = m = 0`` integrand at nodes ``gp``.

    ``reg0 = (1/2pi) (1 + k_s R) / (D_0 (1 + k_s R) + k_s/L)``,
    ``R = G - 1/(L D_0)``: both terms of the entry combined, without phase, in
    which the singularities of the two terms at ``D_0 -> 0`` cancel.
    ``d0inv`` is ``1/D_0``.
    """
    L = model.spacing
    ks = model.support_stiffness(omega)
    D0 = 1.0 / d0inv
    near = np.abs(gp) <= np.pi / L
    R = np.empty(len(gp), dtype=complex)
    R[near] = model.lattice_remainder(gp[near], omega[near])
    far = ~near
    R[far] = model.lattice_sum(gp[far], omega[far]) - d0inv[far] / L
    one_ksr = 1.0 + ks * R
    den = D0 * one_ksr + ks / L
    return ks * D0 / den, one_ksr / den / (2 * np.pi)


def _factors(model: TrackModel, gp: np.ndarray, omega0: float, speed: float, m: np.ndarray):
    """Factors of the integrands at nodes ``gp``.

    Returns
    -------
    dinv : (K, len(m)) ``1/D_m``;  wfac : (K,) ``W``;  reg0 : (K,) the ``p = m = 0``
    integrand (:func:`_support_factors`).  ``m`` must contain 0.
    """
    omega = omega0 - gp * speed
    dinv = inverse_stiffness(model, gp, omega, m)
    i0 = int(np.flatnonzero(np.asarray(m) == 0)[0])
    wfac, reg0 = _support_factors(model, gp, omega, dinv[:, i0])
    return dinv, wfac, reg0


# ---------------------------------------------------------------- poles of W
# Subtracted from the integrands (module notes).  Any subtraction is exact, its
# integral being added back: a missed or misplaced pole only costs nodes.


def _support_stiffness(model: TrackModel, omega, sign):
    """``k_s(omega)`` of :meth:`TrackModel.support_stiffness`, continued (:func:`_loss`)."""
    kp = model.k_pad * _loss(model, model.eta_pad, omega, sign)
    kb = model.k_ballast * _loss(model, model.eta_ballast, omega, sign)
    ms = model.m_sleeper * omega**2
    return kp * (kb - ms) / (kp + kb - ms)


def _lattice_terms(model: TrackModel, omega, sign):
    """``G(q, omega) = sum_j a_j / (b_j - cos qL)``, the closed form of :meth:`TrackModel.lattice_sum`.

    With the partial fractions ``1/D = sum_j A_j/(g^2 - beta_j^2)``:
    ``a_j = A_j sin(beta_j L) / (2 beta_j)``, ``b_j = cos(beta_j L)`` (even in
    ``beta_j``, hence analytic in ``omega``).
    """
    f = _loss(model, model.eta_rail, omega, sign)
    EI, kGA = model.EI * f, model.kGA * f
    w2 = omega**2
    a, b, c = model.beam_numerator(EI, kGA, omega)
    disc = np.sqrt(b * b - 4 * a * c + 0j)
    qp, qm = -(b + disc) / 2, -(b - disc) / 2
    q = np.where(np.abs(qp) >= np.abs(qm), qp, qm)
    roots = (q / a, c / q)
    out = []
    for s1, s2 in (roots, roots[::-1]):
        A = (EI * s1 + kGA - model.rhoI * w2) / (a * (s1 - s2))
        beta = np.sqrt(s1 + 0j)
        out += [A * np.sin(beta * model.spacing) / (2 * beta), np.cos(beta * model.spacing)]
    return out


def _bloch_condition(model: TrackModel, g, omega0: float, speed: float, sign):
    """``P`` and ``N`` with ``W = N / P`` at (complex) ``g'``: ``P = 0`` at the poles of ``W``.

    ``1 + k_s G = P / ((b_1 - C)(b_2 - C))``, ``C = cos(g' L)``: ``P`` is a
    quadratic in ``C``, free of the poles that ``G`` has at the free-beam
    waves, so Newton's method on it converges.
    """
    omega = omega0 - g * speed
    a1, b1, a2, b2 = _lattice_terms(model, omega, sign)
    ks = _support_stiffness(model, omega, sign)
    C = np.cos(g * model.spacing)
    num = ks * (b1 - C) * (b2 - C)
    return (b1 - C) * (b2 - C) + ks * (a1 * (b2 - C) + a2 * (b1 - C)), num


def _pole_integral(a, b, z, d: float):
    """``int_a^b exp(i d t) / (t - z) dt`` for real ``a < b`` and ``Im z != 0``.

    ``d = 0``: ``log((b - z)/(a - z))``.  Otherwise
    ``exp(i d z) [E1(-i d (a - z)) - E1(-i d (b - z))]``, plus ``2 pi i sgn(d)
    exp(i d z)`` when the path of ``E1``'s argument crosses its branch cut
    (``d Im z > 0`` and ``a < Re z < b``).
    """
    if d == 0.0:
        return np.log((b - z) / (a - z))
    crossing = (d * z.imag > 0) & (a < z.real) & (z.real < b)
    return np.exp(1j * d * z) * (exp1(-1j * d * (a - z)) - exp1(-1j * d * (b - z))
                                 + 2j * np.pi * np.sign(d) * crossing)


@dataclass(frozen=True)
class PoleSet:
    """Poles of ``W`` subtracted from the integrands, and their intervals.

    Attributes
    ----------
    z : ndarray (J,) complex
        Poles ``g*`` [rad/m].
    residue : ndarray (J,) complex
        Residues of ``W`` there.
    lo, hi : ndarray (J,)
        Interval of the initial panels on which pole ``j`` is subtracted.
    vectors : ndarray (J, 2M+1) complex
        ``1/D(g* + 2 pi m/L, Omega0 - g* c)``.
    flat : ndarray (J,) of bool
        The interval lies where the cross-wheel taper is 1.
    """

    z: np.ndarray
    residue: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    vectors: np.ndarray
    flat: np.ndarray

    def strength(self, d: float) -> np.ndarray:
        """Residues of the poles subtracted for separation ``d``, 0 for the others.

        Cross-wheel integrands: on the flat part of the taper only, and not
        where ``exp(i g* d)`` exceeds ``exp(_POLE_PHASE)``.
        """
        if not d:
            return self.residue
        return np.where(self.flat & (np.abs(d * self.z.imag) <= _POLE_PHASE), self.residue, 0.0)

    def exact(self, d: float) -> np.ndarray:
        """``int_lo^hi exp(i g' d) / (g' - g*) dg'`` of each pole."""
        return _pole_integral(self.lo, self.hi, self.z, d)


def _no_poles(harmonics: int) -> PoleSet:
    e = np.zeros(0)
    return PoleSet(e.astype(complex), e.astype(complex), e, e,
                   np.zeros((0, 2 * harmonics + 1), dtype=complex), e.astype(bool))


def _find_poles(model: TrackModel, speed: float, omega0: float, harmonics: int,
                edges: np.ndarray, fixed) -> PoleSet:
    """Poles of ``W`` within ``_POLE_DEPTH * 2 pi / L`` of the grid ``edges`` (sorted, the core).

    On each side of the breakpoint ``g0 = Omega0 / c`` (``sgn omega`` fixed):
    minima of ``|P|`` (:func:`_bloch_condition`) on a fine sampling start
    Newton's method on ``P``; the residue and a refined position then come
    from a trapezoidal contour integral of ``W`` on a small circle.  The
    interval of a pole is the initial panels within a quarter of ``2 pi/L``
    of it, inside the piece between ``fixed`` points (breakpoint, taper ends)
    that holds it.
    """
    L = model.spacing
    dk = 2 * np.pi / L
    g0 = omega0 / speed
    pieces = np.unique(np.concatenate([[edges[0], edges[-1]],
                                       [f for f in fixed if edges[0] < f < edges[-1]]]))
    zs, signs = [], []
    for lo, hi, sign in ((edges[0], min(g0, edges[-1]), 1.0), (max(g0, edges[0]), edges[-1], -1.0)):
        if hi - lo < dk / 100:
            continue
        x = np.arange(lo + dk / 200, hi, dk / 100)
        p = np.abs(_bloch_condition(model, x + 0j, omega0, speed, sign)[0])
        i = np.flatnonzero((p[1:-1] < p[:-2]) & (p[1:-1] <= p[2:])) + 1
        z = x[i] + 0j
        h = 1e-6 * dk
        for _ in range(40):
            f = _bloch_condition(model, z, omega0, speed, sign)[0]
            fp = (_bloch_condition(model, z + h, omega0, speed, sign)[0]
                  - _bloch_condition(model, z - h, omega0, speed, sign)[0]) / (2 * h)
            step = f / fp
            z = z - step * np.minimum(1.0, (dk / 20) / np.maximum(np.abs(step), 1e-300))
        keep = np.isfinite(z) & (np.abs(step) < 1e-9 * dk) & (z.real > lo) & (z.real < hi) \
            & (np.abs(z.imag) < _POLE_DEPTH * dk) & (np.abs(z.imag) > 1e-6 * dk)
        z = np.sort_complex(z[keep])
        if len(z):
            z = z[np.concatenate([[True], np.abs(np.diff(z)) > 1e-6 * dk])]
        zs.append(z)
        signs.append(np.full(len(z), sign))
    z, sign = np.concatenate(zs), np.concatenate(signs)
    if not len(z):
        return _no_poles(harmonics)
    # Residue and position by the contour integral of W on a circle around each
    # pole, of radius below a third of its distance to the real axis and (in
    # Re g') to its neighbours.
    order = np.argsort(z.real)
    z, sign = z[order], sign[order]
    gap = np.diff(z.real)
    gap = np.minimum(np.concatenate([[np.inf], gap]), np.concatenate([gap, [np.inf]]))
    r = np.minimum(np.minimum(np.abs(z.imag), gap) / 3, dk / 1000)
    t = np.exp(2j * np.pi * np.arange(_CONTOUR) / _CONTOUR)
    res, mom = np.zeros(len(z), dtype=complex), np.zeros(len(z), dtype=complex)
    for sg in (1.0, -1.0):
        k = sign == sg
        if k.any():
            pts = z[k, None] + r[k, None] * t[None, :]
            P, N = _bloch_condition(model, pts, omega0, speed, sg)
            w = N / P * (r[k, None] * t[None, :])
            res[k] = w.mean(axis=1)
            mom[k] = (w * r[k, None] * t[None, :]).mean(axis=1)
    shift = mom / res
    ok = np.isfinite(res) & (r > 0) & (np.abs(shift) < r / 4)
    z, sign, res = (z + shift)[ok], sign[ok], res[ok]
    # Interval: initial panels within dk/4 of Re z, inside the piece that holds it.
    piece = np.clip(np.searchsorted(pieces, z.real) - 1, 0, len(pieces) - 2)
    lo = np.maximum(pieces[piece], edges[np.clip(np.searchsorted(edges, z.real - dk / 4, "right") - 1,
                                                 0, len(edges) - 1)])
    hi = np.minimum(pieces[piece + 1], edges[np.clip(np.searchsorted(edges, z.real + dk / 4),
                                                     0, len(edges) - 1)])
    ok = hi > lo
    z, sign, res, lo, hi = z[ok], sign[ok], res[ok], lo[ok], hi[ok]
    m = harmonic_range(harmonics)
    vec = np.empty((len(z), len(m)), dtype=complex)
    for sg in (1.0, -1.0):
        k = sign == sg
        if k.any():
            vec[k] = inverse_stiffness(model, z[k], omega0 - z[k] * speed, m, sign=sg)
    flat = np.maximum(np.abs(lo), np.abs(hi)) <= cross_reach(L, harmonics) * (1 + 1e-12)
    return PoleSet(z, res, lo, hi, vec, flat)


class _Proxies:
    """The proxy entries of the refinement and their integrals over panels.

    The proxies of a panel are, for each separation ``d``, the diagonal
    entries ``p = m`` (``m = 0`` by its regularised integrand) and the first
    off-diagonals ``(m + 1, m)`` of a window of harmonics: those for which
    ``g_m = g' + 2 pi m / L`` comes within ``_CHECK_WINDOW`` harmonics of zero
    on the panel's initial (root) panel, where ``1/D_m`` is large and the
    entries of ``m`` take their size.  Farther away ``W 1/D_m^2`` falls as
    ``g_m^-4`` and the same features of ``W`` weigh less there.  A panel
    inherits the window of its root, so that a panel and its halves always
    have the same proxies.  The values of a panel are stored as
    ``(separation, diagonal/off-diagonal, window position)``.
    """

    def __init__(self, harmonics: int, seps, L: float, poles: PoleSet, root_poles: np.ndarray):
        self.M, self.seps, self.L = harmonics, seps, L
        self.width = min(2 * _CHECK_WINDOW + 2, 2 * harmonics + 1)
        self.shape = (len(seps), 2, self.width)
        self.size = len(seps) * 2 * (2 * harmonics + 1)
        self._k = np.arange(self.width)
        self.poles = poles
        self.root_poles = root_poles  # (roots, slots): poles subtracted on each initial panel, -1 none
        self.strength = [poles.strength(d) for d in seps]

    def pole_l1(self):
        """L1 of the poles' exact integrals, per (separation, kind, m + M)."""
        ps = self.poles
        y = np.abs(ps.vectors)
        out = np.zeros((len(self.seps), 2, 2 * self.M + 1))
        for j, d in enumerate(self.seps):
            q = np.abs(self.strength[j] * ps.exact(d)) / (2 * np.pi * self.L)
            out[j, 0] = q @ y**2
            out[j, 1, :-1] = q @ (y[:, 1:] * y[:, :-1])
        return out

    def window(self, glo, ghi):
        """First harmonic of the window of panels spanning ``[glo, ghi]`` in ``g'``."""
        a = np.ceil(-_CHECK_WINDOW - ghi * self.L / (2 * np.pi))
        return np.clip(a, -self.M, self.M - self.width + 1).astype(int)

    def valid(self, a):
        """Mask (P, 1, 2, width): the off-diagonal ``(M + 1, M)`` does not exist."""
        m = a[:, None] + self._k
        return np.stack([np.ones_like(m, dtype=bool), m < self.M], axis=1)[:, None]

    def index(self, a):
        """Flat index (P, S, 2, width) of each stored value in (separation, kind, m + M)."""
        n = 2 * self.M + 1
        st = np.arange(2 * len(self.seps)).reshape(len(self.seps), 2, 1) * n
        return st[None] + (a[:, None] + self._k + self.M)[:, None, None, :]

    def mirror(self, l1):
        """Add to each entry's L1 that of ``(-p, -m)`` (the integral over ``g' < 0``)."""
        out = l1.copy()
        out[:, 0] += l1[:, 0, ::-1]
        out[:, 1, :-1] += l1[:, 1, -2::-1]
        return out

    def integrals(self, model, g, wt, a, root, omega0, speed):
        """Integrals of the proxies, less the subtracted poles, over panels.

        ``g, wt`` (P, N): nodes and weights; ``a``: first harmonic of each
        panel's window; ``root``: its initial panel.
        """
        P, N = g.shape
        Wn = self.width
        gp, wt = g.ravel(), wt.ravel()
        omega = omega0 - gp * speed
        harm = np.repeat(a, N)[:, None] + np.arange(Wn + 1)
        dinv = inverse_stiffness(model, gp, omega, np.minimum(harm, self.M))
        d0inv = inverse_stiffness(model, gp, omega, np.zeros(1))[:, 0]
        wfac, reg0 = _support_factors(model, gp, omega, d0inv)
        rows, cols = np.nonzero(harm[:, :Wn] == 0)
        L = self.L
        dd = dinv[:, :Wn]
        out = np.empty((P,) + self.shape, dtype=complex)
        for j, d in enumerate(self.seps):
            h = wt * separation_weight(gp, d, cross_reach(L, self.M)) if d else wt
            hw = h * wfac * (-1.0 / (2 * np.pi * L))
            diag = dd * dd
            diag *= hw[:, None]
            diag += dd * (h / (2 * np.pi))[:, None]
            diag[rows, cols] = (h * reg0)[rows]
            off = dinv[:, 1:] * dd
            off *= hw[:, None]
            out[:, j, 0] = diag.reshape(P, N, Wn).sum(axis=1)
            out[:, j, 1] = off.reshape(P, N, Wn).sum(axis=1)
        slots = self.root_poles[root]
        if not (slots >= 0).any():
            return out
        g, wt = g.reshape(P, N), wt.reshape(P, N)
        phase = [np.exp(1j * d * g) if d else None for d in self.seps]
        win = np.minimum(a[:, None] + np.arange(Wn + 1) + self.M, 2 * self.M)
        for k in range(slots.shape[1]):
            has = slots[:, k] >= 0
            if not has.any():
                continue
            jj = np.where(has, slots[:, k], 0)
            base = wt / (g - self.poles.z[jj][:, None])
            y = self.poles.vectors[jj[:, None], win]
            ydiag, yoff = y[:, :Wn] ** 2, y[:, 1:] * y[:, :Wn]
            for j, ph in enumerate(phase):
                q = (base * ph).sum(axis=1) if ph is not None else base.sum(axis=1)
                q *= np.where(has, self.strength[j][jj], 0.0) * (-1.0 / (2 * np.pi * L))
                out[:, j, 0] -= q[:, None] * ydiag
                out[:, j, 1] -= q[:, None] * yoff
        return out


def _initial_panels(L, harmonics, g0, separations, mirrored):
    """Panels of width ``2 pi / L`` over the core, then mapped tails.

    Edges at the breakpoint ``g0`` and, with cross-wheel separations, at the
    ends of the taper.  ``mirrored``: ``g' >= 0`` only (``g0 = 0``).
    """
    dk = 2 * np.pi / L
    core = dk * (harmonics + 4)
    h0 = dk
    fixed = [g0]
    if any(separations):
        reach = cross_reach(L, harmonics)
        core = max(core, (1 + TAPER) * reach)
        fixed += [reach, -reach]
    edges = list(np.linspace(-core, core, int(np.ceil(2 * core / h0)) + 1))
    if abs(g0) >= core:
        x, far = core, 2 * abs(g0)
        while x < far:
            x = min(2 * x, far)
            edges.append(np.sign(g0) * x)
    for e in fixed:
        # A fixed edge replaces any grid edge it (nearly) coincides with.
        edges = [v for v in edges if abs(v - e) > 1e-6 * h0] + [e]
    edges = np.unique(np.array(edges))
    if mirrored:
        edges = edges[edges >= 0.0]
    return (*with_tails(edges, (1,) if mirrored else (1, -1)), core)


def build_rule(
    model: TrackModel,
    speed: float,
    harmonics: int,
    omega0: float = 0.0,
    separations=(0.0,),
    tol: float = 1e-7,
    max_depth: int = 40,
) -> WavenumberRule:
    """Build the adaptive wavenumber rules of a set of wheel separations.

    Parameters
    ----------
    model : TrackModel
    speed : float
        Train speed ``c`` [m/s], > 0.
    harmonics : int
        Highest harmonic ``M`` of the matrices.
    omega0 : float
        Base angular frequency ``Omega0`` (0 for the periodic interaction:
        the rule then covers ``g' >= 0``, see the module notes).
    separations : sequence of float
        Distances ``d = b - a`` between observer and load [m]; the integrands
        carry ``exp(i g' d)``.  Each gets its own panels of one bisection tree.
    tol : float
        A panel is kept when its rule and the rule on its two halves agree,
        for every proxy entry (less the subtracted poles), to ``tol/4`` times
        the L1 scale of that entry over the line (cross-wheel entries: at
        least 1e-3 of the point receptance's).  The matrices then err by
        less than ``tol`` relative to their largest entry (tests).
    max_depth : int
        Bisection depth limit.

    Returns
    -------
    WavenumberRule
        With the poles of ``W`` it subtracts (found on the initial panels,
        :func:`_find_poles`).
    """
    if not speed > 0:
        raise ValueError(f"speed = {speed!r}: must be > 0 m/s")
    seps = tuple(sorted(set(float(d) for d in separations) | {0.0}, key=abs))
    mirrored = omega0 == 0.0
    L = model.spacing
    lo, hi, kind, tails, core = _initial_panels(L, harmonics, omega0 / speed, seps, mirrored)
    grid = (kind == 0) & (np.maximum(np.abs(lo), np.abs(hi)) <= core * (1 + 1e-12))
    edges = np.unique(np.concatenate([lo[grid], hi[grid]]))
    reach = cross_reach(L, harmonics)
    fixed = [omega0 / speed] + ([reach, -reach] if any(seps) else [])
    poles = _find_poles(model, speed, omega0, harmonics, edges, fixed)
    inside = grid[:, None] & (poles.lo[None, :] <= lo[:, None]) & (hi[:, None] <= poles.hi[None, :])
    slots = np.full((len(lo), max(1, int(inside.sum(axis=1).max(initial=0)))), -1)
    r, j = np.nonzero(inside)
    slots[r, np.arange(len(r)) - np.searchsorted(r, r)] = j
    proxies = _Proxies(harmonics, seps, L, poles, slots)
    span = map_panels(lo, hi, kind, np.array([-1.0, 1.0]), np.ones(2), tails[kind][:, None])[0]
    a = proxies.window(span.min(axis=1), span.max(axis=1))
    root = np.arange(len(lo))
    x, w = np.polynomial.legendre.leggauss(GL_ORDER)
    d_abs = np.array([abs(d) for d in seps])
    S = len(seps)

    def integrate(lo_, hi_, kind_, a_, root_, panels=64):
        out = np.empty((len(lo_),) + proxies.shape, dtype=complex)
        for i in range(0, len(lo_), panels):
            sl = slice(i, i + panels)
            g, wt = map_panels(lo_[sl], hi_[sl], kind_[sl], x, w, tails[kind_[sl]][:, None])
            out[sl] = proxies.integrals(model, g, wt, a_[sl], root_[sl], omega0, speed)
        return out

    def l1_sum(values, on, idx):
        return np.bincount(idx[on], weights=np.abs(values)[on], minlength=proxies.size)

    # Cross-wheel integrands vanish in the tails and beyond the taper.
    zero_beyond = (1 + TAPER) * cross_reach(L, harmonics)
    outside = (kind != 0) | (np.minimum(np.abs(lo), np.abs(hi)) >= zero_beyond)
    active = np.ones((len(lo), S), dtype=bool)
    active[np.ix_(outside, d_abs > 0)] = False
    whole = integrate(lo, hi, kind, a, root)
    accepted = []
    l1_accepted = proxies.pole_l1().ravel()
    converged = True
    for depth in range(max_depth + 1):
        mid = 0.5 * (lo + hi)
        # Halves interleaved (left of panel i at 2i, right at 2i + 1): panels stay in order.
        clo, chi = np.stack([lo, mid], axis=1).ravel(), np.stack([mid, hi], axis=1).ravel()
        ckind, ca, croot = np.repeat(kind, 2), np.repeat(a, 2), np.repeat(root, 2)
        halves = integrate(clo, chi, ckind, ca, croot)
        fine = halves[0::2] + halves[1::2]
        idx = proxies.index(a)
        valid = proxies.valid(a)
        on = valid & active[:, :, None, None]
        l1 = l1_accepted + l1_sum(halves[0::2], on, idx) + l1_sum(halves[1::2], on, idx)
        l1 = l1.reshape(S, 2, -1)
        if mirrored:
            l1 = proxies.mirror(l1)
        l1[1:] = np.maximum(l1[1:], 1e-3 * l1[0, 0].max())  # seps[0] == 0: the point receptance
        bound = _SAFETY * tol * np.maximum(l1.ravel()[idx], 1e-300)
        ok = ((np.abs(fine - whole) <= bound) | ~valid).all(axis=(2, 3))
        ok &= (hi - lo)[:, None] * d_abs[None, :] <= _MAX_PHASE  # tails: cross-wheel inactive
        take = active & ok
        if depth == max_depth or len(lo) + np.count_nonzero((active & ~ok).any(axis=1)) > MAX_PANELS:
            converged = not (active & ~ok).any()
            take = active.copy()
        some = take.any(axis=1)
        accepted.append((lo[some], hi[some], kind[some], take[some]))
        l1_accepted = l1_accepted + l1_sum(whole, valid & take[:, :, None, None], idx)
        active &= ~take
        split = active.any(axis=1)
        if not split.any():
            break
        two = np.repeat(split, 2)
        lo, hi, kind, a, root = clo[two], chi[two], ckind[two], ca[two], croot[two]
        active = np.repeat(active[split], 2, axis=0)
        whole = halves[two]
    lo, hi, kind, take = (np.concatenate([c[i] for c in accepted]) for i in range(4))
    g, wt = map_panels(lo, hi, kind, x, w, tails[kind][:, None])
    order = np.argsort(g.ravel(), kind="stable")
    members = np.repeat(take, GL_ORDER, axis=0)[order]
    return WavenumberRule(g.ravel()[order], wt.ravel()[order], len(lo), converged,
                          seps, members, mirrored, poles)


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

    Parameters
    ----------
    model, speed, harmonics, omega0, tol
        As for :func:`build_rule`.
    separations : sequence of float
        Separations ``d`` [m].
    rule : WavenumberRule, optional
        A rule built for these separations (default: built here).  A plain
        rule (``members`` and ``poles`` None) serves every separation as it is.
    chunk : int
        Nodes whose factors are evaluated at once.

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
    if rule.mirrored and omega0 != 0.0:
        raise ValueError("a rule over g' >= 0 serves omega0 = 0 only")
    members = np.stack([rule.member(d) for d in seps], axis=1)
    m = harmonic_range(harmonics)
    nh = len(m)
    L = model.spacing
    sym = {d: np.zeros((nh, nh), dtype=complex) for d in seps}
    diag = np.zeros((nh, len(seps)), dtype=complex)
    reg00 = np.zeros(len(seps), dtype=complex)
    used = np.flatnonzero(members.any(axis=1))
    for i in range(0, len(used), chunk):
        k = used[i:i + chunk]
        gp = rule.nodes[k]
        dinv, wfac, reg0 = _factors(model, gp, omega0, speed, m)
        sel = members[k]
        h = np.zeros(sel.shape, dtype=complex)
        for j, d in enumerate(seps):
            reach = cross_reach(L, harmonics)
            h[sel[:, j], j] = rule.weights[k][sel[:, j]] * separation_weight(gp[sel[:, j]], d, reach)
        diag += dinv.T @ h
        reg00 += reg0 @ h
        for j, d in enumerate(seps):
            rows = sel[:, j]
            n = np.count_nonzero(rows)
            if not n:
                continue
            every = n == len(rows)
            # sum_k c_k dinv_kp dinv_km is complex-symmetric in (p, m): one rank-K
            # update, b^T b (BLAS syrk through numpy's matmul).
            b = np.empty((n, nh), dtype=complex, order="F")
            np.multiply(dinv if every else dinv[rows], np.sqrt(h[rows, j] * wfac[rows])[:, None], out=b)
            sym[d] += b.T @ b
    diag = {d: diag[:, j] for j, d in enumerate(seps)}
    reg00 = {d: reg00[j] for j, d in enumerate(seps)}
    poles = rule.poles if rule.poles is not None else _no_poles(harmonics)
    for j, d in enumerate(seps):
        # Each subtracted pole: its exact integral less the rule's sum of it, a rank-one term.
        strength = poles.strength(d)
        use = np.flatnonzero(strength != 0)
        if not len(use):
            continue
        g, h = rule.nodes[members[:, j]], rule.weights[members[:, j]]
        k0, k1 = np.searchsorted(g, poles.lo[use]), np.searchsorted(g, poles.hi[use])
        ruled = np.array([np.sum(h[i:k] * np.exp(1j * d * g[i:k]) / (g[i:k] - z))
                          for i, k, z in zip(k0, k1, poles.z[use])])
        c = strength[use] * (poles.exact(d)[use] - ruled)
        y = poles.vectors[use]
        b = np.asfortranarray(y * np.sqrt(c)[:, None])
        sym[d] += b.T @ b
        reg00[d] -= np.dot(c, y[:, harmonics] ** 2) / (2 * np.pi * L)
    blocks = {}
    idx = np.arange(nh)
    for d in seps:
        B = sym[d] * (-1.0 / (2 * np.pi * L))
        B[idx, idx] += diag[d] / (2 * np.pi)
        B[harmonics, harmonics] = reg00[d]
        if rule.mirrored:
            B += np.conj(B[::-1, ::-1])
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
        ``m`` of wheel ``w`` [m/N].  One bisection tree and one symmetric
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
