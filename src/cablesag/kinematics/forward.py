"""Forward statics: the pose where the platform settles on sagging, elastic cables.

Given the unstrained lengths L0_i of the cables and the load, find the pose (position of the
platform origin and intrinsic X-Y-Z Euler angles) where the platform is in static equilibrium
when every cable is an elastic catenary (Irvine). This is the simulator of the paper's eq. 34:
each cable model's L0 drives the reference robot and the platform settles somewhere.

Unknowns: the 6 pose coordinates q = (p, euler). Equations: the wrench on the platform,

    r(q) = sum_i [f_i; Rb_i x f_i] + w_ext(q),   f_i = -(H_i h_i + V_i e_z),

with (H_i, V_i) from each cable's forward elastic-catenary problem at the current B_i. Newton
on r with the analytic Jacobian assembled from the cable stiffnesses (dH/dx_b, dH/dz_b, dV/dx_b,
dV/dz_b), after a cheap straight-chord predictor, globalised by a backtracking line search on
the potential energy (so that it settles in a stable equilibrium) and on the scaled residual
near the solution. Forces are scaled by the weight, moments by the weight times the platform
size. A batch of length sets is solved with one vectorised Newton iteration over the whole
batch (masks for the poses already done). Details: docs/forward-statics.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cablesag import geometry
from cablesag._core import geometry as core_geometry
from cablesag._core.cables import elastic_catenary_forward_batch
from cablesag._sizes import check_forward
from cablesag._validation import (
    FloatArray,
    as_float_array,
    check_choice,
    require_positive,
    require_shape,
    total_mass,
)

__all__ = [
    "REASONS",
    "ForwardStaticsResult",
    "forward_statics",
    "platform_stiffness",
]

#: Why a pose's solve ended, as found in :attr:`ForwardStaticsResult.reason`.
REASONS = (
    "converged",
    "max iterations",
    "no equilibrium found",
    "cable at its limit",
    "left bounds",
)
_CONVERGED, _MAX_ITER, _STALLED, _CABLE_LIMIT, _LEFT_BOUNDS = range(len(REASONS))
_RUNNING = -1

_COORDINATES = ("rotation", "euler")
_PREDICTORS = ("straight-chords", "none")

# Globalisation constants.
_ARMIJO = 1e-4  # sufficient decrease of the merit function
_BACKTRACKS = 12  # halvings of a step before trying another direction
_MAX_ANGLE_STEP = 0.5  # [rad] largest change of an Euler angle in one step
_START_SHIFTS = (1e-7, 1e-4, 1e-2)  # downward nudges of a failing start, x the step limit
_BOUNDS_MARGIN = 0.5  # the frame: bounds enlarged by this fraction of their extent per side

_Bool = NDArray[np.bool_]
_Index = NDArray[np.intp] | slice  # rows of the batch: indices, or every row in order
_ALL = slice(None)
_MAX = np.maximum  # _MAX.reduce: a reduction without the Python wrapper of np.max

# Relative Newton step at which each cable's forward problem stops inside forward statics: its
# forces are then off by ~ step^2 (1e-16 of the tensions), its stiffness by ~ step (1e-8).
_CABLE_TOL = 1e-8
_CABLE_MAX_ITER = 50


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
        The unstrained lengths solved for [m].
    mass : ndarray, shape (...)
        Total moving mass used [kg].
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
# Kinematics helpers


# v @ _SKEW_MAP, reshaped (3, 3), is [v]x: one matrix product instead of six assignments.
_SKEW_MAP = np.zeros((3, 9))
_SKEW_MAP[2, 1] = _SKEW_MAP[0, 5] = _SKEW_MAP[1, 6] = -1.0
_SKEW_MAP[1, 2] = _SKEW_MAP[2, 3] = _SKEW_MAP[0, 7] = 1.0


def _skew(v: FloatArray) -> FloatArray:
    """Cross-product matrices [v]x, shape (..., 3, 3)."""
    return (v @ _SKEW_MAP).reshape(*v.shape, 3)


# ---------------------------------------------------------------------------------------------
# The equations on a flat batch


@dataclass
class _State:
    """Residual, Jacobian and cable forces at a flat batch of K poses."""

    r: FloatArray  # (K, 6) wrench on the platform [N, N m]
    J: FloatArray  # (K, 6, 6) dr/dq, q = (p, euler)
    E: FloatArray  # (K, 3, 3) Euler-rate matrix
    H: FloatArray  # (K, m)
    V: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    cables_ok: NDArray[np.bool_]  # (K,) every cable's forward problem converged
    com: FloatArray  # (K, 3)
    x_b: FloatArray  # (K, m) cable spans and heights, and the cable stiffnesses
    z_b: FloatArray
    k: FloatArray  # (K, m, 4): dH/dx_b, dH/dz_b, dV/dx_b, dV/dz_b

    def warm(self, rows: NDArray[np.intp]) -> _Warm:
        """What the cables at these poses need to be warm-started at nearby poses."""
        return _Warm(self.H[rows], self.V[rows], self.x_b[rows], self.z_b[rows], self.k[rows])


@dataclass
class _Warm:
    """Cable forces, spans and stiffnesses at the previous iterate (to predict the next)."""

    H: FloatArray
    V: FloatArray
    x_b: FloatArray
    z_b: FloatArray
    k: FloatArray


class _Equations:
    """The platform's equilibrium equations for one robot, on flat batches."""

    def __init__(
        self,
        robot: Any,
        mass: FloatArray,
        applied: FloatArray | None,
        L0: FloatArray,
        cable_tol: float = _CABLE_TOL,
    ) -> None:
        self.robot = robot
        self.cable_tol = cable_tol
        self.L0 = L0  # (K, m)
        self.mass = mass  # (K,)
        self.applied = applied  # (K, 6) or None
        self.EA = np.asarray(robot.EA, dtype=float)
        self.w = np.asarray(robot.w, dtype=float)
        self.c = np.asarray(robot.com, dtype=float)
        self.gravity = float(robot.gravity)
        self.anchors = np.asarray(robot.anchors, dtype=float)
        self.attachments = np.asarray(robot.attachments, dtype=float)
        self._per_cable: dict[int, tuple[FloatArray, FloatArray]] = {}
        # constants of the energy
        self.heavy = bool(np.all(self.w > 0))
        with np.errstate(divide="ignore"):
            self.half_w, self.third_w = 0.5 / self.w, 1.0 / (3.0 * self.w)
        self.half_EA = 0.5 / self.EA
        self.c_VA = self.w * L0**2 / (2.0 * self.EA)  # (N, m)
        self.c_0 = self.w * (self.w * L0**3 / (6.0 * self.EA))
        weight = mass * self.gravity
        if applied is not None:
            weight = np.maximum(weight, np.linalg.norm(applied[:, :3], axis=-1))
        arms = self.attachments - self.c
        size = float(np.sqrt(np.max(np.einsum("mi,mi->m", arms, arms))))
        self.size = size if size > 0 else 1.0
        # Scaling of the residual: forces by the weight, moments by weight x platform size.
        self.scale = np.empty((len(mass), 6))
        self.scale[:, :3] = 1.0 / weight[:, None]
        self.scale[:, 3:] = 1.0 / (weight[:, None] * self.size)

    def _cable_constants(self, k: int) -> tuple[FloatArray, FloatArray]:
        """EA and w of every cable of k poses, flat (k m,), made once per batch size."""
        if k not in self._per_cable:
            self._per_cable[k] = (np.tile(self.EA, k), np.tile(self.w, k))
        return self._per_cable[k]

    def evaluate(
        self,
        q: FloatArray,
        index: _Index,
        warm: _State | _Warm | None = None,
    ) -> _State:
        """Wrench residual and its Jacobian at poses ``q`` (K, 6) of batch members ``index``.

        Inputs were validated once by the public functions: this runs the check-free
        internals of the geometry and of the cable model.
        """
        K = len(q)
        position, euler = q[:, :3], q[:, 3:]
        R = core_geometry.rotation_from_euler_batch(np.ascontiguousarray(euler))
        Rb, _, _, h, x_b, z_b, L, _, _ = core_geometry.chords_batch(
            self.anchors[None], self.attachments, np.ascontiguousarray(position), R
        )
        L0 = self.L0[index]
        with np.errstate(all="ignore"):
            H, V, dH_dx, dH_dz, dV_dx, dV_dz, cables_ok = self._cables(x_b, z_b, L, L0, warm)
            tension_B = np.hypot(H, V)
            tension_A = np.hypot(H, V - self.w * L0)
            # H/x_b is the lateral stiffness; for a vertical cable its limit is dH/dx_b.
            tiny = 1e-9 * np.maximum(L, 1.0)
            lateral = np.where(x_b > tiny, H / np.where(x_b > tiny, x_b, 1.0), dH_dx)
        # Cable forces on the platform f_i = -(H_i h_i + V_i e_z) (K, m, 3); h_i is horizontal.
        f = -H[..., None] * h
        f[..., 2] = -V
        Rc = R @ self.c
        # Cable stiffness in the world: K_i = -df_i/dB_i (K, m, 3, 3), from (x_b, z_b) and the
        # turning of the cable plane (lateral term) about the vertical through A_i.
        hxy = h[..., :2]
        Kc = np.zeros((K, len(self.EA), 3, 3))
        Kc[..., :2, :2] = (dH_dx - lateral)[..., None, None] * (
            hxy[..., :, None] * hxy[..., None, :]
        )
        Kc[..., 0, 0] += lateral
        Kc[..., 1, 1] += lateral
        Kc[..., :2, 2] = dH_dz[..., None] * hxy
        Kc[..., 2, :2] = dV_dx[..., None] * hxy
        Kc[..., 2, 2] = dV_dz
        E = core_geometry.euler_rate_matrix_batch(np.ascontiguousarray(euler))  # (K, 3, 3)
        r, J = self._assemble(f, Kc, Rb, Rc, E, index)
        return _State(
            r=r,
            J=J,
            E=E,
            H=H,
            V=V,
            tension_A=tension_A,
            tension_B=tension_B,
            cables_ok=cables_ok,
            com=position + Rc,
            x_b=x_b,
            z_b=z_b,
            k=np.stack([dH_dx, dH_dz, dV_dx, dV_dz], axis=-1),
        )

    def _assemble(
        self,
        f: FloatArray,
        Kc: FloatArray,
        Rb: FloatArray,
        Rc: FloatArray,
        E: FloatArray,
        index: _Index,
    ) -> tuple[FloatArray, FloatArray]:
        """Wrench on the platform r (K, 6) and dr/dq (K, 6, 6) from the cable forces on it
        ``f`` (K, m, 3), their stiffnesses K_i = -df_i/dB_i ``Kc`` (K, m, 3, 3), the lever arms
        R b_i ``Rb`` (K, m, 3), R c ``Rc`` (K, 3) and the Euler-rate matrices ``E`` (K, 3, 3)."""
        K = len(f)
        skew_Rb = _skew(Rb)  # (K, m, 3, 3)
        weight = -self.gravity * self.mass[index]
        r = np.empty((K, 6))
        r[:, :3] = f.sum(axis=1)
        r[:, 3:] = (skew_Rb @ f[..., None])[..., 0].sum(axis=1)
        r += core_geometry.external_wrench_batch(
            Rc, weight, np.zeros((1, 6)) if self.applied is None else self.applied[index]
        )
        # dB_i/dq = [I, -[Rb_i]x E] and df_i/dq = -K_i dB_i/dq; the wrench of f_i is
        # [f_i; [Rb_i]x f_i], whose moment also turns with Rb_i: d/dq = -[f_i]x dRb_i/dq. So
        # J = -sum_i A_i [I, -[Rb_i]x E] + [0, sum_i [f_i]x [Rb_i]x E], A_i = [K_i; [Rb_i]x K_i].
        A = np.concatenate([Kc, skew_Rb @ Kc], axis=-2)  # (K, m, 6, 3)
        J = np.empty((K, 6, 6))
        J[:, :, :3] = -A.sum(axis=1)
        B = (A @ skew_Rb).sum(axis=1)  # (K, 6, 3)
        B[:, 3:] += (_skew(f) @ skew_Rb).sum(axis=1)
        J[:, :, 3:] = B @ E
        # Gravity's moment (R c) x F_g about the origin turns with the platform:
        # d/dq = [F_g]x [R c]x E, and [a]x [b]x = b a^T - (a . b) I with F_g = (0, 0, weight).
        G = np.zeros((K, 3, 3))
        G[:, :2, 2] = weight[:, None] * Rc[:, :2]
        G[:, 0, 0] = G[:, 1, 1] = -weight * Rc[:, 2]
        J[:, 3:, 3:] += G @ E
        return r, J

    def stretched(self, q: FloatArray, step_limit: float) -> FloatArray:
        """Poses ``q`` (N, 6) moved by one Newton step of straight elastic cables under the load.

        At the straight-chord pose the cables carry no load; the step adds their stretch, the
        bulk of the way to the catenaries' equilibrium on taut robots (the sag moves the pose
        far less). Cables are springs of tension EA (L - L0)/L0 both ways here (at the
        straight-chord pose about half are slightly shorter than their chord), so the stiffness
        is never singular. Poses whose step is not finite, or larger than a tenth of
        ``step_limit`` or 0.1 rad, are kept.
        """
        R = core_geometry.rotation_from_euler_batch(np.ascontiguousarray(q[:, 3:]))
        Rb = self.attachments @ np.swapaxes(R, -1, -2)
        d = self.anchors - (q[:, None, :3] + Rb)  # B_i -> A_i
        L = np.sqrt(np.einsum("kmi,kmi->km", d, d))
        u = d / L[..., None]
        ea_l0 = self.EA / self.L0
        T = ea_l0 * (L - self.L0)
        # K_i = EA/L0 u u^T + T/L (I - u u^T) for the force T u on the platform
        t_l = T / L
        Kc = (ea_l0 - t_l)[..., None, None] * (u[..., :, None] * u[..., None, :])
        Kc[..., 0, 0] += t_l
        Kc[..., 1, 1] += t_l
        Kc[..., 2, 2] += t_l
        E = core_geometry.euler_rate_matrix_batch(np.ascontiguousarray(q[:, 3:]))
        r, J = self._assemble(T[..., None] * u, Kc, Rb, R @ self.c, E, _ALL)
        step = _solve(J, -r)
        size = _MAX.reduce(np.abs(step) * np.array([10.0 / step_limit] * 3 + [10.0] * 3), axis=-1)
        keep = size <= 1.0  # False for a NaN
        return np.where(keep[:, None], q + np.where(keep[:, None], step, 0.0), q)

    def _cables(
        self,
        x_b: FloatArray,
        z_b: FloatArray,
        L: FloatArray,
        L0: FloatArray,
        warm: _State | _Warm | None,
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, _Bool]:
        """Forward elastic catenaries at the current B_i (K, m), warm-started.

        From a previous iterate, the start is its forces moved along its cable stiffness:
        H0 = H + dH/dx_b dx_b + dH/dz_b dz_b (and V0 alike), off by O(step^2). Without one, a
        stretched cable (chord L > L0) starts from the tension T of a taut elastic parabola,
        L0 (1 + T/EA) = L + q^2 L^3/(24 T^2) (q the weight per length across the chord), by
        one Newton step from the straight elastic tension EA (L - L0)/L0: within 1e-4 of the
        catenary's forces on CoGiRo. The others, and any cable whose start does not converge,
        take the model's own start.
        Returns H, V, the four stiffnesses (finite) and, per pose, whether every cable converged.
        """
        shape = x_b.shape
        EA, w = self._cable_constants(shape[0])
        if warm is not None:
            dx, dz = x_b - warm.x_b, z_b - warm.z_b
            H0 = warm.H + warm.k[..., 0] * dx + warm.k[..., 1] * dz
            V0 = warm.V + warm.k[..., 2] * dx + warm.k[..., 3] * dz
        else:
            a = L0 / self.EA
            c = L - L0
            q = self.w * L0 * x_b / (L * L)
            d = q * q * (L * L * L) / 24.0
            t = c / a  # < 0 where not stretched: the model's own start
            # F(T) = a T - c - d/T^2 is increasing and concave, F(t) <= 0: the step stays below
            # the root, and positive
            t = t - (a * t - c - d / (t * t)) / (a + 2.0 * d / (t * t * t))
            t_l = np.where(c > 0, t / L, -1.0)
            H0 = t_l * x_b
            V0 = t_l * z_b + 0.5 * self.w * L0
        values, counts = elastic_catenary_forward_batch(
            *(np.ascontiguousarray(a).reshape(-1) for a in (x_b, z_b, L0, EA, w, H0, V0)),
            self.cable_tol,
            _CABLE_MAX_ITER,
        )
        H, V = values[0], values[1]
        k = list(values[4:])
        status = counts[1]
        finite = np.isfinite(H + V)
        ok = np.logical_and.reduce(((status == 0) & finite).reshape(shape), axis=-1)
        if np.count_nonzero(finite) < finite.size:
            H, V = np.where(finite, H, 0.0), np.where(finite, V, 0.0)
        if not np.isfinite(k[0] + k[1] + k[2] + k[3]).all():  # a singular compliance
            k = [np.where(np.isfinite(a), a, 0.0) for a in k]
        dH_dx, dH_dz, dV_dx, dV_dz = (a.reshape(shape) for a in k)
        return H.reshape(shape), V.reshape(shape), dH_dx, dH_dz, dV_dx, dV_dz, ok

    def merit(self, state: _State, index: _Index) -> FloatArray:
        """Half the squared scaled residual norm; infinite where a cable failed."""
        s = state.r * self.scale[index]
        phi = 0.5 * np.einsum("ki,ki->k", s, s)
        return np.where(state.cables_ok & np.isfinite(phi), phi, np.inf)

    def energy(self, q: FloatArray, state: _State, index: _Index) -> tuple[FloatArray, FloatArray]:
        """Potential energy [J] of the cables and the load, and its round-off size [J].

        Per cable (A as the origin of heights): strain energy int T^2 / (2 EA) ds plus the
        weight's energy int w z ds over the unstrained arc length s, in closed form from H and
        V; its derivatives with respect to (x_b, z_b) are (H, V). The load adds M g z_com and
        -F . p for the applied force.
        """
        L0 = self.L0[index]
        H, V = state.H, state.V
        w, EA = self.w, self.EA
        VA = V - w * L0
        H2 = H * H
        if self.heavy and np.count_nonzero(H) == H.size:
            # every cable heavy and not vertical: the general formulas below without masks
            asinh_gap = np.arcsinh(V / H) - np.arcsinh(VA / H)
            integral_T = (V * state.tension_B - VA * state.tension_A + H2 * asinh_gap) * self.half_w
            strain = (H2 * L0 + (V * V * V - VA * VA * VA) * self.third_w) * self.half_EA
        else:
            with np.errstate(divide="ignore", invalid="ignore"):

                def primitive(v: FloatArray) -> FloatArray:
                    # 2 * int sqrt(H^2 + v^2) dv; H^2 asinh(v / H) -> 0 for a vertical cable
                    return v * np.hypot(H, v) + np.where(
                        H > 0, H2 * np.arcsinh(v / np.where(H > 0, H, 1.0)), 0.0
                    )

                heavy = w > 0
                ws = np.where(heavy, w, 1.0)
                integral_T = np.where(
                    heavy, (primitive(V) - primitive(VA)) / (2.0 * ws), np.hypot(H, V) * L0
                )
                strain = (H2 * L0 + np.where(heavy, (V**3 - VA**3) / (3.0 * ws), V**2 * L0)) / (
                    2.0 * EA
                )
        weight = self.c_VA[index] * VA + self.c_0[index] + integral_T - state.tension_A * L0
        load = self.mass[index] * self.gravity * state.com[:, 2]
        if self.applied is not None:
            load = load - np.einsum("ki,ki->k", self.applied[index, :3], q[:, :3])
        total = (strain + weight).sum(axis=-1) + load
        size = (np.abs(strain) + np.abs(weight) + np.abs(integral_T)).sum(axis=-1) + np.abs(load)
        ok = state.cables_ok & np.isfinite(total)
        return np.where(ok, total, np.inf), 1e-11 * np.where(ok, size, 0.0)

    def scaled_residual(self, r: FloatArray, index: _Index) -> FloatArray:
        """max(|F| / weight, |M| / (weight x size)) [-] of residuals ``r`` (K, 6)."""
        s = r * self.scale[index]
        s *= s
        return np.sqrt(np.maximum(s[:, :3].sum(axis=-1), s[:, 3:].sum(axis=-1)))


