"""Shared input checks (``cablesag._validation``) and the entry points that rely on them.

Issue 13, item 2: text such as ``"8"`` and bools such as ``True`` were taken as numbers
(numpy reads them as 8.0 and 1.0), and a total moving mass below the platform's own was
accepted. Every entry point that takes numbers must refuse them, naming the argument.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cablesag
from cablesag import cables, geometry
from cablesag._validation import (
    MEMORY_LIMIT_VARIABLE,
    as_float_array,
    available_memory,
    check_memory,
    format_bytes,
    not_a_number,
    total_mass,
)
from cablesag.cli.main import main
from cablesag.kinematics.forward import platform_stiffness
from cablesag.statics.distribution import distribute
from cablesag.studies.common import evaluate, sagging_pose
from cablesag.studies.payload import run_payload_study
from cablesag.studies.poses import run_poses_study
from cablesag.studies.trajectory import run_trajectory_study
from cablesag.trajectories import through_waypoints
from cablesag.workspace import compute_workspace, make_grid, validity_sweep, wrench_feasible

ROBOT = cablesag.load_robot("cogiro")
L0 = np.full(8, 10.0)
GRID = make_grid(ROBOT.bounds, 2.0)


@pytest.mark.parametrize(
    ("value", "why"),
    [
        ("8", "text"),
        (b"8", "text"),
        (np.str_("8"), "text"),
        (True, "a bool"),
        (np.bool_(False), "a bool"),
        ([1.0, True], "a bool"),
        ([[1.0, 2.0], [3.0, "4"]], "text"),
        ((0.0, 0.0, "1"), "text"),
        (np.array([True, False]), "a bool"),
        (np.array(["1.0"]), "text"),
        (np.array([1.0, True], dtype=object), "a bool"),
    ],
)
def test_text_and_bools_are_refused_naming_the_argument(value, why):
    assert not_a_number(value) == f"{why} is not a number"
    with pytest.raises(ValueError, match=rf"x_b must be a real number .*\[m\], got .*\({why} is"):
        as_float_array("x_b", value, unit="m")


@pytest.mark.parametrize("value", [8, 8.0, [1, 2.5], (3,), np.arange(3), np.float32(1.0), []])
def test_numbers_pass(value):
    assert not_a_number(value) is None
    np.testing.assert_array_equal(as_float_array("x", value), np.asarray(value, dtype=float))


# Each entry point given "8" or True where it takes a number, and the argument it must name.
BAD_NUMBERS = {
    "cable inverse": (
        lambda: cables.model("hefty-r2").inverse("8", -4.0, 1e3, EA=287178.5, w=0.62784),
        "x_b",
    ),
    "cable forward": (
        lambda: cables.model("elastic-catenary").forward(8.0, -4.0, True, EA=1e5, w=0.6),
        "L0",
    ),
    "cable forward tol": (
        lambda: cables.model("elastic-catenary").forward(8.0, -4.0, 9.0, EA=1e5, w=0.6, tol=True),
        "tol",
    ),
    "rotation": (lambda: geometry.rotation_from_euler([0.0, True, 0.0]), "euler"),
    "statics": (lambda: cablesag.tension_distribution(ROBOT, com=("0", 0, 1)), "com"),
    "ik mass": (lambda: cablesag.inverse_kinematics(ROBOT, com=(0, 0, 1), mass=True), "mass"),
    "ik threshold": (
        lambda: cablesag.inverse_kinematics(ROBOT, com=(0, 0, 1), nu_warn="0.1"),
        "nu_warn",
    ),
    "fk lengths": (lambda: cablesag.forward_statics(ROBOT, [*L0[:7], True]), "L0"),
    "fk tol": (lambda: cablesag.forward_statics(ROBOT, L0, tol=True), "tol"),
    "stiffness": (lambda: platform_stiffness(ROBOT, (0, 0, "1"), (0, 0, 0), L0), "position"),
    "distribution": (lambda: distribute([[1.0, -1.0, 0.5]], [0.0], True, 3.0), "lower"),
    "feasibility": (lambda: wrench_feasible(ROBOT, [0, 0, 1], nu_min="0.02"), "nu_min"),
    "workspace": (lambda: compute_workspace(ROBOT, GRID, mass="500"), "mass"),
    "grid": (lambda: make_grid(ROBOT.bounds, True), "step"),
    "trajectory": (
        lambda: through_waypoints([[0, 0, 0], [1, 0, 0]], v_max="1", a_max=1, rate=10),
        "v_max",
    ),
    "study": (lambda: run_trajectory_study(ROBOT, mass="500"), "mass"),
    "robot override": (lambda: cablesag.load_robot("cogiro", EA="8"), "EA"),
}


@pytest.mark.parametrize("case", sorted(BAD_NUMBERS))
def test_every_entry_point_refuses_text_and_bools(case):
    call, name = BAD_NUMBERS[case]
    with pytest.raises(ValueError, match=rf"{name}\b.*(text|a bool) is not a number"):
        call()


def test_total_mass_is_at_least_the_platform():
    np.testing.assert_array_equal(total_mass(ROBOT, [91.058, 500.0]), [91.058, 500.0])
    assert float(total_mass(ROBOT, None)) == ROBOT.mass
    with pytest.raises(
        ValueError,
        match=r"^mass is the total moving mass \(platform and payload\) \[kg\] and must be >= "
        r"the platform's own mass 91.058 kg of robot 'cogiro', got 50.0 \(at index 1\)$",
    ):
        total_mass(ROBOT, [210.0, 50.0])


# Every entry point that takes the total moving mass, given 50 kg on CoGiRo (91 kg platform).
LIGHT = 50.0
MASS_ENTRY_POINTS = {
    "external wrench": lambda: geometry.external_wrench(ROBOT, mass=LIGHT),
    "statics": lambda: cablesag.tension_distribution(ROBOT, com=(0, 0, 1), mass=LIGHT),
    "ik": lambda: cablesag.inverse_kinematics(ROBOT, com=(0, 0, 1), mass=[210.0, LIGHT]),
    "fk": lambda: cablesag.forward_statics(ROBOT, L0, mass=LIGHT),
    "stiffness": lambda: platform_stiffness(ROBOT, (0, 0, 1), (0, 0, 0), L0, mass=LIGHT),
    "feasibility": lambda: wrench_feasible(ROBOT, [0, 0, 1], mass=LIGHT),
    "workspace": lambda: compute_workspace(ROBOT, GRID, mass=LIGHT),
    "validity sweep": lambda: validity_sweep(ROBOT, GRID, nu_min=0.02, mass=[LIGHT]),
    "evaluate": lambda: evaluate(ROBOT, (0, 0, 1), mass=LIGHT),
    "trajectory study": lambda: run_trajectory_study(ROBOT, mass=LIGHT),
    "payload study": lambda: run_payload_study(ROBOT, masses=[300.0, LIGHT]),
    "poses study": lambda: run_poses_study(ROBOT, mass=LIGHT),
    "sagging pose": lambda: sagging_pose(ROBOT, (0, 0, 1), mass=LIGHT),
}


@pytest.mark.parametrize("case", sorted(MASS_ENTRY_POINTS))
def test_every_entry_point_refuses_a_mass_below_the_platform(case):
    with pytest.raises(ValueError, match=r"mass(es)? is the total moving mass .* got 50\.0"):
        MASS_ENTRY_POINTS[case]()


@pytest.mark.parametrize(
    "argv",
    [
        ["ik", "--com", "0", "0", "1"],
        ["fk", "--lengths", *["10"] * 8],
        ["workspace", "--step", "2", "--no-plots", "--no-progress"],
    ],
)
def test_the_commands_refuse_a_mass_below_the_platform(capsys, tmp_path, argv):
    extra = ["--out", str(tmp_path / "out")] if argv[0] == "workspace" else []
    assert main([*argv, *extra, "--mass", "50"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "mass is the total moving mass" in err
    assert not (tmp_path / "out").exists()


def test_memory_check_refuses_what_cannot_fit(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "2G")
    assert available_memory() == 2 * 1024**3
    check_memory("a request", 2 * 1024**3, "do less")  # exactly the limit fits
    with pytest.raises(
        ValueError,
        match=r"^a request would need about 3 GiB of memory, more than the "
        r"CABLESAG_MEMORY_LIMIT limit \(2 GiB\): do less$",
    ):
        check_memory("a request", 3 * 1024**3, "do less")
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "lots")
    with pytest.raises(ValueError, match=r"CABLESAG_MEMORY_LIMIT must be a number of bytes"):
        available_memory()
    monkeypatch.delenv(MEMORY_LIMIT_VARIABLE)
    budget = available_memory()
    assert budget is not None and budget > 2**20  # this machine's memory, read from the system


def test_format_bytes():
    assert format_bytes(512) == "512 bytes"
    assert format_bytes(1.27 * 1024**4) == "1.27 TiB"
    assert format_bytes(3.07 * 1024**6) == "3.07 EiB"
    assert math.isclose(float(format_bytes(1536).split()[0]), 1.5)
