"""The one-pose speed of the exact model against the simplified one, timed in the run.

The paper simplifies the elastic catenary because the exact model is "impractical in real-time
environments, especially in solving the inverse kinematics and tension distribution problems"
(Sec. I). With the compiled core, the exact static analysis with elastic-catenary cables and
the simplified analysis with hefty-r2 cables are both one call of a prepared solver
(`cablesag.ik_solver`); this study times both on the same poses, a few thousand calls each,
so that the report states what this run measured.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from cablesag import pulleys

#: calls timed per solver (a quick run: a tenth)
CALLS = 3000


@dataclass(frozen=True)
class SpeedStudy:
    """Per-call times of one-pose inverse kinematics, the same poses for both solvers.

    Attributes
    ----------
    poses : int
        Calls timed per solver (each on its own pose).
    mass : float
        Total moving mass [kg].
    simplified, exact : ndarray, shape (poses,)
        Wall time of each call [s]: hefty-r2 with the simplified analysis, and the elastic
        catenary with the exact analysis.
    feasible : float
        Fraction of the poses both solvers found feasible [-].
    """

    poses: int
    mass: float
    simplified: np.ndarray
    exact: np.ndarray
    feasible: float

    @property
    def ratio(self) -> float:
        """Median time of the exact solve over the simplified one [-]."""
        return float(np.median(self.exact) / np.median(self.simplified))


def run_speed_study(robot: Any, *, quick: bool = False, seed: int = 0) -> SpeedStudy | None:
    """Time `ik_solver` one pose at a time, hefty-r2 simplified and elastic-catenary exact, on
    random poses in the middle half of the robot's bounds box at twice the platform's mass.
    None for a robot with pulleys (their prepared solvers take `inverse_kinematics`' path, not
    the one-pose kernel this times)."""
    import cablesag

    if pulleys.has_pulleys(robot):
        return None
    n = CALLS // 10 if quick else CALLS
    mass = 2.0 * float(robot.mass)
    box = np.asarray(robot.bounds, dtype=float)
    middle, half = box.mean(axis=0), 0.25 * np.ptp(box, axis=0)
    rng = np.random.default_rng(seed)
    com = [tuple(c) for c in rng.uniform(middle - half, middle + half, (n, 3)).tolist()]
    solvers = (
        cablesag.ik_solver(robot, model="hefty-r2", analysis="simplified"),
        cablesag.ik_solver(robot, model="elastic-catenary", analysis="exact"),
    )
    times = np.empty((2, n))
    ok = np.ones(n, dtype=bool)
    for j, solve in enumerate(solvers):
        for k in range(min(n, 20)):  # warm-up (loads the compiled kernels)
            solve(com=com[k], mass=mass)
        for k in range(n):
            t0 = time.perf_counter()
            r = solve(com=com[k], mass=mass)
            times[j, k] = time.perf_counter() - t0
            ok[k] &= bool(r.feasible)
    return SpeedStudy(n, mass, times[0], times[1], float(ok.mean()))
