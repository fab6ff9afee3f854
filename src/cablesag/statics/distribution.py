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
import functools
import itertools
import math
import operator
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cablesag._sizes import check_distribution
from cablesag._validation import FloatArray, as_float_array, check_choice, require_shape

__all__ = [
    "FEASIBLE_RTOL",
    "METHODS",
    "BatchNullSpace",
    "DistributionResult",
    "DistributionStatus",
    "Feasibility",
    "batch_feasible",
    "batch_null_space",
    "distribute",
    "feasible",
    "null_space",
]

METHODS = ("polygon", "closed-form", "improved-closed-form", "qp")

# Poses are processed in blocks of this many, batch axis last; the polygon's (2, m, m, B) work
# arrays in smaller blocks, so that they stay in cache.
_CHUNK = 2048
_POLY_CHUNK = 512
# Up to this many poses, the polygon is built pose by pose in plain floats.
_FLOAT_POSES = 4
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
# Relative slack of the feasibility test (bounds of 5000 N: 5e-6 N).
FEASIBLE_RTOL = 1e-9
# Entries of A_B^-1 A_N above this mean the first n columns are nearly dependent at that pose:
# its null space is recomputed from an SVD.
_PIVOT_LIMIT = 1e8
# Elimination without pivoting is kept where every pivot is at least this share of the largest
# entry of its column (multipliers <= 100); other poses get a pivoted LU.
_PIVOT_RTOL = 1e-2
# Relative singular value below which the matrix of the feasibility test counts as
# rank-deficient.
_SVD_RANK_RTOL = 1e-12


class DistributionStatus(enum.IntEnum):
    """Outcome of a tension distribution, one per pose."""

    SUCCESS = 0
    INFEASIBLE = 1  # no tensions within the bounds balance the wrench
    BOUND_VIOLATED = 2  # the closed form (or its improved variant) left a bound violated
    SOLVER_FAILED = 3  # the QP solver did not report an optimum
    DEGENERATE = 4  # W is rank-deficient


_INFEASIBLE = int(DistributionStatus.INFEASIBLE)
_BOUND_VIOLATED = int(DistributionStatus.BOUND_VIOLATED)
_SOLVER_FAILED = int(DistributionStatus.SOLVER_FAILED)
_DEGENERATE = int(DistributionStatus.DEGENERATE)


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
        what = (
            f"{self.method}: bound violated, cable index {cable} is at {value:.9g}, {side} "
            f"bound {bound:.9g}"
        )
        if flag > 0:
            return f"{what}; after fixing {flag} cable(s) at their bounds fewer than n remain"
        if flag < 0:
            return f"{what}; the wrench matrix of the cables left free is rank-deficient"
        return what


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
    for name, arr in (("lower", lo), ("upper", up)):
        if arr.ndim and arr.shape[-1] != 1:  # scalars and trailing 1 broadcast over cables
            require_shape(name, arr, (m,), what=f"m = {m} cables, from W")
    shapes = {Wa.shape[:-2], fa.shape[:-1], lo.shape[:-1], up.shape[:-1]}
    try:
        batch = shapes.pop() if len(shapes) == 1 else np.broadcast_shapes(*shapes)
    except ValueError as exc:
        raise ValueError(
            f"batch shapes do not broadcast together: W {Wa.shape}, f {fa.shape}, "
            f"lower {lo.shape}, upper {up.shape}"
        ) from exc
    size = math.prod(batch)
    check_distribution(size, m)  # before the batch is broadcast and its bases allocated
    Wb = np.broadcast_to(Wa, (*batch, n, m)).reshape(size, n, m)
    fb = np.broadcast_to(fa, (*batch, n)).reshape(size, n)
    lob = np.broadcast_to(lo[..., None] if lo.ndim == 0 else lo, (*batch, m)).reshape(size, m)
    upb = np.broadcast_to(up[..., None] if up.ndim == 0 else up, (*batch, m)).reshape(size, m)
    bad = lob > upb
    if bad.any():
        j, i = np.argwhere(bad)[0]
        where = (*np.unravel_index(j, batch), i) if batch else (i,)
        shown = int(where[0]) if len(where) == 1 else tuple(int(x) for x in where)
        raise ValueError(
            f"lower must be <= upper [N], got lower {float(lob[j, i])!r} > upper "
            f"{float(upb[j, i])!r} (at index {shown})"
        )
    return Wb, fb, lob, upb, batch


def _chunks(size: int) -> list[slice]:
    return [slice(s, min(s + _CHUNK, size)) for s in range(0, size, _CHUNK)]


# --------------------------------------------------------------------------------------------
# Batched Householder QR of W^T, batch axis last: (m, n, B)


@dataclass
class _QR:
    """W^T = Q R for a block of poses: Q as Householder reflectors ``v`` or explicit ``Q``."""

    R: FloatArray  # (n, n, B) upper triangular; (B, n, n) when Q is explicit
    rank_ok: NDArray[np.bool_]  # (B,)
    v: list[FloatArray] = field(default_factory=list)  # v[k]: (m - k, B), unit vectors
    Q: FloatArray | None = None  # (B, m, m), from LAPACK for small blocks


# Below this many poses LAPACK's QR, one pose at a time, beats the vectorised Householder loop.
# Both use the same reflector signs, so they give the same Q to rounding.
_SMALL = 16


