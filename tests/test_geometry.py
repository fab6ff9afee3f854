"""Rotations, poses, cable planes, wrench matrix and external wrench against independent checks."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cablesag import geometry as geo
from cablesag.robot import Robot, load_robot


@pytest.fixture(scope="module")
def cogiro() -> Robot:
    return load_robot("cogiro")


def _poses(rng, batch, robot):
    """Random platform origins near the middle of the workspace and moderate angles."""
    position = rng.uniform([-3, -2, 1], [3, 2, 3], (*batch, 3))
    euler = rng.uniform(-0.3, 0.3, (*batch, 3))
    return position, euler


def test_rotation_matches_scipy_intrinsic_xyz(rng):
    euler = rng.uniform(-np.pi, np.pi, (50, 3))
    np.testing.assert_allclose(
        geo.rotation_from_euler(euler),
        Rotation.from_euler("XYZ", euler).as_matrix(),
        rtol=0,
        atol=1e-14,
    )
    # R = Rx(a) Ry(b) Rz(c) built from the three elementary rotations.
    a, b, c = euler[0]
    Rx = Rotation.from_rotvec([a, 0, 0]).as_matrix()
    Ry = Rotation.from_rotvec([0, b, 0]).as_matrix()
    Rz = Rotation.from_rotvec([0, 0, c]).as_matrix()
    np.testing.assert_allclose(geo.rotation_from_euler(euler[0]), Rx @ Ry @ Rz, atol=1e-14)
    np.testing.assert_allclose(
        geo.rotation_from_euler(np.rad2deg(euler), degrees=True),
        geo.rotation_from_euler(euler),
        atol=1e-14,
    )
    assert geo.rotation_from_euler([0.1, 0.2, 0.3]).shape == (3, 3)


def test_euler_round_trip_including_gimbal_lock(rng):
    euler = rng.uniform([-np.pi, -np.pi / 2, -np.pi], [np.pi, np.pi / 2, np.pi], (2, 40, 3))
    np.testing.assert_allclose(
        geo.euler_from_rotation(geo.rotation_from_euler(euler)), euler, rtol=0, atol=1e-9
    )
    for b in (np.pi / 2, -np.pi / 2):
        R = geo.rotation_from_euler([0.4, b, 0.25])
        back = geo.euler_from_rotation(R)
        assert back[2] == 0.0
        np.testing.assert_allclose(geo.rotation_from_euler(back), R, atol=1e-12)


def test_non_rotations_are_refused():
    with pytest.raises(ValueError, match=r"R must be rotation matrices .* det = -1"):
        geo.euler_from_rotation(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match=r"euler must have shape \(\.\.\., 3\)"):
        geo.rotation_from_euler([0.1, 0.2])
    with pytest.raises(ValueError, match="euler must be finite"):
        geo.rotation_from_euler([0.1, np.nan, 0.0])


def test_euler_rate_matrix_against_finite_differences(rng):
    euler = rng.uniform(-1, 1, (10, 3))
    rates = rng.normal(size=(10, 3))
    dt = 1e-6
    R_plus = geo.rotation_from_euler(euler + dt * rates)
    R_minus = geo.rotation_from_euler(euler - dt * rates)
    Rdot = (R_plus - R_minus) / (2 * dt)
    skew = Rdot @ np.swapaxes(geo.rotation_from_euler(euler), -1, -2)
    omega = np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=-1)
    np.testing.assert_allclose(
        geo.angular_velocity_from_euler_rates(euler, rates), omega, rtol=0, atol=1e-8
    )
    np.testing.assert_allclose(geo.euler_rate_matrix(np.zeros(3)), np.eye(3), atol=0)


def test_com_and_position_are_inverse_and_follow_the_rotation(rng, cogiro):
    position, euler = _poses(rng, (4, 5), cogiro)
    com = geo.com_from_position(cogiro, position, euler)
    R = Rotation.from_euler("XYZ", euler.reshape(-1, 3)).as_matrix().reshape(4, 5, 3, 3)
    np.testing.assert_allclose(
        com, position + np.einsum("...ij,j->...i", R, cogiro.com), atol=1e-14
    )
    np.testing.assert_allclose(geo.position_from_com(cogiro, com, euler), position, atol=1e-14)
    np.testing.assert_allclose(geo.position_from_com(cogiro, com, rotation=R), position, atol=1e-14)
    # Without rotation the offset is the centre of mass itself.
    np.testing.assert_allclose(geo.position_from_com(cogiro, [0, 0, 2.0]), [0.034, 0.013, 1.736])


@pytest.mark.parametrize("batch", [(), (7,), (2, 3, 4)])
def test_batch_geometry_and_wrench_matrix_equal_a_loop_over_single_poses(rng, cogiro, batch):
    position, euler = _poses(rng, batch, cogiro)
    g = geo.cable_geometry(cogiro, position, euler)
    W = geo.wrench_matrix(g)
    assert g.B.shape == (*batch, 8, 3) and g.L.shape == (*batch, 8) and W.shape == (*batch, 6, 8)
    for index in np.ndindex(*batch):
        p, e = position[index], euler[index]
        R = Rotation.from_euler("XYZ", e).as_matrix()
        W_single = np.empty((6, 8))
        for i in range(8):
            Rb = R @ cogiro.attachments[i]
            B = p + Rb
            d = cogiro.anchors[i] - B
            u = d / np.linalg.norm(d)
            W_single[:3, i] = u
            W_single[3:, i] = np.cross(Rb, u)
            np.testing.assert_allclose(g.B[index][i], B, atol=1e-13)
            np.testing.assert_allclose(g.L[index][i], np.linalg.norm(d), rtol=1e-14)
            np.testing.assert_allclose(g.x_b[index][i], np.hypot(d[0], d[1]), rtol=1e-14)
            np.testing.assert_allclose(g.z_b[index][i], -d[2], rtol=1e-14)
        np.testing.assert_allclose(W[index], W_single, rtol=0, atol=1e-14)
        single = geo.wrench_matrix(geo.cable_geometry(cogiro, p, e))
        np.testing.assert_array_equal(W[index], single)


def test_cable_plane_reconstructs_the_chord(rng, cogiro):
    position, euler = _poses(rng, (30,), cogiro)
    g = geo.cable_geometry(cogiro, position, euler)
    ez = np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(
        g.A + g.x_b[..., None] * g.h + g.z_b[..., None] * ez, g.B, atol=1e-13
    )
    np.testing.assert_allclose(
        g.B + g.L[..., None] * g.u, np.broadcast_to(g.A, g.B.shape), atol=1e-13
    )
    np.testing.assert_allclose(np.linalg.norm(g.u, axis=-1), 1.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(g.h, axis=-1), 1.0, atol=1e-15)
    assert np.all(g.h[..., 2] == 0) and np.all(g.x_b >= 0)
    assert np.all(g.z_b < 0)  # CoGiRo is suspended: every B below its A


def test_position_and_orientation_broadcast(rng, cogiro):
    position = rng.uniform(-1, 1, (5, 1, 3)) + np.array([0.0, 0.0, 2.0])
    euler = rng.uniform(-0.2, 0.2, (4, 3))
    g = geo.cable_geometry(cogiro, position, euler)
    assert g.L.shape == (5, 4, 8) and g.R.shape == (5, 4, 3, 3)
    g_rot = geo.cable_geometry(cogiro, position, rotation=geo.rotation_from_euler(euler))
    np.testing.assert_array_equal(g_rot.u, g.u)


def test_vertical_cable_has_a_defined_plane():
    anchors = np.array([[0.0, 0.0, 5.0], [3, 0, 5], [0, 3, 5], [-3, 0, 5], [0, -3, 5], [2, 2, 5]])
    robot = Robot("v", anchors, np.zeros((6, 3)), 1e5, 0.1, 1.0, 100.0, 1.0)
    g = geo.cable_geometry(robot, [0.0, 0.0, 1.0])
    assert g.x_b[0] == 0.0 and g.z_b[0] == -4.0 and g.L[0] == 4.0
    np.testing.assert_array_equal(g.h[0], [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(g.u[0], [0.0, 0.0, 1.0])
    # A tiny span keeps its true direction.
    g = geo.cable_geometry(robot, [0.0, 1e-13, 1.0])
    np.testing.assert_allclose(g.h[0], [0.0, 1.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"B of cable 0 \('cable 1'\) on its exit point"):
        geo.cable_geometry(robot, [[0.0, 0.0, 1.0], [0.0, 0.0, 5.0]])


def test_least_squares_tensions_balance_the_platform_about_any_point(rng, cogiro):
    mass = 210.0
    com = np.array([0.5, -0.4, 1.5])
    euler = np.array([0.05, -0.03, 0.1])
    position = geo.position_from_com(cogiro, com, euler)
    g = geo.cable_geometry(cogiro, position, euler)
    W = geo.wrench_matrix(g)
    w_ext = geo.external_wrench(cogiro, euler, mass=mass)
    tau = np.linalg.lstsq(W, -w_ext, rcond=None)[0]
    assert np.all((tau > cogiro.tension_min) & (tau < cogiro.tension_max)), tau  # feasible
    weight = mass * 9.81
    np.testing.assert_allclose(W @ tau + w_ext, 0.0, atol=1e-10 * weight)
    # First principles: forces along the chords and gravity at P_c, moments about the world
    # origin (a point other than the platform origin used by W).
    forces = tau[:, None] * (cogiro.anchors - g.B) / g.L[:, None]
    gravity = np.array([0.0, 0.0, -weight])
    np.testing.assert_allclose(forces.sum(axis=0) + gravity, 0.0, atol=1e-10 * weight)
    moment = np.cross(g.B, forces).sum(axis=0) + np.cross(com, gravity)
    np.testing.assert_allclose(moment, 0.0, atol=1e-9 * weight)


def test_external_wrench_batches_masses_and_applied_wrenches(rng, cogiro):
    euler = rng.uniform(-0.3, 0.3, (6, 3))
    mass = rng.uniform(100, 800, (6,))
    applied = rng.normal(size=(6, 6))
    w = geo.external_wrench(cogiro, euler, mass=mass, applied=applied)
    for k in range(6):
        R = Rotation.from_euler("XYZ", euler[k]).as_matrix()
        f = np.array([0.0, 0.0, -9.81 * mass[k]])
        expected = np.concatenate([f, np.cross(R @ cogiro.com, f)]) + applied[k]
        np.testing.assert_allclose(w[k], expected, rtol=1e-14, atol=1e-12)
    default = geo.external_wrench(cogiro)
    assert default.shape == (6,)
    np.testing.assert_allclose(default[2], -9.81 * cogiro.mass)
    assert geo.external_wrench(cogiro, mass=np.full((2, 3), 500.0)).shape == (2, 3, 6)
    with pytest.raises(
        ValueError, match=r"mass is the total moving mass .* got -5.0 \(at index 1\)"
    ):
        geo.external_wrench(cogiro, mass=[100.0, -5.0])
    with pytest.raises(ValueError, match=r"applied must have shape \(\.\.\., 6\)"):
        geo.external_wrench(cogiro, applied=[1.0, 2.0])


@pytest.mark.parametrize("batch", [(), (7,), (2, 3, 4)])
def test_rotations_and_rates_of_a_batch_equal_a_loop_over_single_orientations(rng, batch):
    e = rng.uniform(-np.pi, np.pi, (*batch, 3))
    R = geo.rotation_from_euler(e)
    E = geo.euler_rate_matrix(e)
    back = geo.euler_from_rotation(R)
    assert R.shape == E.shape == (*batch, 3, 3) and back.shape == (*batch, 3)
    for index in np.ndindex(*batch):
        one = geo.rotation_from_euler(e[index])
        np.testing.assert_allclose(
            one, Rotation.from_euler("XYZ", e[index]).as_matrix(), atol=1e-15
        )
        np.testing.assert_array_equal(R[index], one)
        np.testing.assert_array_equal(E[index], geo.euler_rate_matrix(e[index]))
        np.testing.assert_array_equal(back[index], geo.euler_from_rotation(one))


def test_empty_batches_give_empty_results(cogiro):
    """Zero poses are a batch like any other: empty arrays of the right shapes."""
    assert geo.rotation_from_euler(np.zeros((0, 3))).shape == (0, 3, 3)
    assert geo.euler_from_rotation(np.zeros((0, 3, 3))).shape == (0, 3)
    assert geo.euler_rate_matrix(np.zeros((2, 0, 3))).shape == (2, 0, 3, 3)
    g = geo.cable_geometry(cogiro, np.zeros((0, 3)))
    assert g.B.shape == (0, 8, 3) and g.L.shape == (0, 8) and g.batch_shape == (0,)
    assert geo.wrench_matrix(g).shape == (0, 6, 8)
    assert geo.external_wrench(cogiro, np.zeros((0, 3))).shape == (0, 6)
    assert geo.external_wrench(cogiro, mass=np.zeros(0)).shape == (0, 6)
    assert geo.position_from_com(cogiro, np.zeros((0, 3))).shape == (0, 3)
