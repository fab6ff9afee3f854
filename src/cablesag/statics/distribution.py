"""Tension distribution on plain arrays: find t with ``W t = f`` and ``lower <= t <= upper``.

The same code serves the massless analysis (``W`` the wrench matrix, bounds on the tensions)
and the simplified analysis (``W diag(L/x_b)``, bounds on H), so nothing here knows about
robots. Every function is vectorised over leading batch axes, which broadcast.

Every function checks its inputs once and calls the compiled core
(``cablesag._core.distribution``), one pose at a time; large batches are shared between the
cores by threads.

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
    polished on the active set it finds (the polish and the checks in the core).

See ``docs/tension-distribution.md`` for the polygon construction and the tolerances.
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cablesag import _batching
from cablesag._core import distribution as core
from cablesag._sizes import check_distribution
from cablesag._validation import FloatArray, as_float_array, check_choice, require_shape

__all__ = [
    "BOUND_RTOL",
    "FEASIBLE_RTOL",
    "METHODS",
    "RANK_RTOL",
    "DistributionResult",
    "DistributionStatus",
    "distribute",
    "feasible",
    "null_space",
]

METHODS = ("polygon", "closed-form", "improved-closed-form", "qp")
METHOD_CODES = {
    "polygon": core.POLYGON,
    "closed-form": core.CLOSED_FORM,
    "improved-closed-form": core.IMPROVED_CLOSED_FORM,
    "qp": core.QP,
}
"""The core's code of each method (internal interface, read by the analyses)."""

# W is rank-deficient when a diagonal entry of R (W^T = Q R) falls below this times its row norm.
RANK_RTOL = core.RANK_RTOL
# Bounds are met when violated by at most this times the largest |bound| of the pose.
BOUND_RTOL = core.BOUND_RTOL
# Relative slack of the feasibility test (bounds of 5000 N: 5e-6 N).
FEASIBLE_RTOL = core.FEASIBLE_RTOL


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
        return status_message(
            self.method,
            int(self.status[index]),
            int(self._cable[index]),
            float(self._value[index]),
            float(self._bound[index]),
            int(self._flag[index]),
        )