def _solve(A: FloatArray, b: FloatArray) -> FloatArray:
    """Batched solve of A x = b (K, 6, 6), (K, 6); least squares where A is singular."""
    try:
        x = np.linalg.solve(A, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        x = np.einsum("kij,kj->ki", np.linalg.pinv(A), b)
    return np.asarray(x, dtype=np.float64)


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
    robot.require_point_model("forward_statics")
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


def _straight_cable_pose(
    robot: Any, L0: FloatArray, q0: FloatArray, iterations: int = 30
) -> FloatArray:
    """Pose whose straight chords best match the lengths, by Levenberg-Marquardt from ``q0``.

    Minimises sum_i (|A_i - B_i| - L0_i)^2 over the pose (no cable solves: cheap). Poses where
    the fit does not improve on ``q0`` keep ``q0``. A pose stops when the cost no longer
    changes, or when its steps, converging, predict an error (step^2 / previous step, steps
    relative to the frame size and in rad) below 5e-3: a predictor, whose pose differs from the
    catenaries' by the sag and the stretch, and which `_Equations.stretched` polishes (one
    Newton step, converging from centimetres).
    """
    anchors = np.asarray(robot.anchors, dtype=float)
    attachments = np.asarray(robot.attachments, dtype=float)
    box = _frame_box(robot)
    frame = max(float(np.max(box[1] - box[0])), 1.0)
    unit = np.array([1.0 / frame] * 3 + [1.0] * 3)  # step sizes relative to the frame, in rad
    eye = np.eye(6)

    def chords(q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        R = core_geometry.rotation_from_euler_batch(np.ascontiguousarray(q[:, 3:]))
        Rb = attachments @ np.swapaxes(R, -1, -2)
        d = anchors - (q[:, None, :3] + Rb)
        L = np.sqrt(np.einsum("kmi,kmi->km", d, d))
        return L - L0, d / np.maximum(L, 1e-300)[..., None], Rb

    q = q0.copy()
    res, u, Rb = chords(q)
    cost = np.einsum("km,km->k", res, res)
    lam = np.full(len(q), 1e-3)
    last = np.full(len(q), np.nan)  # size of the last accepted step [-] (none yet)
    for _ in range(iterations):
        E = core_geometry.euler_rate_matrix_batch(np.ascontiguousarray(q[:, 3:]))
        # d|A - B|/dq = -u^T dB/dq with dB/dq = [I, -[Rb]x E].
        Je = np.einsum("kmi,kmij->kmj", u, _skew(Rb) @ E[:, None])
        Jc = np.concatenate([-u, Je], axis=-1)  # (K, m, 6)
        A = np.einsum("kmi,kmj->kij", Jc, Jc)
        g = np.einsum("kmi,km->ki", Jc, res)
        diag = np.einsum("kii->ki", A) + 1e-12
        step = _solve(A + (lam[:, None] * diag)[:, :, None] * eye, -g)
        trial = q + step
        res_t, u_t, Rb_t = chords(trial)
        cost_t = np.einsum("km,km->k", res_t, res_t)
        better = cost_t < cost
        small = np.abs(cost - cost_t) <= 1e-14 * (1.0 + cost)
        size = _MAX.reduce(np.abs(step) * unit, axis=-1)
        small |= better & (size * size <= 5e-3 * last)
        if np.count_nonzero(better) == len(q):
            q, res, u, Rb, cost, last = trial, res_t, u_t, Rb_t, cost_t, size
            lam *= 0.3
            if np.count_nonzero(small) == len(q):
                break
            continue
        q = np.where(better[:, None], trial, q)
        res = np.where(better[:, None], res_t, res)
        u = np.where(better[:, None, None], u_t, u)
        Rb = np.where(better[:, None, None], Rb_t, Rb)
        last = np.where(better, size, last)
        cost = np.where(better, cost_t, cost)
        lam = np.where(better, lam * 0.3, lam * 10.0)
        if np.count_nonzero(small | ~better & (lam > 1e8)) == len(q):
            break
    return q


# ---------------------------------------------------------------------------------------------
# The solver


def _newton(
    eqs: _Equations,
    q: FloatArray,
    tol: float,
    max_iter: int,
    box: FloatArray,
    step_limit: float,
) -> tuple[FloatArray, _State, NDArray[np.int64], NDArray[np.int64]]:
    """Globalised Newton over a flat batch; returns pose, state, iterations and reason codes.

    A step is accepted when it decreases the potential energy enough (Armijo), or when it
    decreases the scaled residual without raising the energy beyond its round-off: the energy
    never rises, so the iteration settles in a stable equilibrium, and near it the residual
    test keeps Newton's quadratic convergence where energy differences drown in round-off.
    Where Newton's direction does not descend the energy (near an unstable equilibrium, or
    far from any), a modified Newton direction on the shifted symmetric stiffness is used.
    """
    n = len(q)
    everyone = np.arange(n)
    state = eqs.evaluate(q, everyone)
    for shift in _START_SHIFTS:
        # A cable with no solution at the start (e.g. L0 exactly its chord): nudge the start.
        bad = np.flatnonzero(~state.cables_ok)
        if bad.size == 0:
            break
        trial = q[bad].copy()
        trial[:, 2] -= shift * step_limit
        st = eqs.evaluate(trial, bad)
        ok = st.cables_ok
        if ok.any():
            _accept(q, state, bad[ok], trial[ok], st, ok)
    phi = eqs.merit(state, everyone)
    energy, slack = eqs.energy(q, state, everyone)
    reason = np.full(n, _RUNNING, dtype=np.int64)
    iterations = np.zeros(n, dtype=np.int64)
    reason[~state.cables_ok] = _CABLE_LIMIT
    reason[(reason == _RUNNING) & (eqs.scaled_residual(state.r, everyone) <= tol)] = _CONVERGED
    margin = _BOUNDS_MARGIN * (box[1] - box[0])
    low, high = box[0] - margin, box[1] + margin

    for _ in range(max_iter):
        running = reason == _RUNNING
        k = np.count_nonzero(running)
        if k == 0:
            break
        full = k == n  # every pose still running: no gathering (the case of one pose)
        act = everyone if full else np.flatnonzero(running)
        r, J, E = state.r, state.J, state.E
        if not full:
            r, J, E = r[act], J[act], E[act]
        # Energy gradient in the pose coordinates: -T^T r with T = diag(I, E).
        grad = -np.concatenate([r[:, :3], np.einsum("kji,kj->ki", E, r[:, 3:])], axis=-1)
        direction = _limit(_solve(J, -r), step_limit)
        slope = np.einsum("ki,ki->k", grad, direction)
        modified = ~(slope < 0)
        if np.count_nonzero(modified):
            direction[modified] = _modified_direction(
                J[modified], E[modified], grad[modified], step_limit
            )
            slope = np.einsum("ki,ki->k", grad, direction)
        accepted = np.zeros(k, dtype=bool)
        pending = np.arange(k)  # positions into act still searching
        for attempt in range(2):
            alpha = np.ones(k)
            for _ls in range(_BACKTRACKS):
                if pending.size == 0:
                    break
                whole = full and pending.size == n  # the trial covers the batch, in order
                idx: NDArray[np.intp] | slice
                if whole:
                    idx, a, d, sl = _ALL, alpha, direction, slope
                    trial = q + a[:, None] * d
                    warm: _State | _Warm = state
                else:
                    idx, a, d, sl = act[pending], alpha[pending], direction[pending], slope[pending]
                    trial = q[idx] + a[:, None] * d
                    warm = state.warm(idx)
                st = eqs.evaluate(trial, idx, warm)
                phi_t = eqs.merit(st, idx)
                energy_t, _ = eqs.energy(trial, st, idx)
                e0 = energy[idx]
                descent = energy_t <= e0 + _ARMIJO * a * sl
                closer = (phi_t <= (1.0 - 2.0 * _ARMIJO * a) * phi[idx]) & (
                    energy_t <= e0 + slack[idx]
                )
                good = np.isfinite(phi_t) & np.isfinite(energy_t) & (descent | closer)
                n_good = np.count_nonzero(good)
                if whole and n_good == n:
                    q, state, phi, energy = trial, st, phi_t, energy_t
                    accepted[:] = True
                elif n_good:
                    rows = everyone[good] if whole else idx[good]  # type: ignore[index]
                    _accept(q, state, rows, trial[good], st, good)
                    phi[rows] = phi_t[good]
                    energy[rows] = energy_t[good]
                    accepted[pending[good]] = True
                pending = pending[~good]
                alpha[pending] *= 0.5
            if pending.size == 0 or attempt == 1:
                break
            # Second chance along the modified direction where Newton's was tried first.
            retry = pending[~modified[pending]]
            if retry.size == 0:
                break
            direction[retry] = _modified_direction(J[retry], E[retry], grad[retry], step_limit)
            slope[retry] = np.einsum("ki,ki->k", grad[retry], direction[retry])
            pending = retry
        iterations[act] += 1
        reason[act[~accepted]] = _STALLED
        newly = act[accepted]
        if newly.size:
            res = eqs.scaled_residual(state.r[newly], newly)
            reason[newly[res <= tol]] = _CONVERGED
            origin = q[newly, :3]
            out = np.logical_or.reduce((origin < low) | (origin > high), axis=-1)
            reason[newly[out & (res > tol)]] = _LEFT_BOUNDS
    reason[reason == _RUNNING] = _MAX_ITER
    return q, state, iterations, reason


def _modified_direction(
    J: FloatArray, E: FloatArray, grad: FloatArray, step_limit: float
) -> FloatArray:
    """Descent direction -(S + shift I)^-1 grad on the Jacobi-scaled symmetric stiffness S."""
    T = np.zeros_like(J)
    T[:, :3, :3] = np.eye(3)
    T[:, 3:, 3:] = E
    S = -np.swapaxes(T, -1, -2) @ J
    S = 0.5 * (S + np.swapaxes(S, -1, -2))
    d = np.sqrt(np.abs(np.einsum("kii->ki", S)))
    d = d + 1e-12 * np.max(d, axis=-1, keepdims=True) + 1e-300
    Ss = S / (d[:, :, None] * d[:, None, :])
    lowest = np.linalg.eigvalsh(Ss)[:, 0]
    shift = np.maximum(0.0, 1e-3 - lowest)
    y = _solve(Ss + shift[:, None, None] * np.eye(6), -grad / d)
    return _limit(y / d, step_limit)


def _limit(step: FloatArray, step_limit: float) -> FloatArray:
    """Shrink steps whose translation or rotation is too large, keeping their direction."""
    dp = np.sqrt(np.einsum("ki,ki->k", step[:, :3], step[:, :3]))
    de = _MAX.reduce(np.abs(step[:, 3:]), axis=-1)
    # the larger of the two overshoots (a NaN in a step makes it NaN: the step is dropped)
    over = np.maximum(dp * (1.0 / step_limit), de * (1.0 / _MAX_ANGLE_STEP))
    if np.count_nonzero(over <= 1.0) == len(step):
        return step
    factor = np.where(over > 1.0, 1.0 / over, np.where(over <= 1.0, 1.0, 0.0))
    return np.where(factor[:, None] > 0, step, 0.0) * factor[:, None]


def _accept(
    q: FloatArray,
    state: _State,
    rows: NDArray[np.intp],
    trial: FloatArray,
    st: _State,
    good: NDArray[np.bool_],
) -> None:
    """Write the accepted trials into the batch arrays, in place."""
    q[rows] = trial
    for key, value in vars(st).items():
        getattr(state, key)[rows] = value[good]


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
    if as_float_array("tol", tol).ndim != 0 or not tol > 0:
        raise ValueError(f"tol must be a finite number > 0 [-], got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 1:
        raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    mass_flat = _batch_scalars("mass", total_mass(robot, mass), batch, "kg")
    applied_flat = (
        None if applied is None else _batch_vectors("applied", applied, batch, 6, "N, N m")
    )
    L0_flat = L0_arr.reshape(n, m)

    check_choice("predictor", predictor, _PREDICTORS)
    q0 = _initial_guess(robot, L0_flat, batch, guess_com, guess_euler, predictor)
    eqs = _Equations(robot, mass_flat, applied_flat, L0_flat)
    box = _frame_box(robot)
    step_limit = 0.25 * float(np.max(box[1] - box[0]) if np.max(box[1] - box[0]) > 0 else 1.0)
    if predictor == "straight-chords":
        q0 = eqs.stretched(q0, step_limit)
    if warm_start and n > 2 and guess_com is None:
        q, state, iterations, reason = _continuation(
            eqs, robot, L0_flat, q0, tol, max_iter, box, step_limit
        )
    else:
        q, state, iterations, reason = _newton(eqs, q0, tol, max_iter, box, step_limit)
    return _result(robot, eqs, q, state, iterations, reason, batch)


def _initial_guess(
    robot: Any,
    L0: FloatArray,
    batch: tuple[int, ...],
    guess_com: ArrayLike | None,
    guess_euler: ArrayLike | None,
    predictor: str,
) -> FloatArray:
    n = len(L0)
    euler = (
        np.zeros((n, 3))
        if guess_euler is None
        else _batch_vectors("guess_euler", guess_euler, batch, 3, "rad")
    )
    if guess_com is not None:
        com = _batch_vectors("guess_com", guess_com, batch, 3, "m")
        position = np.asarray(geometry.position_from_com(robot, com, euler), dtype=float)
    else:
        position = np.broadcast_to(workspace_centre(robot), (n, 3)).copy()
    q0 = np.concatenate([position, euler], axis=-1)
    if predictor == "none":
        return q0
    return _straight_cable_pose(robot, L0, q0)


def _continuation(
    eqs: _Equations,
    robot: Any,
    L0: FloatArray,
    q_straight: FloatArray,
    tol: float,
    max_iter: int,
    box: FloatArray,
    step_limit: float,
    stride: int = 8,
) -> tuple[FloatArray, _State, NDArray[np.int64], NDArray[np.int64]]:
    """Warm start along an ordered batch: solve every ``stride``-th pose, then the others."""
    n = len(L0)
    first = np.unique(np.r_[np.arange(0, n, stride), n - 1])
    sub = _Equations(
        robot, eqs.mass[first], None if eqs.applied is None else eqs.applied[first], L0[first]
    )
    q1, _, it1, reason1 = _newton(sub, q_straight[first], tol, max_iter, box, step_limit)
    # Each pose starts from its nearest solved neighbour, shifted by the straight-chord change.
    pos = np.searchsorted(first, np.arange(n))
    lo = first[np.clip(pos - 1, 0, len(first) - 1)]
    hi = first[np.clip(pos, 0, len(first) - 1)]
    near = np.where(np.arange(n) - lo <= hi - np.arange(n), lo, hi)
    k = np.searchsorted(first, near)
    good = reason1[k] == _CONVERGED
    q0 = np.where(good[:, None], q1[k] + q_straight - q_straight[near], q_straight)
    q0[first] = q1
    q, state, iterations, reason = _newton(eqs, q0, tol, max_iter, box, step_limit)
    iterations[first] += it1
    return q, state, iterations, reason


def _result(
    robot: Any,
    eqs: _Equations,
    q: FloatArray,
    state: _State,
    iterations: NDArray[np.int64],
    reason: NDArray[np.int64],
    batch: tuple[int, ...],
) -> ForwardStaticsResult:
    n, m = eqs.L0.shape
    everyone = np.arange(n)
    residual = eqs.scaled_residual(state.r, everyone)
    K = _stiffness_from_state(state, "rotation")
    sym = 0.5 * (K + np.swapaxes(K, -1, -2))
    # Positive definite relative to the size of the entries (translations and rotations mixed).
    d = np.sqrt(np.abs(np.einsum("kii->ki", sym)))
    d = np.maximum(d, 1e-12 * np.max(d, axis=-1, keepdims=True))
    d = np.where(d > 0, d, 1.0)
    finite = np.logical_and.reduce(np.isfinite(sym).reshape(len(sym), 36), axis=-1)
    with np.errstate(all="ignore"):
        scaled = np.where(finite[:, None, None], sym / (d[:, :, None] * d[:, None, :]), 0.0)
    stable = finite & (np.linalg.eigvalsh(scaled)[:, 0] > -1e-9)
    tA, tB = state.tension_A, state.tension_B
    EA = np.asarray(robot.EA, dtype=float)
    names = np.array(REASONS)

    def shape(a: NDArray[Any], *tail: int) -> NDArray[Any]:
        return a.reshape((*batch, *tail))

    # Report the Euler angles in their principal range (b in [-pi/2, pi/2], a, c in (-pi, pi]).
    euler = q[:, 3:]
    inside = (np.abs(euler) < [np.pi, 0.5 * np.pi - 1e-6, np.pi]) | (euler == np.pi)
    if np.count_nonzero(inside) < inside.size:
        R = core_geometry.rotation_from_euler_batch(np.ascontiguousarray(euler))
        euler = core_geometry.euler_from_rotation_batch(R)
    return ForwardStaticsResult(
        position=shape(q[:, :3], 3),
        euler=shape(euler, 3),
        com=shape(state.com, 3),
        converged=shape(reason == _CONVERGED),
        reason=shape(names[reason]),
        iterations=shape(iterations),
        residual=shape(residual),
        force_residual=shape(np.linalg.norm(state.r[:, :3], axis=-1)),
        moment_residual=shape(np.linalg.norm(state.r[:, 3:], axis=-1)),
        H=shape(state.H, m),
        V=shape(state.V, m),
        tension_A=shape(tA, m),
        tension_B=shape(tB, m),
        strain=shape(np.maximum(tA, tB) / EA, m),
        within_limits=shape(robot.within_limits(tA, tB), m),
        stiffness=shape(K, 6, 6),
        stable=shape(stable),
        L0=shape(eqs.L0, m),
        mass=shape(eqs.mass),
    )


def _stiffness_from_state(state: _State, coordinates: str) -> FloatArray:
    K = -state.J
    if coordinates == "euler":
        return K
    # d(euler) = E^-1 dphi for a small rotation dphi about the world axes.
    Einv = np.linalg.inv(state.E)
    out = K.copy()
    out[:, :, 3:] = K[:, :, 3:] @ Einv
    return out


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
    L0_flat = np.broadcast_to(L0_arr, (*batch, m)).reshape(n, m)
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
    # cables solved to the model's own tolerance: the stiffness is their compliance's inverse
    eqs = _Equations(robot, mass_flat, applied_flat, L0_flat, cable_tol=1e-10)
    state = eqs.evaluate(q, np.arange(n))
    if not np.all(state.cables_ok):
        bad = int(np.flatnonzero(~state.cables_ok)[0])
        raise ValueError(
            f"the elastic-catenary forward problem of a cable did not converge at pose {bad} "
            f"(position {q[bad, :3].tolist()}, euler {q[bad, 3:].tolist()})"
        )
    return _stiffness_from_state(state, coordinates).reshape((*batch, 6, 6))
