"""``cablesag ik``: JSON keys and values, tables, options and errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

import cablesag
from cablesag import cables
from cablesag.cli.main import main
from cablesag.kinematics.inverse import inverse_kinematics


def run_json(capsys, *argv):
    code = main(["ik", *argv, "--json"])
    out = capsys.readouterr().out
    return code, json.loads(out)


def test_json_holds_the_documented_keys(capsys):
    code, data = run_json(capsys, "--com", "0", "0", "1", "--mass", "210")
    assert code == 0
    for key in ("feasible", "nu_max", "eta_max", "models"):
        assert key in data
    assert data["feasible"] is True
    assert set(data["models"]) == set(cables.MODEL_NAMES)
    for name, entry in data["models"].items():
        for key in ("L0", "H", "V", "tension_B", "tension_A"):
            assert len(entry[key]) == 8, (name, key)
            assert all(isinstance(v, float) for v in entry[key])


def test_json_values_equal_the_library(capsys):
    robot = cablesag.load_robot("cogiro")
    code, data = run_json(
        capsys,
        "--com",
        "1",
        "-0.5",
        "1.2",
        "--mass",
        "300",
        "--model",
        "hefty-r1",
        "--euler",
        "2",
        "0",
        "-3",
        "--degrees",
        "--analysis",
        "exact",
    )
    assert code == 0 and list(data["models"]) == ["hefty-r1"]
    ik = inverse_kinematics(
        robot,
        com=(1, -0.5, 1.2),
        euler=np.deg2rad([2, 0, -3]),
        mass=300.0,
        model="hefty-r1",
        analysis="exact",
    )
    entry = data["models"]["hefty-r1"]
    for key in ("L0", "H", "V", "tension_B", "tension_A"):
        np.testing.assert_allclose(entry[key], getattr(ik, key), rtol=1e-14)
    np.testing.assert_allclose(data["nu_max"], ik.nu_max, rtol=1e-14)
    np.testing.assert_allclose(data["eta_max"], ik.eta_max, rtol=1e-14)
    np.testing.assert_allclose(data["com"], [1, -0.5, 1.2], atol=1e-12)


def test_position_gives_the_same_as_the_corresponding_com(capsys):
    robot = cablesag.load_robot("cogiro")
    position = np.array([0.5, 0.5, 1.0])
    com = position + robot.com
    _, a = run_json(capsys, "--position", *map(str, position), "--model", "elastic")
    _, b = run_json(capsys, "--com", *map(str, com), "--model", "elastic")
    np.testing.assert_allclose(a["models"]["elastic"]["L0"], b["models"]["elastic"]["L0"])


def test_infeasible_pose_exits_1_with_null_values(capsys):
    code, data = run_json(capsys, "--com", "0", "0", "1", "--mass", "5000", "--model", "hefty-r2")
    assert code == 1
    assert data["feasible"] is False and data["reason"]
    assert data["models"]["hefty-r2"]["L0"] == [None] * 8


def test_table_output(capsys):
    code = main(["ik", "--com", "0", "0", "1", "--mass", "210"])
    out = capsys.readouterr().out
    assert code == 0
    assert (
        "unstrained lengths L0: elastic-catenary [m]" in out
        and "hefty-r2" in out
        and "cable 8" in out
    )
    assert "forces [N]" in out


def test_warning_is_reported_not_raised(capsys):
    code, data = run_json(capsys, "--com", "0", "0", "1", "--nu-warn", "0.001")
    assert code == 0
    assert any("nu_max" in note for note in data["warnings"])


def test_bad_names_are_clear_errors(capsys):
    assert main(["ik", "--com", "0", "0", "1", "--model", "rigid"]) == 2
    err = capsys.readouterr().err
    assert "model must be one of 'massless'" in err and "'all'" in err and "'rigid'" in err
    assert main(["ik", "--com", "0", "0", "1", "--method", "lp"]) == 2
    assert "method must be one of 'polygon'" in capsys.readouterr().err
    assert main(["ik", "--com", "0", "0", "1", "--analysis", "rigid"]) == 2
    assert "analysis must be one of" in capsys.readouterr().err
    assert main(["ik", "--robot", "nosuchrobot", "--com", "0", "0", "1"]) == 2
    assert "nosuchrobot" in capsys.readouterr().err


def test_both_com_and_position_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["ik", "--com", "0", "0", "1", "--position", "0", "0", "1"])
    assert exc.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_robot_with_six_cables_defaults_to_the_qp(capsys):
    code, data = run_json(
        capsys,
        "--robot",
        "fast",
        "--position",
        "0",
        "0",
        "150",
        "--model",
        "elastic-catenary",
        "--nu-warn",
        "inf",
    )
    assert code == 0 and data["method"] == "qp" and data["feasible"] is True
    assert len(data["models"]["elastic-catenary"]["L0"]) == 6
