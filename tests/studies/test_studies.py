"""The three studies of the paper on CoGiRo (quick sampling) and the report built from them."""

from __future__ import annotations

import numpy as np
import pytest

import cablesag
from cablesag.studies import (
    MODELS,
    findings,
    pose_table,
    run_payload_study,
    run_poses_study,
    run_trajectory_study,
)
from cablesag.studies.poses import PAPER_POSES
from cablesag.studies.trajectory import COGIRO_WAYPOINTS, default_trajectory


@pytest.fixture(scope="module")
def cogiro():
    return cablesag.load_robot("cogiro")


@pytest.fixture(scope="module")
def tables(cogiro):
    # The full studies (a few seconds): the bars hold at every sample, not only at a few.
    return {
        "trajectory": run_trajectory_study(cogiro),
        "payload": run_payload_study(cogiro),
        "poses": run_poses_study(cogiro),
    }


def _samples(table):
    return len(table) // len(MODELS)


def test_every_sample_and_model_has_a_row(cogiro, tables):
    for name, table in tables.items():
        assert not table.failures, (name, table.failures)
        assert table.models == MODELS
        assert len(table) % len(MODELS) == 0
        for col in ("model", "dL", "dX", "nu_max", "eta_max"):
            assert col in table.columns
        for col, values in table.columns.items():
            if values.dtype.kind == "f":
                assert np.all(np.isfinite(values)), (name, col)
    assert "t" in tables["trajectory"].columns
    assert "mass" in tables["payload"].columns
    assert {"pose", "x", "y", "z"} <= set(tables["poses"].columns)
    assert _samples(tables["poses"]) == 12
    assert _samples(tables["payload"]) == 71
    assert _samples(tables["trajectory"]) == default_trajectory(cogiro).t.size


def test_trajectory_follows_the_documented_path(cogiro, tables):
    t = tables["trajectory"]
    tr = default_trajectory(cogiro)
    np.testing.assert_allclose(t.column("t", "massless"), tr.t)
    xyz = np.column_stack([t.column(c, "massless") for c in "xyz"])
    np.testing.assert_allclose(xyz, tr.position)
    np.testing.assert_allclose(xyz[0], COGIRO_WAYPOINTS[0], atol=1e-12)
    np.testing.assert_allclose(xyz[-1], COGIRO_WAYPOINTS[-1], atol=1e-12)
    assert t.settings["mass"] == 500.0


def test_poses_are_table_one(tables):
    t = tables["poses"]
    xyz = np.column_stack([t.column(c, "hefty-r2") for c in "xyz"])
    np.testing.assert_array_equal(xyz, PAPER_POSES)
    assert list(t.column("pose", "hefty-r2")) == [f"P{k}" for k in range(1, 13)]
    assert t.settings["mass"] == 210.0


def test_hefty_r2_below_massless_and_r1_everywhere(tables):
    for name, table in tables.items():
        r2 = table.column("dX", "hefty-r2")
        for other in ("massless", "hefty-r1"):
            worse = r2 >= table.column("dX", other)
            assert not worse.any(), (name, other, np.flatnonzero(worse))


def test_exact_row_is_the_self_check(tables):
    for table in tables.values():
        assert np.all(table.column("dX", "exact") < 1e-6)
        np.testing.assert_array_equal(table.column("dL", "elastic-catenary"), 0.0)


def test_payload_trade_off(tables):
    # Paper, Fig. 4: nu_max falls and eta_max rises with the payload (simplified analysis).
    t = tables["payload"]
    mass = t.column("mass", "hefty-r2")
    assert np.all(np.diff(mass) > 0)
    for model in ("hefty-r2", "massless", "exact"):
        assert np.all(np.diff(t.column("nu_max", model)) < 0), model
        assert np.all(np.diff(t.column("eta_max", model)) > 0), model


def test_payload_masses_and_explicit_inputs(cogiro):
    t = run_payload_study(cogiro, masses=[150.0, 250.0], models=("massless", "hefty-r2"))
    assert t.models == ("massless", "hefty-r2")
    np.testing.assert_array_equal(t.column("mass", "massless"), [150.0, 250.0])
    with pytest.raises(
        ValueError, match=r"masses is the total moving mass .* >= the platform's own mass"
    ):
        run_payload_study(cogiro, masses=[100.0, 0.0])
    with pytest.raises(ValueError, match=r"com must have shape \(3,\)"):
        run_payload_study(cogiro, com=[[0.0, 0.0, 0.0]])


def test_progress_is_reported(cogiro):
    calls = []
    run_poses_study(cogiro, models=("hefty-r2",), progress=lambda d, n: calls.append((d, n)))
    assert calls[-1] == (12, 12)


def test_pose_table_layout(tables):
    text = pose_table(tables["poses"])
    lines = text.strip().splitlines()
    assert len(lines) == 2 + 12
    assert "dX hefty-r2 [cm]" in lines[0] and "nu_max" in lines[0]
    assert lines[2].startswith("| P1 | (0.000, 0.000, 1.000)")


def test_findings_are_computed_from_the_numbers(tables):
    found = findings(tables)
    titles = [f.title for f in found]
    assert any("most accurate" in t for t in titles)
    assert any("nu_max falls" in t for t in titles)
    verdicts = {f.title: f.verdict for f in found}
    trade = next(v for t, v in verdicts.items() if "nu_max falls" in t)
    assert trade == "agrees"
    # A table where hefty-r2 is made worse than massless must flip the verdict.
    bad = dict(tables)
    p = tables["poses"]
    cols = dict(p.columns)
    dx = cols["dX"].copy()
    r2 = cols["model"] == "hefty-r2"
    dx[r2] = 1.0
    cols["dX"] = dx
    bad["poses"] = type(p)(p.name, p.variables, cols, p.failures, p.settings)
    flipped = {f.title: f.verdict for f in findings(bad)}
    assert flipped["hefty-r2 is below massless and hefty-r1 at every sample"] == "does not agree"