def _factor(W: FloatArray) -> _QR:
    """QR of W^T for a block W (B, n, m)."""
    B, n, m = W.shape
    if B >= _SMALL:
        return _qr(W.transpose(2, 1, 0).copy())
    Q = np.empty((B, m, m))
    R = np.empty((B, n, n))
    for j in range(B):
        Q[j], qr = _lapack_qr(W[j])
        R[j] = qr[:n]  # only the upper triangle is ever read
    diag = np.abs(np.diagonal(R, axis1=1, axis2=2))
    rank_ok = np.all(diag > RANK_RTOL * np.sqrt(np.einsum("bnm,bnm->bn", W, W)), axis=1)
    return _QR(R=R, rank_ok=rank_ok, Q=Q)


def _lapack_qr(W: FloatArray) -> tuple[FloatArray, FloatArray]:
    """W^T = Q R for one W (n, m) by LAPACK: Q (m, m) and R (m, n) in the upper triangle of
    its first n rows (the reflectors below it)."""
    from scipy.linalg import lapack

    n, m = W.shape
    qr, tau, _, _ = lapack.dgeqrf(W.T)
    full = np.zeros((m, m))
    full[:, :n] = qr
    Q, _, _ = lapack.dorgqr(full, tau)
    return Q, qr


def _qr(Wt: FloatArray) -> _QR:
    """Householder QR of a block ``Wt`` (m, n, B), which is overwritten."""
    _, n, B = Wt.shape
    row_norm = np.sqrt(np.einsum("mnb,mnb->nb", Wt, Wt))  # norms of the rows of W
    vs: list[FloatArray] = []
    diag = np.empty((n, B))
    with np.errstate(invalid="ignore", divide="ignore"):
        for k in range(n):
            x = Wt[k:, k]
            norm = np.sqrt(np.einsum("ib,ib->b", x, x))
            alpha = -np.copysign(norm, x[0])
            # |x - alpha e1|^2 = 2 norm (norm + |x0|); a zero column gives v = 0 (H = I).
            scale = np.sqrt(2.0 * norm * (norm + np.abs(x[0])))
            v = x / np.where(scale > 0, scale, 1.0)
            v[0] -= alpha / np.where(scale > 0, scale, 1.0)
            if k + 1 < n:
                rest = Wt[k:, k + 1 :]
                proj = np.einsum("ib,ijb->jb", v, rest)
                proj *= 2.0
                rest -= v[:, None, :] * proj[None]
            diag[k] = alpha
            vs.append(v)
    R = Wt[:n]
    R[np.arange(n), np.arange(n)] = diag
    rank_ok = np.all(np.abs(diag) > RANK_RTOL * row_norm, axis=0)
    return _QR(R=R, rank_ok=rank_ok, v=vs)


def _solve(qr: _QR, m: int, rhs: FloatArray, *, null: bool) -> tuple[FloatArray, FloatArray]:
    """Minimum-norm solutions of W t = rhs for rhs (n, p, B), and the null basis (m, m - n, B).

    t = Q [R^-T rhs; 0]: both come out of one pass of Q over the block [R^-T rhs, 0; 0, I].
    Rank-deficient poses give zeros, which callers mask.
    """
    n, p, B = rhs.shape
    k = m - n if null else 0
    X = np.zeros((m, p + k, B))
    if qr.Q is not None:
        # Forward substitution with R^T, pose by pose in plain floats: cheaper than numpy calls
        # on 6 x 6 systems, and LAPACK's trtrs would wake OpenBLAS threads (milliseconds on a
        # busy machine).
        for pose in np.flatnonzero(qr.rank_ok).tolist():
            Rt = list(zip(*qr.R[pose].tolist(), strict=True))
            for c, col in enumerate(rhs[:, :, pose].T.tolist()):
                X[:n, c, pose] = _solve_lower(Rt, col)
    else:
        R = qr.R
        with np.errstate(divide="ignore", invalid="ignore"):
            for i in range(n):  # forward substitution with R^T, vectorised over the batch
                acc = rhs[i] - np.einsum("jb,jpb->pb", R[:i, i], X[:i, :p]) if i else rhs[0]
                X[i, :p] = acc / R[i, i]
    if qr.Q is None and not qr.rank_ok.all():
        X[:n, :p] = np.where(qr.rank_ok, X[:n, :p], 0.0)  # keep inf and NaN out of Q
    if qr.Q is not None:
        # einsum, not matmul: no BLAS threads to wake for these tiny products.
        sol = np.einsum("bmn,npb->mpb", qr.Q[:, :, :n], X[:n, :p])
        return sol, qr.Q[:, :, n : n + k].transpose(1, 2, 0)
    for j in range(k):
        X[n + j, p + j] = 1.0
    for i in range(len(qr.v) - 1, -1, -1):  # apply Q = H_0 ... H_{n-1}
        v = qr.v[i]
        sub = X[i:]
        proj = np.einsum("ib,ipb->pb", v, sub)
        proj *= 2.0
        sub -= v[:, None, :] * proj[None]
    return X[:, :p], X[:, p:]


def _solve_lower(Rt: list[tuple[float, ...]], rhs: list[float]) -> list[float]:
    """y with R^T y = rhs by forward substitution in plain floats (``Rt[i]``: column i of R;
    only its first i + 1 entries are read)."""
    y: list[float] = []
    for i, Ri in enumerate(Rt):
        acc = 0.0
        for r, ya in zip(Ri, y, strict=False):  # the first i entries
            acc += r * ya
        y.append((rhs[i] - acc) / Ri[i])
    return y


