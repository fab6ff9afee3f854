"""The Robot value: validation on construction, read-only copies, replace, equality."""

from __future__ import annotations

import numpy as np
import pytest

from cablesag.robot import Robot, RobotFieldError


def _fields(m: int = 6) -> dict:
    angles = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    anchors = np.stack([5 * np.cos(angles), 5 * np.sin(angles), np.full(m, 4.0)], axis=1)
    attachments = np.stack([0.5 * np.cos(angles), 0.5 * np.sin(angles), np.zeros(m)], axis=1)
    return {
        "name": "hexa",
        "anchors": anchors,
        "attachments": attachments,
        "EA": 1e5,
        "w": 0.5,
        "tension_min": 10.0,
        "tension_max": 1000.0,
        "mass": 20.0,
        "com": [0.0, 0.0, 0.1],
        "inertia": np.diag([1.0, 1.0, 2.0]),
    }


def test_valid_robot_broadcasts_scalars_and_stores_readonly_copies():
    fields = _fields()
    robot = Robot(**fields)
    assert robot.m == 6
    np.testing.assert_array_equal(robot.EA, np.full(6, 1e5))
    assert robot.cable_names == tuple(f"cable {i}" for i in range(1, 7))
    fields["anchors"][0, 0] = 99.0  # the robot holds a copy
    assert robot.anchors[0, 0] != 99.0
    for arr in (robot.anchors, robot.attachments, robot.EA, robot.com, robot.inertia, robot.bounds):
        assert arr.dtype == np.float64
        with pytest.raises(ValueError, match="read-only"):
            arr[...] = 0.0
    # Default box: the exit points' box, down to the floor.
    np.testing.assert_allclose(
        robot.bounds,
        [[-5.0, -5 * np.sin(np.pi / 3), 0.0], [5.0, 5 * np.sin(np.pi / 3), 4.0]],
        atol=1e-12,
    )


def test_shared_attachment_and_exit_points_are_legal():
    fields = _fields()
    fields["attachments"][1] = fields["attachments"][0]
    fields["anchors"][3] = fields["anchors"][2]
    Robot(**fields)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (
            {"EA": [1e5, 1e5, 1e5, -1.0, 1e5, 1e5]},
            r"EA\[3\] must be > 0 \[N\], got -1.0 \(cable 'cable 4'\)",
        ),
        ({"EA": 0.0}, r"EA\[0\] must be > 0 \[N\], got 0.0"),
        ({"w": [0.5, 0.5, -0.1, 0.5, 0.5, 0.5]}, r"w\[2\] must be >= 0 \[N/m\], got -0.1"),
        (
            {"tension_min": [10, 10, 10, 10, 2000, 10]},
            r"tension_min\[4\] must be < tension_max = 1000.0 \[N\], got 2000.0",
        ),
        ({"tension_min": 1000.0}, r"tension_min\[0\] must be < tension_max"),
        ({"tension_min": -5.0}, r"tension_min\[0\] must be >= 0 \[N\], got -5.0"),
        ({"mass": 0.0}, r"mass must be a finite number > 0 \[kg\], got 0.0"),
        ({"mass": float("nan")}, r"mass must be a finite number > 0 \[kg\], got nan"),
        (
            {"mass": "heavy"},
            r"mass must be a real number .*\[kg\] \(text is not a number\), got 'heavy'",
        ),
        ({"EA": [1e5] * 5}, r"EA must be a number or have shape \(6,\)"),
        ({"attachments": np.zeros((5, 3))}, r"attachments must have shape \(6, 3\)"),
        ({"anchors": np.zeros((6, 2))}, r"anchors must have shape \(m, 3\)"),
        ({"com": [0.0, 0.0]}, r"com must have shape \(3,\)"),
        ({"com": [0.0, np.inf, 0.0]}, r"com\[1\] must be finite \[m\], got inf"),
        ({"inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}, r"inertia must be symmetric"),
        ({"inertia": np.diag([1.0, -1.0, 1.0])}, r"inertia must be positive semi-definite"),
        ({"gravity": -9.81}, r"gravity must be a finite number > 0"),
        ({"dof": 7}, r"dof must be an integer from 1 to 6, got 7"),
        ({"dof": 2.5}, r"dof must be an integer"),
        ({"name": ""}, r"name must be a non-empty string"),
        ({"cable_names": ("a", "b")}, r"cable_names must hold 6 names"),
        (
            {"bounds": [[0, 0, 0], [1, -1, 1]]},
            r"bounds\[0, 1\] must be <= bounds\[1, 1\] = -1.0 \[m\] \(lower corner along y\), "
            r"got 0.0",
        ),
        ({"bounds": [[0, 0, 0]]}, r"bounds must have shape \(2, 3\)"),
        # issue 13: bools and text that numpy would read as numbers
        ({"mass": True}, r"mass must be a real number .*\(a bool is not a number\), got True"),
        ({"EA": "8"}, r"EA must be a real number .*\(text is not a number\), got '8'"),
        ({"w": [0.5] * 5 + [True]}, r"w must be a real number .*\(a bool is not a number\)"),
        ({"gravity": np.bool_(True)}, r"gravity must be a real number .*a bool is not"),
        (
            {"cable_names": ("a", "b", "c", "a", "e", "f")},
            r"cable_names\[3\] must be unique, but cable 0 has the same name, got 'a'",
        ),
    ],
)
def test_refusals_name_the_field_index_value_and_rule(change, match):
    with pytest.raises(RobotFieldError, match=match):
        Robot(**{**_fields(), **change})


