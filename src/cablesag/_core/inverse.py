"""Inverse kinematics of one pose in one kernel: the pose's geometry, the static analyses that
feed the cable models, and each model's inverse (what a prepared `ik_solver` and a one-pose
`inverse_kinematics` run).

The pieces are the kernels of the batches: `geometry.pose`, `statics.linear_analysis`,
`exact.exact_analysis` and `cables.model_inverse`; this module only strings them together for
one pose, in work space carved from one float array (`work_views`), so that a prepared solver
allocates nothing beside its result.

Analyses (their index in the outputs): `MASSLESS` 0, `SIMPLIFIED` 1, `EXACT` 2.
"""

from __future__ import annotations

import math

from cablesag._core import exact as ex
from cablesag._core import geometry as geo
from cablesag._core import statics as lin
from cablesag._core._jit import jit
from cablesag._core.cables import CONVERGED, model_inverse
from cablesag._core.distribution import VEC_ROWS

MASSLESS, SIMPLIFIED, EXACT = lin.MASSLESS, lin.SIMPLIFIED, 2
# Rows of a model's lengths: L0 [m], V, tension_A, tension_B [N], eta = max(tension_A,
# tension_B)/EA [-].
L0_ROW, V_ROW, TENSION_A_ROW, TENSION_B_ROW, ETA_ROW = 0, 1, 2, 3, 4


@jit
def _take(buf, o, n):
    return buf[o : o + n], o + n


@jit
def work_size(m):
    """Floats of `work_views` for m cables."""
    pose = 21 + 21 * m
    linear = 6 + 28 * m + (m - 6) + m * (m - 6) + VEC_ROWS * m
    exact = 84 + 14 * m
    return pose + linear + exact


@jit
def work_views(buf, fixed, m):
    """The work space of `ik_pose` carved from ``buf`` (`work_size`) and ``fixed`` (m,) bool:
    the tuples of `statics.pose_work`, `statics.linear_work` and `exact.exact_work`."""
    o = 0
    R, o = _take(buf, o, 9)
    Rc, o = _take(buf, o, 3)
    p, o = _take(buf, o, 3)
    Rb, o = _take(buf, o, 3 * m)
    B, o = _take(buf, o, 3 * m)
    u, o = _take(buf, o, 3 * m)
    h, o = _take(buf, o, 3 * m)
    x_b, o = _take(buf, o, m)
    z_b, o = _take(buf, o, m)
    L, o = _take(buf, o, m)
    W, o = _take(buf, o, 6 * m)
    w_ext, o = _take(buf, o, 6)
    pose = (
        R.reshape((3, 3)), Rc, p, Rb.reshape((m, 3)), B.reshape((m, 3)), u.reshape((m, 3)),
        h.reshape((m, 3)), x_b, z_b, L, W.reshape((6, m)), w_ext,
    )  # fmt: skip
    A, o = _take(buf, o, 6 * m)
    rhs, o = _take(buf, o, 6)
    lo, o = _take(buf, o, m)
    up, o = _take(buf, o, m)
    t, o = _take(buf, o, m)
    t_p, o = _take(buf, o, m)
    N, o = _take(buf, o, m * (m - 6))
    lam, o = _take(buf, o, m - 6)
    X, o = _take(buf, o, 6 * m)
    Vq, o = _take(buf, o, 6 * m)
    Wf, o = _take(buf, o, 6 * m)
    vec, o = _take(buf, o, VEC_ROWS * m)
    linear = (
        A.reshape((6, m)), rhs, lo, up, t, t_p, N.reshape((m, m - 6)), lam, X.reshape((m, 6)),
        Vq.reshape((6, m)), Wf.reshape((6, m)), vec.reshape((VEC_ROWS, m)), fixed,
    )  # fmt: skip
    Q, o = _take(buf, o, 6 * m)
    J, o = _take(buf, o, 6 * m)
    JQ, o = _take(buf, o, 36)
    M, o = _take(buf, o, 36)
    F, o = _take(buf, o, 6)
    step, o = _take(buf, o, 6)
    L0, o = _take(buf, o, m)
    dV, o = _take(buf, o, m)
    exact = (
        Q.reshape((m, 6)), J.reshape((6, m)), JQ.reshape((6, 6)), M.reshape((6, 6)), F, step,
        L0, dV,
    )  # fmt: skip
    return pose, linear, exact


# Layout of `ik_pose`'s arguments. config (int64): method, bounds, the exact analysis'
# iterations, whether the pose is a centre of mass, the number k of models, then analyses (3,
# 0 or 1), the k models' codes and their k analyses. robot (float64): exits (m, 3),
# attachments (m, 3), w, EA, tmin, tmax (m,) and the centre of mass c (3,). pose (float64):
# the point (3,), the Euler angles (3,), the weight -M g and the applied wrench (6,).
METHOD, BOUNDS, MAX_ITER, FROM_COM, MODELS = 0, 1, 2, 3, 4
CONFIG_HEAD = 8  # (then analyses at 5, 6, 7, the models from 8 on)
POINT, EULER, WEIGHT, APPLIED = 0, 3, 6, 7
POSE_SIZE = 13