def _dot(a: list[float], b: list[float]) -> float:
    """sum a_i b_i over the shorter of the two, correctly rounded."""
    return math.fsum(map(operator.mul, a, b))


def _minus(a: list[float], b: list[float]) -> list[float]:
    return list(map(operator.sub, a, b))


def _polygon_floats(
    Wb: FloatArray, fb: FloatArray, lob: FloatArray, upb: FloatArray, batch: tuple[int, ...]
) -> DistributionResult | None:
    """The polygon method of `_distribute` on a few poses, pose by pose in plain floats.

    The same steps (LAPACK's QR, t_p and the closed form through R^T, the polygon's centroid,
    the bound check, the clipped closed form where it fails), without the hundred numpy calls
    on arrays of a few numbers that cost more than the arithmetic. None where a pose needs the
    vectorised path: W rank-deficient, a fixed or two parallel null-space rows.
    """
    n, m = Wb.shape[1:]
    rows = zip(Wb, *(a.tolist() for a in (Wb, fb, lob, upb)), strict=True)
    reals: list[list[float]] = []  # per pose: t, t_p, N, lam, area, value, bound
    codes: list[tuple[int, int]] = []  # per pose: status, cable
    for Wj, W, f, lo, up in rows:
        Qa, qr = _lapack_qr(Wj)
        Q, R = Qa.tolist(), qr[:n].tolist()
        # rank n: as in _factor, every |R_ii| above RANK_RTOL times the norm of row i of W
        if not all(abs(R[i][i]) > RANK_RTOL * math.sqrt(_dot(Wi, Wi)) for i, Wi in enumerate(W)):
            return None
        tol = BOUND_RTOL * max(max(map(abs, lo)), max(map(abs, up)))
        Rt = list(zip(*R, strict=True))
        y_p = _solve_lower(Rt, f)
        tp = [_dot(Qj, y_p) for Qj in Q]  # (the first n columns of Q)
        N = [Qj[n:] for Qj in Q]
        poly = _polygon_one(N, _minus(lo, tp), _minus(up, tp), tol)
        if poly is None:
            return None
        feas, (l0, l1), area = poly
        t = [a + (Nj[0] * l0 + Nj[1] * l1) for a, Nj in zip(tp, N, strict=True)]
        status = 0 if feas else _INFEASIBLE
        cable, value, bound = -1, 0.0, 0.0
        if feas:  # landing outside the bounds by more than tol is a failure
            viol = [max(a - x, x - b) for a, x, b in zip(lo, t, up, strict=True)]
            worst = max(range(m), key=viol.__getitem__)
            if not viol[worst] <= tol:
                status, cable, value = _BOUND_VIOLATED, worst, t[worst]
                bound = lo[worst] if value < lo[worst] else up[worst]
        if status:  # the closed form, clipped into the bounds
            mid = [0.5 * (a + b) for a, b in zip(lo, up, strict=True)]
            y_c = _solve_lower(Rt, [fi - _dot(Wi, mid) for fi, Wi in zip(f, W, strict=True)])
            closed = [c + _dot(Qj, y_c) for Qj, c in zip(Q, mid, strict=True)]
            t = [min(max(x, a), b) for x, a, b in zip(closed, lo, up, strict=True)]
        moved = _minus(t, tp)
        lam = [_dot([Nj[i] for Nj in N], moved) for i in range(2)]
        reals.append([*t, *tp, *(x for Nj in N for x in Nj), *lam, area, value, bound])
        codes.append((status, cable))
    # one array per type, viewed as the fields
    flat = np.array(reals)
    status_a, cable_a = np.array(codes, dtype=np.intp).T
    t_a, tp_a, N_a, rest = flat[:, :m], flat[:, m : 2 * m], flat[:, 2 * m : 4 * m], flat[:, 4 * m :]
    return DistributionResult(
        tensions=t_a.reshape(*batch, m),
        success=(status_a == 0).reshape(batch),
        status=status_a.astype(np.int8).reshape(batch),
        method="polygon",
        t_p=tp_a.reshape(*batch, m),
        N=N_a.reshape(*batch, m, 2),
        lam=rest[:, :2].reshape(*batch, 2),
        area=rest[:, 2].reshape(batch),
        _cable=cable_a.reshape(batch),
        _value=rest[:, 3].reshape(batch),
        _bound=rest[:, 4].reshape(batch),
        _flag=np.zeros(batch, dtype=np.intp),
    )


# --------------------------------------------------------------------------------------------
# The feasible polygon, batch axis last


def _sanitise(
    tp: FloatArray, N: FloatArray, rank_ok: NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray]:
    """Finite stand-ins (t_p = 0, N = the first unit vectors) where W is rank-deficient, so
    that the vectorised code meets no inf or NaN; those poses are reported DEGENERATE."""
    if rank_ok.all():
        return tp, N
    bad = ~rank_ok
    tp = np.where(bad, 0.0, tp)
    N = np.where(bad, np.eye(N.shape[0], N.shape[1])[:, :, None], N)
    return tp, N


