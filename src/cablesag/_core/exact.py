"""The exact static analysis of one pose: elastic-catenary cables, Newton from the simplified
solution, and a batch that loops over poses.

Each cable i is an elastic catenary (Irvine): at a horizontal tension H_i its inverse gives
V_i(H_i) and L0_i (`exact_cable`, the per-cable function). The platform's equilibrium

    F(H) = sum_i [f_i; Rb_i x f_i] + w_ext = 0,    f_i = -(H_i h_i + V_i e_z)

has 6 equations in m unknowns; the m - 6 left free are fixed by keeping the null-space
coordinates of the simplified solution H_s (eq. 20, 23): H = H_s + Q d, Q an orthonormal
basis of the row space of the simplified matrix A_s = W diag(L / x_b), and Newton solves
(dF/dH Q) d = -F for the 6 coordinates d, with dF/dH_i = -[h_i + dV_i/dH_i e_z; Rb_i x (...)]
(docs/statics.md). Steps that would make an H_i non-positive are shortened to at most half
way to zero. Converged when |F| <= `RTOL` times the larger of the external force and the
largest H_s (at least 1 N).

A cable over a swivel pulley (docs/pulleys.md) replaces `exact_cable` by its own,
`pulleys.pulley_exact_cable`: given the free span's H, its exit point (warm-started from the
previous iterate's wrap), the free span's x_b, z_b and h' from it, V, L0_free, dV/dH and
dh'/dH with the exit point moving with H (dh'/dH = 0 for a vertical swivel axis: the free
span stays in the vertical plane through the anchor and B; a tilted axis swivels the pulley,
and the term is kept), so that dF/dH_i = -[h_i + H_i dh_i/dH_i + dV_i/dH_i e_z; Rb_i x (...)].
The start is the simplified analysis over the pulleys (`statics.simplified_over_pulleys`,
its exit points and matrix), the Newton around it the same. The kernels take the pulleys as
an optional last argument ``over`` (None, the default: the point model, compiled without
the pulley branches).

Status codes (``StaticsResult.status``): `OK` 0, `NOT_CONVERGED` 3, `BOUND_VIOLATED` 4,
`NO_START` 5 (the simplified analysis found no forces to start from).
"""

from __future__ import annotations

import math

import numpy as np

from cablesag._core import distribution as dist
from cablesag._core import geometry as geo
from cablesag._core import pulleys
from cablesag._core import statics as lin
from cablesag._core._jit import jit
from cablesag._core.cables import CONVERGED, elastic_catenary_dV_dH, elastic_catenary_inverse
from cablesag._core.linalg import lu_solve
from cablesag._core.special import hypot

OK = lin.OK
NOT_CONVERGED, BOUND_VIOLATED, NO_START = 3, 4, 5
#: Newton stops when |F| is at most this times the external force or the largest H (>= 1 N)
RTOL = 1e-12
#: default iteration limit
MAX_ITER = 30
#: relative slack of the bounds checked again on the exact forces
BOUND_RTOL = 1e-9
# Rows of the per-pose codes of `exact_analysis_batch`: the exact status; the simplified
# start's distribution status, cable and flag (the rows of `statics.linear_analysis_batch`);
# the start's own status; Newton's iterations; and a detail: the cable of the worst bound
# violation (BOUND_VIOLATED), 1 where a cable's inverse failed (NOT_CONVERGED), else -1.
STATUS_ROW, DIST_STATUS_ROW, CABLE_ROW, FLAG_ROW = 0, 1, 2, 3
START_ROW, ITERATIONS_ROW, DETAIL_ROW = 4, 5, 6
CODE_ROWS = 7
# Rows of its per-pose reals: the start's worst value and bound (as the linear analyses'),
# the residual |F| [N, N m mixed] and nu_max of the exact forces.
VALUE_ROW, BOUND_ROW, RESIDUAL_ROW, NU_MAX_ROW = 0, 1, 2, 3


