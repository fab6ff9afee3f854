"""Poses, cable chords, the wrench matrix and the external wrench: kernels of one pose, and
batches that loop over them.

Conventions (``docs/glossary.md``): intrinsic X-Y-Z Euler angles, R = Rx(a) Ry(b) Rz(c);
B_i = p + R b_i; u_i the unit vector from B_i to A_i; h_i the horizontal unit vector from A_i
towards B_i (the world x axis for a vertical cable); x_b >= 0 the horizontal span and z_b the
height of B_i above A_i. The exit points A_i are an argument of every kernel, not a constant
of the robot: with swivel pulleys they depend on the pose.

One-pose kernels write into arrays the caller gives (no allocation). Batch kernels take each
input with 1 row (shared by every pose) or n rows, and allocate their results.
"""

from __future__ import annotations

import math

import numpy as np

from cablesag._core._jit import jit

# Below this cos(b) the Euler angles are at gimbal lock: only a +- c is defined, c = 0 is kept.
GIMBAL_LOCK_COS = 1e-9


@jit
def rotation_from_euler(a, b, c, R):
    """R = Rx(a) Ry(b) Rz(c) of angles a, b, c [rad], written into R (3, 3)."""
    ca, cb, cc = math.cos(a), math.cos(b), math.cos(c)
    sa, sb, sc = math.sin(a), math.sin(b), math.sin(c)
    sa_sb, ca_sb = sa * sb, ca * sb
    R[0, 0] = cb * cc
    R[0, 1] = -cb * sc
    R[0, 2] = sb
    R[1, 0] = ca * sc + sa_sb * cc
    R[1, 1] = ca * cc - sa_sb * sc
    R[1, 2] = -sa * cb
    R[2, 0] = sa * sc - ca_sb * cc
    R[2, 1] = sa * cc + ca_sb * sc
    R[2, 2] = ca * cb


@jit
def euler_from_rotation(R):
    """Angles (a, b, c) [rad] of a rotation matrix R (3, 3): a, c in (-pi, pi], b in
    [-pi/2, pi/2]; c = 0 at gimbal lock."""
    cos_b = math.hypot(R[0, 0], R[0, 1])
    if cos_b < GIMBAL_LOCK_COS:
        a = math.atan2(R[2, 1], R[1, 1])
        c = 0.0
    else:
        a = math.atan2(-R[1, 2], R[2, 2])
        c = math.atan2(-R[0, 1], R[0, 0])
    # atan2 rather than asin(R[0, 2]): asin loses accuracy near the lock.
    return a, math.atan2(R[0, 2], cos_b), c


@jit
def euler_rate_matrix(a, b, E):
    """omega = E (a', b', c'), columns e_x, Rx(a) e_y, Rx(a) Ry(b) e_z, written into E (3, 3)."""
    ca, cb = math.cos(a), math.cos(b)
    sa, sb = math.sin(a), math.sin(b)
    E[0, 0] = 1.0
    E[1, 0] = 0.0
    E[2, 0] = 0.0
    E[0, 1] = 0.0
    E[1, 1] = ca
    E[2, 1] = sa
    E[0, 2] = sb
    E[1, 2] = -sa * cb
    E[2, 2] = ca * cb


@jit
def rotate(R, v, out):
    """out = R v for R (3, 3) and v, out (3,)."""
    x, y, z = v[0], v[1], v[2]
    out[0] = R[0, 0] * x + R[0, 1] * y + R[0, 2] * z
    out[1] = R[1, 0] * x + R[1, 1] * y + R[1, 2] * z
    out[2] = R[2, 0] * x + R[2, 1] * y + R[2, 2] * z


