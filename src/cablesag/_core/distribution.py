"""Tension distribution of one pose: find t with W t = f and lower <= t <= upper.

Kernels of one pose (W (n, m), m >= n), and batches that loop over them:

- `householder`: QR of W^T by Householder reflections, with the rank test; `min_norm` and
  `null_basis` read the minimum-norm solution t_p and an orthonormal null-space basis N off it;
- `polygon`: the feasible polygon {lam : lower - t_p <= N lam <= upper - t_p} of m = n + 2
  cables, its emptiness, centroid and area (Lamaury and Gouttefarde 2013);
- `distribute`: the polygon method, the closed form and the improved closed form (Pott 2013),
  and the finishing of a QP solution found outside the core (DAQP), with the bound check and
  the compromise of a failed pose;
- `feasibility` and `certified`: the exact feasibility test of m <= n + 2 cables (elementary
  vectors of the row space) with its Chebyshev margin, and its shortcut.

Units are those of f and the bounds ([N]). Status codes: SUCCESS, INFEASIBLE, BOUND_VIOLATED,
SOLVER_FAILED, DEGENERATE (``cablesag.statics.distribution.DistributionStatus``). Method
codes: POLYGON, CLOSED_FORM, IMPROVED_CLOSED_FORM, QP. The derivations are in
``docs/tension-distribution.md``.
"""

from __future__ import annotations

import math

import numpy as np

from cablesag._core._jit import jit

SUCCESS, INFEASIBLE, BOUND_VIOLATED, SOLVER_FAILED, DEGENERATE = 0, 1, 2, 3, 4
POLYGON, CLOSED_FORM, IMPROVED_CLOSED_FORM, QP = 0, 1, 2, 3

# W is rank-deficient when |R_ii| (W^T = Q R) falls below this times the norm of row i of W.
RANK_RTOL = 1e-10
# Bounds are met when violated by at most this times the largest |bound| of the pose.
BOUND_RTOL = 1e-10
# Two null-space rows are parallel when |sin(angle)| is at most this (their lines never cross).
PARALLEL_RTOL = 1e-11
# A null-space row at most this long leaves its cable's tension fixed (t_i = t_p,i).
NULL_ROW_ATOL = 1e-10
# A polygon is degenerate (segment or point) when 2 area <= this times its perimeter squared.
AREA_RTOL = 1e-10
# Relative slack of the feasibility test (bounds of 5000 N: 5e-6 N).
FEASIBLE_RTOL = 1e-9
# DAQP's exit flag of an optimum.
QP_OPTIMAL = 1


# --------------------------------------------------------------------------------------------
# QR of W^T


@jit
def copy(src, dst):
    """dst[:] = src for 1-D arrays (a loop: numba's slice assignment compiles slowly)."""
    for i in range(dst.shape[0]):
        dst[i] = src[i]


@jit
def householder(W, X, V):
    """QR of W^T (W (n, m), m >= n) by Householder reflections, and the rank test.

    Writes X (m, n), whose upper triangle (diagonal included) is R, and V (n, m), whose row k
    is the unit reflector v_k (zero before entry k): W^T = Q R with Q = H_0 ... H_{n-1},
    H_k = I - 2 v_k v_k^T (LAPACK's signs: R_kk = -sign(x_0) |x|). Returns True if W has rank n
    (every |R_kk| above `RANK_RTOL` times the norm of row k of W).
    """
    n, m = W.shape
    for i in range(m):
        for k in range(n):
            X[i, k] = W[k, i]
    full = True
    for k in range(n):
        norm2 = 0.0
        row2 = 0.0
        for i in range(k, m):
            norm2 += X[i, k] * X[i, k]
        for i in range(m):
            row2 += W[k, i] * W[k, i]
        norm = math.sqrt(norm2)
        x0 = X[k, k]
        alpha = -math.copysign(norm, x0)
        # |x - alpha e1|^2 = 2 norm (norm + |x0|); a zero column gives v = 0 (H = I).
        scale = math.sqrt(2.0 * norm * (norm + abs(x0)))
        inv = 1.0 / scale if scale > 0.0 else 0.0
        for i in range(k):
            V[k, i] = 0.0
        for i in range(k, m):
            V[k, i] = X[i, k] * inv
        V[k, k] -= alpha * inv
        for j in range(k + 1, n):
            proj = 0.0
            for i in range(k, m):
                proj += V[k, i] * X[i, j]
            proj *= 2.0
            for i in range(k, m):
                X[i, j] -= V[k, i] * proj
        X[k, k] = alpha
        if not abs(alpha) > RANK_RTOL * math.sqrt(row2):
            full = False
    return full


