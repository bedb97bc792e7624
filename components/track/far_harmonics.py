"""The support term of a cell's matrices over an interval of nodes, with the far harmonics interpolated.

Over an interval of the wavenumber ``g'`` the support term of :mod:`.cell_moving_load` is

    S[p, m] = sum_k h_k X_k[p]^T W_k Y_k[m],   X_k[p] = conj(e_p) / D_p(g'_k),   Y_k[m] = e_m / D_m(g'_k),

a sum over the interval's ``K`` nodes of rank-``n`` products (``n`` supports), ``(2M+1)^2 K n`` operations.
``1 / D_p(g') = 1 / D(g' + 2 pi p / Lc, Omega0 - g' c)`` is singular only where ``g' + 2 pi p / Lc`` meets a
wavenumber of the free rail; for a harmonic whose singularities are far from the interval it is analytic
and slowly varying there, and its polynomial interpolant at ``r`` Chebyshev points converges
geometrically (Trefethen, *Approximation Theory and Approximation Practice*, SIAM 2013, Ch. 8).  With
``1/D_p(g'_k) ~ sum_a Lambda[k, a] / D_p(t_a)`` (``Lambda`` the Lagrange basis at the nodes, in barycentric
form: Berrut and Trefethen, SIAM Review 46 (2004) 501-517) the far-far part of ``S`` becomes

    sum_ab (conj(e_p) / D_p(t_a))^T [sum_k h_k Lambda[k, a] Lambda[k, b] W_k] (e_m / D_m(t_b)),

a product of inner dimension ``r n`` in place of ``K n``.  A harmonic is *far* where its interpolant
matches ``1/D_p`` across the interval to ``eps`` of its largest value there (checked at ``4 r`` points, not
assumed); the others (*near*) keep their exact values: ``X = X_far + X_near``, the interpolant in the
far harmonics' rows and the exact values in the near ones' (each zero in the other rows), and

    S = X_far h W Y_far + X_near h W Y_far + X_far h W Y_near + X_near h W Y_near,

every term exact but for the interpolation of the far harmonics, which errs by at most ``eps`` of each
far harmonic's size at each node.  The near harmonics' interpolants, which may exceed their values by
orders of magnitude, enter no term: no term is larger than the entries it adds up to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["chebyshev_points", "lagrange_basis", "FarSplit", "split", "weighted_sums", "add_support"]


def chebyshev_points(lo: float, hi: float, r: int) -> np.ndarray:
    """The ``r`` Chebyshev points of the second kind on ``[lo, hi]`` (its ends included), ascending."""
    if r == 1:
        return np.array([0.5 * (lo + hi)])
    return 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(np.pi * np.arange(r) / (r - 1))


def lagrange_basis(x: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``Lambda[k, a]``: the Lagrange polynomial of Chebyshev point ``a`` at ``x_k`` (K, r).

    Barycentric formula of the second kind with the weights ``(-1)^a``, halved at the ends (Berrut and
    Trefethen 2004, eq. 5.4); a node on a point takes that point's value.
    """
    r = len(points)
    wts = (-1.0) ** np.arange(r)
    wts[0] *= 0.5
    wts[-1] *= 0.5
    diff = x[:, None] - points[None, :]
    hit = diff == 0.0
    diff[hit] = 1.0
    c = wts[None, :] / diff
    out = c / c.sum(axis=1, keepdims=True)
    rows = hit.any(axis=1)
    out[rows] = hit[rows].astype(float)
    return out


@dataclass(frozen=True)
class FarSplit:
    """The far harmonics of an interval interpolated, the near ones exact.

    Attributes
    ----------
    basis : ndarray (K, r)
        ``Lambda``, the Lagrange basis of the Chebyshev points at the nodes.
    at_points : ndarray (r, 2M+1)
        ``1 / D_m(t_a)`` of the far harmonics, 0 in the near ones' columns.
    near : ndarray of int
        The harmonics (indices ``m + M``) kept exactly.
    exact : ndarray (K, len(near))
        ``1/D_m(g'_k)`` of the near harmonics.
    """

    basis: np.ndarray
    at_points: np.ndarray
    near: np.ndarray
    exact: np.ndarray

    def restricted(self, rows: np.ndarray) -> "FarSplit":
        """The split of the harmonics ``rows`` (indices, ascending) alone."""
        pos = np.searchsorted(rows, self.near)
        kept = rows[np.minimum(pos, len(rows) - 1)] == self.near if len(rows) else np.zeros(len(self.near), bool)
        return FarSplit(self.basis, self.at_points[:, rows], pos[kept], self.exact[:, kept])


def split(nodes: np.ndarray, inverse_at, r: int, eps: float, samples: int = 4) -> FarSplit:
    """Interpolate ``1/D_m`` over the span of ``nodes`` (K,) from ``r`` Chebyshev points;
    ``inverse_at(t, harmonics=None)`` gives ``1/D_m`` at points ``t`` for every harmonic, (len(t), 2M+1), or
    for the given indices only.  A harmonic is near where the interpolant misses by more than ``eps`` of its
    largest magnitude, at ``samples * r`` Chebyshev points of the first kind across the span: the error of
    the interpolant of an analytic function equioscillates about like ``T_r`` (Trefethen 2013, Ch. 8), so
    these points take its size.  The near harmonics are then evaluated at every node."""
    lo, hi = nodes.min(), nodes.max()
    points = chebyshev_points(lo, hi, r)
    basis = lagrange_basis(nodes, points)
    at_points = inverse_at(points)
    q = samples * r
    check = 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(np.pi * (np.arange(q) + 0.5) / q)
    exact = inverse_at(check)
    miss = exact - lagrange_basis(check, points) @ at_points
    size2 = lambda a: (a.real * a.real + a.imag * a.imag).max(axis=0)  # noqa: E731 (|a|^2, cheaper than abs)
    near = np.flatnonzero(size2(miss) > eps**2 * size2(exact))
    at_points[:, near] = 0.0
    return FarSplit(basis, at_points, near, inverse_at(nodes, near) if len(near) else np.zeros((len(nodes), 0)))


