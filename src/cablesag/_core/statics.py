"""The massless and simplified static analyses of one pose, and the wrench feasibility of a
batch of poses: kernels of one pose, and batches that loop over them.

Massless: W t = -w_ext with bounds on the tensions t; H = t x_b / L, V = t z_b / L.
Simplified (eq. 20, 23): V = H z_b / x_b + w L / 2 makes the equilibrium linear in H,
W diag(L / x_b) H = -w_ext + sum_i (w_i L_i / 2) [e_z; Rb_i x e_z], with bounds on H (eq. 24)
or on the tension at B. Forces are those of ``docs/glossary.md``: the force of cable i on the
platform is -(H_i h_i + V_i e_z). Codes: analyses MASSLESS, SIMPLIFIED; bounds BOUNDS_H,
BOUNDS_TENSION_B; per-pose status OK, DISTRIBUTION_FAILED, VERTICAL_CABLE, PULLEY_FAILED (the
values of ``cablesag.statics.analysis.STATUS_*``).

Swivel pulleys (docs/pulleys.md): the batch kernels take the pulleys' entry directions E (m, 3)
and radii r (m,) (of length 0: no pulleys, the exit points are the ``exits`` given). With
pulleys the exit points are computed per pose from the anchors given as ``exits``: the massless
analysis' cables are straight, so CASPR's construction is exact for them; the simplified
analysis' cables (eq. 20) leave their pulleys along their own tangent, which depends on H, so
the analysis and its exit points are iterated to a fixed point: the analysis at the straight
exit points gives H, its cables' exit points at H (`pulleys.pose_sagging_exits`) give the next
analysis, until the exit points move by at most `pulleys.EXIT_TOL` (1e-12 m).
"""

from __future__ import annotations

import math

import numpy as np

from cablesag._core import distribution as dist
from cablesag._core import geometry as geo
from cablesag._core import pulleys
from cablesag._core._jit import jit
from cablesag._core.special import EPS

MASSLESS, SIMPLIFIED = 0, 1
BOUNDS_H, BOUNDS_TENSION_B = 0, 1
OK, DISTRIBUTION_FAILED, VERTICAL_CABLE = 0, 1, 2
# A simplified analysis whose exit points over the pulleys did not settle: CABLE_ROW names the
# cable and FLAG_ROW holds `pulleys.sagging_exit`'s status there (or -1 and
# `QP_ACTIVE_SET_CHANGED`); VALUE_ROW the last move of the exit points [m].
PULLEY_FAILED = 6
# The QP's active set, found at the straight exit points, did not solve the system at the
# sagging ones (the QP ran once, in Python, before the iteration).
QP_ACTIVE_SET_CHANGED = 100
# Relative residual |A t - rhs| above which a polished QP solution counts as not polished.
QP_POLISH_RTOL = 1e-9
# [m] below this span a cable counts as vertical (L / x_b breaks down).
X_B_MIN = 1e-9
# Rows of the forces array of `linear_analysis_batch`, and of its per-pose codes and reals.
H_ROW, V_ROW, TENSION_A_ROW, TENSION_B_ROW, NU_ROW = 0, 1, 2, 3, 4
STATUS_ROW, DIST_STATUS_ROW, CABLE_ROW, FLAG_ROW, ITERATIONS_ROW = 0, 1, 2, 3, 4
VALUE_ROW, BOUND_ROW, RESIDUAL_ROW, NU_MAX_ROW = 0, 1, 2, 3


@jit
def h_within_tension(a, c, T):
    """The largest H >= 0 [N] with sqrt(H^2 + (a H + c)^2) <= T [N], or -1.0 if no H >= 0
    qualifies. With a = z_b / x_b and c = w L / 2 that is the tension at B of a simplified
    cable (eq. 20); with a = |z_b| / x_b the larger of its two end tensions."""
    k = 1.0 + a * a
    disc = k * T * T - c * c
    if not disc >= 0.0:
        return -1.0
    root = (math.sqrt(disc) - a * c) / k
    return root if root >= 0.0 else -1.0