# Layout of `ik_pose`'s outputs, for k models. ``rows`` (`out_rows`, m) float64: the chords
# x_b, z_b, L [m]; per analysis a the 5 rows of `statics.linear_analysis_batch`'s forces from
# `FORCES_ROW` + 5 a (H, V, tension_A, tension_B [N], nu [-]); per model j its 5 lengths rows
# from `LENGTHS_ROW` + 5 j (`L0_ROW` .. `ETA_ROW`). ``scalars`` (`scalars_size`) float64: the
# origin (3,) [m], per analysis a the 4 reals of `exact.exact_analysis_batch` from `REALS` + 4
# a, per model j its eta_max at `ETA_MAX` + j. ``ints`` (`ints_size`) int64: per analysis a the
# `exact.CODE_ROWS` codes from CODE_ROWS a, then each model's status per cable (k, m) from
# `STATUS`.
X_B_ROW, Z_B_ROW, L_ROW, FORCES_ROW, LENGTHS_ROW = 0, 1, 2, 3, 18
ORIGIN, REALS, ETA_MAX = 0, 3, 15
STATUS = 3 * ex.CODE_ROWS


@jit
def out_rows(k):
    """Rows of `ik_pose`'s per-cable output for k models."""
    return LENGTHS_ROW + 5 * k


@jit
def scalars_size(k):
    """Floats of `ik_pose`'s per-pose output for k models."""
    return ETA_MAX + k


@jit
def ints_size(m, k):
    """Ints of `ik_pose`'s codes and statuses for m cables and k models."""
    return STATUS + k * m