@jit
def apply_q(V, y):
    """y := Q y in place (y (m,)), Q = H_0 ... H_{n-1} of `householder`."""
    n, m = V.shape
    for k in range(n - 1, -1, -1):
        proj = 0.0
        for i in range(k, m):
            proj += V[k, i] * y[i]
        proj *= 2.0
        for i in range(k, m):
            y[i] -= V[k, i] * proj


@jit
def min_norm(X, V, f, t):
    """t (m,) = the minimum-norm solution of W t = f (f (n,)) from `householder`'s X and V:
    t = Q [R^-T f; 0]."""
    n, m = V.shape
    for i in range(n):  # forward substitution with R^T
        acc = f[i]
        for j in range(i):
            acc -= X[j, i] * t[j]
        t[i] = acc / X[i, i]
    for i in range(n, m):
        t[i] = 0.0
    apply_q(V, t)


@jit
def null_basis(V, N, y):
    """N (m, m - n) = the last m - n columns of Q: an orthonormal basis of the null space of W.
    ``y`` (m,) is work space."""
    n, m = V.shape
    for j in range(m - n):
        for i in range(m):
            y[i] = 0.0
        y[n + j] = 1.0
        apply_q(V, y)
        for i in range(m):
            N[i, j] = y[i]


@jit
def row_basis(V, Q, y):
    """Q (m, n) = the first n columns of Q: an orthonormal basis of the row space of W
    (the complement of `null_basis`). ``y`` (m,) is work space."""
    n, m = V.shape
    for j in range(n):
        for i in range(m):
            y[i] = 0.0
        y[j] = 1.0
        apply_q(V, y)
        for i in range(m):
            Q[i, j] = y[i]


@jit
def null_space(W, f, X, V, t_p, N, y):
    """t_p (m,) and N (m, m - n) of W t = f; zeros and False where W is rank-deficient."""
    full = householder(W, X, V)
    if full:
        min_norm(X, V, f, t_p)
        null_basis(V, N, y)
    else:
        t_p[:] = 0.0
        N[:] = 0.0
    return full


# --------------------------------------------------------------------------------------------
# The feasible polygon (m = n + 2)

# Rows of the polygon's work array (see `polygon`).
POLYGON_WORK_ROWS = 11


