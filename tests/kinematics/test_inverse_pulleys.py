"""Inverse kinematics and the linear static analyses over swivel pulleys (issue 11's bar for
the massless and simplified analyses): on cogiro-pulleys at the paper's Table I poses every
model's cable leaves its pulley along its own tangent, checked from the returned exit points
and forces by independent evaluations (MoorPy, Irvine's plain equations, CASPR's construction
re-implemented in numpy); a pulley of 1e-9 m is the point model; no pulleys is the point
model bit for bit."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import cablesag
from cablesag import cables, geometry
from cablesag.kinematics.inverse import CableModelValidityWarning, cable_profiles
from references.moorpy_ref import moorpy_forward
from references.paper import TABLE_I_COM, TABLE_I_MASS
from references.pulley_ref import caspr_exit, tangency_exit
from references.sag_ref import angle, eq31_length, irvine_end, pulley_centre
from references.sag_ref import circle_tangent as tangent

SAGGING = ("hefty-r1", "hefty-r2", "hefty-r3", "catenary", "elastic-catenary")
ELASTIC = ("elastic", "hefty-r2", "hefty-r3", "elastic-catenary")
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
def table(robot):
    """Every model's IK at the Table I poses (simplified analysis), and the massless one."""
    return {
        analysis: cablesag.inverse_kinematics(
            robot, com=TABLE_I_COM, mass=TABLE_I_MASS, model="all", analysis=analysis
        )
        for analysis in ("simplified", "massless")
    }


def attachment_points(robot, result):
    """B (N, m, 3) of a result's poses, from the robot and the statics' pose (not from the
    result's own chords)."""
    R = geometry.rotation_from_euler(result.statics.euler)
    return result.statics.position[..., None, :] + np.einsum(
        "...ij,mj->...mi", R, robot.attachments
    )


@pytest.mark.parametrize("name", SAGGING)
def test_each_sagging_model_leaves_its_pulley_along_its_own_tangent(robot, table, name):
    ik = table["simplified"][name]
    assert ik.feasible.all() and ik.exit_points.shape == (12, 8, 3) and ik.wrap.shape == (12, 8)
    B = attachment_points(robot, ik)
    A, e, r = robot.anchors, robot.pulleys.entry, robot.pulleys.radius
    worst = dict(circle=0.0, plane=0.0, end=0.0, angle=0.0, length=0.0, moorpy=0.0)
    for k in range(12):
        for i in range(robot.m):
            x, b, H = ik.exit_points[k, i], B[k, i], float(ik.H[k, i])
            V, L0f, wrap = float(ik.V[k, i]), float(ik.L0_free[k, i]), float(ik.wrap[k, i])
            # on the circle through the anchor, centre a radius away across the axis, in the
            # plane of the (vertical) axis and B
            c = pulley_centre(A[i], e[i], r[i], x)
            normal = np.cross(e[i], b - A[i])
            worst["circle"] = max(worst["circle"], abs(np.linalg.norm(x - c) - r[i]))
            worst["plane"] = max(worst["plane"], abs((x - A[i]) @ normal) / np.linalg.norm(normal))
            # the wrap is the angle from the anchor to the exit point on that circle
            t = tangent(A[i], e[i], c, wrap)
            on = c + r[i] * (-math.cos(wrap) * (c - A[i]) / r[i] + math.sin(wrap) * e[i])
            worst["circle"] = max(worst["circle"], float(np.linalg.norm(on - x)))
            # the model's curve from the exit point with H, V, L0_free ends at B ...
            d = b - x
            x_b = math.hypot(*d[:2])
            h = np.array([d[0], d[1], 0.0]) / x_b
            if name in ("catenary", "elastic-catenary"):
                end = irvine_end(H, V, L0f, robot.EA[i], robot.w[i], elastic=name != "catenary")
                worst["end"] = max(worst["end"], math.hypot(end[0] - x_b, end[1] - d[2]))
            else:  # the hefty model's length (eq. 31) and V (eq. 20) of the span to B
                order = int(name[-1])
                L = eq31_length(x_b, d[2], H, robot.EA[i], robot.w[i], order)
                worst["end"] = max(worst["end"], abs(L - L0f))
                eq20 = H * d[2] / x_b + 0.5 * robot.w[i] * math.hypot(x_b, d[2])
                assert abs(eq20 - V) < 1e-9 * abs(V)
            if name == "elastic-catenary":  # ... and MoorPy's cable from it has these forces
                ref = moorpy_forward(x_b, d[2], L0f, robot.EA[i], robot.w[i])
                assert ref.ok
                miss = max(abs(ref.H - H), abs(ref.V - V)) / ref.tension_B
                worst["moorpy"] = max(worst["moorpy"], miss)
                direction = ref.H * h + (ref.V - robot.w[i] * L0f) * Z
            else:
                direction = H * h + (V - robot.w[i] * L0f) * Z
            # ... and leaves the exit point along the circle's tangent
            worst["angle"] = max(worst["angle"], angle(direction, t))
            # L0 from the anchor: the free span and the arc, stretched by tension_A
            tA = float(ik.tension_A[k, i])
            arc = r[i] * wrap / (1.0 + tA / robot.EA[i]) if name in ELASTIC else r[i] * wrap
            worst["length"] = max(worst["length"], abs(float(ik.L0[k, i]) - L0f - arc))
    assert worst["circle"] < 1e-9 and worst["plane"] < 1e-9, worst
    assert worst["end"] < 1e-9 and worst["angle"] < 1e-9 and worst["length"] < 1e-9, worst
    assert worst["moorpy"] < 1e-9, worst  # relative to the tension (MoorPy's Tol 1e-12 m)


