"""Static analyses: equilibrium, bounds, the exact Newton rule, batches and bad input.

Equilibrium is checked with forces assembled here from the robot's data (scipy's rotations,
not cablesag.geometry), and the exact analysis against MoorPy's catenary.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.spatial.transform import Rotation

import cablesag
from cablesag import cables
from cablesag import geometry as geo
from cablesag.statics.analysis import (
    elastic_catenary_dV_dH,
    simplified_system,
    tension_distribution,
)
from references.moorpy_ref import moorpy_forward_batch

MASS = 210.0  # [kg], the paper's Table I


@pytest.fixture(scope="module")
def robot():
    return cablesag.load_robot("cogiro")


def cable_planes(robot, position, euler):
    """B, Rb, the horizontal unit vector h (A -> B), x_b, z_b, for one pose, from scratch."""
    R = Rotation.from_euler("XYZ", euler).as_matrix()  # intrinsic X-Y-Z
    Rb = robot.attachments @ R.T
    AB = np.asarray(position) + Rb - robot.anchors
    x_b = np.hypot(AB[:, 0], AB[:, 1])
    h = np.column_stack([AB[:, 0] / x_b, AB[:, 1] / x_b, np.zeros(len(x_b))])
    return Rb, h, x_b, AB[:, 2]


def platform_residual(robot, position, euler, H, V, mass=MASS):
    """Sum of cable wrenches plus gravity at the centre of mass, about the platform origin."""
    R = Rotation.from_euler("XYZ", euler).as_matrix()
    Rb, h, _, _ = cable_planes(robot, position, euler)
    f = -(H[:, None] * h + V[:, None] * np.array([0.0, 0.0, 1.0]))
    weight = np.array([0.0, 0.0, -mass * robot.gravity])
    force = f.sum(axis=0) + weight
    moment = np.cross(Rb, f).sum(axis=0) + np.cross(R @ robot.com, weight)
    return np.concatenate([force, moment])


def random_coms(rng, n):
    """Centres of mass spread over the middle of CoGiRo's frame."""
    return rng.uniform([-4.0, -3.0, 0.3], [4.0, 3.0, 2.5], size=(n, 3))


@pytest.mark.parametrize("analysis", ["massless", "simplified"])
def test_linear_analyses_balance_the_platform_within_bounds(robot, rng, analysis):
    coms = random_coms(rng, 40)
    eulers = rng.uniform(-0.1, 0.1, size=(40, 3))
    r = tension_distribution(robot, com=coms, euler=eulers, mass=MASS, analysis=analysis)
    assert r.H.shape == (40, 8) and r.feasible.shape == (40,)
    assert r.feasible.sum() >= 30
    weight = MASS * robot.gravity
    for k in np.flatnonzero(r.feasible):
        res = platform_residual(robot, r.position[k], eulers[k], r.H[k], r.V[k])
        np.testing.assert_allclose(res, 0.0, atol=1e-9 * weight)
        np.testing.assert_allclose(r.residual[k], np.linalg.norm(res), atol=1e-9 * weight)
        assert np.all(r.bounded[k] >= robot.tension_min - 1e-9)
        assert np.all(r.bounded[k] <= robot.tension_max + 1e-9)
        _, _, x_b, z_b = cable_planes(robot, r.position[k], eulers[k])
        L = np.hypot(x_b, z_b)
        if analysis == "massless":
            # straight cables: the force is along the chord, the same tension at both ends
            np.testing.assert_allclose(r.V[k], r.H[k] * z_b / x_b, rtol=1e-12)
            np.testing.assert_allclose(r.tension_A[k], r.tension_B[k], rtol=1e-12)
            np.testing.assert_allclose(r.bounded[k], r.H[k] * L / x_b, rtol=1e-12)
        else:
            # eq. 20, and the bound applies to H (eq. 24)
            np.testing.assert_allclose(r.V[k], r.H[k] * z_b / x_b + robot.w * L / 2, rtol=1e-12)
            np.testing.assert_array_equal(r.bounded[k], r.H[k])
        np.testing.assert_allclose(r.tension_B[k], np.hypot(r.H[k], r.V[k]), rtol=1e-12)


