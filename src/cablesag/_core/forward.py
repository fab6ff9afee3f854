"""Forward statics of one set of unstrained lengths: the pose where the platform settles on
elastic-catenary cables, and batches that loop over poses.

Unknowns q = (p, a, b, c): the platform origin [m] and the intrinsic X-Y-Z Euler angles
[rad]. Equations: the wrench on the platform, moments about its origin,

    r(q) = sum_i [f_i; Rb_i x f_i] + w_ext(q),    f_i = -(H_i h_i + V_i e_z),

with (H_i, V_i) each cable's forward elastic catenary at B_i = p + R b_i. Everything of one
cable comes from one per-cable function, `point_cable`: given its anchor and B (world) and its
L0, the force on the platform at B, its 3 x 3 world stiffness K_i = -df_i/dB_i, its in-plane
forces and stiffness (kept to warm-start the next evaluation) and its potential energy, in a
row of `CABLE_FIELDS` floats. The platform's residual and analytic Jacobian are assembled from
those rows alone (`assemble`). A cable over a swivel pulley with a vertical axis
(docs/pulleys.md (b)) has its own per-cable function, `pulley_cable`: its free span starts
at an exit point that moves with B, its L0 counts from the anchor over the pulley, and its
row's stiffness holds the pulley's terms; the rest is unchanged. The kernels take the cables'
fixed ends ``anchors`` as rows (m, 3) of anchors (the point model) or (m, `PULLEY_END_COLS`)
of anchor, unit entry direction and radius (over pulleys; radius 0: that cable has none),
and over pulleys a pose's ``forces`` may have `PULLEY_FORCE_ROWS` rows (its cables' wraps,
free lengths and exit points besides the forces).

The solver of one pose (`solve_pose`): the straight-chord predictor (Levenberg-Marquardt on
the chords, `straight_chord_fit`), one Newton step of straight elastic cables (`stretched`),
then Newton on r(q) = 0 globalised by a backtracking line search on the potential energy (or
on the scaled residual without raising the energy, near the solution), a modified direction
on the shifted symmetric stiffness where Newton's does not descend, start nudges where a
cable has no solution, and a bounds box (docs/forward-statics.md). At the solution: the
platform stiffness in translation and small rotation about the world axes, and its stability.

Work space: one float64 array of `work_size(m)` elements, carved by `work_views`, so that a
prepared solver allocates nothing per call.
"""

from __future__ import annotations

import math

import numpy as np

from cablesag._core import geometry as geo
from cablesag._core import pulleys
from cablesag._core._jit import jit
from cablesag._core.cables import CONVERGED, elastic_catenary_forward, end_tensions
from cablesag._core.linalg import inverse3, lowest_eigenvalue, solve_or_least_squares
from cablesag._core.special import hypot

# Why a pose's solve ended (`cablesag.kinematics.forward.REASONS` in this order).
CONVERGED_POSE, MAX_ITER, STALLED, CABLE_LIMIT, LEFT_BOUNDS = 0, 1, 2, 3, 4
RUNNING = -1

# A cable's row (`point_cable`): the force on the platform at B [N], K = -df/dB (3 x 3,
# row-major) [N/m], H, V, tension_A, tension_B [N], the span x_b and height z_b it was solved
# at [m], its in-plane stiffness dH/dx_b, dH/dz_b, dV/dx_b, dV/dz_b [N/m], and its potential
# energy [J] with the size of its terms (for the energy's round-off) [J].
F_ROW, K_ROW = 0, 3
H_COL, V_COL, TENSION_A_COL, TENSION_B_COL = 12, 13, 14, 15
X_COL, Z_COL, KHX_COL, KHZ_COL, KVX_COL, KVZ_COL = 16, 17, 18, 19, 20, 21
ENERGY_COL, ENERGY_SIZE_COL = 22, 23
# Over a pulley (`pulley_cable`; the point model writes 0 and its anchor): the wrap [rad], the
# free span's unstrained length [m] and the exit point (3) [m].
WRAP_COL, L0_FREE_COL, EXIT_COL = 24, 25, 26
CABLE_FIELDS = 29
# Columns of a cable's fixed end over pulleys: anchor (3), unit entry direction (3), radius.
PULLEY_END_COLS = 7
# Rows of a pose's ``forces`` in `solve_pose`: H, V, tension_A, tension_B, strain, and over
# pulleys the wrap, L0_free and the exit point (3).
FORCE_ROWS, PULLEY_FORCE_ROWS = 5, 10

# Globalisation constants.
ARMIJO = 1e-4  # sufficient decrease of the merit function
BACKTRACKS = 12  # halvings of a step before trying another direction
MAX_ANGLE_STEP = 0.5  # [rad] largest change of an Euler angle in one step
START_SHIFTS = (1e-7, 1e-4, 1e-2)  # downward nudges of a failing start, x the step limit
BOUNDS_MARGIN = 0.5  # the frame: bounds enlarged by this fraction of their extent per side
ENERGY_RTOL = 1e-11  # round-off of the energy, relative to the size of its terms
LM_ITERATIONS = 30  # Levenberg-Marquardt steps of the straight-chord fit at most
STABLE_ATOL = -1e-9  # lowest eigenvalue of the scaled symmetric stiffness of a stable pose
# Rows of the reals of `solve_batch`.
RESIDUAL_ROW, FORCE_ROW, MOMENT_ROW = 0, 1, 2
REASON_ROW, ITERATIONS_ROW = 0, 1


# ---------------------------------------------------------------------------------------------
# One cable


