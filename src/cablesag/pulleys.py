"""Swivel pulleys: where a cable leaves its pulley, straight (CASPR's construction) or sagging.

A cable with a pulley (``robot.pulleys``, see ``docs/robot-format.md``) enters it at its
anchor A_i travelling along the entry direction; the pulley swivels about that axis. A
straight cable (massless, or elastic without sag) leaves it where the line to B_i is tangent
to its circle, the pulley in the plane of the axis and B_i: `straight_exits` gives that exit
point, the wrap angle, the length on the pulley and the free chord, and optionally their
derivatives with respect to B_i (for Newton solvers). A sagging cable leaves where its own
tangent is the circle's, which depends on its forces: `sagging_exits` gives, for the free
span's H, the exit point, the wrap, the free span's length and forces and the length from the
anchor, for every cable model (``docs/pulleys.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from cablesag import cables
from cablesag._core import pulleys as _kernels
from cablesag._validation import FloatArray, as_float_array, require_positive, require_shape

if TYPE_CHECKING:
    from cablesag.robot.description import Robot

__all__ = [
    "STATUS_MESSAGES",
    "SaggingExits",
    "StraightExits",
    "cable_ends",
    "core_arrays",
    "exit_failure_message",
    "has_pulleys",
    "sagging_exits",
    "straight_exits",
]

#: Status codes of the pulley kernels (``cablesag._core.pulleys``), and what they mean.
OK = _kernels.OK
ON_AXIS = _kernels.ON_AXIS
INSIDE = _kernels.INSIDE
NOT_CONVERGED = _kernels.NOT_CONVERGED
VERTICAL_SPAN = _kernels.VERTICAL_SPAN
MODEL_FAILED = _kernels.MODEL_FAILED
ALONG_AXIS = _kernels.ALONG_AXIS
STATUS_MESSAGES = {
    OK: "converged",
    ON_AXIS: "B lies on the pulley's swivel axis: the pulley's plane is undefined",
    ALONG_AXIS: "the free span would leave the pulley along its swivel axis: the pulley's "
    "plane is undefined",
    INSIDE: "B lies inside or on the pulley's circle: no cable from B is tangent to it",
    NOT_CONVERGED: f"the exit point did not settle in {_kernels.EXIT_MAX_ITER} iterations",
    VERTICAL_SPAN: "the free span from the exit point is vertical (x_b = 0): no cable with "
    "H > 0 ends at B",
    MODEL_FAILED: "the cable model's inverse failed on the free span",
}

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


def has_pulleys(robot: Robot) -> bool:
    """Whether some cable of the robot runs over a pulley of radius > 0 (otherwise every
    computation is the point model's, bit for bit)."""
    return robot.pulleys is not None and bool(np.any(robot.pulleys.radius > 0))


_NONE = (np.zeros((0, 3)), np.zeros(0))

#: An entry direction counts as vertical (a vertical swivel axis) within this angle [rad].
VERTICAL_TOL = 1e-12


def cable_ends(robot: Robot, what: str) -> FloatArray:
    """The cables' fixed ends as forward statics' kernels take them (``cablesag._core.forward``):
    the anchors (m, 3) without pulleys, else rows (m, 7) of anchor [m], unit entry direction
    [-] and radius [m] (0: no pulley).

    Forward statics over a pulley solves the elastic catenary in the vertical plane through
    the anchor and B (docs/pulleys.md (b)), exact for a vertical swivel axis only: a pulley
    whose entry direction is tilted from the vertical (by more than `VERTICAL_TOL` rad) is
    refused, naming ``what``, the cable and its tilt.
    """
    anchors = np.ascontiguousarray(robot.anchors, dtype=np.float64)
    if not has_pulleys(robot):
        return anchors
    assert robot.pulleys is not None
    entry, radius = robot.pulleys.entry, robot.pulleys.radius
    tilt = np.arccos(np.clip(np.abs(entry[:, 2]), 0.0, 1.0))
    tilted = np.flatnonzero((radius > 0) & (tilt > VERTICAL_TOL))
    if tilted.size:
        i = int(tilted[0])
        raise ValueError(
            f"{what} models swivel pulleys with a vertical axis only: cable {i} "
            f"({robot.cable_names[i]!r}) of robot {robot.name!r} enters its pulley along "
            f"{entry[i].tolist()}, tilted {np.degrees(tilt[i]):.6g} degrees from the vertical "
            f"(inverse kinematics and the static analyses take any axis)"
        )
    return np.ascontiguousarray(np.concatenate([anchors, entry, radius[:, None]], axis=1))


def core_arrays(robot: Robot) -> tuple[FloatArray, FloatArray]:
    """The pulleys as the core's analysis kernels take them: entry directions (m, 3) [-] and
    radii (m,) [m], or arrays of length 0 for a robot without pulleys of radius > 0."""
    if not has_pulleys(robot):
        return _NONE
    assert robot.pulleys is not None
    return np.ascontiguousarray(robot.pulleys.entry), np.ascontiguousarray(robot.pulleys.radius)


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
    index = tuple(int(i) for i in np.unravel_index(pose, batch)) if batch else ()
    raise ValueError(
        exit_failure_message(robot, cable, int(status[pose, cable]), B[pose, cable], index)
    )


def exit_failure_message(
    robot: Robot, cable: int, status: int, point: ArrayLike, pose: tuple[int, ...] = ()
) -> str:
    """The error text of a cable whose straight construction failed (status ``ON_AXIS`` or
    ``INSIDE``) at the attachment point ``point`` [m] of the pose ``pose`` (its index in the
    batch, () for one pose); shared with the analyses."""
    assert robot.pulleys is not None  # (a cable without a pulley never fails)
    where = f" at pose {pose}" if pose else ""
    anchor = robot.anchors[cable].tolist()
    radius = float(robot.pulleys.radius[cable])
    if status == _kernels.ON_AXIS:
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
    return (
        f"B of cable {cable} ({robot.cable_names[cable]!r}){where}, "
        f"{np.asarray(point, dtype=float).tolist()} [m], {why}"
    )


@dataclass(frozen=True)
class SaggingExits:
    """Where cables with given horizontal tensions leave their pulleys, and their lengths.

    Attributes
    ----------
    centres : ndarray, shape (..., m, 3)
        Centre of each pulley, swivelled to where the cable pulls it [m].
    exit_points : ndarray, shape (..., m, 3)
        Where each cable leaves its pulley [m] (the anchor without a pulley).
    wrap : ndarray, shape (..., m)
        Wrap angle from the anchor to the exit point [rad] (0 without a pulley).
    L0_free : ndarray, shape (..., m)
        Unstrained length of the free span, from the exit point to B [m].
    L0 : ndarray, shape (..., m)
        Unstrained length from the anchor: ``L0_free`` plus the arc, stretched by
        ``tension_A`` for the elastic models [m].
    V : ndarray, shape (..., m)
        Vertical tension of the free span at B [N].
    H : ndarray, shape (..., m)
        The horizontal tensions given [N].
    tension_A, tension_B : ndarray, shape (..., m)
        Tension at the exit point (carried by the arc to the winch) and at B [N].
    converged : ndarray of bool, shape (..., m)
        False where there is no answer (the values are then NaN; ``status`` says why).
    status : ndarray of int, shape (..., m)
        A code of `STATUS_MESSAGES`; ``MODEL_FAILED``: ``model_status`` holds the model's.
    model_status : ndarray of int, shape (..., m)
        The model inverse's status (``cablesag.cables.STATUS_MESSAGES``).
    iterations : ndarray of int, shape (..., m)
        Model inverses evaluated by the exit point's fixed point.
    """

    centres: FloatArray
    exit_points: FloatArray
    wrap: FloatArray
    L0_free: FloatArray
    L0: FloatArray
    V: FloatArray
    H: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    converged: np.ndarray
    status: np.ndarray
    model_status: np.ndarray
    iterations: np.ndarray

    def message(self, index: int | tuple[int, ...]) -> str:
        """Text of the status of one cable."""
        status = int(np.asarray(self.status)[index])
        if status == MODEL_FAILED:
            model = int(np.asarray(self.model_status)[index])
            return f"{STATUS_MESSAGES[status]}: {cables.STATUS_MESSAGES[model]}"
        return STATUS_MESSAGES[status]


def sagging_exits(
    robot: Robot, B: ArrayLike, H: ArrayLike, *, model: str = "elastic-catenary"
) -> SaggingExits:
    """Where cables leave the robot's pulleys for the free spans' horizontal tensions H.

    Each cable leaves its pulley where its own tangent (the model's, with its sag) is the
    circle's direction of travel, the pulley swivelling about its axis to hold that tangent
    (``docs/pulleys.md``); ``massless`` and ``elastic`` cables are straight: CASPR's
    construction. Solved exactly for any entry direction.

    Parameters
    ----------
    robot : Robot
        The robot; without pulleys every cable leaves from its anchor.
    B : array_like, shape (..., m, 3)
        Attachment points in the world frame [m].
    H : array_like, shape (..., m)
        Horizontal tension of each free span [N], > 0; broadcasts with B's batch.
    model : str
        Cable model (``cablesag.cables.MODEL_NAMES``).

    Returns
    -------
    SaggingExits

    Raises
    ------
    ValueError
        Where some B_i lies on its pulley's swivel axis or inside its circle (as
        `straight_exits`), or for a bad argument.

    Examples
    --------
    >>> import numpy as np
    >>> from cablesag import load_robot
    >>> robot = load_robot("cogiro-pulleys")
    >>> B = robot.anchors + np.array([3.0, 0.0, -4.0])
    >>> x = sagging_exits(robot, B, 500.0)
    >>> float(np.rad2deg(x.wrap[0] - straight_exits(robot, B).wrap[0]).round(3))  # the sag's
    0.069
    """
    code = cables.MODEL_NAMES.index(cables.model(model).name)
    b = as_float_array("B", B, unit="m")
    m = robot.m
    require_shape("B", b, (m, 3), what=f"one attachment point per cable of {robot.name!r}")
    h = require_positive("H", as_float_array("H", H, unit="N"), unit="N")
    try:
        batch = np.broadcast_shapes(b.shape[:-2], h.shape[:-1] if h.ndim else ())
        if h.ndim and h.shape[-1] not in (1, m):
            raise ValueError
    except ValueError:
        raise ValueError(
            f"H of shape {h.shape} must broadcast to one value per cable of B's batch "
            f"{b.shape[:-2]} ({m} cables)"
        ) from None
    Bf = np.ascontiguousarray(np.broadcast_to(b, (*batch, m, 3)).reshape(-1, m, 3))
    Hf = np.ascontiguousarray(np.broadcast_to(h, (*batch, m)).reshape(-1, m))
    if robot.pulleys is None:
        radius, entry = np.zeros(m), np.tile([0.0, 0.0, 1.0], (m, 1))
    else:
        radius, entry = robot.pulleys.radius, robot.pulleys.entry
    exit_points, centres, values, counts = _kernels.sagging_exits(
        code,
        np.ascontiguousarray(robot.anchors),
        np.ascontiguousarray(entry),
        np.ascontiguousarray(radius),
        np.ascontiguousarray(robot.EA),
        np.ascontiguousarray(robot.w),
        Bf,
        Hf,
    )
    status = counts[1]
    bad = (status == ON_AXIS) | (status == INSIDE)
    if bad.any():
        _refuse(robot, Bf, np.where(bad, status, OK), batch)
    shaped = {
        "wrap": values[0],
        "L0_free": values[1],
        "V": values[2],
        "tension_A": values[3],
        "tension_B": values[4],
        "L0": values[5],
    }
    return SaggingExits(
        centres=centres.reshape(*batch, m, 3),
        exit_points=exit_points.reshape(*batch, m, 3),
        H=Hf.reshape(*batch, m),
        converged=(status == _kernels.OK).reshape(*batch, m),
        status=status.reshape(*batch, m),
        model_status=counts[2].reshape(*batch, m),
        iterations=counts[0].reshape(*batch, m),
        **{k: v.reshape(*batch, m) for k, v in shaped.items()},
    )