@jit
def exact_cable(x_b, z_b, H, EA, w):
    """The per-cable function of the exact analysis: the elastic catenary of span (x_b, z_b)
    [m], x_b > 0, with the horizontal tension H > 0 [N]. Returns L0 [m], V [N], dV/dH [-] at
    the fixed span and the inverse's status (`cables.CONVERGED` where it converged)."""
    L0, V, _, _, _, status = elastic_catenary_inverse(x_b, z_b, H, EA, w)
    if status != CONVERGED:
        return L0, V, math.nan, status
    return L0, V, elastic_catenary_dV_dH(H, V, L0, EA, w), status


@jit
def exact_work(m):
    """Work space of `exact_newton` for m cables: Q (m, 6), J (6, m), JQ, M (6, 6), F, step
    (6,), L0, dV (m,)."""
    return (
        np.empty((m, 6)), np.empty((6, m)), np.empty((6, 6)), np.empty((6, 6)), np.empty(6),
        np.empty(6), np.empty(m), np.empty(m),
    )  # fmt: skip


@jit
def _pulley_cable(i, H, EA, w, x_b, z_b, h, V, L0, dV, over):
    """`pulleys.pulley_exact_cable` of cable i of `exact_newton` over pulleys, written into
    its arrays. Returns whether it succeeded."""
    A, E, r, B, exits, wrap, L, dh = over
    res = pulleys.pulley_exact_cable(
        (A[i, 0], A[i, 1], A[i, 2]), (E[i, 0], E[i, 1], E[i, 2]), r[i],
        (B[i, 0], B[i, 1], B[i, 2]), H[i], EA[i], w[i], wrap[i],
    )  # fmt: skip
    if res[0] != pulleys.OK:
        return False
    x = res[1]
    for u in range(3):
        exits[i, u] = x[u]
    wrap[i], x_b[i], z_b[i], L[i], h[i, 0], h[i, 1] = res[2], res[3], res[4], res[5], res[6], res[7]
    L0[i], V[i], dV[i], dh[i, 0], dh[i, 1] = res[8], res[9], res[11], res[12], res[13]
    return True


@jit
def exact_newton(x_b, z_b, h, Rb, w_ext, Q, EA, w, max_iter, H, V, work, over=None):
    """Newton on the exact equilibrium of one pose from H (m,) [N] (the simplified solution;
    overwritten with the last iterate), along the row space Q (m, 6) of the simplified
    matrix. Chords x_b, z_b (m,), h, Rb (m, 3), w_ext (6,); writes V (m,) and the work's L0
    (m,) of the last iterate. Returns (converged, a cable's inverse failed, iterations,
    residual |F| of the last evaluation or NaN if none).

    Over pulleys, ``over`` = (anchors, E (m, 3), r (m,), B (m, 3) [m], exits (m, 3), wrap
    (m,), L (m,), dh (m, 2)): each cable is `pulleys.pulley_exact_cable` from its wrap, which
    then writes the exit points and wraps, the free spans' x_b, z_b, L and h, and dh = dh'/dH
    of the last iterate; the work's L0 are the free spans' L0_free."""
    m = x_b.shape[0]
    _, J, JQ, M, F, step, L0, dV = work
    scale = max(math.sqrt(w_ext[0] ** 2 + w_ext[1] ** 2 + w_ext[2] ** 2), 1.0)
    for i in range(m):
        scale = max(scale, H[i])
    residual = math.nan
    iterations = 0
    for it in range(max_iter + 1):
        for i in range(m):
            if over is None:
                L0[i], V[i], dV[i], status = exact_cable(x_b[i], z_b[i], H[i], EA[i], w[i])
                if status != CONVERGED:
                    return False, True, iterations, residual
            elif not _pulley_cable(i, H, EA, w, x_b, z_b, h, V, L0, dV, over):
                return False, True, iterations, residual
        for a in range(6):
            F[a] = 0.0
        for i in range(m):
            fx, fy, fz = -H[i] * h[i, 0], -H[i] * h[i, 1], -V[i]
            F[0] += fx
            F[1] += fy
            F[2] += fz
            F[3] += Rb[i, 1] * fz - Rb[i, 2] * fy
            F[4] += Rb[i, 2] * fx - Rb[i, 0] * fz
            F[5] += Rb[i, 0] * fy - Rb[i, 1] * fx
        acc = 0.0
        for a in range(6):
            F[a] += w_ext[a]
            acc += F[a] * F[a]
        residual = math.sqrt(acc)
        iterations = it
        if residual <= RTOL * scale:
            return True, False, iterations, residual
        if it == max_iter:
            break
        # dF/dH_i = -[h_i + dV_i/dH_i e_z; Rb_i x (h_i + dV_i/dH_i e_z)]
        for i in range(m):
            cx, cy, cz = -h[i, 0], -h[i, 1], -dV[i]
            if over is not None:
                dh = over[7]
                cx -= H[i] * dh[i, 0]
                cy -= H[i] * dh[i, 1]
            J[0, i], J[1, i], J[2, i] = cx, cy, cz
            J[3, i] = Rb[i, 1] * cz - Rb[i, 2] * cy
            J[4, i] = Rb[i, 2] * cx - Rb[i, 0] * cz
            J[5, i] = Rb[i, 0] * cy - Rb[i, 1] * cx
        for a in range(6):
            for b in range(6):
                s = 0.0
                for i in range(m):
                    s += J[a, i] * Q[i, b]
                JQ[a, b] = s
            F[a] = -F[a]
        if not lu_solve(JQ, F, step, M):
            break
        frac = math.inf
        for i in range(m):
            dH = 0.0
            for b in range(6):
                dH += Q[i, b] * step[b]
            dV[i] = dH  # (dV/dH is not needed again before it is recomputed)
            if dH < 0.0:
                frac = min(frac, -0.5 * H[i] / dH)
        frac = min(frac, 1.0)
        for i in range(m):
            H[i] += frac * dV[i]
    return False, False, iterations, residual


