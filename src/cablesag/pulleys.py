"""Swivel pulleys: where a straight cable leaves its pulley (CASPR's construction).

A cable with a pulley (``robot.pulleys``, see ``docs/robot-format.md``) enters it at its
anchor A_i travelling along the entry direction; the pulley lies in the plane of the swivel
axis and the attachment point B_i, and a straight cable (massless, or elastic without sag)
leaves it where the line to B_i is tangent to its circle. `straight_exits` gives that exit
point, the wrap angle, the length on the pulley and the free chord, and optionally their
derivatives with respect to B_i (for Newton solvers). The sagging cable's exit point, where
its own tangent is the circle's, is worked out in ``docs/pulleys.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from cablesag._core import pulleys as _kernels
from cablesag._validation import FloatArray, as_float_array, require_shape

if TYPE_CHECKING:
    from cablesag.robot.description import Robot

__all__ = ["StraightExits", "straight_exits"]

# Below this many cables (about 2 ms of work on one core) starting the threads, a few tenths of
# a millisecond, saves too little.
_PARALLEL_MIN = 20_000


@dataclass(frozen=True)
class StraightExits:
    """Where straight cables leave their pulleys, for a batch of poses.

    Attributes
    ----------
    centres : ndarray, shape (..., m, 3)
        Centre of each pulley [m] (the anchor for a cable without a pulley).
    exit_points : ndarray, shape (..., m, 3)
        Where each cable leaves its pulley [m] (the anchor without a pulley).
    wrap : ndarray, shape (..., m)
        Wrap angle on the pulley, from the anchor to the exit point, in (0, 2 pi) [rad]
        (0 without a pulley).
    arc : ndarray, shape (..., m)
        Length of cable on the pulley, radius times wrap [m] (as it lies on the pulley; an
        elastic model's unstrained arc is shorter by its strain).
    chord : ndarray, shape (..., m)
        Free chord from the exit point to B [m]; ``arc + chord`` is the length of a massless
        cable from its anchor.
    dexit_dB : ndarray, shape (..., m, 3, 3), or None
        Derivative of the exit point with respect to B [-] (rows: components of the exit
        point), with ``derivatives=True``.
    dwrap_dB : ndarray, shape (..., m, 3), or None
        Derivative of the wrap angle with respect to B [rad/m], with ``derivatives=True``.
    """

    centres: FloatArray
    exit_points: FloatArray
    wrap: FloatArray
    arc: FloatArray
    chord: FloatArray
    dexit_dB: FloatArray | None = None
    dwrap_dB: FloatArray | None = None


def straight_exits(robot: Robot, B: ArrayLike, *, derivatives: bool = False) -> StraightExits:
    """Exit points, wrap angles and free chords of straight cables over the robot's pulleys.

    Parameters
    ----------
    robot : Robot
        The robot; without pulleys every cable leaves from its anchor.
    B : array_like, shape (..., m, 3)
        Attachment points B_i in the world frame [m], e.g. ``cable_geometry(...).B``.
    derivatives : bool
        Also give the derivatives of the exit points and wrap angles with respect to B.

    Returns
    -------
    StraightExits

    Raises
    ------
    ValueError
        Where some B_i lies on its pulley's swivel axis (the pulley's plane is then
        undefined) or inside or on its circle (no line from B_i is tangent to it).

    Examples
    --------
    >>> import numpy as np
    >>> from cablesag import load_robot
    >>> robot = load_robot("cogiro-pulleys")
    >>> B = robot.anchors + np.array([3.0, 0.0, -4.0])   # 5 m away, 53 degrees down
    >>> float(np.rad2deg(straight_exits(robot, B).wrap[0]).round(3))
    143.643
    """
    b = as_float_array("B", B, unit="m")
    m = robot.m
    require_shape("B", b, (m, 3), what=f"one attachment point per cable of {robot.name!r}")
    batch = b.shape[:-2]
    flat = np.ascontiguousarray(b.reshape(-1, m, 3))
    if robot.pulleys is None:
        radius, entry = np.zeros(m), np.tile([0.0, 0.0, 1.0], (m, 1))
    else:
        radius, entry = robot.pulleys.radius, robot.pulleys.entry
    kernel = (
        _kernels.straight_exits
        if flat.shape[0] * m >= _PARALLEL_MIN
        else _kernels.straight_exits_serial
    )
    status, centre, exit_point, wrap, arc, chord, dx, dw = kernel(
        np.ascontiguousarray(robot.anchors),
        np.ascontiguousarray(entry),
        np.ascontiguousarray(radius),
        flat,
        derivatives,
    )
    if np.any(status != _kernels.OK):
        _refuse(robot, flat, status, batch)
    return StraightExits(
        centres=centre.reshape(*batch, m, 3),
        exit_points=exit_point.reshape(*batch, m, 3),
        wrap=wrap.reshape(*batch, m),
        arc=arc.reshape(*batch, m),
        chord=chord.reshape(*batch, m),
        dexit_dB=dx.reshape(*batch, m, 3, 3) if derivatives else None,
        dwrap_dB=dw.reshape(*batch, m, 3) if derivatives else None,
    )


def _refuse(robot: Robot, B: FloatArray, status: np.ndarray, batch: tuple[int, ...]) -> None:
    """Raise the error of the first cable whose construction failed."""
    pose, cable = (int(i) for i in np.argwhere(status != _kernels.OK)[0])
    assert robot.pulleys is not None  # (a cable without a pulley never fails)
    where = f" at pose {tuple(int(i) for i in np.unravel_index(pose, batch))}" if batch else ""
    point = B[pose, cable].tolist()
    anchor = robot.anchors[cable].tolist()
    radius = float(robot.pulleys.radius[cable])
    if status[pose, cable] == _kernels.ON_AXIS:
        why = (
            f"lies on the swivel axis of its pulley (the line through its anchor {anchor} "
            f"along {robot.pulleys.entry[cable].tolist()}, within {_kernels.AXIS_TOL:g} of "
            f"|B - A|): the pulley's plane, and so its exit point, is undefined"
        )
    else:
        why = (
            f"lies inside or on its pulley's circle (radius {radius!r} m, anchor {anchor}): no "
            f"straight cable from B is tangent to it"
        )
    raise ValueError(
        f"B of cable {cable} ({robot.cable_names[cable]!r}){where}, {point} [m], {why}"
    )