@jit
def maximum(a, b):
    """The larger of a and b, NaN if either is (numpy's maximum; Python's max keeps the first
    argument against a NaN)."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@jit
def lateral_stiffness(H, dH_dx, x_b, L):
    """H / x_b [N/m], the stiffness across the cable plane (the plane turns with B about the
    vertical through A); for a vertical cable (x_b <= 1e-9 max(L, 1)) its limit dH/dx_b."""
    if x_b > 1e-9 * max(L, 1.0):
        return H / x_b
    return dH_dx


@jit
def world_force_stiffness(H, V, dH_dx, dH_dz, dV_dx, dV_dz, hx, hy, lateral, out):
    """A cable's force on the platform f = -(H h + V e_z) [N] and its world stiffness
    K = -df/dB [N/m] from its in-plane forces and stiffness d(H, V)/d(x_b, z_b), its
    horizontal unit vector h = (hx, hy, 0) and its `lateral_stiffness`:

        K = dH/dx h h^T + dH/dz h e_z^T + dV/dx e_z h^T + dV/dz e_z e_z^T + lateral (I_h - h h^T)

    Writes f into out[F_ROW:F_ROW + 3] and K (row-major) into out[K_ROW:K_ROW + 9]."""
    out[F_ROW] = -H * hx
    out[F_ROW + 1] = -H * hy
    out[F_ROW + 2] = -V
    d = dH_dx - lateral
    out[K_ROW] = d * hx * hx + lateral
    out[K_ROW + 1] = d * hx * hy
    out[K_ROW + 2] = dH_dz * hx
    out[K_ROW + 3] = d * hy * hx
    out[K_ROW + 4] = d * hy * hy + lateral
    out[K_ROW + 5] = dH_dz * hy
    out[K_ROW + 6] = dV_dx * hx
    out[K_ROW + 7] = dV_dx * hy
    out[K_ROW + 8] = dV_dz


@jit
def cable_energy(H, V, L0, EA, w, tension_A, tension_B):
    """Potential energy of a cable [J] (A the origin of heights): its strain energy
    int T^2 / (2 EA) ds plus its weight's int w z ds over the unstrained arc s, in closed form
    from the forces at B (their derivatives with respect to (x_b, z_b) are (H, V)). Returns
    (energy, size): size, the sum of the magnitudes of its terms, sets its round-off."""
    VA = V - w * L0
    H2 = H * H
    if w > 0.0 and H > 0.0:
        gap = math.asinh(V / H) - math.asinh(VA / H)
        integral_T = (V * tension_B - VA * tension_A + H2 * gap) * (0.5 / w)
        strain = (H2 * L0 + (V * V * V - VA * VA * VA) * (1.0 / (3.0 * w))) * (0.5 / EA)
    else:
        # 2 int sqrt(H^2 + v^2) dv, the H^2 asinh(v / H) term -> 0 for a vertical cable
        prim_B = V * hypot(H, V) + (H2 * math.asinh(V / H) if H > 0.0 else 0.0)
        prim_A = VA * hypot(H, VA) + (H2 * math.asinh(VA / H) if H > 0.0 else 0.0)
        integral_T = (prim_B - prim_A) / (2.0 * w) if w > 0.0 else hypot(H, V) * L0
        cubes = (V**3 - VA**3) / (3.0 * w) if w > 0.0 else V * V * L0
        strain = (H2 * L0 + cubes) / (2.0 * EA)
    weight = (w * L0 * L0 / (2.0 * EA)) * VA + w * (w * L0**3 / (6.0 * EA))
    weight += integral_T - tension_A * L0
    return strain + weight, abs(strain) + abs(weight) + abs(integral_T)


@jit
def point_cable(anchor, B, L0, EA, w, prev, warm, tol, max_iter, out):
    """The per-cable function of forward statics, for a cable leaving from its anchor (the
    point model): given the anchor A and B (3,) (world) [m], L0 [m], EA [N] and w [N/m],
    solve the cable's forward elastic catenary and write its row ``out`` (`CABLE_FIELDS`):
    f, K, the forces, the span, the in-plane stiffness and the energy.

    With ``warm`` the forward problem starts from the row ``prev`` of a nearby B, its forces
    moved along its stiffness (H0 = H + dH/dx_b dx_b + dH/dz_b dz_b, V0 alike: an error of
    second order in the move); else from the model's own start. Non-finite forces or
    stiffnesses (a cable with no solution) are replaced by 0. Returns whether the cable's
    forward problem converged."""
    dx, dy, dz = B[0] - anchor[0], B[1] - anchor[1], B[2] - anchor[2]
    x_b = hypot(dx, dy)
    L = hypot(x_b, dz)
    if x_b > 0.0:
        hx, hy = dx / x_b, dy / x_b
    else:  # vertical: any horizontal direction serves (H = 0 there)
        hx, hy = 1.0, 0.0
    H0 = V0 = 0.0
    if warm:
        ddx, ddz = x_b - prev[X_COL], dz - prev[Z_COL]
        H0 = prev[H_COL] + prev[KHX_COL] * ddx + prev[KHZ_COL] * ddz
        V0 = prev[V_COL] + prev[KVX_COL] * ddx + prev[KVZ_COL] * ddz
    H, V, khx, khz, kvx, kvz, _, status = elastic_catenary_forward(
        x_b, dz, L0, EA, w, H0, V0, tol, max_iter
    )
    finite = math.isfinite(H + V)
    if not finite:
        H, V = 0.0, 0.0
    khx = khx if math.isfinite(khx) else 0.0  # (a singular compliance)
    khz = khz if math.isfinite(khz) else 0.0
    kvx = kvx if math.isfinite(kvx) else 0.0
    kvz = kvz if math.isfinite(kvz) else 0.0
    tA, tB = end_tensions(H, V, L0, w)
    lateral = lateral_stiffness(H, khx, x_b, L)
    world_force_stiffness(H, V, khx, khz, kvx, kvz, hx, hy, lateral, out)
    out[H_COL], out[V_COL], out[TENSION_A_COL], out[TENSION_B_COL] = H, V, tA, tB
    out[X_COL], out[Z_COL] = x_b, dz
    out[KHX_COL], out[KHZ_COL], out[KVX_COL], out[KVZ_COL] = khx, khz, kvx, kvz
    out[ENERGY_COL], out[ENERGY_SIZE_COL] = cable_energy(H, V, L0, EA, w, tA, tB)
    out[WRAP_COL], out[L0_FREE_COL] = 0.0, L0
    out[EXIT_COL], out[EXIT_COL + 1], out[EXIT_COL + 2] = anchor[0], anchor[1], anchor[2]
    return status == CONVERGED and finite


@jit
def pulley_cable(end, B, L0, EA, w, prev, warm, tol, max_iter, out):
    """The per-cable function of forward statics for a cable over a swivel pulley with a
    vertical axis: given its fixed end ``end`` (`PULLEY_END_COLS`: anchor A, entry direction
    (0, 0, +-1), radius r), B (3,) (world) [m] and L0 from the anchor [m], solve the elastic
    catenary over the pulley (`pulleys.sagging_forward`, docs/pulleys.md (b)) and write its row
    ``out`` as `point_cable` does, with the pulley's terms.

    The cable's plane is the vertical plane through A and B, so the world stiffness is the
    point model's form (`world_force_stiffness`) with x_B, the distance of B from the swivel
    axis, in place of x_b, the in-plane stiffness d(H, V)/d(x_B, z_B) with the exit point
    moving, and the horizontal force along h (from the axis towards B) s_x H (s_x = -1 where
    the free span heads back towards the axis, past 180 degrees of wrap). Its energy is the
    free span's (heights from the exit point, shifted to the anchor's) plus the arc's strain
    energy tension_A^2 / (2 EA) times its unstrained length: with the arc's weight neglected
    the model has no exact potential, and this one's gradient is the force to order w r
    (5e-5 of it on CoGiRo), enough for the line search. ``warm``: start from the row
    ``prev``'s tension at the exit point and wrap. Radius 0 is `point_cable`. Returns whether
    the forward problem converged."""
    r = end[6]
    if r == 0.0:
        return point_cable(end, B, L0, EA, w, prev, warm, tol, max_iter, out)
    sigma = 1.0 if end[5] > 0.0 else -1.0
    dx, dy, dz = B[0] - end[0], B[1] - end[1], B[2] - end[2]
    x_B = hypot(dx, dy)
    hx, hy = (dx / x_B, dy / x_B) if x_B > 0.0 else (1.0, 0.0)  # (on the axis: no solution)
    T0, t0 = (prev[TENSION_A_COL], prev[WRAP_COL]) if warm else (0.0, 0.0)
    status, _, t, H, V, tA, L0f, khx, khz, kvx, kvz, _, _ = pulleys.sagging_forward(
        x_B, dz, sigma, r, L0, EA, w, T0, t0, tol, max_iter
    )
    finite = math.isfinite(H + V + tA + L0f + t)
    if not finite:
        H, V, tA, L0f, t = 0.0, 0.0, 0.0, 0.0, 0.0
    khx = khx if math.isfinite(khx) else 0.0
    khz = khz if math.isfinite(khz) else 0.0
    kvx = kvx if math.isfinite(kvx) else 0.0
    kvz = kvz if math.isfinite(kvz) else 0.0
    ct, st = math.cos(t), math.sin(t)
    s_x = 1.0 if st >= 0.0 else -1.0
    Hh = s_x * H
    world_force_stiffness(Hh, V, s_x * khx, s_x * khz, kvx, kvz, hx, hy, Hh / x_B, out)
    tB = hypot(H, V)
    out[H_COL], out[V_COL], out[TENSION_A_COL], out[TENSION_B_COL] = H, V, tA, tB
    out[X_COL], out[Z_COL] = x_B, dz
    out[KHX_COL], out[KHZ_COL], out[KVX_COL], out[KVZ_COL] = khx, khz, kvx, kvz
    energy, size = cable_energy(H, V, L0f, EA, w, tA, hypot(H, V))
    z_exit = sigma * r * st
    arc0 = L0 - L0f  # the arc's unstrained length
    extra = w * L0f * z_exit + tA * tA * arc0 / (2.0 * EA)
    out[ENERGY_COL], out[ENERGY_SIZE_COL] = energy + extra, size + abs(extra)
    out[WRAP_COL], out[L0_FREE_COL] = t, L0f
    k = r * (1.0 - ct)
    out[EXIT_COL] = end[0] + k * hx
    out[EXIT_COL + 1] = end[1] + k * hy
    out[EXIT_COL + 2] = end[2] + z_exit
    return status == pulleys.OK and finite


# ---------------------------------------------------------------------------------------------
# The platform


@jit
def assemble(cables, Rb, Rc, E, weight, applied, r, J):
    """Wrench on the platform r (6,) [N, N m] and dr/dq J (6, 6) from the cables' rows
    (m, >= 12: f and K = -df/dB at `F_ROW`, `K_ROW`), the lever arms R b_i ``Rb`` (m, 3), R c
    ``Rc`` (3,), the Euler-rate matrix ``E`` (3, 3), the vertical force of gravity ``weight``
    -M g [N] and the ``applied`` wrench (6,).

    dB_i/dq = [I, -[Rb_i]x E] and df_i/dq = -K_i dB_i/dq; the moment [Rb_i]x f_i also turns
    with Rb_i, so J = -sum_i A_i [I, -[Rb_i]x E] + [0; sum_i [f_i]x [Rb_i]x E] with
    A_i = [K_i; [Rb_i]x K_i], and gravity's moment adds [F_g]x [R c]x E."""
    for a in range(6):
        r[a] = 0.0
        for b in range(6):
            J[a, b] = 0.0
    Bm = J[:, 3:]  # sum_i A_i [Rb_i]x (+ the moments' term) first, then times E, in place
    for i in range(cables.shape[0]):
        row = cables[i]
        rx, ry, rz = Rb[i, 0], Rb[i, 1], Rb[i, 2]
        fx, fy, fz = row[F_ROW], row[F_ROW + 1], row[F_ROW + 2]
        r[0] += fx
        r[1] += fy
        r[2] += fz
        r[3] += ry * fz - rz * fy
        r[4] += rz * fx - rx * fz
        r[5] += rx * fy - ry * fx
        for b in range(3):
            k0, k1, k2 = row[K_ROW + b], row[K_ROW + 3 + b], row[K_ROW + 6 + b]
            # column b of A_i: K e_b and Rb x (K e_b)
            c3 = ry * k2 - rz * k1
            c4 = rz * k0 - rx * k2
            c5 = rx * k1 - ry * k0
            J[0, b] -= k0
            J[1, b] -= k1
            J[2, b] -= k2
            J[3, b] -= c3
            J[4, b] -= c4
            J[5, b] -= c5
        # A_i [Rb_i]x: row a of A_i times [Rb]x = (A_a x ...): (v [r]x)_j = (v x r)_j
        for a in range(6):
            if a < 3:
                v0, v1, v2 = row[K_ROW + 3 * a], row[K_ROW + 3 * a + 1], row[K_ROW + 3 * a + 2]
            else:
                # row a - 3 of [Rb]x K
                j = a - 3
                if j == 0:
                    v0 = ry * row[K_ROW + 6] - rz * row[K_ROW + 3]
                    v1 = ry * row[K_ROW + 7] - rz * row[K_ROW + 4]
                    v2 = ry * row[K_ROW + 8] - rz * row[K_ROW + 5]
                elif j == 1:
                    v0 = rz * row[K_ROW] - rx * row[K_ROW + 6]
                    v1 = rz * row[K_ROW + 1] - rx * row[K_ROW + 7]
                    v2 = rz * row[K_ROW + 2] - rx * row[K_ROW + 8]
                else:
                    v0 = rx * row[K_ROW + 3] - ry * row[K_ROW]
                    v1 = rx * row[K_ROW + 4] - ry * row[K_ROW + 1]
                    v2 = rx * row[K_ROW + 5] - ry * row[K_ROW + 2]
            Bm[a, 0] += v1 * rz - v2 * ry
            Bm[a, 1] += v2 * rx - v0 * rz
            Bm[a, 2] += v0 * ry - v1 * rx
        # [f]x [Rb]x = Rb f^T - (f . Rb) I
        dot = fx * rx + fy * ry + fz * rz
        Bm[3, 0] += rx * fx - dot
        Bm[3, 1] += rx * fy
        Bm[3, 2] += rx * fz
        Bm[4, 0] += ry * fx
        Bm[4, 1] += ry * fy - dot
        Bm[4, 2] += ry * fz
        Bm[5, 0] += rz * fx
        Bm[5, 1] += rz * fy
        Bm[5, 2] += rz * fz - dot
    for a in range(6):
        b0, b1, b2 = Bm[a, 0], Bm[a, 1], Bm[a, 2]
        for b in range(3):
            J[a, 3 + b] = b0 * E[0, b] + b1 * E[1, b] + b2 * E[2, b]
    # [F_g]x [R c]x = R c F_g^T - (F_g . R c) I with F_g = (0, 0, weight)
    g00 = -weight * Rc[2]
    g02 = weight * Rc[0]
    g12 = weight * Rc[1]
    for b in range(3):
        J[3, 3 + b] += g00 * E[0, b] + g02 * E[2, b]
        J[4, 3 + b] += g00 * E[1, b] + g12 * E[2, b]
    r[0] += applied[0]
    r[1] += applied[1]
    r[2] += weight + applied[2]
    r[3] += Rc[1] * weight + applied[3]
    r[4] += -Rc[0] * weight + applied[4]
    r[5] += applied[5]


