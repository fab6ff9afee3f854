"""The CASPR importer on the three sample models, and its refusals."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from cablesag.robot import load_robot
from cablesag.robot.caspr import caspr_pair, load_caspr

COGIRO_CABLE = {"EA": 35e9 * 8.2051e-6, "w": 0.62784}


def test_cogiro_import_equals_the_builtin(caspr_models):
    imported = load_robot(caspr_models / "CoGiRo" / "CoGiRo_cables.xml", **COGIRO_CABLE)
    builtin = load_robot("cogiro")
    assert imported.name == "cogiro"
    assert imported.replace(description=builtin.description) == builtin


def test_fast_import_equals_the_builtin_geometry(caspr_models):
    builtin = load_robot("fast")
    imported = load_robot(caspr_models / "FAST" / "FAST_bodies.xml", EA=builtin.EA, w=builtin.w)
    assert imported.replace(description=builtin.description) == builtin


def test_ipanema_import_and_cable_sets(caspr_models):
    path = caspr_models / "IPAnema_2" / "IPAnema_2_cables.xml"
    robot = load_robot(path, EA=np.linspace(1e5, 2e5, 8), w=0.05)
    assert robot.m == 8 and robot.mass == 10.0
    np.testing.assert_array_equal(robot.com, [0.0, 0.0, 0.5])
    np.testing.assert_array_equal(robot.inertia, np.eye(3))
    np.testing.assert_array_equal(robot.anchors[0], [-4.0, 3.0, 5.0])
    np.testing.assert_array_equal(robot.attachments[4], [-0.75, 0.10, 0.75])
    np.testing.assert_array_equal(robot.EA, np.linspace(1e5, 2e5, 8))
    np.testing.assert_array_equal(robot.tension_min, 0.0)
    np.testing.assert_array_equal(robot.bounds, [[-4.0, -3.5, 0.0], [4.0, 3.5, 5.5]])
    other = load_robot(path, EA=1e5, w=0.05, cable_set="IROS_CASPR_2016")
    np.testing.assert_array_equal(other.anchors[0], [-2.0, 3.0, 5.0])
    np.testing.assert_array_equal(other.attachments[1], [-0.65, 0.125, 0.25])
    with pytest.raises(ValueError, match=r"cable_set 'nope' not found; the file has 'original', "):
        load_robot(path, EA=1e5, w=0.05, cable_set="nope")


def test_missing_cable_properties_say_what_to_pass(caspr_models):
    path = caspr_models / "CoGiRo" / "CoGiRo_cables.xml"
    with pytest.raises(ValueError, match=r"CASPR cables are ideal .* pass EA= and w= .* 8 values"):
        load_robot(path)
    with pytest.raises(ValueError, match=r"pass w= to load_robot"):
        load_robot(path, EA=1e5)
    with pytest.raises(ValueError, match=r"EA must be a number or have shape \(8,\)"):
        load_robot(path, EA=[1e5, 2e5], w=0.6)
    with pytest.raises(ValueError, match=r"EA\[0\] must be > 0 \[N\]"):
        load_robot(path, EA=-1.0, w=0.6)


@pytest.fixture
def cogiro_copy(tmp_path, caspr_models):
    for name in ("CoGiRo_bodies.xml", "CoGiRo_cables.xml"):
        shutil.copy(caspr_models / "CoGiRo" / name, tmp_path / name)
    return tmp_path


@pytest.mark.parametrize(
    ("file", "old", "new", "match"),
    [
        (
            "cables",
            "<force_max>5000</force_max>",
            "<force_max>lots</force_max>",
            r"CoGiRo_cables.xml: cable_set 'original', cable 0 \('cable 1'\): properties.force_max "
            r"must hold 1 numbers \[N\], got 'lots'",
        ),
        (
            "cables",
            "<location>-7.1775 -5.4361 5.3911</location>",
            "<location>-7.1775 -5.4361</location>",
            r"attachment.location must hold 3 numbers",
        ),
        ("cables", "<link>1</link>", "<link>2</link>", r"attachment.link must be 0 \(base\) or 1"),
        (
            "cables",
            "<force_min>100.0</force_min>",
            "<force_min>6000.0</force_min>",
            r"tension_min\[0\] must be < tension_max = 5000.0 \[N\], got 6000.0 "
            r"\(cable 'cable 1'\)",
        ),
        ("bodies", "<mass>91.058</mass>", "<mass>-1</mass>", r"mass must be a finite number > 0"),
        (
            "bodies",
            "<mass>91.058</mass>",
            "",
            r"CoGiRo_bodies.xml: link_rigid.physical.mass is missing",
        ),
        (
            "bodies",
            'type="SPATIAL_EULER_XYZ"',
            'type="TRANSLATIONAL_XYZ"',
            r"joint type must be 'SPATIAL_EULER_XYZ'",
        ),
        ("bodies", "<Ixy>-0.453</Ixy>", "<Ixy>nan</Ixy>", r"inertia\[0, 1\] must be finite"),
        ("bodies", "</bodies_system>", "", r"CoGiRo_bodies.xml: not valid XML"),
    ],
)
def test_corrupted_caspr_files_are_refused(cogiro_copy, file, old, new, match):
    path = cogiro_copy / f"CoGiRo_{file}.xml"
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    with pytest.raises(ValueError, match=match):
        load_caspr(cogiro_copy / "CoGiRo_cables.xml", **COGIRO_CABLE)


def test_pair_lookup(cogiro_copy):
    assert caspr_pair(cogiro_copy / "CoGiRo_bodies.xml")[1].name == "CoGiRo_cables.xml"
    (cogiro_copy / "CoGiRo_bodies.xml").unlink()
    with pytest.raises(ValueError, match=r"needs CoGiRo_bodies\.xml beside it"):
        load_robot(cogiro_copy / "CoGiRo_cables.xml", **COGIRO_CABLE)
    with pytest.raises(ValueError, match=r"must be named <model>_cables.xml"):
        caspr_pair(cogiro_copy / "robot.xml")


def test_inertia_given_about_the_joint_is_moved_to_the_centre_of_mass(cogiro_copy):
    robot_com = load_caspr(cogiro_copy / "CoGiRo_cables.xml", **COGIRO_CABLE)
    c, m = robot_com.com, robot_com.mass
    about_origin = robot_com.inertia + m * (c @ c * np.eye(3) - np.outer(c, c))
    path = cogiro_copy / "CoGiRo_bodies.xml"
    text = path.read_text(encoding="utf-8").replace('ref="com"', 'ref="joint"')
    for key, (i, j) in {
        "Ixx": (0, 0),
        "Iyy": (1, 1),
        "Izz": (2, 2),
        "Ixy": (0, 1),
        "Ixz": (0, 2),
        "Iyz": (1, 2),
    }.items():
        start, end = text.index(f"<{key}>") + len(key) + 2, text.index(f"</{key}>")
        text = text[:start] + repr(float(about_origin[i, j])) + text[end:]
    path.write_text(text, encoding="utf-8")
    robot_joint = load_caspr(cogiro_copy / "CoGiRo_cables.xml", **COGIRO_CABLE)
    np.testing.assert_allclose(robot_joint.inertia, robot_com.inertia, rtol=0, atol=1e-12)


def test_duplicate_cable_names_are_refused(cogiro_copy):
    path = cogiro_copy / "CoGiRo_cables.xml"
    text = path.read_text(encoding="utf-8")
    assert 'name="cable 2"' in text
    path.write_text(text.replace('name="cable 2"', 'name="cable 1"', 1), encoding="utf-8")
    with pytest.raises(
        ValueError,
        match=r"CoGiRo_cables.xml: cable_set 'original', cable 1 \('cable 1'\): cable names "
        r"must be unique, but cable 0 of the set is also named 'cable 1'",
    ):
        load_caspr(path, **COGIRO_CABLE)


def test_a_file_that_is_not_utf8_is_refused_naming_the_file(cogiro_copy):
    path = cogiro_copy / "CoGiRo_cables.xml"
    text = path.read_text(encoding="utf-8")
    path.write_bytes(text.replace("original", "origin\u00e9l").encode("latin-1"))
    with pytest.raises(
        ValueError, match=r"CoGiRo_cables.xml: not valid XML: .* \(byte 0xe9 on line \d+ is not "
    ):
        load_caspr(path, **COGIRO_CABLE)
