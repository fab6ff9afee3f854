"""Rotations, poses, cable planes, the wrench matrix and the external wrench.

Conventions (``docs/glossary.md``): intrinsic X-Y-Z Euler angles, R = Rx(a) Ry(b) Rz(c);
B_i = p + R b_i; u_i is the unit vector from B_i to A_i; each cable lies in the vertical plane
through A_i and B_i, with the horizontal unit vector h_i from A_i towards B_i, the horizontal
span x_b >= 0 and the height z_b of B_i above A_i. Every function works on a batch of poses:
leading axes broadcast, and a single pose gives arrays without batch axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from cablesag._validation import FloatArray, as_float_array, require_shape, total_mass

if TYPE_CHECKING:
    from cablesag.robot.description import Robot

__all__ = [
    "CableGeometry",
    "angular_velocity_from_euler_rates",
    "cable_geometry",
    "com_from_position",
    "euler_from_rotation",
    "euler_rate_matrix",
    "external_wrench",
    "position_from_com",
    "rotation_from_euler",
    "wrench_matrix",
]

_ORTHO_TOL = 1e-6


def rotation_from_euler(euler: ArrayLike, *, degrees: bool = False) -> FloatArray:
    """Rotation matrices of intrinsic X-Y-Z Euler angles, R = Rx(a) Ry(b) Rz(c).

    Parameters
    ----------
    euler : array_like, shape (..., 3)
        Angles (a, b, c) [rad, or degree with ``degrees=True``].
    degrees : bool
        Angles are given in degrees.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        R, mapping platform-frame vectors to the world frame.

    Examples
    --------
    >>> rotation_from_euler([0.0, 0.0, 90.0], degrees=True).round(12)[0]
    array([ 0., -1.,  0.])
    """
    e = as_float_array("euler", euler, unit="deg" if degrees else "rad")
    require_shape("euler", e, (3,), what="Euler angles (a, b, c)")
    if degrees:
        e = np.deg2rad(e)
    return _rotation_from_euler(e)


def _rotation_from_euler(e: FloatArray) -> FloatArray:
    """`rotation_from_euler` of a float array (..., 3) [rad], without checks."""
    if e.shape == (3,):  # one orientation: plain floats (numpy calls on 3 numbers cost more)
        x, y, z = e.tolist()
        ca_f, cb_f, cc_f = math.cos(x), math.cos(y), math.cos(z)
        sa_f, sb_f, sc_f = math.sin(x), math.sin(y), math.sin(z)
        sasb_f, casb_f = sa_f * sb_f, ca_f * sb_f
        return np.array(
            [
                [cb_f * cc_f, -cb_f * sc_f, sb_f],
                [ca_f * sc_f + sasb_f * cc_f, ca_f * cc_f - sasb_f * sc_f, -sa_f * cb_f],
                [sa_f * sc_f - casb_f * cc_f, sa_f * cc_f + casb_f * sc_f, ca_f * cb_f],
            ]
        )
    c, s = np.cos(e), np.sin(e)
    ca, cb, cc = c[..., 0], c[..., 1], c[..., 2]
    sa, sb, sc = s[..., 0], s[..., 1], s[..., 2]
    sa_sb, ca_sb = sa * sb, ca * sb
    R = np.empty((*e.shape[:-1], 3, 3))
    R[..., 0, 0] = cb * cc
    R[..., 0, 1] = -cb * sc
    R[..., 0, 2] = sb
    R[..., 1, 0] = ca * sc + sa_sb * cc
    R[..., 1, 1] = ca * cc - sa_sb * sc
    R[..., 1, 2] = -sa * cb
    R[..., 2, 0] = sa * sc - ca_sb * cc
    R[..., 2, 1] = sa * cc + ca_sb * sc
    R[..., 2, 2] = ca * cb
    return R


def _check_rotation(R: ArrayLike, name: str = "rotation") -> FloatArray:
    Rm = as_float_array(name, R)
    require_shape(name, Rm, (3, 3), what="rotation matrices")
    err = np.abs(np.einsum("...ji,...jk->...ik", Rm, Rm) - np.eye(3)).max(axis=(-2, -1))
    det = np.linalg.det(Rm)
    bad = (err > _ORTHO_TOL) | (det < 0)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        raise ValueError(
            f"{name} must be rotation matrices (orthonormal, det = +1, tolerance {_ORTHO_TOL}), "
            f"got |R^T R - I| = {err[index]:.3g} and det = {det[index]:.6g}"
            + (f" (at index {index})" if index else "")
        )
    return Rm


def euler_from_rotation(R: ArrayLike) -> FloatArray:
    """Intrinsic X-Y-Z Euler angles of rotation matrices, the inverse of `rotation_from_euler`.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 3)
        (a, b, c) [rad], a and c in (-pi, pi], b in [-pi/2, pi/2]. At gimbal lock
        (b = +-pi/2) only a +- c is defined: c = 0 is returned.
    """
    return _euler_from_rotation(_check_rotation(R, "R"))


def _euler_from_rotation(Rm: FloatArray) -> FloatArray:
    """`euler_from_rotation` of rotation matrices (..., 3, 3), without checks."""
    cos_b = np.hypot(Rm[..., 0, 0], Rm[..., 0, 1])
    lock = cos_b < 1e-9
    a = np.where(
        lock, np.arctan2(Rm[..., 2, 1], Rm[..., 1, 1]), np.arctan2(-Rm[..., 1, 2], Rm[..., 2, 2])
    )
    c = np.where(lock, 0.0, np.arctan2(-Rm[..., 0, 1], Rm[..., 0, 0]))
    # atan2 rather than arcsin(R[0, 2]): arcsin loses accuracy near the lock.
    b = np.arctan2(Rm[..., 0, 2], cos_b)
    return np.stack([a, b, c], axis=-1)


def euler_rate_matrix(euler: ArrayLike, *, degrees: bool = False) -> FloatArray:
    """Map from Euler angle rates to the angular velocity in the world frame.

    omega = E(a, b, c) @ (a', b', c'), with columns e_x, Rx(a) e_y, Rx(a) Ry(b) e_z.
    Used to turn derivatives with respect to the rotation vector into derivatives with respect
    to the Euler angles (forward-statics Jacobian).

    Parameters
    ----------
    euler : array_like, shape (..., 3)
        Angles (a, b, c) [rad, or degree with ``degrees=True``].
    degrees : bool
        Angles are given in degrees (the rates stay per radian).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        E [-]; singular where cos(b) = 0.
    """
    e = as_float_array("euler", euler, unit="deg" if degrees else "rad")
    require_shape("euler", e, (3,), what="Euler angles (a, b, c)")
    if degrees:
        e = np.deg2rad(e)
    return _euler_rate_matrix(e)


def _euler_rate_matrix(e: FloatArray) -> FloatArray:
    """`euler_rate_matrix` of a float array (..., 3) [rad], without checks."""
    ca, cb = np.cos(e[..., 0]), np.cos(e[..., 1])
    sa, sb = np.sin(e[..., 0]), np.sin(e[..., 1])
    E = np.zeros((*e.shape[:-1], 3, 3))
    E[..., 0, 0] = 1.0
    E[..., 1, 1] = ca
    E[..., 2, 1] = sa
    E[..., 0, 2] = sb
    E[..., 1, 2] = -sa * cb
    E[..., 2, 2] = ca * cb
    return E


def angular_velocity_from_euler_rates(
    euler: ArrayLike, rates: ArrayLike, *, degrees: bool = False
) -> FloatArray:
    """Angular velocity [rad/s] (world frame, (..., 3)) of Euler angle rates [rad/s] (..., 3)."""
    r = as_float_array("rates", rates, unit="rad/s")
    require_shape("rates", r, (3,))
    return np.einsum("...ij,...j->...i", euler_rate_matrix(euler, degrees=degrees), r)


def _rotation(euler: ArrayLike, rotation: ArrayLike | None) -> FloatArray:
    if rotation is not None:
        return _check_rotation(rotation)
    return rotation_from_euler(euler)


def com_from_position(
    robot: Robot,
    position: ArrayLike,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    *,
    rotation: ArrayLike | None = None,
) -> FloatArray:
    """Centre of mass P_c = p + R c in the world frame [m], shape (..., 3).

    Parameters
    ----------
    robot : Robot
        Gives the centre of mass c in the platform frame.
    position : array_like, shape (..., 3)
        Platform origin p in the world frame [m].
    euler : array_like, shape (..., 3)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    rotation : array_like, shape (..., 3, 3), optional
        Orientation as rotation matrices, used instead of ``euler``.
    """
    p = as_float_array("position", position, unit="m")
    require_shape("position", p, (3,))
    R = _rotation(euler, rotation)
    return p + R @ robot.com


def position_from_com(
    robot: Robot,
    com: ArrayLike,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    *,
    rotation: ArrayLike | None = None,
) -> FloatArray:
    """Platform origin p = P_c - R c in the world frame [m], shape (..., 3).

    Parameters
    ----------
    robot : Robot
        Gives the centre of mass c in the platform frame.
    com : array_like, shape (..., 3)
        Centre of mass P_c in the world frame [m].
    euler : array_like, shape (..., 3)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    rotation : array_like, shape (..., 3, 3), optional
        Orientation as rotation matrices, used instead of ``euler``.
    """
    c = as_float_array("com", com, unit="m")
    require_shape("com", c, (3,))
    R = _rotation(euler, rotation)
    return c - R @ robot.com


@dataclass(frozen=True)
class CableGeometry:
    """Geometry of every cable of a robot at a batch of poses (straight chords).

    Attributes
    ----------
    R : ndarray, shape (..., 3, 3)
        Platform orientation.
    position : ndarray, shape (..., 3)
        Platform origin p [m].
    A : ndarray, shape (m, 3)
        Exit points A_i [m], world frame.
    B : ndarray, shape (..., m, 3)
        Attachment points B_i = p + R b_i [m], world frame.
    Rb : ndarray, shape (..., m, 3)
        R b_i [m]: lever arms from the platform origin, world axes.
    L : ndarray, shape (..., m)
        Chord lengths |A_i B_i| [m].
    u : ndarray, shape (..., m, 3)
        Unit vectors from B_i to A_i.
    h : ndarray, shape (..., m, 3)
        Horizontal unit vectors from A_i towards B_i. For a vertical cable (x_b = 0) it is
        the world x axis: any horizontal direction serves there, since H = 0.
    x_b : ndarray, shape (..., m)
        Horizontal span of each cable [m], >= 0.
    z_b : ndarray, shape (..., m)
        Height of B_i above A_i [m] (negative for a suspended robot).
    """

    R: FloatArray
    position: FloatArray
    A: FloatArray
    B: FloatArray
    Rb: FloatArray
    L: FloatArray
    u: FloatArray
    h: FloatArray
    x_b: FloatArray
    z_b: FloatArray

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Shape of the batch of poses."""
        return tuple(self.L.shape[:-1])


def cable_geometry(
    robot: Robot,
    position: ArrayLike,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    *,
    rotation: ArrayLike | None = None,
) -> CableGeometry:
    """Attachment points, chords and vertical cable planes at a batch of poses.

    Parameters
    ----------
    robot : Robot
        The robot (A_i, b_i).
    position : array_like, shape (..., 3)
        Platform origin p in the world frame [m].
    euler : array_like, shape (..., 3)
        Orientation, intrinsic X-Y-Z Euler angles [rad]; broadcasts with ``position``.
    rotation : array_like, shape (..., 3, 3), optional
        Orientation as rotation matrices, used instead of ``euler``.

    Returns
    -------
    CableGeometry
        Arrays of shape (..., m) and (..., m, 3), ``...`` the broadcast batch shape.

    Raises
    ------
    ValueError
        If an attachment point B_i falls on its exit point A_i (the cable direction is then
        undefined).
    """
    p = as_float_array("position", position, unit="m")
    require_shape("position", p, (3,), what="platform origin (x, y, z)")
    R = _rotation(euler, rotation)
    batch = np.broadcast_shapes(p.shape[:-1], R.shape[:-2])
    m = robot.m
    Rb_own, B, AB, x_b, z_b, L, h = _chords(robot.anchors, robot.attachments, p, R)
    if not np.all(L > 0):
        index = tuple(int(i) for i in np.argwhere(~(L > 0))[0])
        cable = index[-1]
        raise ValueError(
            f"position puts the attachment point B of cable {cable} "
            f"({robot.cable_names[cable]!r}) on its exit point A = {robot.anchors[cable].tolist()} "
            f"[m], where the cable direction is undefined"
            + (f" (pose index {index[:-1]})" if index[:-1] else "")
        )
    u = AB  # reuse the buffer: u = (A - B) / L
    np.divide(u, -L[..., None], out=u)
    return CableGeometry(
        R=np.broadcast_to(R, (*batch, 3, 3)),
        position=np.broadcast_to(p, (*batch, 3)),
        A=robot.anchors,
        B=B,
        Rb=np.broadcast_to(Rb_own, (*batch, m, 3)),
        L=L,
        u=u,
        h=h,
        x_b=x_b,
        z_b=z_b,
    )


def _chords(
    anchors: FloatArray, attachments: FloatArray, p: FloatArray, R: FloatArray
) -> tuple[FloatArray, ...]:
    """The cable chords of `cable_geometry`, without checks.

    ``p`` (..., 3) and ``R`` (..., 3, 3) broadcast. Returns R b_i (the orientations' own batch
    shape), B, B - A (a fresh buffer), x_b, z_b, L and h (with the world x axis for a vertical
    cable), of the broadcast shape (..., m, ...). Nothing is divided by L (it may be 0).
    """
    batch = p.shape[:-1]
    if R.shape[:-2] != batch:
        batch = np.broadcast_shapes(batch, R.shape[:-2])
    m = attachments.shape[0]
    # R b_i over the orientations' own batch only (one product for a fixed orientation), then
    # broadcast: workspace grids of 1e6 poses spend their time allocating large arrays.
    Rb_own = attachments @ np.swapaxes(R, -1, -2)
    B = Rb_own + p[..., None, :]
    B = np.broadcast_to(B, (*batch, m, 3)) if B.shape != (*batch, m, 3) else B
    AB = B - anchors
    x_b = np.hypot(AB[..., 0], AB[..., 1])
    z_b = AB[..., 2].copy()
    L = np.hypot(x_b, z_b)
    h = np.zeros_like(AB)
    vertical = x_b == 0
    if np.count_nonzero(vertical):
        np.divide(AB[..., 0], x_b, out=h[..., 0], where=~vertical)
        np.divide(AB[..., 1], x_b, out=h[..., 1], where=~vertical)
        h[..., 0][vertical] = 1.0
    else:
        np.divide(AB[..., :2], x_b[..., None], out=h[..., :2])
    return Rb_own, B, AB, x_b, z_b, L, h


def wrench_matrix(geometry: CableGeometry) -> FloatArray:
    """Massless wrench matrix W, columns [u_i; (R b_i) x u_i], moments about the platform origin.

    Parameters
    ----------
    geometry : CableGeometry
        From `cable_geometry`.

    Returns
    -------
    ndarray, shape (..., 6, m)
        W [-, m]: W @ tau is the wrench of cable tensions tau [N] on the platform.
    """
    u, r = geometry.u, geometry.Rb
    out = np.empty((*u.shape[:-2], 6, u.shape[-2]))
    out[..., :3, :] = np.swapaxes(u, -1, -2)
    # Components of r x u, written in place (np.cross allocates several full-size arrays).
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
        np.multiply(r[..., i], u[..., j], out=out[..., 3 + k, :])
        out[..., 3 + k, :] -= r[..., j] * u[..., i]
    return out


def external_wrench(
    robot: Robot,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    mass: ArrayLike | None = None,
    applied: ArrayLike | None = None,
    *,
    rotation: ArrayLike | None = None,
) -> FloatArray:
    """External wrench on the platform: gravity at the centre of mass plus an applied wrench.

    Parameters
    ----------
    robot : Robot
        Gives the centre of mass c (platform frame) and gravity.
    euler : array_like, shape (..., 3)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    mass : array_like, shape (...), optional
        Total moving mass, taken at the platform's centre of mass [kg], >= the platform's
        own ``robot.mass`` (its default).
    applied : array_like, shape (..., 6), optional
        Further wrench on the platform [N, N m], moments about the platform origin.
    rotation : array_like, shape (..., 3, 3), optional
        Orientation as rotation matrices, used instead of ``euler``.

    Returns
    -------
    ndarray, shape (..., 6)
        w_ext [N, N m], force then moment about the platform origin, world axes; equilibrium
        is W tau + w_ext = 0.
    """
    R = _rotation(euler, rotation)
    mass_arr = total_mass(robot, mass)
    app = None
    if applied is not None:
        app = as_float_array("applied", applied, unit="N, N m")
        require_shape("applied", app, (6,), what="wrench (f_x, f_y, f_z, m_x, m_y, m_z)")
    return _external_wrench(R @ robot.com, -robot.gravity * mass_arr, app)


def _external_wrench(rc: FloatArray, weight: FloatArray, applied: FloatArray | None) -> FloatArray:
    """`external_wrench` from R c (..., 3) [m] and the weight -M g (...) [N], without checks."""
    batch = rc.shape[:-1]
    if np.shape(weight) != batch:
        batch = np.broadcast_shapes(batch, np.shape(weight))
    out = np.zeros((*batch, 6))
    out[..., 2] = weight
    # (R c) x (0, 0, F_z) = (rc_y F_z, -rc_x F_z, 0)
    out[..., 3] = rc[..., 1] * weight
    out[..., 4] = -rc[..., 0] * weight
    if applied is not None:
        out = out + applied
    return out
