"""The prepared solvers: `ik_solver` against `inverse_kinematics`' batch path, `fk_solver`
against `forward_statics`, warm starts along a trajectory, threads, and refusals.

The IK equality is checked against batches of several poses (the batch kernels, not the
one-pose kernel the prepared solver runs); the exact analysis' forces against MoorPy.
"""

from __future__ import annotations

import copy
import pickle
import threading

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import cablesag
from cablesag import cables
from cablesag.kinematics.forward import forward_statics
from cablesag.kinematics.inverse import (
    InverseKinematicsResult,
    InverseKinematicsSet,
    inverse_kinematics,
)
from references.moorpy_ref import moorpy_forward_batch

MASS = 210.0  # [kg]
QUIET = {"nu_warn": np.inf, "eta_warn": np.inf}  # poses beyond the models' validity on purpose
ANALYSES = ("massless", "simplified", "exact")
PER_CABLE = ("L0", "L0_free", "wrap", "exit_points", "H", "V", "tension_A", "tension_B", "nu",
             "eta")  # fmt: skip
PER_POSE = ("nu_max", "eta_max")
STATICS = ("H", "V", "tension_A", "tension_B", "bounded", "x_b", "z_b", "L", "position", "euler",
           "exit_points", "wrap")  # fmt: skip
STATICS_FLAGS = ("success", "feasible", "status", "iterations", "bounds", "method", "analysis")


@pytest.fixture(scope="module")
def robot():
    return cablesag.load_robot("cogiro")


