"""Calibration: the robot parameters that make forward statics reproduce measured poses.

For measured states j (commanded unstrained lengths L0_j, moving mass m_j, measured centre of
mass X_j and, where measured, orientation), find the parameters theta (EA, w, mass,
centre-of-mass offset, length offsets, anchors) minimising

    sum_j rho(|X(theta; L0_j, m_j) - X_j|^2 / scale^2)

with X(theta; ...) the centre of mass where the platform settles on elastic-catenary cables
(:func:`cablesag.forward_statics`) and rho a robust loss (scipy's names). The Jacobian comes
from implicit differentiation of the equilibrium, dq/dtheta = K^-1 dF/dtheta
(:mod:`cablesag.calibration.sensitivities`), from the same forward solution as the residual:
one batched forward-statics call per evaluation, warm-started from the previous one.

Uncertainty, outliers and cross-validation are described in docs/calibration.md.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from cablesag import geometry
from cablesag._validation import FloatArray, as_float_array, check_choice, require_positive
from cablesag.calibration.parameters import ParameterSet, parse_parameters, unit_of
from cablesag.calibration.sensitivities import (
    cable_force_sensitivities,
    cable_world_stiffness,
    rotation_log_jacobian,
)
from cablesag.kinematics.forward import forward_statics

__all__ = [
    "LOSSES",
    "CalibrationResult",
    "CalibrationWarning",
    "Sensitivity",
    "calibrate",
    "sensitivity",
]

#: Robust losses, as ``scipy.optimize.least_squares`` names them.
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")

#: A scaled parameter combination whose normalised singular value is below this is reported
#: as not separable by the data (its variance is inflated by more than 1/0.05^2 = 400).
SEPARABLE_MIN = 0.05
#: Pairs of parameters correlated beyond this are reported too.
CORRELATION_MAX = 0.95
#: Consistency factor of the median absolute deviation for a normal distribution.
_MAD_NORMAL = 1.4826

_EZ = np.array([0.0, 0.0, 1.0])


class CalibrationWarning(UserWarning):
    """The data cannot separate some parameters, or the calibration did not fully succeed."""


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """The identified parameters, their uncertainty, and how well the model fits.

    Shapes: N measurements, m cables, P identified scalars (``labels``).

    Attributes
    ----------
    robot : Robot
        The calibrated robot (EA, w, anchors, centre of mass and platform mass identified;
        length offsets are not part of a robot: see ``values["length_offset"]``).
    values : dict
        Each parameter name given in ``params`` -> its value: a float for ``EA``, ``w``,
        ``mass`` [N, N/m, kg], arrays (m,) for ``EA_per_cable`` [N], ``length_offset`` [m],
        (3,) for ``com_offset`` [m], (m, 3) for ``anchors`` [m]. Entries not selected keep the
        robot's value.
    std : dict
        Standard errors in the same shapes and units (0 for entries not identified).
    identified : dict
        True, or a bool array of the parameter's shape marking the identified entries.
    labels : tuple of str
        The identified scalars in order, e.g. ``("EA", "anchors[3].z")``.
    estimate, start, std_vector : ndarray, shape (P,)
        Their values after and before the calibration, and their standard errors.
    covariance, correlation : ndarray, shape (P, P)
        Covariance [units of the labels] and correlation [-] of the estimate.
    singular_values : ndarray, shape (P,)
        Singular values of the Jacobian of the residuals [m] with respect to the scaled
        parameters (relative change for EA, w, mass; lengths in 1 % of the robot size).
    inseparable : tuple of str
        One text per parameter combination or pair the data cannot separate (also issued as
        a `CalibrationWarning`).
    residuals, residuals_before : ndarray, shape (N, 3)
        Predicted minus measured centre of mass, after and before the calibration [m].
    orientation_residuals : ndarray, shape (N, 3) or None
        Rotation vector of R_predicted R_measured^T [rad] (NaN rows: orientation not
        measured); None when no orientation was given.
    outliers : ndarray of bool, shape (N,)
        Measurements whose largest residual component exceeds ``outlier_limit``.
    outlier_limit : float
        ``outlier_threshold`` x ``robust_sigma`` [m].
    robust_sigma : float
        1.4826 x the median absolute deviation of all residual components [m].
    sigma : float
        Residual standard deviation behind ``std`` (Huber's estimate for the loss) [m].
    rms, rms_before : float
        RMS of |residual| over the measurements that are not outliers, after and before the
        calibration [m].
    cv_rms : float or None
        The same for the leave-one-group-out predictions [m]; None when cross-validation did
        not run (``cross_validate=False``, one group, or too few residuals without a group:
        said in ``message``).
    cv_residuals : ndarray, shape (N, 3) or None
        Prediction error of each measurement by the calibration without its group [m].
    groups : ndarray, shape (N,)
        Group label of each measurement (measurements of one pose form one group).
    com : ndarray, shape (N, 3)
        Centre of mass predicted with the calibrated parameters [m].
    converged : ndarray of bool, shape (N,)
        Forward statics converged at each measurement with the calibrated parameters.
    success : bool
        The least-squares solver converged and every forward statics did.
    message : str
        How the solver ended.
    nfev : int
        Residual evaluations (one batched forward statics each).
    loss, scale
        The loss and its scale [m].
    """

    robot: Any
    values: dict[str, Any]
    std: dict[str, Any]
    identified: dict[str, Any]
    labels: tuple[str, ...]
    estimate: FloatArray
    start: FloatArray
    std_vector: FloatArray
    covariance: FloatArray
    correlation: FloatArray
    singular_values: FloatArray
    inseparable: tuple[str, ...]
    residuals: FloatArray
    residuals_before: FloatArray
    orientation_residuals: FloatArray | None
    outliers: NDArray[np.bool_]
    outlier_limit: float
    robust_sigma: float
    sigma: float
    rms: float
    rms_before: float
    cv_rms: float | None
    cv_residuals: FloatArray | None
    groups: NDArray[Any]
    com: FloatArray
    converged: NDArray[np.bool_]
    success: bool
    message: str
    nfev: int
    loss: str
    scale: float

    def parameter_rows(self) -> list[tuple[str, float, float, str]]:
        """(label, value, standard error, unit) of every identified scalar."""
        return [
            (label, float(v), float(s), unit_of(label))
            for label, v, s in zip(self.labels, self.estimate, self.std_vector, strict=True)
        ]

    def summary(self) -> str:
        """A few lines of text: parameters, fit, outliers and what cannot be separated."""
        lines = [f"calibration ({self.loss} loss, scale {self.scale:g} m): {self.message}"]
        for label, v, s, unit in self.parameter_rows():
            lines.append(f"  {label} = {v:.6g} +/- {s:.2g} [{unit}]")
        lines.append(
            f"  RMS error {1e3 * self.rms_before:.2f} mm before, {1e3 * self.rms:.2f} mm after"
            + (f", {1e3 * self.cv_rms:.2f} mm cross-validated" if self.cv_rms is not None else "")
            + " (outliers excluded)"
        )
        bad = np.flatnonzero(self.outliers)
        if bad.size:
            lines.append(
                f"  outliers (largest residual component > {1e3 * self.outlier_limit:.2f} mm): "
                + ", ".join(
                    f"#{i} ({self.groups[i]}, {np.max(np.abs(self.residuals[i])):.3g} m)"
                    for i in bad
                )
            )
        lines.extend(f"  cannot separate: {text}" for text in self.inseparable)
        return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Robust losses: rho'(z) and rho''(z), z = (r / scale)^2, as scipy defines rho


def _loss_derivatives(loss: str, z: FloatArray) -> tuple[FloatArray, FloatArray]:
    if loss == "linear":
        return np.ones_like(z), np.zeros_like(z)
    if loss == "soft_l1":
        t = 1.0 + z
        return t**-0.5, -0.5 * t**-1.5
    if loss == "huber":
        big = z > 1.0
        zs = np.where(big, z, 1.0)
        return np.where(big, zs**-0.5, 1.0), np.where(big, -0.5 * zs**-1.5, 0.0)
    if loss == "cauchy":
        t = 1.0 + z
        return 1.0 / t, -1.0 / (t * t)
    t = 1.0 + z * z  # arctan
    return 1.0 / t, -2.0 * z / (t * t)


# ---------------------------------------------------------------------------------------------
# The model: forward statics of the measured states at given parameters


@dataclass
class _Solution:
    rows: NDArray[np.intp]
    robot: Any
    mass: FloatArray
    L0: FloatArray
    fk: Any
    r: FloatArray  # (n, 6) residuals: centre of mass [m], orientation x platform size [m]


class _Problem:
    """Residuals and their Jacobian for a subset of the measurements (``rows``)."""

    def __init__(
        self,
        pset: ParameterSet,
        L0: FloatArray,
        measured_com: FloatArray,
        measured_euler: FloatArray | None,
        guess_com: FloatArray | None,
    ) -> None:
        self.pset = pset
        self.L0 = L0
        self.measured_com = measured_com
        n = len(L0)
        self.has_orientation = (
            np.zeros(n, dtype=bool)
            if measured_euler is None
            else np.all(np.isfinite(measured_euler), axis=-1)
        )
        self.R_measured = (
            None
            if measured_euler is None
            else geometry.rotation_from_euler(
                np.where(np.isfinite(measured_euler), measured_euler, 0)
            )
        )
        self.guess_com = guess_com
        self.warm_com: FloatArray | None = None
        self.warm_euler = np.zeros((n, 3))
        robot = pset.robot
        self.length = (
            float(
                np.max(
                    np.linalg.norm(np.asarray(robot.attachments) - np.asarray(robot.com), axis=-1)
                )
            )
            or 1.0
        )
        self._cache: tuple[bytes, bytes, _Solution] | None = None
        self.nfev = 0

    def used(self, rows: NDArray[np.intp]) -> NDArray[np.bool_]:
        """(n, 6) mask of the residual components that exist for these rows."""
        out = np.ones((len(rows), 6), dtype=bool)
        out[:, 3:] = self.has_orientation[rows, None]
        return out

    def solve(self, theta: FloatArray, rows: NDArray[np.intp]) -> _Solution:
        key = (theta.tobytes(), rows.tobytes())
        if self._cache is not None and self._cache[:2] == key:
            return self._cache[2]
        self.nfev += 1
        robot, mass_all, offset = self.pset.apply(theta)
        mass = mass_all[rows]
        L0 = self.L0[rows] + offset
        bad = ~(L0 > 0)
        if bad.any():
            j, i = (int(k) for k in np.argwhere(bad)[0])
            raise ValueError(
                f"length_offset[{i}] = {offset[i]!r} m makes the unstrained length of cable {i} "
                f"at measurement {int(rows[j])} non-positive ({L0[j, i]!r} m)"
            )
        fk = None
        if self.warm_com is not None:
            fk = forward_statics(
                robot,
                L0,
                mass=mass,
                guess_com=self.warm_com[rows],
                guess_euler=self.warm_euler[rows],
                predictor="none",
            )
        if fk is None or not fk.success:
            cold = forward_statics(
                robot,
                L0,
                mass=mass,
                guess_com=None if self.guess_com is None else self.guess_com[rows],
            )
            fk = cold if fk is None else _merge(fk, cold)
        r = np.zeros((len(rows), 6))
        r[:, :3] = fk.com - self.measured_com[rows]
        if self.R_measured is not None:
            R = geometry.rotation_from_euler(fk.euler)
            err = R @ np.swapaxes(self.R_measured[rows], -1, -2)
            vec = Rotation.from_matrix(err).as_rotvec()
            r[:, 3:] = np.where(self.has_orientation[rows, None], vec * self.length, 0.0)
        sol = _Solution(rows=rows, robot=robot, mass=mass, L0=L0, fk=fk, r=r)
        self._cache = (*key, sol)
        return sol

    def accept(self, sol: _Solution) -> None:
        """Start the next forward statics from this solution (an accepted iterate's): a
        rejected trial's poses may be far, or another equilibrium."""
        if self.warm_com is None:
            self.warm_com = np.zeros((len(self.L0), 3))
        ok = np.asarray(sol.fk.converged)
        self.warm_com[sol.rows[ok]] = sol.fk.com[ok]
        self.warm_euler[sol.rows[ok]] = sol.fk.euler[ok]

    def residual(self, theta: FloatArray, rows: NDArray[np.intp]) -> FloatArray:
        sol = self.solve(theta, rows)
        return sol.r[self.used(rows)]

    def jacobian(self, theta: FloatArray, rows: NDArray[np.intp]) -> FloatArray:
        """d(residual)/d(theta) in physical units, shape (n_residuals, P)."""
        sol = self.solve(theta, rows)
        self.accept(sol)  # least_squares asks for the Jacobian at accepted points only
        d = _pose_derivatives(self.pset, sol)  # (n, 6, P)
        if self.R_measured is not None:
            d[:, 3:] = rotation_log_jacobian(sol.r[:, 3:] / self.length) @ d[:, 3:]
            d[:, 3:] *= self.length
        return d[self.used(rows)]


def _merge(warm: Any, cold: Any) -> Any:
    """The warm-started solves where they converged, the cold ones elsewhere."""
    keep = np.asarray(warm.converged) | ~np.asarray(cold.converged)
    out = {}
    for f in fields(warm):
        a, b = getattr(warm, f.name), getattr(cold, f.name)
        shape = (len(keep),) + (1,) * (np.ndim(a) - 1)
        out[f.name] = np.where(keep.reshape(shape), a, b)
    return replace(warm, **out)


def _pose_derivatives(pset: ParameterSet, sol: _Solution) -> FloatArray:
    """d(centre of mass, small rotation)/d(theta) at a solution, shape (n, 6, P).

    Implicit differentiation of the equilibrium F(q, theta) = 0: dq/dtheta = K^-1 dF/dtheta,
    K the platform stiffness in translation and small rotation about the world axes
    (``ForwardStaticsResult.stiffness``); the centre of mass p + R c moves by
    dp + dphi x R c (+ R dc for a centre-of-mass offset).
    """
    fk, robot = sol.fk, sol.robot
    n, m = sol.L0.shape
    g = geometry.cable_geometry(robot, fk.position, fk.euler)
    EA = np.broadcast_to(np.asarray(robot.EA, dtype=float), (n, m))
    w = np.broadcast_to(np.asarray(robot.w, dtype=float), (n, m))
    H, V = np.asarray(fk.H), np.asarray(fk.V)
    sens = cable_force_sensitivities(H, V, sol.L0, EA, w)
    Rc = np.einsum("nij,j->ni", g.R, np.asarray(robot.com))
    gravity = float(robot.gravity)
    entries = pset.entries
    P = len(entries)
    F = np.zeros((n, 6, P))  # dF/dtheta at the fixed pose
    extra = np.zeros((n, 3, P))  # direct change of the centre of mass (com_offset)
    K_cable = None

    def cable_column(dH: FloatArray, dV: FloatArray) -> FloatArray:
        df = -(dH[..., None] * g.h + dV[..., None] * _EZ)  # (n, m, 3)
        return np.concatenate([df.sum(axis=1), np.cross(g.Rb, df).sum(axis=1)], axis=-1)

    for k, e in enumerate(entries):
        if e.name in ("EA", "EA_per_cable", "w", "length_offset"):
            if e.name in ("EA", "EA_per_cable"):
                dH, dV = sens.dH_dEA, sens.dV_dEA
            elif e.name == "w":
                dH, dV = sens.dH_dw, sens.dV_dw
            else:
                dH, dV = sens.dH_dL0, sens.dV_dL0
            if e.index:
                pick = np.zeros(m)
                pick[e.index[0]] = 1.0
                dH, dV = dH * pick, dV * pick
            F[:, :, k] = cable_column(dH, dV)
        elif e.name == "anchors":
            if K_cable is None:
                K_cable = cable_world_stiffness(sens, H, g.h, g.x_b, g.L)
            i, c = e.index
            df = K_cable[:, i, :, c]  # df_i/dA_i,c = K_i e_c
            F[:, :3, k] = df
            F[:, 3:, k] = np.cross(g.Rb[:, i], df)
        elif e.name == "mass":
            f = np.array([0.0, 0.0, -gravity])
            F[:, :3, k] = f
            F[:, 3:, k] = np.cross(Rc, f)
        else:  # com_offset, platform frame
            Rek = g.R[:, :, e.index[0]]
            weight = np.zeros((n, 3))
            weight[:, 2] = -sol.mass * gravity
            F[:, 3:, k] = np.cross(Rek, weight)
            extra[:, :, k] = Rek
    dq = np.linalg.solve(np.asarray(fk.stiffness), F)  # (n, 6, P)
    out = np.empty_like(dq)
    # d(R c) = dphi x R c
    out[:, :3] = dq[:, :3] + np.cross(dq[:, 3:], Rc[:, None, :], axisa=1, axisb=2, axisc=1) + extra
    out[:, 3:] = dq[:, 3:]
    return out


@dataclass(frozen=True, eq=False)
class Sensitivity:
    """Where the platform settles and how that moves with each parameter.

    Attributes
    ----------
    labels : tuple of str
        The parameters, one per scalar (e.g. ``"EA"``, ``"anchors[3].z"``).
    com : ndarray, shape (N, 3)
        Centre of mass at the equilibrium [m].
    euler : ndarray, shape (N, 3)
        Euler angles there [rad].
    dcom : ndarray, shape (N, 3, P)
        d(centre of mass)/d(parameter) [m per unit of the parameter].
    drotation : ndarray, shape (N, 3, P)
        Small rotation of the platform about the world axes per unit of the parameter [rad].
    converged : ndarray of bool, shape (N,)
        Forward statics converged.
    """

    labels: tuple[str, ...]
    com: FloatArray
    euler: FloatArray
    dcom: FloatArray
    drotation: FloatArray
    converged: NDArray[np.bool_]


def sensitivity(
    robot: Any,
    *,
    L0: ArrayLike,
    mass: ArrayLike,
    params: Iterable[str] | str = ("EA",),
    guess_com: ArrayLike | None = None,
) -> Sensitivity:
    """Equilibrium of each set of lengths and its derivatives with respect to parameters.

    The derivatives are those :func:`calibrate` uses: implicit differentiation of the
    equilibrium, dq/dp = K^-1 dF/dp (docs/calibration.md), at the robot's own parameters.

    Parameters
    ----------
    robot : Robot
        The robot.
    L0 : array_like, shape (N, m)
        Unstrained lengths [m].
    mass : float or array_like, shape (N,)
        Total moving mass [kg].
    params : sequence of str, or str
        Parameters, as for :func:`calibrate`.
    guess_com : array_like, shape (N, 3), optional
        Initial guess of the centre of mass for forward statics [m].

    Returns
    -------
    Sensitivity
    """
    n_rows = np.shape(L0)[0] if np.ndim(L0) == 2 else 0
    L, _, M, _, G = _check_inputs(robot, L0, np.zeros((n_rows, 3)), mass, None, guess_com)
    pset = parse_parameters(params, robot, M)
    problem = _Problem(pset, L, np.zeros((len(L), 3)), None, G)
    sol = problem.solve(pset.start, np.arange(len(L)))
    d = _pose_derivatives(pset, sol)
    return Sensitivity(
        labels=pset.labels,
        com=np.asarray(sol.fk.com),
        euler=np.asarray(sol.fk.euler),
        dcom=d[:, :3],
        drotation=d[:, 3:],
        converged=np.asarray(sol.fk.converged),
    )


# ---------------------------------------------------------------------------------------------
# Public entry point


def _check_inputs(
    robot: Any,
    L0: ArrayLike,
    measured_com: ArrayLike,
    mass: ArrayLike,
    measured_euler: ArrayLike | None,
    guess_com: ArrayLike | None,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray | None, FloatArray | None]:
    from cablesag.robot import Robot

    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a cablesag.Robot, got {type(robot).__name__}")
    L = require_positive("L0", as_float_array("L0", L0, unit="m"), unit="m")
    if L.ndim != 2 or L.shape[1] != robot.m or len(L) == 0:
        raise ValueError(
            f"L0 must have shape (N, {robot.m}) (N measurements, one length per cable of "
            f"{robot.name!r}), got shape {L.shape}"
        )
    n = len(L)
    X = as_float_array("measured_com", measured_com, unit="m")
    if X.shape != (n, 3):
        raise ValueError(f"measured_com must have shape ({n}, 3) like L0's rows, got {X.shape}")
    M = require_positive("mass", as_float_array("mass", mass, unit="kg"), unit="kg")
    if M.ndim > 1 or (M.ndim == 1 and M.shape != (n,)):
        raise ValueError(f"mass must be a number or have shape ({n},) [kg], got shape {M.shape}")
    M = np.broadcast_to(M, (n,)).astype(float)
    E = None
    if measured_euler is not None:
        E = as_float_array("measured_euler", measured_euler, unit="rad", finite=False)
        if E.shape != (n, 3):
            raise ValueError(f"measured_euler must have shape ({n}, 3), got {E.shape}")
        partial = np.isnan(E).any(axis=-1) & ~np.isnan(E).all(axis=-1)
        if partial.any() or np.isinf(E).any():
            j = int(np.flatnonzero(partial | np.isinf(E).any(axis=-1))[0])
            raise ValueError(
                "measured_euler rows must be three finite angles [rad] or three NaN (not "
                f"measured), got {E[j].tolist()} at measurement {j}"
            )
        if np.isnan(E).all():
            E = None
    G = None
    if guess_com is not None:
        G = as_float_array("guess_com", guess_com, unit="m")
        if G.shape != (n, 3):
            raise ValueError(f"guess_com must have shape ({n}, 3), got {G.shape}")
    return L, X, M, E, G


def calibrate(
    robot: Any,
    *,
    L0: ArrayLike,
    measured_com: ArrayLike,
    mass: ArrayLike,
    params: Iterable[str] | str = ("EA",),
    loss: str = "soft_l1",
    scale: float = 0.01,
    measured_euler: ArrayLike | None = None,
    groups: Sequence[Any] | None = None,
    guess_com: ArrayLike | None = None,
    outlier_threshold: float = 5.0,
    cross_validate: bool = True,
    max_nfev: int = 100,
) -> CalibrationResult:
    """Identify robot parameters from measured equilibrium poses.

    Parameters
    ----------
    robot : Robot
        The nominal robot (start values of the parameters, and everything not identified).
    L0 : array_like, shape (N, m)
        Commanded unstrained cable lengths of each measured state [m], > 0.
    measured_com : array_like, shape (N, 3)
        Measured centre of mass, world frame [m].
    mass : float or array_like, shape (N,)
        Total moving mass of each state [kg], > 0 (replaced by one identified value when
        ``"mass"`` is in ``params``).
    params : sequence of str, or str
        Parameters to identify (``cablesag.calibration.PARAMETER_NAMES``, with subsets such as
        ``"anchors[0,3].z"``; see :mod:`cablesag.calibration.parameters`). A string is split
        at the commas outside brackets.
    loss : {"linear", "soft_l1", "huber", "cauchy", "arctan"}
        Loss of ``scipy.optimize.least_squares``; ``"linear"`` is plain least squares.
    scale : float
        Residual size where a robust loss starts to discount [m], > 0.
    measured_euler : array_like, shape (N, 3), optional
        Measured Euler angles [rad]; a row of NaN where not measured. Orientation errors enter
        the fit as rotation [rad] x the platform size (largest |b_i - c|) [m].
    groups : sequence, shape (N,), optional
        Label of each measurement's group for cross-validation (measurements of one pose
        share its systematic error); default: each measurement alone.
    guess_com : array_like, shape (N, 3), optional
        Initial guess of the centre of mass for the first forward statics (e.g. the
        commanded one); default: forward statics' own.
    outlier_threshold : float
        A measurement is an outlier when a residual component exceeds this many robust
        standard deviations (1.4826 x the median absolute deviation of all components), > 0.
    cross_validate : bool
        Run leave-one-group-out cross-validation (one refit per group).
    max_nfev : int
        Largest number of residual evaluations of the least-squares solver, >= 1.

    Returns
    -------
    CalibrationResult

    Warns
    -----
    CalibrationWarning
        When the data cannot separate some parameters (named), or the fit did not converge.

    Examples
    --------
    >>> import cablesag
    >>> robot = cablesag.load_robot("cogiro")
    >>> true = robot.replace(EA=0.5 * robot.EA)
    >>> com = [(0.0, 0.0, 1.0), (4.0, 0.0, 0.7), (-3.0, 2.0, 0.2), (0.0, 3.5, 0.9)]
    >>> L0 = cablesag.inverse_kinematics(robot, com=com, mass=210.0, model="massless").L0
    >>> measured = cablesag.forward_statics(true, L0, mass=210.0).com
    >>> res = cablesag.calibrate(robot, L0=L0, measured_com=measured, mass=210.0)
    >>> round(res.values["EA"] / robot.EA[0], 6)
    0.5
    """
    L, X, M, E, G = _check_inputs(robot, L0, measured_com, mass, measured_euler, guess_com)
    check_choice("loss", loss, LOSSES)
    if not (isinstance(scale, int | float) and np.isfinite(scale) and scale > 0):
        raise ValueError(f"scale must be a finite number > 0 [m], got {scale!r}")
    if not (
        isinstance(outlier_threshold, int | float)
        and np.isfinite(outlier_threshold)
        and outlier_threshold > 0
    ):
        raise ValueError(
            f"outlier_threshold must be a finite number > 0, got {outlier_threshold!r}"
        )
    if isinstance(max_nfev, bool) or not isinstance(max_nfev, int | np.integer) or max_nfev < 1:
        raise ValueError(f"max_nfev must be an integer >= 1, got {max_nfev!r}")
    n = len(L)
    group_labels = np.asarray(list(range(n)) if groups is None else list(groups), dtype=object)
    if group_labels.shape != (n,):
        raise ValueError(
            f"groups must have one label per measurement ({n}), got {len(group_labels)}"
        )
    pset = parse_parameters(params, robot, M)
    problem = _Problem(pset, L, X, E, G)
    everyone = np.arange(n)

    before = problem.solve(pset.start, everyone)
    problem.accept(before)
    residuals_before = before.r[:, :3].copy()
    u, status, message = _fit(problem, everyone, np.zeros(pset.size), loss, scale, max_nfev)
    theta = pset.theta(u)
    sol = problem.solve(theta, everyone)
    used = problem.used(everyone)
    r = sol.r[used]
    J_u = problem.jacobian(theta, everyone) * pset.scale

    unc = _uncertainty(J_u, r, loss, scale)
    cov = unc.cov_u * np.outer(pset.scale, pset.scale)
    std = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(std, std)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    np.fill_diagonal(corr, 1.0)
    inseparable = _inseparable(J_u, corr, pset.labels)

    # Outliers: a robust scale of every residual component
    comps = sol.r[used]
    robust_sigma = float(_MAD_NORMAL * np.median(np.abs(comps - np.median(comps))))
    limit = float(outlier_threshold * max(robust_sigma, 1e-9))
    largest = np.max(np.where(used, np.abs(sol.r), 0.0), axis=-1)
    outliers = largest > limit

    converged = np.asarray(sol.fk.converged)
    success = status > 0 and bool(converged.all()) and unc.ok
    if not converged.all():
        message += (
            f"; forward statics did not converge at measurements "
            f"{np.flatnonzero(~converged).tolist()} with the calibrated parameters"
        )
    if not unc.ok:
        message += f"; {unc.note}"
    if not before.fk.success:
        message += (
            "; forward statics did not converge with the start parameters at measurements "
            f"{np.flatnonzero(~np.asarray(before.fk.converged)).tolist()} (residuals_before "
            "there are those of its last iterate)"
        )

    cv_res = None
    cv_rms = None
    if cross_validate:
        cv_res, note = _cross_validate(problem, u, group_labels, loss, scale, max_nfev)
        if cv_res is not None:
            cv_rms = _rms(cv_res, ~outliers)
        elif note:
            message += f"; {note}"

    calibrated = _calibrated_robot(robot, pset, theta, std, M)
    orientation = None
    if E is not None:
        orientation = np.where(
            problem.has_orientation[:, None], sol.r[:, 3:] / problem.length, np.nan
        )
    result = CalibrationResult(
        robot=calibrated,
        values=pset.full_values(theta),
        std=pset.std_arrays(std),
        identified=pset.identified(),
        labels=pset.labels,
        estimate=theta,
        start=pset.start.copy(),
        std_vector=std,
        covariance=cov,
        correlation=corr,
        singular_values=unc.singular_values,
        inseparable=tuple(inseparable),
        residuals=sol.r[:, :3].copy(),
        residuals_before=residuals_before,
        orientation_residuals=orientation,
        outliers=outliers,
        outlier_limit=limit,
        robust_sigma=robust_sigma,
        sigma=unc.sigma,
        rms=_rms(sol.r[:, :3], ~outliers),
        rms_before=_rms(residuals_before, ~outliers),
        cv_rms=cv_rms,
        cv_residuals=cv_res,
        groups=group_labels,
        com=np.asarray(sol.fk.com).copy(),
        converged=converged,
        success=success,
        message=message,
        nfev=problem.nfev,
        loss=loss,
        scale=float(scale),
    )
    for text in inseparable:
        warnings.warn(
            f"calibration: the data cannot separate {text}", CalibrationWarning, stacklevel=2
        )
    if not success:
        warnings.warn(f"calibration: {message}", CalibrationWarning, stacklevel=2)
    return result


def _rms(r: FloatArray, keep: NDArray[np.bool_]) -> float:
    if not keep.any():
        return float(np.sqrt(np.mean(np.sum(r * r, axis=-1))))
    return float(np.sqrt(np.mean(np.sum(r[keep] ** 2, axis=-1))))


def _fit(
    problem: _Problem,
    rows: NDArray[np.intp],
    u0: FloatArray,
    loss: str,
    scale: float,
    max_nfev: int,
) -> tuple[FloatArray, int, str]:
    pset = problem.pset
    res = least_squares(
        lambda u: problem.residual(pset.theta(u), rows),
        u0,
        jac=lambda u: problem.jacobian(pset.theta(u), rows) * pset.scale,
        bounds=(pset.lower_bounds(problem.L0[rows].min(axis=0)), np.inf),
        method="trf",
        loss=loss,
        f_scale=scale,
        x_scale=1.0,
        xtol=1e-10,
        ftol=1e-12,
        gtol=1e-10,
        max_nfev=max_nfev,
    )
    return np.asarray(res.x, dtype=float), int(res.status), str(res.message)


@dataclass(frozen=True)
class _Uncertainty:
    cov_u: FloatArray
    sigma: float
    singular_values: FloatArray
    ok: bool
    note: str


def _uncertainty(J: FloatArray, r: FloatArray, loss: str, scale: float) -> _Uncertainty:
    """Covariance of the scaled parameters, Huber's (1981) estimate for an M-estimator.

    cov = k^2 [sum psi^2 / (n - p)] / mean(psi')^2 (J^T J)^-1, k = 1 + (p/n) var(psi') /
    mean(psi')^2, with psi(r) = rho'(z) r and psi'(r) = rho'(z) + 2 z rho''(z), z = (r/scale)^2.
    For the linear loss this is the classical s^2 (J^T J)^-1, s^2 = sum r^2 / (n - p).
    """
    n, p = J.shape
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    tiny = s <= s[0] * 1e-13 if s.size and s[0] > 0 else np.ones_like(s, dtype=bool)
    with np.errstate(divide="ignore"):
        inv_s2 = np.where(tiny, np.inf, 1.0 / np.where(tiny, 1.0, s) ** 2)
    # (J^T J)^-1 = V diag(1/s^2) V^T; an unidentifiable direction makes its entries infinite
    with np.errstate(invalid="ignore"):
        jtj_inv = np.einsum("ki,k,kj->ij", vt, inv_s2, vt)
        inf_rows = (np.abs(vt[tiny]) > 1e-12).any(axis=0) if tiny.any() else np.zeros(p, bool)
    jtj_inv = np.where(np.isnan(jtj_inv), np.inf, jtj_inv)
    if n <= p:
        return _Uncertainty(
            cov_u=np.full((p, p), np.inf),
            sigma=float("inf"),
            singular_values=s,
            ok=False,
            note=f"{n} residuals for {p} parameters: no degree of freedom left to estimate the "
            "residual variance (standard errors infinite)",
        )
    z = (r / scale) ** 2
    d1, d2 = _loss_derivatives(loss, z)
    psi = d1 * r
    dpsi = d1 + 2.0 * z * d2
    mean_dpsi = float(np.mean(dpsi))
    k = 1.0 + (p / n) * float(np.var(dpsi)) / mean_dpsi**2 if mean_dpsi > 0 else 1.0
    s2 = float(np.sum(psi * psi)) / (n - p)
    note = ""
    ok = True
    if mean_dpsi <= 0:
        ok = False
        note = "the robust loss rejects most residuals (mean psi' <= 0): standard errors unknown"
        factor = float("inf")
    else:
        factor = k * k * s2 / mean_dpsi**2
    if inf_rows.any():
        note = "the Jacobian is rank-deficient: some standard errors are infinite"
    cov = factor * jtj_inv
    cov[inf_rows, :] = np.inf
    cov[:, inf_rows] = np.inf
    return _Uncertainty(
        cov_u=cov, sigma=float(np.sqrt(factor)), singular_values=s, ok=ok, note=note
    )


def _inseparable(J: FloatArray, corr: FloatArray, labels: Sequence[str]) -> list[str]:
    """Texts naming the parameter combinations and pairs the data cannot separate."""
    out: list[str] = []
    p = J.shape[1]
    norms = np.linalg.norm(J, axis=0)
    dead = norms <= (norms.max() if norms.size else 0.0) * 1e-12
    for k in np.flatnonzero(dead).tolist():
        out.append(f"{labels[k]} (the measurements do not depend on it)")
    live = np.flatnonzero(~dead)
    if live.size > 1:
        Jn = J[:, live] / norms[live]
        _, s, vt = np.linalg.svd(Jn, full_matrices=False)
        for sv, v in zip(s, vt, strict=True):
            if sv >= SEPARABLE_MIN:
                continue
            big = np.argsort(-np.abs(v))
            terms = [f"{v[j]:+.2f} {labels[live[j]]}" for j in big if abs(v[j]) >= 0.2] or [
                f"{v[big[0]]:+.2f} {labels[live[big[0]]]}"
            ]
            out.append(
                "the combination " + " ".join(terms) + f" (scaled; normalised singular value "
                f"{sv:.2g} < {SEPARABLE_MIN}: only the other directions are determined)"
            )
    for i in range(p):
        for j in range(i + 1, p):
            if abs(corr[i, j]) > CORRELATION_MAX and not (dead[i] or dead[j]):
                out.append(f"{labels[i]} and {labels[j]} (correlation {corr[i, j]:+.3f})")
    return out


def _cross_validate(
    problem: _Problem,
    u: FloatArray,
    groups: NDArray[Any],
    loss: str,
    scale: float,
    max_nfev: int,
) -> tuple[FloatArray | None, str]:
    """Prediction error of each group by a refit on the other groups."""
    n = len(groups)
    labels = list(dict.fromkeys(groups.tolist()))
    if len(labels) < 2:
        return None, "cross-validation needs at least two groups"
    pset = problem.pset
    out = np.zeros((n, 3))
    for label in labels:
        held = np.flatnonzero(groups == label)
        rest = np.flatnonzero(groups != label)
        if int(problem.used(rest).sum()) <= pset.size:
            return None, (
                f"cross-validation skipped: without group {label!r} fewer residuals than "
                f"parameters ({pset.size})"
            )
        u_g, _, _ = _fit(problem, rest, u, loss, scale, max_nfev)
        out[held] = problem.solve(pset.theta(u_g), held).r[:, :3]
    return out, ""


def _calibrated_robot(
    robot: Any, pset: ParameterSet, theta: FloatArray, std: FloatArray, mass: FloatArray
) -> Any:
    calibrated, _, _ = pset.apply(theta)
    values = pset.full_values(theta)
    changes: dict[str, Any] = {}
    if "mass" in values:
        # the identified total mass minus the mass given: an error of the platform's mass
        platform = float(robot.mass) + values["mass"] - float(np.mean(mass))
        if platform > 0:
            changes["mass"] = platform
    text = ", ".join(
        f"{label} = {v:.6g} +/- {s:.2g} [{unit_of(label)}]"
        for label, v, s in zip(pset.labels, theta, std, strict=True)
    )
    note = f"Calibrated from measured poses: {text}."
    changes["description"] = (str(robot.description).rstrip() + "\n" + note).strip()
    return calibrated.replace(**changes)