@jit
def polygon(N, b_lo, b_up, tol, lam, P):
    """Emptiness, centroid and area of {lam : b_lo <= N lam <= b_up} (N (m, 2); b_lo, b_up
    (m,) [N]).

    Each of the 2m boundary lines is cut by the other slabs into one interval, its edge of the
    polygon (possibly empty), so the polygon is known from its edges without ordering its
    vertices. A null-space row shorter than `NULL_ROW_ATOL` (a cable W fixes alone) is checked
    on its bounds and cuts nothing; a parallel row cuts a line all or nothing, and of two bound
    lines that coincide with the same outward side only the lower-numbered cable keeps the
    edge. Area and centroid come from the triangles (r, edge), r the mean of the edge
    midpoints; a polygon with 2 area <= `AREA_RTOL` perimeter^2 is a segment or a point, whose
    length-weighted edge midpoint (or touching point) is returned. ``tol`` [N] is the slack of
    every test; ``P`` (`POLYGON_WORK_ROWS`, m) is work space.

    Returns (feasible, area [N^2]) and writes the centroid into ``lam`` (2,) (zeros where
    infeasible; the area is 0 for a degenerate polygon).
    """
    m = N.shape[0]
    ux, uy, inv_nrm, q_up, q_lo, half, mid = P[0], P[1], P[2], P[3], P[4], P[5], P[6]
    ends = P[7:11]  # lo and hi of the upper lines, then of the lower lines
    lam[0] = 0.0
    lam[1] = 0.0
    fixed_ok = True
    for i in range(m):
        nrm = math.hypot(N[i, 0], N[i, 1])
        if nrm <= NULL_ROW_ATOL:
            inv_nrm[i] = 0.0
            ux[i] = uy[i] = 0.0
            if not (b_lo[i] <= tol and b_up[i] >= -tol):
                fixed_ok = False
            continue
        inv = 1.0 / nrm
        inv_nrm[i] = inv
        ux[i] = N[i, 0] * inv
        uy[i] = N[i, 1] * inv
        q_up[i] = b_up[i] * inv
        q_lo[i] = b_lo[i] * inv
        half[i] = 0.5 * (q_up[i] - q_lo[i])
        mid[i] = 0.5 * (q_up[i] + q_lo[i])
    if not fixed_ok:
        return False, 0.0
    # The edges, and r: the mean of the touching edges' midpoints M = q u_i + s d_i.
    touching = 0
    rx = 0.0
    ry = 0.0
    for i in range(m):
        for side in range(2):
            if inv_nrm[i] == 0.0:
                ends[2 * side, i] = math.inf
                ends[2 * side + 1, i] = -math.inf
                continue
            q = q_up[i] if side == 0 else q_lo[i]
            sign = 1.0 - 2.0 * side  # the line's outward normal is sign u_i
            # The part of line i (u_i . lam = q) inside every other slab k.
            lo = -math.inf
            hi = math.inf
            for k in range(m):
                if k == i or inv_nrm[k] == 0.0:  # itself, or a fixed row (cuts nothing)
                    continue
                c = uy[k] * ux[i] - ux[k] * uy[i]  # u_k . d_i, d_i = (-uy_i, ux_i) along line i
                g = ux[k] * ux[i] + uy[k] * uy[i]  # u_k . u_i
                if abs(c) <= PARALLEL_RTOL:
                    # all of the line or none: u_k . lam = g q all along it
                    v = g * q - mid[k]
                    room = half[k] - abs(v)
                    tol_k = tol * inv_nrm[k]
                    # coincident with a bound of k on the same outward side: the lower cable
                    # keeps the edge
                    strict = k < i and v * sign * g > 0.0
                    if not room >= (tol_k if strict else -tol_k):
                        lo = math.inf
                        hi = -math.inf
                        break
                    continue
                inv_c = 1.0 / c
                reach = abs(inv_c) * half[k]
                start = mid[k] * inv_c - reach - g * inv_c * q
                lo = max(lo, start)
                hi = min(hi, start + 2.0 * reach)
            ends[2 * side, i] = lo
            ends[2 * side + 1, i] = hi
            if hi - lo >= -tol:
                touching += 1
                s = 0.5 * (lo + hi)
                rx += q * ux[i] - s * uy[i]
                ry += q * uy[i] + s * ux[i]
    if touching == 0:
        return False, 0.0
    rx /= touching
    ry /= touching
    area2 = perim = wx = wy = sx = sy = 0.0
    for i in range(m):
        for side in range(2):
            lo = ends[2 * side, i]
            hi = ends[2 * side + 1, i]
            if not hi - lo >= -tol:
                continue
            seg = hi - lo
            if not seg > 0.0:
                continue
            q = q_up[i] if side == 0 else q_lo[i]
            s = 0.5 * (lo + hi)
            mx = q * ux[i] - s * uy[i] - rx
            my = q * uy[i] + s * ux[i] - ry
            wt = seg * (1.0 - 2.0 * side) * (q - (rx * ux[i] + ry * uy[i]))
            area2 += wt
            perim += seg
            wx += wt * mx
            wy += wt * my
            sx += seg * mx
            sy += seg * my
    if area2 > AREA_RTOL * perim * perim:
        norm = 1.5 * area2
        lam[0] = rx + wx / norm
        lam[1] = ry + wy / norm
        return True, 0.5 * area2
    if perim > 0.0:  # a segment: the mean of its edges weighted by length
        lam[0] = rx + sx / perim
        lam[1] = ry + sy / perim
    else:  # a point
        lam[0] = rx
        lam[1] = ry
    return True, 0.0


# --------------------------------------------------------------------------------------------
# Closed forms and the finishing of a pose


@jit
def distribute_work(n, m):
    """Work space of `distribute` for n x m systems: X, V, Wf, vec and fixed."""
    return (
        np.empty((m, n)),
        np.empty((n, m)),
        np.empty((n, m)),
        np.empty((VEC_ROWS, m)),
        np.zeros(m, dtype=np.bool_),
    )