@jit
def exact_forces(bounds, converged, H, V, L0, x_b, w, tmin, tmax, tension_A, tension_B, nu):
    """The exact analysis' result from Newton's last iterate: tensions at both ends, nu =
    w x_b / H, and the bounds (on H, or on the tension at B) checked again with a relative
    slack `BOUND_RTOL`. H, V and the tensions become NaN where not ``converged``. Returns
    (status, worst cable or -1, nu_max)."""
    m = H.shape[0]
    status, worst = OK, -1
    worst_v = -math.inf
    for i in range(m):
        tension_B[i] = hypot(H[i], V[i])
        tension_A[i] = hypot(H[i], V[i] - w[i] * L0[i])
        bounded = H[i] if bounds == lin.BOUNDS_H else tension_B[i]
        slack = BOUND_RTOL * tmax[i]
        if not (bounded >= tmin[i] - slack and bounded <= tmax[i] + slack):
            status = BOUND_VIOLATED
        v = max(tmin[i] - bounded, bounded - tmax[i])
        if v > worst_v:
            worst, worst_v = i, v
    if not converged:
        status, worst = NOT_CONVERGED, -1
        for i in range(m):
            H[i] = V[i] = tension_A[i] = tension_B[i] = math.nan
    elif status == OK:
        worst = -1
    return status, worst, lin.validity_nu(w, x_b, H, nu)


