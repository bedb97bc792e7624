"""Quasi-steady 2D rolling contact on the actual rail profile, batched over wheel positions.

At every wheel position the wheel (radius R, load per width P) is pressed on
the rail profile under it and rolls steadily with the longitudinal creepage
xi.  Both problems are solved on ``n`` equal panels of width ``dx`` in a
window that moves with the wheel (panel ``j`` at ``x_j``, trailing edge
first; the rail material enters at the front):

Normal contact
    The half-plane pair's log kernel ``A`` (:func:`~.nonhertz.log_influence`,
    Johnson 1985 eq. 2.25b) on the undeformed gap ``h0_j = x_j^2/(2R) - r(x_j)``
    with ``p >= 0``, ``h0 + A p - delta >= 0``, complementarity and
    ``sum p dx = P`` (Kalker's NORM, Kalker 1990 section 5.2).  A patch that
    breaks into pieces and the loss of contact where the profile falls away
    are part of the solution; no curvature enters.

Tangential contact
    Steady state of the transient scheme of :mod:`.transient2d` with the
    pressure frozen in the moving frame: a rail particle at panel ``j`` was
    at panel ``j + 1`` one step ``dx / V`` earlier, so its slip over the speed
    is ``s_j = xi + (U_j - U_{j+1}) / dx`` with ``U = A q`` (quasi-identical
    bodies, Johnson eq. 2.24b), i.e. ``s = xi + B q`` with the Toeplitz matrix
    ``B = (I - shift) A / dx``.  Coulomb: ``|q| <= mu p``; stick ``s = 0``
    where ``|q| < mu p``, ``q = -mu p sgn(s)`` in slip.  On one patch the
    adhesion lies at the leading edge and the slip zone behind it (Carter
    1926; Johnson section 8.2): for a slip zone of ``l`` trailing panels the
    stick traction solves one Toeplitz system, and ``l`` is the longest for
    which every slipping panel slips with the creepage's sign; the traction
    is interpolated between ``l - 1`` and ``l`` where the traction at the
    front of the slip zone reaches its bound, so that the solution varies
    continuously with the load and the profile.  On a Hertz pressure this is
    Carter's solution to first order in ``dx/a``.  Where a patch has broken
    into pieces the steady state is found by iterating the transient step
    (:func:`~.transient2d.box_qp`) with the pressure frozen.

Frictional work
    The work of a rail particle in the step from panel ``j + 1`` to ``j`` is
    ``(q_j + q_{j+1}) / 2 * s_j dx`` per unit area (the traction at the ends
    of the step, as in :mod:`.transient2d`), which makes the discrete power
    identity ``sum of the work = xi dx sum q`` exact.  Eq. (1) of Sheng et al.
    (J. Sound Vib. 293, 2006) turns it into wear.

References
----------
F.W. Carter, Proc. R. Soc. London A 112 (1926) 151-157.
K.L. Johnson, *Contact Mechanics*, 1985, sections 2.2, 5.2 and 8.2.
J.J. Kalker, *Three-dimensional elastic bodies in rolling contact*, Kluwer,
1990, chapters 1-2 and section 5.2.
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy.linalg import toeplitz

from ...errors import RailroughError

from .nonhertz import log_influence
from .transient2d import box_qp

__all__ = ["WindowOverflow", "WindowOperators", "window_operators", "normal_contact", "steady_traction", "step_work",
           "SteadyContacts", "steady_contacts"]

#: the most memory the inverses of one window's blocks hold (the least recently used go first)
INVERSES_BYTES = 128 * 2**20
#: the leading blocks inverted directly are those of a multiple of this many panels; another's inverse
#: is the Schur complement of the next one's last panels, O(m^2 h) instead of O(m^3)
_ALIGN = 16
#: leading panels that may slide (a panel entering the patch with a small load, :func:`_one_patch`)
_MOST_LEADING = 4
#: iterations of the transient step towards steady state for a patch in pieces, per panel of the window
_PIECES_SWEEPS = 12


class WindowOverflow(RailroughError, ValueError):
    """A contact that reaches the end of its window (the profile carries the patch far from the wheel);
    ``rows``: the wheel positions where it does.  From :func:`normal_contact`, ``pressure`` and
    ``approach`` hold every row's solution (those of ``rows`` are not valid); from
    :func:`steady_contacts`, ``solved`` is the :class:`SteadyContacts` of the other rows, in order."""

    rows = np.zeros(0, dtype=int)
    pressure = approach = solved = None


class WindowOperators:
    """The influence matrices of a window of ``n`` panels of width ``dx`` and their leading blocks' inverses.

    Attributes
    ----------
    n, dx : int, float
    A : ndarray (n, n)
        Log kernel [m/Pa] (symmetric Toeplitz, reference length ``4 n dx``).
    B : ndarray (n, n)
        ``(A_j - A_{j+1}) / dx`` [1/Pa]: the slip over the speed per unit traction (Toeplitz).

    The inverses of the leading blocks (:meth:`aligned_inverse`, :meth:`solve_leading`) serve any
    consecutive panels, the matrices being Toeplitz; each is formed once, when first asked for.
    """

    def __init__(self, n: int, dx: float, e_star: float):
        if n < 3:
            raise ValueError(f"n = {n}: a window needs at least 3 panels")
        self.n, self.dx, self.e_star = int(n), float(dx), float(e_star)
        col = log_influence(n + 1, dx, e_star, 4.0 * n * dx)[:, 0]
        self.A = toeplitz(col[:n])
        # B_jl = (a_|j-l| - a_|j+1-l|) / dx: a_d - a_(d+1) below the diagonal, a_d - a_(d-1) above
        bcol = (col[:n] - col[1:n + 1]) / dx
        brow = (col[:n] - np.concatenate([[col[1]], col[:n - 1]])) / dx
        self.B = toeplitz(bcol, brow)
        for arr in (self.A, self.B):
            arr.setflags(write=False)
        self._inverses: OrderedDict[tuple[str, int], tuple] = OrderedDict()
        self._bytes = 0

    def _cached(self, key, make):
        got = self._inverses.get(key)
        if got is None:
            got = make()
            self._inverses[key] = got
            self._bytes += sum(a.nbytes for a in got)
            while self._bytes > INVERSES_BYTES and len(self._inverses) > 1:
                _, old = self._inverses.popitem(last=False)
                self._bytes -= sum(a.nbytes for a in old)
        else:
            self._inverses.move_to_end(key)
        return got

    def aligned_inverse(self, key: str, m: int) -> np.ndarray:
        """The inverse of the leading ``M x M`` block of ``A`` or ``B`` (``key``), ``M >= m`` the least
        multiple of :data:`_ALIGN` panels or the whole window: a few blocks serve every ``m``."""
        M = min(-(-int(m) // _ALIGN) * _ALIGN, self.n)
        matrix = self.A if key == "A" else self.B
        return self._cached((key, M), lambda: (np.linalg.inv(matrix[:M, :M]),))[0]

    def solve_leading(self, key: str, m: int, rhs: np.ndarray) -> np.ndarray:
        """``X[:m, :m]^-1 rhs`` (``X`` = ``A`` or ``B``, ``rhs`` (m, k)) from :meth:`aligned_inverse` ``C``:
        ``C_SS rhs - C_SH C_HH^-1 C_HS rhs`` with ``H`` its last ``M - m`` panels (the inverse of a
        principal block, as :func:`_principal_solve`), no ``m x m`` matrix formed."""
        C = self.aligned_inverse(key, m)
        w = C[:m, :m] @ rhs
        if C.shape[0] > m:
            w -= C[:m, m:] @ np.linalg.solve(C[m:, m:], C[m:, :m] @ rhs)
        return w


@functools.lru_cache(maxsize=4)
def window_operators(n: int, dx: float, e_star: float) -> WindowOperators:
    """The :class:`WindowOperators` of ``n`` panels of width ``dx`` [m] for the contact modulus ``e_star`` [Pa]."""
    return WindowOperators(n, dx, e_star)


def _runs(mask):
    """First and last index of the True panels of each row, and whether they are one run."""
    n = mask.shape[1]
    any_ = mask.any(axis=1)
    first = np.where(any_, np.argmax(mask, axis=1), 0)
    last = np.where(any_, n - 1 - np.argmax(mask[:, ::-1], axis=1), -1)
    one = any_ & (mask.sum(axis=1) == last - first + 1)
    return first, last, one


def _grouped(first, size, rows):
    """Rows grouped by the size of their run: yields (size, rows of that size, panel index array)."""
    for m in np.unique(size[rows]):
        if m <= 0:
            continue
        sel = rows[size[rows] == m]
        yield int(m), sel, first[sel, None] + np.arange(m)[None, :]


def _principal_solve(C, keep, rhs):
    """``M_SS^{-1} rhs`` for the rows and columns ``keep`` of a matrix ``M`` whose inverse is ``C``:
    ``C_SS - C_SH C_HH^{-1} C_HS`` (the inverse of a principal block from the whole one's, ``H`` the
    rest), a solve of the size of the holes only."""
    inside = np.zeros(C.shape[0], dtype=bool)
    inside[keep] = True
    holes = np.flatnonzero(~inside)
    CS = np.take(C, keep, axis=0)
    out = np.take(CS, keep, axis=1) @ rhs
    if holes.size:
        CH = np.take(C, holes, axis=0)
        out -= np.take(CS, holes, axis=1) @ np.linalg.solve(np.take(CH, holes, axis=1),
                                                            np.take(CH, keep, axis=1) @ rhs)
    return out


def normal_contact(gap, force_per_width, ops: WindowOperators, initial=None, max_iter: int = 60):
    """Pressure of the 2D line contact on each row's undeformed gap, all rows at once.

    Parameters
    ----------
    gap : ndarray (K, n) [m]
        Undeformed gap ``h0`` on the window's panels, one row per wheel position.
    force_per_width : ndarray (K,) [N/m]
        Load per unit width, > 0.
    ops : WindowOperators
    initial : ndarray (K, n) of bool, optional
        Initial contact set (default: the panels within 1e-6 m of each row's least gap).

    Returns
    -------
    pressure : ndarray (K, n) [Pa]
    approach : ndarray (K,) [m]
        ``delta`` of ``h0 + A p - delta = 0`` on the contact (to the kernel's reference length).

    Raises
    ------
    ValueError
        A load that is not > 0; :class:`WindowOverflow` for a contact that reaches the end of
        the window.
    RuntimeError
        No convergence of the active set.
    """
    h0 = np.asarray(gap, dtype=float)
    P = np.asarray(force_per_width, dtype=float)
    K, n = h0.shape
    if np.any(~(P > 0.0)):
        raise ValueError(f"force_per_width: must be > 0 N/m at every position, allowed range (0, inf); got "
                         f"{P[~(P > 0.0)][:3].tolist()}")
    dx = ops.dx
    if initial is None:
        act = h0 <= h0.min(axis=1, keepdims=True) + 1e-6
    else:
        act = np.asarray(initial, dtype=bool).copy()
    p = np.zeros((K, n))
    delta = np.zeros(K)
    tol = 1e-10 * np.maximum(np.abs(h0).max(axis=1), 1e-12)
    pending = np.arange(K)
    for _ in range(max_iter):
        first, last, one = _runs(act[pending])
        size = last - first + 1
        local = np.arange(pending.size)
        p[pending] = 0.0
        for m, sel, idx in _grouped(first, size, local[one]):
            rows = pending[sel]
            y = ops.solve_leading("A", m, np.column_stack([-np.take_along_axis(h0[rows], idx, axis=1).T,
                                                          np.ones(m)]))
            y0, y1 = y[:, :-1].T, y[:, -1]
            d = (P[rows] / dx - y0.sum(axis=1)) / y1.sum()
            p[rows[:, None], idx] = y0 + d[:, None] * y1[None, :]
            delta[rows] = d
        for r in pending[~one]:
            idx = np.flatnonzero(act[r])
            y = _principal_solve(ops.aligned_inverse("A", idx[-1] - idx[0] + 1), idx - idx[0],
                                 np.column_stack([-h0[r, idx], np.ones(idx.size)]))
            delta[r] = (P[r] / dx - y[:, 0].sum()) / y[:, 1].sum()
            p[r, idx] = y[:, 0] + delta[r] * y[:, 1]
        sub = p[pending]
        neg = sub < 0.0
        g = h0[pending] + sub @ ops.A - delta[pending, None]
        pen = ~act[pending] & (g < -tol[pending, None])
        changed = neg.any(axis=1) | pen.any(axis=1)
        a = act[pending]
        a &= ~neg
        a |= pen & ~neg.any(axis=1, keepdims=True)  # drop the negative panels first, then add
        empty = ~a.any(axis=1)
        if empty.any():
            a[empty, np.argmin(g[empty], axis=1)] = True
        act[pending] = a
        pending = pending[changed]
        if pending.size == 0:
            break
    else:
        raise RuntimeError(f"2D normal contact: the contact set did not settle in {max_iter} iterations "
                           f"at {pending.size} of {K} wheel positions")
    if np.any(p[:, 0] > 0.0) or np.any(p[:, -1] > 0.0):
        rows = np.flatnonzero((p[:, 0] > 0.0) | (p[:, -1] > 0.0))
        exc = WindowOverflow(f"2D normal contact: the contact reaches the end of the window at {rows.size} wheel "
                             "position(s): the profile lifts the wheel off its own point of contact by more than "
                             "the window allows")
        exc.rows, exc.pressure, exc.approach = rows, p, delta
        raise exc
    return p, delta


def steady_traction(pressure, creepage, mu: float, ops: WindowOperators):
    """Steady rolling traction for each row's pressure (2D, longitudinal creepage).

    Parameters
    ----------
    pressure : ndarray (K, n) [Pa]
        Normal pressure on the window's panels (trailing edge first).
    creepage : float or ndarray (K,)
        Longitudinal creepage xi, of every row or of each (the rows of one value are solved together).
    mu : float
        Coefficient of friction.
    ops : WindowOperators

    Returns
    -------
    traction : ndarray (K, n) [Pa]
        On the wheel (Kalker's convention: ``sum q dx = Fx'``, opposite in sign to xi).
    slip : ndarray (K, n)
        Slip velocity over the speed of the particle moving from panel ``j + 1`` to ``j``.
    """
    p = np.asarray(pressure, dtype=float)
    K, n = p.shape
    q = np.zeros((K, n))
    s = np.zeros((K, n))
    if np.ndim(creepage):
        per_row = np.broadcast_to(np.asarray(creepage, dtype=float), (K,))
        for value in np.unique(per_row):
            rows = np.flatnonzero(per_row == value)
            q[rows], s[rows] = steady_traction(p[rows], float(value), mu, ops)
        return q, s
    xi = float(creepage)
    loaded = p > 0.0
    if xi == 0.0 or not loaded.any():
        return q, s
    # the panels any row loads, one behind (the particles leaving) and one ahead: q and s there are exact
    cols = np.flatnonzero(loaded.any(axis=0))
    lo, hi = max(int(cols[0]) - 1, 0), min(int(cols[-1]) + 2, n)
    sub = _WindowView(ops, hi - lo)
    g = mu * p[:, lo:hi]
    first, last, one = _runs(loaded[:, lo:hi])
    rows = np.flatnonzero(one)
    if rows.size:
        q[rows, lo:hi], s[rows, lo:hi] = _one_patch(g[rows], first[rows], last[rows], xi, sub)
    for r in np.flatnonzero(~one & loaded.any(axis=1)):
        q[r], s[r] = _pieces(mu * p[r], xi, ops)
    return q, s


class _WindowView:
    """The first ``m`` panels of a window: any ``m`` consecutive ones, the matrices being Toeplitz."""

    def __init__(self, ops: WindowOperators, m: int):
        self.ops, self.n, self.dx, self.e_star = ops, m, ops.dx, ops.e_star
        self.BT = np.ascontiguousarray(ops.B[:m, :m].T)

    def solve_leading(self, key: str, m: int, rhs: np.ndarray) -> np.ndarray:
        return self.ops.solve_leading(key, m, rhs)


def _stick_traction(g, first, last, slip, xi, ops, lead):
    """Traction with the ``slip`` trailing and ``lead`` leading panels of each row's patch sliding
    (``|q| = g`` against the creepage) and the panels between them in stick (``s = 0``)."""
    K, n = g.shape
    cols = np.arange(n)[None, :]
    start = first + slip
    stop = np.maximum(last - lead, start - 1)
    slide = ((cols >= first[:, None]) & (cols < start[:, None])) | (
        (cols > stop[:, None]) & (cols <= last[:, None]))
    q = np.where(slide, -np.sign(xi) * g, 0.0)
    r = q @ ops.BT
    for m, rows, idx in _grouped(start, stop - start + 1, np.arange(K)):
        rhs = -xi - np.take_along_axis(r[rows], idx, axis=1)
        q[rows[:, None], idx] = ops.solve_leading("B", m, rhs.T).T
    return q


def _excess(q, g, first, last, slip, lead):
    """``|q| - g`` at the first stick panel behind the slip zone (-inf where no panel sticks)."""
    rows = np.arange(g.shape[0])
    k = np.minimum(first + slip, last)
    e = np.abs(q[rows, k]) - g[rows, k]
    return np.where(first + slip > last - lead, -np.inf, e)


def _one_patch(g, first, last, xi, ops):
    """Carter's structure on one patch: adhesion at the leading edge, the slip zone behind it.

    The slip zone of ``l`` trailing panels ends where the stick traction at its front reaches the
    bound: between ``l - 1`` and ``l`` for the excess ``|q| - mu p`` of the first stick panel
    changing sign, the traction interpolated between the two.  The search starts from Carter's slip
    length for the patch's own length and load (Johnson 1985, eq. 8.44: ``1 - c/a = |xi| / xi_sat``,
    ``xi_sat = 2 mu p0 / E*`` with ``p0 = 2 P / (pi a)``).  A leading panel whose stick traction
    would exceed its bound (one entering the patch with a small load) slides too.
    """
    K = g.shape[0]
    size = last - first + 1
    a = 0.5 * size * ops.dx
    xi_sat = 2.0 * (2.0 * g.sum(axis=1) * ops.dx / (np.pi * a)) / ops.e_star
    guess = np.clip(np.floor(size * abs(xi) / xi_sat).astype(int), 0, size)
    lead = np.zeros(K, dtype=int)
    q = np.zeros_like(g)
    rows = np.arange(K)
    for _ in range(_MOST_LEADING + 1):
        ql, qh, t = _slip_front(g[rows], first[rows], last[rows], xi, ops, guess[rows], lead[rows])
        q[rows] = (1.0 - t)[:, None] * ql + t[:, None] * qh
        j = last[rows] - lead[rows]
        over = (np.abs(q[rows, j]) > g[rows, j]) & (j > first[rows])
        if not over.any():
            break
        rows = rows[over]
        lead[rows] += 1
    return q, xi + q @ ops.BT


def _slip_front(g, first, last, xi, ops, guess, lead, steps: int = 6):
    """The tractions with ``l - 1`` and ``l`` trailing panels sliding, and the weight of the second,
    where the excess at the first stick panel changes sign between them (:func:`_one_patch`)."""
    K = g.shape[0]
    top = np.maximum(last - lead - first + 1, 0)       # slip panels that leave a stick panel
    lo = np.clip(guess - 1, 0, top)
    q_lo = _stick_traction(g, first, last, lo, xi, ops, lead)
    q_hi = _stick_traction(g, first, last, lo + 1, xi, ops, lead)
    e_lo = _excess(q_lo, g, first, last, lo, lead)
    e_hi = _excess(q_hi, g, first, last, lo + 1, lead)
    for _ in range(steps):
        up = e_hi > 0.0
        down = (e_lo <= 0.0) & (lo > 0)
        move = up | down
        if not move.any():
            break
        r = np.flatnonzero(move)
        lo[r] = np.where(up[r], lo[r] + 1, lo[r] - 1)
        new_l = np.where(up[r], lo[r] + 1, lo[r])
        qn = _stick_traction(g[r], first[r], last[r], new_l, xi, ops, lead[r])
        en = _excess(qn, g[r], first[r], last[r], new_l, lead[r])
        u = up[r]
        q_lo[r[u]], e_lo[r[u]] = q_hi[r[u]], e_hi[r[u]]
        q_hi[r[u]], e_hi[r[u]] = qn[u], en[u]
        q_hi[r[~u]], e_hi[r[~u]] = q_lo[r[~u]], e_lo[r[~u]]
        q_lo[r[~u]], e_lo[r[~u]] = qn[~u], en[~u]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(np.isfinite(e_hi) & (e_lo > e_hi), e_lo / (e_lo - e_hi), 1.0)
    t = np.clip(np.where(e_lo <= 0.0, 0.0, t), 0.0, 1.0)  # no slip needed at all: the stick solution
    return q_lo, q_hi, t


def _pieces(g, xi, ops, max_iter: int = 100):
    """Steady traction on a patch in pieces: stick and slip sets by block pivoting, Carter's guess first.

    Each piece starts with Carter's trailing slip zone for its own length and load; then, as in
    :func:`~.transient2d.box_qp`, a stick panel whose traction exceeds its bound slides, and a sliding
    panel that slips against its traction sticks, until neither happens.  Should the pivoting cycle,
    the transient step is iterated with the pressure frozen (:func:`_marched`).
    """
    n = g.size
    on = g > 0.0
    sigma = -np.sign(xi)
    st = np.zeros(n)                       # 0: stick, +-1: q = st * g
    idx = np.flatnonzero(on)
    breaks = np.flatnonzero(np.diff(idx) > 1)
    for piece in np.split(idx, breaks + 1):
        a = 0.5 * piece.size * ops.dx
        xi_sat = 4.0 * g[piece].sum() * ops.dx / (np.pi * a) / ops.e_star
        slip = min(piece.size, int(np.floor(piece.size * min(abs(xi) / xi_sat, 1.0))))
        st[piece[:slip]] = sigma
    st[~on] = 1.0                          # no load: q = 0
    B = ops.B
    for _ in range(max_iter):
        q = st * g
        S = np.flatnonzero(st == 0.0)
        if S.size:
            rest = np.flatnonzero(st != 0.0)
            C = ops.aligned_inverse("B", S[-1] - S[0] + 1)  # B's inverse on a block from S's start (Toeplitz)
            q[S] = _principal_solve(C, S - S[0], (-xi - B[np.ix_(S, rest)] @ q[rest])[:, None])[:, 0]
        over = (st == 0.0) & (np.abs(q) > g)
        if over.any():
            st[over] = np.sign(q[over])
            continue
        s = xi + B @ q
        wrong = on & (st != 0.0) & (st * s > 0.0)
        if wrong.any():
            st[wrong] = 0.0
            continue
        return q, s
    return _marched(g, xi, ops)


def _marched(g, xi, ops):
    """Steady state as the limit of the transient step (:func:`~.transient2d.box_qp`), the pressure frozen."""
    n = g.size
    idx = np.flatnonzero(g > 0.0)
    sub = np.arange(idx[0], min(idx[-1] + 2, n))
    A = ops.A[np.ix_(sub, sub)]
    gs = g[sub]
    q = np.zeros(sub.size)
    state = None
    ahead = ops.A[sub[-1] + 1, sub] if sub[-1] + 1 < n else np.zeros(sub.size)
    for _ in range(_PIECES_SWEEPS * sub.size):
        U = A @ q
        w = xi * ops.dx - np.append(U[1:], ahead @ q)
        q_new, _, state = box_qp(A, w, gs, state=state, toeplitz_col=A[:, 0])
        converged = np.max(np.abs(q_new - q)) <= 1e-12 * max(float(gs.max()), 1e-300)
        q = q_new
        if converged:
            break
    qq = np.zeros(n)
    qq[sub] = q
    return qq, xi + ops.B @ qq


def step_work(traction, slip):
    """Frictional work per unit area and unit rolling distance of the step from panel ``j + 1`` to ``j``.

    ``|(q_j + q_{j+1}) / 2 * s_j|`` [Pa] for ``j = 0 .. n - 2`` (element ``j`` spans ``[x_j, x_{j+1}]``).
    """
    q = np.asarray(traction, dtype=float)
    s = np.asarray(slip, dtype=float)
    return np.abs(0.5 * (q[:, :-1] + q[:, 1:]) * s[:, :-1])


@dataclass(frozen=True)
class SteadyContacts:
    """The quasi-steady contacts of a batch of wheel positions.

    Attributes
    ----------
    x : ndarray (n,) [m]
        Panel centres relative to the wheel.
    pressure, traction, slip : ndarray (K, n)
        [Pa], [Pa] (on the wheel), and the slip velocity over the speed.
    approach : ndarray (K,) [m]
    work : ndarray (K, n - 1) [Pa]
        :func:`step_work`.
    """

    x: np.ndarray
    pressure: np.ndarray
    traction: np.ndarray
    slip: np.ndarray
    approach: np.ndarray
    work: np.ndarray

    @property
    def force_per_width(self) -> np.ndarray:
        """``Fx' = sum q dx`` [N/m] on the wheel."""
        return self.traction.sum(axis=1) * (self.x[1] - self.x[0])


def steady_contacts(gap, force_per_width, creepage, mu: float, e_star: float, dx: float,
                    initial_overlap=None) -> SteadyContacts:
    """Normal and steady tangential contact of each row of ``gap`` (see the module docstring).

    Parameters
    ----------
    gap : ndarray (K, n) [m]
        Undeformed gap on ``n`` panels of width ``dx`` centred on the wheel (n odd).
    force_per_width : ndarray (K,) [N/m], > 0
    creepage : float or ndarray (K,)
        Longitudinal creepage, of every row or of each.
    mu, e_star, dx : float
    initial_overlap : ndarray (K,) [m], optional
        The initial contact set is where the gap is within this of its least value (``a^2 / 2R``
        of the Hertz half-length ``a`` is a good guess); default 1e-6 m.

    Returns
    -------
    SteadyContacts

    Raises
    ------
    WindowOverflow
        For the rows whose contact reaches the end of the window; its ``solved`` holds the others'.
    """
    gap = np.atleast_2d(np.asarray(gap, dtype=float))
    K, n = gap.shape
    ops = window_operators(int(n), float(dx), float(e_star))
    x = (np.arange(n) - 0.5 * (n - 1)) * dx
    overlap = np.broadcast_to(np.asarray(1e-6 if initial_overlap is None else initial_overlap, dtype=float), (K,))
    initial = gap <= gap.min(axis=1, keepdims=True) + overlap[:, None]
    xi = np.asarray(creepage, dtype=float)

    def rolling(p, delta, rows=slice(None)):
        q, s = steady_traction(p, np.broadcast_to(xi, (K,))[rows] if xi.ndim else float(xi), mu, ops)
        return SteadyContacts(x, p, q, s, delta, step_work(q, s))

    try:
        p, delta = normal_contact(gap, np.broadcast_to(np.asarray(force_per_width, dtype=float), (K,)), ops,
                                  initial=initial)
    except WindowOverflow as exc:  # the other rows are solved: their traction too, then the overflow
        keep = np.setdiff1d(np.arange(K), exc.rows)
        exc.solved = rolling(exc.pressure[keep], exc.approach[keep], keep)
        raise
    return rolling(p, delta)
