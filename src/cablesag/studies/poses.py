"""The poses study (the paper's Table I): model accuracy at 12 static poses, 210 kg.

The paper measured CoGiRo's platform with a laser tracker; we simulate it: each model's
lengths drive the reference robot (elastic-catenary cables) and the centre of mass it reaches
is compared with the commanded one. Table I's measured positions are not available to us
(withheld from our copy of the paper), so the comparison with the experiment is qualitative:
which model is best, and where accuracy degrades.

For another robot the poses are mapped linearly from CoGiRo's frame box to the robot's
``bounds`` and the mass is scaled by the ratio of the platform masses.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cablesag._validation import as_float_array, require_shape, total_mass
from cablesag.studies.common import (
    MODELS,
    PAPER_MODELS,
    ProgressCallback,
    StudyTable,
    evaluate,
    study_mass,
    study_points,
    table_from_evaluations,
)

__all__ = ["PAPER_POSES", "pose_table", "run_poses_study"]

#: Table I: centre of mass (x_c, y_c, z_c) [m] of the poses P1..P12, CoGiRo's base frame.
PAPER_POSES = np.array(
    [
        [0.0, 0.0, 1.0],
        [0.0, -2.0, 1.3],
        [-3.0, 2.0, 0.2],
        [5.0, 3.5, 0.5],
        [4.0, 0.0, 0.7],
        [4.0, -3.6, 1.0],
        [-4.0, 3.0, 0.8],
        [-5.0, 3.0, 1.1],
        [0.0, 3.5, 0.9],
        [2.0, 1.0, 1.0],
        [-1.5, -0.5, 0.8],
        [-2.0, 1.0, 0.6],
    ]
)
MASS = 210.0  # [kg]


def run_poses_study(
    robot: Any,
    *,
    poses: ArrayLike | None = None,
    mass: float | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    models: tuple[str, ...] = MODELS,
    progress: ProgressCallback | None = None,
) -> StudyTable:
    """Accuracy of every model at static poses (Table I).

    Parameters
    ----------
    robot : Robot
        The robot.
    poses : array_like, shape (S, 3), optional
        Commanded centres of mass [m]; default Table I's (mapped for other robots).
    mass : float, optional
        Total moving mass [kg]; default 210 kg for CoGiRo, scaled for other robots.
    euler : array_like, shape (3,)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    models : tuple of str
        Rows to evaluate.
    progress : callable, optional
        ``progress(done, total)`` in poses.

    Returns
    -------
    StudyTable
        Columns ``pose`` (P1, P2, ...), ``x``, ``y``, ``z`` [m], then the models'.
    """
    if poses is None:
        p = study_points(robot, PAPER_POSES)
    else:
        p = as_float_array("poses", poses, unit="m")
        require_shape("poses", p, (3,))
        p = p.reshape(-1, 3)
    m_tot = study_mass(robot, MASS) if mass is None else float(total_mass(robot, mass))
    ev = evaluate(robot, p, mass=m_tot, euler=euler, models=models)
    if progress is not None:
        progress(p.shape[0], p.shape[0])
    names = np.array([f"P{k + 1}" for k in range(p.shape[0])])
    return table_from_evaluations(
        "poses",
        {"pose": names, "x": p[:, 0], "y": p[:, 1], "z": p[:, 2]},
        [(ev, np.arange(p.shape[0]))],
        settings={
            "robot": getattr(robot, "name", "?"),
            "mass": m_tot,
            "euler": np.asarray(euler, dtype=float).tolist(),
        },
    )


def pose_table(table: StudyTable, *, models: tuple[str, ...] = PAPER_MODELS) -> str:
    """The poses study as a Markdown table laid out like the paper's Table I.

    Columns: the commanded centre of mass, the centre of mass reached with each model's lengths
    [m], dX per model [cm], and nu_max, eta_max of the simplified analysis (hefty-r2's).
    """
    present = [m for m in models if m in table.models]
    head = ["pose", "X_t [m]"]
    head += [f"X {m} [m]" for m in present]
    head += [f"dX {m} [cm]" for m in present]
    head += ["nu_max", "eta_max"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    ref = "hefty-r2" if "hefty-r2" in table.models else table.models[0]
    names = table.column("pose", ref)
    for k, name in enumerate(names):
        row = [str(name), _vec(table, ref, k, ("x", "y", "z"))]
        row += [_vec(table, m, k, ("x_reached", "y_reached", "z_reached")) for m in present]
        row += [f"{100 * table.column('dX', m)[k]:.3f}" for m in present]
        row += [f"{table.column('nu_max', ref)[k]:.3f}", f"{table.column('eta_max', ref)[k]:.2e}"]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def _vec(table: StudyTable, model: str, k: int, cols: tuple[str, str, str]) -> str:
    return "(" + ", ".join(f"{table.column(c, model)[k]:.3f}" for c in cols) + ")"
