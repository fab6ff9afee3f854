"""Tension distribution on plain arrays: find t with ``W t = f`` and ``lower <= t <= upper``.

The same code serves the massless analysis (``W`` the wrench matrix, bounds on the tensions)
and the simplified analysis (``W diag(L/x_b)``, bounds on H), so nothing here knows about
robots. Every function is vectorised over leading batch axes, which broadcast.

Methods (``method=``):

``"polygon"`` (default, ``m = n + 2`` only)
    Lamaury and Gouttefarde (2013), Gouttefarde et al. (IEEE T-RO 2015). With ``t = t_p + N lam``
    (``t_p`` the minimum-norm solution, ``N`` an orthonormal basis of the 2-D null space of
    ``W``) the bounds are ``m`` slabs in the plane of ``lam``; their intersection is a convex
    polygon, empty exactly when the pose is not wrench-feasible. The answer is its centroid.
``"closed-form"`` (any ``m >= n``)
    Pott (2013): ``t = t_mid + pinv(W) (f - W t_mid)``, ``t_mid`` the middle of the bounds.
``"improved-closed-form"`` (any ``m >= n``)
    Pott (2013): while the closed form violates a bound, fix the most violating cable at that
    bound and redo the closed form with the others; fail when fewer than ``n`` cables remain.
``"qp"`` (any ``m >= n``)
    ``min |t - t_mid|^2`` subject to ``W t = f`` and the bounds, solved by DAQP per pose and
    polished on the active set it finds.

See ``docs/tension-distribution.md`` for the polygon construction and the tolerances.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cablesag._validation import FloatArray, as_float_array, check_choice, require_shape

__all__ = [
    "METHODS",
    "DistributionResult",
    "DistributionStatus",
    "distribute",
    "feasible",
    "null_space",
]

METHODS = ("polygon", "closed-form", "improved-closed-form", "qp")

# Poses are processed in blocks of this many, batch axis last, so the work arrays stay in cache.
_CHUNK = 1024
# W is rank-deficient when a diagonal entry of R (W^T = Q R) falls below this times its row norm.
RANK_RTOL = 1e-10
# Bounds are met when violated by at most this times the largest |bound| of the pose.
BOUND_RTOL = 1e-10
# Two null-space rows are parallel when |sin(angle)| is below this (their lines never cross).
_PARALLEL_RTOL = 1e-11
# A null-space row shorter than this leaves its cable's tension fixed (t_i = t_p,i).
_NULL_ROW_ATOL = 1e-10
# A polygon is degenerate (segment or point) when 2 area < this times its perimeter squared.
_AREA_RTOL = 1e-10


class DistributionStatus(enum.IntEnum):
    """Outcome of a tension distribution, one per pose."""

    SUCCESS = 0
    INFEASIBLE = 1  # no tensions within the bounds balance the wrench
    BOUND_VIOLATED = 2  # the closed form (or its improved variant) left a bound violated
    SOLVER_FAILED = 3  # the QP solver did not report an optimum
    DEGENERATE = 4  # W is rank-deficient


@dataclass(frozen=True)
class DistributionResult:
    """Tensions found by :func:`distribute`, with the reason of every failure.

    Batch shape ``...`` is that of the broadcast inputs. Units are those of ``f`` and the bounds
    ([N] for tensions, [N] of H for the simplified analysis).

    Attributes
    ----------
    tensions : ndarray, shape (..., m) [N]
        The solution. Where ``success`` is False it is a compromise that still lies within the
        bounds: the closed-form solution clipped into ``[lower, upper]``, which does *not*
        satisfy ``W t = f``.
    success : ndarray of bool, shape (...)
        True where ``W t = f`` and the bounds hold.
    status : ndarray of int8, shape (...)
        :class:`DistributionStatus` codes (they compare equal to the enum members).
    method : str
        The method used.
    t_p : ndarray, shape (..., m) [N]
        Minimum-norm solution of ``W t = f`` (zero where W is rank-deficient).
    N : ndarray, shape (..., m, m - n)
        Orthonormal basis of the null space of W (zero where W is rank-deficient).
    lam : ndarray, shape (..., m - n) [N]
        Null-space coordinates of the tensions: ``tensions = t_p + N lam`` where ``success``.
    area : ndarray, shape (...) [N^2] or None
        Area of the feasible polygon (polygon method only; 0 where empty).
    """

    tensions: FloatArray
    success: NDArray[np.bool_]
    status: NDArray[np.int8]
    method: str
    t_p: FloatArray
    N: FloatArray
    lam: FloatArray
    area: FloatArray | None = None
    # Per-pose details behind message(): the worst cable, its unclipped value and its bound,
    # the solver's exit flag.
    _cable: NDArray[np.intp] = field(default_factory=lambda: np.empty(0, np.intp), repr=False)
    _value: FloatArray = field(default_factory=lambda: np.empty(0), repr=False)
    _bound: FloatArray = field(default_factory=lambda: np.empty(0), repr=False)
    _flag: NDArray[np.intp] = field(default_factory=lambda: np.empty(0, np.intp), repr=False)

    def message(self, index: int | tuple[int, ...] = ()) -> str:
        """Say in words what happened at one pose of the batch.

        Parameters
        ----------
        index : int or tuple of int
            Position in the batch shape (``()`` for an unbatched result).
        """
        status = DistributionStatus(int(self.status[index]))
        cable = int(self._cable[index])
        value = float(self._value[index])
        bound = float(self._bound[index])
        flag = int(self._flag[index])
        if status is DistributionStatus.SUCCESS:
            return f"{self.method}: tensions within bounds satisfy W t = f"
        if status is DistributionStatus.INFEASIBLE:
            return (
                f"{self.method}: infeasible, the polygon of feasible tensions is empty: no "
                "tensions within [lower, upper] balance f (the pose is not wrench-feasible)"
            )
        if status is DistributionStatus.DEGENERATE:
            return (
                f"{self.method}: degenerate, W is rank-deficient (rank < n): the cables cannot "
                "balance an arbitrary wrench at this pose"
            )
        if status is DistributionStatus.SOLVER_FAILED:
            return f"{self.method}: the DAQP solver failed, exit flag {flag} ({_daqp_flag(flag)})"
        side = "below its lower" if value < bound else "above its upper"
        if flag > 0:
            return (
                f"{self.method}: bound violated, cable {cable} is at {value:.9g}, {side} bound "
                f"{bound:.9g}, after fixing {flag} cable(s) at their bounds fewer than n remain"
            )
        return (
            f"{self.method}: bound violated, cable {cable} is at {value:.9g}, {side} bound "
            f"{bound:.9g}"
        )


def _daqp_flag(flag: int) -> str:
    return {
        -1: "infeasible",
        -2: "cycling detected",
        -3: "unbounded",
        -4: "iteration limit reached",
        -5: "non-convex problem",
        -6: "overdetermined initial active set",
        2: "soft optimal",
    }.get(flag, "unknown")


# --------------------------------------------------------------------------------------------
# Input checks and batching


def _prepare(
    W: ArrayLike, f: ArrayLike, lower: ArrayLike, upper: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, tuple[int, ...]]:
    """Validate, broadcast and flatten the batch: returns W (B, n, m), f, lower, upper, shape."""
    Wa = as_float_array("W", W)
    if Wa.ndim < 2 or Wa.shape[-2] < 1 or Wa.shape[-1] < Wa.shape[-2]:
        raise ValueError(
            f"W must have shape (..., n, m) with m >= n >= 1 (m cables, n degrees of freedom), "
            f"got shape {Wa.shape}"
        )
    n, m = Wa.shape[-2:]
    fa = as_float_array("f", f, unit="N")
    require_shape("f", fa, (n,), what=f"n = {n} wrench components, from W")
    lo = as_float_array("lower", lower, unit="N")
    up = as_float_array("upper", upper, unit="N")
    require_shape("lower", lo, (m,), what=f"m = {m} cables, from W")
    require_shape("upper", up, (m,), what=f"m = {m} cables, from W")
    try:
        batch = np.broadcast_shapes(Wa.shape[:-2], fa.shape[:-1], lo.shape[:-1], up.shape[:-1])
    except ValueError as exc:
        raise ValueError(
            f"batch shapes do not broadcast together: W {Wa.shape}, f {fa.shape}, "
            f"lower {lo.shape}, upper {up.shape}"
        ) from exc
    lo_b, up_b = np.broadcast_arrays(lo, up)
    bad = lo_b > up_b
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"lower must be <= upper [N], got lower {lo_b[where]!r} > upper {up_b[where]!r} "
            f"(at index {where[0] if len(where) == 1 else where})"
        )
    size = int(np.prod(batch))
    Wb = np.broadcast_to(Wa, (*batch, n, m)).reshape(size, n, m)
    fb = np.broadcast_to(fa, (*batch, n)).reshape(size, n)
    lob = np.broadcast_to(lo, (*batch, m)).reshape(size, m)
    upb = np.broadcast_to(up, (*batch, m)).reshape(size, m)
    return Wb, fb, lob, upb, batch


def _chunks(size: int) -> list[slice]:
    return [slice(s, min(s + _CHUNK, size)) for s in range(0, size, _CHUNK)]


# --------------------------------------------------------------------------------------------
# Batched Householder QR of W^T, batch axis last: (m, n, B)


@dataclass
class _QR:
    """W^T = Q R for a block of poses, Q kept as Householder reflectors."""

    v: list[FloatArray]  # v[k]: (m - k, B), unit reflector vectors
    R: FloatArray  # (n, n, B), upper triangular
    rank_ok: NDArray[np.bool_]  # (B,)


def _qr(Wt: FloatArray) -> _QR:
    """Householder QR of a block ``Wt`` (m, n, B), which is overwritten."""
    _, n, B = Wt.shape
    row_norm = np.sqrt(np.einsum("mnb,mnb->nb", Wt, Wt))  # norms of the rows of W
    vs: list[FloatArray] = []
    diag = np.empty((n, B))
    for k in range(n):
        x = Wt[k:, k]
        norm = np.sqrt(np.einsum("ib,ib->b", x, x))
        alpha = -np.copysign(norm, x[0])
        v = x.copy()
        v[0] -= alpha
        vnorm = np.sqrt(np.einsum("ib,ib->b", v, v))
        v /= np.where(vnorm > 0, vnorm, 1.0)
        if k + 1 < n:
            rest = Wt[k:, k + 1 :]
            proj = np.einsum("ib,ijb->jb", v, rest)
            rest -= 2.0 * v[:, None, :] * proj[None]
        Wt[k, k] = alpha
        diag[k] = alpha
        vs.append(v)
    R = Wt[:n]
    rank_ok = np.all(np.abs(diag) > RANK_RTOL * row_norm, axis=0)
    return _QR(vs, R, rank_ok)


def _apply_q(qr: _QR, X: FloatArray) -> FloatArray:
    """Q X for X (m, p, B), in place."""
    for k in range(len(qr.v) - 1, -1, -1):
        v = qr.v[k]
        sub = X[k:]
        proj = np.einsum("ib,ipb->pb", v, sub)
        sub -= 2.0 * v[:, None, :] * proj[None]
    return X


def _solve_rt(qr: _QR, r: FloatArray) -> FloatArray:
    """y with R^T y = r, r (n, B); rank-deficient poses give garbage (callers mask them)."""
    R = qr.R
    n = R.shape[0]
    y = np.empty_like(r)
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(n):
            acc = r[i] - np.einsum("jb,jb->b", R[:i, i], y[:i]) if i else r[i].copy()
            y[i] = acc / R[i, i]
    return y


def _solve(qr: _QR, m: int, rhs: FloatArray, *, null: bool) -> tuple[FloatArray, FloatArray]:
    """Minimum-norm solutions of W t = rhs for rhs (n, p, B), and the null basis (m, m - n, B).

    Both come out of one pass of Q over the block [R^-T rhs, 0; 0, I].
    """
    n, p, B = rhs.shape
    k = m - n if null else 0
    X = np.zeros((m, p + k, B))
    for j in range(p):
        X[:n, j] = _solve_rt(qr, rhs[:, j])
    for j in range(k):
        X[n + j, p + j] = 1.0
    _apply_q(qr, X)
    return X[:, :p], X[:, p:]


# --------------------------------------------------------------------------------------------
# The feasible polygon, batch axis last


def _polygon(
    N: FloatArray, b_lo: FloatArray, b_up: FloatArray, tol: FloatArray, *, centroid: bool
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """Emptiness test, centroid and area of {lam : b_lo <= N lam <= b_up}.

    ``N`` (m, 2, B), ``b_lo``/``b_up`` (m, B), ``tol`` (B,) [N]. Each of the 2m boundary lines
    is cut by the other slabs into one interval (an edge of the polygon, possibly empty), so the
    polygon is known from its edges without ordering its vertices. Returns feasible (B,),
    centroid (2, B) and area (B,) (the last two zero unless ``centroid``).
    """
    m, _, B = N.shape
    Nx, Ny = N[:, 0], N[:, 1]
    nn = Nx * Nx + Ny * Ny
    fixed = nn <= _NULL_ROW_ATOL**2  # cable whose tension the null space cannot change
    nn_safe = np.where(fixed, 1.0, nn)
    # C[i, k] = cross(N_i, N_k) = N_k . d_i with d_i = rot90(N_i), the direction of line i;
    # G[i, k] = N_i . N_k.
    C = Nx[:, None] * Ny[None] - Ny[:, None] * Nx[None]
    G = Nx[:, None] * Nx[None] + Ny[:, None] * Ny[None]
    nn_ik = nn[:, None] * nn[None]
    parallel = C * C <= _PARALLEL_RTOL**2 * nn_ik
    parallel |= fixed[:, None] | fixed[None]
    diag = np.arange(m)
    parallel[diag, diag] = False  # a slab never cuts its own lines
    special = np.nonzero(parallel)  # rare: exactly or nearly parallel rows
    with np.errstate(divide="ignore"):
        invC = 1.0 / C
    half = 0.5 * (b_up - b_lo)
    mid = 0.5 * (b_up + b_lo)
    reach = half[None] * np.abs(invC)

    feas = np.zeros(B, dtype=bool)
    area2 = np.zeros(B)
    ends: list[tuple[FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]] = []
    for sign, b in ((1.0, b_up), (-1.0, b_lo)):
        q = b / nn_safe  # line i: points p0 + s d_i, p0 = q_i N_i
        base = G * q[:, None]  # N_k . p0_i
        centre = (mid[None] - base) * invC
        s_lo = centre - reach
        s_hi = centre + reach
        s_lo[diag, diag] = -np.inf
        s_hi[diag, diag] = np.inf
        if special[0].size:
            _parallel_cuts(special, sign, G, base, fixed, b_lo, b_up, tol, s_lo, s_hi)
        lo = s_lo.max(axis=1)
        hi = s_hi.min(axis=1)
        lo[fixed] = np.inf
        hi[fixed] = -np.inf
        length = (hi - lo) * np.sqrt(nn)  # [N]; negative: the line misses the polygon
        touch = length >= -tol
        feas |= touch.any(axis=0)
        if centroid:
            ends.append((q, lo, hi, length, touch))

    lam = np.zeros((2, B))
    if not centroid:
        return feas, lam, area2
    # Edge end points, counter-clockwise: the upper line of slab i runs along +d_i, the lower
    # line along -d_i. Touching lines (length within -tol..0) count as points.
    pts = []
    for (q, lo, hi, length, touch), sign in zip(ends, (1.0, -1.0), strict=True):
        with np.errstate(invalid="ignore"):
            s_mid = 0.5 * (lo + hi)
        s_a = np.where(length > 0, lo, s_mid)
        s_b = np.where(length > 0, hi, s_mid)
        s_a, s_b = (s_a, s_b) if sign > 0 else (s_b, s_a)
        s_a = np.where(touch, s_a, 0.0)
        s_b = np.where(touch, s_b, 0.0)
        q0 = np.where(touch, q, 0.0)
        ax, ay = q0 * Nx - s_a * Ny, q0 * Ny + s_a * Nx
        bx, by = q0 * Nx - s_b * Ny, q0 * Ny + s_b * Nx
        pts.append((ax, ay, bx, by, touch, np.where(length > 0, length, 0.0)))
    count = sum(p[4].sum(axis=0) for p in pts)
    count = np.maximum(count, 1)
    # A reference point near the polygon keeps the shoelace sums free of cancellation.
    rx = sum(np.where(p[4], p[0] + p[2], 0.0).sum(axis=0) for p in pts) / (2 * count)
    ry = sum(np.where(p[4], p[1] + p[3], 0.0).sum(axis=0) for p in pts) / (2 * count)
    cx = np.zeros(B)
    cy = np.zeros(B)
    perim = np.zeros(B)
    wx = np.zeros(B)
    wy = np.zeros(B)
    for ax, ay, bx, by, _touch, length in pts:
        ax, ay, bx, by = ax - rx, ay - ry, bx - rx, by - ry
        cr = ax * by - ay * bx
        area2 += cr.sum(axis=0)
        cx += ((ax + bx) * cr).sum(axis=0)
        cy += ((ay + by) * cr).sum(axis=0)
        perim += length.sum(axis=0)
        wx += (length * (ax + bx)).sum(axis=0)
        wy += (length * (ay + by)).sum(axis=0)
    good = area2 > _AREA_RTOL * perim * perim
    with np.errstate(divide="ignore", invalid="ignore"):
        lam[0] = np.where(good, cx / (3.0 * area2), np.where(perim > 0, wx / (2 * perim), 0.0))
        lam[1] = np.where(good, cy / (3.0 * area2), np.where(perim > 0, wy / (2 * perim), 0.0))
    lam[0] += rx
    lam[1] += ry
    area = np.where(good & feas, 0.5 * area2, 0.0)
    return feas, lam, area


def _parallel_cuts(
    special: tuple[NDArray[np.intp], ...],
    sign: float,
    G: FloatArray,
    base: FloatArray,
    fixed: NDArray[np.bool_],
    b_lo: FloatArray,
    b_up: FloatArray,
    tol: FloatArray,
    s_lo: FloatArray,
    s_hi: FloatArray,
) -> None:
    """Cut line (i, side) by a parallel slab k: all of it or none, in place.

    When the line lies on a boundary of slab k with the same outward side (the two half-planes
    coincide), only the lower-numbered cable keeps the edge, so that it is not counted twice.
    """
    i, k, b = special
    v = base[i, k, b]  # N_k . p, the same all along the line
    lo_k, up_k, t = b_lo[k, b], b_up[k, b], tol[b]
    # The line's outward normal is sign * N_i; slab k's half-plane with the same normal is its
    # upper one when N_i . N_k has that sign.
    same_up = G[i, k, b] * sign > 0
    strict = (k < i) & ~fixed[k, b]
    slack_up = np.where(strict & same_up, -t, t)
    slack_lo = np.where(strict & ~same_up, -t, t)
    ok = (v <= up_k + slack_up) & (v >= lo_k - slack_lo)
    s_lo[i, k, b] = np.where(ok, -np.inf, np.inf)
    s_hi[i, k, b] = np.where(ok, np.inf, -np.inf)


# --------------------------------------------------------------------------------------------
# Public functions


def null_space(W: ArrayLike, f: ArrayLike) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Minimum-norm solution and orthonormal null-space basis of ``W t = f``.

    Parameters
    ----------
    W : array_like, shape (..., n, m)
        Matrix with m >= n, e.g. the wrench matrix [-, m].
    f : array_like, shape (..., n)
        Right-hand side [N, N m].

    Returns
    -------
    t_p : ndarray, shape (..., m) [N]
        Minimum-norm solution (zero where W is rank-deficient).
    N : ndarray, shape (..., m, m - n)
        Orthonormal basis of the null space (zero where W is rank-deficient), from a
        Householder QR of W^T: a smooth function of W away from rank loss.
    full_rank : ndarray of bool, shape (...)
        False where W is rank-deficient (rank < n).
    """
    Wa = as_float_array("W", W)
    if Wa.ndim < 2:
        raise ValueError(f"W must have shape (..., n, m) with m >= n >= 1, got shape {Wa.shape}")
    m = Wa.shape[-1]
    zeros = np.zeros(m)
    Wb, fb, _, _, batch = _prepare(Wa, f, zeros, zeros)
    size, n, _ = Wb.shape
    t_p = np.zeros((size, m))
    N = np.zeros((size, m, m - n))
    ok = np.zeros(size, dtype=bool)
    for c in _chunks(size):
        qr = _qr(Wb[c].transpose(2, 1, 0).copy())
        tp, Nc = _solve(qr, m, fb[c].T[:, None], null=True)
        good = qr.rank_ok
        t_p[c] = np.where(good, tp[:, 0], 0.0).T
        N[c] = np.where(good, Nc, 0.0).transpose(2, 0, 1)
        ok[c] = good
    return t_p.reshape(*batch, m), N.reshape(*batch, m, m - n), ok.reshape(batch)


