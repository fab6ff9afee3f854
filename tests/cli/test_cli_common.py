"""The options, JSON and console shared by the commands (``cablesag.cli._common``)."""

from __future__ import annotations

import io
import json
import shutil

import numpy as np
import pytest
from rich.console import Console

import cablesag
from cablesag.cli import _common
from cablesag.cli.main import COMMANDS, main


def _strict(text):
    """JSON parsed with NaN and Infinity refused (they are not JSON)."""

    def refuse(name):
        raise ValueError(f"{name} in the JSON output")

    return json.loads(text, parse_constant=refuse)


def test_jsonable_converts_numpy_and_nulls_non_finite_values():
    data = {
        "a": np.array([[1.5, np.nan], [np.inf, -2.0]]),
        "n": np.int64(3),
        "flag": np.bool_(True),
        "zero_d": np.array(0.25),
        "names": (np.str_("cable 1"), "cable 2"),
        "nested": [{"x": np.float32(0.5)}],
    }
    out = _strict(_common.dumps_json(data))
    assert out == {
        "a": [[1.5, None], [None, -2.0]],
        "n": 3,
        "flag": True,
        "zero_d": 0.25,
        "names": ["cable 1", "cable 2"],
        "nested": [{"x": 0.5}],
    }
    assert type(out["n"]) is int and type(out["flag"]) is bool


def test_fk_json_is_strict_json_when_the_solve_fails(capsys):
    # Lengths far too long: the platform falls out of the frame.
    code = main(["fk", "--lengths", *["40"] * 8, "--mass", "210", "--json"])
    assert code == 1
    data = _strict(capsys.readouterr().out)
    assert data["converged"] is False


def test_a_long_title_stays_on_one_line_over_a_narrow_table():
    title = "unstrained lengths L0: hefty-r2 [m], the others' difference [mm]"
    t = _common.table(title.replace("[", r"\["))
    t.add_column("cable")
    t.add_column("hefty-r2")
    t.add_row("cable 1", "10.261061")
    buffer = io.StringIO()
    Console(file=buffer, width=80).print(t)
    lines = buffer.getvalue().splitlines()
    assert lines[0].strip() == title
    assert len(lines[1]) < len(title)  # the table itself kept its natural width


def test_a_short_title_is_centred_over_its_table():
    t = _common.table("cables")
    t.add_column("a long column heading")
    buffer = io.StringIO()
    Console(file=buffer, width=80).print(t)
    first, border = buffer.getvalue().splitlines()[:2]
    assert first.strip() == "cables" and first.index("cables") > 5
    assert len(first.rstrip()) < len(border)


def test_piped_console_is_wide(capsys):
    # Under capsys standard output is not a terminal.
    assert _common.console().width >= _common.PIPE_WIDTH


def test_piped_ik_table_has_whole_titles(capsys):
    assert main(["ik", "--com", "0", "0", "1", "--mass", "210", "--model", "hefty-r2"]) == 0
    out = capsys.readouterr().out
    assert "\nunstrained lengths L0: hefty-r2 [m]\n" in out  # one model: no differences column
    assert "hefty-r2 forces [N] (H from the simplified analysis)" in out


def test_fk_table_keeps_the_units(capsys):
    robot = cablesag.load_robot("cogiro")
    ik = cablesag.inverse_kinematics(
        robot, com=(0.0, 0.0, 1.0), mass=210.0, model="elastic-catenary", analysis="exact"
    )
    assert main(["fk", "--mass", "210", "--lengths", *(f"{v:.12g}" for v in ik.L0)]) == 0
    out = capsys.readouterr().out
    for text in ("position [m]", "centre of mass [m]", "Euler a, b, c [rad]", "L0 [m]", "H [N]"):
        assert text in out


@pytest.mark.parametrize("command", ["ik", "fk", "workspace"])
def test_every_robot_command_reads_a_caspr_file(capsys, caspr_models, command):
    path = str(caspr_models / "CoGiRo" / "CoGiRo_cables.xml")
    argv = {
        "ik": ["ik", "--com", "0", "0", "1", "--model", "elastic", "--json"],
        "fk": ["fk", "--lengths", *["10"] * 8, "--json"],
        "workspace": ["workspace", "--z", "1", "--step", "2", "--no-plots", "--json"],
    }[command]
    assert main([*argv, "--robot", path]) == 2
    assert "--EA and --w" in capsys.readouterr().err
    if command == "workspace":
        return  # refused before any sweep; the sweep itself is tested in tests/workspace
    assert main([*argv, "--robot", path, "--EA", "287178.5", "--w", "0.62784"]) in (0, 1)
    data = _strict(capsys.readouterr().out)
    assert data["robot"] == cablesag.load_robot(path, EA=287178.5, w=0.62784).name


def test_ik_with_caspr_cogiro_equals_the_builtin(capsys, caspr_models):
    path = str(caspr_models / "CoGiRo" / "CoGiRo_cables.xml")
    common = ["ik", "--com", "1", "0.5", "1", "--mass", "210", "--model", "hefty-r2", "--json"]
    assert main([*common, "--robot", path, "--EA", "287178.5", "--w", "0.62784"]) == 0
    caspr = _strict(capsys.readouterr().out)["models"]["hefty-r2"]
    assert main(common) == 0
    builtin = _strict(capsys.readouterr().out)["models"]["hefty-r2"]
    np.testing.assert_allclose(caspr["L0"], builtin["L0"], rtol=1e-9, atol=0)


def _help(capsys, *argv):
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--help"])
    assert exc.value.code == 0
    return capsys.readouterr().out


def test_command_summaries_fit_on_one_line(capsys):
    out = _help(capsys)
    for name in COMMANDS:
        line = next(x for x in out.splitlines() if x.strip().split(" ")[0] == name)
        assert len(line) <= 80
        assert len(line.split(maxsplit=1)) == 2 or name in (
            "calibrate",
            "workspace",
            "reproduce",
        ), line


@pytest.mark.parametrize("command", ["show", "ik", "fk"])
def test_help_examples_run(capsys, monkeypatch, tmp_path, caspr_models, command):
    # Run in a folder holding the CASPR files the show example names.
    for f in ("CoGiRo_cables.xml", "CoGiRo_bodies.xml"):
        shutil.copy(caspr_models / "CoGiRo" / f, tmp_path / f)
    monkeypatch.chdir(tmp_path)
    text = _help(capsys, command)
    examples = [x.strip() for x in text.split("Examples:\n", 1)[1].splitlines() if x.strip()]
    assert examples
    for example in examples:
        argv = example.split()
        assert argv[:2] == ["cablesag", command], example
        assert main(argv[1:]) == 0, example
        capsys.readouterr()
