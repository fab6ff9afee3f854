"""What every study shares: the models compared, one evaluation of them, long-form tables.

For each commanded centre of mass X_t (and total mass) a study

1. runs the inverse kinematics with the simplified static analysis (paper ref. [13], eq. 20
   and 23) and every cable model; the reference unstrained lengths L0_ref are those of the
   elastic catenary for the simplified analysis' H, as in the paper;
2. runs the inverse kinematics with the exact static analysis (elastic-catenary cables in
   equilibrium), whose elastic-catenary lengths give the row ``exact``;
3. drives the reference robot (elastic-catenary cables) with each row's lengths through the
   forward statics, from X_t as the initial guess, and records the centre of mass reached.

Per sample and row: dL = max_i |L0_i - L0_ref,i| (eq. 33) [m], dX = |X_reached - X_t| (eq. 34)
[m], nu_max (eq. 35) and eta_max (eq. 36) of that row's inverse kinematics [-].
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import ArrayLike

from cablesag._validation import (
    FloatArray,
    as_float_array,
    require_positive,
    require_shape,
    total_mass,
)

__all__ = [
    "COGIRO_BOX",
    "COGIRO_PLATFORM_MASS",
    "MODELS",
    "PAPER_MODELS",
    "REFERENCE",
    "Evaluation",
    "ProgressCallback",
    "SagView",
    "StudyTable",
    "evaluate",
    "is_cogiro",
    "sagging_pose",
    "study_mass",
    "study_points",
    "table_from_evaluations",
]

#: Rows of every study, in the order of the tables and the legends. ``elastic-catenary`` is the
#: paper's reference (the simplified analysis' H): its dL is 0 by definition and its dX is what
#: the linearisation of eq. 20 costs. ``exact`` is the exact static analysis' elastic catenary.
MODELS: tuple[str, ...] = (
    "massless",
    "elastic",
    "hefty-r1",
    "hefty-r2",
    "hefty-r3",
    "elastic-catenary",
    "exact",
)
#: The four models of the paper's Fig. 3-4 and Table I.
PAPER_MODELS: tuple[str, ...] = ("massless", "elastic", "hefty-r1", "hefty-r2")
REFERENCE = "elastic-catenary"

#: The paper's robot: its platform mass [kg] and the box its study points are given in [m].
COGIRO_PLATFORM_MASS = 91.058
COGIRO_BOX = np.array([[-7.0, -5.0, 0.0], [7.0, 5.0, 5.0]])

#: ``progress(done, total)``: called as a study advances, in units of its own choosing.
ProgressCallback = Callable[[int, int], None]

_CORE_COLUMNS = (
    "model",
    "dL",
    "dX",
    "nu_max",
    "eta_max",
    "x_reached",
    "y_reached",
    "z_reached",
    "fk_residual",
    "fk_iterations",
)


@dataclass(frozen=True)
class Evaluation:
    """Every row's results at a batch of N commanded centres of mass.

    Attributes
    ----------
    com : ndarray, shape (N, 3)
        Commanded centre of mass X_t [m].
    mass : ndarray, shape (N,)
        Total moving mass [kg].
    ok : ndarray of bool, shape (N,)
        Samples where the inverse kinematics was feasible and every forward statics converged.
    reasons : tuple of str
        One text per failed sample or row, saying what failed.
    L0 : dict of ndarray, shape (N, m)
        Unstrained lengths per row [m].
    dL, dX, nu_max, eta_max, residual, iterations : dict of ndarray, shape (N,)
        Per row: eq. 33 [m], eq. 34 [m], eq. 35 [-], eq. 36 [-], the forward statics' residual
        [N, N m] and iteration count.
    reached : dict of ndarray, shape (N, 3)
        Centre of mass reached by the reference robot driven by each row's lengths [m].
    turned : dict of ndarray, shape (N,)
        Angle of the rotation from the commanded orientation to the one reached [rad].
    """

    com: FloatArray
    mass: FloatArray
    ok: np.ndarray
    reasons: tuple[str, ...]
    L0: dict[str, FloatArray]
    dL: dict[str, FloatArray]
    dX: dict[str, FloatArray]
    nu_max: dict[str, FloatArray]
    eta_max: dict[str, FloatArray]
    reached: dict[str, FloatArray]
    residual: dict[str, FloatArray]
    iterations: dict[str, FloatArray]
    turned: dict[str, FloatArray] = field(default_factory=dict)


def _as_batch(arr: Any, n: int, trailing: tuple[int, ...] = ()) -> FloatArray:
    out = np.asarray(arr, dtype=np.float64)
    return np.broadcast_to(out.reshape((-1, *trailing)) if out.size else out, (n, *trailing))


def evaluate(
    robot: Any,
    com: ArrayLike,
    *,
    mass: ArrayLike,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    models: Sequence[str] = MODELS,
    method: str | None = None,
    driven: Any = None,
) -> Evaluation:
    """Evaluate every row at a batch of commanded centres of mass.

    Parameters
    ----------
    robot : Robot
        The robot.
    com : array_like, shape (N, 3) or (3,)
        Commanded centre of mass X_t [m], world frame.
    mass : float or array_like, shape (N,)
        Total moving mass, platform and payload, at the centre of mass [kg].
    euler : array_like, shape (3,)
        Constant orientation, intrinsic X-Y-Z Euler angles [rad].
    models : sequence of str
        Rows to evaluate, among :data:`MODELS`.
    method : str, optional
        Tension distribution method of ``inverse_kinematics``; default the paper's
        ``"polygon"`` when the robot has two more cables than degrees of freedom, else
        ``"qp"``.
    driven : Robot, optional
        The robot the lengths drive (its forward statics is the reality); default ``robot``
        itself. The pulley study drives the robot with pulleys with the lengths computed on
        it without them.

    Returns
    -------
    Evaluation
    """
    from cablesag import forward_statics, geometry, inverse_kinematics

    c = as_float_array("com", com, unit="m")
    require_shape("com", c, (3,), what="x, y, z of the centre of mass")
    c = c.reshape(-1, 3)
    m_arr = total_mass(robot, mass)
    unknown = [name for name in models if name not in MODELS]
    if unknown:
        raise ValueError(f"models must be among {', '.join(map(repr, MODELS))}, got {unknown[0]!r}")
    n = c.shape[0]
    try:
        m_tot = np.array(np.broadcast_to(m_arr, (n,)))
    except ValueError as exc:
        raise ValueError(
            f"mass must be a scalar or have shape ({n},) [kg], got shape {m_arr.shape}"
        ) from exc
    eul = as_float_array("euler", euler, unit="rad")
    # The studies go where the simplified models fail on purpose: no validity warnings.
    if method is None:
        method = "polygon" if robot.m == getattr(robot, "dof", 6) + 2 else "qp"
    quiet = {"nu_warn": math.inf, "eta_warn": math.inf, "method": method}

    simplified = inverse_kinematics(robot, com=c, euler=eul, mass=m_tot, model="all", **quiet)
    results: dict[str, Any] = {name: simplified[name] for name in models if name != "exact"}
    if REFERENCE not in results:
        results[REFERENCE] = simplified[REFERENCE]
    if "exact" in models:
        exact = inverse_kinematics(
            robot, com=c, euler=eul, mass=m_tot, model=REFERENCE, analysis="exact", **quiet
        )
        results["exact"] = exact
    ref_L0 = _as_batch(results[REFERENCE].L0, n, (robot.m,))

    ok = np.ones(n, dtype=bool)
    reasons: list[str] = []
    # A sample counts only when every row's inverse kinematics succeeded (the massless and
    # elastic rows come from the massless analysis, the others from the simplified or exact).
    for name, res in results.items():
        feasible = _as_batch(res.feasible, n).astype(bool)
        feasible &= np.all(np.isfinite(_as_batch(res.L0, n, (robot.m,))), axis=-1)
        why = np.broadcast_to(np.asarray(getattr(res, "reason", ""), dtype=str), (n,))
        for k in np.flatnonzero(ok & ~feasible):
            reasons.append(
                f"com {_fmt(c[k])}, {m_tot[k]:g} kg: inverse kinematics for {name} "
                f"({res.analysis} analysis) not wrench-feasible or failed: {why[k] or '?'}"
            )
        ok &= feasible

    out: dict[str, dict[str, FloatArray]] = {
        key: {}
        for key in ("L0", "dL", "dX", "nu_max", "eta_max", "reached", "res", "it", "turned")
    }
    idx = np.flatnonzero(ok)
    reality = robot if driven is None else driven
    commanded = geometry.rotation_from_euler(np.broadcast_to(eul, (n, 3)))
    for name in models:
        res = results[name]
        L0 = _as_batch(res.L0, n, (robot.m,))
        out["L0"][name] = np.array(L0)
        out["dL"][name] = np.max(np.abs(L0 - ref_L0), axis=-1)
        out["nu_max"][name] = np.array(_as_batch(res.nu_max, n))
        out["eta_max"][name] = np.array(_as_batch(res.eta_max, n))
        reached = np.zeros((n, 3))
        turned = np.zeros(n)
        residual = np.zeros(n)
        iterations = np.zeros(n)
        if idx.size:
            fk = forward_statics(reality, L0[idx], mass=m_tot[idx], guess_com=c[idx])
            why = np.broadcast_to(np.asarray(fk.reason, dtype=str), (idx.size,))
            converged = _as_batch(fk.converged, idx.size).astype(bool)
            reached[idx] = _as_batch(fk.com, idx.size, (3,))
            R = geometry.rotation_from_euler(_as_batch(fk.euler, idx.size, (3,)))
            # |R - C|_F = 2 sqrt(2) sin(angle / 2), without arccos' loss near 0
            apart = np.linalg.norm(R - commanded[idx], axis=(-2, -1)) / (2.0 * math.sqrt(2.0))
            turned[idx] = 2.0 * np.arcsin(np.clip(apart, 0.0, 1.0))
            residual[idx] = _as_batch(fk.residual, idx.size)
            iterations[idx] = _as_batch(fk.iterations, idx.size)
            for j in np.flatnonzero(~converged):
                k = idx[j]
                reasons.append(
                    f"com {_fmt(c[k])}: forward statics with the {name} lengths did not "
                    f"converge (residual {residual[k]:.3g}: {why[j]})"
                )
                ok[k] = False
        out["reached"][name] = reached
        out["turned"][name] = turned
        out["dX"][name] = np.linalg.norm(reached - c, axis=-1)
        out["res"][name] = residual
        out["it"][name] = iterations
    return Evaluation(
        com=c,
        mass=m_tot,
        ok=ok,
        reasons=tuple(reasons),
        L0=out["L0"],
        dL=out["dL"],
        dX=out["dX"],
        nu_max=out["nu_max"],
        eta_max=out["eta_max"],
        reached=out["reached"],
        turned=out["turned"],
        residual=out["res"],
        iterations=out["it"],
    )


def is_cogiro(robot: Any) -> bool:
    """Whether the robot is the paper's (its study points apply without mapping)."""
    return str(getattr(robot, "name", "")).strip().lower() == "cogiro"


