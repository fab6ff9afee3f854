"""Static analyses of a robot at a pose: massless, simplified (eq. 20/23) and exact.

Three ways to find cable forces that hold the platform, from the crudest to the reference:

``"massless"``
    Straight, weightless cables: ``W t + w_ext = 0`` with ``tension_min <= t <= tension_max``.
    ``H = t x_b / L`` and ``V = t z_b / L``; the tension is the same at both ends.
``"simplified"``
    The linear relation of eq. 20 (paper ref. [13]), ``V_i = H_i z_b,i / x_b,i + w_i L_i / 2``,
    makes the cable force ``f_i = H_i (L_i / x_b,i) u_i - (w_i L_i / 2) e_z``, so equilibrium is
    linear in the horizontal components:
    ``W diag(L / x_b) H = -w_ext + sum_i (w_i L_i / 2) [e_z; Rb_i x e_z]`` (eq. 23).  The bounds
    of eq. 24 apply to ``H`` (``bounds="H"``, the paper's choice) or to the tension at B
    (``bounds="tension_B"``, turned exactly into bounds on ``H`` per cable).  The cable weight
    is ``w L`` (the chord), half of it carried at each end, so ``tension_A`` is
    ``sqrt(H^2 + (V - w L)^2)``.
``"exact"``
    Elastic-catenary cables (Irvine): each cable's ``V_i(H_i)`` and ``L0_i`` come from the
    elastic-catenary inverse at ``H_i``, and the 6 equilibrium equations in the m unknowns ``H``
    are solved by Newton from the simplified solution ``H_s``.  With m > 6 the equations leave
    ``m - 6`` degrees of freedom; the rule that fixes them: **the correction ``H - H_s`` is
    orthogonal to the null space of the simplified matrix ``W diag(L / x_b)``**, i.e. the exact
    solution keeps the null-space coordinates of the simplified one and only its particular
    part changes.  That leaves a square 6 x 6 Newton system in the row-space coordinates.  The
    bounds are checked again on the exact forces.

Every analysis runs in the compiled core (``cablesag._core.statics`` and ``_core.exact``), one
pose at a time, in chunks on threads for large batches, writing straight into the results:
memory stays flat whatever the batch size.

Over swivel pulleys (``robot.pulleys``, ``docs/pulleys.md``) the cables leave from exit
points that move with the pose: the massless analysis' straight cables from CASPR's
construction (exact), the simplified analysis' cables of eq. 20 from where their own tangent,
which depends on H, is the pulley's: the analysis and its exit points iterated to a fixed
point in the core. The forces, spans and chords are then the free spans', and the results
give the exit points and wrap angles. The exact analysis' elastic catenaries leave where
their own tangent is the pulley's, the exit points moving with H inside its Newton (exact
for any swivel axis), from the simplified analysis over the pulleys.

Internal interface (``kinematics.inverse`` builds on it): `check_options`, `prepare_poses`
(a validated, flat `Poses`), `solve` (the analyses of a `Poses`, as a `Statics` in the batch's
shape) and `Statics.result`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cablesag import _batching, pulleys
from cablesag._core import exact as core_exact
from cablesag._core import pulleys as core_pulleys
from cablesag._core import statics as core
from cablesag._core.cables import elastic_catenary_dV_dH_batch
from cablesag._sizes import check_poses
from cablesag._validation import (
    FloatArray,
    as_float_array,
    check_choice,
    require_shape,
    total_mass,
)
from cablesag.geometry import on_exit_point_message, wrench_matrix
from cablesag.statics import distribution

__all__ = [
    "ANALYSES",
    "BOUNDS",
    "METHODS",
    "X_B_MIN",
    "StaticsResult",
    "elastic_catenary_dV_dH",
    "simplified_system",
    "tension_distribution",
]

ANALYSES = ("simplified", "massless", "exact")
METHODS = distribution.METHODS
BOUNDS = ("H", "tension_B")

# Status codes of StaticsResult.status (the reason text says more).
STATUS_OK = core.OK
STATUS_DISTRIBUTION_FAILED = core.DISTRIBUTION_FAILED
STATUS_VERTICAL_CABLE = core.VERTICAL_CABLE
STATUS_NOT_CONVERGED = core_exact.NOT_CONVERGED
STATUS_BOUND_VIOLATED = core_exact.BOUND_VIOLATED
STATUS_NO_START = core_exact.NO_START
STATUS_PULLEY_FAILED = core.PULLEY_FAILED

_EXACT_MAX_ITER = core_exact.MAX_ITER  # Newton's iteration limit (read at each call)
X_B_MIN = core.X_B_MIN  # [m] below this span a cable counts as vertical (L / x_b breaks down)

_ANALYSIS_CODES = {"massless": core.MASSLESS, "simplified": core.SIMPLIFIED}
_NO_ROTATION = np.zeros(3)  # the default orientation, and no applied wrench (never written)
_NO_WRENCH = np.zeros(6)
BOUNDS_CODES = {"H": core.BOUNDS_H, "tension_B": core.BOUNDS_TENSION_B}
"""The core's code of each bounds option (internal interface)."""


def exact_max_iter() -> int:
    """The exact analysis' Newton iteration limit (internal interface; read at each call)."""
    return _EXACT_MAX_ITER


