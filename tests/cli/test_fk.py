"""``cablesag fk``: JSON keys and values, the table, and errors."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import cablesag
from cablesag.cli.main import main

COM = np.array([2.0, 1.0, 1.0])  # Table I, P10
MASS = 210.0


@pytest.fixture(scope="module")
def lengths():
    robot = cablesag.load_robot("cogiro")
    ik = cablesag.inverse_kinematics(
        robot,
        com=COM,
        mass=MASS,
        model="elastic-catenary",
        analysis="exact",
        nu_warn=math.inf,
        eta_warn=math.inf,
    )
    return [f"{v:.15g}" for v in ik.L0]


def test_json_returns_the_commanded_pose(capsys, lengths):
    code = main(["fk", "--lengths", *lengths, "--mass", str(MASS), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    for key in ("converged", "position", "com", "euler", "residual", "iterations", "H", "V"):
        assert key in data
    assert data["converged"] is True
    assert data["reason"] == "converged"
    np.testing.assert_allclose(data["com"], COM, rtol=0, atol=1e-7)
    np.testing.assert_allclose(data["euler"], 0.0, rtol=0, atol=1e-7)
    assert len(data["H"]) == len(data["V"]) == 8
    assert all(h > 0 for h in data["H"])
    assert data["residual"] <= 1e-10


def test_json_equals_the_library(capsys, lengths):
    robot = cablesag.load_robot("cogiro")
    code = main(
        ["fk", "--lengths", *lengths, "--mass", str(MASS), "--guess-com", "0", "0", "2", "--json"]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    fk = cablesag.forward_statics(
        robot, [float(v) for v in lengths], mass=MASS, guess_com=(0.0, 0.0, 2.0)
    )
    np.testing.assert_allclose(data["position"], fk.position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(data["H"], fk.H, rtol=1e-12)
    np.testing.assert_allclose(data["V"], fk.V, rtol=1e-12)
    assert data["iterations"] == int(fk.iterations)


def test_table_shows_pose_and_cables(capsys, lengths):
    code = main(["fk", "--lengths", *lengths, "--mass", str(MASS)])
    out = capsys.readouterr().out
    assert code == 0
    assert "converged" in out
    assert "cable 8" in out
    assert "2.000000" in out and "1.000000" in out  # the centre of mass, x and y


def test_failure_exit_code(capsys, lengths):
    # Three times too long: the platform would fall out of the frame.
    long = [f"{3 * float(v):.6f}" for v in lengths]
    code = main(["fk", "--lengths", *long, "--mass", str(MASS), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 1
    assert data["converged"] is False
    assert data["reason"] == "left bounds"


@pytest.mark.parametrize(
    ("lengths_given", "match"),
    [
        (["10"] * 7, r"L0 must have shape \(\.\.\., 8\)"),
        (["10"] * 7 + ["-1"], r"L0 must be > 0 \[m\]"),
        (["10"] * 7 + ["nan"], r"L0 must be finite"),
    ],
)
def test_bad_lengths_are_refused(capsys, lengths_given, match):
    code = main(["fk", "--lengths", *lengths_given, "--mass", "210"])
    err = capsys.readouterr().err
    assert code == 2
    assert re.search(match, err), err


def test_bad_mass_is_refused(capsys, lengths):
    code = main(["fk", "--lengths", *lengths, "--mass", "0"])
    assert code == 2
    assert (
        "mass is the total moving mass (platform and payload) [kg] and must be >= the "
        "platform's own mass 91.058 kg of robot 'cogiro', got 0.0" in capsys.readouterr().err
    )


def test_over_pulleys_the_json_and_table_give_the_exit_points(capsys):
    robot = cablesag.load_robot("cogiro-pulleys")
    ik = cablesag.inverse_kinematics(
        robot, com=COM, mass=MASS, model="elastic-catenary", analysis="exact",
        nu_warn=math.inf, eta_warn=math.inf,
    )  # fmt: skip
    lengths = [f"{v:.17g}" for v in ik.L0]
    args = ["fk", "--robot", "cogiro-pulleys", "--lengths", *lengths, "--mass", str(MASS)]
    assert main([*args, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert np.abs(np.array(data["com"]) - COM).max() < 1e-7
    assert np.abs(np.array(data["exit_points"]) - ik.exit_points).max() < 1e-7
    assert np.abs(np.array(data["wrap"]) - ik.wrap).max() < 1e-7
    assert np.abs(np.array(data["L0_free"]) - ik.L0_free).max() < 1e-7
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "where each cable leaves its pulley" in text and "wrap [deg]" in text
