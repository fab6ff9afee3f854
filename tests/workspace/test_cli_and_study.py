"""``cablesag workspace`` and the workspace study of ``cablesag reproduce``."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from cablesag.cli.main import main
from cablesag.studies.workspace import run_workspace_study
from cablesag.workspace import compute_workspace, make_grid


def test_cli_writes_grid_maps_and_summary(cogiro, tmp_path, capsys):
    out = tmp_path / "ws"
    rc = main(
        [
            "workspace",
            "--mass",
            "300",
            "--step",
            "0.8",
            "--nu-min",
            "0.02",
            "--out",
            str(out),
            "--no-progress",
            "--json",
        ]
    )
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    ref = compute_workspace(cogiro, make_grid(cogiro.bounds, 0.8), mass=300.0, nu_min=0.02)
    assert summary["count"] == {r: ref.count(r) for r in ("massless", "simplified", "valid")}
    data = np.load(out / "workspace.npz")
    np.testing.assert_array_equal(data["valid"], ref.mask_grid("valid"))
    np.testing.assert_allclose(data["margin_simplified"].ravel(), ref.margins["simplified"])
    for name in ("workspace_slices.png", "workspace_3d.png", "summary.md", "summary.json"):
        assert (out / name).stat().st_size > 0
    assert "| simplified WFW, valid |" in (out / "summary.md").read_text()


def test_cli_slices_as_csv_with_a_range_and_a_wrench_box(cogiro, tmp_path, capsys):
    out = tmp_path / "ws"
    box = ["-50", "-50", "-100", "0", "0", "0", "50", "50", "100", "0", "0", "0"]
    rc = main(
        [
            "workspace",
            "--z",
            "1.5",
            "3",
            "--step",
            "0.5",
            "--x-range",
            "-4",
            "4",
            "--format",
            "csv",
            "--wrench-box",
            *box,
            "--out",
            str(out),
            "--no-progress",
            "--no-plots",
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert "| z [m] |" in text
    with (out / "workspace.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 17 * 21 * 2
    xs = np.array([float(r["x"]) for r in rows])
    assert xs.min() == -4.0 and xs.max() == 4.0
    com = np.array([[float(r[k]) for k in "xyz"] for r in rows])
    ref = compute_workspace(
        cogiro, com, nu_min=0.02, wrench_box=np.reshape([float(b) for b in box], (2, 6))
    )
    np.testing.assert_array_equal([r["valid"] == "1" for r in rows], ref.mask("valid"))
    assert "volume_m3" not in json.loads((out / "summary.json").read_text())


def test_cli_bad_input_exits_with_status_2(tmp_path, capsys):
    rc = main(["workspace", "--step", "-1", "--out", str(tmp_path), "--no-progress"])
    assert rc == 2
    assert "step must be > 0" in capsys.readouterr().err
    rc = main(["workspace", "--step", "1", "2", "--out", str(tmp_path), "--no-progress"])
    assert rc == 2
    assert "--step takes one value or three" in capsys.readouterr().err


def test_workspace_study_writes_its_table_and_figures(cogiro, tmp_path):
    calls: list[tuple[int, int]] = []
    study = run_workspace_study(
        cogiro, tmp_path, quick=True, progress=lambda d, t: calls.append((d, t))
    )
    assert calls and calls[-1][0] == calls[-1][1]
    for name in (
        "workspace.csv",
        "workspace_slices.png",
        "workspace_3d.png",
        "workspace_validity.png",
        "workspace_summary.json",
    ):
        assert (tmp_path / name).stat().st_size > 0
    with (tmp_path / "workspace.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == study.table["mass"].size == 3 * 3 + 3
    valid = study.table["valid_m3"]
    assert np.all(np.isfinite(valid)) and np.all(valid <= study.table["simplified_m3"] + 1e-9)
    # Per mass, the valid region shrinks as nu_min falls.
    plain = study.table["eta_max"] == 0.0
    for m in np.unique(study.table["mass"]):
        sel = plain & (study.table["mass"] == m)
        order = np.argsort(-study.table["nu_min"][sel])
        assert np.all(np.diff(valid[sel][order]) <= 0)
    text = study.markdown()
    assert "| total mass [kg] |" in text and "Findings:" in text
    assert len(study.findings()) == 5


@pytest.mark.parametrize("name", ["fast"])
def test_workspace_study_runs_on_another_robot(name, tmp_path):
    from cablesag.robot import load_robot

    study = run_workspace_study(load_robot(name), tmp_path, quick=True)
    assert study.table["simplified_m3"].max() > 0