@dataclass(frozen=True, eq=False)
class StaticsResult:
    """Cable forces that hold the platform at a batch of poses.

    Shapes: ``(..., m)`` per cable, ``(...)`` per pose, where ``...`` is the batch shape of the
    pose inputs (empty for a single pose).

    Attributes
    ----------
    analysis : str
        ``"massless"``, ``"simplified"`` or ``"exact"``.
    method : str
        Tension distribution method used (for ``"exact"``: the one of its simplified start).
    bounds : str
        Bounded quantity: ``"tension"`` (massless), ``"H"`` or ``"tension_B"``.
    H : ndarray, shape (..., m)
        Horizontal component of the cable tension [N].  NaN where ``success`` is False.
    V : ndarray, shape (..., m)
        Vertical component of the tension at B, along the arc from A to B [N].
    tension_B, tension_A : ndarray, shape (..., m)
        Tension at B and at A [N].
    bounded : ndarray, shape (..., m)
        The quantity the bounds apply to (tension, H or tension_B) [N].
    lower, upper : ndarray, shape (m,)
        The bounds on ``bounded`` [N] (the robot's tension limits).
    success : ndarray of bool, shape (...)
        The solver found forces (distribution succeeded; for ``"exact"``, Newton converged).
    feasible : ndarray of bool, shape (...)
        ``success`` and every ``bounded`` within ``[lower, upper]``.
    status : ndarray of int, shape (...)
        0 if feasible, else a code (1 distribution failed, 2 vertical cable, 3 Newton did not
        converge, 4 bound violated by the exact forces, 5 no simplified start, 6 the exit
        points over the pulleys did not settle).
    reason : ndarray of str, shape (...)
        Empty if feasible, else why not.
    iterations : ndarray of int, shape (...)
        Newton iterations (``"exact"``); for the simplified analysis over pulleys, the
        iterations of its exit points (each one more analysis), else 0.
    residual : ndarray, shape (...)
        Norm of the 6 equilibrium equations of the analysis' own cable model at the
        solution [N, N m mixed]; NaN where ``success`` is False.
    position, euler : ndarray, shape (..., 3)
        Pose: platform origin [m] and intrinsic X-Y-Z Euler angles [rad].
    x_b, z_b, L : ndarray, shape (..., m)
        Cable-plane span, height of B above A and chord [m]; over a pulley, of the free span
        from the exit point.
    exit_points : ndarray, shape (..., m, 3)
        Where each cable leaves for B [m]: its anchor without a pulley; over a pulley, the
        analysis' own exit point (massless: CASPR's straight construction; simplified: where
        eq. 20's cable, weight w L, leaves along the circle's tangent; exact: where the
        elastic catenary does; at a pose where the analysis failed, the straight
        construction's, or for the exact analysis whose Newton failed its last iterate's).
    wrap : ndarray, shape (..., m)
        Wrap angle on the pulley from the anchor to the exit point [rad] (0 without one).
    """

    analysis: str
    method: str
    bounds: str
    H: FloatArray
    V: FloatArray
    tension_B: FloatArray
    tension_A: FloatArray
    bounded: FloatArray
    lower: FloatArray
    upper: FloatArray
    success: np.ndarray
    feasible: np.ndarray
    status: np.ndarray
    reason: np.ndarray
    iterations: np.ndarray
    residual: FloatArray
    position: FloatArray
    euler: FloatArray
    x_b: FloatArray
    z_b: FloatArray
    L: FloatArray
    exit_points: FloatArray
    wrap: FloatArray


# --------------------------------------------------------------------------------------------
# Inputs (internal interface)


@dataclass(eq=False, slots=True)  # internal, read-only by use: faster to make
class Poses:
    """A validated batch of poses, flat: what `prepare_poses` makes of a public call's inputs.

    Each input has 1 row (shared by every pose: one orientation or mass is never copied) or
    ``n`` rows.

    Attributes
    ----------
    shape : tuple of int
        Batch shape of the call (``n`` its size).
    n : int
        Number of poses.
    point : ndarray, shape (1 or n, 3)
        Centre of mass (``from_com``) or platform origin [m], world frame.
    from_com : bool
        ``point`` is the centre of mass.
    euler : ndarray, shape (1 or n, 3)
        Intrinsic X-Y-Z Euler angles [rad].
    weight : ndarray, shape (1 or n,)
        Vertical force of gravity on the total moving mass, -M g [N].
    applied : ndarray, shape (1 or n, 6)
        Wrench applied besides gravity [N, N m], moments about the platform origin.
    """

    shape: tuple[int, ...]
    n: int
    point: FloatArray
    from_com: bool
    euler: FloatArray
    weight: FloatArray
    applied: FloatArray

    def args(self, robot: Any, start: int = 0, stop: int | None = None) -> tuple[Any, ...]:
        """The pose arguments of the core's batch kernels (exits to applied), of poses
        start:stop (default all)."""
        stop = self.n if stop is None else stop
        rows = _batching.rows
        return (
            np.ascontiguousarray(robot.anchors)[None],
            np.ascontiguousarray(robot.attachments),
            np.ascontiguousarray(robot.com, dtype=np.float64),
            rows(self.point, start, stop),
            self.from_com,
            rows(self.euler, start, stop),
            rows(self.weight, start, stop),
            rows(self.applied, start, stop),
        )


