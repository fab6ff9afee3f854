"""``cablesag calibrate``: the shared Table I file, the TOML robot it writes, errors."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import cablesag
from cablesag.calibration import read_measurements
from cablesag.cli.main import main


def test_table_i_file_writes_a_calibrated_robot(capsys, tmp_path, cogiro_measurements):
    out = tmp_path / "calibrated.toml"
    code = main(
        [
            "calibrate",
            "--measurements",
            str(cogiro_measurements),
            "--params",
            "EA",
            "--out",
            str(out),
        ]
    )
    text = capsys.readouterr().out
    assert code == 0
    for expected in (
        "identified parameters",
        "EA",
        "[N]",
        "outliers",
        "P7 (line 8)",
        "P11 (line 13)",
    ):
        assert expected in text
    assert "residuals: predicted minus measured centre of mass [mm]" in text
    # the same defaults as the library
    robot = cablesag.load_robot("cogiro")
    meas = read_measurements(cogiro_measurements, robot)
    res = cablesag.calibrate(robot, **meas.arguments())
    written = cablesag.load_robot(out)
    np.testing.assert_allclose(written.EA, res.values["EA"], rtol=1e-15)
    assert "EA = " in written.description and "table1-odd-poses.csv" in written.description
    np.testing.assert_array_equal(written.anchors, robot.anchors)
    assert f"{res.values['EA']:.6g}" in text


def test_json(capsys, cogiro_measurements):
    code = main(
        [
            "calibrate",
            "--measurements",
            str(cogiro_measurements),
            "--params",
            "EA,com_offset.z",
            "--no-cross-validation",
            "--json",
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert [p["name"] for p in data["parameters"]] == ["EA", "com_offset.z"]
    assert data["cv_rms"] is None
    assert [r["outlier"] for r in data["rows"]].count(True) == 3
    assert len(data["rows"]) == 12 and data["rows"][0]["line"] == 2


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--measurements", "missing.csv"], "does not exist"),
        (["--params", "EA,colour"], "unknown parameter 'colour'"),
        (["--out", "robot.txt"], r"--out must be a \.toml file"),
        (["--out", "no/such/folder/r.toml"], "does not exist"),
        (["--scale", "-1"], r"scale must be a finite number > 0 \[m\]"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, cogiro_measurements, args, match):
    base = ["calibrate", "--measurements", str(cogiro_measurements)]
    if args[0] == "--measurements":
        base = ["calibrate", "--measurements", str(tmp_path / args[1])]
        args = []
    code = main(base + args)
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("cablesag: error: ") and err.count("\n") == 1
    assert re.search(match, err)


def test_bad_csv_names_the_line(capsys, tmp_path):
    path = tmp_path / "m.csv"
    path.write_text(
        "pose,com_x,com_y,com_z,mass,model,measured_x,measured_y,measured_z\nP,0,0,1,210,massless,0,0,z\n"
    )
    code = main(["calibrate", "--measurements", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert "m.csv: line 2, column 'measured_z': must be a number [m], got 'z'" in err
