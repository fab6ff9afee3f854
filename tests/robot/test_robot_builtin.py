"""The shipped robots against their sources: CoGiRo's data sheet, the paper, CASPR's FAST."""

from __future__ import annotations

import numpy as np
import pytest

from cablesag import geometry
from cablesag.robot import builtin_robots, load_robot

# Table I of LIRMM's data sheet "Cable-Suspended Parallel Robot CoGiRo" (May 2016), typed from
# the PDF: exit points a_i (base frame) and attachment points b_i (platform frame) [m].
TABLE_I_A = [
    [-7.1775, -5.4361, 5.3911],
    [-7.4594, -5.1504, 5.3999],
    [-7.3911, 5.1940, 5.3976],
    [-7.1026, 5.4753, 5.4094],
    [7.2398, 5.3759, 5.4093],
    [7.5208, 5.0851, 5.4200],
    [7.4461, -5.2539, 5.3874],
    [7.1608, -5.5342, 5.3973],
]
TABLE_I_B = [
    [0.5032, -0.4928, 0.0],
    [-0.5097, 0.3508, 0.9976],
    [-0.5032, -0.2700, 0.0],
    [0.4960, 0.3561, 0.9996],
    [-0.5032, 0.4928, 0.0],
    [0.4998, -0.3404, 0.9991],
    [0.5021, 0.2750, -0.0007],
    [-0.5045, -0.3463, 0.9976],
]
# The sheet's eq. (1) and (2): inertia about the centre of mass G and about the origin P.
SHEET_I_G = [[36.598, -0.453, 3.012], [-0.453, 35.982, -1.539], [3.012, -1.539, 25.439]]
SHEET_I_P = [[42.955, -0.414, 2.205], [-0.414, 42.427, -1.849], [2.205, -1.849, 25.557]]


def test_builtin_list_starts_with_the_default():
    robots = builtin_robots()
    assert list(robots) == ["cogiro", "cogiro-pulleys", "fast"]
    assert all(path.is_file() for path in robots.values())
    assert load_robot() == load_robot("cogiro") == load_robot("CoGiRo")


def test_cogiro_matches_the_data_sheet_and_the_paper():
    robot = load_robot("cogiro")
    np.testing.assert_allclose(robot.anchors, TABLE_I_A, rtol=0, atol=1e-4)
    np.testing.assert_allclose(robot.attachments, TABLE_I_B, rtol=0, atol=1e-4)
    assert robot.mass == 91.058
    np.testing.assert_array_equal(robot.com, [-0.034, -0.013, 0.264])
    np.testing.assert_array_equal(robot.inertia, SHEET_I_G)
    # Paper, section VI-A: E = 35 GPa, A0 = 8.2051e-6 m^2; sheet: 0.064 kg/m.
    np.testing.assert_allclose(robot.EA, 35e9 * 8.2051e-6, rtol=1e-12)
    np.testing.assert_allclose(robot.w, 0.064 * 9.81, rtol=1e-12)
    np.testing.assert_array_equal(robot.tension_min, 100.0)
    np.testing.assert_array_equal(robot.tension_max, 5000.0)
    np.testing.assert_array_equal(robot.bounds, [[-7, -5, 0], [7, 5, 5]])
    assert robot.dof == 6 and robot.m == 8 and robot.gravity == 9.81


def test_cogiro_sheet_inertias_agree_as_cad_products_of_inertia():
    # The two matrices of the sheet are related by the parallel-axis theorem only when their
    # off-diagonal entries are the products of inertia +integral(x y dm): the tensor entries
    # negated. The shipped description says so; this pins the claim.
    robot = load_robot("cogiro")
    c, m = robot.com, robot.mass
    sign = -np.ones((3, 3)) + 2 * np.eye(3)
    tensor_G = np.asarray(SHEET_I_G) * sign
    tensor_P = tensor_G + m * (c @ c * np.eye(3) - np.outer(c, c))
    np.testing.assert_allclose(tensor_P * sign, SHEET_I_P, rtol=0, atol=0.011)
    as_printed_P = np.asarray(SHEET_I_G) + m * (c @ c * np.eye(3) - np.outer(c, c))
    assert np.abs(as_printed_P - SHEET_I_P).max() > 0.07


def test_fast_geometry_and_a_feasible_hanging_pose():
    robot = load_robot("fast")
    assert robot.m == 6 and robot.mass == 30091.8
    # Exit points on a circle of radius 300 m, 270 m high, 60 degrees apart.
    np.testing.assert_allclose(
        np.hypot(robot.anchors[:, 0], robot.anchors[:, 1]), 300.0, rtol=0, atol=1e-3
    )
    np.testing.assert_array_equal(robot.anchors[:, 2], 270.0)
    # Cables meet the platform in pairs.
    assert len(np.unique(robot.attachments, axis=0)) == 3
    np.testing.assert_array_equal(robot.tension_min, 1.2e5)
    np.testing.assert_array_equal(robot.tension_max, 1.2e6)
    # The documented 46 mm spiral strand.
    area = 0.77 * np.pi / 4 * 0.046**2
    np.testing.assert_allclose(robot.EA, 150e9 * area, rtol=1e-4)
    np.testing.assert_allclose(robot.w, 7850 * area * 9.81, rtol=1e-4)
    # Below the centre, the least-squares tensions lie within the limits: a usable robot.
    g = geometry.cable_geometry(robot, [0.0, 0.0, 150.0])
    W, w_ext = geometry.wrench_matrix(g), geometry.external_wrench(robot)
    tau = np.linalg.lstsq(W, -w_ext, rcond=None)[0]
    np.testing.assert_allclose(W @ tau, -w_ext, rtol=0, atol=1e-6 * robot.mass * 9.81)
    assert np.all((tau > robot.tension_min) & (tau < robot.tension_max))


@pytest.mark.parametrize("name", ["cogiro", "cogiro-pulleys", "fast"])
def test_descriptions_state_their_sources(name):
    text = load_robot(name).description
    assert "CASPR" in text and ("sheet" in text or "assumption" in text)