@jit
def exact_analysis(
    method, bounds, W, w_ext, x_b, z_b, L, h, Rb, w, EA, tmin, tmax, qp_t, qp_at_lo, qp_at_up,
    qp_flag, max_iter, H, V, tension_A, tension_B, nu, lin_work, work, over=None,
):  # fmt: skip
    """The exact analysis of one pose from its wrench matrix W (6, m), w_ext (6,), chords
    x_b, z_b, L (m,), h, Rb (m, 3): the simplified analysis (`statics.linear_analysis` with
    ``method`` and ``bounds``; qp arguments as there) for the start, then `exact_newton` and
    `exact_forces`. Writes H, V, tension_A, tension_B [N] and nu [-] (m,) (NaN where it
    failed). ``lin_work`` is `statics.linear_work`'s, ``work`` `exact_work`'s.

    Over pulleys, ``over`` = (anchors, E (m, 3), r (m,), attachments (m, 3), p (3,), R
    (3, 3), B (m, 3), u (m, 3), exits (m, 3), wrap (m,), straight (m, 3), straight_wrap (m,),
    dh (m, 2)), the pose's geometry (`geometry.pose`) with W and the chords at the straight
    construction's exit points ``straight``, ``straight_wrap`` (`statics.pose_pulleys`): the
    start is `statics.simplified_over_pulleys`, and exits, wrap, the chords, h and u (from the
    exit points at the start) hold the exact cables' exit points and free spans on return.

    Returns (status, iterations, detail, residual, nu_max, start): the exact status, Newton's
    iterations, the detail of `DETAIL_ROW`, |F| at the last iterate (NaN without a start),
    nu_max (NaN where not converged) and the simplified start's result tuple (status,
    distribution status, cable, value, bound, flag, residual).
    """
    A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed = lin_work
    if over is None:
        start = lin.linear_analysis(
            lin.SIMPLIFIED, method, bounds, W, w_ext, x_b, z_b, L, Rb, w, tmin, tmax,
            qp_t, qp_at_lo, qp_at_up, qp_flag, H, V, tension_A, tension_B,
            A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed,
        )  # fmt: skip
    else:
        anchors, E, r, attachments, p, R, B, u, exits, wrap, straight, straight_wrap, dh = over
        start = lin.simplified_over_pulleys(
            method, bounds, anchors, E, r, attachments, p, R, Rb, B, u, h, x_b, z_b, L, W,
            w_ext, w, tmin, tmax, qp_t, qp_at_lo, qp_at_up, qp_flag, H, V, tension_A,
            tension_B, lin_work, straight, straight_wrap, exits, wrap,
        )[:7]  # fmt: skip
    m = x_b.shape[0]
    if start[0] != OK:
        for i in range(m):
            nu[i] = math.nan
        return NO_START, 0, -1, math.nan, math.nan, start
    Q = work[0]
    if dist.householder(A, X, Vq):
        dist.row_basis(Vq, Q, vec[0])
    else:  # (a simplified success has full rank)
        Q[:] = math.nan
    if over is None:
        converged, failed, iterations, residual = exact_newton(
            x_b, z_b, h, Rb, w_ext, Q, EA, w, max_iter, H, V, work
        )
    else:
        converged, failed, iterations, residual = exact_newton(
            x_b, z_b, h, Rb, w_ext, Q, EA, w, max_iter, H, V, work,
            (anchors, E, r, B, exits, wrap, L, dh),
        )  # fmt: skip
    status, worst, nu_max = exact_forces(
        bounds, converged, H, V, work[6], x_b, w, tmin, tmax, tension_A, tension_B, nu
    )
    if status == NOT_CONVERGED:
        worst = 1 if failed else 0
        nu_max = math.nan
    return status, iterations, worst, residual, nu_max, start