@jit
def evaluate(anchors, attachments, c, L0, EA, w, weight, applied, q, prev, warm, tol, max_iter,
             st, R, Rb, B):  # fmt: skip
    """The equations at the pose q (6,): every cable's row (`point_cable`, warm-started from
    the rows ``prev`` where ``warm``), the residual and Jacobian (`assemble`), the Euler-rate
    matrix and the centre of mass, written into the state ``st`` (`state_views`). R (3, 3),
    Rb, B (m, 3) are work space. Returns whether every cable's forward problem converged."""
    sq, cables, r, J, E, com, Rc = st[0], st[1], st[2], st[3], st[4], st[5], st[6]
    for k in range(6):
        sq[k] = q[k]
    geo.rotation_from_euler(q[3], q[4], q[5], R)
    geo.rotate(R, c, Rc)
    ok = True
    for i in range(attachments.shape[0]):
        geo.rotate(R, attachments[i], Rb[i])
        for j in range(3):
            B[i, j] = q[j] + Rb[i, j]
        if anchors.shape[1] == PULLEY_END_COLS:
            good = pulley_cable(anchors[i], B[i], L0[i], EA[i], w[i], prev[i], warm, tol,
                                max_iter, cables[i])  # fmt: skip
        else:
            good = point_cable(anchors[i], B[i], L0[i], EA[i], w[i], prev[i], warm, tol,
                               max_iter, cables[i])  # fmt: skip
        ok = ok and good
    geo.euler_rate_matrix(q[3], q[4], E)
    assemble(cables, Rb, Rc, E, weight, applied, r, J)
    for j in range(3):
        com[j] = q[j] + Rc[j]
    return ok


