"""The exact analysis and forward statics over swivel pulleys (issue 11's bar for them): on
cogiro-pulleys at the paper's Table I poses (210 kg, elastic catenary) every exit point is on
its circle in the plane of the axis and B, the catenary from it with the returned forces and
L0_free (Irvine's plain equations at 50 digits, MoorPy) ends at B and leaves along the
circle's tangent, L0 is L0_free plus the stretched arc, the forces MoorPy recomputes from the
exit points balance the platform; forward statics with those lengths gives the pose back; a
1e-9 m pulley is the point model; a tilted axis is solved by the exact analysis and refused
by forward statics; the pulley cable's world stiffness equals central differences."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import cablesag
from cablesag import pulleys
from cablesag._core import forward as core_forward
from cablesag.kinematics.forward import fk_solver
from cablesag.kinematics.inverse import CableModelValidityWarning
from references.moorpy_ref import moorpy_forward
from references.paper import TABLE_I_COM, TABLE_I_MASS
from references.sag_ref import angle, irvine_end, pulley_centre
from references.sag_ref import circle_tangent as tangent

Z = np.array([0.0, 0.0, 1.0])


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CableModelValidityWarning)
        yield


@pytest.fixture(scope="module")
def robot():
    return cablesag.load_robot("cogiro-pulleys")


@pytest.fixture(scope="module")
def exact(robot):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CableModelValidityWarning)
        return cablesag.inverse_kinematics(
            robot, com=TABLE_I_COM, mass=TABLE_I_MASS, model="elastic-catenary",
            analysis="exact",
        )  # fmt: skip


def attachment_points(robot, result):
    """B (N, m, 3) from the robot and the statics' pose (not from the result's chords)."""
    R = cablesag.geometry.rotation_from_euler(result.statics.euler)
    return result.statics.position[..., None, :] + np.einsum(
        "...ij,mj->...mi", R, robot.attachments
    )


def check_cables(robot, ik, B, com, mass=TABLE_I_MASS):
    """The bar's per-cable checks of an exact IK over pulleys (any swivel axis) at the centres
    of mass com (n, 3) with the total mass [kg], and the platform's balance with MoorPy's
    forces relative to the weight; returns the worst of each."""
    A, e, r = robot.anchors, robot.pulleys.entry, robot.pulleys.radius
    worst = dict(circle=0.0, plane=0.0, end=0.0, angle=0.0, length=0.0, moorpy=0.0, balance=0.0)
    for k in range(B.shape[0]):
        wrench = np.zeros(6)
        for i in range(robot.m):
            x, b = ik.exit_points[k, i], B[k, i]
            H, V, L0f = float(ik.H[k, i]), float(ik.V[k, i]), float(ik.L0_free[k, i])
            wrap = float(ik.wrap[k, i])
            c = pulley_centre(A[i], e[i], r[i], x)
            on = c + r[i] * (-math.cos(wrap) * (c - A[i]) / r[i] + math.sin(wrap) * e[i])
            worst["circle"] = max(worst["circle"], abs(np.linalg.norm(x - c) - r[i]),
                                  float(np.linalg.norm(on - x)))  # fmt: skip
            d = b - x
            x_b = math.hypot(*d[:2])
            h = np.array([d[0], d[1], 0.0]) / x_b
            # the pulley's plane holds the axis and the cable's tangent at the exit point
            # (for a vertical axis the plane of the axis and B)
            ref = moorpy_forward(x_b, d[2], L0f, robot.EA[i], robot.w[i])
            assert ref.ok
            direction = ref.H * h + (ref.V - robot.w[i] * L0f) * Z
            normal = np.cross(e[i], c - A[i])
            worst["plane"] = max(worst["plane"], abs((x - A[i]) @ normal) / np.linalg.norm(normal))
            worst["angle"] = max(worst["angle"], angle(direction, tangent(A[i], e[i], c, wrap)))
            end = irvine_end(H, V, L0f, robot.EA[i], robot.w[i])
            worst["end"] = max(worst["end"], math.hypot(end[0] - x_b, end[1] - d[2]))
            worst["moorpy"] = max(worst["moorpy"],
                                  max(abs(ref.H - H), abs(ref.V - V)) / ref.tension_B)  # fmt: skip
            tA = float(ik.tension_A[k, i])
            arc = r[i] * wrap / (1.0 + tA / robot.EA[i])
            worst["length"] = max(worst["length"], abs(float(ik.L0[k, i]) - L0f - arc))
            f = -(ref.H * h + ref.V * Z)
            arm = b - ik.statics.position[k]
            wrench += np.r_[f, np.cross(arm, f)]
        g = np.array([0.0, 0.0, -mass * robot.gravity])
        wrench += np.r_[g, np.cross(com[k] - ik.statics.position[k], g)]
        worst["balance"] = max(worst["balance"], float(np.abs(wrench).max()) / -g[2])
    return worst


def test_exact_ik_over_pulleys_meets_the_bar_at_table_I(robot, exact):
    ik = exact
    assert ik.feasible.all() and ik.exit_points.shape == (12, 8, 3)
    assert (ik.statics.iterations >= 1).all()
    worst = check_cables(robot, ik, attachment_points(robot, ik), TABLE_I_COM)
    assert worst["circle"] < 1e-9 and worst["plane"] < 1e-9, worst
    assert worst["end"] < 1e-9 and worst["angle"] < 1e-9 and worst["length"] < 1e-9, worst
    assert worst["moorpy"] < 1e-9, worst  # relative to the tension (MoorPy's Tol 1e-12 m)
    assert worst["balance"] < 1e-6, worst
    # the exit points are not the straight construction's (the sag turns the cable)
    straight = pulleys.straight_exits(robot, attachment_points(robot, ik)).exit_points
    assert np.abs(ik.exit_points - straight).max() > 1e-5


def test_every_model_fed_by_the_exact_analysis_leaves_along_its_own_tangent(robot, exact):
    out = cablesag.inverse_kinematics(robot, com=TABLE_I_COM[:3], mass=TABLE_I_MASS,
                                      model="all", analysis="exact")  # fmt: skip
    s = out["elastic-catenary"].statics
    assert s.analysis == "exact" and s.feasible.all()
    # the statics' own exit points and H are the elastic catenary's
    np.testing.assert_allclose(s.exit_points, exact.exit_points[:3], rtol=0, atol=1e-11)
    np.testing.assert_array_equal(out["hefty-r2"].H, s.H)
    np.testing.assert_allclose(out["elastic-catenary"].L0, exact.L0[:3], rtol=0, atol=1e-11)
    assert np.abs(out["massless"].exit_points - s.exit_points).max() > 1e-5


def test_forward_statics_gives_the_commanded_pose_back(robot, exact):
    fk = cablesag.forward_statics(robot, exact.L0, mass=TABLE_I_MASS)
    assert fk.converged.all() and fk.stable.all()
    assert np.abs(fk.com - TABLE_I_COM).max() < 1e-7
    assert np.abs(fk.euler).max() < 1e-7
    np.testing.assert_allclose(fk.exit_points, exact.exit_points, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fk.wrap, exact.wrap, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fk.L0_free, exact.L0_free, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fk.H, exact.H, rtol=1e-6)
    track = fk_solver(robot, mass=TABLE_I_MASS)
    for k in range(12):
        one = track(exact.L0[k])
        assert one.converged and np.abs(one.com - TABLE_I_COM[k]).max() < 1e-7
        assert one.exit_points.shape == (8, 3) and one.wrap.shape == (8,)
    again = track(exact.L0[11] + 1e-4)  # warm from the last answer, a small move
    assert again.converged and again.iterations <= 3


def test_forward_statics_without_pulleys_keeps_its_fields(robot):
    cogiro = robot.without_pulleys()
    ik = cablesag.inverse_kinematics(cogiro, com=TABLE_I_COM[:2], mass=TABLE_I_MASS,
                                     model="elastic-catenary", analysis="exact")  # fmt: skip
    fk = cablesag.forward_statics(cogiro, ik.L0, mass=TABLE_I_MASS)
    assert (fk.exit_points == cogiro.anchors).all() and (fk.wrap == 0).all()
    assert fk.L0_free is fk.L0 or np.array_equal(fk.L0_free, fk.L0)
    zero = cablesag.forward_statics(cogiro.with_pulleys(0.0, (0, 0, 1)), ik.L0, mass=TABLE_I_MASS)
    for field in ("position", "euler", "H", "V", "tension_A", "stiffness", "iterations"):
        assert np.array_equal(getattr(zero, field), getattr(fk, field)), field


def test_a_tiny_pulley_is_the_point_models_exact_analysis(robot):
    cogiro = robot.without_pulleys()
    tiny = cogiro.with_pulleys(1e-9, (0.0, 0.0, 1.0))
    point = cablesag.inverse_kinematics(cogiro, com=TABLE_I_COM, mass=TABLE_I_MASS,
                                        model="elastic-catenary", analysis="exact")  # fmt: skip
    small = cablesag.inverse_kinematics(tiny, com=TABLE_I_COM, mass=TABLE_I_MASS,
                                        model="elastic-catenary", analysis="exact")  # fmt: skip
    assert small.feasible.all()
    assert np.abs(small.L0 - point.L0).max() < 1e-8
    assert np.abs(small.exit_points - cogiro.anchors).max() < 1e-8
    fk = cablesag.forward_statics(tiny, point.L0, mass=TABLE_I_MASS)
    assert fk.converged.all() and np.abs(fk.com - TABLE_I_COM).max() < 1e-7


@pytest.mark.parametrize("tilt", [10.0, 30.0])
def test_a_tilted_axis_is_solved_by_the_exact_analysis(robot, tilt):
    # every axis tilted across its cable's vertical plane (about the horizontal direction from
    # the frame's centre to the anchor): the pulley swivels out of the plane of its axis and B
    A = robot.anchors
    out = A[:, :2] / np.linalg.norm(A[:, :2], axis=1, keepdims=True)
    across = np.c_[-out[:, 1], out[:, 0], np.zeros(len(A))]
    t = math.radians(tilt)
    entry = math.cos(t) * Z + math.sin(t) * across
    tilted = robot.with_pulleys(robot.pulleys.radius, entry)
    com = TABLE_I_COM[[0, 3, 5]]
    ik = cablesag.inverse_kinematics(tilted, com=com, mass=TABLE_I_MASS,
                                     model="elastic-catenary", analysis="exact")  # fmt: skip
    assert ik.feasible.all(), ik.reason
    worst = check_cables(tilted, ik, attachment_points(tilted, ik), com)
    assert worst["circle"] < 1e-9 and worst["angle"] < 1e-9 and worst["end"] < 1e-9, worst
    assert worst["length"] < 1e-9 and worst["moorpy"] < 1e-9, worst
    assert worst["plane"] < 1e-9 and worst["balance"] < 1e-6, worst
    with pytest.raises(ValueError, match=r"forward statics models swivel pulleys with a vertical"):
        cablesag.forward_statics(tilted, ik.L0, mass=TABLE_I_MASS)
    with pytest.raises(ValueError, match=r"fk_solver models swivel pulleys with a vertical axis"):
        fk_solver(tilted)


def test_the_pulley_cables_world_stiffness_equals_central_differences(robot, exact):
    ends = pulleys.cable_ends(robot, "test")
    B = attachment_points(robot, exact)
    prev = np.zeros(core_forward.CABLE_FIELDS)

    def row(i, b, L0):
        out = np.empty(core_forward.CABLE_FIELDS)
        assert core_forward.pulley_cable(ends[i], b, L0, robot.EA[i], robot.w[i], prev, False,
                                         1e-12, 60, out)  # fmt: skip
        return out

    worst = 0.0
    for k in (0, 3, 7):
        for i in range(robot.m):
            b, L0 = B[k, i], float(exact.L0[k, i])
            here = row(i, b, L0)
            # the row is the exact IK's state: forces, wrap and exit point
            assert abs(here[core_forward.H_COL] - exact.H[k, i]) < 1e-6 * exact.tension_B[k, i]
            assert abs(here[core_forward.WRAP_COL] - exact.wrap[k, i]) < 1e-9
            K = here[core_forward.K_ROW : core_forward.K_ROW + 9].reshape(3, 3)
            step = 1e-6
            fd = np.empty((3, 3))
            for j in range(3):
                d = np.zeros(3)
                d[j] = step
                plus, minus = row(i, b + d, L0), row(i, b - d, L0)
                fd[:, j] = -(plus[:3] - minus[:3]) / (2 * step)
            worst = max(worst, float(np.abs(K - fd).max() / np.abs(K).max()))
    assert worst < 1e-7, worst


def test_cables_entering_downwards_and_upwards_solve_both_ways(caspr_models):
    robot = cablesag.load_robot(
        caspr_models / "CUCableRobot" / "CUHK_CUCableRobot_cables.xml", EA=1e5, w=0.1
    )
    assert set(robot.pulleys.entry[:, 2]) == {1.0, -1.0}
    position = np.array([[1.49, 0.99, 1.06], [0.9, 1.45, 0.76]])
    ik = cablesag.inverse_kinematics(robot, position=position, model="elastic-catenary",
                                     analysis="exact")  # fmt: skip
    assert ik.feasible.all(), ik.reason
    worst = check_cables(robot, ik, attachment_points(robot, ik),
                         ik.statics.position + robot.com, mass=robot.mass)  # fmt: skip
    assert worst["angle"] < 1e-9 and worst["end"] < 1e-9 and worst["moorpy"] < 1e-9, worst
    assert worst["circle"] < 1e-9 and worst["balance"] < 1e-6, worst
    fk = cablesag.forward_statics(robot, ik.L0)
    assert fk.converged.all() and np.abs(fk.position - position).max() < 1e-7
    np.testing.assert_allclose(fk.exit_points, ik.exit_points, rtol=0, atol=1e-7)