@jit
def massless_system(W, w_ext, tmin, tmax, A, rhs, lo, up):
    """W t = -w_ext with tmin <= t <= tmax: writes A (6, m), rhs (6,), lo, up (m,)."""
    for a in range(6):
        rhs[a] = -w_ext[a]
        for i in range(W.shape[1]):
            A[a, i] = W[a, i]
    for i in range(W.shape[1]):
        lo[i] = tmin[i]
        up[i] = tmax[i]


@jit
def simplified_system(W, x_b, L, Rb, w, w_ext, A, rhs):
    """The system of eq. 23: A = W diag(L / x_b) (6, m) [-], rhs = -w_ext + sum_i (w_i L_i / 2)
    [e_z; Rb_i x e_z] (6,) [N, N m]. A vertical cable (x_b < `X_B_MIN`) gets the column of
    x_b = 1 m; returns True if there is one (the analysis is undefined there)."""
    vertical = False
    fz = mx = my = 0.0
    for i in range(W.shape[1]):
        span = x_b[i]
        if span < X_B_MIN:
            vertical = True
            span = 1.0
        ratio = L[i] / span
        for a in range(6):
            A[a, i] = W[a, i] * ratio
        half = 0.5 * w[i] * L[i]  # w_i L_i / 2 [N]
        fz += half
        mx += half * Rb[i, 1]  # Rb x e_z = (Rb_y, -Rb_x, 0)
        my -= half * Rb[i, 0]
    rhs[0] = -w_ext[0]
    rhs[1] = -w_ext[1]
    rhs[2] = fz - w_ext[2]
    rhs[3] = mx - w_ext[3]
    rhs[4] = my - w_ext[4]
    rhs[5] = -w_ext[5]
    return vertical


@jit
def simplified_bounds(bounds, x_b, z_b, L, w, tmin, tmax, lo, up):
    """Bounds on H of the simplified analysis: the tension limits themselves (`BOUNDS_H`,
    eq. 24), or turned exactly into limits on H so that the tension at B stays within them
    (`BOUNDS_TENSION_B`; the rising branch of the convex tension, 0 where any H >= 0 passes
    the lower limit, -1 where none meets the upper one). Writes lo, up (m,) [N]."""
    for i in range(x_b.shape[0]):
        if bounds == BOUNDS_H:
            lo[i] = tmin[i]
            up[i] = tmax[i]
            continue
        span = x_b[i] if x_b[i] >= X_B_MIN else 1.0
        slope = z_b[i] / span
        half = 0.5 * w[i] * L[i]
        lo[i] = max(h_within_tension(slope, half, tmin[i]), 0.0)
        up[i] = h_within_tension(slope, half, tmax[i])


@jit
def linear_forces(analysis, ok, t, x_b, z_b, L, w, H, V, tension_A, tension_B):
    """Cable forces of one pose from the distribution's unknowns t (m,): tensions (massless) or
    H (simplified, eq. 20). Writes H, V, tension_A, tension_B (m,) [N]; NaN where not ``ok``.
    The simplified cable weighs w L, half of it at each end."""
    for i in range(t.shape[0]):
        if not ok:
            H[i] = V[i] = tension_A[i] = tension_B[i] = math.nan
            continue
        if analysis == MASSLESS:
            H[i] = t[i] * x_b[i] / L[i]
            V[i] = t[i] * z_b[i] / L[i]
            tension_A[i] = tension_B[i] = t[i]
        else:
            span = x_b[i] if x_b[i] >= X_B_MIN else 1.0
            half = 0.5 * w[i] * L[i]
            H[i] = t[i]
            V[i] = t[i] * (z_b[i] / span) + half
            tension_B[i] = math.hypot(t[i], V[i])
            tension_A[i] = math.hypot(t[i], V[i] - 2.0 * half)