@jit
def scaled_residual(r, force_scale, moment_scale):
    """max(|F| / weight, |M| / (weight x size)) [-]: ``force_scale`` = 1/weight [1/N],
    ``moment_scale`` = 1/(weight x size) [1/(N m)]."""
    f = m = 0.0
    for a in range(3):
        f += (r[a] * force_scale) ** 2
        m += (r[3 + a] * moment_scale) ** 2
    return math.sqrt(max(f, m))


@jit
def merit(r, ok, force_scale, moment_scale):
    """Half the squared scaled residual; infinite where a cable failed."""
    acc = 0.0
    for a in range(3):
        acc += (r[a] * force_scale) ** 2 + (r[3 + a] * moment_scale) ** 2
    phi = 0.5 * acc
    return phi if ok and math.isfinite(phi) else math.inf


@jit
def energy(cables, q, com, load, applied, ok):
    """Potential energy [J] of the cables and the load (M g ``load`` [N] at the centre of mass
    ``com``, minus the work of the applied force at the origin q[:3]), and its round-off
    [J]; (inf, 0) where a cable failed."""
    total = 0.0
    size = 0.0
    for i in range(cables.shape[0]):
        total += cables[i, ENERGY_COL]
        size += cables[i, ENERGY_SIZE_COL]
    lift = load * com[2] - (applied[0] * q[0] + applied[1] * q[1] + applied[2] * q[2])
    total += lift
    size += abs(lift)
    if not (ok and math.isfinite(total)):
        return math.inf, 0.0
    return total, ENERGY_RTOL * size


# ---------------------------------------------------------------------------------------------
# Work space


@jit
def state_size(m):
    """Floats of one state (`state_views`) of m cables."""
    return 6 + m * CABLE_FIELDS + 6 + 36 + 9 + 3 + 3


@jit
def state_views(buf, m):
    """A state carved from ``buf`` (`state_size`): q (6,), cable rows (m, CABLE_FIELDS),
    r (6,), J (6, 6), E (3, 3), com (3,), R c (3,)."""
    o = 0
    q = buf[o : o + 6]
    o += 6
    cables = buf[o : o + m * CABLE_FIELDS].reshape((m, CABLE_FIELDS))
    o += m * CABLE_FIELDS
    r = buf[o : o + 6]
    o += 6
    J = buf[o : o + 36].reshape((6, 6))
    o += 36
    E = buf[o : o + 9].reshape((3, 3))
    o += 9
    com = buf[o : o + 3]
    o += 3
    Rc = buf[o : o + 3]
    return q, cables, r, J, E, com, Rc


@jit
def copy_state(src, dst):
    """dst := src, two states' buffers of one size."""
    for k in range(src.shape[0]):
        dst[k] = src[k]


@jit
def work_size(m):
    """Floats of the work space of `solve_pose` for m cables: two states, then the rest."""
    return 2 * state_size(m) + 9 + 6 * m * 3 + 3 * m + 6 * m + 12 * 36 + 16 * 6


@jit
def work_views(buf, m):
    """The work space of `solve_pose` carved from ``buf`` (`work_size`): the current and the
    trial states (buffers), R (3, 3), Rb, B, u, u_t, Rb_t, P (m, 3), res, res_t, ell (m,),
    Jc (m, 6), six 6 x 6 matrices and a 6 x 6 scratch block, and vectors (16, 6)."""
    size = state_size(m)
    cur = buf[:size]
    trial = buf[size : 2 * size]
    o = 2 * size
    R = buf[o : o + 9].reshape((3, 3))
    o += 9
    mats3 = buf[o : o + 6 * m * 3].reshape((6, m, 3))
    o += 6 * m * 3
    vecs_m = buf[o : o + 3 * m].reshape((3, m))
    o += 3 * m
    Jc = buf[o : o + 6 * m].reshape((m, 6))
    o += 6 * m
    mats6 = buf[o : o + 12 * 36].reshape((12, 6, 6))
    o += 12 * 36
    vecs6 = buf[o : o + 16 * 6].reshape((16, 6))
    return cur, trial, R, mats3, vecs_m, Jc, mats6, vecs6


