"""The hot path of the workspace sweeps: wrench feasibility of a chunk of poses, no pose loop.

For a pose with wrench matrix ``A`` (6 x m, rank 6) and required cable wrench ``f``, the set
``{t : A t = f, lo <= t <= hi}`` is, in the null-space coordinates of ``A``, the feasible
polygon of the tension-distribution method (a polygon for m = 8, an interval for m = 7, a point
for m = 6).  It is non-empty if and only if, for every *elementary vector* ``r`` of the row
space of ``A`` (the vectors of minimal support, Rockafellar 1969),

    |r . (t_p - mid)| <= |r| . half,        mid = (lo + hi) / 2,  half = (hi - lo) / 2,

with ``t_p`` any particular solution.  The row space is the orthogonal complement of the null
space ``N`` (m x k, k = m - 6 <= 2), so its elementary vectors are the linear dependencies of
k + 1 rows of ``N``: for k = 2, the triple (i, j, l) gives ``r = (D_jl, -D_il, D_ij)`` with
``D`` the 2 x 2 minors of ``N``.  That is 56 checks of three terms for CoGiRo: far cheaper than
clipping the polygon, and exact.

The same numbers give the **Chebyshev margin** in closed form: the largest ``s`` such that
tensions exist within ``[lo + s, hi - s]`` is
``min(min_i half_i, min_r (|r| . half - |r . (t_p - mid)|) / ||r||_1)``; it is negative where
the pose is infeasible (the bounds would have to widen by ``-s``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from cablesag._validation import FloatArray

__all__ = ["CableArrays", "Check", "check", "massless_system", "null_space", "simplified_system"]

# Relative slack of the feasibility test (tensions of 5000 N: 5e-6 N).
RTOL = 1e-9
# Below this span [m] a cable counts as vertical: the simplified analysis (L / x_b) breaks down.
X_B_MIN = 1e-9
# Entries of W_B^-1 W_N above this mean the first six columns are nearly dependent at that pose:
# its null space is recomputed from an SVD.
_PIVOT_LIMIT = 1e8
# Elimination without pivoting is kept where every pivot is at least this share of the largest
# entry of its column (multipliers <= 100); other poses get a pivoted LU.
_PIVOT_RTOL = 1e-2
# Relative singular value below which the wrench matrix counts as rank-deficient.
_RANK_RTOL = 1e-12


@dataclass(frozen=True, eq=False)
class CableArrays:
    """Cable geometry of a chunk of poses at one orientation, cables on axis 0.

    Attributes
    ----------
    dx, dy, dz : ndarray, shape (m, n)
        Components of the vector from B_i to A_i [m].
    x_b, L : ndarray, shape (m, n)
        Horizontal span and chord [m].
    Rb : ndarray, shape (m, 3)
        Lever arms R b_i [m] (the same for every pose of the chunk).
    """

    dx: FloatArray
    dy: FloatArray
    dz: FloatArray
    x_b: FloatArray
    L: FloatArray
    Rb: FloatArray

    @classmethod
    def build(
        cls, anchors: FloatArray, attachments: FloatArray, R: FloatArray, position: FloatArray
    ) -> CableArrays:
        """Geometry from the exit points (m, 3), attachments (m, 3), R (3, 3), origins (n, 3)."""
        Rb = attachments @ R.T
        base = anchors - Rb  # A_i - R b_i, so that A_i - B_i = base - p
        dx = base[:, 0:1] - position[:, 0]
        dy = base[:, 1:2] - position[:, 1]
        dz = base[:, 2:3] - position[:, 2]
        x_b = np.hypot(dx, dy)
        L = np.hypot(x_b, dz)
        return cls(dx=dx, dy=dy, dz=dz, x_b=x_b, L=L, Rb=Rb)

    @property
    def z_b(self) -> FloatArray:
        """Height of B_i above A_i [m], shape (m, n)."""
        return -self.dz


def _matrix(cab: CableArrays, scale: FloatArray) -> FloatArray:
    """Wrench matrix with columns [d_i; Rb_i x d_i] / scale_i, batch last: shape (6, m, n)."""
    m, n = cab.dx.shape
    rx, ry, rz = (cab.Rb[:, k : k + 1] for k in range(3))
    A = np.empty((6, m, n))
    ux, uy, uz = A[0], A[1], A[2]
    np.divide(cab.dx, scale, out=ux)
    np.divide(cab.dy, scale, out=uy)
    np.divide(cab.dz, scale, out=uz)
    A[3] = ry * uz - rz * uy
    A[4] = rz * ux - rx * uz
    A[5] = rx * uy - ry * ux
    return A


def massless_system(cab: CableArrays, wrench: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Massless equilibrium ``W t = -w_ext``, batch last.

    Parameters
    ----------
    cab : CableArrays
    wrench : ndarray, shape (v, 6)
        External wrenches on the platform [N, N m] (moments about the platform origin).

    Returns
    -------
    W : ndarray, shape (6, m, n)
    f : ndarray, shape (6, v, n)
        Right-hand sides [N, N m].
    """
    n = cab.dx.shape[1]
    return _matrix(cab, cab.L), np.broadcast_to(-wrench.T[:, :, None], (6, wrench.shape[0], n))