@jit
def linear_analysis(
    analysis, method, bounds, W, w_ext, x_b, z_b, L, Rb, w, tmin, tmax,
    qp_t, qp_at_lo, qp_at_up, qp_flag,
    H, V, tension_A, tension_B, A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed,
):  # fmt: skip
    """The massless or simplified analysis of one pose, from its wrench matrix W (6, m), w_ext
    (6,) and chords x_b, z_b, L (m,), Rb (m, 3).

    Builds the system (`massless_system` or `simplified_system` with `simplified_bounds`) into
    A, rhs, lo, up, runs `distribution.distribute` (``method``; the qp arguments as there) and
    writes the forces H, V, tension_A, tension_B (m,) [N] (`linear_forces`). The rest is work
    space (see `distribution.distribute`). Returns (status, distribution status, cable, value,
    bound, flag, residual): the status OK, DISTRIBUTION_FAILED or VERTICAL_CABLE, the
    distribution's own status and details (`distribution.distribute`), and the norm of the
    analysis' own equilibrium A t - rhs at the solution [N, N m mixed] (NaN where it failed).
    """
    vertical = False
    if analysis == MASSLESS:
        massless_system(W, w_ext, tmin, tmax, A, rhs, lo, up)
    else:
        vertical = simplified_system(W, x_b, L, Rb, w, w_ext, A, rhs)
        simplified_bounds(bounds, x_b, z_b, L, w, tmin, tmax, lo, up)
    d_status, _, cable, value, bound, flag = dist.distribute(
        A, rhs, lo, up, method, qp_t, qp_at_lo, qp_at_up, qp_flag, t, t_p, N, lam, X, Vq, Wf,
        vec, fixed,
    )  # fmt: skip
    ok = d_status == dist.SUCCESS and not vertical
    linear_forces(analysis, ok, t, x_b, z_b, L, w, H, V, tension_A, tension_B)
    status = OK if ok else (VERTICAL_CABLE if vertical else DISTRIBUTION_FAILED)
    residual = math.nan
    if ok:
        acc = 0.0
        for a in range(6):
            r = -rhs[a]
            for i in range(t.shape[0]):
                r += A[a, i] * t[i]
            acc += r * r
        residual = math.sqrt(acc)
    return status, d_status, cable, value, bound, flag, residual


@jit
def within_band(tension_A, tension_B, low, high):
    """Whether both end tensions (m,) [N] of each cable lie in its band [low, high] (m,) [N]
    (False where a tension is NaN): one pose's `Robot.within_limits`, (m,) bool."""
    out = np.empty(tension_A.shape[0], dtype=np.bool_)
    for i in range(out.shape[0]):
        a, b = tension_A[i], tension_B[i]
        out[i] = a >= low[i] and b >= low[i] and a <= high[i] and b <= high[i]
    return out


@jit
def validity_nu(w, x_b, H, nu):
    """The validity indicator nu = w x_b / H (eq. 21) of each cable, written into nu (m,) [-],
    and its largest value (eq. 35; NaN spreads, as numpy's max)."""
    nu_max = -math.inf
    for i in range(x_b.shape[0]):
        nu[i] = w[i] * x_b[i] / H[i]
        if nu_max == nu_max and not nu[i] <= nu_max:
            nu_max = nu[i]
    return nu_max


# --------------------------------------------------------------------------------------------
# Batches over poses. Pose inputs (``exits`` (1 or n, m, 3) [m], ``points`` (1 or n, 3) [m]: the
# centre of mass where ``from_com``, else the platform origin; ``euler`` (1 or n, 3) [rad];
# ``weight`` (1 or n,) -M g [N]; ``applied`` (1 or n, 6) [N, N m]) have 1 or n rows.


@jit
def pose_work(m):
    """Work arrays of `geometry.pose` for m cables: R, Rc, origin, Rb, B, u, h, x_b, z_b, L, W,
    w_ext."""
    return (
        np.empty((3, 3)), np.empty(3), np.empty(3), np.empty((m, 3)), np.empty((m, 3)),
        np.empty((m, 3)), np.empty((m, 3)), np.empty(m), np.empty(m), np.empty(m),
        np.empty((6, m)), np.empty(6),
    )  # fmt: skip


@jit
def pose_pulleys(anchors, E, r, attachments, p, R, Rb, B, u, h, x_b, z_b, L, W, exits, wrap):
    """The straight exit points of one pose over its pulleys (B from `geometry.pose`), and the
    chords and wrench matrix from them. Returns (`geometry.chords`' zero-length cable or -1,
    the first cable whose straight construction failed or -1, its status)."""
    bad, bad_status = pulleys.pose_straight_exits(anchors, E, r, B, exits, wrap)
    first = geo.chords(exits, attachments, p, R, Rb, B, u, h, x_b, z_b, L)
    geo.wrench_matrix(u, Rb, W)
    return first, bad, bad_status