# ---------------------------------------------------------------------------------------------
# Steps


@jit
def limit(step, step_limit):
    """Shrink a step (6,) whose translation is longer than ``step_limit`` [m] or whose angles
    change by more than `MAX_ANGLE_STEP`, keeping its direction (a NaN step becomes 0)."""
    dp = math.sqrt(step[0] ** 2 + step[1] ** 2 + step[2] ** 2)
    de = maximum(maximum(abs(step[3]), abs(step[4])), abs(step[5]))
    over = maximum(dp * (1.0 / step_limit), de * (1.0 / MAX_ANGLE_STEP))
    if over <= 1.0:
        return
    factor = 1.0 / over if over > 1.0 else 0.0
    for k in range(6):
        step[k] = step[k] * factor if factor > 0.0 else 0.0


@jit
def modified_direction(J, E, grad, step_limit, out, mats6, vecs6):
    """Descent direction -(S + shift I)^-1 grad (6,) on the Jacobi-scaled symmetric stiffness
    S = sym(-T^T J), T = diag(I, E), shifted so that its lowest eigenvalue is at least 1e-3;
    limited (`limit`). Written into ``out``; mats6 (>= 3, 6, 6) and vecs6 (>= 2, 6) are work."""
    S, Ss, M = mats6[0], mats6[1], mats6[2]
    d, rhs = vecs6[0], vecs6[1]
    for a in range(6):
        for b in range(6):
            if a < 3:
                S[a, b] = -J[a, b]
            else:
                S[a, b] = -(E[0, a - 3] * J[3, b] + E[1, a - 3] * J[4, b] + E[2, a - 3] * J[5, b])
    for a in range(6):
        for b in range(a + 1, 6):
            s = 0.5 * (S[a, b] + S[b, a])
            S[a, b] = S[b, a] = s
    top = 0.0
    for a in range(6):
        d[a] = math.sqrt(abs(S[a, a]))
        top = maximum(top, d[a])
    for a in range(6):
        d[a] = d[a] + 1e-12 * top + 1e-300
    for a in range(6):
        for b in range(6):
            Ss[a, b] = S[a, b] / (d[a] * d[b])
    lowest = lowest_eigenvalue(Ss, M)
    shift = 1e-3 - lowest if not lowest >= 1e-3 else 0.0  # (NaN spreads)
    for a in range(6):
        Ss[a, a] += shift
        rhs[a] = -grad[a] / d[a]
    solve_or_least_squares(Ss, rhs, out, M)
    for a in range(6):
        out[a] = out[a] / d[a]
    limit(out, step_limit)


@jit
def straight_length(end, b):
    """The straight cable from its fixed end ``end`` (an anchor (3,), or `PULLEY_END_COLS`
    over a pulley) to B (3-tuple) [m]: its length L [m] (over a pulley the arc of CASPR's
    construction plus the free chord) and the unit vector from B towards where it leaves for
    B (the anchor, or the exit point). d L / d B is minus that vector in both cases
    (docs/pulleys.md); where the construction fails, NaN."""
    x0, x1, x2 = end[0], end[1], end[2]
    arc = 0.0
    if end.shape[0] == PULLEY_END_COLS and end[6] > 0.0:
        status, _, x, _, arc, _ = pulleys.straight_exit(
            (end[0], end[1], end[2]), (end[3], end[4], end[5]), end[6], b
        )
        x0, x1, x2 = x
        if status != pulleys.OK:
            arc = math.nan
    d0, d1, d2 = x0 - b[0], x1 - b[1], x2 - b[2]
    s = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    inv = 1.0 / max(s, 1e-300)
    return arc + s, d0 * inv, d1 * inv, d2 * inv


@jit
def chord_residuals(anchors, attachments, L0, q, R, Rb, u, res):
    """The straight chords at pose q: res = |A_i - B_i| - L0_i (m,) [m] and u_i the unit
    vectors from B_i to A_i (m, 3), with Rb (m, 3) (over pulleys, `straight_length` from the
    anchor over the pulley, u_i towards the exit point). Returns the cost sum res^2 [m^2]."""
    geo.rotation_from_euler(q[3], q[4], q[5], R)
    cost = 0.0
    for i in range(attachments.shape[0]):
        geo.rotate(R, attachments[i], Rb[i])
        if anchors.shape[1] == PULLEY_END_COLS:
            at = (q[0] + Rb[i, 0], q[1] + Rb[i, 1], q[2] + Rb[i, 2])
            L, u[i, 0], u[i, 1], u[i, 2] = straight_length(anchors[i], at)
            res[i] = L - L0[i]
            cost += res[i] * res[i]
            continue
        d0 = anchors[i, 0] - (q[0] + Rb[i, 0])
        d1 = anchors[i, 1] - (q[1] + Rb[i, 1])
        d2 = anchors[i, 2] - (q[2] + Rb[i, 2])
        L = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        res[i] = L - L0[i]
        inv = 1.0 / max(L, 1e-300)
        u[i, 0], u[i, 1], u[i, 2] = d0 * inv, d1 * inv, d2 * inv
        cost += res[i] * res[i]
    return cost


