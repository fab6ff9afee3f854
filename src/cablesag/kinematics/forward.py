"""Forward statics: the pose where the platform settles on sagging, elastic cables.

Given the unstrained lengths L0_i of the cables and the load, find the pose (position of the
platform origin and intrinsic X-Y-Z Euler angles) where the platform is in static equilibrium
when every cable is an elastic catenary (Irvine). This is the simulator of the paper's eq. 34:
each cable model's L0 drives the reference robot and the platform settles somewhere.

Unknowns: the 6 pose coordinates q = (p, euler). Equations: the wrench on the platform,

    r(q) = sum_i [f_i; Rb_i x f_i] + w_ext(q),   f_i = -(H_i h_i + V_i e_z),

with (H_i, V_i) from each cable's forward elastic-catenary problem at the current B_i. Newton
on r with the analytic Jacobian assembled from the cable stiffnesses, after a cheap
straight-chord predictor, globalised by a backtracking line search on the potential energy (so
that it settles in a stable equilibrium) and on the scaled residual near the solution. Forces
are scaled by the weight, moments by the weight times the platform size. The solver of one
pose is compiled (``cablesag._core.forward``); a batch is a loop over poses in chunks on
threads, and `fk_solver` prepares it for a control loop, warm-started along a trajectory.
Details: docs/forward-statics.md.

Over swivel pulleys with vertical axes (``robot.pulleys``, docs/pulleys.md (b)) L0 counts
from the anchor over the pulley, each cable's exit point moves with the equilibrium, and the
Jacobian keeps the pulley's terms; the predictor fits the straight construction's lengths
(arc and free chord). A tilted swivel axis is refused.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cablesag import _batching, geometry, pulleys
from cablesag._core import forward as core
from cablesag._core import statics as core_statics
from cablesag._sizes import check_forward
from cablesag._validation import (
    FloatArray,
    as_float_array,
    check_choice,
    require_positive,
    require_shape,
    total_mass,
)
from cablesag.robot.description import limit_band

__all__ = [
    "REASONS",
    "ForwardStaticsResult",
    "ForwardTracker",
    "fk_solver",
    "forward_statics",
    "platform_stiffness",
    "workspace_centre",
]

#: Why a pose's solve ended, as found in :attr:`ForwardStaticsResult.reason`.
REASONS = (
    "converged",
    "max iterations",
    "no equilibrium found",
    "cable at its limit",
    "left bounds",
)
assert REASONS.index("converged") == core.CONVERGED_POSE and REASONS[core.LEFT_BOUNDS] == (
    "left bounds"
)
_NAMES = np.array(REASONS)

_COORDINATES = ("rotation", "euler")
_PREDICTORS = ("straight-chords", "none")

# Relative Newton step at which each cable's forward problem stops inside forward statics: its
# forces are then off by ~ step^2 (1e-16 of the tensions), its stiffness by ~ step (1e-8).
_CABLE_TOL = 1e-8
_CABLE_MAX_ITER = 50
# Poses per chunk of a batch on the threads (one solve costs tens of microseconds).
FK_CHUNK = 32
_NO_APPLIED = np.zeros((1, 6))  # (never written)


@dataclass(frozen=True, eq=False)
class ForwardStaticsResult:
    """Equilibrium pose of the platform and the cable forces there.

    Shapes: ``(...)`` is the batch shape of the lengths given (no axis for one set of lengths),
    ``m`` the number of cables.

    Attributes
    ----------
    position : ndarray, shape (..., 3)
        Platform origin p in the world frame [m].
    euler : ndarray, shape (..., 3)
        Intrinsic X-Y-Z Euler angles [rad].
    com : ndarray, shape (..., 3)
        Centre of mass p + R c in the world frame [m].
    converged : ndarray of bool, shape (...)
        The equilibrium was found to ``tol``.
    reason : ndarray of str, shape (...)
        ``"converged"`` or why not: ``"max iterations"``, ``"no equilibrium found"`` (no step
        reduces the residual), ``"cable at its limit"`` (a cable's forward problem has no
        solution the elastic catenary can give), ``"left bounds"`` (the iterate left the robot's
        ``bounds`` box enlarged by half its extent on every side).
    iterations : ndarray of int, shape (...)
        Newton iterations taken.
    residual : ndarray, shape (...)
        Scaled equilibrium residual at the returned pose: the larger of |force| / weight and
        |moment| / (weight x platform size) [-].
    force_residual : ndarray, shape (...)
        |sum of forces| on the platform [N].
    moment_residual : ndarray, shape (...)
        |sum of moments about the platform origin| [N m].
    H, V : ndarray, shape (..., m)
        Horizontal tension and vertical tension at B of each cable [N] (glossary signs).
    tension_A, tension_B : ndarray, shape (..., m)
        Cable tension at the exit point and at the attachment point [N].
    strain : ndarray, shape (..., m)
        Largest axial strain of each cable, max(tension_A, tension_B) / EA [-] (eta, eq. 36).
    within_limits : ndarray of bool, shape (..., m)
        Both end tensions inside the robot's [tension_min, tension_max].
    stiffness : ndarray, shape (..., 6, 6)
        Platform stiffness at the returned pose, -d(wrench)/d(dp, dphi) for a translation dp
        [m] and a small rotation dphi [rad] about the world axes (see :func:`platform_stiffness`).
    stable : ndarray of bool, shape (...)
        The symmetric part of ``stiffness`` is positive definite: a stable equilibrium.
    L0 : ndarray, shape (..., m)
        The unstrained lengths solved for [m] (over a pulley, from the anchor).
    mass : ndarray, shape (...)
        Total moving mass used [kg].
    exit_points : ndarray, shape (..., m, 3)
        Where each cable leaves for B [m]: its anchor without a pulley, over a pulley the
        exit point of the equilibrium.
    wrap : ndarray, shape (..., m)
        Wrap angle on the pulley [rad] (0 without one).
    L0_free : ndarray, shape (..., m)
        Unstrained length of the free span from the exit point to B [m] (``L0`` without a
        pulley).
    """

    position: FloatArray
    euler: FloatArray
    com: FloatArray
    converged: NDArray[np.bool_]
    reason: NDArray[np.str_]
    iterations: NDArray[np.int64]
    residual: FloatArray
    force_residual: FloatArray
    moment_residual: FloatArray
    H: FloatArray
    V: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    strain: FloatArray
    within_limits: NDArray[np.bool_]
    stiffness: FloatArray
    stable: NDArray[np.bool_]
    L0: FloatArray
    mass: FloatArray
    exit_points: FloatArray
    wrap: FloatArray
    L0_free: FloatArray

    @property
    def success(self) -> bool:
        """Every pose of the batch converged."""
        return bool(np.all(self.converged))

    def message(self, index: Any = ()) -> str:
        """One line saying how the solve of pose ``index`` ended, with its residual."""
        reason = str(self.reason[index])
        return (
            f"{reason} after {int(self.iterations[index])} iterations, residual "
            f"{float(self.residual[index]):.3g} (force {float(self.force_residual[index]):.3g} N, "
            f"moment {float(self.moment_residual[index]):.3g} N m)"
        )


# ---------------------------------------------------------------------------------------------
# The robot's constants of the core's solver


@dataclass(eq=False, slots=True)
class _Setup:
    """What the core's solver reads of a robot and a load, validated and contiguous."""

    anchors: FloatArray  # (m, 3), or over pulleys (m, 7): `pulleys.cable_ends`
    attachments: FloatArray  # (m, 3)
    c: FloatArray  # (3,) centre of mass, platform frame
    EA: FloatArray  # (m,)
    w: FloatArray  # (m,)
    box: FloatArray  # (2, 3) bounds box [m]
    step_limit: float  # [m]
    frame: float  # [m] the predictor's length unit
    weight: FloatArray  # (1 or n,) -M g [N]
    applied: FloatArray  # (1 or n, 6)
    force_scale: FloatArray  # (1 or n,) 1 / weight [1/N]
    moment_scale: FloatArray  # (1 or n,) 1 / (weight x size) [1/(N m)]

    @classmethod
    def of(cls, robot: Any, mass: FloatArray, applied: FloatArray | None) -> _Setup:
        """For total masses (1 or n,) [kg] and applied wrenches (n, 6) or None."""
        f64 = np.float64
        anchors = pulleys.cable_ends(robot, "forward statics")
        attachments = np.ascontiguousarray(robot.attachments, dtype=f64)
        c = np.ascontiguousarray(robot.com, dtype=f64)
        box = np.ascontiguousarray(_frame_box(robot))
        extent = float(np.max(box[1] - box[0]))
        gravity = float(robot.gravity)
        # Scaling of the residual: forces by the weight (or the applied force, if larger),
        # moments by the weight times the platform size.
        load = mass * gravity
        if applied is not None:
            load = np.maximum(load, np.linalg.norm(applied[:, :3], axis=-1))
        arms = attachments - c
        size = float(np.sqrt(np.max(np.einsum("mi,mi->m", arms, arms))))
        size = size if size > 0 else 1.0
        return cls(
            anchors=anchors,
            attachments=attachments,
            c=c,
            EA=np.ascontiguousarray(robot.EA, dtype=f64),
            w=np.ascontiguousarray(robot.w, dtype=f64),
            box=box,
            step_limit=0.25 * (extent if extent > 0 else 1.0),
            frame=max(extent, 1.0),
            weight=np.ascontiguousarray(-gravity * mass, dtype=f64),
            applied=_NO_APPLIED if applied is None else np.ascontiguousarray(applied, dtype=f64),
            force_scale=np.ascontiguousarray(1.0 / load, dtype=f64),
            moment_scale=np.ascontiguousarray(1.0 / (load * size), dtype=f64),
        )

    def take(self, index: NDArray[np.intp]) -> _Setup:
        """The same for the poses ``index`` of the batch."""

        def pick(a: FloatArray) -> FloatArray:
            return a if len(a) == 1 else np.ascontiguousarray(a[index])

        return _Setup(
            self.anchors, self.attachments, self.c, self.EA, self.w, self.box,
            self.step_limit, self.frame, pick(self.weight), pick(self.applied),
            pick(self.force_scale), pick(self.moment_scale),
        )  # fmt: skip

    @property
    def force_rows(self) -> int:
        """Rows of a pose's forces in the core's results (with the pulleys' own)."""
        return core.PULLEY_FORCE_ROWS if self.anchors.shape[1] > 3 else core.FORCE_ROWS

    def rows(self, a: int, b: int) -> tuple[FloatArray, ...]:
        """weight, applied, force_scale, moment_scale of poses a:b."""
        rows = _batching.rows
        return (
            rows(self.weight, a, b),
            rows(self.applied, a, b),
            rows(self.force_scale, a, b),
            rows(self.moment_scale, a, b),
        )