@pytest.mark.parametrize("analysis", ["simplified", "massless"])
def test_straight_models_equal_caspr_construction_reimplemented(robot, table, analysis, rng):
    com = np.concatenate([TABLE_I_COM, rng.uniform([-4, -3, 0.3], [4, 3, 2.5], (20, 3))])
    out = cablesag.inverse_kinematics(robot, com=com, mass=TABLE_I_MASS, model="all",
                                      analysis=analysis)  # fmt: skip
    B = attachment_points(robot, out["massless"])
    for name in ("massless", "elastic"):
        ik = out[name]
        assert ik.feasible.all()
        for k in range(len(com)):
            for i in range(robot.m):
                a, e, r = robot.anchors[i], robot.pulleys.entry[i], robot.pulleys.radius[i]
                for ref in (caspr_exit, tangency_exit):
                    x, wrap, _ = ref(a, e, r, B[k, i])
                    assert np.abs(ik.exit_points[k, i] - x).max() < 1e-9
                    assert abs(ik.wrap[k, i] - wrap) < 1e-9
                length = r * wrap + np.linalg.norm(B[k, i] - x)
                if name == "massless":
                    assert abs(ik.L0[k, i] - length) < 1e-9
                    assert abs(ik.L0_free[k, i] - np.linalg.norm(B[k, i] - x)) < 1e-9
                else:  # eq. 32 from the anchor: the arc and the chord stretched alike
                    stretched = length / (1.0 + ik.tension_A[k, i] / robot.EA[i])
                    assert abs(ik.L0[k, i] - stretched) < 1e-9
    # the massless analysis' cables are straight along their free chords: its forces balance
    # the platform, and its exit points are the same construction
    s = out["massless"].statics
    np.testing.assert_allclose(s.exit_points, out["massless"].exit_points, rtol=0, atol=1e-12)


def test_the_simplified_analysis_is_eq_20_at_its_own_exit_points(robot, table):
    s = table["simplified"]["hefty-r2"].statics
    assert s.feasible.all() and (s.iterations >= 2).all() and (s.iterations <= 6).all()
    B = attachment_points(robot, table["simplified"]["hefty-r2"])
    A, e, r, w = robot.anchors, robot.pulleys.entry, robot.pulleys.radius, robot.w
    d = B - s.exit_points
    x_b = np.hypot(d[..., 0], d[..., 1])
    L = np.linalg.norm(d, axis=-1)
    h = np.concatenate([d[..., :2] / x_b[..., None], np.zeros((12, 8, 1))], axis=-1)
    np.testing.assert_allclose(s.x_b, x_b, rtol=0, atol=1e-12)
    # eq. 20 on the free spans, assembled here: the platform's equilibrium holds
    V = s.H * d[..., 2] / x_b + 0.5 * w * L
    np.testing.assert_allclose(s.V, V, rtol=1e-12)
    f = -(s.H[..., None] * h + V[..., None] * Z)
    Rb = B - s.position[:, None, :]
    weight = np.array([0.0, 0.0, -TABLE_I_MASS * robot.gravity])
    force = f.sum(axis=1) + weight
    moment = np.cross(Rb, f).sum(axis=1) + np.cross(robot.com, weight)
    assert np.abs(np.concatenate([force, moment], axis=1)).max() < 1e-9 * TABLE_I_MASS * 9.81
    # and its cables (weight w L, half at each end) leave their pulleys along their tangents
    for k in range(12):
        for i in range(8):
            c = pulley_centre(A[i], e[i], r[i], s.exit_points[k, i])
            leaving = s.H[k, i] * h[k, i] + (V[k, i] - w[i] * L[k, i]) * Z
            assert angle(leaving, tangent(A[i], e[i], c, s.wrap[k, i])) < 1e-9
    # the models fed by it leave at their own exit points, micrometres away
    for name in SAGGING:
        moved = np.linalg.norm(table["simplified"][name].exit_points - s.exit_points, axis=-1)
        assert moved.max() < 5e-6


