"""The payload study (the paper's Fig. 4): model accuracy against the total mass.

The paper fixes the centre of mass at P_c = (0 0 0) and varies the total mass from 100 to
800 kg. Its frame is CoGiRo's base frame, which the robot's data sheet places on the ground at
the centre of the workspace, z up (the frame of our built-in CoGiRo and of CASPR's model); the
poses of the paper's Table I (z_c from 0.2 to 1.3 m, |x_c| up to 5 m, |y_c| up to 3.6 m inside
a 15 m x 11 m frame) are consistent with that frame. So P_c = (0, 0, 0) is taken literally: the
centre of mass on the ground below the middle of the frame, the platform's origin 0.264 m
below it (a simulated pose; no floor is modelled), where the cables are long, as in the paper.

For another robot the point and the masses are mapped as in :mod:`.trajectory`: the point
linearly from CoGiRo's frame box to the robot's ``bounds``, the masses by the ratio of the
platform masses. Masses are sampled every 10 kg (4 masses with ``quick``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cablesag._validation import as_float_array, require_shape, total_mass
from cablesag.studies.common import (
    MODELS,
    ProgressCallback,
    StudyTable,
    evaluate,
    study_mass,
    study_points,
    table_from_evaluations,
)

__all__ = ["PAPER_COM", "default_masses", "run_payload_study"]

PAPER_COM = np.array([0.0, 0.0, 0.0])  # [m], CoGiRo's base frame
MASS_MIN, MASS_MAX, MASS_STEP = 100.0, 800.0, 10.0  # [kg]
QUICK_MASSES = (100.0, 300.0, 550.0, 800.0)  # [kg]


def default_masses(robot: Any, *, quick: bool = False) -> np.ndarray:
    """Total masses of the study [kg]: 100 to 800 kg every 10 kg for CoGiRo, scaled otherwise."""
    if quick:
        base = np.asarray(QUICK_MASSES)
    else:
        base = np.arange(MASS_MIN, MASS_MAX + MASS_STEP / 2, MASS_STEP)
    return np.array([study_mass(robot, m) for m in base])


def run_payload_study(
    robot: Any,
    *,
    com: ArrayLike | None = None,
    masses: ArrayLike | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    quick: bool = False,
    models: tuple[str, ...] = MODELS,
    chunk: int = 24,
    progress: ProgressCallback | None = None,
) -> StudyTable:
    """Accuracy of every model at a fixed centre of mass as the total mass grows (Fig. 4).

    Parameters
    ----------
    robot : Robot
        The robot.
    com : array_like, shape (3,), optional
        Centre of mass [m]; default the paper's (0, 0, 0) (mapped for other robots).
    masses : array_like, shape (S,), optional
        Total moving masses [kg]; default :func:`default_masses`.
    euler : array_like, shape (3,)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    quick : bool
        Fewer masses (for tests).
    models : tuple of str
        Rows to evaluate.
    chunk : int
        Masses per batch (one progress step each).
    progress : callable, optional
        ``progress(done, total)`` in masses.

    Returns
    -------
    StudyTable
        Columns ``mass`` [kg], ``x``, ``y``, ``z`` [m], then the models'.
    """
    c = study_points(robot, PAPER_COM) if com is None else as_float_array("com", com, unit="m")
    require_shape("com", c, (3,))
    if c.ndim != 1:
        raise ValueError(f"com must have shape (3,) [m], got shape {c.shape}")
    if masses is None:
        ms = default_masses(robot, quick=quick)
    else:
        ms = total_mass(robot, masses, name="masses")
        ms = np.atleast_1d(ms)
        if ms.ndim != 1:
            raise ValueError(f"masses must have shape (S,) [kg], got shape {ms.shape}")
    n = ms.size
    evaluations = []
    if progress is not None:
        progress(0, n)
    for start in range(0, n, chunk):
        index = np.arange(start, min(start + chunk, n))
        ev = evaluate(
            robot, np.tile(c, (index.size, 1)), mass=ms[index], euler=euler, models=models
        )
        evaluations.append((ev, index))
        if progress is not None:
            progress(int(index[-1]) + 1, n)
    return table_from_evaluations(
        "payload",
        {"mass": ms, "x": np.full(n, c[0]), "y": np.full(n, c[1]), "z": np.full(n, c[2])},
        evaluations,
        settings={
            "robot": getattr(robot, "name", "?"),
            "com": c.tolist(),
            "masses": ms.tolist(),
            "euler": np.asarray(euler, dtype=float).tolist(),
        },
    )
