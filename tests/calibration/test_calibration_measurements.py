"""The measurement CSV reader: both forms of a row, the shared Table I file, clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cablesag
from cablesag.calibration import read_measurements

HEADER = "pose,com_x,com_y,com_z,mass,model,measured_x,measured_y,measured_z"


@pytest.fixture(scope="module")
def robot():
    return cablesag.load_robot("cogiro")


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "m.csv"
    path.write_text(text)
    return path


def _chords(robot, com):
    B = com[:, None, :] - np.asarray(robot.com) + np.asarray(robot.attachments)
    return np.linalg.norm(B - np.asarray(robot.anchors), axis=-1)


def test_shared_table_i_file(robot, cogiro_measurements):
    meas = read_measurements(cogiro_measurements, robot)
    assert len(meas) == 12
    assert meas.labels.tolist()[:4] == ["P1", "P1", "P3", "P3"]
    assert meas.lines.tolist()[:2] == [2, 3]
    np.testing.assert_allclose(meas.mass, 210.0)
    massless = meas.model == "massless"
    assert massless.sum() == 6
    # massless: the chord at the commanded pose (orientation 0), computed here directly
    np.testing.assert_allclose(
        meas.L0[massless], _chords(robot, meas.commanded_com[massless]), rtol=1e-14
    )
    # hefty-r1 differs from the chord by well under a millimetre (the file's README)
    diff = meas.L0[~massless] - _chords(robot, meas.commanded_com[~massless])
    assert np.all(diff > 0) and np.all(diff < 1e-3)
    assert meas.measured_com[-1].tolist() == [-1.499, -0.502, -0.706]
    assert meas.measured_euler is None
    args = meas.arguments()
    assert args["groups"][:2] == ["P1", "P1"]
    np.testing.assert_array_equal(args["guess_com"], meas.commanded_com)
    assert meas.describe(7) == "P7 (line 9)"


def test_lengths_form_with_orientation(robot, tmp_path):
    L = [10.0 + 0.1 * i for i in range(8)]
    cols = ",".join(f"L0_{i + 1}" for i in range(8))
    text = (
        "# a comment line\n"
        f"mass,{cols},measured_x,measured_y,measured_z,measured_a,measured_b,measured_c\n"
        f"250,{','.join(map(str, L))},0.1,0.2,0.9,0.001,-0.002,0.003\n"
        "\n"
        f"250,{','.join(map(str, L))},0.1,0.2,0.9,,,\n"
    )
    meas = read_measurements(_write(tmp_path, text), robot)
    np.testing.assert_array_equal(meas.L0, [L, L])
    np.testing.assert_array_equal(meas.measured_euler[0], [0.001, -0.002, 0.003])
    assert np.isnan(meas.measured_euler[1]).all()
    assert meas.labels.tolist() == ["row 3", "row 5"]
    assert np.isnan(meas.commanded_com).all() and meas.arguments()["guess_com"] is None


def test_pose_form_uses_the_models_lengths(robot, tmp_path):
    text = HEADER + ",euler_a,euler_b,euler_c\nA,0.5,0.5,1.0,210,hefty-r2,0.5,0.5,0.98,0.01,0,0\n"
    meas = read_measurements(_write(tmp_path, text), robot)
    ik = cablesag.inverse_kinematics(
        robot, com=(0.5, 0.5, 1.0), euler=(0.01, 0, 0), mass=210.0, model="hefty-r2"
    )
    np.testing.assert_array_equal(meas.L0[0], ik.L0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty"),
        (HEADER + "\n", r"no measured state after the header \(line 1\)"),
        (HEADER + ",colour\n", r"line 1: unknown column 'colour' \(column 10\)"),
        ("pose,L0_9,mass,measured_x,measured_y,measured_z\n", "has 8 cables: L0_1 to L0_8"),
        (HEADER.replace(",mass", "") + "\n", "missing column 'mass'"),
        (HEADER.replace(",model", "") + "\n", "missing column 'model'"),
        ("pose,mass,measured_x,measured_y,measured_z\n", "no commanded state"),
        (HEADER + ",pose\n", "column 'pose' appears twice"),
        (HEADER + ",measured_a\n", "missing column 'measured_b'"),
        (HEADER + "\nP1,0,0,1,210,massless,0,0\n", r"line 2: 8 cells, but the header has 9"),
        (HEADER + "\nP1,0,0,1,heavy,massless,0,0,0.9\n", r"line 2, column 'mass': .*got 'heavy'"),
        (HEADER + "\nP1,0,0,1,-5,massless,0,0,0.9\n", r"column 'mass': must be > 0 \[kg\]"),
        (HEADER + "\nP1,0,0,1,210,massless,0,nan,0.9\n", r"column 'measured_y': must be finite"),
        (HEADER + "\nP1,0,0,1,210,hefty,0,0,0.9\n", r"column 'model': must be one of .*'hefty'"),
        (HEADER + "\nP1,0,,1,210,massless,0,0,0.9\n", r"line 2, column 'com_y': no commanded"),
        (HEADER + "\nP1,30,0,1,210,massless,0,0,0.9\n", "not wrench-feasible"),
    ],
)
def test_errors_name_the_line_column_and_value(robot, tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        read_measurements(_write(tmp_path, text), robot)


def test_error_names_the_file(robot, tmp_path):
    path = _write(tmp_path, HEADER + "\nP1,0,0,1,210,massless,0,0,x\n")
    with pytest.raises(ValueError, match=r"m\.csv: line 2, column 'measured_z'"):
        read_measurements(path, robot)
    with pytest.raises(ValueError, match="does not exist"):
        read_measurements(tmp_path / "missing.csv", robot)


def test_a_row_with_both_forms_is_refused(robot, tmp_path):
    cols = ",".join(f"L0_{i + 1}" for i in range(8))
    text = f"{HEADER},{cols}\nP1,0,0,1,210,massless,0,0,0.9,{','.join(['10'] * 8)}\n"
    with pytest.raises(ValueError, match="gives both lengths"):
        read_measurements(_write(tmp_path, text), robot)


def test_partial_orientation_is_refused(robot, tmp_path):
    text = HEADER + ",measured_a,measured_b,measured_c\nP1,0,0,1,210,massless,0,0,0.9,0.1,,\n"
    with pytest.raises(ValueError, match="column 'measured_b': empty"):
        read_measurements(_write(tmp_path, text), robot)