def simplified_system(
    cab: CableArrays, wrench: FloatArray, w: FloatArray
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Simplified equilibrium (eq. 20, 23), batch last.

    ``W diag(L / x_b) H = -w_ext + sum_i (w_i L_i / 2) [e_z; Rb_i x e_z]``.

    Parameters
    ----------
    cab : CableArrays
    wrench : ndarray, shape (v, 6)
        External wrenches on the platform [N, N m].
    w : ndarray, shape (m,)
        Cable weight per unit length [N/m].

    Returns
    -------
    W_s : ndarray, shape (6, m, n)
        Columns [d_i; Rb_i x d_i] / x_b,i, that is W diag(L / x_b).
    f_s : ndarray, shape (6, v, n)
    vertical : ndarray of bool, shape (n,)
        A cable of the pose is vertical: the analysis is undefined there.
    """
    vertical_cable = cab.x_b < X_B_MIN
    x_b = np.where(vertical_cable, 1.0, cab.x_b)
    half = 0.5 * w[:, None] * cab.L  # w_i L_i / 2 [N], (m, n)
    n = cab.dx.shape[1]
    carried = np.zeros((6, 1, n))
    carried[2, 0] = half.sum(axis=0)
    carried[3, 0] = cab.Rb[:, 1] @ half  # Rb x e_z = (Rb_y, -Rb_x, 0)
    carried[4, 0] = -(cab.Rb[:, 0] @ half)
    f = carried - wrench.T[:, :, None]
    vertical: NDArray[np.bool_] = np.asarray(vertical_cable.any(axis=0))
    return _matrix(cab, x_b), f, vertical


def _eliminate(A: FloatArray, f: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
    """``A_B^-1 [A_N, f]`` by Gauss-Jordan elimination without pivoting, batch last.

    Much faster than one LAPACK call per pose; poses where a pivot falls below
    `_PIVOT_RTOL` times the largest entry left in its column (where pivoting would matter)
    are flagged for the pivoted solve.
    """
    rows, m, n = A.shape
    M = np.empty((rows, m - rows + f.shape[1], n))
    M[:, : m - rows] = A[:, rows:]
    M[:, m - rows :] = f
    B = A[:, :rows].copy()
    column = np.abs(B).max(axis=0)  # (rows, n): scale of each basis column
    flagged = np.zeros(n, dtype=bool)
    for k in range(rows):
        piv = B[k, k]
        size = np.abs(piv)
        flagged |= ~(size >= _PIVOT_RTOL * np.abs(B[k:, k]).max(axis=0))
        flagged |= ~(size > 1e-10 * column[k])  # (nearly) dependent columns
        inv = 1.0 / np.where(piv == 0.0, 1.0, piv)
        B[k, k + 1 :] *= inv
        M[k] *= inv
        below = B[k + 1 :, k : k + 1]
        B[k + 1 :, k + 1 :] -= below * B[k, None, k + 1 :]
        M[k + 1 :] -= below * M[k, None]
    for k in range(rows - 1, 0, -1):
        M[:k] -= B[:k, k : k + 1] * M[k, None]
    return M, flagged


def null_space(A: FloatArray, f: FloatArray) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Null-space basis and particular solutions of ``A t = f`` for a batch (batch last).

    With the first six columns as basis, ``N = [-A_B^-1 A_N; I]`` and ``t_p = [A_B^-1 f; 0]``:
    by elimination without pivoting where that is safe, a pivoted LU elsewhere, and an SVD
    where the basis is nearly singular.

    Parameters
    ----------
    A : ndarray, shape (6, m, n)
    f : ndarray, shape (6, v, n)

    Returns
    -------
    N : ndarray, shape (k, m, n)
        k = m - 6 null-space vectors per pose (cables on axis 1).
    t_p : ndarray, shape (v, m, n)
        Particular solutions, one per right-hand side.
    singular : ndarray of bool, shape (n,)
        The wrench matrix has rank < 6 (to 1e-12 relative): the pose is counted infeasible.
    """
    rows, m, n = A.shape
    k = m - rows
    v = f.shape[1]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        X, redo = _eliminate(A, f)  # (rows, k + v, n)
        redo |= ~np.isfinite(X).all(axis=(0, 1))
        if k:
            redo |= ~(np.abs(X[:, :k]).max(axis=(0, 1)) <= _PIVOT_LIMIT)
    N = np.zeros((k, m, n))
    T = np.zeros((v, m, n))
    singular = np.zeros(n, dtype=bool)
    if redo.any():
        idx = np.flatnonzero(redo)
        Ai = np.ascontiguousarray(A[:, :, idx].transpose(2, 0, 1))  # (p, rows, m)
        fi = np.ascontiguousarray(f[:, :, idx].transpose(2, 0, 1))  # (p, rows, v)
        svd: NDArray[np.bool_] = np.ones(idx.size, dtype=bool)
        try:
            Xi = np.linalg.solve(Ai[:, :, :rows], np.concatenate([Ai[:, :, rows:], fi], axis=2))
            svd = np.asarray(~np.isfinite(Xi).all(axis=(1, 2)))
            if k:
                svd |= ~(np.abs(Xi[:, :, :k]).max(axis=(1, 2)) <= _PIVOT_LIMIT)
            X[:, :, idx] = Xi.transpose(1, 2, 0)
        except np.linalg.LinAlgError:
            pass
    for j in range(k):
        N[j, :rows] = -X[:, j]
        N[j, rows + j] = 1.0
    for j in range(v):
        T[j, :rows] = X[:, k + j]
    if redo.any() and svd.any():
        sub = idx[svd]
        U, S, Vt = np.linalg.svd(Ai[svd], full_matrices=True)
        singular[sub] = ~(S[:, -1] > _RANK_RTOL * S[:, 0])
        S_safe = np.where(S > 0, S, 1.0)
        coeff = np.einsum("nji,njv->niv", U, fi[svd]) / S_safe[:, :, None]
        T[:, :, sub] = np.einsum("nim,niv->vmn", Vt[:, :rows, :], coeff)
        N[:, :, sub] = Vt[:, rows:, :].transpose(1, 2, 0)
    return N, T, singular


@cache
def _circuits(m: int, k: int) -> tuple[NDArray[np.intp], ...]:
    """Index arrays of the (k + 1)-subsets of m cables, and for k = 2 of the pairs in them."""
    if k == 0:
        return (np.arange(m),)
    if k == 1:
        P, Q = np.array(list(itertools.combinations(range(m), 2))).T
        return P, Q
    pairs = {p: i for i, p in enumerate(itertools.combinations(range(m), 2))}
    P, Q = np.array(list(pairs)).T
    I, J, K = np.array(list(itertools.combinations(range(m), 3))).T
    JK = np.array([pairs[(j, l)] for j, l in zip(J, K, strict=True)])
    IK = np.array([pairs[(i, l)] for i, l in zip(I, K, strict=True)])
    IJ = np.array([pairs[(i, j)] for i, j in zip(I, J, strict=True)])
    return P, Q, I, J, K, JK, IK, IJ


@dataclass(frozen=True, eq=False)
class Check:
    """Feasibility of a chunk of poses for one set of bounds and every right-hand side.

    Attributes
    ----------
    feasible : ndarray of bool, shape (n,)
        Feasible for every right-hand side.
    margin : ndarray, shape (n,) or None
        Chebyshev margin [N], the minimum over right-hand sides (None unless asked for).
    """

    feasible: NDArray[np.bool_]
    margin: FloatArray | None


def _coefficients(N: FloatArray) -> tuple[list[NDArray[np.intp]], list[FloatArray]]:
    """Support and coefficients of every elementary vector of the row space, per pose."""
    k, m, n = N.shape
    if k == 0:
        (idx,) = _circuits(m, 0)
        return [idx], [np.ones((m, n))]
    if k == 1:
        P, Q = _circuits(m, 1)
        return [P, Q], [N[0][Q], -N[0][P]]
    if k == 2:
        P, Q, I, J, K, JK, IK, IJ = _circuits(m, 2)
        D = N[0][P] * N[1][Q] - N[1][P] * N[0][Q]
        return [I, J, K], [D[JK], -D[IK], D[IJ]]
    raise ValueError(
        f"the fast feasibility test handles up to dof + 2 cables, got {m} cables "
        f"({k} degrees of redundancy)"
    )


def _certified(
    N: FloatArray, T: FloatArray, mid: FloatArray, half: FloatArray
) -> NDArray[np.bool_]:
    """Poses shown feasible by one explicit solution well inside the bounds.

    The solution of ``A t = f`` nearest the middle of the bounds, in the norm scaled by the
    half-ranges, is ``t_p + N lam`` with ``lam`` from a k x k system; where it lies within
    the bounds (with a relative inner margin above the rounding) the pose is feasible, and
    the elementary-vector test is not needed there.
    """
    k, n = N.shape[0], T.shape[2]
    ok = np.broadcast_to((half > 0).all(axis=0), (n,)).copy()
    wgt = 1.0 / np.where(half > 0, half, 1.0) ** 2
    inner = half * (1.0 - 1e3 * RTOL)
    if k == 0:
        for v in range(T.shape[0]):
            ok &= (np.abs(T[v] - mid) <= inner).all(axis=0)
        return ok
    wN = [wgt * N[j] for j in range(k)]
    G = [[(wN[a] * N[b]).sum(axis=0) for b in range(k)] for a in range(k)]
    for v in range(T.shape[0]):
        d = T[v] - mid
        rhs = [-(wN[a] * d).sum(axis=0) for a in range(k)]
        if k == 1:
            lam = [rhs[0] / np.where(G[0][0] > 0, G[0][0], 1.0)]
        else:
            det = G[0][0] * G[1][1] - G[0][1] * G[1][0]
            safe = np.where(det > 0, det, 1.0)
            lam = [
                (G[1][1] * rhs[0] - G[0][1] * rhs[1]) / safe,
                (G[0][0] * rhs[1] - G[1][0] * rhs[0]) / safe,
            ]
            ok &= det > 0
        for j in range(k):
            d += N[j] * lam[j]
        ok &= (np.abs(d) <= inner).all(axis=0)
    return ok


def check(
    N: FloatArray,
    T: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    *,
    margin: bool = False,
    excluded: NDArray[np.bool_] | None = None,
) -> Check:
    """Is ``{t : A t = f, lower <= t <= upper}`` non-empty, for every right-hand side?

    Parameters
    ----------
    N, T : ndarray
        From `null_space`: (k, m, n) and (v, m, n).
    lower, upper : ndarray, shape (m, 1) or (m, n)
        Bounds on the unknowns [N]. Lower above upper makes the pose infeasible.
    margin : bool
        Also return the Chebyshev margin [N].
    excluded : ndarray of bool, shape (n,), optional
        Poses to report infeasible whatever the numbers (singular or vertical cables).
    """
    n = T.shape[2]
    if not margin and n > 0:
        # Most poses inside the workspace are settled by one explicit solution; the full
        # test runs on the others only.
        mid = 0.5 * (lower + upper)
        half = 0.5 * (upper - lower)
        sure = _certified(N, T, mid, half)
        rest = np.flatnonzero(~sure)
        feasible = sure
        if rest.size:

            def cols(a: FloatArray) -> FloatArray:
                return a if a.shape[-1] == 1 else a[..., rest]

            sub = _full(N[:, :, rest], T[:, :, rest], cols(lower), cols(upper), margin=False)
            feasible[rest] = sub.feasible
        if excluded is not None:
            feasible &= ~excluded
        return Check(feasible=feasible, margin=None)
    out = _full(N, T, lower, upper, margin=margin)
    feasible, worst = out.feasible, out.margin
    if excluded is not None:
        feasible &= ~excluded
        if worst is not None:
            worst[excluded] = -np.inf
    return Check(feasible=feasible, margin=worst)


def _full(
    N: FloatArray, T: FloatArray, lower: FloatArray, upper: FloatArray, *, margin: bool
) -> Check:
    """The elementary-vector test (and margin) on every pose."""
    n = T.shape[2]
    idx, coef = _coefficients(N)
    mid = 0.5 * (lower + upper)
    half = 0.5 * (upper - lower)  # (m, 1) or (m, n): gathered per circuit, never broadcast
    absc = [np.abs(c) for c in coef]
    cap = absc[0] * half[idx[0]]
    for i, a in zip(idx[1:], absc[1:], strict=True):
        cap += a * half[i]
    # slack >= -RTOL (cap + s)  <=>  s <= cap (1 + RTOL) / (1 - RTOL)
    limit = cap * ((1.0 + RTOL) / (1.0 - RTOL))
    feasible = np.broadcast_to((half >= 0).all(axis=0), (n,)).copy()
    norm = None
    worst = None
    if margin:
        norm = absc[0].copy()
        for a in absc[1:]:
            norm += a
        np.divide(1.0, norm, out=norm, where=norm > 0)  # 1 / ||r||_1 (0 for empty circuits)
        worst = np.broadcast_to(half.min(axis=0), (n,)).copy()
    tmp = np.empty_like(cap)
    for v in range(T.shape[0]):
        d = T[v] - mid
        s = coef[0] * d[idx[0]]
        for i, c in zip(idx[1:], coef[1:], strict=True):
            np.multiply(c, d[i], out=tmp)
            s += tmp
        np.abs(s, out=s)
        feasible &= (s <= limit).all(axis=0)
        if worst is not None and norm is not None:
            np.subtract(cap, s, out=s)
            s *= norm
            np.minimum(worst, s.min(axis=0), out=worst)
    return Check(feasible=feasible, margin=worst)
