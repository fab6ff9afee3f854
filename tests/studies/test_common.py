"""Shared study machinery: one evaluation against independent checks, long-form tables, CSV."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import cablesag
from cablesag import cables, geometry
from cablesag.studies.common import (
    MODELS,
    Evaluation,
    StudyTable,
    evaluate,
    sagging_pose,
    study_mass,
    study_points,
    table_from_evaluations,
)
from references.moorpy_ref import moorpy_forward_batch

COMS = np.array([[0.0, 0.0, 1.0], [4.0, -3.6, 1.0], [-5.0, 3.0, 1.1]])


@pytest.fixture(scope="module")
def cogiro():
    return cablesag.load_robot("cogiro")


@pytest.fixture(scope="module")
def ev(cogiro):
    return evaluate(cogiro, COMS, mass=210.0)


def test_every_row_is_evaluated(ev):
    assert ev.ok.all(), ev.reasons
    assert set(ev.dX) == set(MODELS)
    for m in MODELS:
        assert ev.dX[m].shape == (3,)
        assert ev.L0[m].shape == (3, 8)
        assert np.all(np.isfinite(ev.dX[m]))


def test_dl_is_eq_33_against_the_reference_lengths(cogiro, ev):
    # Independent: the massless lengths are the chords, and the reference is the elastic
    # catenary's inverse at the simplified analysis' H, recomputed here cable by cable.
    g = geometry.cable_geometry(cogiro, geometry.position_from_com(cogiro, COMS), (0, 0, 0))
    np.testing.assert_allclose(ev.L0["massless"], g.L, rtol=1e-12)
    ik = cablesag.inverse_kinematics(cogiro, com=COMS, mass=210.0, model="hefty-r2")
    ref = cables.model("elastic-catenary").inverse(g.x_b, g.z_b, ik.H, EA=cogiro.EA, w=cogiro.w)
    np.testing.assert_allclose(ev.L0["elastic-catenary"], ref.L0, rtol=1e-10)
    np.testing.assert_allclose(ev.dL["massless"], np.max(np.abs(g.L - ref.L0), axis=1), rtol=1e-8)
    np.testing.assert_array_equal(ev.dL["elastic-catenary"], 0.0)


def test_exact_row_lands_on_target(ev):
    # The exact analysis' lengths are an equilibrium at the target: the forward statics must
    # find it again (the whole chain's self-check).
    assert np.all(ev.dX["exact"] < 1e-6)


def test_reached_pose_is_an_equilibrium(cogiro, ev):
    # Independent of our solvers: at the reached pose, MoorPy's elastic catenary with each
    # model's lengths gives cable forces that balance the weight (force and moment).
    for model in ("hefty-r2", "massless"):
        reached = ev.reached[model]
        fk = cablesag.forward_statics(cogiro, ev.L0[model], mass=210.0, guess_com=COMS)
        np.testing.assert_allclose(fk.com, reached, atol=1e-12)
        g = geometry.cable_geometry(cogiro, fk.position, fk.euler)
        H, V, _, _, ok = moorpy_forward_batch(g.x_b, g.z_b, ev.L0[model], cogiro.EA, cogiro.w)
        assert np.all(ok)
        force = -(H[..., None] * g.h + V[..., None] * np.array([0.0, 0.0, 1.0]))
        weight = 210.0 * cogiro.gravity
        total = force.sum(axis=1) + np.array([0.0, 0.0, -weight])
        np.testing.assert_allclose(total, 0.0, atol=1e-6 * weight)  # MoorPy: ~1e-7
        com_arm = geometry.com_from_position(cogiro, fk.position, fk.euler) - fk.position
        moment = np.cross(g.Rb, force).sum(axis=1) + np.cross(com_arm, [0.0, 0.0, -weight])
        np.testing.assert_allclose(moment, 0.0, atol=1e-6 * weight)


def test_hefty_r2_beats_massless_and_r1(ev):
    for m in ("massless", "hefty-r1"):
        assert np.all(ev.dX["hefty-r2"] < ev.dX[m])


def test_infeasible_pose_is_reported_not_nan(cogiro):
    # 3000 kg at a corner is beyond the 5000 N limits of CoGiRo's cables.
    out = evaluate(cogiro, [[0.0, 0.0, 1.0], [6.5, 4.5, 0.2]], mass=3000.0)
    assert not out.ok[1]
    assert any("not wrench-feasible" in r and "6.500" in r for r in out.reasons)
    table = table_from_evaluations("t", {"k": [0, 1]}, [(out, np.arange(2))])
    assert len(table) == (len(MODELS) if out.ok[0] else 0)
    assert table.failures


def test_bad_inputs(cogiro):
    with pytest.raises(ValueError, match=r"com must have shape \(\.\.\., 3\)"):
        evaluate(cogiro, [0.0, 1.0], mass=100.0)
    with pytest.raises(ValueError, match=r"mass is the total moving mass .* got -1.0"):
        evaluate(cogiro, [0.0, 0.0, 1.0], mass=-1.0)
    with pytest.raises(ValueError, match=r"mass must be a scalar or have shape \(2,\)"):
        evaluate(cogiro, np.zeros((2, 3)), mass=[100.0, 200.0, 300.0])
    with pytest.raises(ValueError, match="models must be among"):
        evaluate(cogiro, [0.0, 0.0, 1.0], mass=100.0, models=("straight",))


def _fake_evaluation(n: int, ok: np.ndarray) -> Evaluation:
    rng = np.random.default_rng(7)
    per = {m: rng.uniform(1e-6, 1e-2, n) for m in MODELS}
    return Evaluation(
        com=np.zeros((n, 3)),
        mass=np.full(n, 100.0),
        ok=ok,
        reasons=("sample 1: forward statics did not converge",),
        L0={m: np.ones((n, 8)) for m in MODELS},
        dL=per,
        dX=per,
        nu_max=per,
        eta_max=per,
        reached={m: np.zeros((n, 3)) for m in MODELS},
        residual=per,
        iterations={m: np.full(n, 3.0) for m in MODELS},
    )


def test_long_form_csv(tmp_path):
    ev = _fake_evaluation(3, np.array([True, False, True]))
    table = table_from_evaluations("demo", {"t": [0.0, 0.5, 1.0]}, [(ev, np.arange(3))])
    # The failed sample is left out for every model and its reason kept.
    assert len(table) == 2 * len(MODELS)
    assert table.failures == ("sample 1: forward statics did not converge",)
    path = table.to_csv(tmp_path / "demo.csv")
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * len(MODELS)
    for col in ("t", "model", "dL", "dX", "nu_max", "eta_max"):
        assert col in rows[0]
    assert {r["t"] for r in rows} == {"0.0", "1.0"}
    assert [r["model"] for r in rows[: len(MODELS)]] == list(MODELS)
    k = 2  # row of the third model at the first kept sample
    assert float(rows[k]["dX"]) == ev.dX[MODELS[k]][0]


def test_csv_refuses_nan(tmp_path):
    table = StudyTable(
        name="demo",
        variables=("t",),
        columns={"t": np.array([0.0]), "model": np.array(["massless"]), "dX": np.array([np.nan])},
    )
    with pytest.raises(ValueError, match="column 'dX' of the demo table must be finite"):
        table.to_csv(tmp_path / "bad.csv")
    assert not (tmp_path / "bad.csv").exists()


def test_points_for_another_robot():
    fast = cablesag.load_robot("fast")
    lo, hi = fast.bounds
    p = study_points(fast, [[-7.0, -5.0, 0.0], [7.0, 5.0, 5.0], [0.0, 0.0, 2.5]])
    np.testing.assert_allclose(p[0], lo)
    np.testing.assert_allclose(p[1], hi)
    np.testing.assert_allclose(p[2], (lo + hi) / 2)
    assert study_mass(fast, 91.058) == pytest.approx(fast.mass)


def test_sagging_pose(cogiro):
    view = sagging_pose(cogiro, [5.0, 3.5, 0.5], mass=500.0, sag_scale=10.0, n=41)
    assert view.profiles.shape == (8, 41, 3)
    # Ends on A_i and B_i whatever the exaggeration.
    g = geometry.cable_geometry(cogiro, view.position, view.euler)
    np.testing.assert_allclose(view.profiles[:, 0], cogiro.anchors, atol=1e-9)
    np.testing.assert_allclose(view.profiles[:, -1], g.B, atol=1e-6)
    # Sag: against the model's own sag, and exaggerated tenfold in the drawn points.
    ik = cablesag.inverse_kinematics(
        cogiro,
        com=[5.0, 3.5, 0.5],
        mass=500.0,
        model="elastic-catenary",
        analysis="exact",
        eta_warn=math.inf,
    )
    true_sag = cables.model("elastic-catenary").sag(g.x_b, g.z_b, ik.H, EA=cogiro.EA, w=cogiro.w)
    np.testing.assert_allclose(view.sag, true_sag, rtol=0.02)
    assert 0.001 < view.max_sag < 0.2
    # Drawn: the height below the chord at each point's horizontal distance from A_i.
    along = np.einsum("mnk,mk->mn", view.profiles - cogiro.anchors[:, None, :], g.h)
    chord = cogiro.anchors[:, None, 2] + g.z_b[:, None] * along / g.x_b[:, None]
    drawn = np.max(chord - view.profiles[..., 2], axis=1)
    np.testing.assert_allclose(drawn, 10.0 * view.sag, rtol=0.02)