@jit
def masked_closed_form(W, f, fixed, t0, t, X, V, Wf, r):
    """t = t0 + pinv(W_free) (f - W t0): the closed form with the ``fixed`` cables (m,) held at
    their ``t0``, W_free = W with their columns zeroed. Returns False (``t`` not written) where
    W_free has rank < n. X, V, Wf (n, m) and r (n,) are work space."""
    n, m = W.shape
    for a in range(n):
        acc = f[a]
        for i in range(m):
            acc -= W[a, i] * t0[i]
            Wf[a, i] = 0.0 if fixed[i] else W[a, i]
        r[a] = acc
    if not householder(Wf, X, V):
        return False
    min_norm(X, V, r, t)
    for i in range(m):
        t[i] += t0[i]
    return True


# Rows of distribute's work array ``vec`` (VEC_ROWS, m): t0, trial, y, mid, closed, the bounds
# relative to t_p, r (its first n entries), the centroid (first 2), then the polygon's rows.
_T0, _TRIAL, _Y, _MID, _CLOSED, _B_LO, _B_UP, _R, _CENTROID = 0, 1, 2, 3, 4, 5, 6, 7, 8
_POLY = 9
VEC_ROWS = _POLY + POLYGON_WORK_ROWS


@jit
def _improved(W, f, lo, up, tol, t, X, V, Wf, vec, fixed):
    """Pott's improved closed form from the closed form in ``t``, in place: while a bound is
    violated, fix the most violating cable at that bound and redo the closed form with the
    others. Returns the number of cables fixed, or -1 where the free cables lost rank (``t``
    then keeps the last, violating, iterate)."""
    n, m = W.shape
    t0, trial, r = vec[_T0], vec[_TRIAL], vec[_R, :n]
    fixed[:] = False
    copy(vec[_MID], t0)
    count = 0
    for _ in range(m - n):
        worst = -1
        worst_v = -math.inf
        for i in range(m):
            if fixed[i]:
                continue
            v = max(lo[i] - t[i], t[i] - up[i])
            if v != v:  # NaN: stop there
                worst, worst_v = i, v
                break
            if v > worst_v:
                worst, worst_v = i, v
        if not worst_v > tol:
            break
        fixed[worst] = True
        t0[worst] = lo[worst] if t[worst] < lo[worst] else up[worst]
        count += 1
        if not masked_closed_form(W, f, fixed, t0, trial, X, V, Wf, r):
            return -1
        copy(trial, t)
    return count