def status_message(
    method: str, code: int, cable: int, value: float, bound: float, flag: int
) -> str:
    """What happened at one pose, in words, from the core's per-pose results.

    Internal interface (also read by ``cablesag.statics.analysis``): ``code`` a
    `DistributionStatus`, ``cable``, ``value`` and ``bound`` the worst cable, its value and its
    bound where BOUND_VIOLATED, ``flag`` the number of cables the improved closed form fixed
    (-1: the free ones lost rank) or DAQP's exit flag.
    """
    status = DistributionStatus(code)
    if status is DistributionStatus.SUCCESS:
        return f"{method}: tensions within bounds satisfy W t = f"
    if status is DistributionStatus.INFEASIBLE:
        return (
            f"{method}: infeasible, the polygon of feasible tensions is empty: no "
            "tensions within [lower, upper] balance f (the pose is not wrench-feasible)"
        )
    if status is DistributionStatus.DEGENERATE:
        return (
            f"{method}: degenerate, W is rank-deficient (rank < n): the cables cannot "
            "balance an arbitrary wrench at this pose"
        )
    if status is DistributionStatus.SOLVER_FAILED:
        return f"{method}: the DAQP solver failed, exit flag {flag} ({_daqp_flag(flag)})"
    side = "below its lower" if value < bound else "above its upper"
    what = (
        f"{method}: bound violated, cable index {cable} is at {value:.9g}, {side} bound {bound:.9g}"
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
# Input checks


def _prepare(
    W: ArrayLike, f: ArrayLike, lower: ArrayLike, upper: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, tuple[int, ...]]:
    """Validate and broadcast: W (1 or B, n, m), f (1 or B, n), lower, upper (1 or B, m) and
    the batch shape (B its size)."""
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
    bounds = []
    for name, arr in (("lower", lo), ("upper", up)):
        if arr.ndim and arr.shape[-1] != 1:  # scalars and trailing 1 broadcast over cables
            require_shape(name, arr, (m,), what=f"m = {m} cables, from W")
        arr = arr.reshape(1) if arr.ndim == 0 else arr
        bounds.append(np.broadcast_to(arr, (*arr.shape[:-1], m)))
    try:
        # the size is checked before a broadcast input is copied to the batch's size
        batch, (Wb, fb, lob, upb) = _batching.flat_rows(
            {"W": (Wa, 2), "f": (fa, 1), "lower": (bounds[0], 1), "upper": (bounds[1], 1)},
            before=lambda size: check_distribution(size, m),
        )
    except _batching.BroadcastError as exc:
        raise ValueError(
            f"batch shapes do not broadcast together: W {Wa.shape}, f {fa.shape}, "
            f"lower {lo.shape}, upper {up.shape}"
        ) from exc
    bad = lob > upb
    if bad.any():
        j, i = np.argwhere(bad)[0]
        where = (*np.unravel_index(j, batch), i) if batch else (i,)
        shown = int(where[0]) if len(where) == 1 else tuple(int(x) for x in where)
        lo_v = lob[min(j, len(lob) - 1), i]
        up_v = upb[min(j, len(upb) - 1), i]
        raise ValueError(
            f"lower must be <= upper [N], got lower {float(lo_v)!r} > upper {float(up_v)!r} "
            f"(at index {shown})"
        )
    return Wb, fb, lob, upb, batch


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
    size, n = math.prod(batch), Wb.shape[1]
    t_p = np.empty((size, m))
    N = np.empty((size, m, m - n))
    full = np.empty(size, dtype=bool)

    def part(a: int, b: int) -> None:
        rows = _batching.rows
        core.null_space_batch(rows(Wb, a, b), rows(fb, a, b), t_p[a:b], N[a:b], full[a:b])

    _batching.run_chunks(part, size)
    return t_p.reshape(*batch, m), N.reshape(*batch, m, m - n), full.reshape(batch)


def feasible(
    W: ArrayLike, f: ArrayLike, lower: ArrayLike, upper: ArrayLike, *, margin: bool = False
) -> NDArray[np.bool_] | tuple[NDArray[np.bool_], FloatArray]:
    """Whether some forces ``lower <= t <= upper`` satisfy ``W t = f`` (wrench feasibility).

    Exact and compiled for m = n, n + 1 and n + 2: the elementary-vector test on the null
    space of W (see ``docs/tension-distribution.md``). For m > n + 2 and for rank-deficient W
    it falls back to one ``scipy.optimize.linprog`` (HiGHS) problem per pose.

    Parameters
    ----------
    W : array_like, shape (..., n, m)
        Wrench matrix (or W diag(L/x_b) for the simplified analysis) [-, m], m >= n.
    f : array_like, shape (..., n)
        Wrench the cables must produce [N, N m]. Several right-hand sides for one W are a batch
        axis of ``f`` that W broadcasts over.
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
    n, m = Wb.shape[1:]
    size = math.prod(batch)
    ok = np.zeros(size, dtype=bool)
    worst = np.full(size, -np.inf)
    if m > n + 2:
        fallback = np.arange(size)
    else:
        singular = np.zeros(size, dtype=bool)

        def part(a: int, b: int) -> None:
            rows = _batching.rows
            core.feasible_batch(
                rows(Wb, a, b), rows(fb, a, b), rows(lob, a, b), rows(upb, a, b), margin,
                ok[a:b], worst[a:b], singular[a:b],
            )  # fmt: skip

        _batching.run_chunks(part, size)
        fallback = np.flatnonzero(singular)
    for j in fallback.tolist():
        args = (_batching.rows(a, j, j + 1)[0] for a in (Wb, fb, lob, upb))
        Wj, fj, lj, uj = args
        ok[j] = _linprog_feasible(Wj, fj, lj, uj)
        if margin:
            worst[j] = _linprog_margin(Wj, fj, lj, uj)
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
    size = math.prod(batch)
    k = m - n
    t, t_p, N, lam = (
        np.empty((size, m)),
        np.empty((size, m)),
        np.empty((size, m, k)),
        np.empty((size, k)),
    )
    status = np.empty(size, dtype=np.int8)
    area, value, bound = np.empty(size), np.empty(size), np.empty(size)
    cable, flag = np.empty(size, dtype=np.intp), np.empty(size, dtype=np.intp)
    qp = qp_solutions(Wb, fb, lob, upb, size) if method == "qp" else no_qp(m)
    code = METHOD_CODES[method]

    def part(a: int, b: int) -> None:
        rows = _batching.rows
        core.distribute_batch(
            rows(Wb, a, b), rows(fb, a, b), rows(lob, a, b), rows(upb, a, b), code,
            *(rows(x, a, b) for x in qp), t[a:b], t_p[a:b], N[a:b], lam[a:b], status[a:b],
            area[a:b], cable[a:b], value[a:b], bound[a:b], flag[a:b],
        )  # fmt: skip

    _batching.run_chunks(part, size)
    degenerate = np.flatnonzero(status == int(DistributionStatus.DEGENERATE))
    if degenerate.size:
        t[degenerate] = _least_squares_compromise(Wb, fb, lob, upb, degenerate)
    return DistributionResult(
        tensions=t.reshape(*batch, m),
        success=(status == int(DistributionStatus.SUCCESS)).reshape(batch),
        status=status.reshape(batch),
        method=method,
        t_p=t_p.reshape(*batch, m),
        N=N.reshape(*batch, m, k),
        lam=lam.reshape(*batch, k),
        area=area.reshape(batch) if method == "polygon" else None,
        _cable=cable.reshape(batch),
        _value=value.reshape(batch),
        _bound=bound.reshape(batch),
        _flag=flag.reshape(batch),
    )


def _least_squares_compromise(
    W: FloatArray, f: FloatArray, lo: FloatArray, up: FloatArray, poses: NDArray[np.intp]
) -> FloatArray:
    """t_mid + pinv(W) (f - W t_mid) clipped into the bounds at poses where W is
    rank-deficient (the pseudo-inverse survives rank loss), shape (len(poses), m)."""

    def pick(a: np.ndarray) -> np.ndarray:
        return a[np.minimum(poses, len(a) - 1)]

    Wd, fd, lod, upd = pick(W), pick(f), pick(lo), pick(up)
    mid = 0.5 * (lod + upd)
    r = fd - np.einsum("bnm,bm->bn", Wd, mid)
    t = mid + np.einsum("bmn,bn->bm", np.linalg.pinv(Wd), r)
    return np.clip(t, lod, upd)


@functools.cache
def no_qp(m: int) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.bool_], NDArray[np.intp]]:
    """The core's qp arguments of a method other than QP (arrays of 1 row, never read)."""
    return (
        np.zeros((1, m)),
        np.zeros((1, m), dtype=bool),
        np.zeros((1, m), dtype=bool),
        np.zeros(1, dtype=np.intp),
    )


def qp_solutions(
    W: FloatArray, f: FloatArray, lo: FloatArray, up: FloatArray, size: int
) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.bool_], NDArray[np.intp]]:
    """min |t - t_mid|^2 s.t. W t = f, lo <= t <= up by DAQP, one solve per pose (internal
    interface, also used by the analyses; the core finishes them).

    ``W`` (1 or size, n, m), ``f`` (1 or size, n), ``lo``, ``up`` (1 or size, m) [N]. Returns
    the solutions t (size, m), the cables DAQP found at their lower and upper bounds (size, m)
    and its exit flags (size,) (1: optimal).
    """
    import daqp

    n, m = W.shape[1:]
    t = np.zeros((size, m))
    at_lo = np.zeros((size, m), dtype=bool)
    at_up = np.zeros((size, m), dtype=bool)
    flags = np.zeros(size, dtype=np.intp)
    H = np.eye(m)
    sense = np.concatenate([np.zeros(m), np.full(n, 5)]).astype(np.int32)
    for j in range(size):
        Wj, fj, lj, uj = (a[min(j, len(a) - 1)] for a in (W, f, lo, up))
        x, _, exitflag, info = daqp.solve(
            H,
            -0.5 * (lj + uj),
            np.array(Wj),  # DAQP needs writable buffers
            np.concatenate([uj, fj]),
            np.concatenate([lj, fj]),
            sense,
        )
        flags[j] = exitflag
        if exitflag == 1:
            t[j] = x
            dual = info["lam"][:m]
            at_lo[j] = dual < 0
            at_up[j] = dual > 0
    return t, at_lo, at_up, flags