def study_points(robot: Any, points: ArrayLike) -> np.ndarray:
    """Map points given in CoGiRo's frame to ``robot`` (identity for CoGiRo) [m]."""
    p = np.asarray(points, dtype=np.float64)
    if is_cogiro(robot):
        return p.copy()
    lo, hi = np.asarray(robot.bounds, dtype=np.float64)
    frac = (p - COGIRO_BOX[0]) / (COGIRO_BOX[1] - COGIRO_BOX[0])
    return lo + frac * (hi - lo)


def study_mass(robot: Any, mass: float) -> float:
    """A mass of the paper's studies [kg], scaled to ``robot`` by the platform masses."""
    if is_cogiro(robot):
        return float(mass)
    return float(mass) * float(robot.mass) / COGIRO_PLATFORM_MASS


def _fmt(p: FloatArray) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in p) + ") m"


@dataclass(frozen=True)
class StudyTable:
    """A study's results in long form: one row per sample and model.

    Attributes
    ----------
    name : str
        The study (``"trajectory"``, ``"payload"``, ``"poses"``).
    variables : tuple of str
        The study's own columns, first in the CSV (e.g. ``("t", "x", "y", "z")``).
    columns : dict of ndarray
        Every column, each of the same length; ``model`` holds str.
    failures : tuple of str
        Samples left out of the table and why (infeasible pose, forward statics not converged).
    settings : dict
        What the study was run with (robot, mass, path, ...), for the report.
    """

    name: str
    variables: tuple[str, ...]
    columns: dict[str, np.ndarray]
    failures: tuple[str, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def models(self) -> tuple[str, ...]:
        """Models present, in the order of :data:`MODELS`."""
        present = set(self.columns["model"].tolist())
        return tuple(m for m in MODELS if m in present)

    def __len__(self) -> int:
        return int(self.columns["model"].shape[0])

    def column(self, name: str, model: str | None = None) -> np.ndarray:
        """A column, for all rows or for one model's rows (in sample order)."""
        col = self.columns[name]
        if model is None:
            return col
        return col[self.columns["model"] == model]

    def to_csv(self, path: str | Path) -> Path:
        """Write the table as CSV (atomically: a temporary file renamed into place)."""
        from cablesag.output import atomic_path

        path = Path(path)
        self._check_finite()
        with atomic_path(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as fh:
            self.write_csv(fh)
        return path

    def write_csv(self, fh: IO[str]) -> None:
        """Write the table as CSV to an open text file, refusing any non-finite number."""
        self._check_finite()
        names = list(self.columns)
        writer = csv.writer(fh)
        writer.writerow(names)
        for i in range(len(self)):
            writer.writerow([_cell(self.columns[name][i]) for name in names])

    def _check_finite(self) -> None:
        for name, col in self.columns.items():
            if col.dtype.kind == "f" and not np.all(np.isfinite(col)):
                bad = int(np.flatnonzero(~np.isfinite(col))[0])
                raise ValueError(
                    f"column {name!r} of the {self.name} table must be finite, got "
                    f"{col[bad]!r} at row {bad}"
                )


def _cell(value: Any) -> str:
    if isinstance(value, str | np.str_):
        return str(value)
    if isinstance(value, np.integer | int):
        return str(int(value))
    if isinstance(value, np.bool_ | bool):
        return str(bool(value)).lower()
    return repr(float(value))


def table_from_evaluations(
    name: str,
    variables: Mapping[str, Sequence[Any] | np.ndarray],
    evaluations: Sequence[tuple[Evaluation, np.ndarray]],
    *,
    failures: Sequence[str] = (),
    settings: Mapping[str, Any] | None = None,
) -> StudyTable:
    """Assemble the long-form table of a study.

    Parameters
    ----------
    name : str
        The study.
    variables : mapping of str to sequence, each of length S
        The study's own columns, one value per sample.
    evaluations : sequence of (Evaluation, ndarray of int)
        Each evaluation with the indices of the samples (into ``variables``) it covers, in the
        order of its batch.
    failures : sequence of str
        Extra failure texts to keep.
    settings : mapping
        What the study was run with.

    Returns
    -------
    StudyTable
        Samples where any row failed are left out and their reasons kept in ``failures``.
    """
    var: dict[str, np.ndarray] = {k: np.asarray(v) for k, v in variables.items()}
    rows: dict[str, list[Any]] = {k: [] for k in (*var, *_CORE_COLUMNS)}
    fails = list(failures)
    for ev, index in evaluations:
        fails.extend(ev.reasons)
        models = [m for m in MODELS if m in ev.dX]
        for j, s in enumerate(np.asarray(index, dtype=int)):
            if not ev.ok[j]:
                continue
            for model in models:
                for k, col in var.items():
                    rows[k].append(col[s])
                rows["model"].append(model)
                rows["dL"].append(ev.dL[model][j])
                rows["dX"].append(ev.dX[model][j])
                rows["nu_max"].append(ev.nu_max[model][j])
                rows["eta_max"].append(ev.eta_max[model][j])
                for axis, name_r in enumerate(("x_reached", "y_reached", "z_reached")):
                    rows[name_r].append(ev.reached[model][j, axis])
                rows["fk_residual"].append(ev.residual[model][j])
                rows["fk_iterations"].append(int(ev.iterations[model][j]))
    columns: dict[str, np.ndarray] = {}
    for k, v in rows.items():
        if k == "model":
            columns[k] = np.asarray(v, dtype=str)
        elif k == "fk_iterations":
            columns[k] = np.asarray(v, dtype=int)
        elif k in var and var[k].dtype.kind not in "fiu":
            columns[k] = np.asarray(v)
        else:
            columns[k] = np.asarray(v, dtype=np.float64)
    return StudyTable(
        name=name,
        variables=tuple(var),
        columns=columns,
        failures=tuple(fails),
        settings=dict(settings or {}),
    )


@dataclass(frozen=True)
class SagView:
    """The robot at one pose with its cables' sagging profiles, for drawing.

    Attributes
    ----------
    position : ndarray, shape (3,)
        Platform origin [m].
    euler : ndarray, shape (3,)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    profiles : ndarray, shape (m, n, 3)
        Points along each cable from A_i to B_i, world frame [m], with the sag (the distance
        below the chord) multiplied by ``sag_scale``.
    sag : ndarray, shape (m,)
        Each cable's true largest sag below its chord [m].
    max_sag : float
        The largest of them [m].
    sag_scale : float
        Exaggeration applied to the drawn sag [-].
    """

    position: FloatArray
    euler: FloatArray
    profiles: FloatArray
    sag: FloatArray
    max_sag: float
    sag_scale: float


def sagging_pose(
    robot: Any,
    com: ArrayLike,
    *,
    mass: float,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    sag_scale: float = 1.0,
    n: int = 60,
) -> SagView:
    """Elastic-catenary profiles of every cable at one pose, from the exact static analysis.

    Parameters
    ----------
    robot : Robot
        The robot.
    com : array_like, shape (3,)
        Centre of mass [m].
    mass : float
        Total moving mass [kg].
    euler : array_like, shape (3,)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    sag_scale : float
        Exaggeration of the drawn sag [-], > 0 (1: true scale).
    n : int
        Points per cable.

    Returns
    -------
    SagView
    """
    from cablesag import geometry, inverse_kinematics
    from cablesag.kinematics.inverse import cable_profiles

    c = as_float_array("com", com, unit="m")
    if c.shape != (3,):
        raise ValueError(f"com must have shape (3,) [m], got shape {c.shape}")
    scale = float(require_positive("sag_scale", as_float_array("sag_scale", sag_scale)))
    eul = as_float_array("euler", euler, unit="rad")
    ik = inverse_kinematics(
        robot,
        com=c,
        euler=eul,
        mass=mass,
        model=REFERENCE,
        analysis="exact",
        method="polygon" if robot.m == getattr(robot, "dof", 6) + 2 else "qp",
        nu_warn=math.inf,
        eta_warn=math.inf,
    )
    if not bool(ik.feasible):
        raise ValueError(
            f"com {_fmt(c)} with mass {mass:g} kg is not feasible with the exact analysis: "
            f"{ik.reason}"
        )
    position = geometry.position_from_com(robot, c, eul)
    profiles = cable_profiles(robot, ik, n=n, sag_scale=scale)
    # The true sag: the drawn distance below each free chord (from its exit point), unscaled.
    start, end = profiles[:, :1], profiles[:, -1:]
    along = np.linalg.norm((profiles - start)[..., :2], axis=-1)
    along /= np.linalg.norm((end - start)[..., :2], axis=-1)
    below = start[..., 2] + along * (end - start)[..., 2] - profiles[..., 2]
    sag = np.max(below, axis=-1) / scale
    return SagView(
        position=np.asarray(position),
        euler=np.asarray(eul),
        profiles=profiles,
        sag=sag,
        max_sag=float(np.max(sag)),
        sag_scale=scale,
    )