def check_options(analysis: str, method: str, bounds: str) -> None:
    """Refuse an unknown analysis, tension distribution method or bounds."""
    check_choice("analysis", analysis, ANALYSES)
    check_choice("method", method, METHODS)
    check_choice("bounds", bounds, BOUNDS)


def _vector3(name: str, value: ArrayLike, unit: str) -> FloatArray:
    arr = as_float_array(name, value, unit=unit)
    require_shape(name, arr, (3,), what=f"{name} as x, y, z [{unit}]")
    return arr


def prepare_poses(
    robot: Any,
    com: ArrayLike | None,
    position: ArrayLike | None,
    euler: ArrayLike,
    mass: ArrayLike | None,
    applied: ArrayLike | None,
) -> Poses:
    """Validate a public call's poses once (the rest runs without checks) and flatten them."""
    if (com is None) == (position is None):
        raise ValueError(
            "give exactly one of com (centre of mass [m]) or position (platform origin [m]), "
            f"got {'both' if com is not None else 'neither'}"
        )
    given, value = ("com", com) if com is not None else ("position", position)
    assert value is not None
    point = _vector3(given, value, "m")
    # The default orientation needs no checks (one pose costs tens of microseconds in numpy
    # calls).
    if type(euler) is tuple and euler == (0.0, 0.0, 0.0):
        angles = _NO_ROTATION
    else:
        angles = _vector3("euler", euler, "rad")
    weight = -robot.gravity * total_mass(robot, mass)
    if applied is not None:
        wrench = as_float_array("applied", applied, unit="N, N m")
        require_shape("applied", wrench, (6,), what="force [N] and moment [N m]")
    else:
        wrench = _NO_WRENCH
    if point.ndim == 1 and angles.ndim == 1 and weight.ndim == 0 and wrench.ndim == 1:
        return Poses((), 1, point.reshape(1, 3), com is not None, angles.reshape(1, 3),
                     weight.reshape(1), wrench.reshape(1, 6))  # fmt: skip
    named: dict[str, tuple[np.ndarray, int]] = {
        given: (point, 1),
        "euler": (angles, 1),
        "mass": (weight, 0),
        "applied": (wrench, 1),
    }
    try:
        # the size is checked before a broadcast input is copied to the batch's size
        shape, (point, angles, weight, wrench) = _batching.flat_rows(
            named, before=lambda n: check_poses(n, robot.m, pulleys=pulleys.has_pulleys(robot))
        )
    except _batching.BroadcastError as exc:
        listed = ", ".join(
            f"{k} batch {a.shape[: a.ndim - t]}"
            for k, (a, t) in named.items()
            if k != "applied" or applied is not None
        )
        raise ValueError(f"pose inputs do not broadcast together: {listed}") from exc
    return Poses(shape, math.prod(shape), point, com is not None, angles, weight, wrench)


# --------------------------------------------------------------------------------------------
# The analyses on flat batches (internal interface)


@dataclass(eq=False, slots=True)  # internal, read-only by use: faster to make
class Statics:
    """Static analyses of a batch of poses (what `solve` returns), in the batch's shape ``...``
    (``reshape(n, ...)`` of any array is a view: its flat form).

    Attributes
    ----------
    shape : tuple of int
        Batch shape of the call (n poses).
    position, euler : ndarray, shape (..., 3)
        Platform origin [m] and Euler angles [rad] of every pose.
    x_b, z_b, L : ndarray, shape (..., m)
        Cable-plane span, height of B above A and chord [m] (over pulleys, of the first
        analysis' free spans; each analysis' own are in its fields).
    exit_points : ndarray, shape (..., m, 3)
        The anchors, or over pulleys the first analysis' exit points [m].
    wrap : ndarray, shape (..., m)
        Zeros, or over pulleys the first analysis' wrap angles [rad].
    B : ndarray, shape (..., m, 3), or None
        Attachment points [m], over pulleys (None without).
    fields : dict of str to dict
        Per analysis, the fields of `StaticsResult` ((..., m) per cable, (...) per pose; over
        pulleys ``x_b``, ``z_b``, ``L``, ``exit_points`` and ``wrap`` too), and, from the linear
        analyses, ``nu`` (..., m) and ``nu_max`` (...) (w x_b / H, eq. 21 and 35; NaN where
        infeasible) and two flags: ``every_feasible`` (every pose) and ``positive_forces``
        (x_b > 0 and H > 0 at every cable of every feasible pose).
    """

    shape: tuple[int, ...]
    position: FloatArray
    euler: FloatArray
    x_b: FloatArray
    z_b: FloatArray
    L: FloatArray
    exit_points: FloatArray
    wrap: FloatArray
    B: FloatArray | None
    fields: dict[str, dict[str, Any]]

    def result(self, analysis: str) -> StaticsResult:
        """The `StaticsResult` of one analysis, in the batch shape."""
        out = self.fields[analysis]
        fields = dict(
            analysis=analysis,
            method=out["method"],
            bounds=out["bounds"],
            H=out["H"],
            V=out["V"],
            tension_B=out["tension_B"],
            tension_A=out["tension_A"],
            bounded=out["bounded"],
            lower=out["lower"],
            upper=out["upper"],
            success=out["success"],
            feasible=out["feasible"],
            status=out["status"],
            reason=_text(out["reason"]),
            iterations=out["iterations"],
            residual=out["residual"],
            position=self.position,
            euler=self.euler,
            x_b=out.get("x_b", self.x_b),
            z_b=out.get("z_b", self.z_b),
            L=out.get("L", self.L),
            exit_points=out.get("exit_points", self.exit_points),
            wrap=out.get("wrap", self.wrap),
        )
        return _batching.frozen_result(StaticsResult, fields)