def test_com_and_position_give_the_same_forces(robot):
    euler = np.array([0.05, -0.03, 0.2])
    com = np.array([1.0, -0.5, 1.2])
    R = Rotation.from_euler("XYZ", euler).as_matrix()
    position = com - R @ robot.com
    a = tension_distribution(robot, com=com, euler=euler, mass=MASS)
    b = tension_distribution(robot, position=position, euler=euler, mass=MASS)
    np.testing.assert_allclose(a.position, position, atol=1e-12)
    np.testing.assert_allclose(a.H, b.H, rtol=1e-10)


def test_tension_b_bounds_hold_on_the_tension(robot, rng):
    coms = random_coms(rng, 30)
    lo, hi = 300.0, 2000.0  # tight enough that some cables sit near the bounds
    tight = cablesag.load_robot("cogiro", tension_min=lo, tension_max=hi)
    r = tension_distribution(tight, com=coms, mass=MASS, bounds="tension_B")
    assert r.feasible.any()
    ok = r.feasible
    np.testing.assert_array_equal(r.bounded[ok], r.tension_B[ok])
    assert np.all(r.tension_B[ok] >= lo * (1 - 1e-12))
    assert np.all(r.tension_B[ok] <= hi * (1 + 1e-12))


def test_exact_forces_balance_the_platform_by_moorpy(robot, rng):
    coms = np.vstack([[0.0, 0.0, 1.0], random_coms(rng, 3)])
    r = tension_distribution(robot, com=coms, mass=MASS, analysis="exact")
    assert r.feasible.all() and r.success.all()
    assert np.all(r.iterations <= 6)
    ec = cables.model("elastic-catenary").inverse(r.x_b, r.z_b, r.H, EA=robot.EA, w=robot.w)
    np.testing.assert_allclose(ec.V, r.V, rtol=1e-12)
    H, V, _, _, ok = moorpy_forward_batch(r.x_b, r.z_b, ec.L0, robot.EA, robot.w)
    assert ok.all()
    weight = MASS * robot.gravity
    for k in range(len(coms)):
        res = platform_residual(robot, r.position[k], (0.0, 0.0, 0.0), H[k], V[k])
        assert np.abs(res).max() <= 1e-6 * weight
        assert r.residual[k] <= 1e-9 * weight


def test_exact_keeps_the_null_space_coordinates_of_the_simplified_solution(robot, rng):
    coms = random_coms(rng, 5)
    s = tension_distribution(robot, com=coms, mass=MASS, analysis="simplified")
    e = tension_distribution(robot, com=coms, mass=MASS, analysis="exact")
    for k in range(5):
        Rb, h, x_b, z_b = cable_planes(robot, s.position[k], (0.0, 0.0, 0.0))
        u = -(x_b[:, None] * h + z_b[:, None] * np.array([0.0, 0.0, 1.0]))
        u /= np.hypot(x_b, z_b)[:, None]
        A = np.vstack([u.T, np.cross(Rb, u).T]) * (np.hypot(x_b, z_b) / x_b)
        N = null_space(A)
        assert N.shape == (8, 2)
        np.testing.assert_allclose(N.T @ (e.H[k] - s.H[k]), 0.0, atol=1e-9)
        # ... and the exact solution really differs from the simplified one
        assert np.abs(e.H[k] - s.H[k]).max() > 1e-4