@jit
def _chords_from(exits, attachments, p, R, Rb, B, u, h, x_b, z_b, L, W):
    """The chords and the wrench matrix of one pose from its exit points."""
    geo.chords(exits, attachments, p, R, Rb, B, u, h, x_b, z_b, L)
    geo.wrench_matrix(u, Rb, W)


@jit
def linear_work(m):
    """Work arrays of `linear_analysis` for m cables: A, rhs, lo, up, t, t_p, N, lam and
    `distribution.distribute_work`'s X, Vq, Wf, vec, fixed."""
    X, Vq, Wf, vec, fixed = dist.distribute_work(6, m)
    return (
        np.empty((6, m)), np.empty(6), np.empty(m), np.empty(m), np.empty(m), np.empty(m),
        np.empty((m, m - 6)), np.empty(m - 6), X, Vq, Wf, vec, fixed,
    )  # fmt: skip


@jit
def simplified_over_pulleys(
    method, bounds, anchors, pulley_e, pulley_r, attachments, p, R, Rb, B, u, h, x_b, z_b, L,
    W, w_ext, w, tmin, tmax, qp_t, qp_at_lo, qp_at_up, qp_flag, H_k, V_k, tA_k, tB_k,
    lin_work, straight, straight_wrap, ex, wr,
):  # fmt: skip
    """The simplified analysis of one pose over its pulleys (the module text's fixed point),
    from the straight construction's exit points ``straight`` (m, 3) and wraps
    ``straight_wrap`` (m,), with the chords and wrench matrix W at them (`pose_pulleys`): the
    analysis there, then its cables' exit points at its H and the analysis again until the
    exit points move by at most `pulleys.EXIT_TOL`. Writes the forces H_k, V_k, tA_k, tB_k
    (m,) [N] (NaN where it failed), the exit points ex (m, 3) [m] and wraps wr (m,) [rad] (the
    straight ones where it failed), and the chords and W at them; the pose arguments are
    those of `geometry.pose`, the qp ones of one pose, ``lin_work`` `linear_work`'s (its A
    holds the simplified matrix at the exit points on return). Returns `linear_analysis`'
    tuple and the exit points' iterations."""
    A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed = lin_work
    m = attachments.shape[0]
    qp = method == dist.QP
    status, d_status, cable, value, bound, flag, residual = linear_analysis(
        SIMPLIFIED, method, bounds, W, w_ext, x_b, z_b, L, Rb, w, tmin, tmax,
        qp_t, qp_at_lo, qp_at_up, qp_flag, H_k, V_k, tA_k, tB_k,
        A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed,
    )  # fmt: skip
    iterations = 0
    ex[:] = straight
    wr[:] = straight_wrap
    if status == OK:
        scale = 0.0
        for i in range(m):
            for j in range(3):
                scale = max(scale, abs(B[i, j]), abs(anchors[i, j]))
        tol = max(pulleys.EXIT_TOL, 16.0 * EPS * scale)
        settled = False
        moved = math.inf
        for _ in range(pulleys.EXIT_MAX_ITER):
            iterations += 1
            moved, bad, bad_status = pulleys.pose_sagging_exits(
                anchors, pulley_e, pulley_r, B, H_k, w, ex, wr
            )
            if bad >= 0:
                status, cable, flag, value = PULLEY_FAILED, bad, bad_status, moved
                break
            _chords_from(ex, attachments, p, R, Rb, B, u, h, x_b, z_b, L, W)
            status, d_status, cable, value, bound, flag, residual = linear_analysis(
                SIMPLIFIED, method, bounds, W, w_ext, x_b, z_b, L, Rb, w, tmin, tmax,
                qp_t, qp_at_lo, qp_at_up, qp_flag, H_k, V_k, tA_k, tB_k,
                A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed,
            )  # fmt: skip
            if status != OK:
                break
            if qp:
                size = 0.0
                for a in range(6):
                    size = max(size, abs(rhs[a]))
                for i in range(m):
                    size = max(size, abs(up[i]))
                if not residual <= QP_POLISH_RTOL * size:
                    status, cable, flag, value = PULLEY_FAILED, -1, QP_ACTIVE_SET_CHANGED, 0.0
                    break
            if moved <= tol:
                settled = True
                break
        if status == OK and not settled:
            status, cable, flag, value = PULLEY_FAILED, -1, pulleys.NOT_CONVERGED, moved
        if status != OK:  # back to the straight exit points, without forces
            ex[:] = straight
            wr[:] = straight_wrap
            _chords_from(ex, attachments, p, R, Rb, B, u, h, x_b, z_b, L, W)
            for i in range(m):
                H_k[i] = V_k[i] = tA_k[i] = tB_k[i] = math.nan
            residual = math.nan
    return status, d_status, cable, value, bound, flag, residual, iterations


