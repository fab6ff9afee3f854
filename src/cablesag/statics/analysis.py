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

Everything is vectorised over a batch of poses: no Python loop over poses in the hot path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cablesag import cables, geometry
from cablesag._core.cables import elastic_catenary_dV_dH_batch
from cablesag._sizes import check_poses
from cablesag._validation import (
    FloatArray,
    as_float_array,
    check_choice,
    require_shape,
    total_mass,
)
from cablesag.geometry import wrench_matrix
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
STATUS_OK = 0
STATUS_DISTRIBUTION_FAILED = 1
STATUS_VERTICAL_CABLE = 2
STATUS_NOT_CONVERGED = 3
STATUS_BOUND_VIOLATED = 4
STATUS_NO_START = 5

_EXACT_MAX_ITER = 30
_EXACT_RTOL = 1e-12  # residual tolerance, relative to the external force or the largest H
_BOUND_RTOL = 1e-9  # slack on the bounds re-checked after the exact solve, relative
X_B_MIN = 1e-9  # [m] below this span a cable counts as vertical (L / x_b breaks down)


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
        converge, 4 bound violated by the exact forces, 5 no simplified start).
    reason : ndarray of str, shape (...)
        Empty if feasible, else why not.
    iterations : ndarray of int, shape (...)
        Newton iterations (``"exact"``; 0 for the linear analyses).
    residual : ndarray, shape (...)
        Norm of the 6 equilibrium equations of the analysis' own cable model at the
        solution [N, N m mixed]; NaN where ``success`` is False.
    position, euler : ndarray, shape (..., 3)
        Pose: platform origin [m] and intrinsic X-Y-Z Euler angles [rad].
    x_b, z_b, L : ndarray, shape (..., m)
        Cable-plane span, height of B above A and chord [m].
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


# --------------------------------------------------------------------------------------------
# Inputs


@dataclass(frozen=True, eq=False)
class _Poses:
    """A validated, flattened batch of poses with its geometry (internal)."""

    shape: tuple[int, ...]  # batch shape to restore
    position: FloatArray  # (N, 3)
    euler: FloatArray  # (N, 3)
    geometry: Any  # geometry.cable_geometry result, arrays (N, m, ...)
    W: FloatArray  # (N, 6, m)
    w_ext: FloatArray  # (N, 6)


def _vector3(name: str, value: ArrayLike, unit: str) -> FloatArray:
    arr = as_float_array(name, value, unit=unit)
    require_shape(name, arr, (3,), what=f"{name} as x, y, z [{unit}]")
    return arr


def _resolve(
    robot: Any,
    com: ArrayLike | None,
    position: ArrayLike | None,
    euler: ArrayLike,
    mass: ArrayLike | None,
    applied: ArrayLike | None,
    *,
    analysis: str,
    method: str,
    bounds: str,
) -> _Poses:
    """Check the options and the poses of a public call once; the rest runs without checks."""
    check_choice("analysis", analysis, ANALYSES)
    check_choice("method", method, METHODS)
    check_choice("bounds", bounds, BOUNDS)
    return _prepare(robot, com, position, euler, mass, applied)


