"""``cablesag reproduce``: the files it promises, with the columns and no NaN."""

from __future__ import annotations

import csv
import math
import subprocess
import sys

import pytest

from cablesag.cli.main import main

MODELS = ("massless", "elastic", "hefty-r1", "hefty-r2", "hefty-r3", "elastic-catenary", "exact")
VARIABLES = {"trajectory": ("t",), "payload": ("mass",), "poses": ("pose", "x", "y", "z")}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    code = main(["reproduce", "--out", str(out), "--quick", "--no-progress"])
    assert code == 0
    return out


def _rows(path):
    with path.open() as fh:
        return list(csv.DictReader(fh))


@pytest.mark.parametrize("study", ["trajectory", "payload", "poses"])
def test_csv_long_form_without_nan(results, study):
    rows = _rows(results / f"{study}.csv")
    assert rows
    for col in ("model", "dL", "dX", "nu_max", "eta_max", *VARIABLES[study]):
        assert col in rows[0], col
    # A row for every sample and model.
    key = VARIABLES[study][0]
    samples = {r[key] for r in rows}
    assert len(rows) == len(samples) * len(MODELS)
    for s in samples:
        assert sorted(r["model"] for r in rows if r[key] == s) == sorted(MODELS)
    for r in rows:
        for col in ("dL", "dX", "nu_max", "eta_max"):
            assert math.isfinite(float(r[col])), (study, col, r)


def test_figures_and_report(results):
    for name in ("trajectory.png", "payload.png", "poses.png", "robot_sag.png"):
        data = (results / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        assert len(data) > 20_000, name
    report = (results / "report.md").read_text()
    for heading in ("## Findings", "## Table I, simulated", "## Workspace", "## Samples left out"):
        assert heading in report
    assert "quick run" in report
    # The workspace study's outputs and its finding in the report.
    assert (results / "workspace.csv").exists()
    assert "valid workspace shrinks" in report
    assert "*Paper:*" in report and "*Ours:*" in report and "*Why:*" in report
    # The exact model's one-pose speed, timed in the run (300 calls of each in a quick run).
    assert "the exact model at control-loop speed (beyond the paper)" in report
    assert "300 calls each" in report and "| speed |" in report
    # The pulley study (CoGiRo on cogiro-pulleys): its table in the report, figure and rows.
    assert "## Swivel pulleys: what ignoring them costs" in report
    assert (results / "pulleys.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = _rows(results / "pulleys.csv")
    assert {r["part"] for r in rows} == {"poses", "trajectory"}
    assert sorted({r["model"] for r in rows}) == sorted(MODELS)
    assert all(math.isfinite(float(r["dX_ignored"])) for r in rows)


def test_no_plots_and_another_robot(tmp_path):
    code = main(
        [
            "reproduce",
            "--out",
            str(tmp_path),
            "--quick",
            "--no-plots",
            "--no-workspace",
            "--no-progress",
            "--robot",
            "fast",
        ]
    )
    assert code == 0
    assert (tmp_path / "poses.csv").exists()
    assert not list(tmp_path.glob("*.png"))
    assert "fast" in (tmp_path / "report.md").read_text().lower()


def test_caspr_model_with_cable_data(tmp_path, caspr_models):
    # CASPR's CoGiRo with the paper's cable: the same robot, so the same poses table.
    cables_xml = caspr_models / "CoGiRo" / "CoGiRo_cables.xml"
    code = main(
        [
            "reproduce",
            "--out",
            str(tmp_path),
            "--quick",
            "--no-plots",
            "--no-workspace",
            "--no-progress",
            "--robot",
            str(cables_xml),
            "--EA",
            str(35e9 * 8.2051e-6),
            "--w",
            "0.62784",
        ]
    )
    assert code == 0
    rows = _rows(tmp_path / "poses.csv")
    assert len(rows) == 12 * len(MODELS)


def test_bad_robot_is_a_clear_error(tmp_path, capsys):
    code = main(["reproduce", "--out", str(tmp_path), "--robot", "no-such-robot", "--quick"])
    assert code == 2
    assert "no-such-robot" in capsys.readouterr().err


def test_help_lists_the_options():
    out = subprocess.run(
        [sys.executable, "-m", "cablesag", "reproduce", "--help"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    for option in ("--out", "--robot", "--quick", "--no-plots"):
        assert option in out
    assert "cablesag-results" in out
