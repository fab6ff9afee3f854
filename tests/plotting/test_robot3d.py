"""The 3D drawing of a robot: straight chords from A to B, or the cable profiles given."""

from __future__ import annotations

import numpy as np
import pytest

from cablesag import geometry, pulleys
from cablesag.plotting import robot3d, style
from cablesag.robot import load_robot


def _cable_lines(fig, robot):
    ax = fig.axes[0]
    colours = {style.cable_color(i) for i in range(robot.m)}
    return [line for line in ax.lines if line.get_color() in colours and len(line.get_xdata())]


def test_drawing_shows_straight_chords_from_A_to_B():
    robot = load_robot("cogiro")
    position, euler = np.array([1.0, -0.5, 2.0]), np.array([0.1, -0.05, 0.2])
    fig = robot3d.plot_robot(robot, position, euler)
    lines = _cable_lines(fig, robot)
    assert len(lines) == robot.m
    B = geometry.cable_geometry(robot, position, euler).B
    for i, line in enumerate(lines):
        x, y, z = line.get_data_3d()
        np.testing.assert_allclose([x[0], y[0], z[0]], robot.anchors[i], atol=1e-12)
        np.testing.assert_allclose([x[-1], y[-1], z[-1]], B[i], atol=1e-12)


def test_drawing_uses_given_profiles_and_checks_them():
    robot = load_robot("fast")  # coplanar, shared attachment points: a flat platform
    position = robot3d.default_position(robot)
    B = geometry.cable_geometry(robot, position).B
    t = np.linspace(0, 1, 11)[:, None]
    sag = 5.0 * np.sin(np.pi * t) * np.array([0, 0, -1.0])
    profiles = robot.anchors[:, None, :] * (1 - t) + B[:, None, :] * t + sag
    fig = robot3d.plot_robot(robot, profiles=profiles)
    lines = _cable_lines(fig, robot)
    for i, line in enumerate(lines):
        np.testing.assert_allclose(np.stack(line.get_data_3d(), axis=1), profiles[i], atol=1e-12)
    with pytest.raises(ValueError, match=r"profiles must hold one curve per cable \(6\), got 5"):
        robot3d.plot_robot(robot, profiles=profiles[:5])
    with pytest.raises(ValueError, match=r"profiles\[0\] must have shape \(n, 3\)"):
        robot3d.plot_robot(robot, profiles=profiles[..., :2])


def test_drawing_shows_the_pulleys_and_the_cables_leaving_them():
    robot = load_robot("cogiro-pulleys").with_pulleys(0.4, (0.0, 0.0, 1.0))  # large, to see
    position = np.array([1.0, -0.5, 2.0])
    B = geometry.cable_geometry(robot, position).B
    exits = pulleys.straight_exits(robot, B)
    fig = robot3d.plot_robot(robot, position)
    lines = _cable_lines(fig, robot)
    assert len(lines) == robot.m
    for i, line in enumerate(lines):
        points = np.stack(line.get_data_3d(), axis=1)
        np.testing.assert_allclose(points[0], robot.anchors[i], atol=1e-12)
        np.testing.assert_allclose(points[-1], B[i], atol=1e-12)
        np.testing.assert_allclose(points[-2], exits.exit_points[i], atol=1e-12)
        on_pulley = points[:-1]  # A over the pulley to the exit point, all on the circle
        radius = np.linalg.norm(on_pulley - exits.centres[i], axis=1)
        np.testing.assert_allclose(radius, 0.4, rtol=1e-12)
        assert len(on_pulley) > 10  # drawn as an arc, not a chord
    ax = fig.axes[0]
    circles = [line for line in ax.lines if line.get_color() == style.FRAME_COLOR]
    full = [c for c in circles if len(c.get_xdata()) > 50]
    assert len(full) == robot.m
    labels = ax.get_legend_handles_labels()[1]
    assert "pulleys" in labels and "cables (straight, over the pulleys)" in labels
    # Given free spans, the cable on the pulley runs to their first point.
    t = np.linspace(0.0, 1.0, 5)[:, None]
    spans = exits.exit_points[:, None, :] * (1 - t) + B[:, None, :] * t
    fig = robot3d.plot_robot(robot, position, profiles=spans)
    for i, line in enumerate(_cable_lines(fig, robot)):
        points = np.stack(line.get_data_3d(), axis=1)
        np.testing.assert_allclose(points[-5:], spans[i], atol=1e-12)
        np.testing.assert_allclose(points[0], robot.anchors[i], atol=1e-12)
