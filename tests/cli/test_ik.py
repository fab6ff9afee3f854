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


def _hefty_domain_is_checked() -> bool:
    """Whether the hefty models flag an H outside eq. 31's domain (issue 13, item 1)."""
    with np.errstate(all="ignore"):  # today's kernel warns on its NaN
        r = cables.model("hefty-r2").inverse(8.0, -4.0, 1e-3, EA=287178.5, w=0.62784)
    return not bool(np.all(r.converged))


@pytest.mark.xfail(
    not _hefty_domain_is_checked(),
    reason="issue 13 item 1: hefty-r2 returns L0 < 0 marked converged for H near EA "
    "(fixed with the compiled cable models)",
    strict=True,
)
def test_ik_with_a_model_outside_its_domain_says_so_and_exits_1(capsys):
    # the reproducer: EA = 500 N makes R = H / EA large, every L0 came out -2.66 m
    code, data = run_json(
        capsys, "--com", "0", "0", "1", "--mass", "210", "--model", "hefty-r2", "--EA", "500"
    )
    entry = data["models"]["hefty-r2"]
    assert entry["feasible"] is False and entry["reason"]
    assert entry["L0"] == [None] * 8
    assert data["feasible"] is False and "hefty-r2" in data["reason"]
    assert code == 1


def test_a_model_without_an_answer_is_named_and_the_others_shown(capsys):
    # 500 kg at (5.9, 1.8, 4): the massless analysis finds no tensions, the simplified does
    argv = ["--com", "5.9", "1.8", "4", "--mass", "500", "--model", "all"]
    code, data = run_json(capsys, *argv)
    assert code == 1 and data["feasible"] is False
    for name, entry in data["models"].items():
        fed_by_massless = name in ("massless", "elastic")
        assert entry["feasible"] is not fed_by_massless, name
        assert bool(entry["reason"]) is fed_by_massless, name
        assert (entry["L0"] == [None] * 8) is fed_by_massless, name
    assert data["reason"].startswith("massless, elastic: massless tension distribution failed")
    assert data["nu_max"] == data["models"]["hefty-r2"]["nu_max"]  # over the models answering
    assert main(["ik", *argv]) == 1
    out = capsys.readouterr().out
    assert "no valid answer for massless, elastic: massless tension distribution failed" in out
    assert "unstrained lengths L0: elastic-catenary [m]" in out  # the others' table is shown
    lengths = out.split("the others' difference [mm]")[1].split("forces [N]")[0]
    assert "hefty-r2" in lengths and "massless" not in lengths


def test_end_tensions_past_the_limits_are_flagged(capsys):
    # With bounds on H (eq. 24) a feasible pose may have tension_A above tension_max.
    argv = ["--com", "5.5", "-3.1", "4", "--mass", "500", "--model", "elastic-catenary"]
    code, data = run_json(capsys, *argv)
    entry = data["models"]["elastic-catenary"]
    assert code == 0 and data["feasible"] is True and entry["feasible"] is True
    assert max(entry["tension_A"]) > 5000.0 and max(entry["H"]) <= 5000.0
    assert entry["within_limits"] is False and data["within_limits"] is False
    assert any(
        "an end tension passes the tension limits at this feasible pose (--bounds H bounds H "
        "(eq. 24)): tension_A of cable 7 is 5048.9 N, above tension_max = 5000 N" in note
        for note in data["warnings"]
    )
    assert main(["ik", *argv]) == 0
    out = capsys.readouterr().out
    assert "cable 7 (outside limits)" in out and "within limits" in out
    # at the workspace centre every end tension is within the limits
    code, data = run_json(capsys, "--com", "0", "0", "1", "--mass", "210")
    assert code == 0 and data["within_limits"] is True
    assert all(entry["within_limits"] for entry in data["models"].values())
    assert not any("end tension" in note for note in data["warnings"])


def test_help_explains_what_the_bounds_bound(capsys):
    with pytest.raises(SystemExit):
        main(["ik", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--bounds H (eq. 24, the paper's choice and the default) the limits bound" in text
    assert "within_limits" in text