def _text(reason: np.ndarray) -> np.ndarray:
    """Reasons as an array of str (they are built as objects, or str where all are empty)."""
    return reason if reason.dtype.kind == "U" else reason.astype(str)


def solve(robot: Any, poses: Poses, analyses: tuple[str, ...], method: str, bounds: str) -> Statics:
    """Run analyses on a flat batch of poses (options checked by `check_options`).

    Each analysis is one core call per chunk of poses (on threads); the exact one computes
    each pose's simplified start in its own kernel.
    """
    n, m, shape = poses.n, robot.m, poses.shape
    over_pulleys = pulleys.has_pulleys(robot)
    # Results in the batch's shape; the kernels write them through flat views.
    origin = np.empty((*shape, 3))
    origin_flat = origin.reshape(n, 3)
    B = np.empty((*shape, m, 3)) if over_pulleys else None
    # Over pulleys each analysis has its own exit points, so its own free spans: the first
    # one's are the batch's.
    chords: FloatArray | None = None
    fields: dict[str, dict[str, Any]] = {}
    for name in ("massless", "simplified"):
        if name in analyses:
            own = np.empty((3, *shape, m)) if chords is None or over_pulleys else chords
            flat_chords = own.reshape(3, n, m)
            out = _linear(robot, poses, name, method, bounds, origin_flat, flat_chords, B=B)
            if over_pulleys:
                out.update(x_b=own[0], z_b=own[1], L=own[2])
            chords = own if chords is None else chords
            fields[name] = out
    if chords is None:
        chords = np.empty((3, *shape, m))
    if "exact" in analyses:
        own = np.empty((3, *shape, m)) if over_pulleys else chords
        fields["exact"] = out = _exact(
            robot, poses, method, bounds, origin_flat, own.reshape(3, n, m), B=B
        )
        if over_pulleys:
            out.update(x_b=own[0], z_b=own[1], L=own[2])
            chords = own if len(fields) == 1 else chords
    for out in fields.values():
        out.setdefault("feasible", out["success"])
        out["method"] = method
    if len(poses.euler) == n:
        euler = poses.euler.reshape(*shape, 3)
    else:
        euler = np.broadcast_to(poses.euler[0], (*shape, 3))
    first = next(iter(fields.values()))
    if over_pulleys:
        exit_points, wrap = first["exit_points"], first["wrap"]
    else:
        exit_points, wrap = _anchors_as_exits(robot, shape)
    statics = Statics(
        shape=poses.shape,
        position=origin,
        euler=euler,
        x_b=chords[0],
        z_b=chords[1],
        L=chords[2],
        exit_points=exit_points,
        wrap=wrap,
        B=B,
        fields={a: fields[a] for a in analyses},
    )
    return statics


def _anchors_as_exits(robot: Any, shape: tuple[int, ...]) -> tuple[FloatArray, FloatArray]:
    """The exit points and wrap angles of cables without pulleys: the anchors (read-only,
    broadcast over the batch) and zeros."""
    m = robot.m
    if not shape:
        return robot.anchors, np.zeros(m)
    return np.broadcast_to(robot.anchors, (*shape, m, 3)), np.zeros((*shape, m))


def _raise_on_failures(
    robot: Any,
    shape: tuple[int, ...],
    bad: list[tuple[int, int]],
    bad_pulley: list[tuple[int, int, int]],
    B: FloatArray,
) -> None:
    """Refuse the first pose whose straight construction over a pulley failed (``bad_pulley``:
    (pose, cable, status) per chunk; B (n, m, 3) the attachment points), then the first whose
    B lies on its exit point (``bad``: (pose, cable)); a pose n (the batch's size) is none."""
    n = math.prod(shape)
    first, cable, status = min(bad_pulley)
    if first < n:
        index = np.unravel_index(first, shape) if shape else ()
        raise ValueError(
            pulleys.exit_failure_message(
                robot, cable, status, B[first, cable], tuple(int(i) for i in index)
            )
        )
    first, cable = min(bad)
    if first < n:
        index = np.unravel_index(first, shape) if shape else ()
        raise ValueError(on_exit_point_message(robot, cable, tuple(int(i) for i in index)))