@jit
def exact_analysis_batch(
    method, bounds, exits, attachments, c, points, from_com, euler, weight, applied, w, EA,
    tmin, tmax, qp_t, qp_at_lo, qp_at_up, qp_flag, max_iter, origin, chords, forces, codes,
    reals, success, over=None,
):  # fmt: skip
    """`exact_analysis` of n poses (the pose inputs of `statics.linear_analysis_batch`, with
    EA (m,) [N]; for `distribution.QP` the simplified start's QP solutions, (n, m) and (n,),
    else arrays of 1 row).

    Writes origin (n, 3) [m], chords (3, n, m) [x_b, z_b, L], forces (5, n, m) [the rows of
    `statics.linear_analysis_batch`: H, V, tension_A, tension_B [N], nu [-]], codes
    (`CODE_ROWS`, n) int64 and reals (4, n) (the rows above), success (n,) (Newton
    converged). Returns (first pose, cable with L = 0 or -1, -1; the number of poses whose
    status is not OK; the number of converged poses with a cable of x_b <= 0 or H <= 0).

    A fifth value: (-1, -1, 0) without pulleys.

    Over pulleys, ``over`` = (E (m, 3), r (m,), exit_points (n, m, 3), wrap (n, m), B_out
    (n, m, 3)), ``exits`` then the anchors (1 row): each pose's exit points and wraps (the
    exact cables', or the straight construction's where the start failed, the last
    iterate's where Newton did) and attachment points are written, the chords are the free
    spans', and the fifth value returned is the first pose, cable and `pulleys` status where
    the straight construction failed (B on a swivel axis or inside a pulley), or (-1, -1, 0).
    """
    n, m = origin.shape[0], attachments.shape[0]
    R, Rc, p, Rb, B, u, h, x_b, z_b, L, W, w_ext = lin.pose_work(m)
    lin_work = lin.linear_work(m)
    work = exact_work(m)
    qp = method == dist.QP
    bad_pose, bad_cable = -1, -1
    failed = 0
    nonpositive = 0
    pulley_bad = (-1, -1, 0)
    if over is not None:
        ex, wr, straight, straight_wrap = (
            np.empty((m, 3)),
            np.empty(m),
            np.empty((m, 3)),
            np.empty(m),
        )
        dh = np.empty((m, 2))
    for k in range(n):
        anchors = exits[min(k, exits.shape[0] - 1)]
        first = geo.pose(
            anchors, attachments, c, points[min(k, points.shape[0] - 1)],
            from_com, euler[min(k, euler.shape[0] - 1)], weight[min(k, weight.shape[0] - 1)],
            applied[min(k, applied.shape[0] - 1)], R, Rc, p, Rb, B, u, h, x_b, z_b, L, W, w_ext,
        )  # fmt: skip
        if over is not None:
            first, bad, bad_status = lin.pose_pulleys(
                anchors, over[0], over[1], attachments, p, R, Rb, B, u, h, x_b, z_b, L, W,
                straight, straight_wrap,
            )  # fmt: skip
            if bad >= 0 and pulley_bad[0] < 0:
                pulley_bad = (k, bad, bad_status)
        if first >= 0 and bad_pose < 0:
            bad_pose, bad_cable = k, first
        q = k if qp else 0
        if over is None:
            status, iterations, detail, residual, nu_max, start = exact_analysis(
                method, bounds, W, w_ext, x_b, z_b, L, h, Rb, w, EA, tmin, tmax,
                qp_t[q], qp_at_lo[q], qp_at_up[q], qp_flag[q], max_iter,
                forces[lin.H_ROW, k], forces[lin.V_ROW, k], forces[lin.TENSION_A_ROW, k],
                forces[lin.TENSION_B_ROW, k], forces[lin.NU_ROW, k], lin_work, work,
            )  # fmt: skip
        else:
            status, iterations, detail, residual, nu_max, start = exact_analysis(
                method, bounds, W, w_ext, x_b, z_b, L, h, Rb, w, EA, tmin, tmax,
                qp_t[q], qp_at_lo[q], qp_at_up[q], qp_flag[q], max_iter,
                forces[lin.H_ROW, k], forces[lin.V_ROW, k], forces[lin.TENSION_A_ROW, k],
                forces[lin.TENSION_B_ROW, k], forces[lin.NU_ROW, k], lin_work, work,
                (anchors, over[0], over[1], attachments, p, R, B, u, ex, wr, straight,
                 straight_wrap, dh),
            )  # fmt: skip
            exit_points, wrap, B_out = over[2], over[3], over[4]
            for i in range(m):
                wrap[k, i] = wr[i]
                for j in range(3):
                    exit_points[k, i, j] = ex[i, j]
                    B_out[k, i, j] = B[i, j]
        for j in range(3):
            origin[k, j] = p[j]
        positive = True
        for i in range(m):
            chords[0, k, i] = x_b[i]
            chords[1, k, i] = z_b[i]
            chords[2, k, i] = L[i]
            positive = positive and x_b[i] > 0.0 and forces[lin.H_ROW, k, i] > 0.0
        converged = status == OK or status == BOUND_VIOLATED
        success[k] = converged
        failed += status != OK
        nonpositive += converged and not positive
        codes[STATUS_ROW, k] = status
        codes[DIST_STATUS_ROW, k] = start[1]
        codes[CABLE_ROW, k] = start[2]
        codes[FLAG_ROW, k] = start[5]
        codes[START_ROW, k] = start[0]
        codes[ITERATIONS_ROW, k] = iterations
        codes[DETAIL_ROW, k] = detail
        reals[VALUE_ROW, k] = start[3]
        reals[BOUND_ROW, k] = start[4]
        reals[RESIDUAL_ROW, k] = residual
        reals[NU_MAX_ROW, k] = nu_max
    return bad_pose, bad_cable, failed, nonpositive, pulley_bad
