"""Inverse kinematics where a cable model has no valid answer (issue 13, item 1).

A robot whose cables are absurdly soft (EA = 500 N for CoGiRo's 210 kg, or EA = 1e-300 N)
puts the hefty models of orders 2 and 3 far outside their domain (R = tension/EA >> 0.1):
the pose must then be infeasible for those models, with a reason that names the model and
the domain, never lengths marked feasible (they were -2.66 m and -6e300 m).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import cablesag
from cablesag import cables
from cablesag.kinematics.inverse import CableModelValidityWarning, inverse_kinematics


@pytest.mark.parametrize("EA", [500.0, 1e-300])
def test_hefty_models_outside_their_domain_make_the_pose_infeasible(EA):
    robot = cablesag.load_robot("cogiro", EA=EA)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CableModelValidityWarning)  # eta_max is far too large
        ik = inverse_kinematics(
            robot, com=[(0.0, 0.0, 1.0), (1.0, 0.5, 1.5)], mass=210.0, model="all"
        )
    for name in ("hefty-r2", "hefty-r3"):
        r = ik[name]
        assert not r.feasible.any(), name
        assert np.all(np.isnan(r.L0)), name
        for reason in r.reason:
            assert reason.startswith(f"the {name} inverse has no valid answer at cable ")
            assert "outside the model's domain" in reason and "R <= 0.1" in reason
    # the models that do not expand in R still answer, and their lengths are valid ones
    for name in ("massless", "elastic", "hefty-r1", "catenary", "elastic-catenary"):
        r = ik[name]
        assert r.feasible.all(), name
        assert np.all(r.L0 > 0) and np.all(np.isfinite(r.L0)), name
    # EA = 500 N: the exact elastic catenary stretches these cables to over twice their length
    if EA == 500.0:
        assert np.all(ik["elastic-catenary"].L0 < 0.5 * ik["massless"].L0)


def test_the_robots_own_cables_are_inside_the_domain():
    # CoGiRo at the paper's heaviest payload: R <= 0.02, nu <= 0.1, far inside the domain
    robot = cablesag.load_robot("cogiro")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CableModelValidityWarning)
        ik = inverse_kinematics(
            robot, com=[(0.0, 0.0, 1.0), (3.0, 1.5, 0.5)], mass=800.0, model="all"
        )
    for name in cables.MODEL_NAMES:
        assert ik[name].feasible.all(), (name, ik[name].reason)
    assert np.max(ik["hefty-r2"].eta_max) < 0.2 * cables.HEFTY_R_MAX