def _polygon(
    N: FloatArray, b_lo: FloatArray, b_up: FloatArray, tol: FloatArray
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """:func:`_polygon_block` over sub-blocks of ``_POLY_CHUNK`` poses."""
    B = N.shape[-1]
    if B <= _FLOAT_POSES:
        rows, lows, ups, tols = N.transpose(2, 0, 1).tolist(), b_lo.T.tolist(), b_up.T.tolist(), tol
        poses = [_polygon_one(*args) for args in zip(rows, lows, ups, tols.tolist(), strict=True)]
        if all(p is not None for p in poses):
            feas_l, lam_l, area_l = zip(*poses, strict=True)
            return np.array(feas_l), np.array(lam_l).T, np.array(area_l)
    if B <= _POLY_CHUNK:
        return _polygon_block(N, b_lo, b_up, tol)
    feas = np.empty(B, dtype=bool)
    lam = np.empty((2, B))
    area = np.empty(B)
    for s in range(0, B, _POLY_CHUNK):
        c = slice(s, s + _POLY_CHUNK)
        feas[c], lam[:, c], area[c] = _polygon_block(N[..., c], b_lo[:, c], b_up[:, c], tol[c])
    return feas, lam, area


def _polygon_block(
    N: FloatArray, b_lo: FloatArray, b_up: FloatArray, tol: FloatArray
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """Emptiness test, centroid and area of {lam : b_lo <= N lam <= b_up}.

    ``N`` (m, 2, B), ``b_lo``/``b_up`` (m, B), ``tol`` (B,) [N]. Each of the 2m boundary lines
    is cut by the other slabs into one interval (an edge of the polygon, possibly empty), so the
    polygon is known from its edges without ordering its vertices. Returns feasible (B,),
    centroid (2, B) and area (B,).
    """
    m, _, B = N.shape
    nrm = np.hypot(N[:, 0], N[:, 1])
    fixed = nrm <= _NULL_ROW_ATOL  # a cable whose force the null space cannot change
    fixed_ok = np.ones(B, dtype=bool)
    if fixed.any():
        N, b_lo, b_up, nrm, fixed_ok = _replace_fixed(N, b_lo, b_up, nrm, fixed, tol)
    inv = 1.0 / nrm
    ux, uy = N[:, 0] * inv, N[:, 1] * inv  # unit normals
    U = np.stack([ux, uy], axis=1)
    D = np.stack([-uy, ux], axis=1)  # d_i = rot90(u_i), the direction of line i
    # Slab i in unit form: lo_i <= u_i . lam <= up_i. Its upper line is p = up_i u_i + s d_i;
    # the lower line is the same with lo_i.
    offs = np.stack([b_up * inv, b_lo * inv])  # (2, m, B): [upper, lower]
    half = 0.5 * (offs[0] - offs[1])
    mid = 0.5 * (offs[0] + offs[1])
    tol_k = tol * inv  # (m, B), the tolerance in the unit form of slab k
    # Axis order (k, i, B): slab k cutting line i. C = u_k . d_i (a sine), G = u_k . u_i.
    C = np.einsum("kcb,icb->kib", U, D)
    G = np.einsum("kcb,icb->kib", U, U)
    eye = _eye3(m)
    with np.errstate(divide="ignore", invalid="ignore"):
        invC = np.divide(1.0, C, out=C)
        reach = np.abs(invC)
        parallel = reach >= 1.0 / _PARALLEL_RTOL
        parallel &= ~eye  # a slab never cuts its own lines
        reach *= half[:, None]
        # Line i meets slab k for s in (mid_k - G q_i) / C +- reach.
        G_C = G * invC
        start = mid[:, None] * invC
        start -= reach
        s_lo = start[None] - G_C[None] * offs[:, None]
        reach *= 2.0
        s_hi = s_lo + reach[None]
    np.copyto(s_lo, -np.inf, where=eye)
    np.copyto(s_hi, np.inf, where=eye)
    if parallel.any():
        _parallel_cuts(np.nonzero(parallel), G, offs, mid, half, tol_k, s_lo, s_hi)
    lo = s_lo.max(axis=1)  # (2, m, B): end points of the edge on each line
    hi = s_hi.min(axis=1)
    length = hi - lo  # [N]: negative where the line misses the polygon
    touch = length >= -tol
    feas = touch.any(axis=(0, 1)) & fixed_ok

    # Area and centroid from the edges alone: with r any point, edge j (length L_j, midpoint
    # M_j, distance h_j from r to its line) and r span a triangle of area L_j h_j / 2 and
    # centroid (r + 2 M_j) / 3 (r is taken near the polygon against cancellation).
    with np.errstate(invalid="ignore"):
        s_mid = np.where(touch, 0.5 * (lo + hi), 0.0)
    q = np.where(touch, offs, 0.0)
    M = q[:, :, None] * U + s_mid[:, :, None] * D  # (side, i, xy, B): edge midpoints
    r = M.sum(axis=(0, 1)) / np.maximum(touch.sum(axis=(0, 1)), 1)  # (xy, B)
    M -= r
    h = q - (r * U).sum(axis=1)
    h[1] *= -1.0  # the lower line's outward normal is -u
    seg = np.where(length > 0, length, 0.0)
    wt = seg * h
    area2 = wt.sum(axis=(0, 1))
    perim = seg.sum(axis=(0, 1))
    good = area2 > _AREA_RTOL * perim * perim
    # Degenerate polygon (a segment or a point): the mean of its edges weighted by length, or
    # the mean of the touching points; both lie in the polygon.
    wt = np.where(good, wt, seg)
    norm = np.where(good, 1.5 * area2, perim)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = r + np.where(norm > 0, (wt[:, :, None] * M).sum(axis=(0, 1)) / norm, 0.0)
    area = np.where(good & feas, 0.5 * area2, 0.0)
    return feas, lam, area


def _polygon_one(
    N: list[list[float]], b_lo: list[float], b_up: list[float], tol: float
) -> tuple[bool, list[float], float] | None:
    """`_polygon_block` of one pose in plain floats: a numpy call costs more than the
    arithmetic of one polygon. The same steps in the same order; None (the caller then
    uses the block) where a null-space row is fixed or two rows are parallel (rare).
    """
    ux, uy, up, lo = [], [], [], []
    for (n0, n1), bl, bu in zip(N, b_lo, b_up, strict=True):
        nrm = math.hypot(n0, n1)
        if nrm <= _NULL_ROW_ATOL:
            return None
        inv = 1.0 / nrm
        ux.append(n0 * inv)
        uy.append(n1 * inv)
        up.append(bu * inv)
        lo.append(bl * inv)
    half = [0.5 * (a - b) for a, b in zip(up, lo, strict=True)]
    mid = [0.5 * (a + b) for a, b in zip(up, lo, strict=True)]
    # Every row pair the block calls parallel (|1/c| >= 1/_PARALLEL_RTOL), and a hair more.
    near = _PARALLEL_RTOL * (1.0 + 1e-9)
    slabs = list(zip(ux, uy, half, mid, strict=True))
    edges = []  # (cable, offset, sign of the outward normal, end points) of each boundary line
    for i, (uxi, uyi, q_u, q_l) in enumerate(zip(ux, uy, up, lo, strict=True)):
        lo_u = lo_l = -math.inf  # [upper line, lower line]
        hi_u = hi_l = math.inf
        for uxk, uyk, half_k, mid_k in slabs[:i] + slabs[i + 1 :]:
            c = uyk * uxi - uxk * uyi  # u_k . d_i, d_i = (-uy_i, ux_i) the direction of line i
            if -near <= c <= near:
                return None
            inv_c = 1.0 / c
            reach = abs(inv_c) * half_k
            g_c = (uxk * uxi + uyk * uyi) * inv_c
            start = mid_k * inv_c - reach
            reach *= 2.0
            s = start - g_c * q_u
            if s > lo_u:
                lo_u = s
            s += reach
            if s < hi_u:
                hi_u = s
            s = start - g_c * q_l
            if s > lo_l:
                lo_l = s
            s += reach
            if s < hi_l:
                hi_l = s
        edges.append((i, q_u, 1.0, lo_u, hi_u))
        edges.append((i, q_l, -1.0, lo_l, hi_l))
    touching = [e for e in edges if e[4] - e[3] >= -tol]
    if not touching:
        return False, [0.0, 0.0], 0.0
    # Edge midpoints, the reference point r (their mean), then the triangles (r, edge j).
    mids = []
    for i, q, _, s_lo, s_hi in touching:
        s = 0.5 * (s_lo + s_hi)
        mids.append((q * ux[i] - s * uy[i], q * uy[i] + s * ux[i]))
    rx = sum(p[0] for p in mids) / len(mids)
    ry = sum(p[1] for p in mids) / len(mids)
    area2 = perim = wx = wy = sx = sy = 0.0
    for (i, q, sign, s_lo, s_hi), (mx, my) in zip(touching, mids, strict=True):
        seg = s_hi - s_lo
        if not seg > 0:
            continue
        wt = seg * sign * (q - (rx * ux[i] + ry * uy[i]))
        area2 += wt
        perim += seg
        wx += wt * (mx - rx)
        wy += wt * (my - ry)
        sx += seg * (mx - rx)
        sy += seg * (my - ry)
    if area2 > _AREA_RTOL * perim * perim:
        norm = 1.5 * area2
        return True, [rx + wx / norm, ry + wy / norm], 0.5 * area2
    # a segment or a point: the mean of its edges weighted by length, or the touching points
    if perim > 0:
        return True, [rx + sx / perim, ry + sy / perim], 0.0
    return True, [rx, ry], 0.0


@functools.cache
def _eye3(m: int) -> NDArray[np.bool_]:
    """Identity mask (m, m, 1), to mark a slab against its own lines."""
    return np.eye(m, dtype=bool)[:, :, None]


def _replace_fixed(
    N: FloatArray,
    b_lo: FloatArray,
    b_up: FloatArray,
    nrm: FloatArray,
    fixed: NDArray[np.bool_],
    tol: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """Cables whose force is fixed by W alone: check their bounds, then stand in a copy of
    another slab of the same pose (a coincident slab changes nothing in the polygon)."""
    fixed_ok = np.all(~fixed | ((b_lo <= tol) & (b_up >= -tol)), axis=0)
    N, b_lo, b_up, nrm = N.copy(), b_lo.copy(), b_up.copy(), nrm.copy()
    donor = np.argmax(~fixed, axis=0)  # first free cable of each pose
    i, b = np.nonzero(fixed)
    j = donor[b]
    N[i, :, b] = N[j, :, b]
    b_lo[i, b], b_up[i, b], nrm[i, b] = b_lo[j, b], b_up[j, b], nrm[j, b]
    return N, b_lo, b_up, nrm, fixed_ok


def _parallel_cuts(
    special: tuple[NDArray[np.intp], ...],
    G: FloatArray,
    offs: FloatArray,
    mid: FloatArray,
    half: FloatArray,
    tol_k: FloatArray,
    s_lo: FloatArray,
    s_hi: FloatArray,
) -> None:
    """Cut line i by a parallel slab k: all of it or none, in place (rare).

    When the line lies on a boundary of slab k with the same outward side (the two half-planes
    coincide), only the lower-numbered cable keeps the edge, so that it is not counted twice.
    """
    k, i, b = special
    g = G[k, i, b]  # +-1: u_k = g u_i
    for side, sign in ((0, 1.0), (1, -1.0)):
        v = g * offs[side, i, b]  # u_k . p, the same all along the line
        dist = np.abs(v - mid[k, b])  # distance from slab k's middle
        room = half[k, b] - dist  # >= 0: inside slab k
        # The line's outward normal is sign * u_i = sign * g * u_k: it coincides with the
        # boundary of k on the side v - mid_k points to, which then has the same normal.
        same_side = (v - mid[k, b]) * sign * g > 0
        strict = (k < i) & same_side
        ok = room >= np.where(strict, tol_k[k, b], -tol_k[k, b])
        s_lo[side, k, i, b] = np.where(ok, -np.inf, np.inf)
        s_hi[side, k, i, b] = np.where(ok, np.inf, -np.inf)


# --------------------------------------------------------------------------------------------
# The exact feasibility test, batch axis last
#
# For a pose with matrix A (n x m, rank n) and right-hand side f, {t : A t = f, lo <= t <= hi}
# is non-empty if and only if, for every elementary vector r of the row space of A (minimal
# support, Rockafellar 1969), |r . (t_p - mid)| <= |r| . half, with mid and half the middle
# and half-width of the bounds and t_p any particular solution. The elementary vectors are the
# linear dependencies of k + 1 rows of the null-space basis N (k = m - n <= 2): for k = 2 the
# triple (i, j, l) gives r = (D_jl, -D_il, D_ij), D the 2 x 2 minors of N. The same numbers
# give the Chebyshev margin in closed form (docs/tension-distribution.md).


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


@dataclass(frozen=True, eq=False)
class BatchNullSpace:
    """Null space and particular solutions of ``A t = f`` for a batch, batch axis last.

    Attributes
    ----------
    N : ndarray, shape (k, m, B)
        k = m - n null-space vectors per pose (cables on axis 1), not orthonormal.
    T : ndarray, shape (v, m, B) [N]
        Particular solutions, one per right-hand side.
    singular : ndarray of bool, shape (B,)
        ``A`` has rank < n (to 1e-12 relative): ``N`` and ``T`` mean nothing there.
    """

    N: FloatArray
    T: FloatArray
    singular: NDArray[np.bool_]


def batch_null_space(A: FloatArray, f: FloatArray) -> BatchNullSpace:
    """Null space and particular solutions of ``A t = f`` for a batch, batch axis last.

    With the first n columns as basis, ``N = [-A_B^-1 A_N; I]`` and ``t_p = [A_B^-1 f; 0]``:
    by elimination without pivoting where that is safe, a pivoted LU elsewhere, and an SVD
    where the basis is nearly singular. No input checks: this is the hot path of
    :func:`feasible` and of the workspace sweeps.

    Parameters
    ----------
    A : ndarray, shape (n, m, B)
        Matrices, e.g. wrench matrices [-, m], m >= n; contiguous for speed.
    f : ndarray, shape (n, v, B)
        v right-hand sides per matrix [N, N m].

    Returns
    -------
    BatchNullSpace
    """
    rows, m, n = A.shape
    k = m - rows
    v = f.shape[1]
    if n < _SMALL:
        # A few poses: one LAPACK solve costs less than the elimination's numpy calls.
        X = np.zeros((rows, k + v, n))
        redo = np.ones(n, dtype=bool)
    else:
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
            # A (nearly) singular basis can still give a moderate solution (dependent rows make
            # every column consistent): |det| against Hadamard's bound sends those to the SVD.
            basis = Ai[:, :, :rows]
            bound = np.prod(np.sqrt(np.einsum("pij,pij->pj", basis, basis)), axis=1)
            svd |= ~(np.abs(np.linalg.det(basis)) > _SVD_RANK_RTOL * bound)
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
        singular[sub] = ~(S[:, -1] > _SVD_RANK_RTOL * S[:, 0])
        S_safe = np.where(S > 0, S, 1.0)
        coeff = np.einsum("nji,njv->niv", U, fi[svd]) / S_safe[:, :, None]
        T[:, :, sub] = np.einsum("nim,niv->vmn", Vt[:, :rows, :], coeff)
        N[:, :, sub] = Vt[:, rows:, :].transpose(1, 2, 0)
    return BatchNullSpace(N=N, T=T, singular=singular)


@functools.cache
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
class Feasibility:
    """Feasibility of a batch of poses for one set of bounds and every right-hand side.

    Attributes
    ----------
    feasible : ndarray of bool, shape (B,)
        Feasible for every right-hand side.
    margin : ndarray, shape (B,) or None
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
    inner = half * (1.0 - 1e3 * FEASIBLE_RTOL)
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


def batch_feasible(
    basis: BatchNullSpace,
    lower: FloatArray,
    upper: FloatArray,
    *,
    margin: bool = False,
    excluded: NDArray[np.bool_] | None = None,
) -> Feasibility:
    """Is ``{t : A t = f, lower <= t <= upper}`` non-empty, for every right-hand side?

    The elementary-vector test (exact, m - n <= 2), batch axis last, no input checks. One
    `batch_null_space` serves any number of bound sets.

    Parameters
    ----------
    basis : BatchNullSpace
        From `batch_null_space`.
    lower, upper : ndarray, shape (m, 1) or (m, B)
        Bounds on the unknowns [N]. Lower above upper makes the pose infeasible (its margin
        is then still defined, and negative).
    margin : bool
        Also return the Chebyshev margin [N].
    excluded : ndarray of bool, shape (B,), optional
        Poses to report infeasible, margin -inf, whatever the numbers (e.g.
        ``basis.singular``, or vertical cables).

    Returns
    -------
    Feasibility
    """
    N, T = basis.N, basis.T
    n = T.shape[2]
    if not margin and n > 0:
        # Most poses inside the workspace are settled by one explicit solution; the full
        # test runs on the others only.
        mid = 0.5 * (lower + upper)
        half = 0.5 * (upper - lower)
        sure = _certified(N, T, mid, half)
        rest = np.flatnonzero(~sure)
        ok = sure
        if rest.size:

            def cols(a: FloatArray) -> FloatArray:
                return a if a.shape[-1] == 1 else a[..., rest]

            sub = _elementary_test(
                N[:, :, rest], T[:, :, rest], cols(lower), cols(upper), margin=False
            )
            ok[rest] = sub.feasible
        if excluded is not None:
            ok &= ~excluded
        return Feasibility(feasible=ok, margin=None)
    out = _elementary_test(N, T, lower, upper, margin=margin)
    ok, worst = out.feasible, out.margin
    if excluded is not None:
        ok &= ~excluded
        if worst is not None:
            worst[excluded] = -np.inf
    return Feasibility(feasible=ok, margin=worst)


def _elementary_test(
    N: FloatArray, T: FloatArray, lower: FloatArray, upper: FloatArray, *, margin: bool
) -> Feasibility:
    """The elementary-vector test (and margin) on every pose."""
    n = T.shape[2]
    idx, coef = _coefficients(N)
    mid = 0.5 * (lower + upper)
    half = 0.5 * (upper - lower)  # (m, 1) or (m, n): gathered per circuit, never broadcast
    absc = [np.abs(c) for c in coef]
    cap = absc[0] * half[idx[0]]
    for i, a in zip(idx[1:], absc[1:], strict=True):
        cap += a * half[i]
    # slack >= -rtol (cap + s)  <=>  s <= cap (1 + rtol) / (1 - rtol)
    limit = cap * ((1.0 + FEASIBLE_RTOL) / (1.0 - FEASIBLE_RTOL))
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
    return Feasibility(feasible=feasible, margin=worst)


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
        qr = _factor(Wb[c])
        tp, Nc = _solve(qr, m, fb[c].T[:, None], null=True)
        good = qr.rank_ok
        t_p[c] = np.where(good, tp[:, 0], 0.0).T
        N[c] = np.where(good, Nc, 0.0).transpose(2, 0, 1)
        ok[c] = good
    return t_p.reshape(*batch, m), N.reshape(*batch, m, m - n), ok.reshape(batch)


def feasible(
    W: ArrayLike, f: ArrayLike, lower: ArrayLike, upper: ArrayLike, *, margin: bool = False
) -> NDArray[np.bool_] | tuple[NDArray[np.bool_], FloatArray]:
    """Whether some forces ``lower <= t <= upper`` satisfy ``W t = f`` (wrench feasibility).

    Exact and vectorised for m = n, n + 1 and n + 2: the elementary-vector test of
    `batch_feasible` on the null space of W (see ``docs/tension-distribution.md``). For
    m > n + 2 and for rank-deficient W it falls back to one ``scipy.optimize.linprog`` (HiGHS)
    problem per pose.

    Parameters
    ----------
    W : array_like, shape (..., n, m)
        Wrench matrix (or W diag(L/x_b) for the simplified analysis) [-, m], m >= n.
    f : array_like, shape (..., n)
        Wrench the cables must produce [N, N m].
    lower, upper : array_like, shape (..., m)
        Bounds on the cable forces [N], finite, ``lower <= upper``.
    margin : bool
        Also return the Chebyshev margin.

    Returns
    -------
    feasible : ndarray of bool, shape (...)
        True where such forces exist, every check holding to a relative `FEASIBLE_RTOL`.
    margin : ndarray, shape (...) [N]
        Only with ``margin=True``: the largest s such that forces exist within
        ``[lower + s, upper - s]``; negative where infeasible (how far the bounds would have to
        widen), -inf where no forces at all satisfy ``W t = f``.

    Examples
    --------
    >>> W = [[1.0, -1.0, 0.5]]
    >>> bool(feasible(W, [0.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]))
    True
    >>> ok, s = feasible(W, [9.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0], margin=True)
    >>> bool(ok), round(float(s), 6)
    (False, -2.2)
    """
    Wb, fb, lob, upb, batch = _prepare(W, f, lower, upper)
    size, n, m = Wb.shape
    ok = np.zeros(size, dtype=bool)
    worst = np.full(size, -np.inf)
    if m > n + 2:
        fallback = np.arange(size)
    else:
        parts = []
        for c in _chunks(size):
            basis = batch_null_space(
                np.ascontiguousarray(Wb[c].transpose(1, 2, 0)), fb[c].T[:, None, :]
            )
            res = batch_feasible(basis, lob[c].T, upb[c].T, margin=margin)
            ok[c] = res.feasible
            if res.margin is not None:
                worst[c] = res.margin
            parts.append(c.start + np.flatnonzero(basis.singular))
        fallback = np.concatenate(parts) if parts else np.zeros(0, dtype=np.intp)
    for j in fallback.tolist():
        ok[j] = _linprog_feasible(Wb[j], fb[j], lob[j], upb[j])
        if margin:
            worst[j] = _linprog_margin(Wb[j], fb[j], lob[j], upb[j])
    if margin:
        return ok.reshape(batch), worst.reshape(batch)
    return ok.reshape(batch)


def _linprog_feasible(W: FloatArray, f: FloatArray, lo: FloatArray, up: FloatArray) -> bool:
    from scipy.optimize import linprog

    res = linprog(
        np.zeros(W.shape[1]), A_eq=W, b_eq=f, bounds=np.stack([lo, up], axis=1), method="highs"
    )
    return bool(res.status == 0)


def _linprog_margin(W: FloatArray, f: FloatArray, lo: FloatArray, up: FloatArray) -> float:
    """max s subject to W t = f, lo + s <= t <= up - s (-inf where W t = f has no solution)."""
    from scipy.optimize import linprog

    n, m = W.shape
    eye = np.eye(m)
    one = np.ones((m, 1))
    res = linprog(
        np.append(np.zeros(m), -1.0),
        A_ub=np.block([[eye, one], [-eye, one]]),
        b_ub=np.concatenate([up, -lo]),
        A_eq=np.hstack([W, np.zeros((n, 1))]),
        b_eq=f,
        bounds=(None, None),
        method="highs",
    )
    return float(-res.fun) if res.status == 0 else -np.inf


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
    n, m = Wb.shape[1:]
    if method == "polygon" and m != n + 2:
        raise ValueError(
            f"method 'polygon' needs m = n + 2 cables, got m = {m} cables for n = {n} "
            "degrees of freedom; use 'closed-form', 'improved-closed-form' or 'qp'"
        )
    return _distribute(Wb, fb, lob, upb, method, batch)


def _distribute(
    Wb: FloatArray,
    fb: FloatArray,
    lob: FloatArray,
    upb: FloatArray,
    method: str,
    batch: tuple[int, ...],
) -> DistributionResult:
    """`distribute` on checked, flattened inputs: W (B, n, m), f (B, n), bounds (B, m).

    What the static analyses call: their systems are valid by construction (the polygon
    method with m = n + 2), so they skip the checks. ``batch`` is the shape of the result.
    """
    size, n, m = Wb.shape
    if method == "polygon" and size <= _FLOAT_POSES:
        floats = _polygon_floats(Wb, fb, lob, upb, batch)
        if floats is not None:
            return floats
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
        fc, lo, up = fb[c].T, lob[c].T, upb[c].T
        mid = 0.5 * (lo + up)
        tol = BOUND_RTOL * np.maximum(np.abs(lo).max(axis=0), np.abs(up).max(axis=0))
        r_mid = fc - np.einsum("bnm,mb->nb", Wc, mid)
        qr = _factor(Wc)
        sols, N = _solve(qr, m, np.stack([fc, r_mid], axis=1), null=True)
        rank_ok = qr.rank_ok
        tp, N = _sanitise(sols[:, 0], N, rank_ok)
        closed = np.where(rank_ok, mid + sols[:, 1], mid)
        all_ok = bool(rank_ok.all())
        status = np.where(rank_ok, 0, _DEGENERATE).astype(np.int8)

        if method == "polygon":
            feas, lam, area = _polygon(N, lo - tp, up - tp, tol)
            t = tp + np.einsum("mkb,kb->mb", N, lam)
            status[rank_ok & ~feas] = _INFEASIBLE
            assert out_area is not None
            out_area[c] = area if all_ok else np.where(rank_ok, area, 0.0)
        elif method == "closed-form":
            t = closed
        elif method == "improved-closed-form":
            t, flag[c] = _improved(Wc, fc, lo, up, tol, closed, rank_ok)
        else:
            t, qp_flag = _qp(Wc, fc, lo, up, tol, mid, rank_ok)
            status[rank_ok & (qp_flag != 1)] = _SOLVER_FAILED
            flag[c] = qp_flag

        # Whatever the method, landing outside the bounds by more than tol is a failure.
        viol = np.maximum(lo - t, t - up)
        violated = (status == 0) & ~(viol.max(axis=0) <= tol)
        status[violated] = _BOUND_VIOLATED
        if (status == _BOUND_VIOLATED).any():  # the worst cable, for message()
            worst = np.argmax(np.where(np.isnan(viol), np.inf, viol), axis=0)
            cols = np.arange(t.shape[1])
            t_w, lo_w, up_w = t[worst, cols], lo[worst, cols], up[worst, cols]
            cable[c] = np.where(violated, worst, -1)
            value[c] = t_w
            bound[c] = np.where(t_w < lo_w, lo_w, up_w)
        failed = status != 0
        t = np.clip(np.where(failed, closed, t), lo, up)
        out_t[c] = t.T
        out_status[c] = status
        lam = np.einsum("mkb,mb->kb", N, t - tp)
        if not all_ok:
            tp, N, lam = (np.where(rank_ok, x, 0.0) for x in (tp, N, lam))
        out_tp[c] = tp.T
        out_N[c] = N.transpose(2, 0, 1)
        out_lam[c] = lam.T

    degenerate = np.flatnonzero(out_status == _DEGENERATE)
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
    qr = _factor(Wfree)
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