@dataclass(eq=False, slots=True)
class _Solved:
    """The core's results of n poses (flat)."""

    pose: FloatArray  # (n, 9) origin, Euler angles, centre of mass
    forces: FloatArray  # (n, 5, m) H, V, tension_A, tension_B, strain (+ 5 over pulleys)
    stiffness: FloatArray  # (n, 6, 6)
    reals: FloatArray  # (n, 3) residual, |force|, |moment|
    ints: NDArray[np.int64]  # (n, 2) reason, iterations
    stable: NDArray[np.bool_]  # (n,)

    @classmethod
    def empty(cls, n: int, m: int, rows: int = core.FORCE_ROWS) -> _Solved:
        return cls(
            np.empty((n, 9)),
            np.empty((n, rows, m)),
            np.empty((n, 6, 6)),
            np.empty((n, 3)),
            np.empty((n, 2), dtype=np.int64),
            np.empty(n, dtype=bool),
        )


def _solve(
    setup: _Setup,
    L0: FloatArray,
    q0: FloatArray,
    predict: bool,
    tol: float,
    max_iter: int,
    out: _Solved,
) -> None:
    """The core's `solve_batch` over n poses in chunks on threads: L0 (n, m), q0 (1 or n, 6)."""
    n = len(L0)

    def part(a: int, b: int) -> None:
        weight, applied, fs, ms = setup.rows(a, b)
        core.solve_batch(
            setup.anchors, setup.attachments, setup.c, L0[a:b], setup.EA, setup.w, weight,
            applied, _batching.rows(q0, a, b), predict, tol, max_iter, _CABLE_TOL,
            _CABLE_MAX_ITER, setup.box, setup.step_limit, setup.frame, fs, ms,
            out.pose[a:b], out.forces[a:b], out.stiffness[a:b], out.reals[a:b],
            out.ints[a:b], out.stable[a:b],
        )  # fmt: skip

    _batching.run_chunks(part, n, chunk=FK_CHUNK)