def _linear(
    robot: Any,
    poses: Poses,
    analysis: str,
    method: str,
    bounds: str,
    origin: FloatArray,
    chords: FloatArray,
    *,
    B: FloatArray | None = None,
) -> dict[str, Any]:
    """One linear analysis of every pose: its fields in the poses' shape, and origin (n, 3)
    and chords (3, n, m) written (flat). Over pulleys, B (..., m, 3) is written too and the
    fields hold ``exit_points`` and ``wrap``."""
    n, m, shape = poses.n, robot.m, poses.shape
    pulley_e, pulley_r, exit_points, wrap, exits_f, wrap_f, B_f = _pulley_outputs(robot, shape, B)
    over_pulleys = pulley_r.size > 0
    forces = np.empty((5, *shape, m))
    codes = np.empty((5, *shape), dtype=np.int64)
    success = np.empty(shape, dtype=bool)
    reals = np.empty((4, *shape))
    # The kernel writes the results in the batch's shape through flat views.
    forces_f, codes_f = forces.reshape(5, n, m), codes.reshape(5, n)
    success_f, reals_f = success.reshape(n), reals.reshape(4, n)
    code = _ANALYSIS_CODES[analysis]
    bounds_code = BOUNDS_CODES[bounds]
    method_code = distribution.METHOD_CODES[method]
    robot_args = (robot.w, robot.tension_min, robot.tension_max)
    bad = [(n, -1)]
    bad_pulley = [(n, -1, 0)]
    failed = [0]
    nonpositive = [0]

    def part(a: int, b: int) -> None:
        args = poses.args(robot, a, b)
        if method == "qp":
            A, rhs, lo, up = _system(robot, args, code, bounds_code, b - a)[:4]
            qp = distribution.qp_solutions(A, rhs, lo, up, b - a)
        else:
            qp = distribution.no_qp(m)
        rows = slice(a, b) if over_pulleys else slice(None)
        first, cable, count, slack, p_pose, p_cable, p_status = core.linear_analysis_batch(
            code, method_code, bounds_code, *args, pulley_e, pulley_r, *robot_args, *qp,
            origin[a:b], chords[:, a:b], forces_f[:, a:b], codes_f[:, a:b], reals_f[:, a:b],
            success_f[a:b], exits_f[rows], wrap_f[rows], B_f[rows],
        )  # fmt: skip
        if first >= 0:
            bad.append((a + first, cable))
        if p_pose >= 0:
            bad_pulley.append((a + p_pose, p_cable, p_status))
        failed.append(count)  # (list.append is atomic: threads may share it)
        nonpositive.append(slack)

    # DAQP runs one pose at a time in Python: threads would only contend for the GIL.
    _batching.run_chunks(part, n, threads=method != "qp")
    _raise_on_failures(robot, shape, bad, bad_pulley, B_f)
    # The reasons of the failed poses, in words ("" elsewhere).
    reason = np.full(shape, "", dtype=object) if sum(failed) else np.zeros(shape, dtype="<U1")
    text = reason.reshape(n)
    for i in np.flatnonzero(~success_f).tolist() if sum(failed) else []:
        if codes_f[core.STATUS_ROW, i] == core.PULLEY_FAILED:
            text[i] = _pulley_reason(
                robot,
                int(codes_f[core.CABLE_ROW, i]),
                int(codes_f[core.FLAG_ROW, i]),
                float(reals_f[core.VALUE_ROW, i]),
            )
            continue
        text[i] = linear_reason(
            analysis,
            method,
            int(codes_f[core.STATUS_ROW, i]),
            int(codes_f[core.DIST_STATUS_ROW, i]),
            int(codes_f[core.CABLE_ROW, i]),
            float(reals_f[core.VALUE_ROW, i]),
            float(reals_f[core.BOUND_ROW, i]),
            int(codes_f[core.FLAG_ROW, i]),
        )
    return _fields(
        robot, analysis, bounds, forces, codes[core.STATUS_ROW], codes[core.ITERATIONS_ROW],
        reals, success, reason, sum(failed) == 0, sum(nonpositive) == 0,
        (exit_points, wrap) if over_pulleys else None,
    )  # fmt: skip


def _bounded(analysis: str, bounds: str, forces: FloatArray) -> tuple[FloatArray, str]:
    """The forces an analysis bounds, from its forces (5, ..., m) [N]: the tension at B for
    the massless one ("tension"), else eq. 24's H or the tension at B as ``bounds`` says."""
    tension_B = forces[core.TENSION_B_ROW]
    if analysis == "massless":
        return tension_B, "tension"
    return (forces[core.H_ROW] if bounds == "H" else tension_B), bounds


def _fields(
    robot: Any,
    analysis: str,
    bounds: str,
    forces: FloatArray,
    status: np.ndarray,
    iterations: np.ndarray,
    reals: FloatArray,
    success: np.ndarray,
    reason: np.ndarray,
    every_feasible: bool,
    positive_forces: bool,
    pulley: tuple[FloatArray, FloatArray] | None,
) -> dict[str, Any]:
    """One analysis' result fields in the poses' shape from the core's outputs: forces (5,
    ..., m) (`core.H_ROW` ...), reals (4, ...) (the same rows in the linear and exact
    kernels), and over pulleys its exit points and wraps."""
    bounded, bounds_name = _bounded(analysis, bounds, forces)
    return dict(
        analysis=analysis,
        bounds=bounds_name,
        H=forces[core.H_ROW],
        V=forces[core.V_ROW],
        tension_B=forces[core.TENSION_B_ROW],
        tension_A=forces[core.TENSION_A_ROW],
        bounded=bounded,
        lower=robot.tension_min,
        upper=robot.tension_max,
        success=success,
        status=status,
        reason=reason,
        iterations=iterations,
        residual=reals[core.RESIDUAL_ROW],
        every_feasible=every_feasible,
        positive_forces=positive_forces,
        nu=forces[core.NU_ROW],
        nu_max=reals[core.NU_MAX_ROW],
        **({"exit_points": pulley[0], "wrap": pulley[1]} if pulley is not None else {}),
    )


# Empty pulley outputs of the core's kernels for a robot without pulleys, per cable count.
class _Empty(dict[int, FloatArray]):
    def __init__(self, tail: tuple[int, ...]) -> None:
        super().__init__()
        self.tail = tail

    def __missing__(self, m: int) -> FloatArray:
        self[m] = value = np.empty((0, m, *self.tail))
        return value


