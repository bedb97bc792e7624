"""The wavenumber quadrature of the moving loads: adaptive Gauss-Legendre panels over the shifted wavenumber.

The moving-load matrices of a track of equal bays (:mod:`.moving_load`) and of a cell of unequal bays
(:mod:`.cell_moving_load`) are integrals over the shifted wavenumber ``g'`` (Sheng, Jones, Thompson,
J. Sound Vib. 282 (2005) 125-149; Sheng, Thompson, Jones et al., J. Sound Vib. 293 (2006) Sec. 2).  Both
integrate them on Gauss-Legendre panels of :data:`GL_ORDER` points: panels about a harmonic spacing wide over
the core of the harmonics, a breakpoint where the Doppler frequency changes sign, and the two tails mapped
onto finite intervals (``g' = +-tail / u``, :func:`map_panels`).  Cross-wheel integrands (separation
``d != 0``) oscillate as ``exp(i g' d)`` and decay only as ``1 / (kGA g'^2)``; they are integrated up to the
wavenumber of harmonic :data:`CROSS_HARMONICS` (at least) and tapered to zero over a further
:data:`TAPER` of it (:func:`separation_weight`): the truncation error is about ``1 / (kGA reach^2 d)``,
~1e-6 of the point receptance for Table 1.  A rule is refined by :func:`bisect_panels` (a panel kept when
its halves agree with it) or, for a track of equal bays, by the bisection of :mod:`.moving_load`'s own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GL_ORDER", "MAX_PANELS", "CROSS_HARMONICS", "TAPER", "WavenumberRule", "cross_reach", "taper",
           "separation_weight", "harmonic_range", "map_panels", "initial_panels", "with_tails", "bisect_panels"]

#: Gauss-Legendre points per panel.
GL_ORDER = 8
#: Panels at which a refinement stops (converged=False) rather than exhaust memory.
MAX_PANELS = 400_000
#: The bay harmonic up to which cross-wheel integrands are integrated before their taper.
CROSS_HARMONICS = 120
#: The taper's length, as a fraction of the cross-wheel reach.
TAPER = 0.25


def cross_reach(period: float, harmonics: int, bays: int = 1) -> float:
    """The wavenumber [rad/m] up to which cross-wheel integrands are integrated whole, for a period of
    ``bays`` bays and ``harmonics`` harmonics of the period."""
    return 2 * np.pi / period * (max(harmonics, CROSS_HARMONICS * bays) + 4 * bays)


def taper(gp: np.ndarray, reach: float) -> np.ndarray:
    """1 for ``|g'| <= reach``, a cos^2 ramp to 0 at ``(1 + TAPER) reach``, 0 beyond."""
    t = np.clip((np.abs(gp) - reach) / (TAPER * reach), 0.0, 1.0)
    return np.where(t < 1.0, np.cos(0.5 * np.pi * t) ** 2, 0.0)


def separation_weight(gp: np.ndarray, d: float, reach: float) -> np.ndarray:
    """``exp(i g' d)``, tapered beyond ``reach`` (:func:`cross_reach`) when ``d != 0``."""
    ph = np.exp(1j * gp * d)
    return ph * taper(gp, reach) if d else ph


@dataclass(frozen=True)
class WavenumberRule:
    """Quadrature nodes and weights in the shifted wavenumber ``g'`` [rad/m].

    Attributes
    ----------
    nodes, weights : ndarray (K,)
        Every node of the rule and its weight.
    panels : int
        Number of accepted panels.
    converged : bool
        False if the bisection stopped at its depth limit somewhere.
    separations : tuple of float
        The separations ``d`` the rule was built for.
    members : ndarray (K, len(separations)) of bool, or None
        ``members[k, j]``: node ``k`` belongs to the rule of
        ``separations[j]``, ``int f dg' ~= sum weights * f(nodes)`` over those
        nodes.  None: every node belongs to every separation's rule.
    mirrored : bool
        The nodes cover ``g' >= 0`` only; the integrals over ``g' < 0`` follow
        from the conjugate symmetry of the integrands (``Omega0 = 0``).
    poles : :class:`~.moving_load.PoleSet` or None
        Poles of ``W`` subtracted from the integrands: the rule integrates
        the rest, the assembly adds each pole's exact integral less the
        rule's sum of it (:func:`separation_blocks`).
    """

    nodes: np.ndarray
    weights: np.ndarray
    panels: int
    converged: bool
    separations: tuple = (0.0,)
    members: np.ndarray | None = None
    mirrored: bool = False
    poles: object = None

    def member(self, d: float) -> np.ndarray:
        """Boolean mask of the nodes of separation ``d``."""
        if self.members is None:
            return np.ones(len(self.nodes), dtype=bool)
        for j, s in enumerate(self.separations):
            if s == d:
                return self.members[:, j]
        raise ValueError(f"separation {d!r} m: the rule was built for {self.separations}")


def harmonic_range(harmonics: int) -> np.ndarray:
    """The harmonics ``-M .. M``."""
    return np.arange(-harmonics, harmonics + 1)


def map_panels(lo, hi, kind, x, w, tail):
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


def initial_panels(L, harmonics, g0, separations, reach=None, per_harmonic=4):
    """Panels of width ``2 pi / (per_harmonic L)`` over the harmonics' core (and ``(1 + TAPER) reach`` for the
    cross-wheel integrands, ``reach`` by default :func:`cross_reach`), a breakpoint at ``g0``, and the two
    mapped tails."""
    dk = 2 * np.pi / L
    core = dk * (harmonics + 4)
    h0 = dk / per_harmonic
    dmax = max(abs(d) for d in separations)
    if dmax:
        h0 = min(h0, 2 * np.pi / dmax)
        core = max(core, (1 + TAPER) * (cross_reach(L, harmonics) if reach is None else reach))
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
    return with_tails(np.unique(np.array(edges)), (1, -1))


def with_tails(edges: np.ndarray, sides=(1, -1)):
    """Panels between the sorted ``edges`` and, beyond each end of ``sides`` (+1: the last, -1: the first),
    the mapped tail ``g' = +-tail / u`` on ``u`` in (1e-6, 1] in panels of a factor 4: ``lo, hi, kind, tails``
    (``tails`` indexed by ``kind``)."""
    lo, hi, kind = list(edges[:-1]), list(edges[1:]), [0] * (len(edges) - 1)
    for side in sides:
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
    """Bisect panels until each agrees with its two halves (the adaptive rules of the moving loads).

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
        if depth == max_depth or len(lo) + np.count_nonzero(~ok) > MAX_PANELS:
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