def _predict(setup: _Setup, L0: FloatArray, q0: FloatArray, stretch: bool = True) -> FloatArray:
    """The straight-chord predictor (the fit, and the stretch) of n poses from q0 (1 or n,
    6)."""
    n = len(L0)
    q = np.empty((n, 6))

    def part(a: int, b: int) -> None:
        weight, applied, _, _ = setup.rows(a, b)
        core.predict_batch(
            setup.anchors, setup.attachments, setup.c, L0[a:b], setup.EA, weight, applied,
            _batching.rows(q0, a, b), setup.step_limit, setup.frame, stretch, q[a:b],
        )  # fmt: skip

    _batching.run_chunks(part, n, chunk=FK_CHUNK)
    return q


# ---------------------------------------------------------------------------------------------
# Public API


def forward_statics(
    robot: Any,
    L0: ArrayLike,
    *,
    mass: ArrayLike | None = None,
    guess_com: ArrayLike | None = None,
    guess_euler: ArrayLike | None = None,
    applied: ArrayLike | None = None,
    tol: float = 1e-10,
    max_iter: int = 60,
    warm_start: bool = False,
    predictor: str = "straight-chords",
) -> ForwardStaticsResult:
    """Pose where the platform is in static equilibrium on elastic-catenary cables.

    Parameters
    ----------
    robot : Robot
        The robot (exit and attachment points, EA, w, centre of mass, gravity, bounds).
    L0 : array_like, shape (m,) or (..., m)
        Unstrained cable lengths [m], > 0; leading axes are a batch of length sets.
    mass : float or array_like, shape (...), optional
        Total moving mass at the robot's centre of mass [kg]; default the platform's own.
    guess_com : array_like, shape (3,) or (..., 3), optional
        Initial guess of the centre of mass [m]; default: the platform origin at the centre
        of the robot's ``bounds`` box.
    guess_euler : array_like, shape (3,) or (..., 3), optional
        Initial guess of the Euler angles [rad]; default 0.
    applied : array_like, shape (6,) or (..., 6), optional
        Extra wrench on the platform, world frame, force [N] and moment about the platform
        origin [N m], fixed while the platform moves.
    tol : float
        Convergence threshold on the scaled residual ``residual`` [-], > 0.
    max_iter : int
        Largest number of Newton iterations per pose, >= 1.
    warm_start : bool
        The batch is ordered along a trajectory: solve every 8th pose first, then start each
        of the others from its nearest solved neighbour, shifted by the difference of their
        straight-chord poses. Still one vectorised solve per stage. Used only without
        ``guess_com``.
    predictor : {"straight-chords", "none"}
        ``"straight-chords"`` (default): first move the guess to the nearest pose whose
        straight chords best match L0 (least squares; no cable solves, so cheap), then run
        Newton on the catenary equations from there. ``"none"``: Newton from the guess itself.

    Returns
    -------
    ForwardStaticsResult
        Pose, cable forces, convergence flags and reasons, residuals and the 6x6 stiffness.

    Examples
    --------
    >>> import cablesag
    >>> robot = cablesag.load_robot("cogiro")
    >>> ik = cablesag.inverse_kinematics(robot, com=(0.0, 0.0, 1.0), mass=210.0,
    ...                                  model="elastic-catenary", analysis="exact")
    >>> fk = cablesag.forward_statics(robot, ik.L0, mass=210.0)
    >>> bool(fk.converged), float(abs(fk.com - (0.0, 0.0, 1.0)).max()) < 1e-9
    (True, True)
    """
    L0_arr = _check_lengths(robot, L0)
    batch = L0_arr.shape[:-1]
    m = L0_arr.shape[-1]
    n = int(np.prod(batch, dtype=np.int64))
    tol, max_iter = _check_solver_options(tol, max_iter)
    mass_flat = _batch_scalars("mass", total_mass(robot, mass), batch, "kg")
    applied_flat = (
        None if applied is None else _batch_vectors("applied", applied, batch, 6, "N, N m")
    )
    L0_flat = np.ascontiguousarray(L0_arr.reshape(n, m))
    check_choice("predictor", predictor, _PREDICTORS)
    q0 = _initial_guess(robot, n, batch, guess_com, guess_euler)
    setup = _Setup.of(robot, mass_flat, applied_flat)
    out = _Solved.empty(n, m, setup.force_rows)
    predict = predictor == "straight-chords"
    if warm_start and n > 2 and guess_com is None:
        _continuation(setup, L0_flat, q0, predict, tol, max_iter, out)
    else:
        _solve(setup, L0_flat, q0, predict, tol, max_iter, out)
    return _result(robot, out, L0_flat, mass_flat, batch)


