"""Rotations, poses, cable planes, the wrench matrix and the external wrench.

Conventions (``docs/glossary.md``): intrinsic X-Y-Z Euler angles, R = Rx(a) Ry(b) Rz(c);
B_i = p + R b_i; u_i is the unit vector from B_i to A_i; each cable lies in the vertical plane
through A_i and B_i, with the horizontal unit vector h_i from A_i towards B_i, the horizontal
span x_b >= 0 and the height z_b of B_i above A_i. Every function works on a batch of poses:
leading axes broadcast, and a single pose gives arrays without batch axes.

Over swivel pulleys (``robot.pulleys``) the cables leave from exit points that move with the
pose; `cable_geometry` knows no forces, so it gives the straight cables' (CASPR's construction,
``cablesag.pulleys.straight_exits``) and the free chords from them. The analyses find each
sagging cable's own exit point (``docs/pulleys.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from cablesag import _batching, pulleys
from cablesag._core import geometry as core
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
    return _over_batch(core.rotation_from_euler_batch, e, 1, (3, 3))


def _over_batch(kernel: Any, arr: FloatArray, tail: int, out_tail: tuple[int, ...]) -> FloatArray:
    """A core batch kernel of one input (..., *tail) over its batch, reshaped back."""
    batch = arr.shape[: arr.ndim - tail]
    flat = np.ascontiguousarray(arr.reshape(-1, *arr.shape[arr.ndim - tail :]))
    return np.asarray(kernel(flat)).reshape(*batch, *out_tail)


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
    return _over_batch(core.euler_from_rotation_batch, _check_rotation(R, "R"), 2, (3,))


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
    return _over_batch(core.euler_rate_matrix_batch, e, 1, (3, 3))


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


def _rotated_com(robot: Robot, R: FloatArray) -> FloatArray:
    """R c [m], (..., 3), of rotations R (..., 3, 3)."""
    return _over_batch(
        lambda flat: core.rotate_batch(flat, np.ascontiguousarray(robot.com)[None]), R, 2, (3,)
    )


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
    return p + _rotated_com(robot, R)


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
    return c - _rotated_com(robot, R)


@dataclass(frozen=True)
class CableGeometry:
    """Geometry of every cable of a robot at a batch of poses (straight chords).

    Over swivel pulleys the chords are the free chords of straight cables, from the exit points
    of CASPR's construction (``exit_points``) to B_i: ``L``, ``u``, ``h``, ``x_b`` and ``z_b``
    are those of the free chords, and the cable runs over ``wrap`` radians of its pulley from
    its anchor before it.

    Attributes
    ----------
    R : ndarray, shape (..., 3, 3)
        Platform orientation.
    position : ndarray, shape (..., 3)
        Platform origin p [m].
    A : ndarray, shape (m, 3)
        Anchors A_i [m], world frame: the exit points of the point model, or where the cables
        enter their pulleys.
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
    exit_points : ndarray, shape (..., m, 3)
        Where each straight cable leaves for B_i [m]: A_i without a pulley (a read-only view
        of ``A``), else the tangent point of CASPR's construction.
    wrap : ndarray, shape (..., m)
        Wrap angle of the straight cable on its pulley [rad], 0 without one.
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
    exit_points: FloatArray
    wrap: FloatArray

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
        Arrays of shape (..., m) and (..., m, 3), ``...`` the broadcast batch shape; over
        pulleys, of the straight cables' free chords.

    Raises
    ------
    ValueError
        If an attachment point B_i falls on its exit point A_i (the cable direction is then
        undefined), or on its pulley's swivel axis or inside its circle.
    """
    p = as_float_array("position", position, unit="m")
    require_shape("position", p, (3,), what="platform origin (x, y, z)")
    R = _rotation(euler, rotation)
    batch, (p_rows, R_rows) = _batching.flat_rows({"position": (p, 1), "orientation": (R, 2)})
    m = robot.m
    attachments = np.ascontiguousarray(robot.attachments)
    exits = np.ascontiguousarray(robot.anchors)[None]
    Rb, B, u, h, x_b, z_b, L, bad_pose, bad_cable = core.chords_batch(
        exits, attachments, p_rows, R_rows
    )
    if pulleys.has_pulleys(robot):
        straight = pulleys.straight_exits(robot, B.reshape(*batch, m, 3))
        exit_points, wrap = straight.exit_points, straight.wrap
        Rb, B, u, h, x_b, z_b, L, bad_pose, bad_cable = core.chords_batch(
            np.ascontiguousarray(exit_points.reshape(-1, m, 3)), attachments, p_rows, R_rows
        )
    else:
        exit_points = np.broadcast_to(robot.anchors, (*batch, m, 3))
        wrap = np.zeros((*batch, m))
    if bad_pose >= 0:
        raise ValueError(on_exit_point_message(robot, bad_cable, np.unravel_index(bad_pose, batch)))
    return CableGeometry(
        R=np.broadcast_to(R, (*batch, 3, 3)),
        position=np.broadcast_to(p, (*batch, 3)),
        A=robot.anchors,
        B=B.reshape(*batch, m, 3),
        Rb=Rb.reshape(*batch, m, 3),
        L=L.reshape(*batch, m),
        u=u.reshape(*batch, m, 3),
        h=h.reshape(*batch, m, 3),
        x_b=x_b.reshape(*batch, m),
        z_b=z_b.reshape(*batch, m),
        exit_points=exit_points,
        wrap=wrap,
    )


def on_exit_point_message(robot: Robot, cable: int, pose: tuple[int, ...]) -> str:
    """The error text of a pose that puts the attachment point B of ``cable`` on its exit
    point A (``pose``: its index in the batch, () for one pose); shared with the analyses."""
    where = f" (pose index {tuple(int(i) for i in pose)})" if pose else ""
    return (
        f"position puts the attachment point B of cable {cable} "
        f"({robot.cable_names[cable]!r}) on its exit point A = {robot.anchors[cable].tolist()} "
        f"[m], where the cable direction is undefined{where}"
    )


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
    batch, (u, Rb) = _batching.flat_rows({"u": (geometry.u, 2), "Rb": (geometry.Rb, 2)})
    return np.asarray(core.wrench_matrix_batch(u, Rb)).reshape(*batch, 6, u.shape[1])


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
    weight = -robot.gravity * mass_arr
    named = {"orientation": (_rotated_com(robot, R), 1), "mass": (weight, 0)}
    if app is not None:
        named["applied"] = (app, 1)
    batch, arrays = _batching.flat_rows(named)
    applied_rows = arrays[2] if app is not None else np.zeros((1, 6))
    return np.asarray(core.external_wrench_batch(arrays[0], arrays[1], applied_rows)).reshape(
        *batch, 6
    )