@jit
def chords(exits, attachments, p, R, Rb, B, u, h, x_b, z_b, L):
    """The cables of one pose: R b_i, B_i, u_i, h_i, x_b, z_b and L.

    ``exits`` A_i (m, 3) [m], ``attachments`` b_i (m, 3) [m, platform frame], ``p`` (3,) the
    platform origin [m], ``R`` (3, 3); writes ``Rb``, ``B``, ``u``, ``h`` (m, 3) and ``x_b``,
    ``z_b``, ``L`` (m,). Returns the index of the first cable whose B_i lies on its A_i (L = 0,
    u undefined: NaN there), or -1.
    """
    first = -1
    for i in range(attachments.shape[0]):
        bx, by, bz = attachments[i, 0], attachments[i, 1], attachments[i, 2]
        for j in range(3):  # R b_i (written out: a call per cable costs more than its sums)
            Rb[i, j] = R[j, 0] * bx + R[j, 1] * by + R[j, 2] * bz
        dx = p[0] + Rb[i, 0] - exits[i, 0]
        dy = p[1] + Rb[i, 1] - exits[i, 1]
        dz = p[2] + Rb[i, 2] - exits[i, 2]
        B[i, 0] = exits[i, 0] + dx
        B[i, 1] = exits[i, 1] + dy
        B[i, 2] = exits[i, 2] + dz
        span = math.hypot(dx, dy)
        chord = math.hypot(span, dz)
        x_b[i] = span
        z_b[i] = dz
        L[i] = chord
        if span > 0.0:
            h[i, 0] = dx / span
            h[i, 1] = dy / span
        else:  # vertical: any horizontal direction serves (H = 0 there)
            h[i, 0] = 1.0
            h[i, 1] = 0.0
        h[i, 2] = 0.0
        u[i, 0] = -dx / chord
        u[i, 1] = -dy / chord
        u[i, 2] = -dz / chord
        if not chord > 0.0 and first < 0:
            first = i
    return first


@jit
def wrench_matrix(u, Rb, W):
    """W (6, m): columns [u_i; Rb_i x u_i] of u, Rb (m, 3), moments about the platform origin."""
    for i in range(u.shape[0]):
        ux, uy, uz = u[i, 0], u[i, 1], u[i, 2]
        rx, ry, rz = Rb[i, 0], Rb[i, 1], Rb[i, 2]
        W[0, i] = ux
        W[1, i] = uy
        W[2, i] = uz
        W[3, i] = ry * uz - rz * uy
        W[4, i] = rz * ux - rx * uz
        W[5, i] = rx * uy - ry * ux


@jit
def external_wrench(Rc, weight, applied, out):
    """Gravity at the centre of mass plus an applied wrench, moments about the platform origin.

    ``Rc`` (3,) = R c [m], ``weight`` the vertical force -M g [N], ``applied`` (6,) [N, N m];
    writes ``out`` (6,) [N, N m]: (0, 0, F) + (R c) x (0, 0, F) + applied.
    """
    out[0] = applied[0]
    out[1] = applied[1]
    out[2] = weight + applied[2]
    out[3] = Rc[1] * weight + applied[3]
    out[4] = -Rc[0] * weight + applied[4]
    out[5] = applied[5]


@jit
def pose(
    exits,
    attachments,
    c,
    point,
    from_com,
    euler,
    weight,
    applied,
    R,
    Rc,
    origin,
    Rb,
    B,
    u,
    h,
    x_b,
    z_b,
    L,
    W,
    w_ext,
):
    """Everything of one pose that the static analyses read.

    ``point`` (3,) is the centre of mass P_c (``from_com``) or the platform origin [m];
    ``euler`` (3,) [rad]; ``c`` (3,) the centre of mass in the platform frame [m]; ``weight``
    -M g [N]; ``applied`` (6,) [N, N m]. Writes R (3, 3), R c (3,), the origin p = P_c - R c
    (3,), the chords (see `chords`), W (6, m) and w_ext (6,). Returns `chords`' index of a
    zero-length cable, or -1.
    """
    rotation_from_euler(euler[0], euler[1], euler[2], R)
    rotate(R, c, Rc)
    for k in range(3):
        origin[k] = point[k] - Rc[k] if from_com else point[k]
    first = chords(exits, attachments, origin, R, Rb, B, u, h, x_b, z_b, L)
    wrench_matrix(u, Rb, W)
    external_wrench(Rc, weight, applied, w_ext)
    return first