@jit
def ik_pose(config, robot, pose, rows, scalars, ints, buf, flags):
    """Inverse kinematics of one pose: the analyses that ``config`` asks for (`MASSLESS`,
    `SIMPLIFIED`, `EXACT`), then each of its models (the codes of `cables.model_inverse`)
    from the forces of its analysis at every cable, where that analysis is feasible.

    ``config``, ``robot`` and ``pose``: the layouts above (`geometry.pose`'s inputs; the exact
    analysis' Newton iterations). Writes ``rows``, ``scalars`` and ``ints`` (the layouts
    above; the linear analyses fill the codes' STATUS_ROW to DETAIL_ROW and the four reals as
    the exact analysis does, lengths are NaN where the analysis is infeasible or the model's
    inverse failed at a cable, a cable's status is `cables.CONVERGED` where not run). Only the
    analyses asked for and the models are written. ``buf`` (`work_size`) and ``flags`` (3 m
    bool) are work space.

    Returns (the first cable whose B lies on its exit point, or -1; whether a feasible
    analysis feeding a model has a cable with x_b <= 0 or H <= 0, where the models' inverses
    are undefined: then no model ran; whether every model's inverse converged).
    """
    k = config[MODELS]
    m = (robot.shape[0] - 3) // 10
    exits = robot[: 3 * m].reshape((m, 3))
    attachments = robot[3 * m : 6 * m].reshape((m, 3))
    w, EA = robot[6 * m : 7 * m], robot[7 * m : 8 * m]
    tmin, tmax = robot[8 * m : 9 * m], robot[9 * m : 10 * m]
    c = robot[10 * m :]
    method, bounds, max_iter = config[METHOD], config[BOUNDS], config[MAX_ITER]
    codes = ints[:STATUS].reshape((3, ex.CODE_ROWS))
    status = ints[STATUS : STATUS + k * m].reshape((k, m))
    forces = rows[FORCES_ROW:LENGTHS_ROW].reshape((3, 5, m))
    reals = scalars[REALS:ETA_MAX].reshape((3, 4))
    pose_w, lin_w, ex_w = work_views(buf, flags[:m], m)
    # the QP's inputs, never read (the QP method runs DAQP in Python, on the batch path)
    qp_t, qp_at_lo, qp_at_up = lin_w[4], flags[m : 2 * m], flags[2 * m :]
    R, Rc, p, Rb, B, u, h, x_b, z_b, L, W, w_ext = pose_w
    first = geo.pose(
        exits, attachments, c, pose[POINT : POINT + 3], config[FROM_COM] != 0,
        pose[EULER : EULER + 3], pose[WEIGHT], pose[APPLIED : APPLIED + 6], R, Rc, p, Rb, B, u,
        h, x_b, z_b, L, W, w_ext,
    )  # fmt: skip
    for j in range(3):
        scalars[ORIGIN + j] = p[j]
    for i in range(m):
        rows[X_B_ROW, i], rows[Z_B_ROW, i], rows[L_ROW, i] = x_b[i], z_b[i], L[i]
    if first >= 0:
        return first, False, False
    for a in (MASSLESS, SIMPLIFIED):
        if config[MODELS + 1 + a] == 0:
            continue
        f = forces[a]
        st, d_status, cable, value, bound, flag, residual = lin.linear_analysis(
            a, method, bounds, W, w_ext, x_b, z_b, L, Rb, w, tmin, tmax, qp_t, qp_at_lo,
            qp_at_up, 0, f[lin.H_ROW], f[lin.V_ROW], f[lin.TENSION_A_ROW], f[lin.TENSION_B_ROW],
            *lin_w,
        )  # fmt: skip
        nu_max = lin.validity_nu(w, x_b, f[lin.H_ROW], f[lin.NU_ROW])
        codes[a, ex.STATUS_ROW], codes[a, ex.DIST_STATUS_ROW] = st, d_status
        codes[a, ex.CABLE_ROW], codes[a, ex.FLAG_ROW] = cable, flag
        codes[a, ex.START_ROW], codes[a, ex.ITERATIONS_ROW], codes[a, ex.DETAIL_ROW] = st, 0, -1
        reals[a, ex.VALUE_ROW], reals[a, ex.BOUND_ROW] = value, bound
        reals[a, ex.RESIDUAL_ROW] = residual
        reals[a, ex.NU_MAX_ROW] = nu_max if st == lin.OK else math.nan
    if config[MODELS + 1 + EXACT] != 0:
        f = forces[EXACT]
        st, iterations, detail, residual, nu_max, start = ex.exact_analysis(
            method, bounds, W, w_ext, x_b, z_b, L, h, Rb, w, EA, tmin, tmax, qp_t, qp_at_lo,
            qp_at_up, 0, max_iter, f[lin.H_ROW], f[lin.V_ROW], f[lin.TENSION_A_ROW],
            f[lin.TENSION_B_ROW], f[lin.NU_ROW], lin_w, ex_w,
        )  # fmt: skip
        codes[EXACT, ex.STATUS_ROW], codes[EXACT, ex.DIST_STATUS_ROW] = st, start[1]
        codes[EXACT, ex.CABLE_ROW], codes[EXACT, ex.FLAG_ROW] = start[2], start[5]
        codes[EXACT, ex.START_ROW], codes[EXACT, ex.ITERATIONS_ROW] = start[0], iterations
        codes[EXACT, ex.DETAIL_ROW] = detail
        reals[EXACT, ex.VALUE_ROW], reals[EXACT, ex.BOUND_ROW] = start[3], start[4]
        reals[EXACT, ex.RESIDUAL_ROW], reals[EXACT, ex.NU_MAX_ROW] = residual, nu_max
    for j in range(k):
        a = config[CONFIG_HEAD + k + j]
        if codes[a, ex.STATUS_ROW] != lin.OK:
            continue
        H = forces[a, lin.H_ROW]
        for i in range(m):
            if not (x_b[i] > 0.0 and H[i] > 0.0):
                return -1, True, False
    every = True
    for j in range(k):
        model, a = config[CONFIG_HEAD + j], config[CONFIG_HEAD + k + j]
        f = rows[LENGTHS_ROW + 5 * j : LENGTHS_ROW + 5 * j + 5]
        feasible = codes[a, ex.STATUS_ROW] == lin.OK
        solved = True
        H = forces[a, lin.H_ROW]
        for i in range(m):
            status[j, i] = CONVERGED
            if feasible:
                L0, V, tA, tB, _, st = model_inverse(model, x_b[i], z_b[i], H[i], EA[i], w[i])
                f[L0_ROW, i], f[V_ROW, i], f[TENSION_A_ROW, i], f[TENSION_B_ROW, i] = L0, V, tA, tB
                status[j, i] = st
                solved = solved and st == CONVERGED
            else:
                f[L0_ROW, i] = f[V_ROW, i] = f[TENSION_A_ROW, i] = f[TENSION_B_ROW, i] = math.nan
        every = every and solved
        top = -math.inf
        for i in range(m):
            if not solved:
                f[L0_ROW, i] = f[V_ROW, i] = f[TENSION_A_ROW, i] = f[TENSION_B_ROW, i] = math.nan
            tA, tB = f[TENSION_A_ROW, i], f[TENSION_B_ROW, i]
            eta = (tA if tA >= tB or tA != tA else tB) / EA[i]  # (NaN spreads, as numpy's)
            f[ETA_ROW, i] = eta
            if top == top and not eta <= top:
                top = eta
        scalars[ETA_MAX + j] = top
    return -1, False, every
