"""``cablesag robots`` and ``cablesag show``: the robots listed, a robot's summary and chords."""

from __future__ import annotations

import numpy as np

from cablesag import geometry
from cablesag.cli.main import main
from cablesag.pulleys import straight_exits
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


def test_robots_lists_cogiro_with_its_pulleys(capsys):
    assert main(["robots"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if "cogiro" in line]
    assert any("cogiro-pulleys" in row and "0.05" in row for row in rows)
    assert any("cogiro " in row and " - " in row for row in rows)


def test_show_lists_the_pulleys_and_where_the_cables_leave_them(capsys, caspr_models):
    assert main(["show", "cogiro-pulleys"]) == 0
    out = capsys.readouterr().out
    assert "pulleys (every cable)" in out and "radius 0.05 m" in out
    assert "(0.000 0.000 1.000)" in out
    robot = load_robot("cogiro-pulleys")
    assert main(["show", "cogiro-pulleys", "--com", "2", "1", "1"]) == 0
    out = capsys.readouterr().out
    g = geometry.cable_geometry(robot, geometry.position_from_com(robot, [2, 1, 1], np.zeros(3)))
    exits = straight_exits(robot, g.B)
    for i in range(robot.m):
        assert " ".join(f"{v:.4f}" for v in exits.exit_points[i]) in out
        assert f"{np.rad2deg(exits.wrap[i]):.2f}" in out and f"{exits.chord[i]:.4f}" in out
    # Pulleys that differ per cable get their own columns.
    path = str(caspr_models / "CUCableRobot" / "CUHK_CUCableRobot_cables.xml")
    assert main(["show", path, "--EA", "1e5", "--w", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "pulley r [m]" in out and "0.000 0.000 -1.000" in out
