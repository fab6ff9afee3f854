"""``cablesag robots``, ``cablesag show`` and the 3D drawing of a robot."""

from __future__ import annotations

import numpy as np
import pytest

from cablesag import geometry
from cablesag.cli.main import main
from cablesag.plotting import robot3d, style
from cablesag.robot import load_robot


def test_robots_lists_every_builtin(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    assert "cogiro" in out and "fast" in out and "91.058" in out and "30091.8" in out


def test_show_prints_cables_limits_and_mass(capsys):
    assert main(["show", "cogiro"]) == 0
    out = capsys.readouterr().out
    for text in (
        "91.058 kg",
        "287178.5 N",
        "0.62784 N/m",
        "5000 N",
        "-7.1775 -5.4361 5.3911",
        "-0.5045 -0.3463 0.9976",
    ):
        assert text in out


def test_show_at_a_pose_gives_the_chords(capsys):
    robot = load_robot("cogiro")
    assert (
        main(["show", "cogiro", "--com", "0.5", "0", "2", "--euler", "0", "0", "10", "--degrees"])
        == 0
    )
    out = capsys.readouterr().out
    euler = np.deg2rad([0.0, 0.0, 10.0])
    g = geometry.cable_geometry(robot, geometry.position_from_com(robot, [0.5, 0, 2], euler), euler)
    assert all(f"{length:.4f}" in out for length in g.L)
    assert "centre of mass (0.5000 0.0000 2.0000) m" in out


def test_show_a_caspr_model_needs_cable_properties(capsys, caspr_models):
    path = str(caspr_models / "IPAnema_2" / "IPAnema_2_cables.xml")
    assert main(["show", path]) == 2
    assert "--EA and --w" in capsys.readouterr().err
    assert main(["show", path, "--EA", "1e5", "--w", "0.1"]) == 0
    assert "ipanema_2" in capsys.readouterr().out


def test_show_plot_writes_a_png(tmp_path, capsys):
    path = tmp_path / "fig" / "cogiro.png"
    assert main(["show", "cogiro", "--position", "0", "0", "2", "--plot", str(path)]) == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 20_000
    assert main(["show", "cogiro", "--plot", str(tmp_path / "x.jpg")]) == 2
    assert "must end in .png" in capsys.readouterr().err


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