@jit
def straight_chord_fit(anchors, attachments, L0, q, frame, work):
    """Move q (6,) to the pose whose straight chords best match L0: Levenberg-Marquardt on
    sum_i (|A_i B_i| - L0_i)^2 from q (no cable solves), at most `LM_ITERATIONS` steps. It
    stops when the cost no longer changes, or when its steps, converging, predict an error
    (step^2 / previous step, translations relative to ``frame`` [m], angles in rad) below
    5e-3: a predictor, whose pose differs from the catenaries' by the sag and the stretch.
    A pose where no step improves keeps q."""
    R, mats3, vecs_m, Jc, mats6, vecs6 = work[2:]
    m = attachments.shape[0]
    Rb, u, Rb_t, u_t = mats3[0], mats3[1], mats3[2], mats3[3]
    res, res_t = vecs_m[0], vecs_m[1]
    A, M, E = mats6[0], mats6[1], mats6[2]
    g, step, qt = vecs6[0], vecs6[1], vecs6[2]
    cost = chord_residuals(anchors, attachments, L0, q, R, Rb, u, res)
    lam = 1e-3
    last = math.nan  # size of the last accepted step [-] (none yet)
    for _ in range(LM_ITERATIONS):
        geo.euler_rate_matrix(q[3], q[4], E)
        # d|A - B|/dq = -u^T dB/dq with dB/dq = [I, -[Rb]x E]: (u x Rb)^T E for the angles
        for i in range(m):
            ux, uy, uz = u[i, 0], u[i, 1], u[i, 2]
            rx, ry, rz = Rb[i, 0], Rb[i, 1], Rb[i, 2]
            v0, v1, v2 = uy * rz - uz * ry, uz * rx - ux * rz, ux * ry - uy * rx
            Jc[i, 0], Jc[i, 1], Jc[i, 2] = -ux, -uy, -uz
            for b in range(3):
                Jc[i, 3 + b] = v0 * E[0, b] + v1 * E[1, b] + v2 * E[2, b]
        for a in range(6):
            acc = 0.0
            for i in range(m):
                acc += Jc[i, a] * res[i]
            g[a] = -acc
            for b in range(6):
                acc = 0.0
                for i in range(m):
                    acc += Jc[i, a] * Jc[i, b]
                A[a, b] = acc
        for a in range(6):
            A[a, a] += lam * (A[a, a] + 1e-12)
        solve_or_least_squares(A, g, step, M)
        for k in range(6):
            qt[k] = q[k] + step[k]
        cost_t = chord_residuals(anchors, attachments, L0, qt, R, Rb_t, u_t, res_t)
        better = cost_t < cost
        small = abs(cost - cost_t) <= 1e-14 * (1.0 + cost)
        size = 0.0
        for k in range(6):
            size = maximum(size, abs(step[k]) * (1.0 / frame if k < 3 else 1.0))
        small = small or (better and size * size <= 5e-3 * last)
        if better:
            for k in range(6):
                q[k] = qt[k]
            for i in range(m):
                res[i] = res_t[i]
                for j in range(3):
                    u[i, j] = u_t[i, j]
                    Rb[i, j] = Rb_t[i, j]
            cost, last = cost_t, size
            lam *= 0.3
            if small:
                break
        else:
            lam *= 10.0
            if small or lam > 1e8:
                break


@jit
def stretched(anchors, attachments, c, L0, EA, weight, applied, q, step_limit, work):
    """Move q (6,) by one Newton step of straight elastic cables under the load.

    At the straight-chord pose the cables carry no load; the step adds their stretch, the
    bulk of the way to the catenaries' equilibrium on taut robots. Cables are springs of
    tension EA (L - L0)/L0 both ways here (a cable a little shorter than its chord pushes), so
    the stiffness is never singular. A step that is not finite, or larger than a tenth of
    ``step_limit`` or 0.1 rad, is not taken."""
    trial, R, mats3 = work[1], work[2], work[3]
    mats6, vecs6 = work[6], work[7]
    m = attachments.shape[0]
    Rb = mats3[0]
    J, M, E = mats6[0], mats6[1], mats6[2]
    r, step, Rc = vecs6[0], vecs6[1], vecs6[2]
    rows = state_views(trial, m)[1]
    geo.rotation_from_euler(q[3], q[4], q[5], R)
    geo.rotate(R, c, Rc)
    for i in range(m):
        geo.rotate(R, attachments[i], Rb[i])
        if anchors.shape[1] == PULLEY_END_COLS:
            at = (q[0] + Rb[i, 0], q[1] + Rb[i, 1], q[2] + Rb[i, 2])
            L, u0, u1, u2 = straight_length(anchors[i], at)
        else:
            d0 = anchors[i, 0] - (q[0] + Rb[i, 0])
            d1 = anchors[i, 1] - (q[1] + Rb[i, 1])
            d2 = anchors[i, 2] - (q[2] + Rb[i, 2])
            L = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            u0, u1, u2 = d0 / L, d1 / L, d2 / L
        ea_l0 = EA[i] / L0[i]
        T = ea_l0 * (L - L0[i])
        t_l = T / L
        # the force T u on the platform; K = EA/L0 u u^T + T/L (I - u u^T)
        row = rows[i]
        row[F_ROW], row[F_ROW + 1], row[F_ROW + 2] = T * u0, T * u1, T * u2
        k = ea_l0 - t_l
        uu = (u0, u1, u2)
        for a in range(3):
            for b in range(3):
                row[K_ROW + 3 * a + b] = k * uu[a] * uu[b] + (t_l if a == b else 0.0)
    geo.euler_rate_matrix(q[3], q[4], E)
    assemble(rows, Rb, Rc, E, weight, applied, r, J)
    for a in range(6):
        r[a] = -r[a]
    solve_or_least_squares(J, r, step, M)
    size = 0.0
    for k in range(6):
        size = maximum(size, abs(step[k]) * (10.0 / step_limit if k < 3 else 10.0))
    if size <= 1.0:  # (False for a NaN)
        for k in range(6):
            q[k] += step[k]


# ---------------------------------------------------------------------------------------------
# The solver of one pose