@jit
def distribute(
    W, f, lo, up, method, qp_t, qp_at_lo, qp_at_up, qp_flag, t, t_p, N, lam, X, V, Wf, vec, fixed
):
    """Cable forces t with W t = f and lo <= t <= up for one pose, by ``method``.

    ``W`` (n, m), ``f`` (n,), ``lo``, ``up`` (m,) [N]. For `QP`, ``qp_t`` (m,) is the solver's
    solution and ``qp_at_lo``, ``qp_at_up`` (m,) the cables it found at a bound, ``qp_flag``
    its exit flag (`QP_OPTIMAL` for an optimum): the solution is polished by the closed form
    with those cables held at their bounds (so that W t = f holds to rounding), where that
    stays within the bounds. Other methods ignore the qp arguments.

    Writes ``t`` (m,), ``t_p`` (m,), ``N`` (m, m - n) and ``lam`` (m - n,) (t = t_p + N lam
    where it succeeds; t_p, N and lam are zero where W is rank-deficient). A failed pose gets
    the closed form t_mid + pinv(W) (f - W t_mid) clipped into the bounds: within them, but
    not a solution; where W is rank-deficient (DEGENERATE) the middle of the bounds t_mid (the
    callers that return it replace it by the pseudo-inverse compromise). X (m, n), V, Wf
    (n, m), vec (`VEC_ROWS`, m) and fixed (m,) bool are work space (`distribute_work`).
    Returns (status, area [N^2], cable, value, bound, flag): the polygon's area
    (0 for other methods), the worst cable, its value and its bound where BOUND_VIOLATED
    (-1, 0, 0 otherwise), and the number of cables the improved closed form fixed (-1: the
    free ones lost rank) or the QP's exit flag.
    """
    n, m = W.shape
    r, y, mid, closed = vec[_R, :n], vec[_Y], vec[_MID], vec[_CLOSED]
    scale = 0.0
    for i in range(m):
        mid[i] = 0.5 * (lo[i] + up[i])
        scale = max(scale, abs(lo[i]), abs(up[i]))
    tol = BOUND_RTOL * scale
    area = 0.0
    cable, value, bound, flag = -1, 0.0, 0.0, 0
    for a in range(n):
        acc = f[a]
        for i in range(m):
            acc -= W[a, i] * mid[i]
        r[a] = acc
    if not householder(W, X, V):
        copy(mid, t)
        t_p[:] = 0.0
        N[:] = 0.0
        lam[:] = 0.0
        return DEGENERATE, 0.0, cable, value, bound, flag
    min_norm(X, V, f, t_p)
    null_basis(V, N, y)
    min_norm(X, V, r, closed)
    for i in range(m):
        closed[i] += mid[i]
    status = SUCCESS
    if method == POLYGON:
        b_lo, b_up, centroid = vec[_B_LO], vec[_B_UP], vec[_CENTROID, :2]
        for i in range(m):
            b_lo[i] = lo[i] - t_p[i]
            b_up[i] = up[i] - t_p[i]
        feasible, area = polygon(N, b_lo, b_up, tol, centroid, vec[_POLY:])
        for i in range(m):
            t[i] = t_p[i] + N[i, 0] * centroid[0] + N[i, 1] * centroid[1]
        if not feasible:
            status = INFEASIBLE
    elif method == CLOSED_FORM:
        copy(closed, t)
    elif method == IMPROVED_CLOSED_FORM:
        copy(closed, t)
        flag = _improved(W, f, lo, up, tol, t, X, V, Wf, vec, fixed)
    else:
        flag = qp_flag
        if qp_flag == QP_OPTIMAL:
            copy(qp_t, t)
            t0, trial = vec[_T0], vec[_TRIAL]
            for i in range(m):
                fixed[i] = qp_at_lo[i] or qp_at_up[i]
                t0[i] = lo[i] if qp_at_lo[i] else (up[i] if qp_at_up[i] else mid[i])
            if masked_closed_form(W, f, fixed, t0, trial, X, V, Wf, r):
                inside = True
                for i in range(m):
                    if not (trial[i] >= lo[i] - tol and trial[i] <= up[i] + tol):
                        inside = False
                if inside:
                    copy(trial, t)
        else:
            status = SOLVER_FAILED
            copy(mid, t)
    # Whatever the method, landing outside the bounds by more than tol is a failure.
    if status == SUCCESS:
        worst = 0
        worst_v = -math.inf
        for i in range(m):
            v = max(lo[i] - t[i], t[i] - up[i])
            if v != v:  # NaN counts as the worst
                v = math.inf
            if v > worst_v:
                worst, worst_v = i, v
        if not worst_v <= tol:
            status = BOUND_VIOLATED
            cable, value = worst, t[worst]
            bound = lo[worst] if value < lo[worst] else up[worst]
    # Tensions never leave their bounds: a success within tol is clipped into them too.
    for i in range(m):
        x = t[i] if status == SUCCESS else closed[i]
        t[i] = min(max(x, lo[i]), up[i])
    for j in range(m - n):
        acc = 0.0
        for i in range(m):
            acc += N[i, j] * (t[i] - t_p[i])
        lam[j] = acc
    return status, area, cable, value, bound, flag


# --------------------------------------------------------------------------------------------
# The exact feasibility test (m <= n + 2)
#
# For W (n x m, rank n) and f, {t : W t = f, lo <= t <= up} is non-empty if and only if, for
# every elementary vector r of the row space of W (minimal support; Rockafellar 1969),
# |r . (t_p - mid)| <= |r| . half, with mid and half the middle and half-width of the bounds
# and t_p any particular solution. The elementary vectors are the linear dependencies of
# k + 1 rows of a null-space basis N (k = m - n <= 2): for k = 2 the triple (i, j, l) gives
# r = (D_jl, -D_il, D_ij), D the 2 x 2 minors of N. The same numbers give the Chebyshev margin
# in closed form (docs/tension-distribution.md).