_NO_POINTS = _Empty((3,))
_NO_WRAP = _Empty(())


def _pulley_outputs(
    robot: Any, shape: tuple[int, ...], B: FloatArray | None
) -> tuple[FloatArray, ...]:
    """The pulleys as an analysis kernel takes them and its pulley outputs: entry directions,
    radii (`pulleys.core_arrays`), exit points (..., m, 3) and wraps (..., m) in the batch's
    shape and their flat views (n, m, 3), (n, m) with B's (n, m, 3); without pulleys the
    kernels' empty arrays (and the unflattened two are empty too)."""
    m = robot.m
    pulley_e, pulley_r = pulleys.core_arrays(robot)
    if pulley_r.size == 0:
        points, wraps = _NO_POINTS[m], _NO_WRAP[m]
        return pulley_e, pulley_r, points, wraps, points, wraps, points
    assert B is not None
    n = math.prod(shape)
    exit_points, wrap = np.empty((*shape, m, 3)), np.empty((*shape, m))
    return (
        pulley_e, pulley_r, exit_points, wrap, exit_points.reshape(n, m, 3), wrap.reshape(n, m),
        B.reshape(n, m, 3),
    )  # fmt: skip


def _pulley_reason(robot: Any, cable: int, flag: int, moved: float) -> str:
    """Why the simplified analysis' exit points over the pulleys did not settle."""
    prefix = "the simplified analysis' exit points over the pulleys"
    if flag == core.QP_ACTIVE_SET_CHANGED:
        return (
            f"{prefix}: the QP's active set, found at the straight exit points, does not hold "
            "at the sagging ones (use method='polygon' or 'improved-closed-form')"
        )
    if cable < 0:
        return (
            f"{prefix} did not settle in {core_pulleys.EXIT_MAX_ITER} iterations (last move "
            f"{moved:.3g} m)"
        )
    return f"{prefix}: cable {cable} ({robot.cable_names[cable]!r}): " + (
        pulleys.STATUS_MESSAGES.get(flag, f"status {flag}")
    )


def _system(
    robot: Any, args: tuple[Any, ...], analysis: int, bounds: int, n: int
) -> tuple[FloatArray, ...]:
    """The core's `system_batch` of n poses: A (n, 6, m), rhs (n, 6), lo, up (n, m), vertical
    (n,), h, Rb (n, m, 3), w_ext (n, 6)."""
    m = robot.m
    out = (
        np.empty((n, 6, m)),
        np.empty((n, 6)),
        np.empty((n, m)),
        np.empty((n, m)),
        np.empty(n, dtype=bool),
        np.empty((n, m, 3)),
        np.empty((n, m, 3)),
        np.empty((n, 6)),
    )
    core.system_batch(
        analysis, bounds, *args, *pulleys.core_arrays(robot), robot.w, robot.tension_min,
        robot.tension_max, *out,
    )  # fmt: skip
    return out


def simplified_system(
    robot: Any, geometry: Any, w_ext: ArrayLike, *, W: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """The linear system of the simplified static analysis (eq. 20, 23) in the unknowns H.

    ``W_s H = f_s`` with ``W_s = W diag(L / x_b)`` and
    ``f_s = -w_ext + sum_i (w_i L_i / 2) [e_z; Rb_i x e_z]``: the cable force of eq. 20,
    ``H_i (L_i / x_b,i) u_i - (w_i L_i / 2) e_z``, makes the platform's equilibrium linear in H.
    Bounds on H (eq. 24) then make it a tension distribution problem
    (`cablesag.statics.distribution`).

    Parameters
    ----------
    robot : Robot
        Only its cable weights ``w`` (m,) [N/m] are read.
    geometry : CableGeometry
        From `cablesag.geometry.cable_geometry`: its ``x_b``, ``L`` (..., m) [m] and ``Rb``
        (..., m, 3) [m] are read (``Rb`` may also be (m, 3) for one orientation), and ``u``
        unless ``W`` is given.
    w_ext : array_like, shape (..., 6)
        External wrench on the platform [N, N m], moments about the platform origin; its
        batch shape broadcasts with that of ``geometry``.
    W : ndarray, shape (..., 6, m), optional
        The massless wrench matrix, if the caller has it (default
        ``cablesag.geometry.wrench_matrix(geometry)``).

    Returns
    -------
    W_s : ndarray, shape (..., 6, m) [-]
        Columns ``[u_i; Rb_i x u_i] L_i / x_b,i``. A vertical cable (``x_b < X_B_MIN``), where
        the analysis is undefined, gets the column of ``x_b = 1`` m: callers mask those poses.
    f_s : ndarray, shape (..., 6) [N, N m]
        Broadcast batch shape of ``geometry`` and ``w_ext``.
    """
    if W is None:
        W = wrench_matrix(geometry)
    W_arr = np.asarray(W, dtype=np.float64)
    batch, (Wr, x_b, L, Rb) = _batching.flat_rows(
        {"W": (W_arr, 2), "x_b": (geometry.x_b, 1), "L": (geometry.L, 1), "Rb": (geometry.Rb, 2)}
    )
    W_s, carried = core.simplified_system_batch(Wr, x_b, L, Rb, np.asarray(robot.w, float))
    m = W_arr.shape[-1]
    f_s = carried.reshape(*batch, 6) - np.asarray(w_ext, dtype=np.float64)
    return W_s.reshape(*batch, 6, m), f_s


def elastic_catenary_dV_dH(
    H: ArrayLike, V: ArrayLike, L0: ArrayLike, *, EA: ArrayLike, w: ArrayLike
) -> FloatArray:
    """Derivative dV/dH of the elastic-catenary inverse at a fixed cable span.

    From the implicit derivatives of Irvine's equations for (x_b, z_b) in (H, V, L0): holding
    x_b and z_b fixed, ``[x_V x_L0; z_V z_L0] [dV; dL0] = -[x_H; z_H] dH`` (the compiled
    core's ``elastic_catenary_dV_dH``, on the stable forms of ``cables.irvine``).

    Parameters
    ----------
    H : array_like
        Horizontal tension component [N], > 0.
    V : array_like
        Vertical tension component at B [N].
    L0 : array_like
        Unstrained length [m].
    EA : array_like
        Axial stiffness [N].
    w : array_like
        Weight per unit unstrained length [N/m], >= 0.

    Returns
    -------
    ndarray
        dV/dH [-], broadcast shape of the inputs.
    """
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (H, V, L0, EA, w)))
    flat = (np.ascontiguousarray(a).reshape(-1) for a in arrays)
    return elastic_catenary_dV_dH_batch(*flat).reshape(arrays[0].shape)