def test_the_pulleys_lengthen_the_cables_by_their_arc(robot, table):
    point = cablesag.inverse_kinematics(robot.without_pulleys(), com=TABLE_I_COM,
                                        mass=TABLE_I_MASS, model="all")  # fmt: skip
    for name, ik in table["simplified"].items():
        extra = ik.L0 - point[name].L0
        assert 0.04 < extra.min() and extra.max() < 0.11, name  # 4 to 11 cm, docs/pulleys.md
        assert (ik.wrap > math.pi / 2).all() and (ik.wrap < math.pi).all()


@pytest.mark.parametrize("analysis", ["simplified", "massless"])
def test_a_pulley_of_a_nanometre_is_the_point_model(robot, analysis):
    tiny = robot.with_pulleys(1e-9, (0.0, 0.0, 1.0))
    point = robot.without_pulleys()
    kw = dict(com=TABLE_I_COM, mass=TABLE_I_MASS, model="all", analysis=analysis)
    a, b = cablesag.inverse_kinematics(tiny, **kw), cablesag.inverse_kinematics(point, **kw)
    for name in cables.MODEL_NAMES:
        assert np.abs(a[name].L0 - b[name].L0).max() < 1e-8, name
        assert np.abs(a[name].exit_points - point.anchors).max() < 3e-9


def test_without_pulleys_the_new_fields_are_the_point_models():
    cogiro = cablesag.load_robot("cogiro")
    com = np.array([[0.0, 0.0, 1.0], [4.0, -3.6, 1.0], [-2.0, 1.0, 0.6]])
    for analysis in ("simplified", "massless", "exact"):
        ik = cablesag.inverse_kinematics(cogiro, com=com, mass=210.0, model="all",
                                         analysis=analysis)  # fmt: skip
        zero = cablesag.inverse_kinematics(cogiro.with_pulleys(0.0, (0, 0, 1)), com=com,
                                           mass=210.0, model="all", analysis=analysis)  # fmt: skip
        for name, r in ik.items():
            assert r.exit_points.shape == (3, 8, 3) and (r.exit_points == cogiro.anchors).all()
            assert (r.wrap == 0).all() and r.L0_free is r.L0
            assert (r.statics.exit_points == cogiro.anchors).all() and (r.statics.wrap == 0).all()
            for field in ("L0", "H", "V", "tension_A", "tension_B", "nu", "eta", "L0_free"):
                assert np.array_equal(getattr(zero[name], field), getattr(r, field),
                                      equal_nan=True)  # fmt: skip
        one = cablesag.inverse_kinematics(cogiro, com=com[0], mass=210.0, analysis=analysis)
        assert one.exit_points.shape == (8, 3) and one.wrap.shape == (8,)


