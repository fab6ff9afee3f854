"""``InverseKinematicsResult.within_limits``: the end tensions, not only the bounded quantity.

Issue 13, item 6: with the default ``bounds="H"`` (eq. 24) the inverse kinematics reported a
pose feasible while a tension at A was 5,099 N, above ``tension_max`` = 5,000 N. The end
tensions are checked here against MoorPy's catenary driven by the elastic catenary's lengths.
"""

from __future__ import annotations

import numpy as np
import pytest

import cablesag
from references.moorpy_ref import moorpy_forward_batch


@pytest.fixture(scope="module")
def robot():
    return cablesag.load_robot("cogiro")


def moorpy_end_tensions(robot, com, L0):
    """(tension_A, tension_B) [N] of each cable of lengths L0 at com (orientation 0), by MoorPy."""
    AB = com - robot.com + robot.attachments - robot.anchors
    _, _, tA, tB, ok = moorpy_forward_batch(
        np.hypot(AB[:, 0], AB[:, 1]), AB[:, 2], L0, robot.EA, robot.w
    )
    assert ok.all()
    return tA, tB


def test_within_limits_matches_the_end_tensions_of_moorpy(robot, rng):
    com = np.column_stack(
        [rng.uniform(-6, 6, 300), rng.uniform(-4.5, 4.5, 300), rng.uniform(0.5, 4.0, 300)]
    )
    ik = cablesag.inverse_kinematics(
        robot, com=com, mass=500.0, model="elastic-catenary", nu_warn=np.inf, eta_warn=np.inf
    )
    assert ik.within_limits.shape == (300,) and ik.within_limits.dtype == bool
    assert not ik.within_limits[~ik.feasible].any()
    # every bounded H is within the limits, yet some end tensions are not
    feasible = np.flatnonzero(ik.feasible)
    assert np.all(ik.H[feasible] <= robot.tension_max * (1 + 1e-9))
    outside = feasible[~ik.within_limits[feasible]]
    assert 3 <= outside.size < feasible.size
    for k in feasible[:: max(1, feasible.size // 40)].tolist() + outside[:10].tolist():
        tA, tB = moorpy_end_tensions(robot, com[k], ik.L0[k])
        inside = (np.minimum(tA, tB) >= robot.tension_min) & (
            np.maximum(tA, tB) <= robot.tension_max
        )
        margin = np.min(np.abs(np.concatenate([tA, tB])[:, None] - [100.0, 5000.0]))
        if margin > 1e-3:  # far enough from a limit for MoorPy's digits to decide
            assert bool(ik.within_limits[k]) == bool(inside.all()), com[k]


def test_bounds_on_tension_b_leave_tension_a_to_within_limits(robot):
    com = (5.5, -3.1, 4.0)
    by_h = cablesag.inverse_kinematics(robot, com=com, mass=500.0, model="hefty-r2", eta_warn=1)
    assert by_h.feasible and not by_h.within_limits
    assert np.max(by_h.H) <= 5000.0 < np.max(by_h.tension_A)
    by_b = cablesag.inverse_kinematics(
        robot, com=com, mass=500.0, model="hefty-r2", bounds="tension_B", eta_warn=1
    )
    # tension_B bounded: within the limits unless the higher end, A, passes them
    assert np.max(by_b.tension_B) <= 5000.0 * (1 + 1e-9)
    assert bool(by_b.within_limits) == bool(np.max(by_b.tension_A) <= 5000.0 * (1 + 1e-9))