def _prepare(
    robot: Any,
    com: ArrayLike | None,
    position: ArrayLike | None,
    euler: ArrayLike,
    mass: ArrayLike | None,
    applied: ArrayLike | None,
) -> _Poses:
    """Validate a batch of poses, flatten it to (N, ...) and compute its geometry."""
    robot.require_point_model("tension_distribution and inverse_kinematics")
    if (com is None) == (position is None):
        raise ValueError(
            "give exactly one of com (centre of mass [m]) or position (platform origin [m]), "
            f"got {'both' if com is not None else 'neither'}"
        )
    given, value = ("com", com) if com is not None else ("position", position)
    assert value is not None
    point = _vector3(given, value, "m")
    angles = _vector3("euler", euler, "rad")
    parts: dict[str, tuple[int, ...]] = {given: point.shape[:-1], "euler": angles.shape[:-1]}
    mass_arr = None
    if mass is not None:
        mass_arr = total_mass(robot, mass)
        parts["mass"] = mass_arr.shape
    applied_arr = None
    if applied is not None:
        applied_arr = as_float_array("applied", applied, unit="N, N m")
        require_shape("applied", applied_arr, (6,), what="force [N] and moment [N m]")
        parts["applied"] = applied_arr.shape[:-1]
    shapes = set(parts.values())
    try:
        shape = shapes.pop() if len(shapes) == 1 else np.broadcast_shapes(*parts.values())
    except ValueError as exc:
        listed = ", ".join(f"{k} batch {v}" for k, v in parts.items())
        raise ValueError(f"pose inputs do not broadcast together: {listed}") from exc
    n = math.prod(shape)
    check_poses(n, robot.m)  # before the geometry allocates anything of the batch's size
    point = _flatten(point, shape, n, (3,), keep_single=False)
    # A single orientation stays single: the geometry then rotates the attachments once.
    angles = _flatten(angles, shape, n, (3,))
    if mass_arr is not None:
        mass_arr = _flatten(mass_arr, shape, n, ())
    if applied_arr is not None:
        applied_arr = _flatten(applied_arr, shape, n, (6,))
    # The checked inputs go to geometry's check-free kernels: one rotation, R c once.
    R = geometry._rotation_from_euler(angles)
    rc = R @ robot.com
    origin = point - rc if com is not None else point
    g = _geometry(robot, origin, angles, R)
    W = geometry.wrench_matrix(g)
    weight = -robot.gravity * (robot.mass if mass_arr is None else mass_arr)
    w_ext = geometry._external_wrench(rc, weight, applied_arr)
    return _Poses(tuple(shape), origin, _expand(angles, (n, 3)), g, W, _expand(w_ext, (n, 6)))


def _geometry(robot: Any, origin: FloatArray, euler: FloatArray, R: FloatArray) -> Any:
    """`geometry.cable_geometry` of checked poses (origin (N, 3), R (3, 3) or (N, 3, 3))."""
    Rb, B, AB, x_b, z_b, L, h = geometry._chords(robot.anchors, robot.attachments, origin, R)
    if not np.all(L > 0):
        geometry.cable_geometry(robot, origin, euler)  # raises its error naming the cable
    u = AB  # a fresh buffer: u = (A - B) / L
    np.divide(u, -L[..., None], out=u)
    n, m = L.shape
    return geometry.CableGeometry(
        R=_expand(R, (n, 3, 3)),
        position=origin,
        A=robot.anchors,
        B=B,
        Rb=_expand(Rb, (n, m, 3)),
        L=L,
        u=u,
        h=h,
        x_b=x_b,
        z_b=z_b,
    )


def _flatten(
    arr: np.ndarray, shape: tuple[int, ...], n: int, tail: tuple[int, ...], keep_single: bool = True
) -> np.ndarray:
    """``arr`` of batch shape broadcastable to ``shape`` as (n, *tail); a single one as is."""
    own = arr.shape[: arr.ndim - len(tail)]
    if keep_single and own == ():
        return arr
    if own != shape and math.prod(own) != n:
        arr = np.broadcast_to(arr, (*shape, *tail))
    return arr.reshape(n, *tail)