@jit
def supports(m, k):
    """The cables (i, j, l) of every candidate elementary vector of m cables with k = m - n <= 2
    degrees of redundancy: the (k + 1)-subsets, (C, 3) int64, the unused entries repeating the
    last used one."""
    if k == 0:
        out = np.empty((m, 3), dtype=np.int64)
        for i in range(m):
            out[i, 0] = out[i, 1] = out[i, 2] = i
        return out
    if k == 1:
        out = np.empty((m * (m - 1) // 2, 3), dtype=np.int64)
        c = 0
        for i in range(m):
            for j in range(i + 1, m):
                out[c, 0], out[c, 1], out[c, 2] = i, j, j
                c += 1
        return out
    out = np.empty((m * (m - 1) * (m - 2) // 6, 3), dtype=np.int64)
    c = 0
    for i in range(m):
        for j in range(i + 1, m):
            for l in range(j + 1, m):
                out[c, 0], out[c, 1], out[c, 2] = i, j, l
                c += 1
    return out


@jit
def feasibility(N, d, half, margin, cables):
    """Exact feasibility of one right-hand side, and its Chebyshev margin.

    ``N`` (m, k) a null-space basis (k = m - n <= 2, any basis), ``d`` = t_p - mid and
    ``half`` (m,) the half-widths of the bounds [N] (negative where lower > upper: then
    infeasible), ``cables`` the `supports` of (m, k). Returns (feasible, margin [N]): the
    margin, computed only with ``margin`` (else 0), is the largest s with solutions in
    [lower + s, upper - s], negative where infeasible.
    """
    m, k = N.shape
    ok = True
    worst = math.inf
    for i in range(m):
        if not half[i] >= 0.0:
            ok = False
        worst = min(worst, half[i])
    if not ok and not margin:
        return False, 0.0
    # s <= cap (1 + rtol) / (1 - rtol)  <=>  the slack cap - s >= -rtol (cap + s)
    widen = (1.0 + FEASIBLE_RTOL) / (1.0 - FEASIBLE_RTOL)
    for c in range(cables.shape[0]):
        i, j, l = cables[c, 0], cables[c, 1], cables[c, 2]
        if k == 0:
            c0, c1, c2 = 1.0, 0.0, 0.0
        elif k == 1:
            c0, c1, c2 = N[j, 0], -N[i, 0], 0.0
        else:
            c0 = N[j, 0] * N[l, 1] - N[j, 1] * N[l, 0]  # D_jl, -D_il, D_ij
            c1 = N[i, 1] * N[l, 0] - N[i, 0] * N[l, 1]
            c2 = N[i, 0] * N[j, 1] - N[i, 1] * N[j, 0]
        norm = abs(c0) + abs(c1) + abs(c2)
        if norm == 0.0:  # not a circuit (the rows are dependent in a smaller subset)
            continue
        s = abs(c0 * d[i] + c1 * d[j] + c2 * d[l])
        cap = abs(c0) * half[i] + abs(c1) * half[j] + abs(c2) * half[l]
        if not s <= cap * widen:
            ok = False
            if not margin:
                return False, 0.0
        if margin:
            worst = min(worst, (cap - s) / norm)
    return ok, worst if margin else 0.0


@jit
def certified(N, d, half):
    """One explicit solution well inside the bounds, which proves feasibility: the solution
    nearest the middle of the bounds in the norm scaled by the half-widths, t_p + N lam with
    lam from a k x k system (``N`` (m, k), ``d`` = t_p - mid, ``half`` (m,)). False does not
    mean infeasible: run `feasibility` then."""
    m, k = N.shape
    inner = 1.0 - 1e3 * FEASIBLE_RTOL  # an inner margin well above the rounding
    for i in range(m):
        if not half[i] > 0.0:
            return False
    g00 = g01 = g11 = r0 = r1 = 0.0
    for i in range(m):
        wgt = 1.0 / (half[i] * half[i])
        if k > 0:
            g00 += wgt * N[i, 0] * N[i, 0]
            r0 -= wgt * N[i, 0] * d[i]
        if k > 1:
            g01 += wgt * N[i, 0] * N[i, 1]
            g11 += wgt * N[i, 1] * N[i, 1]
            r1 -= wgt * N[i, 1] * d[i]
    l0 = l1 = 0.0
    if k == 1:
        if not g00 > 0.0:
            return False
        l0 = r0 / g00
    elif k == 2:
        det = g00 * g11 - g01 * g01
        if not det > 0.0:
            return False
        l0 = (g11 * r0 - g01 * r1) / det
        l1 = (g00 * r1 - g01 * r0) / det
    for i in range(m):
        x = d[i]
        if k > 0:
            x += N[i, 0] * l0
        if k > 1:
            x += N[i, 1] * l1
        if not abs(x) <= half[i] * inner:
            return False
    return True


# --------------------------------------------------------------------------------------------
# Batches: inputs of 1 or n rows, outputs given by the caller (views of larger arrays serve)


@jit
def distribute_batch(
    W,
    f,
    lo,
    up,
    method,
    qp_t,
    qp_at_lo,
    qp_at_up,
    qp_flag,
    t,
    t_p,
    N,
    lam,
    status,
    area,
    cable,
    value,
    bound,
    flag,
):
    """`distribute` over n poses: W (1 or n, n_, m), f (1 or n, n_), lo, up (1 or n, m); the
    qp arrays (n, m) and (n,) for `QP` (else any shape); writes t, t_p (n, m), N (n, m, k),
    lam (n, k) and the per-pose status, area, cable, value, bound, flag (n,)."""
    n = t.shape[0]
    X, V, Wf, vec, fixed = distribute_work(W.shape[1], W.shape[2])
    qp = method == QP
    for p in range(n):
        q = p if qp else 0
        s, a, c, v, b, fl = distribute(
            W[min(p, W.shape[0] - 1)],
            f[min(p, f.shape[0] - 1)],
            lo[min(p, lo.shape[0] - 1)],
            up[min(p, up.shape[0] - 1)],
            method,
            qp_t[q],
            qp_at_lo[q],
            qp_at_up[q],
            qp_flag[q],
            t[p],
            t_p[p],
            N[p],
            lam[p],
            X,
            V,
            Wf,
            vec,
            fixed,
        )
        status[p] = s
        area[p] = a
        cable[p] = c
        value[p] = v
        bound[p] = b
        flag[p] = fl


@jit
def null_space_batch(W, f, t_p, N, full):
    """`null_space` over n poses: W (1 or n, n_, m), f (1 or n, n_); writes t_p (n, m),
    N (n, m, k) and full (n,)."""
    rows, m = W.shape[1], W.shape[2]
    X = np.empty((m, rows))
    V = np.empty((rows, m))
    y = np.empty(m)
    for p in range(t_p.shape[0]):
        full[p] = null_space(
            W[min(p, W.shape[0] - 1)], f[min(p, f.shape[0] - 1)], X, V, t_p[p], N[p], y
        )


@jit
def row_space_batch(W):
    """`row_basis` of n matrices W (n, n_, m): Q (n, m, n_), NaN where W is rank-deficient."""
    rows, m = W.shape[1], W.shape[2]
    X = np.empty((m, rows))
    V = np.empty((rows, m))
    y = np.empty(m)
    Q = np.empty((W.shape[0], m, rows))
    for p in range(W.shape[0]):
        if householder(W[p], X, V):
            row_basis(V, Q[p], y)
        else:
            Q[p] = math.nan
    return Q


@jit
def feasible_batch(W, f, lo, up, margin, ok, worst, singular):
    """The exact feasibility test over n poses (m <= n_ + 2): W (1 or n, n_, m), f (1 or n,
    n_), lo, up (1 or n, m) [N]; writes ok (n,), the margin worst (n,) [N] (with ``margin``;
    else 0) and singular (n,): W rank-deficient (ok False, margin -inf: callers decide)."""
    rows, m = W.shape[1], W.shape[2]
    X = np.empty((m, rows))
    V = np.empty((rows, m))
    y = np.empty(m)
    t_p = np.empty(m)
    N = np.empty((m, m - rows))
    d = np.empty(m)
    half = np.empty(m)
    cables = supports(m, m - rows)
    for p in range(ok.shape[0]):
        full = null_space(W[min(p, W.shape[0] - 1)], f[min(p, f.shape[0] - 1)], X, V, t_p, N, y)
        singular[p] = not full
        if not full:
            ok[p] = False
            worst[p] = -math.inf
            continue
        lo_p, up_p = lo[min(p, lo.shape[0] - 1)], up[min(p, up.shape[0] - 1)]
        for i in range(m):
            d[i] = t_p[i] - 0.5 * (lo_p[i] + up_p[i])
            half[i] = 0.5 * (up_p[i] - lo_p[i])
        if not margin and certified(N, d, half):
            ok[p] = True
            worst[p] = 0.0
            continue
        ok[p], worst[p] = feasibility(N, d, half, margin, cables)