@jit
def linear_analysis_batch(
    analysis, method, bounds, exits, attachments, c, points, from_com, euler, weight, applied,
    pulley_e, pulley_r, w, tmin, tmax, qp_t, qp_at_lo, qp_at_up, qp_flag, origin, chords,
    forces, codes, reals, success, exit_points, wrap, B_out,
):  # fmt: skip
    """`linear_analysis` of n poses (see the batch inputs above; ``c`` (3,) the centre of mass
    in the platform frame [m]; w, tmin, tmax (m,); for `distribution.QP` the solver's results
    qp_t, qp_at_lo, qp_at_up (n, m) and qp_flag (n,), else arrays of 1 row).

    With pulleys (``pulley_e`` (m, 3), ``pulley_r`` (m,); ``exits`` then the anchors, 1 row)
    the exit points are the straight construction's (massless) or the simplified cables' own
    (the fixed point of the module text; `distribution.QP` keeps the active set that the
    solver found at the straight exit points, and a pose whose system it no longer solves is
    `PULLEY_FAILED`); they are written into exit_points (n, m, 3) [m] with the wrap angles
    (n, m) [rad] and the attachment points into B_out (n, m, 3) [m]. Without pulleys (length
    0) those three have a leading 0.

    Writes origin (n, 3) [m], chords (3, n, m) [x_b, z_b, L of the free spans, m], forces
    (5, n, m) [rows H_ROW, V_ROW, TENSION_A_ROW, TENSION_B_ROW [N], and NU_ROW: the validity
    indicator nu = w x_b / H (eq. 21) [-]], codes (5, n) int64 [STATUS_ROW, DIST_STATUS_ROW,
    CABLE_ROW, FLAG_ROW, ITERATIONS_ROW: the exit points' iterations, 0 without pulleys and
    for the massless analysis], reals (4, n) [VALUE_ROW, BOUND_ROW, RESIDUAL_ROW, NU_MAX_ROW: the
    largest nu of the pose (eq. 35)] and success (n,) bool (status OK). All forces and nu are
    NaN where the status is not OK (and the exit points there are the straight ones). Returns
    the first pose and cable whose B_i lies on its exit point (L = 0), or (-1, -1); the number
    of poses whose status is not OK; the number of those OK with a cable of x_b <= 0 or
    H <= 0 (the cable models' inverses need x_b > 0 and H > 0); and the first pose, cable and
    `pulleys` status where the straight construction failed (B on the swivel axis or inside
    the circle), or (-1, -1, 0).
    """
    n, m = origin.shape[0], attachments.shape[0]
    R, Rc, p, Rb, B, u, h, x_b, z_b, L, W, w_ext = pose_work(m)
    lin_work = linear_work(m)
    A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed = lin_work
    with_pulleys = pulley_r.shape[0] > 0
    straight = np.empty((m, 3))
    straight_wrap = np.empty(m)
    ex = np.empty((m, 3))
    wr = np.empty(m)
    qp = method == dist.QP
    bad_pose, bad_cable = -1, -1
    pulley_pose, pulley_cable, pulley_status = -1, -1, 0
    failed = 0
    nonpositive = 0
    for k in range(n):
        anchors = exits[min(k, exits.shape[0] - 1)]
        first = geo.pose(
            anchors, attachments, c, points[min(k, points.shape[0] - 1)],
            from_com, euler[min(k, euler.shape[0] - 1)], weight[min(k, weight.shape[0] - 1)],
            applied[min(k, applied.shape[0] - 1)], R, Rc, p, Rb, B, u, h, x_b, z_b, L, W, w_ext,
        )  # fmt: skip
        if with_pulleys:
            first, bad, bad_status = pose_pulleys(
                anchors, pulley_e, pulley_r, attachments, p, R, Rb, B, u, h, x_b, z_b, L, W,
                straight, straight_wrap,
            )  # fmt: skip
            if bad >= 0 and pulley_pose < 0:
                pulley_pose, pulley_cable, pulley_status = k, bad, bad_status
        if first >= 0 and bad_pose < 0:
            bad_pose, bad_cable = k, first
        q = k if qp else 0
        H_k, V_k = forces[H_ROW, k], forces[V_ROW, k]
        tA_k, tB_k = forces[TENSION_A_ROW, k], forces[TENSION_B_ROW, k]
        if with_pulleys and analysis == SIMPLIFIED:
            status, d_status, cable, value, bound, flag, residual, iterations = (
                simplified_over_pulleys(
                    method, bounds, anchors, pulley_e, pulley_r, attachments, p, R, Rb, B, u,
                    h, x_b, z_b, L, W, w_ext, w, tmin, tmax, qp_t[q], qp_at_lo[q],
                    qp_at_up[q], qp_flag[q], H_k, V_k, tA_k, tB_k, lin_work, straight,
                    straight_wrap, ex, wr,
                )
            )  # fmt: skip
        else:
            status, d_status, cable, value, bound, flag, residual = linear_analysis(
                analysis, method, bounds, W, w_ext, x_b, z_b, L, Rb, w, tmin, tmax,
                qp_t[q], qp_at_lo[q], qp_at_up[q], qp_flag[q], H_k, V_k, tA_k, tB_k,
                A, rhs, lo, up, t, t_p, N, lam, X, Vq, Wf, vec, fixed,
            )  # fmt: skip
            iterations = 0
            if with_pulleys:
                ex[:] = straight
                wr[:] = straight_wrap
        if with_pulleys:
            for i in range(m):
                wrap[k, i] = wr[i]
                for j in range(3):
                    exit_points[k, i, j] = ex[i, j]
                    B_out[k, i, j] = B[i, j]
        for j in range(3):
            origin[k, j] = p[j]
        for i in range(m):
            chords[0, k, i] = x_b[i]
            chords[1, k, i] = z_b[i]
            chords[2, k, i] = L[i]
        failed += status != OK
        success[k] = status == OK
        positive = True
        nu_max = validity_nu(w, x_b, forces[H_ROW, k], forces[NU_ROW, k])
        for i in range(m):
            positive = positive and x_b[i] > 0.0 and forces[H_ROW, k, i] > 0.0
        reals[NU_MAX_ROW, k] = nu_max if status == OK else math.nan
        nonpositive += status == OK and not positive
        codes[STATUS_ROW, k] = status
        codes[DIST_STATUS_ROW, k] = d_status
        codes[CABLE_ROW, k] = cable
        codes[FLAG_ROW, k] = flag
        codes[ITERATIONS_ROW, k] = iterations
        reals[VALUE_ROW, k] = value
        reals[BOUND_ROW, k] = bound
        reals[RESIDUAL_ROW, k] = residual
    return bad_pose, bad_cable, failed, nonpositive, pulley_pose, pulley_cable, pulley_status