def _exact(
    robot: Any,
    poses: Poses,
    method: str,
    bounds: str,
    origin: FloatArray,
    chords: FloatArray,
    *,
    B: FloatArray | None = None,
) -> dict[str, Any]:
    """The exact analysis of every pose (the core's `exact_analysis_batch`, chunks on threads):
    its fields in the poses' shape, and origin (n, 3) and chords (3, n, m) written (flat).
    Each pose starts from its own simplified forces, computed in the kernel: a large batch
    holds no simplified forces beside its result. Over pulleys, B (..., m, 3) is written too
    and the fields hold ``exit_points`` and ``wrap``."""
    n, m, shape = poses.n, robot.m, poses.shape
    pulley_e, pulley_r, exit_points, wrap, exits_f, wrap_f, B_f = _pulley_outputs(robot, shape, B)
    over_pulleys = pulley_r.size > 0
    bad_pulley = [(n, -1, 0)]
    forces = np.empty((5, *shape, m))
    codes = np.empty((core_exact.CODE_ROWS, *shape), dtype=np.int64)
    success = np.empty(shape, dtype=bool)
    reals = np.empty((4, *shape))
    forces_f, codes_f = forces.reshape(5, n, m), codes.reshape(core_exact.CODE_ROWS, n)
    success_f, reals_f = success.reshape(n), reals.reshape(4, n)
    bounds_code = BOUNDS_CODES[bounds]
    method_code = distribution.METHOD_CODES[method]
    robot_args = (robot.w, robot.EA, robot.tension_min, robot.tension_max)
    max_iter = _EXACT_MAX_ITER
    bad = [(n, -1)]
    failed = [0]
    nonpositive = [0]

    def part(a: int, b: int) -> None:
        args = poses.args(robot, a, b)
        if method == "qp":
            A, rhs, lo, up = _system(robot, args, core.SIMPLIFIED, bounds_code, b - a)[:4]
            qp = distribution.qp_solutions(A, rhs, lo, up, b - a)
        else:
            qp = distribution.no_qp(m)
        outputs = (
            origin[a:b], chords[:, a:b], forces_f[:, a:b], codes_f[:, a:b], reals_f[:, a:b],
            success_f[a:b],
        )  # fmt: skip
        if over_pulleys:
            first, cable, count, slack, (p_pose, p_cable, p_status) = (
                core_exact.exact_analysis_batch(
                    method_code,
                    bounds_code,
                    *args,
                    *robot_args,
                    *qp,
                    max_iter,
                    *outputs,
                    (pulley_e, pulley_r, exits_f[a:b], wrap_f[a:b], B_f[a:b]),
                )
            )
            if p_pose >= 0:
                bad_pulley.append((a + p_pose, p_cable, p_status))
        else:
            first, cable, count, slack, _ = core_exact.exact_analysis_batch(
                method_code, bounds_code, *args, *robot_args, *qp, max_iter, *outputs
            )
        if first >= 0:
            bad.append((a + first, cable))
        failed.append(count)  # (list.append is atomic: threads may share it)
        nonpositive.append(slack)

    _batching.run_chunks(part, n, threads=method != "qp")
    _raise_on_failures(robot, shape, bad, bad_pulley, B_f)
    status = codes[core_exact.STATUS_ROW]
    bounded = _bounded("exact", bounds, forces)[0]
    reason = np.full(shape, "", dtype=object) if sum(failed) else np.zeros(shape, dtype="<U1")
    text = reason.reshape(n)
    for i in np.flatnonzero(status.reshape(n) != core_exact.OK).tolist() if sum(failed) else []:
        text[i] = exact_reason(
            robot, method, bounds, codes_f[:, i], reals_f[:, i], bounded.reshape(n, m)[i], max_iter
        )
    fields = _fields(
        robot, "exact", bounds, forces, status, codes[core_exact.ITERATIONS_ROW], reals,
        success, reason, sum(failed) == 0, sum(nonpositive) == 0,
        (exit_points, wrap) if over_pulleys else None,
    )  # fmt: skip
    fields["feasible"] = status == core_exact.OK
    return fields