def weighted_sums(s: FarSplit, values: np.ndarray) -> np.ndarray:
    """``sum_k (1/D_m(g'_k)) values[k, c]`` for every harmonic (2M+1, C), from the interpolant of the far
    harmonics and the near ones' exact values; ``values`` (K, C)."""
    out = s.at_points.T @ (s.basis.T @ values)
    if len(s.near):
        out[s.near] = s.exact.T @ values
    return out


def add_support(out: list[np.ndarray], s: FarSplit, E: np.ndarray, W: np.ndarray, weights: list[np.ndarray]) -> None:
    """Add to ``out[i]`` (2M+1, 2M+1) the support term of the interval with the node weights ``weights[i]``
    (K,) (module notes); ``E`` (2M+1, n) the phases ``e_mj``, ``W`` (K, n, n)."""
    K, r = s.basis.shape
    nh, n = E.shape
    N = s.near
    xh = (s.at_points[:, :, None] * E.conj()[None]).transpose(1, 0, 2).reshape(nh, r * n)  # P[p, (a, j)]
    yh = (s.at_points[:, :, None] * E[None]).transpose(0, 2, 1).reshape(r * n, nh)  # R[(b, l), m]
    pairs = (s.basis[:, :, None] * s.basis[:, None, :]).reshape(K, r * r)
    for acc, h in zip(out, weights):
        q = (pairs.T @ (h[:, None] * W.reshape(K, n * n))).reshape(r, r, n, n).transpose(0, 2, 1, 3)
        xq = xh @ q.reshape(r * n, r * n)
        for i in range(0, nh, _ROWS):  # a few rows at a time: no temporary of acc's size
            acc[i:i + _ROWS] += xq[i:i + _ROWS] @ yh
    if not len(N):
        return
    nn = len(N)
    H = np.column_stack(weights)  # (K, S)
    hb = (s.basis[:, None, :] * H[:, :, None]).reshape(K, len(out) * r)  # h_k Lambda[k, a], (K, (S, a))
    v = np.matmul(s.exact[:, :, None] * E.conj()[N][None], W)  # (K, |N|, n): X_near W
    u = np.matmul(W, s.exact[:, None, :] * E[N].T[None])  # (K, n, |N|): W Y_near
    rows = (hb.T @ v.reshape(K, nn * n)).reshape(len(out), r, nn, n).transpose(0, 2, 1, 3)  # (S, |N|, (a, j))
    cols = (hb.T @ u.reshape(K, n * nn)).reshape(len(out), r * n, nn)  # (S, (b, l), |N|)
    if H.shape[1] >= _NEAR_PRODUCTS:
        both = _near_near(v, s.exact, E[N], H)  # (S, |N|, |N|)
    else:  # sum_(k, j) X_near[p, k, j] h_k (W Y_near)[k, j, m], X_near laid out (|N|, K, n)
        left = s.exact.T[:, :, None] * E.conj()[N][:, None, :]
        both = np.stack([(left * h[None, :, None]).reshape(nn, K * n) @ u.reshape(K * n, nn) for h in H.T])
    for i, acc in enumerate(out):
        acc[N, :] += rows[i].reshape(nn, r * n) @ yh
        acc[np.ix_(N, N)] += both[i]
        acc[:, N] += xh @ cols[i]


#: Rows of one product of the far-far term (its temporary holds this many rows of a block).
_ROWS = 512
#: Nodes of one pass of :func:`_near_near` (its temporary holds this many ``|N| x |N|`` matrices).
_NEAR_NODES = 32
#: Weight columns from which the nodes' near-near products are formed once (:func:`_near_near`, bound by
#: writing ``K |N|^2`` values) rather than summed per column with inner dimension ``K n`` (``n`` times the
#: operations per column).
_NEAR_PRODUCTS = 5


def _near_near(v: np.ndarray, exact: np.ndarray, phases: np.ndarray, H: np.ndarray) -> np.ndarray:
    """``sum_k H[k, i] (X_near W Y_near)_k`` for each weight column ``i`` (S, |N|, |N|): the nodes'
    ``|N| x |N|`` products formed once, a few nodes at a time, and weighted by one product per pass."""
    K, nn, n = v.shape
    out = np.zeros((H.shape[1], nn * nn), dtype=complex)
    for i in range(0, K, _NEAR_NODES):
        sl = slice(i, i + _NEAR_NODES)
        y = exact[sl, None, :] * phases.T[None]  # (k, n, |N|): Y_near
        out += H[sl].T @ np.matmul(v[sl], y).reshape(-1, nn * nn)
    return out.reshape(-1, nn, nn)

