"""Swivel pulleys in the robot description: the value, our TOML files, CASPR's pulleys, and
the point model left exactly as it was."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import cablesag
from cablesag.robot import Pulleys, RobotFieldError, builtin_robots, load_robot, save_robot

# Values typed from CASPR's files (CAROCA_cables.xml, set with_rotating_pulleys, and
# CUHK_CUCableRobot_cables.xml, default set calibration_frame).
CAROCA_FIXED = [
    [1.659, -2.850, 3.221],
    [1.350, -3.159, 3.221],
    [-1.350, -3.159, 3.221],
    [-1.659, -2.850, 3.221],
    [-1.659, 2.850, 3.221],
    [-1.350, 3.159, 3.221],
    [1.359, 3.159, 3.221],
    [1.659, 2.850, 3.221],
]
CU_FIXED = [
    [0.083, 2.197, 1.905],
    [2.197, 2.197, 0.095],
    [2.197, 2.197, 1.905],
    [2.197, 0.083, 0.095],
    [2.197, 0.083, 1.905],
    [0.083, 0.083, 0.095],
    [0.083, 0.083, 1.905],
    [0.083, 2.197, 0.095],
]
CU_ENTRY_Z = [1, -1, 1, -1, 1, -1, 1, -1]
CU_PLATFORM = [
    [-0.1825, 0.1475, 0.140],
    [0.1825, 0.1475, -0.140],
    [0.1825, 0.1475, 0.140],
    [0.1825, -0.1475, -0.140],
    [0.1825, -0.1475, 0.140],
    [-0.1825, -0.1475, -0.140],
    [-0.1825, -0.1475, 0.140],
    [-0.1825, 0.1475, -0.140],
]


# ----------------------------------------------------------------------------------------------
# The value


def test_with_pulleys_broadcasts_normalises_and_keeps_the_anchors():
    cogiro = load_robot("cogiro")
    robot = cogiro.with_pulleys(0.05, (0.0, 0.0, 3.0))
    assert cogiro.pulleys is None
    assert robot.pulleys is not None and robot.pulleys.m == 8
    np.testing.assert_array_equal(robot.pulleys.radius, np.full(8, 0.05))
    np.testing.assert_array_equal(robot.pulleys.entry, np.tile([0.0, 0.0, 1.0], (8, 1)))
    np.testing.assert_array_equal(robot.anchors, cogiro.anchors)
    for arr in (robot.pulleys.radius, robot.pulleys.entry):
        assert arr.dtype == np.float64
        with pytest.raises(ValueError, match="read-only"):
            arr[...] = 0.0
    entry = np.array([[1.0, 2.0, -2.0]] * 8)
    radius = np.linspace(0.0, 0.07, 8)
    each = cogiro.with_pulleys(radius, entry)
    np.testing.assert_array_equal(each.pulleys.radius, radius)
    np.testing.assert_allclose(each.pulleys.entry, entry / 3.0, rtol=0, atol=1e-16)
    # A unit vector is kept bit for bit, so that files read back equal.
    unit = np.array([0.6, 0.0, -0.8])
    assert np.array_equal(cogiro.with_pulleys(0.05, unit).pulleys.entry[3], unit)


def test_without_pulleys_gives_back_the_point_model_exactly():
    cogiro = load_robot("cogiro")
    robot = load_robot("cogiro-pulleys")
    assert robot != robot.without_pulleys()
    assert robot.without_pulleys().pulleys is None
    assert cogiro.with_pulleys(0.05, (0, 0, 1)).without_pulleys() == cogiro
    same = robot.without_pulleys().replace(name="cogiro", description=cogiro.description)
    assert same == cogiro


@pytest.mark.parametrize(
    ("radius", "entry", "match"),
    [
        (
            [0.05] * 5 + [-0.01, 0.05, 0.05],
            (0, 0, 1),
            r"pulleys.radius\[5\] must be >= 0 \[m\] \(0: no pulley\), got -0.01 "
            r"\(cable 'cable 6'\)",
        ),
        (np.nan, (0, 0, 1), r"pulleys.radius\[0\] must be finite \[m\], got nan"),
        ([0.05] * 7, (0, 0, 1), r"pulleys.radius must be a number or have shape \(8,\)"),
        (
            0.05,
            [(0, 0, 1)] * 2 + [(0, 0, 0)] + [(0, 0, 1)] * 5,
            r"pulleys.entry\[2\] must be a nonzero vector .*, got \[0.0, 0.0, 0.0\] "
            r"\(cable 'cable 3'\)",
        ),
        (
            0.05,
            [(0, 0, 1)] * 7 + [(0, np.inf, 1)],
            r"pulleys.entry\[7, 1\] must be finite \[-\], got inf \(cable 'cable 8'\)",
        ),
        (0.05, (0, 1), r"pulleys.entry must have shape \(3,\) or \(8, 3\)"),
        ("big", (0, 0, 1), r"pulleys.radius must be a real number .*\[m\].*got 'big'"),
    ],
)
def test_bad_pulleys_are_refused_naming_field_cable_value_and_rule(radius, entry, match):
    with pytest.raises(RobotFieldError, match=match):
        load_robot("cogiro").with_pulleys(radius, entry)


def test_robot_checks_the_pulleys_it_is_given():
    cogiro = load_robot("cogiro")
    with pytest.raises(RobotFieldError, match=r"pulleys must be None or a Pulleys value"):
        cogiro.replace(pulleys={"radius": 0.05})
    seven = Pulleys(radius=np.full(7, 0.05), entry=np.tile([0.0, 0.0, 1.0], (7, 1)))
    with pytest.raises(RobotFieldError, match=r"pulleys.radius must hold 8 values, one per cable"):
        cogiro.replace(pulleys=seven)
    with pytest.raises(RobotFieldError, match=r"pulleys.entry must have shape \(7, 3\)"):
        Pulleys(radius=np.full(7, 0.05), entry=np.zeros((8, 3)))
    # Changing the number of cables without the pulleys is refused too.
    robot = load_robot("cogiro-pulleys")
    with pytest.raises(RobotFieldError, match=r"pulleys.radius must hold 7 values"):
        robot.replace(
            **{k: getattr(robot, k)[:7] for k in ("anchors", "attachments", "EA", "w")},
            tension_min=100.0,
            tension_max=5000.0,
            cable_names=(),
        )


def test_equality_hash_and_repr_see_the_pulleys():
    a = load_robot("cogiro-pulleys")
    b = load_robot("cogiro-pulleys")
    assert a == b and hash(a) == hash(b) and a.pulleys == b.pulleys
    assert hash(a.pulleys) == hash(b.pulleys)
    assert a != a.with_pulleys(0.051, (0, 0, 1))
    assert a != a.with_pulleys(0.05, (0, 0, -1))
    assert "pulleys r=0.05 m" in repr(a) and "pulleys r=" not in repr(a.without_pulleys())
    assert repr(a.pulleys) == "Pulleys(m=8, radius=0.05 m)"


# ----------------------------------------------------------------------------------------------
# The built-in robot and our TOML files


def test_cogiro_pulleys_is_cogiro_with_its_100_mm_pulleys():
    robot = load_robot("cogiro-pulleys")
    cogiro = load_robot("cogiro")
    assert robot.name == "cogiro-pulleys" and "cogiro-pulleys" in builtin_robots()
    np.testing.assert_array_equal(robot.pulleys.radius, np.full(8, 0.05))  # diameter 100 mm
    np.testing.assert_array_equal(robot.pulleys.entry, np.tile([0.0, 0.0, 1.0], (8, 1)))
    for field in ("anchors", "attachments", "EA", "w", "tension_min", "tension_max", "bounds"):
        np.testing.assert_array_equal(getattr(robot, field), getattr(cogiro, field))
    assert (robot.mass, robot.cable_names, robot.gravity) == (
        cogiro.mass,
        cogiro.cable_names,
        cogiro.gravity,
    )
    text = robot.description
    assert "Drum side: below" in text and "vertical" in text and "Fig. 2" in text
    assert cogiro.pulleys is None  # the paper's point model stays the default


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "robot.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def pulley_text() -> str:
    return builtin_robots()["cogiro-pulleys"].read_text(encoding="utf-8")


def test_round_trip_of_mixed_pulleys(tmp_path, rng):
    radius = np.array([0.05, 0.0, 0.1, 0.05, 0.0, 0.05, 0.2, 0.05])
    entry = rng.normal(size=(8, 3))
    robot = load_robot("cogiro").with_pulleys(radius, entry)
    path = save_robot(robot, tmp_path / "mixed.toml")
    assert load_robot(path) == robot
    text = path.read_text(encoding="utf-8")
    assert text.count("[cables.pulley]") == 8  # radius 0 included: the round trip is exact
    shared = load_robot("cogiro-pulleys")
    text = save_robot(shared, tmp_path / "shared.toml").read_text(encoding="utf-8")
    assert "[cable_defaults.pulley]" in text and "[cables.pulley]" not in text


def test_a_cable_may_override_the_default_pulley_or_have_none(tmp_path, pulley_text):
    parts = pulley_text.split("[[cables]]")
    parts[3] = "\npulley = { radius = 0.08, entry = [1.0, 0.0, 0.0] }" + parts[3]
    parts[5] = "\npulley = { radius = 0.0, entry = [0.0, 0.0, 1.0] }" + parts[5]
    robot = load_robot(_write(tmp_path, "[[cables]]".join(parts)))
    np.testing.assert_array_equal(
        robot.pulleys.radius, [0.05, 0.05, 0.08, 0.05, 0.0, 0.05, 0.05, 0.05]
    )
    np.testing.assert_array_equal(robot.pulleys.entry[2], [1.0, 0.0, 0.0])
    # Without a default, a cable without a pulley table has none (radius 0).
    text = pulley_text.replace(
        "pulley = { radius = 0.05, entry = [0.0, 0.0, 1.0] }   # [m]; direction of the cable "
        "entering at A\n",
        "",
    )
    assert text != pulley_text
    parts = text.split("[[cables]]")
    parts[1] = "\npulley = { radius = 0.05, entry = [0.0, 0.0, 1.0] }" + parts[1]
    robot = load_robot(_write(tmp_path, "[[cables]]".join(parts)))
    np.testing.assert_array_equal(robot.pulleys.radius, [0.05] + [0.0] * 7)
    assert load_robot(_write(tmp_path, text)).pulleys is None


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            "radius = 0.05, entry",
            "radius = -0.05, entry",
            r"robot.toml: cable_defaults.pulley.radius \(for cables\[0\]\) must be >= 0 \[m\]",
        ),
        (
            "radius = 0.05, entry",
            "radius = nan, entry",
            r"cable_defaults.pulley.radius \(for cables\[0\]\) must be finite \[m\], got nan",
        ),
        (
            "{ radius = 0.05, entry",
            "{ radius = 0.05, diameter = 0.1, entry",
            r"cable_defaults.pulley.diameter is not a known field; allowed here: entry, radius",
        ),
        ("{ radius = 0.05, entry", "{ entry", r"cable_defaults.pulley.radius is missing"),
        ("entry = [0.0, 0.0, 1.0]", "entry = [0.0, 1.0]", r"pulley.entry must be a list of 3"),
        (
            "entry = [0.0, 0.0, 1.0]",
            "entry = [0.0, 0.0, 0.0]",
            r"cable_defaults.pulley.entry \(for cables\[0\]\) must be a nonzero vector",
        ),
        ("radius = 0.05, entry", 'radius = "5 cm", entry', r"pulley.radius must be a number \[m\]"),
        ("pulley = { radius", "pulley = 0.05 #", r"cable_defaults.pulley must be a table"),
    ],
)
def test_bad_pulley_tables_are_refused_naming_file_and_field(
    tmp_path, pulley_text, old, new, match
):
    assert old in pulley_text
    with pytest.raises(ValueError, match=match):
        load_robot(_write(tmp_path, pulley_text.replace(old, new, 1)))


def test_bad_pulley_of_one_cable_names_that_cable(tmp_path, pulley_text):
    parts = pulley_text.split("[[cables]]")
    parts[4] = "\npulley = { radius = 0.05, entry = [0.0, inf, 1.0] }" + parts[4]
    with pytest.raises(
        ValueError, match=r"robot.toml: cables\[3\].pulley.entry\[1\] must be finite \[-\], got inf"
    ):
        load_robot(_write(tmp_path, "[[cables]]".join(parts)))


# ----------------------------------------------------------------------------------------------
# CASPR's base_rotating_pulley


def test_caroca_rotating_pulley_set_imports_radii_and_entry_directions(caspr_models):
    path = caspr_models / "CAROCA" / "CAROCA_cables.xml"
    plain = load_robot(path, EA=1e5, w=0.1)
    robot = load_robot(path, EA=1e5, w=0.1, cable_set="with_rotating_pulleys")
    assert plain.pulleys is None
    np.testing.assert_array_equal(robot.anchors, CAROCA_FIXED)
    np.testing.assert_array_equal(robot.pulleys.radius, np.full(8, 0.045))
    np.testing.assert_array_equal(robot.pulleys.entry, np.tile([0.0, 0.0, 1.0], (8, 1)))
    # Same cables as the plain set otherwise (its anchors equal the pulleys' fixed points,
    # apart from a typo in cable 7 shared by both sets).
    np.testing.assert_array_equal(robot.attachments, plain.attachments)
    np.testing.assert_array_equal(robot.anchors, plain.anchors)
    assert "base_rotating_pulley" in robot.description


def test_cucablerobot_default_set_imports_its_pulleys(caspr_models):
    robot = load_robot(
        caspr_models / "CUCableRobot" / "CUHK_CUCableRobot_cables.xml", EA=2e5, w=0.05
    )
    assert robot.m == 8 and robot.cable_names == tuple("XYZABCUV")
    np.testing.assert_array_equal(robot.anchors, CU_FIXED)
    np.testing.assert_array_equal(robot.attachments, CU_PLATFORM)
    np.testing.assert_array_equal(robot.pulleys.radius, np.full(8, 0.045))
    expected = np.zeros((8, 3))
    expected[:, 2] = CU_ENTRY_Z
    np.testing.assert_array_equal(robot.pulleys.entry, expected)


@pytest.fixture
def caroca_copy(tmp_path, caspr_models):
    for name in ("CAROCA_bodies.xml", "CAROCA_cables.xml"):
        shutil.copy(caspr_models / "CAROCA" / name, tmp_path / name)
    return tmp_path / "CAROCA_cables.xml"


def _set_of(text: str, name: str) -> tuple[int, int]:
    start = text.index(f'<cable_set id="{name}">')
    return start, text.index("</cable_set>", start)


def test_a_set_mixing_pulleys_and_points_gives_radius_zero_to_the_points(caroca_copy):
    text = caroca_copy.read_text(encoding="utf-8")
    start, end = _set_of(text, "with_rotating_pulleys")
    block = text[start:end]
    first = block.index("<base_rotating_pulley>")
    stop = block.index("</base_rotating_pulley>") + len("</base_rotating_pulley>")
    block = (
        block[:first]
        + "<attachment><link>0</link><location>1.659 -2.850 3.221</location></attachment>"
        + block[stop:]
    )
    caroca_copy.write_text(text[:start] + block + text[end:], encoding="utf-8")
    robot = load_robot(caroca_copy, EA=1e5, w=0.1, cable_set="with_rotating_pulleys")
    np.testing.assert_array_equal(robot.pulleys.radius, [0.0] + [0.045] * 7)
    np.testing.assert_array_equal(robot.anchors, CAROCA_FIXED)


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            "<pulley_radius>0.045</pulley_radius>",
            "<pulley_radius>-0.045</pulley_radius>",
            r"pulleys.radius\[0\] must be >= 0 \[m\] \(0: no pulley\), got -0.045 \(cable '1'\)",
        ),
        (
            "<pulley_radius>0.045</pulley_radius>",
            "",
            r"cable_set 'with_rotating_pulleys', cable 0 \('1'\): "
            r"base_rotating_pulley.pulley_radius is missing",
        ),
        (
            "<cable_entry_vector>0 0 1</cable_entry_vector>",
            "<cable_entry_vector>0 0</cable_entry_vector>",
            r"base_rotating_pulley.cable_entry_vector must hold 3 numbers \[-\], got '0 0'",
        ),
        (
            "<cable_entry_vector>0 0 1</cable_entry_vector>",
            "<cable_entry_vector>0 0 0</cable_entry_vector>",
            r"pulleys.entry\[0\] must be a nonzero vector",
        ),
        (
            "<fixed_location>1.659 -2.850 3.221</fixed_location>",
            "<fixed_location>1.659 -2.850 x</fixed_location>",
            r"base_rotating_pulley.fixed_location must hold 3 numbers \[m\]",
        ),
        (
            "<link>1</link>\n          <location>0.16 0.14 0.105</location>\n        "
            "</attachment>\n      </attachments>",
            "<link>0</link>\n          <location>0.16 0.14 0.105</location>\n        "
            "</attachment>\n      </attachments>",
            r"with a base_rotating_pulley, the attachment must be on link 1 \(platform\)",
        ),
        (
            "</base_rotating_pulley>",
            "</base_rotating_pulley><attachment><link>0</link><location>0 0 0</location>"
            "</attachment>",
            r"must hold that pulley and 1 attachment point \(platform\), got 1 pulleys and 2",
        ),
        (
            "<base_rotating_pulley>",
            "<winch_pulley/><base_rotating_pulley>",
            r"attachments holds 'winch_pulley', which cablesag does not read",
        ),
    ],
)
def test_bad_caspr_pulleys_are_refused(caroca_copy, old, new, match):
    text = caroca_copy.read_text(encoding="utf-8")
    start, end = _set_of(text, "with_rotating_pulleys")
    block = text[start:end]
    assert old in block
    caroca_copy.write_text(text[:start] + block.replace(old, new, 1) + text[end:], encoding="utf-8")
    with pytest.raises(ValueError, match=match):
        load_robot(caroca_copy, EA=1e5, w=0.1, cable_set="with_rotating_pulleys")


# ----------------------------------------------------------------------------------------------
# The analyses: unchanged without pulleys; a computation that does not model them refuses them


def test_a_computation_that_does_not_model_pulleys_refuses_them_and_says_what_to_do():
    robot = load_robot("cogiro-pulleys")
    for pattern in (
        r"the thing cannot use swivel pulleys yet: robot 'cogiro-pulleys' has pulleys on cables",
        r"pass robot.without_pulleys\(\) to analyse it",
    ):
        with pytest.raises(ValueError, match=pattern):
            robot.require_point_model("the thing")
    robot.without_pulleys().require_point_model("the thing")
    robot.with_pulleys(0.0, (0.0, 0.0, 1.0)).require_point_model("the thing")
    # the analyses, inverse kinematics and forward statics model them now
    assert cablesag.tension_distribution(robot, com=(0, 0, 1), analysis="exact").feasible


def test_without_pulleys_or_with_zero_radii_the_results_are_bit_for_bit_the_point_models():
    cogiro = load_robot("cogiro")
    com = np.array([[0.0, 0.0, 1.0], [4.0, -3.6, 1.0], [-2.0, 1.0, 0.6]])
    reference = cablesag.inverse_kinematics(cogiro, com=com, mass=210.0, model="all")
    for robot in (
        load_robot("cogiro-pulleys").without_pulleys(),
        cogiro.with_pulleys(0.0, (0.0, 0.0, 1.0)),
    ):
        ik = cablesag.inverse_kinematics(robot, com=com, mass=210.0, model="all")
        for name in reference:
            for field in ("L0", "H", "V"):
                assert np.array_equal(getattr(ik[name], field), getattr(reference[name], field))
        fk = cablesag.forward_statics(robot, reference["elastic-catenary"].L0, mass=210.0)
        fk_ref = cablesag.forward_statics(cogiro, reference["elastic-catenary"].L0, mass=210.0)
        assert np.array_equal(fk.position, fk_ref.position) and fk.converged.all()