def linear_reason(
    analysis: str, method: str, status: int, d_status: int, cable: int, value: float,
    bound: float, flag: int,
) -> str:  # fmt: skip
    """Why a linear analysis (``"massless"`` or ``"simplified"``) failed at a pose, from the
    core's codes of that pose (internal interface: the prepared solvers read it too)."""
    if status == core.VERTICAL_CABLE:
        return "a cable is vertical (x_b = 0): the simplified analysis (L / x_b) is undefined"
    prefix = (
        "massless tension distribution" if analysis == "massless"
        else "simplified tension distribution"
    )  # fmt: skip
    message = distribution.status_message(method, d_status, cable, value, bound, flag)
    return f"{prefix} failed: {message}"


def exact_reason(
    robot: Any,
    method: str,
    bounds: str,
    codes: np.ndarray,
    reals: FloatArray,
    bounded: FloatArray,
    max_iter: int,
) -> str:
    """Why the exact analysis failed at a pose, from the core's codes and reals of that pose
    (the rows of `exact_analysis_batch`) and its bounded forces (m,) [N] (internal interface:
    the prepared solvers read it too)."""
    status = int(codes[core_exact.STATUS_ROW])
    if status == core_exact.BOUND_VIOLATED:
        j = int(codes[core_exact.DETAIL_ROW])
        lower, upper = robot.tension_min, robot.tension_max
        return (
            f"the exact forces violate the bounds: {bounds} of cable {j} is "
            f"{bounded[j]:.6g} N, allowed [{lower[j]:.6g}, {upper[j]:.6g}] N"
        )
    if status == core_exact.NOT_CONVERGED:
        if codes[core_exact.DETAIL_ROW] == 1:
            if pulleys.has_pulleys(robot):
                return (
                    "the elastic-catenary inverse of a cable, or its exit point over its "
                    "pulley, did not converge"
                )
            return "the elastic-catenary inverse of a cable did not converge"
        return (
            f"Newton on the exact equilibrium did not converge in {max_iter} "
            f"iterations (residual {float(reals[core_exact.RESIDUAL_ROW]):.3g} N)"
        )
    if int(codes[core_exact.START_ROW]) == core.PULLEY_FAILED:
        start = _pulley_reason(
            robot, int(codes[core_exact.CABLE_ROW]), int(codes[core_exact.FLAG_ROW]),
            float(reals[core_exact.VALUE_ROW]),
        )  # fmt: skip
    else:
        start = linear_reason(
            "simplified", method, int(codes[core_exact.START_ROW]),
            int(codes[core_exact.DIST_STATUS_ROW]), int(codes[core_exact.CABLE_ROW]),
            float(reals[core_exact.VALUE_ROW]), float(reals[core_exact.BOUND_ROW]),
            int(codes[core_exact.FLAG_ROW]),
        )  # fmt: skip
    return f"no simplified solution to start from ({start})"


def tension_distribution(
    robot: Any,
    *,
    com: ArrayLike | None = None,
    position: ArrayLike | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    mass: ArrayLike | None = None,
    analysis: str = "simplified",
    method: str = "polygon",
    applied: ArrayLike | None = None,
    bounds: str = "H",
) -> StaticsResult:
    """Cable forces that hold the platform at a batch of poses.

    Parameters
    ----------
    robot : Robot
        The robot (``cablesag.load_robot``).
    com : array_like, shape (..., 3), optional
        Centre of mass of the platform in the world frame [m].  Give ``com`` or ``position``.
    position : array_like, shape (..., 3), optional
        Platform frame's origin in the world frame [m].
    euler : array_like, shape (..., 3)
        Intrinsic X-Y-Z Euler angles of the platform [rad].
    mass : array_like, shape (...), optional
        Total moving mass at the platform's centre of mass [kg]; None: the robot's own.
    analysis : {"simplified", "massless", "exact"}
        Static analysis (see the module text).
    method : {"polygon", "closed-form", "improved-closed-form", "qp"}
        Tension distribution method (``cablesag.statics.distribution``).
    applied : array_like, shape (..., 6), optional
        Wrench applied to the platform besides gravity: force [N] and moment about the
        platform origin [N m], world frame.
    bounds : {"H", "tension_B"}
        Quantity bounded by the robot's tension limits in the simplified and exact analyses:
        the horizontal component (eq. 24, the paper's choice: the end tensions are larger and
        may pass ``tension_max`` at a feasible pose) or the tension at B (the tension at A may
        still pass it); ``Robot.within_limits(r.tension_A, r.tension_B)`` checks both ends.
        The massless analysis bounds the tension.

    Returns
    -------
    StaticsResult
        Forces per cable (shape (..., m)) and per-pose flags (shape (...)).

    Examples
    --------
    >>> import cablesag
    >>> robot = cablesag.load_robot("cogiro")
    >>> r = cablesag.tension_distribution(robot, com=(0.0, 0.0, 1.0), mass=210.0)
    >>> bool(r.feasible), r.H.shape
    (True, (8,))
    """
    check_options(analysis, method, bounds)
    poses = prepare_poses(robot, com, position, euler, mass, applied)
    return solve(robot, poses, (analysis,), method, bounds).result(analysis)