def _check_solver_options(tol: Any, max_iter: Any) -> tuple[float, int]:
    if as_float_array("tol", tol).ndim != 0 or not tol > 0:
        raise ValueError(f"tol must be a finite number > 0 [-], got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 1:
        raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    return float(tol), int(max_iter)


def _initial_guess(
    robot: Any,
    n: int,
    batch: tuple[int, ...],
    guess_com: ArrayLike | None,
    guess_euler: ArrayLike | None,
) -> FloatArray:
    """The guesses q0 = (origin, euler): (1, 6) where every pose shares one, else (n, 6)."""
    if guess_com is None and guess_euler is None:
        return np.r_[workspace_centre(robot), 0.0, 0.0, 0.0].reshape(1, 6)
    euler = (
        np.zeros((n, 3))
        if guess_euler is None
        else _batch_vectors("guess_euler", guess_euler, batch, 3, "rad")
    )
    if guess_com is not None:
        com = _batch_vectors("guess_com", guess_com, batch, 3, "m")
        position = np.asarray(geometry.position_from_com(robot, com, euler), dtype=float)
    else:
        position = np.broadcast_to(workspace_centre(robot), (n, 3))
    return np.ascontiguousarray(np.concatenate([position, euler], axis=-1))


def _continuation(
    setup: _Setup,
    L0: FloatArray,
    q0: FloatArray,
    predict: bool,
    tol: float,
    max_iter: int,
    out: _Solved,
    stride: int = 8,
) -> None:
    """Warm start along an ordered batch: solve every ``stride``-th pose, then start the
    others from their nearest solved neighbour, shifted by the difference of their
    straight-chord poses."""
    n, m = L0.shape
    q_straight = _predict(setup, L0, q0) if predict else np.broadcast_to(q0, (n, 6)).copy()
    first = np.unique(np.r_[np.arange(0, n, stride), n - 1])
    sub = setup.take(first)
    got = _Solved.empty(len(first), m, setup.force_rows)
    _solve(sub, np.ascontiguousarray(L0[first]), q_straight[first], False, tol, max_iter, got)
    q1 = got.pose[:, :6]
    pos = np.searchsorted(first, np.arange(n))
    lo = first[np.clip(pos - 1, 0, len(first) - 1)]
    hi = first[np.clip(pos, 0, len(first) - 1)]
    near = np.where(np.arange(n) - lo <= hi - np.arange(n), lo, hi)
    k = np.searchsorted(first, near)
    good = got.ints[k, core.REASON_ROW] == core.CONVERGED_POSE
    start = np.where(good[:, None], q1[k] + q_straight - q_straight[near], q_straight)
    start[first] = q1
    _solve(setup, L0, np.ascontiguousarray(start), False, tol, max_iter, out)
    out.ints[first, core.ITERATIONS_ROW] += got.ints[:, core.ITERATIONS_ROW]


def _result(
    robot: Any,
    out: _Solved,
    L0: FloatArray,
    mass: FloatArray,
    batch: tuple[int, ...],
) -> ForwardStaticsResult:
    m = L0.shape[-1]

    def shape(a: NDArray[Any], *tail: int) -> NDArray[Any]:
        return a.reshape((*batch, *tail))

    pose = shape(out.pose, 9)
    forces = out.forces.reshape(*batch, out.forces.shape[1], m)
    reason = out.ints[:, core.REASON_ROW]
    tA, tB = forces[..., 2, :], forces[..., 3, :]
    fields = dict(
        position=pose[..., :3],
        euler=pose[..., 3:6],
        com=pose[..., 6:],
        converged=shape(reason == core.CONVERGED_POSE),
        reason=shape(_NAMES[reason]),
        iterations=shape(out.ints[:, core.ITERATIONS_ROW]),
        residual=shape(out.reals[:, core.RESIDUAL_ROW]),
        force_residual=shape(out.reals[:, core.FORCE_ROW]),
        moment_residual=shape(out.reals[:, core.MOMENT_ROW]),
        H=forces[..., 0, :],
        V=forces[..., 1, :],
        tension_A=tA,
        tension_B=tB,
        strain=forces[..., 4, :],
        within_limits=robot.within_limits(tA, tB),
        stiffness=shape(out.stiffness, 6, 6),
        stable=shape(out.stable),
        L0=shape(L0, m),
        mass=shape(mass),
        **_pulley_fields(robot, forces, shape(L0, m)),
    )
    return _batching.frozen_result(ForwardStaticsResult, fields)


def _pulley_fields(robot: Any, forces: FloatArray, L0: FloatArray) -> dict[str, FloatArray]:
    """exit_points, wrap and L0_free of forces (..., rows, m) from the core (with the pulleys'
    rows), or of the point model (the anchors, zeros and L0)."""
    if forces.shape[-2] == core.PULLEY_FORCE_ROWS:
        return dict(
            exit_points=np.moveaxis(forces[..., 7:, :], -2, -1),
            wrap=forces[..., 5, :],
            L0_free=forces[..., 6, :],
        )
    batch = L0.shape[:-1]
    return dict(
        exit_points=np.broadcast_to(robot.anchors, (*batch, *robot.anchors.shape)),
        wrap=np.zeros(L0.shape),
        L0_free=L0,
    )


def platform_stiffness(
    robot: Any,
    position: ArrayLike,
    euler: ArrayLike,
    L0: ArrayLike,
    *,
    mass: ArrayLike | None = None,
    applied: ArrayLike | None = None,
    coordinates: str = "rotation",
) -> FloatArray:
    """Stiffness matrix of the platform on elastic-catenary cables at a given pose.

    K = -d(wrench on the platform)/d(displacement), the wrench being the sum of the cable
    forces and of gravity (its moment turns with the platform), forces first then moments
    about the platform origin. At an equilibrium and with ``coordinates="rotation"`` it is
    symmetric; a stable equilibrium has it positive definite.

    Parameters
    ----------
    robot : Robot
        The robot.
    position : array_like, shape (..., 3)
        Platform origin [m].
    euler : array_like, shape (..., 3)
        Intrinsic X-Y-Z Euler angles [rad].
    L0 : array_like, shape (..., m)
        Unstrained cable lengths [m], > 0.
    mass : float or array_like, shape (...), optional
        Total moving mass at the centre of mass [kg]; default the platform's own.
    applied : array_like, shape (..., 6), optional
        Extra constant wrench (world frame, moment about the platform origin) [N, N m].
    coordinates : {"rotation", "euler"}
        Displacement coordinates: translation [m] and a small rotation about the world axes
        [rad] (default), or translation and Euler-angle increments [rad].

    Returns
    -------
    ndarray, shape (..., 6, 6)
        [N/m, N/rad; N m/m, N m/rad].
    """
    check_choice("coordinates", coordinates, _COORDINATES)
    L0_arr = _check_lengths(robot, L0)
    p = as_float_array("position", position, unit="m")
    e = as_float_array("euler", euler, unit="rad")
    require_shape("position", p, (3,))
    require_shape("euler", e, (3,))
    try:
        batch = np.broadcast_shapes(p.shape[:-1], e.shape[:-1], L0_arr.shape[:-1])
    except ValueError as exc:
        raise ValueError(
            f"shapes do not broadcast together: position {p.shape}, euler {e.shape}, "
            f"L0 {L0_arr.shape}"
        ) from exc
    m = L0_arr.shape[-1]
    n = int(np.prod(batch, dtype=np.int64))
    check_forward(n, m)
    L0_flat = np.ascontiguousarray(np.broadcast_to(L0_arr, (*batch, m)).reshape(n, m))
    q = np.concatenate(
        [
            np.broadcast_to(p, (*batch, 3)).reshape(n, 3),
            np.broadcast_to(e, (*batch, 3)).reshape(n, 3),
        ],
        axis=-1,
    )
    mass_flat = _batch_scalars("mass", total_mass(robot, mass), batch, "kg")
    applied_flat = (
        None if applied is None else _batch_vectors("applied", applied, batch, 6, "N, N m")
    )
    setup = _Setup.of(robot, mass_flat, applied_flat)
    K = np.empty((n, 6, 6))
    # cables solved to the model's own tolerance: the stiffness is their compliance's inverse
    bad = core.stiffness_batch(
        setup.anchors, setup.attachments, setup.c, L0_flat, setup.EA, setup.w, setup.weight,
        setup.applied, q, 1e-10, _CABLE_MAX_ITER, coordinates == "rotation", K,
    )  # fmt: skip
    if bad >= 0:
        raise ValueError(
            f"the elastic-catenary forward problem of a cable did not converge at pose {bad} "
            f"(position {q[bad, :3].tolist()}, euler {q[bad, 3:].tolist()})"
        )
    return K.reshape((*batch, 6, 6))


def predicted_pose(
    robot: Any, L0: ArrayLike, *, mass: ArrayLike | None = None, stretch: bool = True
) -> FloatArray:
    """Where `forward_statics` starts Newton from the workspace centre (internal interface,
    for the tests and benchmarks): the straight-chord fit of the lengths L0 (..., m) [m] and,
    with ``stretch``, one Newton step of straight elastic cables under the load. Returns the
    poses q = (origin [m], Euler angles [rad]), shape (..., 6)."""
    L0_arr = _check_lengths(robot, L0)
    batch = L0_arr.shape[:-1]
    n, m = int(np.prod(batch, dtype=np.int64)), L0_arr.shape[-1]
    mass_flat = _batch_scalars("mass", total_mass(robot, mass), batch, "kg")
    setup = _Setup.of(robot, mass_flat, None)
    L0_flat = np.ascontiguousarray(L0_arr.reshape(n, m))
    q0 = _initial_guess(robot, n, batch, None, None)
    return _predict(setup, L0_flat, q0, stretch).reshape(*batch, 6)


# ---------------------------------------------------------------------------------------------
# The prepared solver for a control loop


class ForwardTracker:
    """Forward statics of one set of lengths at a time, warm-started from its last answer.

    Made by `fk_solver`, which checks the robot and the mass once. Calling it with the
    lengths L0 (m,) [m] solves forward statics as `forward_statics` does and returns a
    `ForwardStaticsResult` of one pose. The first call (and the first after `reset`, or after
    a solve that did not converge) starts as `forward_statics` does, from the workspace
    centre through the straight-chord predictor; every other call starts Newton from the
    previous answer, each cable from its previous forces moved along its stiffness, so that
    along a trajectory (lengths that change little between calls) it takes one or two
    Newton iterations.

    Safe to call from several threads: a lock serialises the calls of one tracker (its work
    space and its previous answer are its own); for parallel solves, use one tracker per
    thread. A call allocates its result and nothing else.
    """

    def __init__(self, robot: Any, *, mass: ArrayLike | None = None) -> None:
        pulleys.cable_ends(robot, "fk_solver")  # (refuses a tilted swivel axis)
        total = total_mass(robot, mass)
        if np.ndim(total) != 0:
            raise ValueError(
                f"mass must be one total moving mass [kg] for the tracker, got shape "
                f"{np.shape(total)}"
            )
        self.robot = robot
        self.m = int(robot.m)
        self._mass = np.asarray(float(total))
        self._mass.setflags(write=False)
        self._setup = _Setup.of(robot, self._mass.reshape(1), None)
        self._centre = np.ascontiguousarray(np.r_[workspace_centre(robot), 0.0, 0.0, 0.0])
        self._work = core.work_views(np.empty(core.work_size(self.m)), self.m)
        self._start = np.empty(6)
        self._warm = False
        self._lock = threading.Lock()
        self._reasons = tuple(np.asarray(name) for name in REASONS)
        for a in self._reasons:
            a.setflags(write=False)
        self._band = limit_band(robot.tension_min, robot.tension_max)
        # the point model's exit points and wraps, shared by the results (read-only)
        self._exit_points = robot.anchors
        self._no_wrap = np.zeros(self.m)
        self._no_wrap.setflags(write=False)

    @property
    def mass(self) -> float:
        """Total moving mass [kg]."""
        return float(self._mass)

    def reset(self) -> None:
        """Forget the previous answer: the next call starts as `forward_statics` does."""
        with self._lock:
            self._warm = False

    def __call__(self, L0: ArrayLike) -> ForwardStaticsResult:
        """Forward statics of the lengths L0 (m,) [m], > 0."""
        lengths = np.array(L0, dtype=np.float64) if _plain_lengths(L0, self.m) else None
        if lengths is None or not (lengths.min() > 0 and math.isfinite(lengths.sum())):
            lengths = _check_lengths(self.robot, L0)
            if lengths.shape != (self.m,):
                raise ValueError(
                    f"L0 must have shape ({self.m},): one set of lengths per call of the "
                    f"tracker, got shape {lengths.shape}"
                )
            lengths = np.array(lengths, dtype=np.float64)
        s = self._setup
        pose = np.empty(9)
        forces = np.empty((s.force_rows, self.m))
        stiffness = np.empty((6, 6))
        reals = np.empty(3)
        ints = np.empty(2, dtype=np.int64)
        with self._lock:
            warm = self._warm
            stable = core.solve_pose(
                s.anchors, s.attachments, s.c, lengths, s.EA, s.w, s.weight[0], s.applied[0],
                self._start if warm else self._centre, not warm, warm, 1e-10, 60, _CABLE_TOL,
                _CABLE_MAX_ITER, s.box, s.step_limit, s.frame, s.force_scale[0],
                s.moment_scale[0], pose, forces, stiffness, reals, ints, self._work,
            )  # fmt: skip
            reason = int(ints[core.REASON_ROW])
            self._warm = reason == core.CONVERGED_POSE
            if self._warm:
                self._start[:] = pose[:6]
        tA, tB = forces[2], forces[3]
        fields = dict(
            position=pose[:3],
            euler=pose[3:6],
            com=pose[6:],
            converged=np.asarray(reason == core.CONVERGED_POSE),
            reason=self._reasons[reason],
            iterations=ints[1, ...],
            residual=reals[0, ...],
            force_residual=reals[1, ...],
            moment_residual=reals[2, ...],
            H=forces[0],
            V=forces[1],
            tension_A=tA,
            tension_B=tB,
            strain=forces[4],
            within_limits=core_statics.within_band(tA, tB, *self._band),
            stiffness=stiffness,
            stable=np.asarray(stable),
            L0=lengths,
            mass=self._mass,
        )
        if forces.shape[0] == core.PULLEY_FORCE_ROWS:
            fields.update(_pulley_fields(self.robot, forces, lengths))
        else:
            fields.update(exit_points=self._exit_points, wrap=self._no_wrap, L0_free=lengths)
        return _batching.frozen_result(ForwardStaticsResult, fields)


def fk_solver(robot: Any, *, mass: ArrayLike | None = None) -> ForwardTracker:
    """A prepared forward-statics solver for a control loop: ``track(L0)`` solves one set of
    lengths, warm-started from its previous answer (see `ForwardTracker`).

    Parameters
    ----------
    robot : Robot
        The robot (checked once here).
    mass : float, optional
        Total moving mass at the robot's centre of mass [kg]; default the platform's own.

    Returns
    -------
    ForwardTracker
        ``track(L0)`` with L0 (m,) [m] returns a `ForwardStaticsResult` of one pose;
        ``track.reset()`` forgets the previous answer.

    Examples
    --------
    >>> import cablesag
    >>> robot = cablesag.load_robot("cogiro")
    >>> ik = cablesag.ik_solver(robot, model="elastic-catenary", analysis="exact")
    >>> track = cablesag.fk_solver(robot, mass=210.0)
    >>> fk = track(ik(com=(0.0, 0.0, 1.0), mass=210.0).L0)
    >>> bool(fk.converged), float(abs(fk.com - (0.0, 0.0, 1.0)).max()) < 1e-9
    (True, True)
    """
    return ForwardTracker(robot, mass=mass)


def _plain_lengths(L0: Any, m: int) -> bool:
    """L0 is a float64 array (m,) or a list or tuple of m floats: no checks beyond the sign and
    finiteness needed (text, bools and other shapes take the checked path)."""
    if type(L0) is np.ndarray:
        return L0.dtype == np.float64 and L0.shape == (m,)
    if type(L0) in (list, tuple) and len(L0) == m:
        return all(type(v) is float for v in L0)
    return False


# ---------------------------------------------------------------------------------------------
# Inputs


def _batch_vectors(
    name: str, value: ArrayLike, batch: tuple[int, ...], n: int, unit: str
) -> FloatArray:
    arr = as_float_array(name, value, unit=unit)
    require_shape(name, arr, (n,))
    try:
        return np.broadcast_to(arr, (*batch, n)).reshape(-1, n).copy()
    except ValueError as exc:
        raise ValueError(
            f"{name} must have shape ({n},) or the batch shape of L0 {(*batch, n)}, "
            f"got shape {arr.shape}"
        ) from exc


def _batch_scalars(name: str, value: ArrayLike, batch: tuple[int, ...], unit: str) -> FloatArray:
    arr = require_positive(name, as_float_array(name, value, unit=unit), unit=unit)
    try:
        return np.broadcast_to(arr, batch).reshape(-1).copy()
    except ValueError as exc:
        raise ValueError(
            f"{name} must be a scalar or have the batch shape of L0 {batch}, got shape {arr.shape}"
        ) from exc


def _check_lengths(robot: Any, L0: ArrayLike) -> FloatArray:
    arr = as_float_array("L0", L0, unit="m")
    m = int(np.asarray(robot.anchors).shape[0])
    if arr.ndim == 0 or arr.shape[-1] != m:
        raise ValueError(
            f"L0 must have shape (..., {m}): one unstrained length per cable of robot "
            f"{robot.name!r}, got shape {arr.shape}"
        )
    check_forward(arr.size // m, m)
    return require_positive("L0", arr, unit="m")


# ---------------------------------------------------------------------------------------------
# Initial guesses


def _frame_box(robot: Any) -> FloatArray:
    """The robot's bounds box (2, 3) [m]."""
    bounds = getattr(robot, "bounds", None)
    if bounds is None:
        anchors = np.asarray(robot.anchors, dtype=float)
        return np.stack([anchors.min(axis=0), anchors.max(axis=0)])
    return np.asarray(bounds, dtype=float)


def workspace_centre(robot: Any) -> FloatArray:
    """Centre of the robot's bounds box [m], shape (3,)."""
    box = _frame_box(robot)
    return 0.5 * (box[0] + box[1])