# --------------------------------------------------------------------------------------------
# Batches: each input has 1 row or n rows


@jit
def batch_size(*sizes):
    """The batch size of inputs of 1 or n rows (0 if any is empty)."""
    n = 1
    for s in sizes:
        if s == 0:
            return 0
        n = max(n, s)
    return n


@jit
def rotation_from_euler_batch(euler):
    """R (n, 3, 3) of angles (n, 3) [rad]."""
    n = euler.shape[0]
    R = np.empty((n, 3, 3))
    for k in range(n):
        rotation_from_euler(euler[k, 0], euler[k, 1], euler[k, 2], R[k])
    return R


@jit
def euler_from_rotation_batch(R):
    """Angles (n, 3) [rad] of rotation matrices (n, 3, 3)."""
    n = R.shape[0]
    out = np.empty((n, 3))
    for k in range(n):
        out[k, 0], out[k, 1], out[k, 2] = euler_from_rotation(R[k])
    return out


@jit
def euler_rate_matrix_batch(euler):
    """E (n, 3, 3) of angles (n, 3) [rad]."""
    n = euler.shape[0]
    E = np.empty((n, 3, 3))
    for k in range(n):
        euler_rate_matrix(euler[k, 0], euler[k, 1], E[k])
    return E


@jit
def rotate_batch(R, v):
    """R v (n, 3) of R (1 or n, 3, 3) and v (1 or n, 3)."""
    n = batch_size(R.shape[0], v.shape[0])
    out = np.empty((n, 3))
    for k in range(n):
        rotate(R[min(k, R.shape[0] - 1)], v[min(k, v.shape[0] - 1)], out[k])
    return out


@jit
def chords_batch(exits, attachments, p, R):
    """`chords` of n poses: ``exits`` (1 or n, m, 3), ``attachments`` (m, 3), ``p`` (1 or n, 3),
    ``R`` (1 or n, 3, 3).

    Returns Rb, B, u, h (n, m, 3), x_b, z_b, L (n, m), and the first pose and cable with a
    zero-length chord (-1, -1 if none).
    """
    n = batch_size(exits.shape[0], p.shape[0], R.shape[0])
    m = attachments.shape[0]
    Rb = np.empty((n, m, 3))
    B = np.empty((n, m, 3))
    u = np.empty((n, m, 3))
    h = np.empty((n, m, 3))
    x_b = np.empty((n, m))
    z_b = np.empty((n, m))
    L = np.empty((n, m))
    bad_pose, bad_cable = -1, -1
    for k in range(n):
        first = chords(
            exits[min(k, exits.shape[0] - 1)],
            attachments,
            p[min(k, p.shape[0] - 1)],
            R[min(k, R.shape[0] - 1)],
            Rb[k],
            B[k],
            u[k],
            h[k],
            x_b[k],
            z_b[k],
            L[k],
        )
        if first >= 0 and bad_pose < 0:
            bad_pose, bad_cable = k, first
    return Rb, B, u, h, x_b, z_b, L, bad_pose, bad_cable


@jit
def wrench_matrix_batch(u, Rb):
    """W (n, 6, m) of u and Rb (1 or n, m, 3)."""
    n, m = batch_size(u.shape[0], Rb.shape[0]), u.shape[1]
    W = np.empty((n, 6, m))
    for k in range(n):
        wrench_matrix(u[min(k, u.shape[0] - 1)], Rb[min(k, Rb.shape[0] - 1)], W[k])
    return W


@jit
def external_wrench_batch(Rc, weight, applied):
    """w_ext (n, 6) of R c (1 or n, 3) [m], -M g (1 or n,) [N] and applied (1 or n, 6)."""
    n = batch_size(Rc.shape[0], weight.shape[0], applied.shape[0])
    out = np.empty((n, 6))
    for k in range(n):
        external_wrench(
            Rc[min(k, Rc.shape[0] - 1)],
            weight[min(k, weight.shape[0] - 1)],
            applied[min(k, applied.shape[0] - 1)],
            out[k],
        )
    return out