def test_nan_coordinate_names_cable_and_component():
    fields = _fields()
    fields["anchors"][2, 1] = np.nan
    with pytest.raises(
        RobotFieldError, match=r"anchors\[2, 1\] must be finite \[m\], got nan"
    ) as info:
        Robot(**fields)
    assert (info.value.field, info.value.cable, info.value.component) == ("anchors", 2, 1)


def test_fewer_cables_than_dof_is_refused_unless_dof_says_so():
    fields = _fields(5)
    with pytest.raises(RobotFieldError, match=r"anchors must hold at least dof = 6 cables.*got 5"):
        Robot(**fields)
    assert Robot(**fields, dof=5).m == 5


def test_replace_validates_again_and_refuses_unknown_fields():
    robot = Robot(**_fields())
    heavier = robot.replace(mass=210.0, EA=2e5)
    assert heavier.mass == 210.0 and robot.mass == 20.0
    np.testing.assert_array_equal(heavier.EA, np.full(6, 2e5))
    with pytest.raises(ValueError, match=r"EA\[0\] must be > 0"):
        robot.replace(EA=-1.0)
    fields = _fields(7)
    per_cable = ("anchors", "attachments", "EA", "w", "tension_min", "tension_max")
    with pytest.raises(ValueError, match=r"EA must be a number or have shape \(7,\)"):
        robot.replace(**{k: fields[k] for k in per_cable[:2]})
    seven = robot.replace(**{k: fields[k] for k in per_cable})
    assert seven.cable_names[-1] == "cable 7"
    with pytest.raises(ValueError, match="Robot has no field 'weight'"):
        robot.replace(weight=3.0)


def test_equality_and_hash():
    a, b = Robot(**_fields()), Robot(**_fields())
    assert a == b and hash(a) == hash(b)
    assert a != a.replace(w=0.6)
    assert a != a.replace(cable_names=tuple("abcdef"))
    assert "hexa" in repr(a)


def test_more_cables_than_the_limit_are_refused():
    from cablesag.robot.description import MAX_CABLES

    m = MAX_CABLES + 1
    fields = _fields(m)
    with pytest.raises(
        RobotFieldError, match=rf"anchors must hold at most MAX_CABLES = {MAX_CABLES}"
    ):
        Robot(**fields)
    assert Robot(**_fields(MAX_CABLES)).m == MAX_CABLES


def test_within_limits_checks_both_end_tensions(rng):
    robot = Robot(**{**_fields(), "tension_min": 10.0, "tension_max": 1000.0})
    tA = np.array([10.0, 999.0, 1000.5, 500.0, np.nan, 9.0])
    tB = np.array([12.0, 1000.0, 900.0, 5.0, 500.0, 500.0])
    np.testing.assert_array_equal(
        robot.within_limits(tA, tB), [True, True, False, False, False, False]
    )
    # on the bound to rounding still counts; batches broadcast
    assert robot.within_limits(1000.0 * (1 + 1e-12), 500.0).all()
    batch = rng.uniform(0.0, 1100.0, (4, 3, 6))
    inside = (batch >= 10.0) & (batch <= 1000.0)
    np.testing.assert_array_equal(robot.within_limits(batch, 500.0), inside)
