"""``cablesag robots`` and ``cablesag show``: the robots listed, a robot's summary and chords."""

from __future__ import annotations

import numpy as np

from cablesag import geometry
from cablesag.cli.main import main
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