@jit
def system_batch(
    analysis, bounds, exits, attachments, c, points, from_com, euler, weight, applied, pulley_e,
    pulley_r, w, tmin, tmax, A, rhs, lo, up, vertical, h, Rb, w_ext,
):  # fmt: skip
    """The system of `linear_analysis` for n poses, and the pose arrays the exact analysis
    reads: writes A (n, 6, m), rhs (n, 6), lo, up (n, m), vertical (n,) bool, h, Rb (n, m, 3)
    and w_ext (n, 6). With pulleys (``pulley_r`` of length m), at the straight construction's
    exit points. Returns `linear_analysis_batch`'s first zero-length cable."""
    n, m = A.shape[0], attachments.shape[0]
    R, Rc, p, _, B, u, _, x_b, z_b, L, W, _ = pose_work(m)
    ex = np.empty((m, 3))
    wr = np.empty(m)
    bad_pose, bad_cable = -1, -1
    for k in range(n):
        anchors = exits[min(k, exits.shape[0] - 1)]
        first = geo.pose(
            anchors, attachments, c, points[min(k, points.shape[0] - 1)],
            from_com, euler[min(k, euler.shape[0] - 1)], weight[min(k, weight.shape[0] - 1)],
            applied[min(k, applied.shape[0] - 1)], R, Rc, p, Rb[k], B, u, h[k], x_b, z_b, L, W,
            w_ext[k],
        )  # fmt: skip
        if pulley_r.shape[0] > 0:
            first, _, _ = pose_pulleys(
                anchors, pulley_e, pulley_r, attachments, p, R, Rb[k], B, u, h[k], x_b, z_b,
                L, W, ex, wr,
            )  # fmt: skip
        if first >= 0 and bad_pose < 0:
            bad_pose, bad_cable = k, first
        if analysis == MASSLESS:
            massless_system(W, w_ext[k], tmin, tmax, A[k], rhs[k], lo[k], up[k])
            vertical[k] = False
        else:
            vertical[k] = simplified_system(W, x_b, L, Rb[k], w, w_ext[k], A[k], rhs[k])
            simplified_bounds(bounds, x_b, z_b, L, w, tmin, tmax, lo[k], up[k])
    return bad_pose, bad_cable


