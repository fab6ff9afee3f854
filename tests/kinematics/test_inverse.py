"""Inverse kinematics with every cable model: the paper's Table I, feeding rules, batches, flags.

The equilibrium of the lengths is checked by MoorPy's catenary on each cable
(``references.moorpy_ref``), with forces assembled here from the robot's data.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import cablesag
from cablesag import cables
from cablesag.kinematics.inverse import (
    CableModelValidityWarning,
    InverseKinematicsResult,
    inverse_kinematics,
    lengths_by_model,
)
from cablesag.statics.analysis import tension_distribution
from references.moorpy_ref import moorpy_forward_batch
from references.paper import TABLE_I_COM as TABLE_I
from references.paper import TABLE_I_MASS as MASS  # [kg]


@pytest.fixture(scope="module")
def robot():
    return cablesag.load_robot("cogiro")


def moorpy_platform_residual(robot, com, L0):
    """Equilibrium residual [N, N m] of the platform hung on cables of unstrained lengths L0.

    Each cable's end force comes from MoorPy's catenary at the chord geometry of the pose
    (orientation 0); the rest is assembled here from the robot's anchors and attachments.
    """
    position = com - robot.com  # orientation 0
    Rb = robot.attachments
    AB = position + Rb - robot.anchors
    x_b = np.hypot(AB[:, 0], AB[:, 1])
    h = np.column_stack([AB[:, 0] / x_b, AB[:, 1] / x_b, np.zeros(len(x_b))])
    H, V, _, _, ok = moorpy_forward_batch(x_b, AB[:, 2], L0, robot.EA, robot.w)
    assert ok.all()
    f = -(H[:, None] * h + V[:, None] * np.array([0.0, 0.0, 1.0]))
    weight = np.array([0.0, 0.0, -MASS * robot.gravity])
    force = f.sum(axis=0) + weight
    moment = np.cross(Rb, f).sum(axis=0) + np.cross(robot.com, weight)
    return np.concatenate([force, moment])


@pytest.fixture(scope="module")
def table_exact(robot):
    return inverse_kinematics(robot, com=TABLE_I, mass=MASS, model="all", analysis="exact")


@pytest.fixture(scope="module")
def table_simplified(robot):
    return inverse_kinematics(robot, com=TABLE_I, mass=MASS, model="all")


def test_table_i_exact_lengths_balance_the_platform_by_moorpy(robot, table_exact):
    ec = table_exact["elastic-catenary"]
    assert ec.feasible.all()
    weight = MASS * robot.gravity
    worst = 0.0
    for k, com in enumerate(TABLE_I):
        res = moorpy_platform_residual(robot, com, ec.L0[k])
        worst = max(worst, np.abs(res).max() / weight)
    print(f"\nTable I, exact analysis: max MoorPy equilibrium residual {worst:.2e} of the weight")
    assert worst <= 1e-6


def test_table_i_simplified_lengths_leave_the_linearisation_residual(robot, table_simplified):
    ec = table_simplified["elastic-catenary"]
    assert ec.feasible.all()
    weight = MASS * robot.gravity
    residual = (
        np.array(
            [
                np.abs(moorpy_platform_residual(robot, com, ec.L0[k])).max()
                for k, com in enumerate(TABLE_I)
            ]
        )
        / weight
    )
    print(
        "\nTable I, simplified analysis: MoorPy equilibrium residual of the elastic-catenary "
        f"lengths, per pose, relative to the weight: {np.array2string(residual, precision=2)}"
    )
    # the linearisation (eq. 20) costs something, but little
    assert residual.min() > 1e-7
    assert residual.max() < 1e-2


@pytest.mark.parametrize("fixture", ["table_simplified", "table_exact"])
def test_table_i_hefty_r2_is_closest_to_the_elastic_catenary(request, fixture):
    ik = request.getfixturevalue(fixture)
    ref = ik["elastic-catenary"].L0
    dL = {name: np.abs(r.L0 - ref).max(axis=1) for name, r in ik.items()}  # eq. 33
    print(f"\nTable I ({fixture}), dL (eq. 33) [mm] per pose:")
    for name, d in dL.items():
        print(f"  {name:17s} {np.array2string(1e3 * d, precision=3)}")
    assert np.all(dL["hefty-r2"] < dL["hefty-r1"])
    assert np.all(dL["hefty-r2"] < dL["massless"])


def test_feeding_rules_of_the_simplified_analysis(robot, rng):
    coms = rng.uniform([-3.0, -2.0, 0.5], [3.0, 2.0, 2.0], size=(10, 3))
    ik = inverse_kinematics(robot, com=coms, mass=MASS, model="all")
    massless = tension_distribution(robot, com=coms, mass=MASS, analysis="massless")
    simplified = tension_distribution(robot, com=coms, mass=MASS, analysis="simplified")
    assert massless.feasible.all() and simplified.feasible.all()
    # chords from scratch
    AB = coms[:, None, :] - robot.com + robot.attachments - robot.anchors
    chord = np.linalg.norm(AB, axis=-1)
    np.testing.assert_allclose(ik["massless"].L0, chord, rtol=1e-12)
    # eq. 32 with the massless tensions
    tension = massless.tension_B
    np.testing.assert_allclose(ik["elastic"].L0, chord / (1 + tension / robot.EA), rtol=1e-12)
    for name in ("massless", "elastic"):
        assert ik[name].analysis == "massless"
        np.testing.assert_allclose(ik[name].H, massless.H, rtol=1e-12)
    for name in set(cables.MODEL_NAMES) - {"massless", "elastic"}:
        assert ik[name].analysis == "simplified"
        np.testing.assert_allclose(ik[name].H, simplified.H, rtol=1e-12)
        inv = cables.model(name).inverse(
            simplified.x_b, simplified.z_b, simplified.H, EA=robot.EA, w=robot.w
        )
        np.testing.assert_allclose(ik[name].L0, inv.L0, rtol=1e-12)
        np.testing.assert_allclose(ik[name].V, inv.V, rtol=1e-12)


@pytest.mark.parametrize("analysis", ["massless", "exact"])
def test_one_analysis_feeds_every_model(robot, analysis):
    ik = inverse_kinematics(robot, com=TABLE_I[:3], mass=MASS, model="all", analysis=analysis)
    s = tension_distribution(robot, com=TABLE_I[:3], mass=MASS, analysis=analysis)
    for r in ik.values():
        assert r.analysis == analysis
        np.testing.assert_allclose(r.H, s.H, rtol=1e-12)


def test_indicators_follow_eq_35_and_36(robot, table_simplified):
    for name, r in table_simplified.items():
        x_b = r.statics.x_b
        nu = robot.w * x_b / r.H
        eta = np.maximum(r.tension_A, r.tension_B) / robot.EA
        np.testing.assert_allclose(r.nu_max, nu.max(axis=1), rtol=1e-12, err_msg=name)
        np.testing.assert_allclose(r.eta_max, eta.max(axis=1), rtol=1e-12, err_msg=name)
        assert np.all(r.nu_max > 0) and np.all(r.eta_max > 0)


@pytest.mark.parametrize("model", ["hefty-r2", "all"])
def test_batch_equals_loop_over_single_poses(robot, rng, model):
    coms = rng.uniform([-3.0, -2.0, 0.5], [3.0, 2.0, 2.0], size=(2, 2, 3))
    eulers = rng.uniform(-0.1, 0.1, size=(2, 2, 3))
    batch = inverse_kinematics(robot, com=coms, euler=eulers, mass=MASS, model=model)
    batch_set = batch if model == "all" else {model: batch}
    for index in np.ndindex(2, 2):
        one = inverse_kinematics(
            robot, com=coms[index], euler=eulers[index], mass=MASS, model=model
        )
        one_set = one if model == "all" else {model: one}
        for name, r in one_set.items():
            assert r.L0.shape == (8,) and r.nu_max.shape == ()
            b = batch_set[name]
            assert b.L0.shape == (2, 2, 8) and b.feasible.shape == (2, 2)
            for field in ("L0", "H", "V", "tension_A", "tension_B", "nu_max", "eta_max"):
                np.testing.assert_allclose(
                    getattr(b, field)[index], getattr(r, field), rtol=1e-10, err_msg=field
                )
            assert bool(b.feasible[index]) == bool(r.feasible)


def test_outputs_feasible_and_within_bounds(robot, rng):
    coms = rng.uniform([-5.0, -3.5, 0.2], [5.0, 3.5, 2.5], size=(200, 3))
    ik = inverse_kinematics(robot, com=coms, mass=MASS, model="all")
    for name, r in ik.items():
        ok = r.feasible
        assert ok.sum() > 100, name
        s = r.statics
        assert np.all(s.bounded[ok] >= s.lower - 1e-9) and np.all(s.bounded[ok] <= s.upper + 1e-9)
        assert np.all(np.isfinite(r.L0[ok])) and np.all(r.L0[ok] > 0)
        assert np.all(np.isnan(r.L0[~ok])) and np.all(np.isnan(r.H[~ok]))
        assert all(str(x) for x in r.reason[~ok])


def test_infeasible_poses_are_flagged(robot):
    ik = inverse_kinematics(robot, com=[[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]], mass=[210.0, 5e3])
    np.testing.assert_array_equal(ik.feasible, [True, False])
    assert "fail" in str(ik.reason[1])
    assert np.all(np.isnan(ik.L0[1])) and np.all(np.isfinite(ik.L0[0]))


def test_validity_warning_is_issued_and_filterable(robot):
    with pytest.warns(
        CableModelValidityWarning, match=r"nu_max > 0\.001: 0\.0\d+ at 12 pose\(s\) \(hefty-r2\)"
    ):
        inverse_kinematics(robot, com=TABLE_I, mass=MASS, nu_warn=1e-3)
    with pytest.warns(CableModelValidityWarning, match=r"eta_max > 1e-05: 0\.00\d+ at 12 pose"):
        inverse_kinematics(robot, com=TABLE_I, mass=MASS, eta_warn=1e-5)
    assert issubclass(CableModelValidityWarning, UserWarning)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CableModelValidityWarning)
        inverse_kinematics(robot, com=TABLE_I, mass=MASS, nu_warn=1e-3)  # no error raised
    # CoGiRo's 100 N lower bound on H keeps nu below the default threshold (w x_b / 100 N);
    # with a 5 N bound a light platform far off-centre passes it
    slack = cablesag.load_robot("cogiro", tension_min=5.0, mass=20.0)
    with pytest.warns(
        CableModelValidityWarning, match=r"nu_max > 0\.1: 0\.2\d* at 1 pose\(s\) \(hefty-r2\)"
    ):
        ik = inverse_kinematics(slack, com=(5.5, 4.0, 3.0), mass=20.0)
    assert ik.feasible and ik.nu_max > 0.1


def test_lengths_by_model_and_stack(robot, table_simplified):
    lengths = lengths_by_model(table_simplified)
    assert list(lengths) == list(cables.MODEL_NAMES)
    stacked = table_simplified.stack("L0")
    assert stacked.shape == (len(cables.MODEL_NAMES), 12, 8)
    for k, name in enumerate(table_simplified):
        np.testing.assert_array_equal(stacked[k], lengths[name])
    one = inverse_kinematics(robot, com=TABLE_I, mass=MASS)
    assert isinstance(one, InverseKinematicsResult)
    assert list(lengths_by_model(one)) == ["hefty-r2"]
    with pytest.raises(KeyError, match=r"no result for model 'rigid'; models: 'massless'"):
        table_simplified["rigid"]


def test_orientation_and_position_inputs(robot):
    euler = np.array([0.05, -0.04, 0.1])
    com = np.array([1.0, 1.0, 1.2])
    position = com - Rotation.from_euler("XYZ", euler).as_matrix() @ robot.com
    a = inverse_kinematics(robot, com=com, euler=euler, mass=MASS)
    b = inverse_kinematics(robot, position=position, euler=euler, mass=MASS)
    np.testing.assert_allclose(a.L0, b.L0, rtol=1e-12)


def test_bad_input_names_the_argument(robot):
    with pytest.raises(ValueError, match=r"model must be one of 'massless', 'elastic'.*'rigid'"):
        inverse_kinematics(robot, com=(0, 0, 1), model="rigid")
    with pytest.raises(ValueError, match=r"method must be one of 'polygon'.*got 'simplex'"):
        inverse_kinematics(robot, com=(0, 0, 1), method="simplex")
    with pytest.raises(ValueError, match=r"analysis must be one of 'simplified'"):
        inverse_kinematics(robot, com=(0, 0, 1), analysis="catenary")
    with pytest.raises(ValueError, match=r"exactly one of com .* got both"):
        inverse_kinematics(robot, com=(0, 0, 1), position=(0, 0, 1))
    with pytest.raises(ValueError, match=r"position must have shape \(\.\.\., 3\)"):
        inverse_kinematics(robot, position=np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"nu_warn must be a number >= 0"):
        inverse_kinematics(robot, com=(0, 0, 1), nu_warn=-1.0)
    with pytest.raises(ValueError, match=r"applied must have shape \(\.\.\., 6\)"):
        inverse_kinematics(robot, com=(0, 0, 1), applied=(0.0, 0.0, 1.0))


def test_a_model_inverse_that_fails_is_flagged(robot, monkeypatch):
    from cablesag.kinematics import inverse

    real = cables.model("catenary")

    class Failing(type(real)):
        # the model's kernel, which both its public inverse and inverse_kinematics call
        def _inverse(self, x_b, z_b, H, EA, w):
            r = super()._inverse(x_b, z_b, H, EA, w)
            converged = np.ones(np.shape(r.L0), dtype=bool)
            converged[1, 3] = False  # cable 3 of the second pose
            return type(r)(r.L0, r.V, r.H, r.tension_A, r.tension_B, converged, r.iterations)

    monkeypatch.setattr(inverse.cables, "model", lambda name: Failing())
    ik = inverse_kinematics(robot, com=TABLE_I[:3], mass=MASS, model="catenary")
    np.testing.assert_array_equal(ik.feasible, [True, False, True])
    assert ik.reason[1] == "the catenary inverse did not converge"
    assert np.all(np.isnan(ik.L0[1])) and np.all(np.isfinite(ik.L0[[0, 2]]))


@pytest.mark.parametrize("analysis", ["simplified", "exact"])
def test_empty_batches_give_empty_results(robot, analysis):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing to warn about
        ik = inverse_kinematics(
            robot, com=np.zeros((0, 3)), mass=MASS, model="all", analysis=analysis
        )
    for r in ik.values():
        assert r.L0.shape == r.nu.shape == r.eta.shape == (0, 8)
        assert r.feasible.shape == r.nu_max.shape == r.eta_max.shape == r.reason.shape == (0,)
    assert ik.stack().shape == (len(cables.MODEL_NAMES), 0, 8)
    one = inverse_kinematics(robot, com=np.zeros((3, 0, 3)), mass=MASS)
    assert one.L0.shape == (3, 0, 8)


def test_blocks_do_not_change_the_answer(robot, rng, monkeypatch):
    """The models run block by block (so that a large batch needs little memory beyond its
    result): tiny blocks give the same lengths, with infeasible poses between them."""
    from cablesag.kinematics import inverse

    coms = rng.uniform([-4.0, -3.0, 0.3], [4.0, 3.0, 2.5], size=(23, 3))
    coms[[0, 9, 10]] = [12.0, 0.0, 1.0]  # beyond the frame
    ref = inverse_kinematics(robot, com=coms, mass=MASS, model="all")
    monkeypatch.setattr(inverse, "IK_BLOCK", 4)
    got = inverse_kinematics(robot, com=coms, mass=MASS, model="all")
    for name in ref:
        assert not ref[name].feasible[[0, 9, 10]].any() and ref[name].feasible.sum() == 20
        for field in ("L0", "V", "tension_A", "eta", "nu_max"):
            np.testing.assert_array_equal(getattr(got[name], field), getattr(ref[name], field))
        np.testing.assert_array_equal(got[name].reason, ref[name].reason)


@pytest.mark.parametrize("analysis", ["simplified", "exact"])
def test_memory_beyond_the_result_does_not_grow_with_the_batch(robot, monkeypatch, analysis):
    """Blocks of poses keep the temporaries small: the peak of a batch's allocations stays
    within a few percent of its result (one whole-batch temporary would add a quarter)."""
    import tracemalloc

    from cablesag import _batching
    from cablesag.kinematics import inverse

    monkeypatch.setattr(inverse, "IK_BLOCK", 1000)
    monkeypatch.setattr(_batching, "CHUNK", 1000)
    coms = np.random.default_rng(4).uniform([-4.0, -3.0, 0.3], [4.0, 3.0, 2.5], (20_000, 3))
    # the same call first: whatever it compiles (on a cold cache) is not traced below
    inverse_kinematics(robot, com=coms, mass=MASS, analysis=analysis)
    tracemalloc.start()
    try:
        r = inverse_kinematics(robot, com=coms, mass=MASS, analysis=analysis)
        result, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert r.feasible.all()
    assert peak - result < 0.08 * result, (peak - result, result)
