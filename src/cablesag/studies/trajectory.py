"""The trajectory study (the paper's Fig. 3): model accuracy along a path across the workspace.

The paper (Sec. VI-A) moves CoGiRo's centre of mass, total mass 500 kg, orientation 0, along a
smoothed trapezoidal velocity profile but gives no waypoints. Ours, for CoGiRo (world frame of
the data sheet: origin on the ground at the centre, z up), is a closed loop through five
waypoints at different heights that reaches towards the four corners of the workspace:

=====  =======================  =======================================
point  centre of mass [m]       why
=====  =======================  =======================================
W0     (0.0, 0.0, 1.0)          the centre, where Table I's P1 is
W1     (5.0, 3.5, 0.5)          low, towards the +x +y corner
W2     (-5.0, 3.5, 1.5)         across the long side, higher
W3     (-5.0, -3.5, 2.5)        high, towards the -x -y corner
W4     (5.0, -3.5, 1.5)         across the long side again
W5     (0.0, 0.0, 1.0)          back to the centre
=====  =======================  =======================================

Each segment is a rest-to-rest smoothed trapezoidal move (:mod:`cablesag.trajectories`) with
v_max = 0.5 m/s, a_max = 0.5 m/s^2 and a smoothing time of 0.2 s (jerk 2.5 m/s^3), sampled at
10 Hz (0.5 Hz with ``quick``). For another robot the waypoints are mapped linearly from
CoGiRo's frame box to the robot's ``bounds`` and the mass is scaled by the ratio of the
platform masses.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cablesag._validation import total_mass
from cablesag.studies.common import (
    COGIRO_BOX,
    MODELS,
    ProgressCallback,
    StudyTable,
    evaluate,
    is_cogiro,
    study_mass,
    study_points,
    table_from_evaluations,
)
from cablesag.trajectories import Trajectory, through_waypoints

__all__ = [
    "COGIRO_WAYPOINTS",
    "default_trajectory",
    "run_trajectory_study",
]

COGIRO_WAYPOINTS = np.array(
    [
        [0.0, 0.0, 1.0],
        [5.0, 3.5, 0.5],
        [-5.0, 3.5, 1.5],
        [-5.0, -3.5, 2.5],
        [5.0, -3.5, 1.5],
        [0.0, 0.0, 1.0],
    ]
)
V_MAX = 0.5  # [m/s]
A_MAX = 0.5  # [m/s^2]
SMOOTHING_TIME = 0.2  # [s]
RATE = 10.0  # [Hz]
QUICK_RATE = 0.5  # [Hz]
MASS = 500.0  # [kg]


def default_trajectory(robot: Any, *, quick: bool = False) -> Trajectory:
    """The study's path for ``robot``: the documented loop, sampled at 10 Hz (0.5 Hz quick)."""
    scale = 1.0
    if not is_cogiro(robot):
        lo, hi = np.asarray(robot.bounds, dtype=np.float64)
        scale = float(np.max((hi - lo) / (COGIRO_BOX[1] - COGIRO_BOX[0])))
    return through_waypoints(
        study_points(robot, COGIRO_WAYPOINTS),
        v_max=V_MAX * scale,
        a_max=A_MAX * scale,
        smoothing_time=SMOOTHING_TIME,
        rate=QUICK_RATE if quick else RATE,
    )


def run_trajectory_study(
    robot: Any,
    *,
    mass: float | None = None,
    trajectory: Trajectory | None = None,
    quick: bool = False,
    models: tuple[str, ...] = MODELS,
    chunk: int = 64,
    progress: ProgressCallback | None = None,
) -> StudyTable:
    """Accuracy of every model along a trajectory of the centre of mass (Fig. 3).

    Parameters
    ----------
    robot : Robot
        The robot (the built-in CoGiRo for the paper's study).
    mass : float, optional
        Total moving mass [kg]; default 500 kg for CoGiRo, scaled for other robots.
    trajectory : Trajectory, optional
        Path of the centre of mass; default :func:`default_trajectory`.
    quick : bool
        Sample the default path sparsely (for tests).
    models : tuple of str
        Rows to evaluate.
    chunk : int
        Samples per batch (one progress step each).
    progress : callable, optional
        ``progress(done, total)`` in samples.

    Returns
    -------
    StudyTable
        Columns ``t`` [s], ``x``, ``y``, ``z`` [m] (commanded centre of mass), then the models'.
    """
    m_tot = study_mass(robot, MASS) if mass is None else float(total_mass(robot, mass))
    tr = default_trajectory(robot, quick=quick) if trajectory is None else trajectory
    n = tr.t.size
    evaluations = []
    if progress is not None:
        progress(0, n)
    for start in range(0, n, chunk):
        index = np.arange(start, min(start + chunk, n))
        ev = evaluate(robot, tr.position[index], mass=m_tot, euler=tr.euler, models=models)
        evaluations.append((ev, index))
        if progress is not None:
            progress(int(index[-1]) + 1, n)
    settings = {
        "robot": getattr(robot, "name", "?"),
        "mass": m_tot,
        "euler": tr.euler.tolist(),
        "waypoints": tr.waypoints.tolist(),
        "waypoint_times": tr.waypoint_times.tolist(),
        "v_max": tr.v_max,
        "a_max": tr.a_max,
        "smoothing_time": tr.smoothing_time,
        "rate": tr.rate,
        "samples": n,
    }
    return table_from_evaluations(
        "trajectory",
        {"t": tr.t, "x": tr.position[:, 0], "y": tr.position[:, 1], "z": tr.position[:, 2]},
        evaluations,
        settings=settings,
    )
