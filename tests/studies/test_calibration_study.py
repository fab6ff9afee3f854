"""The calibration study on the shipped Table I measurements, alone and inside reproduce."""

from __future__ import annotations

import csv
import filecmp

import pytest

import cablesag
from cablesag.studies.calibration import (
    COGIRO_CABLE_AREA,
    DATA_SHEET_E,
    run_calibration_study,
    table1_measurements_file,
)
from cablesag.studies.reproduce import reproduce


def test_the_shipped_file_is_the_shared_one(cogiro_measurements):
    assert filecmp.cmp(table1_measurements_file(), cogiro_measurements, shallow=False)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("calibration")
    return out, run_calibration_study(cablesag.load_robot("cogiro"), out, plots=True)


def test_files_and_numbers(study):
    out, s = study
    names = sorted(p.name for p in s.files)
    assert names == [
        "calibration.csv",
        "calibration.md",
        "calibration.png",
        "calibration_models.csv",
    ]
    rows = list(csv.DictReader((out / "calibration.csv").read_text().splitlines()))
    assert len(rows) == 12
    assert [r["pose"] for r in rows if r["outlier"] == "1"] == ["P7", "P7", "P11"]
    assert s.E == pytest.approx(s.result.values["EA"] / COGIRO_CABLE_AREA)
    assert 0.5 * DATA_SHEET_E[0] < s.E < DATA_SHEET_E[0] * 1.2
    assert s.explained == {6: "the sign of y", 7: "the sign of y", 11: "the sign of z"}
    lines = (out / "calibration_models.csv").read_text().splitlines()
    models = {r["model"]: r for r in csv.DictReader(lines)}
    # a softer cable: the models without elasticity get worse, hefty-r2 stays ahead of them
    assert float(models["massless"]["dX_mean_calibrated"]) > float(
        models["massless"]["dX_mean_nominal"]
    )
    assert float(models["hefty-r2"]["dX_mean_calibrated"]) < float(
        models["hefty-r1"]["dX_mean_calibrated"]
    )


def test_markdown_says_what_the_data_can_and_cannot_tell(study):
    out, s = study
    text = (out / "calibration.md").read_text()
    assert text == s.markdown
    for phrase in (
        "GPa",
        "data sheet's range (17-120 GPa)",
        "leave one pose out",
        "P7 (line 8)",
        "P11 (line 13)",
        "the sign of z",
        "Cannot: EA against the moving mass",
        "Cannot: per-cable length offsets",
        "![calibration.png](calibration.png)",
    ):
        assert phrase in text, phrase
    assert "nan" not in text.lower().replace("nanometre", "")


def test_reproduce_includes_the_calibration(tmp_path):
    result = reproduce(
        cablesag.load_robot("cogiro"), tmp_path, quick=True, plots=False, workspace=False
    )
    assert result.calibration is not None
    assert (tmp_path / "calibration.csv") in result.files
    assert (
        "## Calibration of EA on the measured Table I poses" in (tmp_path / "report.md").read_text()
    )
    assert "calibration" in result.seconds


def test_other_robots_skip_it(tmp_path):
    result = reproduce(
        cablesag.load_robot("fast"), tmp_path, quick=True, plots=False, workspace=False
    )
    assert result.calibration is None
    assert not (tmp_path / "calibration.csv").exists()