def _expand(arr: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``arr`` broadcast to ``shape``; a reshaped view when no axis grows (broadcast_to costs
    microseconds that one pose notices)."""
    if arr.shape == shape:
        return arr
    if arr.size == math.prod(shape):
        return arr.reshape(shape)
    return np.broadcast_to(arr, shape)


# --------------------------------------------------------------------------------------------
# The analyses, on flattened batches


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a x b on the last axis (np.cross costs tens of microseconds on small arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _residual(
    h: FloatArray, Rb: FloatArray, w_ext: FloatArray, H: FloatArray, V: FloatArray
) -> FloatArray:
    """Platform equilibrium residual (N, 6) for cable forces f_i = -(H_i h_i + V_i e_z)."""
    forces = -(H[..., None] * h)
    forces[..., 2] -= V
    out = np.empty((H.shape[0], 6))
    out[:, :3] = forces.sum(axis=1)
    out[:, 3:] = _cross(Rb, forces).sum(axis=1)
    return out + w_ext


@dataclass(frozen=True)
class _System:
    """One linear tension distribution problem A t = rhs, lower <= t <= upper (flat batch)."""

    A: FloatArray  # (N, 6, m)
    rhs: FloatArray  # (N, 6)
    lower: FloatArray  # (m,) or (N, m)
    upper: FloatArray


@dataclass(frozen=True)
class _Solved:
    """The part of a distribution result that belongs to one system of a stacked call."""

    tensions: FloatArray
    success: np.ndarray
    result: Any
    offset: int

    def message(self, i: int) -> str:
        return str(self.result.message(self.offset + i))


def _distribute(systems: list[_System], method: str) -> list[_Solved]:
    """Solve several systems of the same batch in one call (the call has a fixed cost)."""
    n, m = systems[0].A.shape[0], systems[0].A.shape[-1]
    if method == "polygon" and m != systems[0].A.shape[1] + 2:
        # the public function says why (it needs m = n + 2)
        distribution.distribute(systems[0].A, systems[0].rhs, 0.0, 1.0, method=method)
    # The systems are valid by construction: the check-free distribution, on flat arrays.
    if len(systems) == 1:
        s = systems[0]
        A, rhs, lower, upper = s.A, s.rhs, _expand(s.lower, (n, m)), _expand(s.upper, (n, m))
    else:
        A = np.concatenate([s.A for s in systems])
        rhs = np.concatenate([s.rhs for s in systems])
        lower = np.concatenate([_expand(s.lower, (n, m)) for s in systems])
        upper = np.concatenate([_expand(s.upper, (n, m)) for s in systems])
    res = distribution._distribute(A, rhs, lower, upper, method, (A.shape[0],))
    if len(systems) == 1:
        return [_Solved(res.tensions, res.success, res, 0)]
    ok = np.asarray(res.success, dtype=bool)
    return [
        _Solved(res.tensions[k * n : (k + 1) * n], ok[k * n : (k + 1) * n], res, k * n)
        for k in range(len(systems))
    ]


def _reasons(n: int, res: _Solved, ok: np.ndarray, prefix: str) -> np.ndarray:
    """Reason text per pose from a distribution result ("" where ``ok``)."""
    reason = np.full(n, "", dtype=object)
    if ok.all():
        return reason
    for i in np.flatnonzero(~ok):
        reason[i] = f"{prefix}: {res.message(int(i))}"
    return reason


def _massless_system(robot: Any, poses: _Poses) -> _System:
    return _System(poses.W, -poses.w_ext, robot.tension_min, robot.tension_max)


def _massless(robot: Any, poses: _Poses, res: _Solved) -> dict[str, Any]:
    g = poses.geometry
    ok = res.success
    t = np.where(ok[:, None], res.tensions, np.nan)
    H = t * g.x_b / g.L
    V = t * g.z_b / g.L
    n = H.shape[0]
    status = np.where(ok, STATUS_OK, STATUS_DISTRIBUTION_FAILED)
    return dict(
        analysis="massless",
        bounds="tension",
        H=H,
        V=V,
        tension_B=t,
        tension_A=t.copy(),
        bounded=t,
        lower=robot.tension_min,
        upper=robot.tension_max,
        success=ok,
        status=status,
        reason=_reasons(n, res, ok, "massless tension distribution failed"),
        iterations=np.zeros(n, dtype=int),
    )


def _tension_b_bounds(a: FloatArray, c: FloatArray, tension: FloatArray) -> FloatArray:
    """Largest H >= 0 with sqrt(H^2 + (a H + c)^2) = tension (the rising branch)."""
    k = 1.0 + a * a
    disc = np.maximum(k * tension**2 - c * c, 0.0)
    return np.maximum((-a * c + np.sqrt(disc)) / k, 0.0)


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
        ``cablesag.geometry.wrench_matrix(geometry)``). The result keeps its memory layout.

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
    W_s, f_s, _, _ = _simplified_parts(robot, geometry, w_ext, W)
    return W_s, f_s


def _simplified_parts(
    robot: Any, geometry: Any, w_ext: ArrayLike, W: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """`simplified_system`, and the spans with vertical ones at 1 m and w L / 2 it made."""
    x_b, L, Rb = geometry.x_b, geometry.L, geometry.Rb
    safe_x = np.where(x_b < X_B_MIN, 1.0, x_b)
    W_s = W * (L / safe_x)[..., None, :]
    half = 0.5 * robot.w * L  # w_i L_i / 2 [N], (..., m)
    carried = np.zeros((*half.shape[:-1], 6))
    carried[..., 2] = half.sum(axis=-1)
    carried[..., 3] = (half * Rb[..., 1]).sum(axis=-1)  # Rb x e_z = (Rb_y, -Rb_x, 0)
    carried[..., 4] = -(half * Rb[..., 0]).sum(axis=-1)
    return W_s, carried - np.asarray(w_ext, dtype=np.float64), safe_x, half


def _simplified_system(robot: Any, poses: _Poses, bounds: str) -> tuple[_System, dict[str, Any]]:
    g = poses.geometry
    A, rhs, safe_x, half = _simplified_parts(robot, g, poses.w_ext, poses.W)
    vertical = (g.x_b < X_B_MIN).any(axis=1)
    slope = g.z_b / safe_x
    if bounds == "H":
        lower, upper = robot.tension_min, robot.tension_max
    else:
        lower = _tension_b_bounds(slope, half, np.broadcast_to(robot.tension_min, slope.shape))
        upper = _tension_b_bounds(slope, half, np.broadcast_to(robot.tension_max, slope.shape))
    extra = dict(vertical=vertical, slope=slope, half=half, A=A)
    return _System(A, rhs, lower, upper), extra


def _simplified(robot: Any, bounds: str, res: _Solved, extra: dict[str, Any]) -> dict[str, Any]:
    vertical, slope, half = extra["vertical"], extra["slope"], extra["half"]
    n = slope.shape[0]
    any_vertical = bool(vertical.any())
    ok = res.success & ~vertical if any_vertical else res.success
    H = res.tensions if ok.all() else np.where(ok[:, None], res.tensions, np.nan)
    V = H * slope + half
    tension_B = np.hypot(H, V)
    tension_A = np.hypot(H, V - 2.0 * half)
    status = np.where(ok, STATUS_OK, STATUS_DISTRIBUTION_FAILED)
    reason = _reasons(n, res, res.success, "simplified tension distribution failed")
    if any_vertical:
        status[vertical] = STATUS_VERTICAL_CABLE
        reason[vertical] = (
            "a cable is vertical (x_b = 0): the simplified analysis (L / x_b) is undefined"
        )
    return dict(
        analysis="simplified",
        bounds=bounds,
        H=H,
        V=V,
        tension_B=tension_B,
        tension_A=tension_A,
        bounded=H if bounds == "H" else tension_B,
        lower=robot.tension_min,
        upper=robot.tension_max,
        success=ok,
        status=status,
        reason=reason,
        iterations=np.zeros(n, dtype=int),
        _A=extra["A"],
    )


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


def _exact(robot: Any, poses: _Poses, start: dict[str, Any], bounds: str) -> dict[str, Any]:
    g = poses.geometry
    x_b, z_b = g.x_b, g.z_b
    n, m = x_b.shape
    model = cables.model("elastic-catenary")
    EA, w = robot.EA, robot.w
    ok0 = start["success"]
    H = np.where(ok0[:, None], start["H"], np.nan)
    # Row space of the simplified matrix: H = H_s + Q d keeps the null-space coordinates.
    _, _, Vt = np.linalg.svd(start["_A"][ok0])
    Q = np.full((n, m, 6), np.nan)
    Q[ok0] = np.swapaxes(Vt[:, :6, :], 1, 2)
    V = np.full((n, m), np.nan)
    L0 = np.full((n, m), np.nan)
    converged = np.zeros(n, dtype=bool)
    inverse_failed = np.zeros(n, dtype=bool)
    iterations = np.zeros(n, dtype=int)
    residual = np.full(n, np.nan)
    # Tolerance scale: the external force, or the cable forces when they are far larger.
    scale = np.maximum(np.linalg.norm(poses.w_ext[:, :3], axis=1), 1.0)
    scale = np.fmax(scale, np.max(H, axis=1, initial=0.0, where=ok0[:, None]))
    active = np.flatnonzero(ok0)
    for it in range(_EXACT_MAX_ITER + 1):
        if active.size == 0:
            break
        Ha = H[active]
        r = model.inverse(x_b[active], z_b[active], Ha, EA=EA, w=w)
        Va, L0a = np.asarray(r.V), np.asarray(r.L0)
        solved = np.asarray(r.converged, dtype=bool).all(axis=1)
        if not solved.all():
            # a cable's inverse failed: that pose leaves the iteration unconverged
            inverse_failed[active[~solved]] = True
            active, Ha, Va, L0a = active[solved], Ha[solved], Va[solved], L0a[solved]
        V[active], L0[active] = Va, L0a
        F = _residual(g.h[active], g.Rb[active], poses.w_ext[active], Ha, Va)
        norm = np.linalg.norm(F, axis=1)
        residual[active] = norm
        done = norm <= _EXACT_RTOL * scale[active]
        converged[active[done]] = True
        iterations[active] = it
        keep = ~done
        if it == _EXACT_MAX_ITER or not keep.any():
            break
        active, F = active[keep], F[keep]
        Ha, Va, L0a = Ha[keep], Va[keep], L0a[keep]
        dV = elastic_catenary_dV_dH(Ha, Va, L0a, EA=EA, w=w)
        # d f_i / d H_i = -(h_i + dV/dH e_z); moment rows Rb_i x that.
        col = -g.h[active].copy()
        col[..., 2] -= dV
        J = np.empty((active.size, 6, m))
        J[:, :3, :] = np.swapaxes(col, 1, 2)
        J[:, 3:, :] = np.swapaxes(_cross(g.Rb[active], col), 1, 2)
        Qa = Q[active]
        step = np.linalg.solve(J @ Qa, -F[..., None])
        dH = (Qa @ step)[..., 0]
        # Keep H > 0: shorten the step where it would make a cable slack.
        with np.errstate(divide="ignore", invalid="ignore"):
            frac = np.where(dH < 0, -0.5 * Ha / dH, np.inf).min(axis=1)
        H[active] = Ha + np.minimum(frac, 1.0)[:, None] * dH
    tension_B = np.hypot(H, V)
    tension_A = np.hypot(H, V - w * L0)
    bounded = H if bounds == "H" else tension_B
    lower, upper = robot.tension_min, robot.tension_max
    slack = _BOUND_RTOL * upper
    inside = ((bounded >= lower - slack) & (bounded <= upper + slack)).all(axis=1)
    feasible = converged & inside
    status = np.where(feasible, STATUS_OK, STATUS_BOUND_VIOLATED)
    reason = np.full(n, "", dtype=object)
    for i in np.flatnonzero(converged & ~inside):
        j = int(np.argmax(np.maximum(lower - bounded[i], bounded[i] - upper)))
        reason[i] = (
            f"the exact forces violate the bounds: {bounds} of cable {j} is "
            f"{bounded[i, j]:.6g} N, allowed [{lower[j]:.6g}, {upper[j]:.6g}] N"
        )
    for i in np.flatnonzero(ok0 & ~converged):
        status[i] = STATUS_NOT_CONVERGED
        reason[i] = (
            "the elastic-catenary inverse of a cable did not converge"
            if inverse_failed[i]
            else f"Newton on the exact equilibrium did not converge in {_EXACT_MAX_ITER} "
            f"iterations (residual {residual[i]:.3g} N)"
        )
    for i in np.flatnonzero(~ok0):
        status[i] = STATUS_NO_START
        reason[i] = f"no simplified solution to start from ({start['reason'][i]})"
    bad = ~converged
    for arr in (H, V, tension_B, tension_A):
        arr[bad] = np.nan
    residual[bad & ~ok0] = np.nan
    return dict(
        analysis="exact",
        bounds=bounds,
        H=H,
        V=V,
        tension_B=tension_B,
        tension_A=tension_A,
        bounded=H if bounds == "H" else tension_B,
        lower=lower,
        upper=upper,
        success=converged,
        feasible=feasible,
        status=status,
        reason=reason,
        iterations=iterations,
        residual=residual,
        _L0=L0,
    )


def _solve(
    robot: Any, poses: _Poses, analyses: tuple[str, ...], method: str, bounds: str
) -> dict[str, dict[str, Any]]:
    """Run analyses on a flattened batch; returns the fields of StaticsResult (flat) for each.

    The massless and simplified distributions share one stacked call.
    """
    systems: list[_System] = []
    keys: list[str] = []
    extra: dict[str, Any] = {}
    if "massless" in analyses:
        systems.append(_massless_system(robot, poses))
        keys.append("massless")
    if "simplified" in analyses or "exact" in analyses:
        system, extra = _simplified_system(robot, poses, bounds)
        systems.append(system)
        keys.append("simplified")
    solved = dict(zip(keys, _distribute(systems, method), strict=True))
    by_key = dict(zip(keys, systems, strict=True))
    outs: dict[str, dict[str, Any]] = {}
    if "massless" in solved:
        outs["massless"] = _massless(robot, poses, solved["massless"])
    if "simplified" in solved:
        outs["simplified"] = _simplified(robot, bounds, solved["simplified"], extra)
    for key, out in outs.items():
        # The linear analyses' own equations A t = rhs are the platform's equilibrium with
        # their cable forces (massless: W t + w_ext = 0; simplified: eq. 20 forces).
        t = out["bounded"] if key == "massless" else out["H"]
        F = np.einsum("nij,nj->ni", by_key[key].A, t) - by_key[key].rhs
        out["residual"] = np.sqrt(np.einsum("ij,ij->i", F, F))
    if "exact" in analyses:
        outs["exact"] = _exact(robot, poses, outs["simplified"], bounds)
    for out in outs.values():
        out.setdefault("feasible", out["success"])
        out["method"] = method
    return {a: outs[a] for a in analyses}


def _finish(poses: _Poses, out: dict[str, Any]) -> StaticsResult:
    """Reshape flat fields to the batch shape and freeze them in a StaticsResult."""
    shape = poses.shape
    g = poses.geometry
    m = g.x_b.shape[-1]

    def per_cable(a: np.ndarray) -> np.ndarray:
        return np.asarray(a).reshape(*shape, m)

    def per_pose(a: np.ndarray) -> np.ndarray:
        return np.asarray(a).reshape(shape)

    return StaticsResult(
        analysis=out["analysis"],
        method=out["method"],
        bounds=out["bounds"],
        H=per_cable(out["H"]),
        V=per_cable(out["V"]),
        tension_B=per_cable(out["tension_B"]),
        tension_A=per_cable(out["tension_A"]),
        bounded=per_cable(out["bounded"]),
        lower=np.asarray(out["lower"], dtype=np.float64),
        upper=np.asarray(out["upper"], dtype=np.float64),
        success=per_pose(out["success"]),
        feasible=per_pose(out["feasible"]),
        status=per_pose(out["status"]),
        reason=per_pose(out["reason"].astype(str)),
        iterations=per_pose(out["iterations"]),
        residual=per_pose(out["residual"]),
        position=poses.position.reshape(*shape, 3),
        euler=poses.euler.reshape(*shape, 3),
        x_b=per_cable(g.x_b),
        z_b=per_cable(g.z_b),
        L=per_cable(g.L),
    )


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
    poses = _resolve(
        robot, com, position, euler, mass, applied, analysis=analysis, method=method, bounds=bounds
    )
    return _finish(poses, _solve(robot, poses, (analysis,), method, bounds)[analysis])