def test_dV_dH_matches_a_central_difference_of_the_inverse(robot, rng):
    n = 50
    x_b = rng.uniform(1.0, 15.0, n)
    z_b = rng.uniform(-6.0, 3.0, n)
    H = rng.uniform(50.0, 3000.0, n)
    EA, w = robot.EA[0], robot.w[0]
    model = cables.model("elastic-catenary")
    r = model.inverse(x_b, z_b, H, EA=EA, w=w)
    step = 1e-4 * H
    up = model.inverse(x_b, z_b, H + step, EA=EA, w=w).V
    down = model.inverse(x_b, z_b, H - step, EA=EA, w=w).V
    fd = (up - down) / (2 * step)
    got = elastic_catenary_dV_dH(H, r.V, r.L0, EA=EA, w=w)
    np.testing.assert_allclose(got, fd, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("analysis", ["massless", "simplified", "exact"])
def test_batch_equals_loop_over_single_poses(robot, rng, analysis):
    coms = random_coms(rng, 6).reshape(2, 3, 3)
    eulers = rng.uniform(-0.1, 0.1, size=(2, 3, 3))
    batch = tension_distribution(robot, com=coms, euler=eulers, mass=MASS, analysis=analysis)
    assert batch.H.shape == (2, 3, 8) and batch.feasible.shape == (2, 3)
    for index in np.ndindex(2, 3):
        one = tension_distribution(
            robot, com=coms[index], euler=eulers[index], mass=MASS, analysis=analysis
        )
        assert one.H.shape == (8,) and one.feasible.shape == ()
        assert bool(one.feasible) == bool(batch.feasible[index])
        for field in ("H", "V", "tension_A", "tension_B", "bounded"):
            np.testing.assert_allclose(
                getattr(batch, field)[index], getattr(one, field), rtol=1e-9, atol=1e-9
            )


def test_mass_broadcasts_over_the_batch(robot):
    masses = np.array([150.0, 210.0, 400.0])
    batch = tension_distribution(robot, com=(0.0, 0.0, 1.0), mass=masses)
    assert batch.H.shape == (3, 8)
    for k, m in enumerate(masses):
        one = tension_distribution(robot, com=(0.0, 0.0, 1.0), mass=m)
        np.testing.assert_allclose(batch.H[k], one.H, rtol=1e-10)


def test_applied_downward_force_equals_extra_mass(robot):
    extra = 50.0  # [kg]
    # at the centre of mass: a force there has a moment about the origin too
    R = np.eye(3)
    arm = R @ robot.com
    force = np.array([0.0, 0.0, -extra * robot.gravity])
    applied = np.concatenate([force, np.cross(arm, force)])
    a = tension_distribution(robot, com=(1.0, 0.5, 1.0), mass=MASS, applied=applied)
    b = tension_distribution(robot, com=(1.0, 0.5, 1.0), mass=MASS + extra)
    np.testing.assert_allclose(a.H, b.H, rtol=1e-9)


@pytest.mark.parametrize("analysis", ["massless", "simplified", "exact"])
def test_infeasible_pose_is_flagged_never_out_of_bounds(robot, analysis):
    # far beyond the exit points: no positive tensions can hold it
    coms = np.array([[0.0, 0.0, 1.0], [12.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    r = tension_distribution(robot, com=coms, mass=MASS, analysis=analysis)
    np.testing.assert_array_equal(r.feasible, [True, False, True])
    assert r.reason[1] != "" and r.reason[0] == ""
    assert r.status[1] != 0 and r.status[0] == 0
    assert np.all(np.isnan(r.H[1]))
    # and an overload: too heavy for the tension limits
    heavy = tension_distribution(robot, com=(0.0, 0.0, 1.0), mass=5000.0, analysis=analysis)
    assert not heavy.feasible and str(heavy.reason) != ""
    assert np.all(np.isnan(heavy.H))


def test_bad_input_names_the_argument(robot):
    with pytest.raises(ValueError, match=r"exactly one of com .* or position .*got both"):
        tension_distribution(robot, com=(0, 0, 1), position=(0, 0, 1))
    with pytest.raises(ValueError, match=r"exactly one of com .*got neither"):
        tension_distribution(robot)
    with pytest.raises(ValueError, match=r"com must have shape \(\.\.\., 3\).*got shape \(2,\)"):
        tension_distribution(robot, com=(0.0, 1.0))
    with pytest.raises(ValueError, match=r"euler must have shape \(\.\.\., 3\)"):
        tension_distribution(robot, com=(0, 0, 1), euler=(0.0, 0.0))
    with pytest.raises(ValueError, match=r"method must be one of 'polygon', 'closed-form'.*'lp'"):
        tension_distribution(robot, com=(0, 0, 1), method="lp")
    with pytest.raises(ValueError, match=r"analysis must be one of .*'massless'.*'rigid'"):
        tension_distribution(robot, com=(0, 0, 1), analysis="rigid")
    with pytest.raises(ValueError, match=r"bounds must be one of 'H', 'tension_B'"):
        tension_distribution(robot, com=(0, 0, 1), bounds="T")
    with pytest.raises(ValueError, match=r"mass is the total moving mass .* got -1.0"):
        tension_distribution(robot, com=(0, 0, 1), mass=-1.0)
    with pytest.raises(ValueError, match=r"com must be finite"):
        tension_distribution(robot, com=(0, np.nan, 1))
    with pytest.raises(ValueError, match=r"do not broadcast"):
        tension_distribution(robot, com=np.tile([0.0, 0.0, 1.0], (3, 1)), euler=np.zeros((2, 3)))


def test_exact_reports_non_convergence(robot, monkeypatch):
    from cablesag.statics import analysis

    monkeypatch.setattr(analysis, "_EXACT_MAX_ITER", 0)
    r = tension_distribution(robot, com=(0.0, 0.0, 1.0), mass=MASS, analysis="exact")
    assert not r.success and not r.feasible
    assert r.status == analysis.STATUS_NOT_CONVERGED
    assert "did not converge in 0 iterations" in str(r.reason)
    assert np.all(np.isnan(r.H)) and r.residual > 0


def test_exact_forces_past_a_bound_are_reported(rng):
    # the improved closed form puts cables exactly on a bound; the exact H moves off it
    tight = cablesag.load_robot("cogiro", tension_min=450.0, tension_max=2000.0)
    coms = random_coms(rng, 60)
    s = tension_distribution(tight, com=coms, mass=MASS, method="improved-closed-form")
    e = tension_distribution(
        tight, com=coms, mass=MASS, method="improved-closed-form", analysis="exact"
    )
    moved = s.feasible & ~e.feasible
    assert moved.any()
    from cablesag.statics.analysis import STATUS_BOUND_VIOLATED

    assert np.all(e.status[moved] == STATUS_BOUND_VIOLATED)
    assert np.all(e.success[moved])  # Newton converged; only the bound fails
    assert all("the exact forces violate the bounds: H of cable" in x for x in e.reason[moved])
    # the reported forces are the exact ones, just outside [450, 2000] N
    worst = np.maximum(450.0 - e.H[moved], e.H[moved] - 2000.0).max(axis=1)
    assert np.all((worst > 0) & (worst < 1.0))


def test_one_orientation_for_a_batch_equals_it_repeated(robot, rng):
    coms = random_coms(rng, 5)
    euler = np.array([0.04, -0.02, 0.1])
    one = tension_distribution(robot, com=coms, euler=euler, mass=MASS, analysis="exact")
    each = tension_distribution(
        robot, com=coms, euler=np.tile(euler, (5, 1)), mass=MASS, analysis="exact"
    )
    np.testing.assert_allclose(one.H, each.H, rtol=1e-12)
    np.testing.assert_array_equal(one.euler, each.euler)


def test_simplified_system_is_the_equilibrium_with_the_paper_cable_forces(robot, rng):
    """Any H solving W_s H = f_s balances the platform with V of eq. 20 (built from scratch)."""
    coms = random_coms(rng, 12)
    eulers = rng.uniform(-0.1, 0.1, size=(12, 3))
    position = geo.position_from_com(robot, coms, eulers)
    g = geo.cable_geometry(robot, position, eulers)
    w_ext = geo.external_wrench(robot, eulers, mass=MASS)
    W_s, f_s = simplified_system(robot, g, w_ext)
    assert W_s.shape == (12, 6, 8) and f_s.shape == (12, 6)
    # Given W, the same system (the analysis passes its own).
    again = simplified_system(robot, g, w_ext, W=geo.wrench_matrix(g))
    np.testing.assert_allclose(again[0], W_s, rtol=1e-15)
    for j in range(12):
        H = np.linalg.lstsq(W_s[j], f_s[j], rcond=None)[0]
        H = H + null_space(W_s[j]) @ rng.normal(0, 100.0, 2)  # any solution, not just one
        _, _, x_b, z_b = cable_planes(robot, position[j], eulers[j])
        L = np.hypot(x_b, z_b)
        V = H * z_b / x_b + 0.5 * robot.w * L
        resid = platform_residual(robot, position[j], eulers[j], H, V)
        np.testing.assert_allclose(resid, 0.0, atol=1e-9 * MASS * robot.gravity)


def test_simplified_system_broadcasts_wrenches_over_the_poses(robot, rng):
    coms = random_coms(rng, 5)
    g = geo.cable_geometry(robot, geo.position_from_com(robot, coms))
    w_ext = rng.normal(0.0, 500.0, (3, 1, 6))  # three wrenches for every pose
    W_s, f_s = simplified_system(robot, g, w_ext)
    assert W_s.shape == (5, 6, 8) and f_s.shape == (3, 5, 6)
    for k in range(3):
        one = simplified_system(robot, g, w_ext[k, 0])[1]
        np.testing.assert_allclose(f_s[k], one, rtol=1e-14, atol=1e-9)


@pytest.mark.parametrize("analysis", ["massless", "simplified", "exact"])
def test_empty_batches_give_empty_results(robot, analysis):
    r = tension_distribution(robot, com=np.zeros((0, 3)), mass=MASS, analysis=analysis)
    assert r.H.shape == r.tension_A.shape == r.x_b.shape == (0, 8)
    assert r.feasible.shape == r.reason.shape == r.residual.shape == (0,)
    assert r.position.shape == r.euler.shape == (0, 3)
    # No masses for one pose, and an empty axis inside a batch.
    assert tension_distribution(
        robot, com=(0, 0, 1), mass=np.zeros(0), analysis=analysis
    ).H.shape == (0, 8)
    r = tension_distribution(robot, position=np.zeros((2, 0, 3)), analysis=analysis)
    assert r.V.shape == (2, 0, 8) and r.status.shape == (2, 0)


@pytest.mark.parametrize("analysis", ["massless", "simplified", "exact"])
@pytest.mark.parametrize("method", ["polygon", "qp"])
def test_chunks_and_blocks_do_not_change_the_answer(robot, rng, monkeypatch, analysis, method):
    """Large batches run in chunks on threads: forcing tiny ones gives the same numbers,
    feasible and infeasible poses alike."""
    from cablesag import _batching

    coms = np.vstack([random_coms(rng, 30), [[12.0, 0.0, 1.0]]])
    ref = tension_distribution(robot, com=coms, mass=MASS, analysis=analysis, method=method)
    monkeypatch.setattr(_batching, "CHUNK", 4)
    got = tension_distribution(robot, com=coms, mass=MASS, analysis=analysis, method=method)
    assert not ref.feasible[-1] and ref.feasible[:-1].sum() >= 25
    for field in ("H", "V", "tension_A", "tension_B", "residual", "x_b", "position"):
        np.testing.assert_allclose(getattr(got, field), getattr(ref, field), rtol=1e-13, atol=0)
    for field in ("feasible", "status", "reason", "iterations"):
        np.testing.assert_array_equal(getattr(got, field), getattr(ref, field))


def test_a_pose_with_an_attachment_on_its_exit_point_is_refused():
    anchors = np.array([[0.0, 0.0, 5.0], [3, 0, 5], [0, 3, 5], [-3, 0, 5], [0, -3, 5], [2, 2, 5]])
    anchors = np.vstack([anchors, [[-2, -2, 5], [2, -2, 5]]])
    robot = cablesag.Robot("v", anchors, np.zeros((8, 3)), 1e5, 0.1, 1.0, 100.0, 1.0)
    with pytest.raises(ValueError, match=r"B of cable 0 \('cable 1'\) on its exit point .*\(1,\)"):
        tension_distribution(robot, position=[[0.0, 0.0, 1.0], [0.0, 0.0, 5.0]])