def feasible(W: ArrayLike, f: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> NDArray[np.bool_]:
    """Whether some forces ``lower <= t <= upper`` satisfy ``W t = f`` (wrench feasibility).

    Exact and vectorised for m = n, n + 1 and n + 2 (emptiness of the point, interval or polygon
    of feasible null-space coordinates); for m > n + 2 and for rank-deficient W it falls back
    to one ``scipy.optimize.linprog`` (HiGHS) feasibility problem per pose.

    Parameters
    ----------
    W : array_like, shape (..., n, m)
        Wrench matrix (or W diag(L/x_b) for the simplified analysis) [-, m], m >= n.
    f : array_like, shape (..., n)
        Wrench the cables must produce [N, N m].
    lower, upper : array_like, shape (..., m)
        Bounds on the cable forces [N], finite, ``lower <= upper``.

    Returns
    -------
    ndarray of bool, shape (...)
        True where such forces exist, the bounds being met to ``BOUND_RTOL`` times the largest
        |bound| of the pose.

    Examples
    --------
    >>> W = [[1.0, -1.0, 0.5]]
    >>> bool(feasible(W, [0.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]))
    True
    >>> bool(feasible(W, [9.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]))
    False
    """
    Wb, fb, lob, upb, batch = _prepare(W, f, lower, upper)
    size, n, m = Wb.shape
    out = np.zeros(size, dtype=bool)
    if m > n + 2:
        for j in range(size):
            out[j] = _linprog_feasible(Wb[j], fb[j], lob[j], upb[j])
        return out.reshape(batch)
    for c in _chunks(size):
        qr = _qr(Wb[c].transpose(2, 1, 0).copy())
        tp, N = _solve(qr, m, fb[c].T[:, None], null=True)
        tp = tp[:, 0]
        lo, up = lob[c].T, upb[c].T
        tol = BOUND_RTOL * np.maximum(np.abs(lo).max(axis=0), np.abs(up).max(axis=0))
        with np.errstate(invalid="ignore"):
            if m == n:
                ok = np.all((tp >= lo - tol) & (tp <= up + tol), axis=0)
            elif m == n + 1:
                ok = _interval(N[:, 0], lo - tp, up - tp, tol)[0]
            else:
                ok = _polygon(N, lo - tp, up - tp, tol, centroid=False)[0]
        out[c] = ok
        for j in np.flatnonzero(~qr.rank_ok):
            g = int(c.start + j)
            out[g] = _linprog_feasible(Wb[g], fb[g], lob[g], upb[g])
    return out.reshape(batch)


def _interval(
    a: FloatArray, b_lo: FloatArray, b_up: FloatArray, tol: FloatArray
) -> tuple[NDArray[np.bool_], FloatArray]:
    """Feasibility and midpoint of {x : b_lo <= a x <= b_up}, a (m, B): a 1-D null space."""
    fixed = np.abs(a) <= _NULL_ROW_ATOL
    a_safe = np.where(fixed, 1.0, a)
    r1, r2 = b_lo / a_safe, b_up / a_safe
    lo = np.where(fixed, -np.inf, np.minimum(r1, r2)).max(axis=0)
    hi = np.where(fixed, np.inf, np.maximum(r1, r2)).min(axis=0)
    fixed_ok = np.all(~fixed | ((b_lo <= tol) & (b_up >= -tol)), axis=0)
    scale = np.where(fixed, 0.0, np.abs(a)).max(axis=0)
    finite = np.isfinite(lo) & np.isfinite(hi)
    ok = fixed_ok & (~finite | ((hi - lo) * scale >= -tol))
    x = np.where(finite & ok, 0.5 * (np.where(finite, lo, 0) + np.where(finite, hi, 0)), 0.0)
    return ok, x


def _linprog_feasible(W: FloatArray, f: FloatArray, lo: FloatArray, up: FloatArray) -> bool:
    from scipy.optimize import linprog

    res = linprog(
        np.zeros(W.shape[1]), A_eq=W, b_eq=f, bounds=np.stack([lo, up], axis=1), method="highs"
    )
    return bool(res.status == 0)


def distribute(
    W: ArrayLike,
    f: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    method: str = "polygon",
) -> DistributionResult:
    """Cable forces ``t`` with ``W t = f`` and ``lower <= t <= upper``.

    Parameters
    ----------
    W : array_like, shape (..., n, m)
        Wrench matrix (or W diag(L/x_b) for the simplified analysis) [-, m], m >= n.
    f : array_like, shape (..., n)
        Wrench the cables must produce, ``-w_ext`` for the massless analysis [N, N m].
    lower, upper : array_like, shape (..., m)
        Bounds on the cable forces [N], finite, ``lower <= upper``.
    method : {"polygon", "closed-form", "improved-closed-form", "qp"}
        ``"polygon"`` (centroid of the feasible polygon) needs m = n + 2.

    Returns
    -------
    DistributionResult
        Tensions, success, status and, per pose, ``message(index)``. Failed poses get the
        closed-form solution clipped into the bounds, flagged ``success = False``.

    Examples
    --------
    >>> import numpy as np
    >>> W = np.array([[1.0, -1.0, 0.5]])
    >>> res = distribute(W, [0.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0], method="closed-form")
    >>> bool(res.success), np.allclose(W @ res.tensions, 0.0)
    (True, True)
    """
    check_choice("method", method, METHODS)
    Wb, fb, lob, upb, batch = _prepare(W, f, lower, upper)
    size, n, m = Wb.shape
    if method == "polygon" and m != n + 2:
        raise ValueError(
            f"method 'polygon' needs m = n + 2 cables, got m = {m} cables for n = {n} "
            "degrees of freedom; use 'closed-form', 'improved-closed-form' or 'qp'"
        )
    k = m - n
    out_t = np.zeros((size, m))
    out_status = np.zeros(size, dtype=np.int8)
    out_tp = np.zeros((size, m))
    out_N = np.zeros((size, m, k))
    out_lam = np.zeros((size, k))
    out_area = np.zeros(size) if method == "polygon" else None
    cable = np.full(size, -1, dtype=np.intp)
    value = np.zeros(size)
    bound = np.zeros(size)
    flag = np.zeros(size, dtype=np.intp)

    for c in _chunks(size):
        Wc = Wb[c]
        Wt = Wc.transpose(2, 1, 0).copy()  # (m, n, B): batch last
        fc, lo, up = fb[c].T, lob[c].T, upb[c].T
        mid = 0.5 * (lo + up)
        tol = BOUND_RTOL * np.maximum(np.abs(lo).max(axis=0), np.abs(up).max(axis=0))
        r_mid = fc - np.einsum("mnb,mb->nb", Wt, mid)
        qr = _qr(Wt)
        sols, N = _solve(qr, m, np.stack([fc, r_mid], axis=1), null=True)
        tp, closed = sols[:, 0], mid + sols[:, 1]
        rank_ok = qr.rank_ok
        status = np.where(rank_ok, 0, int(DistributionStatus.DEGENERATE)).astype(np.int8)

        if method == "polygon":
            with np.errstate(invalid="ignore"):
                feas, lam, area = _polygon(N, lo - tp, up - tp, tol, centroid=True)
            t = tp + np.einsum("mkb,kb->mb", N, lam)
            status[rank_ok & ~feas] = DistributionStatus.INFEASIBLE
            assert out_area is not None
            out_area[c] = np.where(rank_ok, area, 0.0)
        elif method == "closed-form":
            t = closed
        elif method == "improved-closed-form":
            t, flag[c] = _improved(Wc, fc, lo, up, tol, closed, rank_ok)
        else:
            t, qp_flag = _qp(Wc, fc, lo, up, tol, mid, rank_ok)
            status[rank_ok & (qp_flag != 1)] = DistributionStatus.SOLVER_FAILED
            flag[c] = qp_flag

        # Whatever the method, landing outside the bounds by more than tol is a failure.
        viol = np.maximum(lo - t, t - up)
        worst = np.argmax(np.where(np.isnan(viol), np.inf, viol), axis=0)
        cols = np.arange(t.shape[1])
        violated = (status == 0) & ~(viol[worst, cols] <= tol)
        status[violated] = DistributionStatus.BOUND_VIOLATED
        t_w, lo_w, up_w = t[worst, cols], lo[worst, cols], up[worst, cols]
        cable[c] = np.where(violated, worst, -1)
        value[c] = t_w
        bound[c] = np.where(t_w < lo_w, lo_w, up_w)

        failed = status != 0
        t = np.clip(np.where(failed, closed, t), lo, up)
        out_t[c] = t.T
        out_status[c] = status
        out_tp[c] = np.where(rank_ok, tp, 0.0).T
        out_N[c] = np.where(rank_ok, N, 0.0).transpose(2, 0, 1)
        out_lam[c] = np.where(rank_ok, np.einsum("mkb,mb->kb", N, t - tp), 0.0).T

    degenerate = np.flatnonzero(out_status == DistributionStatus.DEGENERATE)
    if degenerate.size:
        # Least-squares compromise through the pseudo-inverse, which survives rank loss.
        Wd = Wb[degenerate]
        mid = 0.5 * (lob[degenerate] + upb[degenerate])
        r = fb[degenerate] - np.einsum("bnm,bm->bn", Wd, mid)
        t = mid + np.einsum("bmn,bn->bm", np.linalg.pinv(Wd), r)
        out_t[degenerate] = np.clip(t, lob[degenerate], upb[degenerate])

    return DistributionResult(
        tensions=out_t.reshape(*batch, m),
        success=(out_status == 0).reshape(batch),
        status=out_status.reshape(batch),
        method=method,
        t_p=out_tp.reshape(*batch, m),
        N=out_N.reshape(*batch, m, k),
        lam=out_lam.reshape(*batch, k),
        area=None if out_area is None else out_area.reshape(batch),
        _cable=cable.reshape(batch),
        _value=value.reshape(batch),
        _bound=bound.reshape(batch),
        _flag=flag.reshape(batch),
    )


def _masked_closed_form(
    W: FloatArray, f: FloatArray, fixed: NDArray[np.bool_], t0: FloatArray
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Closed form for the free cables, fixed ones held at t0: W (B, n, m), others batch last.

    Returns t (m, B) = t0 + pinv(W_free) (f - W t0) and whether W_free has rank n (B,).
    """
    m = W.shape[2]
    r = f - np.einsum("bnm,mb->nb", W, t0)
    Wfree = W * ~fixed.T[:, None, :]
    qr = _qr(Wfree.transpose(2, 1, 0).copy())
    x, _ = _solve(qr, m, r[:, None], null=False)
    return t0 + x[:, 0], qr.rank_ok


def _improved(
    W: FloatArray,
    f: FloatArray,
    lo: FloatArray,
    up: FloatArray,
    tol: FloatArray,
    closed: FloatArray,
    rank_ok: NDArray[np.bool_],
) -> tuple[FloatArray, NDArray[np.intp]]:
    """Pott's improved closed form on a block (W (B, n, m), the rest batch last).

    Returns the tensions (m, B) and per pose the number of cables fixed at a bound, -1 where
    the remaining cables lost rank. A pose still violating a bound keeps its last iterate,
    which the caller reports as BOUND_VIOLATED.
    """
    m, B = lo.shape
    n = W.shape[1]
    t = closed.copy()
    fixed = np.zeros((m, B), dtype=bool)
    t_fix = np.zeros((m, B))
    nfix = np.zeros(B, dtype=np.intp)
    active = rank_ok.copy()
    for _ in range(m - n):
        viol = np.where(fixed, -np.inf, np.maximum(lo - t, t - up))
        worst = np.argmax(viol, axis=0)
        active &= viol[worst, np.arange(B)] > tol
        if not active.any():
            break
        a = np.flatnonzero(active)
        j = worst[a]
        fixed[j, a] = True
        t_fix[j, a] = np.where(t[j, a] < lo[j, a], lo[j, a], up[j, a])
        nfix[a] += 1
        t0 = np.where(fixed[:, a], t_fix[:, a], 0.5 * (lo[:, a] + up[:, a]))
        t_new, full = _masked_closed_form(W[a], f[:, a], fixed[:, a], t0)
        # Where the free cables lost rank, keep the (violating) previous iterate.
        t[:, a[full]] = t_new[:, full]
        nfix[a[~full]] = -1
        active[a[~full]] = False
    return t, nfix


def _qp(
    W: FloatArray,
    f: FloatArray,
    lo: FloatArray,
    up: FloatArray,
    tol: FloatArray,
    mid: FloatArray,
    rank_ok: NDArray[np.bool_],
) -> tuple[FloatArray, NDArray[np.intp]]:
    """min |t - mid|^2 s.t. W t = f, lo <= t <= up, one DAQP solve per pose, then polished.

    The polish redoes the closed form with the cables DAQP found at a bound held there, so
    that W t = f holds to rounding; it is kept only if it stays within the bounds.
    """
    import daqp

    m, B = lo.shape
    n = W.shape[1]
    t = np.array(mid, copy=True)
    flags = np.zeros(B, dtype=np.intp)
    H = np.eye(m)
    sense = np.concatenate([np.zeros(m), np.full(n, 5)]).astype(np.int32)
    at_lo = np.zeros((m, B), dtype=bool)
    at_up = np.zeros((m, B), dtype=bool)
    for j in np.flatnonzero(rank_ok):
        x, _, exitflag, info = daqp.solve(
            H,
            -mid[:, j],
            np.array(W[j]),  # DAQP needs writable buffers
            np.concatenate([up[:, j], f[:, j]]),
            np.concatenate([lo[:, j], f[:, j]]),
            sense,
        )
        flags[j] = exitflag
        if exitflag == 1:
            t[:, j] = x
            dual = info["lam"][:m]
            at_lo[:, j] = dual < 0
            at_up[:, j] = dual > 0
    solved = flags == 1
    if solved.any():
        s = np.flatnonzero(solved)
        fixed = at_lo[:, s] | at_up[:, s]
        t0 = np.where(at_lo[:, s], lo[:, s], np.where(at_up[:, s], up[:, s], mid[:, s]))
        t_pol, full = _masked_closed_form(W[s], f[:, s], fixed, t0)
        inside = np.all((t_pol >= lo[:, s] - tol[s]) & (t_pol <= up[:, s] + tol[s]), axis=0)
        keep = full & inside
        t[:, s[keep]] = t_pol[:, keep]
    return t, flags