@jit
def simplified_system_batch(W, x_b, L, Rb, w):
    """`simplified_system` of n poses without the external wrench: W (1 or n, 6, m), x_b, L
    (1 or n, m), Rb (1 or n, m, 3), w (m,). Returns A (n, 6, m) and the wrench of the carried
    weights sum_i (w_i L_i / 2) [e_z; Rb_i x e_z] (n, 6) [N, N m] (the right-hand side is it
    minus w_ext)."""
    n = geo.batch_size(W.shape[0], x_b.shape[0], L.shape[0], Rb.shape[0])
    m = W.shape[2]
    A = np.empty((n, 6, m))
    carried = np.empty((n, 6))
    zero = np.zeros(6)
    for k in range(n):
        simplified_system(
            W[min(k, W.shape[0] - 1)], x_b[min(k, x_b.shape[0] - 1)], L[min(k, L.shape[0] - 1)],
            Rb[min(k, Rb.shape[0] - 1)], w, zero, A[k], carried[k],
        )  # fmt: skip
    return A, carried


# --------------------------------------------------------------------------------------------
# Wrench feasibility of poses (the workspace sweeps)


@jit
def validity_bounds(analysis, nu_min, eta_max, x_b, z_b, L, w, EA, tmin, tmax, lo, up):
    """Bounds raised to the validity limit nu = w x_b / H <= nu_min (eq. 25) and lowered so
    that the larger end tension stays below eta_max EA (eq. 36); NaN limits are not applied.

    Massless (H = t x_b / L): t >= w L / nu_min and t <= eta_max EA. Simplified: H >= w x_b /
    nu_min and sqrt(H^2 + (H |z_b| / x_b + w L / 2)^2) <= eta_max EA. Writes lo, up (m,) [N].
    """
    for i in range(x_b.shape[0]):
        lo[i] = tmin[i]
        up[i] = tmax[i]
        if analysis == MASSLESS:
            if nu_min == nu_min:
                lo[i] = max(lo[i], w[i] * L[i] / nu_min)
            if eta_max == eta_max:
                up[i] = min(up[i], eta_max * EA[i])
            continue
        span = x_b[i] if x_b[i] >= X_B_MIN else 1.0
        if nu_min == nu_min:
            lo[i] = max(lo[i], w[i] * span / nu_min)
        if eta_max == eta_max:
            limit = h_within_tension(abs(z_b[i]) / span, 0.5 * w[i] * L[i], eta_max * EA[i])
            up[i] = min(up[i], limit)