@jit
def newton(
    anchors, attachments, c, L0, EA, w, weight, applied, q, warm, tol, max_iter, cable_tol,
    cable_max_iter, low, high, step_limit, force_scale, moment_scale, work,
):  # fmt: skip
    """Globalised Newton from q (6,), overwritten with the last accepted pose; the current
    state of the work (`work_views`) holds its equations at the end. With ``warm`` the first
    evaluation starts every cable from the current state's rows (a previous solution near
    q), else cold. ``low``, ``high`` (3,): the box the origin must stay in [m].

    A step is accepted when it decreases the potential energy enough (Armijo), or when it
    decreases the scaled residual without raising the energy beyond its round-off: the energy
    never rises, so the iteration settles in a stable equilibrium, and near it the residual
    test keeps Newton's quadratic convergence where energy differences drown in round-off.
    Where Newton's direction does not descend the energy, the modified direction is used
    (`modified_direction`); where neither finds a step the pose has stalled. A start where a
    cable has no solution is nudged down by `START_SHIFTS` x ``step_limit``.
    Returns (reason, iterations)."""
    cur_buf, trial_buf, R, mats3 = work[0], work[1], work[2], work[3]
    mats6, vecs6 = work[6], work[7]
    m = attachments.shape[0]
    cur = state_views(cur_buf, m)
    trial = state_views(trial_buf, m)
    Rb, B = mats3[4], mats3[5]
    grad, direction, qt = vecs6[8], vecs6[9], vecs6[10]
    M = mats6[5]
    load = -weight
    ok = evaluate(anchors, attachments, c, L0, EA, w, weight, applied, q, cur[1], warm,
                  cable_tol, cable_max_iter, trial, R, Rb, B)  # fmt: skip
    if not ok:
        # A cable with no solution at the start (e.g. L0 exactly its chord): nudge the start.
        for shift in START_SHIFTS:
            for k in range(6):
                qt[k] = q[k]
            qt[2] -= shift * step_limit
            good = evaluate(anchors, attachments, c, L0, EA, w, weight, applied, qt,
                            trial[1], False, cable_tol, cable_max_iter, cur, R, Rb, B)  # fmt: skip
            if good:
                ok = True
                for k in range(6):
                    q[k] = qt[k]
                break
        if not ok:
            copy_state(trial_buf, cur_buf)
    else:
        copy_state(trial_buf, cur_buf)
    r, J, E, com = cur[2], cur[3], cur[4], cur[5]
    phi = merit(r, ok, force_scale, moment_scale)
    e_cur, slack = energy(cur[1], q, com, load, applied, ok)
    reason = RUNNING
    if not ok:
        reason = CABLE_LIMIT
    elif scaled_residual(r, force_scale, moment_scale) <= tol:
        reason = CONVERGED_POSE
    iterations = 0
    for _ in range(max_iter):
        if reason != RUNNING:
            break
        # energy gradient in the pose coordinates: -T^T r with T = diag(I, E)
        for a in range(3):
            grad[a] = -r[a]
            grad[3 + a] = -(E[0, a] * r[3] + E[1, a] * r[4] + E[2, a] * r[5])
        for a in range(6):
            qt[a] = -r[a]
        solve_or_least_squares(J, qt, direction, M)
        limit(direction, step_limit)
        slope = 0.0
        for a in range(6):
            slope += grad[a] * direction[a]
        modified = not slope < 0.0
        if modified:
            modified_direction(J, E, grad, step_limit, direction, mats6, vecs6)
            slope = 0.0
            for a in range(6):
                slope += grad[a] * direction[a]
        accepted = False
        for attempt in range(2):
            alpha = 1.0
            for _ls in range(BACKTRACKS):
                for k in range(6):
                    qt[k] = q[k] + alpha * direction[k]
                good = evaluate(
                    anchors, attachments, c, L0, EA, w, weight, applied, qt, cur[1], True,
                    cable_tol, cable_max_iter, trial, R, Rb, B,
                )  # fmt: skip
                phi_t = merit(trial[2], good, force_scale, moment_scale)
                e_t, _ = energy(trial[1], qt, trial[5], load, applied, good)
                descent = e_t <= e_cur + ARMIJO * alpha * slope
                closer = phi_t <= (1.0 - 2.0 * ARMIJO * alpha) * phi and e_t <= e_cur + slack
                if math.isfinite(phi_t) and math.isfinite(e_t) and (descent or closer):
                    for k in range(6):
                        q[k] = qt[k]
                    copy_state(trial_buf, cur_buf)
                    phi, e_cur = phi_t, e_t
                    accepted = True
                    break
                alpha *= 0.5
            if accepted or attempt == 1 or modified:
                break
            # second chance along the modified direction, where Newton's was tried first
            modified_direction(J, E, grad, step_limit, direction, mats6, vecs6)
            slope = 0.0
            for a in range(6):
                slope += grad[a] * direction[a]
        iterations += 1
        if not accepted:
            reason = STALLED
            break
        if scaled_residual(r, force_scale, moment_scale) <= tol:
            reason = CONVERGED_POSE
        else:
            for j in range(3):
                if q[j] < low[j] or q[j] > high[j]:
                    reason = LEFT_BOUNDS
    if reason == RUNNING:
        reason = MAX_ITER
    return reason, iterations


@jit
def platform_stiffness(J, E, K, Einv):
    """The platform stiffness in translation and small rotation about the world axes:
    K = -J with its rotation columns times E^-1 (d euler = E^-1 d phi), into K (6, 6).
    Einv (3, 3) is work space."""
    inverse3(E, Einv)
    for a in range(6):
        for b in range(3):
            K[a, b] = -J[a, b]
        for b in range(3):
            K[a, 3 + b] = -(J[a, 3] * Einv[0, b] + J[a, 4] * Einv[1, b] + J[a, 5] * Einv[2, b])


@jit
def is_stable(K, S, M, d):
    """Whether the symmetric part of K (6, 6) is positive definite relative to the size of
    its entries (translations and rotations mixed): its lowest eigenvalue, Jacobi-scaled,
    above `STABLE_ATOL`. S, M (6, 6), d (6,) are work space."""
    finite = True
    for a in range(6):
        for b in range(6):
            S[a, b] = 0.5 * (K[a, b] + K[b, a])
            finite = finite and math.isfinite(S[a, b])
    if not finite:
        return False
    top = 0.0
    for a in range(6):
        d[a] = math.sqrt(abs(S[a, a]))
        top = max(top, d[a])
    for a in range(6):
        d[a] = max(d[a], 1e-12 * top)
        if not d[a] > 0.0:
            d[a] = 1.0
    for a in range(6):
        for b in range(6):
            S[a, b] = S[a, b] / (d[a] * d[b])
    return lowest_eigenvalue(S, M) > STABLE_ATOL


@jit
def principal_euler(q, R):
    """The Euler angles q[3:] in their principal range (b in [-pi/2, pi/2], a and c in
    (-pi, pi]), in place; R (3, 3) is work space."""
    inside = True
    for k, top in ((3, math.pi), (4, 0.5 * math.pi - 1e-6), (5, math.pi)):
        inside = inside and (abs(q[k]) < top or q[k] == math.pi)
    if not inside:
        geo.rotation_from_euler(q[3], q[4], q[5], R)
        q[3], q[4], q[5] = geo.euler_from_rotation(R)