def test_batches_shapes_and_infeasible_poses(robot, rng):
    com = np.concatenate([TABLE_I_COM[:2], [[0.0, 0.0, 5.3]]])  # the last one infeasible
    ik = cablesag.inverse_kinematics(robot, com=com.reshape(3, 1, 3), mass=TABLE_I_MASS)
    assert ik.exit_points.shape == (3, 1, 8, 3) and ik.L0_free.shape == (3, 1, 8)
    assert not ik.feasible[2, 0] and np.isnan(ik.exit_points[2, 0]).all()
    assert np.isnan(ik.wrap[2, 0]).all() and np.isnan(ik.L0_free[2, 0]).all()
    assert np.isfinite(ik.exit_points[:2]).all()
    one = cablesag.inverse_kinematics(robot, com=com[1], mass=TABLE_I_MASS)
    assert one.exit_points.shape == (8, 3)
    assert np.array_equal(one.exit_points, ik.exit_points[1, 0])
    assert np.array_equal(one.L0, ik.L0[1, 0])
    empty = cablesag.inverse_kinematics(robot, com=np.zeros((0, 3)), mass=TABLE_I_MASS)
    assert empty.exit_points.shape == (0, 8, 3) and empty.wrap.shape == (0, 8)


def test_large_batches_run_in_chunks_with_the_same_answers(robot, rng):
    com = rng.uniform([-4.0, -3.0, 0.3], [4.0, 3.0, 2.5], (2100, 3))  # > 2 chunks of 1024
    ik = cablesag.inverse_kinematics(robot, com=com, mass=300.0, model="all")
    assert ik["elastic-catenary"].feasible.mean() > 0.9
    for k in (0, 1500, 2099):
        one = cablesag.inverse_kinematics(robot, com=com[k], mass=300.0, model="all")
        for name in ("hefty-r2", "elastic-catenary", "massless"):
            for field in ("L0", "exit_points", "wrap", "L0_free", "H"):
                assert np.array_equal(getattr(one[name], field), getattr(ik[name], field)[k],
                                      equal_nan=True)  # fmt: skip


def test_mixed_entry_directions_and_the_qp_method(caspr_models):
    robot = cablesag.load_robot(
        caspr_models / "CUCableRobot" / "CUHK_CUCableRobot_cables.xml", EA=1e5, w=0.1
    )
    assert set(robot.pulleys.entry[:, 2]) == {1.0, -1.0}
    position = np.array([[1.49, 0.99, 1.06], [0.9, 1.45, 0.76]])
    for method in ("polygon", "qp"):
        ik = cablesag.inverse_kinematics(robot, position=position, model="elastic-catenary",
                                         method=method)  # fmt: skip
        assert ik.feasible.all(), ik.reason
        B = attachment_points(robot, ik)
        A, e = robot.anchors, robot.pulleys.entry
        for k in range(2):
            for i in range(robot.m):
                x = ik.exit_points[k, i]
                c = pulley_centre(A[i], e[i], robot.pulleys.radius[i], x)
                d = B[k, i] - x
                ref = moorpy_forward(math.hypot(*d[:2]), d[2], ik.L0_free[k, i], 1e5, 0.1)
                assert ref.ok and abs(ref.H - ik.H[k, i]) < 1e-9 * ref.tension_B
                h = np.array([d[0], d[1], 0.0]) / math.hypot(*d[:2])
                direction = ref.H * h + (ref.V - 0.1 * ik.L0_free[k, i]) * Z
                assert angle(direction, tangent(A[i], e[i], c, ik.wrap[k, i])) < 1e-9


def test_bounds_on_the_tension_at_B_over_pulleys(robot):
    s = cablesag.tension_distribution(robot, com=TABLE_I_COM, mass=500.0, bounds="tension_B")
    assert s.feasible.all()
    assert (s.tension_B >= robot.tension_min - 1e-6).all()
    assert (s.tension_B <= robot.tension_max + 1e-6).all()


def test_a_pose_inside_a_pulley_is_refused_naming_the_cable(robot):
    # the platform origin such that B of cable 0 falls 2 cm from its anchor
    anchor, b = robot.anchors[0], robot.attachments[0]
    position = anchor + np.array([0.02, 0.0, -0.01]) - b
    with pytest.raises(ValueError, match=r"B of cable 0 \('cable 1'\).*inside or on its pulley"):
        cablesag.tension_distribution(robot, position=position, analysis="massless")


def test_drawn_profiles_start_at_each_models_exit_point(robot, table):
    for name in ("massless", "hefty-r2", "elastic-catenary"):
        ik = table["simplified"][name]
        prof = cable_profiles(robot, ik, n=21)
        assert prof.shape == (12, 8, 21, 3)
        np.testing.assert_allclose(prof[..., 0, :], ik.exit_points, rtol=0, atol=1e-12)
        np.testing.assert_allclose(prof[..., -1, :], attachment_points(robot, ik), atol=1e-9)