def poses(n, seed=0):
    """Centres of mass (n, 3) [m] over and beyond the workspace (some infeasible), small
    angles (n, 3) [rad]."""
    rng = np.random.default_rng(seed)
    com = rng.uniform([-8.0, -6.0, -0.5], [8.0, 6.0, 5.0], (n, 3))
    euler = rng.uniform(-0.08, 0.08, (n, 3))
    euler[: n // 3] = 0.0
    return com, euler


def assert_same(got, ref, k):
    """got (one pose) equals pose k of the batch result ref."""
    assert got.model == ref.model and got.analysis == ref.analysis
    for field in PER_CABLE:
        np.testing.assert_allclose(getattr(got, field), getattr(ref, field)[k], rtol=1e-12,
                                   atol=1e-12, err_msg=field)  # fmt: skip
    for field in PER_POSE:
        np.testing.assert_allclose(getattr(got, field), getattr(ref, field)[k], rtol=1e-12,
                                   err_msg=field)  # fmt: skip
        assert np.shape(getattr(got, field)) == ()
    assert bool(got.feasible) == bool(ref.feasible[k])
    assert str(got.reason) == str(ref.reason[k])
    assert bool(got.within_limits) == bool(ref.within_limits[k])
    s, r = got.statics, ref.statics
    for field in STATICS:
        np.testing.assert_allclose(getattr(s, field), getattr(r, field)[k], rtol=1e-12,
                                   atol=1e-12, err_msg=field)  # fmt: skip
    for field in STATICS_FLAGS:
        a, b = getattr(s, field), getattr(r, field)
        assert np.array_equal(a, b if np.ndim(b) == 0 else b[k]), field
    np.testing.assert_allclose(s.residual, r.residual[k], rtol=1e-6, atol=1e-9)
    assert str(s.reason) == str(r.reason[k])


@pytest.mark.parametrize("analysis", ANALYSES)
@pytest.mark.parametrize("model", [*cables.MODEL_NAMES, "all"])
def test_ik_solver_equals_inverse_kinematics(robot, model, analysis):
    com, euler = poses(24, seed=len(model) + 7 * len(analysis))
    ref = inverse_kinematics(robot, com=com, euler=euler, mass=MASS, model=model,
                             analysis=analysis, **QUIET)  # fmt: skip
    solve = cablesag.ik_solver(robot, model=model, analysis=analysis)
    feasible = 0
    for k in range(len(com)):
        got = solve(com=com[k], euler=euler[k], mass=MASS)
        if model == "all":
            assert isinstance(got, InverseKinematicsSet) and list(got) == list(ref)
            for name in ref:
                assert_same(got[name], ref[name], k)
            feasible += bool(got["hefty-r2"].feasible)
        else:
            assert_same(got, ref, k)
            feasible += bool(got.feasible)
    assert 5 <= feasible < len(com)  # both kinds of pose were checked


@pytest.mark.parametrize("method", ["closed-form", "improved-closed-form", "qp"])
def test_ik_solver_other_methods_and_the_platform_origin(robot, method):
    com, euler = poses(12, seed=3)
    position = com - Rotation.from_euler("XYZ", euler).apply(np.array(robot.com))
    ref = inverse_kinematics(robot, position=position, euler=euler, mass=MASS, method=method,
                             analysis="exact", model="all", **QUIET)  # fmt: skip
    solve = cablesag.ik_solver(robot, model="all", analysis="exact", method=method)
    for k in range(len(com)):
        got = solve(position=tuple(position[k]), euler=list(euler[k]), mass=MASS)
        for name in ref:
            assert_same(got[name], ref[name], k)


def test_one_pose_inverse_kinematics_equals_its_batch(robot):
    com, euler = poses(10, seed=5)
    for analysis in ANALYSES:
        ref = inverse_kinematics(robot, com=com, euler=euler, mass=MASS, model="all",
                                 analysis=analysis, **QUIET)  # fmt: skip
        for k in range(len(com)):
            got = inverse_kinematics(robot, com=com[k], euler=euler[k], mass=MASS, model="all",
                                     analysis=analysis, **QUIET)  # fmt: skip
            for name in ref:
                assert_same(got[name], ref[name], k)


def test_default_mass_and_angles_and_plain_numbers(robot):
    solve = cablesag.ik_solver(robot)
    ref = inverse_kinematics(robot, com=[(0.5, -0.25, 1.0)])
    for com in ((0.5, -0.25, 1.0), [0.5, -0.25, 1], np.array([0.5, -0.25, 1.0]), (0.5, -0.25, 1)):
        assert_same(solve(com=com), ref, 0)
    heavier = inverse_kinematics(robot, com=[(0.5, -0.25, 1.0)], mass=[250])
    assert_same(solve(com=(0.5, -0.25, 1.0), mass=250), heavier, 0)
    assert_same(solve(com=(0.5, -0.25, 1.0), mass=np.float64(250.0)), heavier, 0)


def test_results_are_their_own(robot):
    """A later call leaves an earlier result as it was (no shared output arrays)."""
    solve = cablesag.ik_solver(robot, model="all", analysis="exact")
    first = solve(com=(0.0, 0.0, 1.0), mass=MASS)
    kept = {name: first[name].L0.copy() for name in first}
    solve(com=(2.0, 1.0, 2.0), mass=MASS)
    for name in first:
        np.testing.assert_array_equal(first[name].L0, kept[name])


def test_results_pickle_copy_and_print_as_inverse_kinematics_results(robot):
    """A prepared result pickles, copies and prints as a plain result with the same fields,
    its statics included, whether they were read before or not."""
    solve = cablesag.ik_solver(robot, model="all", analysis="exact")
    for read_first in (False, True):
        got = solve(com=(1.0, -0.5, 1.2), mass=MASS)
        for name in got:
            if read_first:
                assert got[name].statics.analysis == got[name].analysis
            for result in (pickle.loads(pickle.dumps(got[name])), copy.deepcopy(got[name])):
                assert type(result) is InverseKinematicsResult
                assert_identical(result, got[name])
                assert_identical(result.statics, got[name].statics)
            assert repr(got[name]).startswith("InverseKinematicsResult(model=")
    # the models fed by one analysis share its statics, as the batch's results do
    assert got["hefty-r2"].statics is got["catenary"].statics


def assert_identical(a, b):
    """Two dataclass results with equal fields, bit for bit (the nested statics aside)."""
    for name in type(b).__dataclass_fields__:
        if name != "statics":
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_exact_forces_balance_the_platform_by_moorpy(robot):
    """Each cable of the elastic-catenary lengths recomputed by MoorPy: the platform holds."""
    solve = cablesag.ik_solver(robot, model="elastic-catenary", analysis="exact")
    com, euler = poses(30, seed=9)
    weight = MASS * robot.gravity
    checked = 0
    for k in range(len(com)):
        r = solve(com=com[k], euler=euler[k], mass=MASS)
        if not r.feasible:
            continue
        R = Rotation.from_euler("XYZ", euler[k]).as_matrix()  # Rx Ry Rz
        Rb = robot.attachments @ R.T
        Rc = R @ robot.com
        AB = com[k] - Rc + Rb - robot.anchors
        x_b = np.hypot(AB[:, 0], AB[:, 1])
        H, V, _, _, ok = moorpy_forward_batch(x_b, AB[:, 2], r.L0, robot.EA, robot.w)
        assert ok.all()
        h = np.column_stack([AB[:, 0] / x_b, AB[:, 1] / x_b, np.zeros(robot.m)])
        f = -(H[:, None] * h + V[:, None] * np.array([0.0, 0.0, 1.0]))
        g = np.array([0.0, 0.0, -weight])
        residual = np.r_[f.sum(axis=0) + g, np.cross(Rb, f).sum(axis=0) + np.cross(Rc, g)]
        assert np.abs(residual).max() <= 1e-6 * weight, residual
        checked += 1
    assert checked >= 10


def test_ik_solver_from_several_threads(robot):
    solve = cablesag.ik_solver(robot, model="all", analysis="exact")
    com, euler = poses(40, seed=11)
    ref = [solve(com=com[k], euler=euler[k], mass=MASS) for k in range(len(com))]
    got = [None] * len(com)

    def work(part):
        for _ in range(3):
            for k in part:
                got[k] = solve(com=com[k], euler=euler[k], mass=MASS)

    threads = [threading.Thread(target=work, args=(range(j, len(com), 4),)) for j in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(len(com)):
        for name in ref[k]:
            np.testing.assert_array_equal(got[k][name].L0, ref[k][name].L0)
            np.testing.assert_array_equal(got[k][name].statics.H, ref[k][name].statics.H)


def test_ik_solver_refuses_bad_options_and_input(robot):
    with pytest.raises(ValueError, match="model"):
        cablesag.ik_solver(robot, model="hefty")
    with pytest.raises(ValueError, match="analysis"):
        cablesag.ik_solver(robot, analysis="linear")
    with pytest.raises(ValueError, match="method"):
        cablesag.ik_solver(robot, method="simplex")
    solve = cablesag.ik_solver(robot)
    with pytest.raises(ValueError, match="com"):
        solve(com=(0.0, 0.0, 1.0), position=(0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="com"):
        solve()
    with pytest.raises(ValueError, match="com"):
        solve(com=(0.0, np.nan, 1.0))
    with pytest.raises(ValueError, match="com"):
        solve(com=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="euler"):
        solve(com=(0.0, 0.0, 1.0), euler=(0.0, 0.0))
    with pytest.raises(ValueError, match="mass"):
        solve(com=(0.0, 0.0, 1.0), mass=[210.0, 220.0])
    with pytest.raises(ValueError, match="mass"):
        solve(com=(0.0, 0.0, 1.0), mass=-1.0)
    with pytest.raises(ValueError, match="com"):
        solve(com=("a", 0.0, 1.0))


@pytest.mark.parametrize("analysis", ["massless", "simplified", "exact"])
def test_ik_solver_over_pulleys_equals_inverse_kinematics(analysis):
    """Over swivel pulleys: the same exit points, wrap angles, free and whole lengths."""
    robot = cablesag.load_robot("cogiro-pulleys")
    com, euler = poses(10, seed=13)
    ref = inverse_kinematics(robot, com=com, euler=euler, mass=MASS, model="all",
                             analysis=analysis, **QUIET)  # fmt: skip
    solve = cablesag.ik_solver(robot, model="all", analysis=analysis)
    feasible = 0
    for k in range(len(com)):
        got = solve(com=com[k], euler=euler[k], mass=MASS)
        for name in ref:
            assert_same(got[name], ref[name], k)  # (exit points, wrap and L0_free too)
        feasible += bool(got["hefty-r2"].feasible)
    assert 2 <= feasible < len(com)
    assert np.abs(ref["hefty-r2"].wrap[ref["hefty-r2"].feasible]).max() > 0.01  # really wrapped


# --------------------------------------------------------------------------------------------
# fk_solver


def exact_lengths(robot, com, mass=MASS):
    ik = inverse_kinematics(robot, com=com, mass=mass, model="elastic-catenary",
                            analysis="exact", **QUIET)  # fmt: skip
    assert ik.feasible.all()
    return ik.L0


FK_FIELDS = ("position", "euler", "com", "H", "V", "tension_A", "tension_B", "strain",
             "stiffness")  # fmt: skip


def assert_same_fk(got, ref, atol):
    for field in FK_FIELDS:
        np.testing.assert_allclose(getattr(got, field), getattr(ref, field), rtol=1e-9,
                                   atol=atol, err_msg=field)  # fmt: skip
    for field in ("converged", "reason", "stable", "within_limits", "mass", "L0"):
        assert np.array_equal(getattr(got, field), getattr(ref, field)), field


def test_first_call_and_reset_are_forward_statics(robot):
    L0 = exact_lengths(robot, [(1.0, -0.5, 1.2), (-2.0, 1.0, 2.0)])
    track = cablesag.fk_solver(robot, mass=MASS)
    first = track(L0[0])
    ref = forward_statics(robot, L0[0], mass=MASS)
    assert_same_fk(first, ref, atol=0.0)
    assert int(first.iterations) == int(ref.iterations)
    warm = track(L0[1])  # from the first answer, 3 m away: still the same equilibrium
    assert_same_fk(warm, forward_statics(robot, L0[1], mass=MASS), atol=1e-9)
    track.reset()
    again = track(L0[0])
    assert_same_fk(again, ref, atol=0.0)
    assert int(again.iterations) == int(ref.iterations)


def test_tracker_along_a_millimetre_trajectory(robot):
    """1 mm between poses, lengths from the exact IK: every pose converged, back on the
    commanded pose to 1e-9 m."""
    t = np.arange(400) * 1e-3
    com = np.column_stack([-1.0 + t, 0.5 + 0.5 * t, 1.0 + 0.2 * t])
    L0 = exact_lengths(robot, com)
    track = cablesag.fk_solver(robot, mass=MASS)
    iterations = []
    for k in range(len(com)):
        fk = track(L0[k])
        assert bool(fk.converged), (k, str(fk.reason))
        assert np.abs(fk.com - com[k]).max() <= 1e-9
        assert np.abs(fk.euler).max() <= 1e-9
        iterations.append(int(fk.iterations))
    assert max(iterations[1:]) <= 2  # from the previous answer: one or two Newton steps


def test_tracker_results_are_their_own_and_threads(robot):
    com = np.array([[0.0, 0.0, 1.0], [1.5, -1.0, 1.5], [-2.5, 2.0, 2.2], [3.0, 0.5, 0.8]])
    L0 = exact_lengths(robot, com)
    track = cablesag.fk_solver(robot, mass=MASS)
    first = track(L0[0])
    kept = first.com.copy()
    track(L0[1])
    np.testing.assert_array_equal(first.com, kept)
    got = [[] for _ in range(4)]

    def work(j):
        for k in range(20):
            got[j].append((k % 4, track(L0[k % 4])))

    threads = [threading.Thread(target=work, args=(j,)) for j in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for part in got:
        for k, fk in part:
            assert bool(fk.converged)
            assert np.abs(fk.com - com[k]).max() <= 1e-9


def test_tracker_refuses_bad_lengths_and_masses(robot):
    with pytest.raises(ValueError, match="mass"):
        cablesag.fk_solver(robot, mass=[210.0, 220.0])
    with pytest.raises(ValueError, match="mass"):
        cablesag.fk_solver(robot, mass=-3.0)
    track = cablesag.fk_solver(robot)
    with pytest.raises(ValueError, match="L0"):
        track(np.ones((2, robot.m)) * 5.0)
    with pytest.raises(ValueError, match="L0"):
        track(np.full(robot.m, -5.0))
    with pytest.raises(ValueError, match="L0"):
        track(np.full(robot.m - 1, 5.0))
    with pytest.raises(ValueError, match="L0"):
        track([5.0] * (robot.m - 1) + [float("nan")])


def test_one_pose_inverse_kinematics_follows_the_robot_it_is_given(robot):
    """The one-pose path keeps each robot's layout: another robot gets its own numbers."""
    stiffer = robot.replace(EA=2.0 * np.asarray(robot.EA), w=1.5 * np.asarray(robot.w))
    for r in (robot, stiffer, robot, stiffer):
        got = inverse_kinematics(r, com=(0.5, 0.5, 1.5), mass=MASS, analysis="exact",
                                 model="elastic-catenary")  # fmt: skip
        ref = inverse_kinematics(r, com=[(0.5, 0.5, 1.5)], mass=MASS, analysis="exact",
                                 model="elastic-catenary")  # fmt: skip
        assert_same(got, ref, 0)
    one = inverse_kinematics(robot, com=(0.5, 0.5, 1.5), mass=MASS).L0
    assert np.abs(one - inverse_kinematics(stiffer, com=(0.5, 0.5, 1.5), mass=MASS).L0).max() > 1e-4


@pytest.mark.parametrize("analysis", ANALYSES)
def test_one_pose_with_tension_bounds_and_an_applied_wrench(robot, analysis):
    com, euler = poses(8, seed=17)
    applied = np.array([30.0, -20.0, -150.0, 5.0, 12.0, -4.0])
    options = dict(mass=MASS, model="all", analysis=analysis, bounds="tension_B",
                   applied=applied, **QUIET)  # fmt: skip
    ref = inverse_kinematics(robot, com=com, euler=euler, **options)
    for k in range(len(com)):
        got = inverse_kinematics(robot, com=com[k], euler=euler[k], **options)
        for name in ref:
            assert_same(got[name], ref[name], k)