@jit
def feasibility_batch(
    exits, attachments, c, pulley_e, pulley_r, com, R, wrenches, w, EA, tmin, tmax, analyses,
    nu_min, eta_max, margin, masks, margins,
):  # fmt: skip
    """Wrench feasibility of n centre-of-mass positions at one orientation, for K sets of
    bounds, against every wrench of a set.

    ``exits`` (1 or n, m, 3), ``attachments`` (m, 3), ``c`` (3,) [m]; with pulleys
    (``pulley_e`` (m, 3), ``pulley_r`` (m,), else of length 0) the exit points are the
    straight construction's from the anchors given as ``exits`` (exact for the massless
    analysis, the simplified one's approximation: docs/workspace.md), and a pose where it
    fails (B on a swivel axis or inside a pulley) is outside every region; ``com`` (n, 3) [m];
    ``R`` (3, 3); ``wrenches`` (v, 6) the external wrenches on the platform [N, N m]; w, EA,
    tmin, tmax (m,); per set k: ``analyses[k]`` (MASSLESS or SIMPLIFIED), ``nu_min[k]`` and
    ``eta_max[k]`` (NaN: none; `validity_bounds`). A pose counts for set k when forces within
    its bounds balance every wrench (the exact test of `distribution.feasibility`, 6 <= m <= 8).
    Updates masks (K, n) bool with ``&=`` and, with ``margin``, margins (K, n) [N] with the
    minimum of the Chebyshev margins (-inf where the analysis is undefined: a vertical cable
    of the simplified analysis, or a rank-deficient matrix), so that a set of orientations is
    one call per orientation.
    """
    n, m, v = com.shape[0], attachments.shape[0], wrenches.shape[0]
    K = analyses.shape[0]
    Rc = np.empty(3)
    geo.rotate(R, c, Rc)
    p = np.empty(3)
    Rb = np.empty((m, 3))
    B = np.empty((m, 3))
    u = np.empty((m, 3))
    h = np.empty((m, 3))
    x_b = np.empty(m)
    z_b = np.empty(m)
    L = np.empty(m)
    W = np.empty((6, m))
    A = np.empty((6, m))
    rhs = np.empty((v, 6))
    X = np.empty((m, 6))
    Vq = np.empty((6, m))
    t_p = np.empty((v, m))
    N = np.empty((m, m - 6))
    y = np.empty(m)
    lo = np.empty(m)
    up = np.empty(m)
    d = np.empty(m)
    half = np.empty(m)
    cables = dist.supports(m, m - 6)
    wanted = np.zeros(2, dtype=np.bool_)
    for s in range(K):
        wanted[analyses[s]] = True
    with_pulleys = pulley_r.shape[0] > 0
    ex = np.empty((m, 3))
    wr = np.empty(m)
    for k in range(n):
        for j in range(3):
            p[j] = com[k, j] - Rc[j]
        anchors = exits[min(k, exits.shape[0] - 1)]
        geo.chords(anchors, attachments, p, R, Rb, B, u, h, x_b, z_b, L)
        geo.wrench_matrix(u, Rb, W)
        if with_pulleys:
            _, bad, _ = pose_pulleys(
                anchors, pulley_e, pulley_r, attachments, p, R, Rb, B, u, h, x_b, z_b, L, W, ex,
                wr,
            )  # fmt: skip
            if bad >= 0:
                for s in range(K):
                    masks[s, k] = False
                    if margin:
                        margins[s, k] = -math.inf
                continue
        for analysis in range(2):
            if not wanted[analysis]:
                continue
            vertical = False
            for j in range(v):
                if analysis == MASSLESS:
                    massless_system(W, wrenches[j], tmin, tmax, A, rhs[j], lo, up)
                else:
                    vertical = simplified_system(W, x_b, L, Rb, w, wrenches[j], A, rhs[j])
            full = not vertical and dist.householder(A, X, Vq)
            if full:
                for j in range(v):
                    dist.min_norm(X, Vq, rhs[j], t_p[j])
                dist.null_basis(Vq, N, y)
            for s in range(K):
                if analyses[s] != analysis:
                    continue
                if not full:
                    masks[s, k] = False
                    if margin:
                        margins[s, k] = -math.inf
                    continue
                validity_bounds(
                    analysis, nu_min[s], eta_max[s], x_b, z_b, L, w, EA, tmin, tmax, lo, up
                )
                for i in range(m):
                    half[i] = 0.5 * (up[i] - lo[i])
                for j in range(v):
                    for i in range(m):
                        d[i] = t_p[j, i] - 0.5 * (lo[i] + up[i])
                    if not margin:
                        if not masks[s, k]:
                            break
                        if not dist.certified(N, d, half):
                            ok, _ = dist.feasibility(N, d, half, False, cables)
                            if not ok:
                                masks[s, k] = False
                        continue
                    ok, worst = dist.feasibility(N, d, half, True, cables)
                    if not ok:
                        masks[s, k] = False
                    margins[s, k] = min(margins[s, k], worst)