@jit
def solve_pose(anchors, attachments, c, L0, EA, w, weight, applied, q0, predict, warm, tol,
               max_iter, cable_tol, cable_max_iter, box, step_limit, frame, force_scale,
               moment_scale, pose, forces, stiffness, reals, ints, work):  # fmt: skip
    """Forward statics of one set of lengths L0 (m,) [m] under the weight -M g [N] and the
    ``applied`` wrench (6,) [N, N m], from the guess q0 (6,): the predictor where
    ``predict`` (`straight_chord_fit` then `stretched`), then `newton` (``warm``: its first
    evaluation from the work's current state, a previous solution).

    ``box`` (2, 3) is the robot's bounds box [m] (the iterate must stay within it, enlarged by
    `BOUNDS_MARGIN` of its extent per side), ``step_limit`` [m] the largest translation of a
    step, ``frame`` [m] the predictor's length unit, ``force_scale`` and ``moment_scale`` the
    residual's scales (`scaled_residual`).

    Writes ``pose`` (9,): origin, Euler angles (principal range) and centre of mass [m, rad];
    ``forces`` (5, m): H, V, tension_A, tension_B [N] and the strain max(tension_A,
    tension_B)/EA [-] (over pulleys, with `PULLEY_FORCE_ROWS` rows: also the wrap [rad],
    L0_free [m] and the exit point (3 rows) [m]); ``stiffness`` (6, 6)
    (`platform_stiffness`); ``reals`` (3,): the
    scaled residual [-], |force| [N], |moment| [N m]; ``ints`` (2,): the reason and the
    iterations. Returns whether the symmetric stiffness is positive definite (stable)."""
    m = attachments.shape[0]
    cur_buf, R, mats6, vecs6 = work[0], work[2], work[6], work[7]
    q = vecs6[12]
    for k in range(6):
        q[k] = q0[k]
    if predict:
        straight_chord_fit(anchors, attachments, L0, q, frame, work)
        stretched(anchors, attachments, c, L0, EA, weight, applied, q, step_limit, work)
    low, high = vecs6[13], vecs6[14]
    for j in range(3):
        margin = BOUNDS_MARGIN * (box[1, j] - box[0, j])
        low[j] = box[0, j] - margin
        high[j] = box[1, j] + margin
    reason, iterations = newton(
        anchors, attachments, c, L0, EA, w, weight, applied, q, warm, tol, max_iter, cable_tol,
        cable_max_iter, low, high, step_limit, force_scale, moment_scale, work,
    )  # fmt: skip
    cur = state_views(cur_buf, m)
    cables, r, J, E, com = cur[1], cur[2], cur[3], cur[4], cur[5]
    for i in range(m):
        forces[0, i] = cables[i, H_COL]
        forces[1, i] = cables[i, V_COL]
        tA, tB = cables[i, TENSION_A_COL], cables[i, TENSION_B_COL]
        forces[2, i], forces[3, i] = tA, tB
        forces[4, i] = max(tA, tB) / EA[i]
        if forces.shape[0] == PULLEY_FORCE_ROWS:
            forces[5, i], forces[6, i] = cables[i, WRAP_COL], cables[i, L0_FREE_COL]
            for j in range(3):
                forces[7 + j, i] = cables[i, EXIT_COL + j]
    reals[RESIDUAL_ROW] = scaled_residual(r, force_scale, moment_scale)
    reals[FORCE_ROW] = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
    reals[MOMENT_ROW] = math.sqrt(r[3] ** 2 + r[4] ** 2 + r[5] ** 2)
    ints[REASON_ROW], ints[ITERATIONS_ROW] = reason, iterations
    platform_stiffness(J, E, stiffness, mats6[6, :3, :3])
    stable = is_stable(stiffness, mats6[7], mats6[8], vecs6[15])
    for k in range(6):
        pose[k] = q[k]
    principal_euler(pose[:6], R)
    for j in range(3):
        pose[6 + j] = com[j]
    return stable


@jit
def solve_batch(anchors, attachments, c, L0, EA, w, weight, applied, q0, predict, tol,
                max_iter, cable_tol, cable_max_iter, box, step_limit, frame, force_scale,
                moment_scale, pose, forces, stiffness, reals, ints, stable):  # fmt: skip
    """`solve_pose` of n sets of lengths L0 (n, m), each from its own cold start: weight,
    force_scale, moment_scale (1 or n,), applied (1 or n, 6), q0 (1 or n, 6). Writes pose
    (n, 9), forces (n, 5, m), stiffness (n, 6, 6), reals (n, 3), ints (n, 2), stable (n,)
    (pose-major, so that a chunk of poses is a contiguous slice of each)."""
    n, m = L0.shape
    work = work_views(np.empty(work_size(m)), m)
    for k in range(n):
        stable[k] = solve_pose(
            anchors, attachments, c, L0[k], EA, w, weight[min(k, weight.shape[0] - 1)],
            applied[min(k, applied.shape[0] - 1)], q0[min(k, q0.shape[0] - 1)], predict, False,
            tol, max_iter, cable_tol, cable_max_iter, box, step_limit, frame,
            force_scale[min(k, force_scale.shape[0] - 1)],
            moment_scale[min(k, moment_scale.shape[0] - 1)], pose[k], forces[k],
            stiffness[k], reals[k], ints[k], work,
        )  # fmt: skip


@jit
def predict_batch(anchors, attachments, c, L0, EA, weight, applied, q0, step_limit, frame,
                  stretch, q):  # fmt: skip
    """The predictor of `solve_pose` (`straight_chord_fit`, then `stretched` where
    ``stretch``) of n sets of lengths L0 (n, m) from q0 (1 or n, 6): writes q (n, 6)."""
    n, m = L0.shape
    work = work_views(np.empty(work_size(m)), m)
    for k in range(n):
        start = q0[min(k, q0.shape[0] - 1)]
        for j in range(6):
            q[k, j] = start[j]
        straight_chord_fit(anchors, attachments, L0[k], q[k], frame, work)
        if stretch:
            stretched(anchors, attachments, c, L0[k], EA, weight[min(k, weight.shape[0] - 1)],
                      applied[min(k, applied.shape[0] - 1)], q[k], step_limit, work)  # fmt: skip


@jit
def stiffness_batch(anchors, attachments, c, L0, EA, w, weight, applied, q, tol, max_iter,
                    rotation, K):  # fmt: skip
    """The platform stiffness at n poses q (n, 6) with lengths L0 (n, m), every cable solved
    cold to ``tol``: -dr/dq in Euler-angle increments, or (``rotation``) in small rotations
    about the world axes (`platform_stiffness`), into K (n, 6, 6). Returns the first pose where
    a cable's forward problem did not converge, or -1."""
    n, m = L0.shape
    cur_buf, trial_buf, R, mats3, _, _, mats6, _ = work_views(np.empty(work_size(m)), m)
    st = state_views(cur_buf, m)
    prev = state_views(trial_buf, m)[1]
    bad = -1
    for k in range(n):
        ok = evaluate(anchors, attachments, c, L0[k], EA, w, weight[min(k, weight.shape[0] - 1)],
                      applied[min(k, applied.shape[0] - 1)], q[k], prev, False, tol, max_iter,
                      st, R, mats3[0], mats3[1])  # fmt: skip
        if not ok and bad < 0:
            bad = k
        J, E = st[3], st[4]
        if rotation:
            platform_stiffness(J, E, K[k], mats6[0, :3, :3])
        else:
            for a in range(6):
                for b in range(6):
                    K[k, a, b] = -J[a, b]
    return bad


@jit
def world_stiffness_batch(H, dH_dx, dH_dz, dV_dx, dV_dz, hx, hy, x_b, L):
    """`world_force_stiffness` of n cables (arrays (n,)): K (n, 3, 3) [N/m]."""
    n = H.shape[0]
    K = np.empty((n, 3, 3))
    row = np.empty(12)
    for k in range(n):
        lateral = lateral_stiffness(H[k], dH_dx[k], x_b[k], L[k])
        world_force_stiffness(H[k], 0.0, dH_dx[k], dH_dz[k], dV_dx[k], dV_dz[k], hx[k], hy[k],
                              lateral, row)  # fmt: skip
        for a in range(3):
            for b in range(3):
                K[k, a, b] = row[K_ROW + 3 * a + b]
    return K
