"""Our TOML format: round trips, and every corrupted file refused with the file and the field."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from cablesag.robot import Robot, builtin_robots, load_robot, save_robot


@pytest.fixture
def cogiro_text() -> str:
    return builtin_robots()["cogiro"].read_text(encoding="utf-8")


def _write(tmp_path: Path, text: str, name: str = "cogiro.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _drop_cable(text: str, index: int) -> str:
    parts = text.split("[[cables]]")
    del parts[index + 1]
    return "[[cables]]".join(parts)


def _set_in_cable(text: str, index: int, line: str) -> str:
    parts = text.split("[[cables]]")
    parts[index + 1] = f"\n{line}" + parts[index + 1]
    return "[[cables]]".join(parts)


@pytest.mark.parametrize("name", ["cogiro", "cogiro-pulleys", "fast"])
def test_builtin_round_trip(tmp_path, name):
    robot = load_robot(name)
    again = load_robot(save_robot(robot, tmp_path / f"{name}.toml"))
    assert again == robot


def test_round_trip_of_per_cable_values_and_odd_floats(tmp_path, rng):
    m = 7
    robot = Robot(
        name="random",
        anchors=rng.uniform(-10, 10, (m, 3)) + np.array([0.0, 0.0, 20.0]),
        attachments=rng.uniform(-1, 1, (m, 3)),
        EA=rng.uniform(1e4, 1e6, m),
        w=rng.uniform(0, 2, m),
        tension_min=rng.uniform(0, 10, m),
        tension_max=rng.uniform(100, 1000, m),
        mass=float(rng.uniform(1, 100)),
        com=rng.normal(size=3),
        inertia=np.diag(rng.uniform(1, 2, 3)),
        gravity=9.80665,
        cable_names=tuple(f"c{i}" for i in range(m)),
        bounds=[[-1.0, -2.0, 0.0], [1.0, 2.0, 3.0]],
        description='multi-line\n"quoted" text',
    )
    path = save_robot(robot, tmp_path / "random.toml")
    again = load_robot(path)
    assert again == robot
    assert again.description == robot.description


def test_cable_defaults_are_used_and_overridden_per_cable(tmp_path, cogiro_text):
    text = _set_in_cable(cogiro_text, 2, "EA = 1.0e5")
    robot = load_robot(_write(tmp_path, text))
    expected = np.full(8, 287178.5)
    expected[2] = 1.0e5
    np.testing.assert_array_equal(robot.EA, expected)


CORRUPTIONS = {
    "missing platform mass": (
        lambda t: t.replace("mass = 91.058", ""),
        r"cogiro.toml: platform.mass is missing",
    ),
    "missing anchor": (
        lambda t: t.replace("anchor = [-7.3911, 5.1940, 5.3976]", ""),
        r"cogiro.toml: cables\[2\].anchor is missing",
    ),
    "missing EA everywhere": (
        lambda t: t.replace("EA = 287178.5", ""),
        r"cogiro.toml: cables\[0\].EA is missing \[N\]",
    ),
    "missing cables": (
        lambda t: t[: t.index("[[cables]]")],
        r"cogiro.toml: \[\[cables\]\] is missing",
    ),
    "negative EA in a cable": (
        lambda t: _set_in_cable(t, 3, "EA = -1.0"),
        r"cogiro.toml: cables\[3\].EA must be > 0 \[N\], got -1.0",
    ),
    "negative EA in the defaults": (
        lambda t: t.replace("EA = 287178.5", "EA = -287178.5"),
        r"cogiro.toml: cable_defaults.EA \(for cables\[0\]\) must be > 0 \[N\], got -287178.5",
    ),
    "NaN coordinate": (
        lambda t: t.replace("[7.4461, -5.2539, 5.3874]", "[7.4461, nan, 5.3874]"),
        r"cogiro.toml: cables\[6\].anchor\[1\] must be finite \[m\], got nan",
    ),
    "NaN centre of mass": (
        lambda t: t.replace("com = [-0.034, -0.013, 0.264]", "com = [-0.034, -0.013, nan]"),
        r"cogiro.toml: platform.com\[2\] must be finite \[m\], got nan",
    ),
    "5 cables": (
        lambda t: _drop_cable(_drop_cable(_drop_cable(t, 7), 6), 5),
        r"cogiro.toml: cables holds 5 cables: need at least dof = 6 cables",
    ),
    "tau_min above tau_max": (
        lambda t: t.replace("tension_min = 100.0", "tension_min = 6000.0"),
        r"cogiro.toml: cable_defaults.tension_min \(for cables\[0\]\) must be < tension_max "
        r"= 5000.0 \[N\], got 6000.0",
    ),
    "tau_min above tau_max in one cable": (
        lambda t: _set_in_cable(t, 4, "tension_max = 50.0"),
        r"cogiro.toml: cable_defaults.tension_min \(for cables\[4\]\) must be < tension_max "
        r"= 50.0 \[N\], got 100.0",
    ),
    "quoted text for a number": (
        lambda t: t.replace("mass = 91.058", 'mass = "91.058"'),
        r"cogiro.toml: platform.mass must be a number \[kg\], got '91.058'",
    ),
    "bare word for a number": (
        lambda t: t.replace("w = 0.62784", "w = heavy"),
        r"cogiro.toml: not valid TOML: .*line \d+.*'w = heavy",
    ),
    "text in a coordinate": (
        lambda t: t.replace("[0.4998, -0.3404, 0.9991]", '[0.4998, "x", 0.9991]'),
        r"cogiro.toml: cables\[5\].attachment\[1\] must be a number \[m\], got 'x'",
    ),
    "boolean for a number": (
        lambda t: t.replace("gravity = 9.81", "gravity = true"),
        r"cogiro.toml: gravity must be a number \[m/s\^2\], got True",
    ),
    "two coordinates": (
        lambda t: t.replace("[-0.5032, 0.4928, 0.0]", "[-0.5032, 0.4928]"),
        r"cogiro.toml: cables\[4\].attachment must be a list of 3 numbers",
    ),
    "misspelt key": (
        lambda t: t.replace("tension_max = 5000.0", "tension_mx = 5000.0"),
        r"cogiro.toml: cable_defaults.tension_mx is not a known field",
    ),
    "negative mass": (
        lambda t: t.replace("mass = 91.058", "mass = -91.058"),
        r"cogiro.toml: platform.mass must be a finite number > 0 \[kg\], got -91.058",
    ),
    "negative weight": (
        lambda t: t.replace("w = 0.62784", "w = -0.62784"),
        r"cogiro.toml: cable_defaults.w \(for cables\[0\]\) must be >= 0 \[N/m\]",
    ),
    "asymmetric inertia": (
        lambda t: t.replace("[-0.453, 35.982, -1.539]", "[0.453, 35.982, -1.539]"),
        r"cogiro.toml: platform.inertia must be symmetric",
    ),
    "reversed workspace": (
        lambda t: t.replace("lower = [-7.0, -5.0, 0.0]", "lower = [-7.0, 6.0, 0.0]"),
        r"cogiro.toml: workspace.lower\[1\] must be <= bounds\[1, 1\] = 5.0",
    ),
    "other format": (
        lambda t: t.replace('format = "cablesag-robot"', 'format = "urdf"'),
        r"cogiro.toml: format must be 'cablesag-robot'",
    ),
}


@pytest.mark.parametrize("case", sorted(CORRUPTIONS))
def test_corrupted_file_is_refused_naming_file_and_field(tmp_path, cogiro_text, case):
    corrupt, match = CORRUPTIONS[case]
    text = corrupt(cogiro_text)
    assert text != cogiro_text, "the corruption must change the file"
    path = _write(tmp_path, text)
    with pytest.raises(ValueError, match=match):
        load_robot(path)


def test_errors_name_the_path_given(tmp_path, cogiro_text):
    path = _write(tmp_path, cogiro_text.replace("mass = 91.058", "mass = 0"), "my robot.toml")
    with pytest.raises(ValueError, match=re.escape(str(path)) + ": platform.mass must be"):
        load_robot(path)


def test_unknown_name_and_wrong_suffix_are_refused(tmp_path):
    with pytest.raises(
        ValueError, match=r"'cogirro' is neither a built-in robot \(cogiro, cogiro-pulleys, fast\)"
    ):
        load_robot("cogirro")
    path = _write(tmp_path, "name = 1", "robot.yaml")
    with pytest.raises(
        ValueError, match=r"must be one of our .toml files .* got the suffix '.yaml'"
    ):
        load_robot(path)


def test_load_robot_overrides_are_validated():
    robot = load_robot("cogiro", EA=1e6, mass=210.0)
    np.testing.assert_array_equal(robot.EA, np.full(8, 1e6))
    assert robot.mass == 210.0
    with pytest.raises(ValueError, match=r"w\[0\] must be >= 0"):
        load_robot("cogiro", w=-1.0)


def test_duplicate_cable_names_are_refused(tmp_path, cogiro_text):
    # issue 13: two cables of the same name were accepted
    text = cogiro_text.replace('name = "cable 2"', 'name = "cable 1"', 1)
    with pytest.raises(
        ValueError, match=r"cables\[1\]\.name must be unique, but cable 0 has the same name"
    ):
        load_robot(_write(tmp_path, text))


def test_a_file_that_is_not_utf8_is_refused_naming_the_file(tmp_path, cogiro_text):
    path = tmp_path / "latin.toml"
    path.write_bytes(cogiro_text.replace("CoGiRo", "CoGiRo \u00e9", 1).encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin\.toml: a robot file must be UTF-8 text, but "):
        load_robot(path)


def test_more_cables_than_the_limit_are_refused_before_parsing(tmp_path, cogiro_text):
    from cablesag.robot.description import MAX_CABLES

    head, _, cable = cogiro_text.partition("[[cables]]")
    cable = "[[cables]]" + cable.split("[[cables]]")[0]
    text = head + cable.replace('name = "cable 1"\n', "") * (MAX_CABLES + 1)
    with pytest.raises(ValueError, match=rf"holds {MAX_CABLES + 1} \[\[cables\]\] tables, more "):
        load_robot(_write(tmp_path, text))
