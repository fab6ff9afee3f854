"""The straight cable over a swivel pulley (CASPR's construction): the compiled kernels and
`cablesag.pulleys.straight_exits` against two independent constructions, on CAROCA's,
CUCableRobot's and cogiro-pulleys' poses and on every side of a pulley."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cablesag import geometry
from cablesag._core import pulleys as kernels
from cablesag.pulleys import straight_exits
from cablesag.robot import load_robot
from references.paper import TABLE_I_COM
from references.pulley_ref import caspr_exit, tangency_exit


def _poses(rng, lower, upper, n, tilt):
    """n random platform origins in a box and orientations up to ``tilt`` [rad]."""
    return rng.uniform(lower, upper, (n, 3)), rng.uniform(-tilt, tilt, (n, 3))


@pytest.fixture(scope="module")
def robots_and_B(caspr_models):
    """Three robots with pulleys and attachment points B (N, m, 3) at poses inside them."""
    rng = np.random.default_rng(20131103)
    cogiro = load_robot("cogiro-pulleys")
    caroca = load_robot(
        caspr_models / "CAROCA" / "CAROCA_cables.xml",
        EA=1e5,
        w=0.1,
        cable_set="with_rotating_pulleys",
    )
    cu = load_robot(caspr_models / "CUCableRobot" / "CUHK_CUCableRobot_cables.xml", EA=1e5, w=0.1)
    table = geometry.position_from_com(cogiro, TABLE_I_COM, np.zeros(3))
    p, e = _poses(rng, [-5.0, -3.5, 0.2], [5.0, 3.5, 3.0], 30, 0.2)
    cases = {
        "cogiro-pulleys": (
            cogiro,
            np.concatenate(
                [
                    geometry.cable_geometry(cogiro, table, np.zeros(3)).B,
                    geometry.cable_geometry(cogiro, p, e).B,
                ]
            ),
        )
    }
    p, e = _poses(rng, [-1.2, -2.0, 0.3], [1.2, 2.0, 2.5], 30, 0.2)
    cases["caroca"] = (caroca, geometry.cable_geometry(caroca, p, e).B)
    p, e = _poses(rng, [0.5, 0.5, 0.4], [1.7, 1.7, 1.6], 30, 0.3)
    cases["cucablerobot"] = (cu, geometry.cable_geometry(cu, p, e).B)
    return cases


def _references(robot, B):
    """Exit points, wraps and centres of both references, shape (N, m, ...)."""
    out = {"caspr": ([], [], []), "tangency": ([], [], [])}
    for pose in B:
        for name, ref in (("caspr", caspr_exit), ("tangency", tangency_exit)):
            rows = [
                ref(robot.anchors[i], robot.pulleys.entry[i], robot.pulleys.radius[i], pose[i])
                for i in range(robot.m)
            ]
            for k in range(3):
                out[name][k].append([row[k] for row in rows])
    return {name: tuple(np.array(v) for v in values) for name, values in out.items()}


@pytest.mark.parametrize("name", ["cogiro-pulleys", "caroca", "cucablerobot"])
def test_exit_points_and_lengths_equal_both_references(robots_and_B, name):
    robot, B = robots_and_B[name]
    got = straight_exits(robot, B)
    for ref_name, (X, wrap, C) in _references(robot, B).items():
        np.testing.assert_allclose(got.exit_points, X, rtol=0, atol=1e-9, err_msg=ref_name)
        np.testing.assert_allclose(got.centres, C, rtol=0, atol=1e-12, err_msg=ref_name)
        np.testing.assert_allclose(got.wrap, wrap, rtol=0, atol=1e-9, err_msg=ref_name)
        radius = robot.pulleys.radius
        length = radius * wrap + np.linalg.norm(B - X, axis=-1)
        np.testing.assert_allclose(got.arc + got.chord, length, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got.arc, robot.pulleys.radius * got.wrap, rtol=1e-15, atol=0)
    # Suspended robots wrap between 90 and 180 degrees (CUCableRobot's lower pulleys too,
    # entering downwards with the platform above them).
    assert np.all((got.wrap > np.pi / 2) & (got.wrap < np.pi))


def _around_a_pulley(rng, n):
    """Random pulleys (tilted axes included) and points B on every side of them."""
    A = rng.uniform(-2.0, 2.0, (n, 3))
    entry = rng.normal(size=(n, 3))
    entry /= np.linalg.norm(entry, axis=1, keepdims=True)
    radius = rng.uniform(0.01, 0.3, n)
    # Directions over the whole sphere, at distances from just outside the circle to 30 m.
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    B = A + direction * rng.uniform(2.05, 100.0, (n, 1)) * radius[:, None]
    B[: n // 4] = A[: n // 4] + direction[: n // 4] * rng.uniform(3.0, 30.0, (n // 4, 1))
    # Below a pulley that is entered upwards, closer to the axis than the centre: past 180 deg.
    k = slice(n // 4, n // 2)
    below = -entry[k] * rng.uniform(1.0, 20.0, (n // 4, 1))
    side = np.cross(entry[k], rng.normal(size=(n // 4, 3)))
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    B[k] = A[k] + below + side * rng.uniform(0.05, 0.95, (n // 4, 1)) * radius[k, None]
    # Just upstream of the entry point, between the circle and the incoming cable: nearly a
    # full turn.
    k = slice(n // 2, n // 2 + n // 8)
    centre_dir = np.cross(entry[k], rng.normal(size=(n // 8, 3)))
    centre_dir /= np.linalg.norm(centre_dir, axis=1, keepdims=True)  # from A towards C
    phi = -rng.uniform(0.05, 1.0, n // 8)  # the angle of B about C, from A, backwards
    D = radius[k] * (1.0 + rng.uniform(0.05, 0.95, n // 8) * (1.0 / np.cos(phi) - 1.0))
    C = A[k] + radius[k, None] * centre_dir
    B[k] = C + D[:, None] * (np.cos(phi)[:, None] * -centre_dir + np.sin(phi)[:, None] * entry[k])
    return A, entry, radius, B


def test_every_side_of_a_pulley_and_wraps_past_180_degrees(rng):
    A, entry, radius, B = _around_a_pulley(rng, 400)
    wraps = []
    for i in range(len(A)):
        status, c, x, wrap, arc, chord = kernels.straight_exit(
            tuple(A[i]), tuple(entry[i]), float(radius[i]), tuple(B[i])
        )
        assert status == kernels.OK
        for ref in (caspr_exit, tangency_exit):
            X, w_ref, C = ref(A[i], entry[i], radius[i], B[i])
            np.testing.assert_allclose(x, X, rtol=0, atol=1e-9 * max(1.0, np.abs(B[i]).max()))
            np.testing.assert_allclose(c, C, rtol=0, atol=1e-12)
            assert abs(wrap - w_ref) < 1e-9
        # On the circle, in the plane of the axis and B, and tangent towards B.
        x, c = np.array(x), np.array(c)
        assert abs(np.linalg.norm(x - c) - radius[i]) < 1e-12
        normal = np.cross(entry[i], B[i] - A[i])
        assert abs(np.dot(x - A[i], normal / np.linalg.norm(normal))) < 1e-12
        assert abs(np.dot(x - c, B[i] - x)) < 1e-12 * max(1.0, chord)
        assert abs(chord - np.linalg.norm(B[i] - x)) < 1e-12 * max(1.0, chord)
        assert arc == radius[i] * wrap
        wraps.append(wrap)
    wraps = np.array(wraps)
    assert wraps.min() < 0.1 and wraps.max() > 6.0  # from nearly none to nearly a full turn
    assert np.all(wraps[100:200] > np.pi)  # the cables hanging back on the entry side
    assert np.all(wraps[200:250] > 2 * np.pi - 2.0)


def test_derivatives_equal_finite_differences_of_the_reference(rng):
    A, entry, radius, B = _around_a_pulley(rng, 160)
    for i in range(len(A)):
        out = kernels.straight_exit_derivatives(
            tuple(A[i]), tuple(entry[i]), float(radius[i]), tuple(B[i])
        )
        status, _, x, _, _, chord, dx, dw = out
        assert status == kernels.OK
        # Steps small against the lengths over which the construction bends.
        axis = np.linalg.norm(np.cross(entry[i], B[i] - A[i]))
        h = 1e-4 * min(chord, axis, radius[i])
        dx, dw = np.array(dx), np.array(dw)
        fd_x = np.empty((3, 3))
        fd_w = np.empty(3)
        for k in range(3):
            step = np.zeros(3)
            step[k] = h
            xp, wp, _ = caspr_exit(A[i], entry[i], radius[i], B[i] + step)
            xm, wm, _ = caspr_exit(A[i], entry[i], radius[i], B[i] - step)
            fd_x[:, k] = (xp - xm) / (2 * h)
            fd_w[k] = (wp - wm) / (2 * h)
        scale = max(1.0, np.abs(fd_x).max())
        np.testing.assert_allclose(dx, fd_x, rtol=0, atol=2e-6 * scale)
        np.testing.assert_allclose(dw, fd_w, rtol=0, atol=2e-6 * max(1.0, np.abs(fd_w).max()))
        # The length from the anchor grows along the free cable's direction: d(arc + chord)/dB
        # is the unit vector from the exit point to B.
        unit = (B[i] - np.array(x)) / chord
        np.testing.assert_allclose(
            radius[i] * dw + _dchord(A[i], entry[i], radius[i], B[i], h), unit, rtol=0, atol=1e-6
        )


def _dchord(A, entry, radius, B, h):
    """d(free chord)/dB by central differences of the tangency reference."""
    out = np.empty(3)
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        xp, _, _ = tangency_exit(A, entry, radius, B + step)
        xm, _, _ = tangency_exit(A, entry, radius, B - step)
        out[k] = (np.linalg.norm(B + step - xp) - np.linalg.norm(B - step - xm)) / (2 * h)
    return out


@pytest.mark.parametrize("name", ["cogiro-pulleys", "caroca", "cucablerobot"])
def test_a_tiny_pulley_gives_the_point_models_chords(robots_and_B, name):
    robot, B = robots_and_B[name]
    point = np.linalg.norm(B - robot.anchors, axis=-1)
    tiny = straight_exits(robot.with_pulleys(1e-9, robot.pulleys.entry), B)
    np.testing.assert_allclose(tiny.chord, point, rtol=0, atol=1e-8)
    np.testing.assert_allclose(tiny.arc + tiny.chord, point, rtol=0, atol=1e-8)
    np.testing.assert_allclose(tiny.exit_points, np.broadcast_to(robot.anchors, B.shape), atol=3e-9)
    # Radius 0 (and no pulleys at all) is the point model exactly.
    for none in (robot.with_pulleys(0.0, robot.pulleys.entry), robot.without_pulleys()):
        zero = straight_exits(none, B, derivatives=True)
        assert np.array_equal(zero.exit_points, np.broadcast_to(robot.anchors, B.shape))
        np.testing.assert_allclose(zero.chord, point, rtol=1e-15, atol=0)
        assert np.all(zero.wrap == 0.0) and np.all(zero.arc == 0.0)
        assert np.all(zero.dexit_dB == 0.0) and np.all(zero.dwrap_dB == 0.0)


@pytest.mark.parametrize("batch", [(), (1,), (5,), (2, 3, 4)])
def test_batches_equal_a_loop_of_the_scalar_kernel(rng, batch):
    robot = load_robot("cogiro-pulleys").with_pulleys(
        rng.uniform(0.0, 0.1, 8), rng.normal(size=(8, 3)) + np.array([0.0, 0.0, 3.0])
    )
    p, e = _poses(rng, [-4.0, -3.0, 0.5], [4.0, 3.0, 2.5], math.prod(batch) or 1, 0.2)
    B = geometry.cable_geometry(robot, p, e).B.reshape(*batch, 8, 3)
    got = straight_exits(robot, B, derivatives=True)
    assert got.exit_points.shape == (*batch, 8, 3) and got.wrap.shape == (*batch, 8)
    assert got.dexit_dB.shape == (*batch, 8, 3, 3) and got.dwrap_dB.shape == (*batch, 8, 3)
    assert straight_exits(robot, B).dexit_dB is None
    flat_B = B.reshape(-1, 8, 3)
    for n in range(flat_B.shape[0]):
        for i in range(8):
            _, c, x, wrap, arc, chord, dx, dw = kernels.straight_exit_derivatives(
                tuple(robot.anchors[i]),
                tuple(robot.pulleys.entry[i]),
                float(robot.pulleys.radius[i]),
                tuple(flat_B[n, i]),
            )
            index = (*np.unravel_index(n, batch), i) if batch else (i,)
            assert np.array_equal(got.exit_points[index], x)
            assert np.array_equal(got.centres[index], c)
            assert (got.wrap[index], got.arc[index], got.chord[index]) == (wrap, arc, chord)
            assert np.array_equal(got.dexit_dB[index], dx)
            assert np.array_equal(got.dwrap_dB[index], dw)
    # The parallel kernel gives the same bits as the one-core kernel.
    args = (
        np.ascontiguousarray(robot.anchors),
        np.ascontiguousarray(robot.pulleys.entry),
        np.ascontiguousarray(robot.pulleys.radius),
        np.ascontiguousarray(flat_B),
        True,
    )
    for a, b in zip(
        kernels.straight_exits(*args), kernels.straight_exits_serial(*args), strict=True
    ):
        assert np.array_equal(a, b)


def test_impossible_points_are_refused_naming_cable_pose_and_reason():
    robot = load_robot("cogiro-pulleys")
    B = geometry.cable_geometry(robot, np.array([[0.0, 0.0, 1.0]] * 3), np.zeros(3)).B.copy()
    B[2, 5] = robot.anchors[5] - [0.0, 0.0, 3.0]  # right below the anchor: on the axis
    with pytest.raises(
        ValueError,
        match=r"B of cable 5 \('cable 6'\) at pose \(2,\), .* lies on the swivel axis of its "
        r"pulley .*: the pulley's plane, and so its exit point, is undefined",
    ):
        straight_exits(robot, B)
    B[2, 5] = robot.anchors[5] + [0.03, 0.0, 0.0]  # inside the circle of radius 0.05 m
    with pytest.raises(
        ValueError, match=r"cable 5 .* lies inside or on its pulley's circle \(radius 0.05 m"
    ):
        straight_exits(robot, B)
    with pytest.raises(ValueError, match=r"B must have shape \(\.\.\., 8, 3\)"):
        straight_exits(robot, B[:, :7])
    B[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match=r"B must be finite \[m\]"):
        straight_exits(robot, B)
    # The kernels report rather than raise.
    a, e = tuple(robot.anchors[0]), (0.0, 0.0, 1.0)
    assert kernels.straight_exit(a, e, 0.05, (a[0], a[1], a[2] - 2.0))[0] == kernels.ON_AXIS
    assert kernels.straight_exit(a, e, 0.05, (a[0] + 0.05, a[1], a[2]))[0] == kernels.INSIDE
    assert kernels.straight_exit(a, e, 0.05, (a[0] + 0.02, a[1], a[2] + 0.01))[0] == kernels.INSIDE
