"""Forward statics: checked by round trips through inverse kinematics, MoorPy's catenary on every
cable at the returned pose, finite differences of an independently assembled wrench, and the
symmetry of the stiffness at an equilibrium."""

from __future__ import annotations

import math

import numpy as np
import pytest

import cablesag
from cablesag import cables, geometry
from cablesag.kinematics.forward import (
    REASONS,
    forward_statics,
    platform_stiffness,
    workspace_centre,
)
from references.moorpy_ref import moorpy_forward
from references.paper import TABLE_I_COM as TABLE_I
from references.paper import TABLE_I_MASS as TABLE_MASS

QUIET = {"nu_warn": math.inf, "eta_warn": math.inf}


@pytest.fixture(scope="module")
def cogiro():
    return cablesag.load_robot("cogiro")


@pytest.fixture(scope="module")
def fast():
    return cablesag.load_robot("fast")


def exact_lengths(robot, com, mass, euler=(0.0, 0.0, 0.0), model="elastic-catenary"):
    """Unstrained lengths from inverse kinematics (exact analysis): equilibrium at ``com``."""
    ik = cablesag.inverse_kinematics(
        robot, com=com, euler=euler, mass=mass, model=model, analysis="exact", **QUIET
    )
    return ik


# Where to draw random poses: CoGiRo's whole box; FAST's feasible set is a small part of its box.
REGIONS = {"cogiro": None, "fast": np.array([[-70.0, -70.0, 120.0], [70.0, 70.0, 250.0]])}


def random_feasible(robot, rng, n, mass, *, analysis="exact", model="elastic-catenary"):
    """``n`` random feasible centres of mass (drawn in the robot's region, then kept)."""
    box = REGIONS.get(robot.name)
    box = np.asarray(robot.bounds, dtype=float) if box is None else box
    com = box[0] + (box[1] - box[0]) * rng.random((10 * n, 3))
    # FAST has as many cables as degrees of freedom: its tensions are unique.
    method = "polygon" if robot.m == 8 else "closed-form"
    ik = cablesag.inverse_kinematics(
        robot, com=com, mass=mass, model=model, analysis=analysis, method=method, **QUIET
    )
    keep = np.flatnonzero(np.asarray(ik.feasible))[:n]
    assert keep.size == n, f"only {keep.size} feasible poses of {n} wanted"
    return com[keep], ik.L0[keep]


def moorpy_wrench(robot, position, euler, L0, mass):
    """Wrench on the platform with every cable's end force from MoorPy [N, N m], shape (6,)."""
    g = geometry.cable_geometry(robot, position, euler)
    total = np.array(geometry.external_wrench(robot, euler, mass=mass), dtype=float)
    for i in range(robot.m):
        r = moorpy_forward(g.x_b[i], g.z_b[i], L0[i], robot.EA[i], robot.w[i])
        assert r.ok, f"MoorPy failed on cable {i}"
        f = -(r.H * g.h[i] + r.V * np.array([0.0, 0.0, 1.0]))
        total[:3] += f
        total[3:] += np.cross(g.Rb[i], f)
    return total


def wrench(robot, q, L0, mass):
    """Wrench on the platform at pose q = (p, euler) assembled here from the cable models."""
    g = geometry.cable_geometry(robot, q[:3], q[3:])
    fw = cables.model("elastic-catenary").forward(g.x_b, g.z_b, L0, EA=robot.EA, w=robot.w)
    assert np.all(fw.converged)
    f = -(fw.H[:, None] * g.h + fw.V[:, None] * np.array([0.0, 0.0, 1.0]))
    out = np.array(geometry.external_wrench(robot, q[3:], mass=mass), dtype=float)
    out[:3] += f.sum(axis=0)
    out[3:] += np.cross(g.Rb, f).sum(axis=0)
    return out


# ---------------------------------------------------------------------------------------------
# Accuracy


def test_round_trip_table_one(cogiro):
    ik = exact_lengths(cogiro, TABLE_I, TABLE_MASS)
    assert np.all(ik.feasible)
    fk = forward_statics(cogiro, ik.L0, mass=TABLE_MASS)
    assert np.all(fk.converged), fk.reason
    np.testing.assert_allclose(fk.com, TABLE_I, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fk.euler, 0.0, rtol=0, atol=1e-7)
    assert np.all(fk.stable)
    # The same from the workspace centre as the initial guess.
    centre = geometry.com_from_position(cogiro, workspace_centre(cogiro))
    fk_c = forward_statics(cogiro, ik.L0, mass=TABLE_MASS, guess_com=centre)
    assert np.all(fk_c.converged), fk_c.reason
    np.testing.assert_allclose(fk_c.com, TABLE_I, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fk_c.euler, 0.0, rtol=0, atol=1e-7)


def test_stretched_predictor_lands_near_the_equilibrium(cogiro):
    # Exact-analysis lengths: the commanded poses of Table I are the equilibria.
    from cablesag.kinematics.forward import predicted_pose

    ik = exact_lengths(cogiro, TABLE_I, TABLE_MASS)
    L0 = np.asarray(ik.L0)
    n = len(L0)
    truth = np.concatenate(
        [np.asarray(geometry.position_from_com(cogiro, TABLE_I)), np.zeros((n, 3))], axis=-1
    )
    fit = predicted_pose(cogiro, L0, mass=TABLE_MASS, stretch=False)
    stretched = predicted_pose(cogiro, L0, mass=TABLE_MASS)
    gap_fit = np.max(np.abs(fit - truth), axis=-1)
    gap_stretched = np.max(np.abs(stretched - truth), axis=-1)
    # the fit misses the stretch (centimetres: each pose's fit stops by its own rule, 9 to
    # 56 mm away); one step of elastic cables adds it back, ten times closer at least
    assert np.all(gap_fit > 5e-3)
    assert np.all(gap_stretched < 1e-3)
    assert np.all(gap_stretched < 0.1 * gap_fit)
    # and Newton on the catenaries finishes from there in at most 3 iterations
    fk = forward_statics(cogiro, L0, mass=TABLE_MASS)
    assert np.all(fk.converged) and np.max(fk.iterations) <= 3


def test_moorpy_balances_the_weight_table_one(cogiro):
    """At the returned pose MoorPy's cable forces, with the same L0, hold the platform."""
    ik = exact_lengths(cogiro, TABLE_I, TABLE_MASS)
    # Perturb the lengths so that the pose is not the commanded one: FK has to find it.
    rng = np.random.default_rng(7)
    L0 = ik.L0 * (1.0 + 2e-3 * rng.standard_normal(ik.L0.shape))
    fk = forward_statics(cogiro, L0, mass=TABLE_MASS)
    assert np.all(fk.converged), fk.reason
    weight = TABLE_MASS * cogiro.gravity
    size = np.max(np.linalg.norm(cogiro.attachments - cogiro.com, axis=-1))
    for k in range(len(TABLE_I)):
        w = moorpy_wrench(cogiro, fk.position[k], fk.euler[k], L0[k], TABLE_MASS)
        assert np.linalg.norm(w[:3]) <= 1e-6 * weight
        assert np.linalg.norm(w[3:]) <= 1e-6 * weight * size


@pytest.mark.parametrize("name", ["cogiro", "fast"])
def test_round_trip_random_poses(name, cogiro, fast):
    robot = cogiro if name == "cogiro" else fast
    rng = np.random.default_rng(11)
    mass = 2.0 * robot.mass if name == "cogiro" else robot.mass
    com, L0 = random_feasible(robot, rng, 500, mass)
    fk = forward_statics(robot, L0, mass=mass)
    assert np.all(fk.converged), np.unique(fk.reason, return_counts=True)
    np.testing.assert_allclose(fk.com, com, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fk.euler, 0.0, rtol=0, atol=1e-7)
    # MoorPy on a sample of the poses.
    weight = mass * robot.gravity
    for k in rng.choice(500, size=10, replace=False):
        w = moorpy_wrench(robot, fk.position[k], fk.euler[k], L0[k], mass)
        assert np.linalg.norm(w[:3]) <= 1e-6 * weight


def test_convergence_from_workspace_centre_every_model(cogiro):
    """Lengths of every cable model, 300 poses, started from the workspace centre."""
    rng = np.random.default_rng(3)
    box = np.asarray(cogiro.bounds, dtype=float)
    n = 300
    com = box[0] + (box[1] - box[0]) * rng.random((4 * n, 3))
    results = cablesag.inverse_kinematics(cogiro, com=com, mass=300.0, model="all", **QUIET)
    feasible = np.all([np.asarray(r.feasible) for r in results.values()], axis=0)
    keep = np.flatnonzero(feasible)[:n]
    assert keep.size == n
    centre = geometry.com_from_position(cogiro, workspace_centre(cogiro))
    for name, r in results.items():
        fk = forward_statics(cogiro, r.L0[keep], mass=300.0, guess_com=centre)
        assert np.all(fk.converged), (name, np.unique(fk.reason, return_counts=True))
        assert np.all(fk.stable), name
        assert np.all(fk.residual <= 1e-10)
        # The same equilibrium as Newton started at the commanded (nominal) pose itself.
        nominal = forward_statics(
            cogiro, r.L0[keep], mass=300.0, guess_com=com[keep], predictor="none"
        )
        assert np.all(nominal.converged), name
        np.testing.assert_allclose(fk.com, nominal.com, rtol=0, atol=1e-8, err_msg=name)
        np.testing.assert_allclose(fk.euler, nominal.euler, rtol=0, atol=1e-8, err_msg=name)


# ---------------------------------------------------------------------------------------------
# Jacobian and stiffness


def test_stiffness_matches_finite_differences(cogiro):
    rng = np.random.default_rng(5)
    ik = exact_lengths(cogiro, TABLE_I[:4], TABLE_MASS)
    for k in range(4):
        p = geometry.position_from_com(cogiro, TABLE_I[k]) + 0.05 * rng.standard_normal(3)
        e = 0.05 * rng.standard_normal(3)
        q = np.r_[p, e]
        K = platform_stiffness(cogiro, p, e, ik.L0[k], mass=TABLE_MASS, coordinates="euler")
        fd = np.empty((6, 6))
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = 1e-6
            fd[:, j] = (
                -(
                    wrench(cogiro, q + dq, ik.L0[k], TABLE_MASS)
                    - wrench(cogiro, q - dq, ik.L0[k], TABLE_MASS)
                )
                / 2e-6
            )
        np.testing.assert_allclose(K, fd, rtol=0, atol=1e-6 * np.abs(fd).max())


def test_stiffness_symmetric_at_equilibrium_only(cogiro):
    ik = exact_lengths(cogiro, TABLE_I, TABLE_MASS)
    fk = forward_statics(cogiro, ik.L0, mass=TABLE_MASS)
    K = fk.stiffness
    asym = np.abs(K - np.swapaxes(K, -1, -2)).max(axis=(-1, -2))
    assert np.all(asym <= 1e-7 * np.abs(K).max(axis=(-1, -2)))
    np.testing.assert_allclose(
        K,
        platform_stiffness(cogiro, fk.position, fk.euler, ik.L0, mass=TABLE_MASS),
        rtol=0,
        atol=1e-8 * np.abs(K).max(),
    )
    # Away from equilibrium (a pose rotated by 0.2 rad) the gravity moment breaks the symmetry.
    K_off = platform_stiffness(cogiro, fk.position[0], (0.2, 0.0, 0.0), ik.L0[0], mass=TABLE_MASS)
    assert np.abs(K_off - K_off.T).max() > 1e-3 * np.abs(K_off).max()


def test_stiffness_predicts_displacement_under_small_force(cogiro):
    """K^-1 dF is the displacement FK finds under a small applied force."""
    ik = exact_lengths(cogiro, TABLE_I[0], TABLE_MASS)
    fk0 = forward_statics(cogiro, ik.L0, mass=TABLE_MASS)
    dF = np.array([0.5, -0.3, 0.2, 0.0, 0.0, 0.0])
    fk1 = forward_statics(cogiro, ik.L0, mass=TABLE_MASS, applied=dF)
    assert fk1.converged
    predicted = np.linalg.solve(fk0.stiffness, dF)
    moved = np.r_[fk1.position - fk0.position, fk1.euler - fk0.euler]
    np.testing.assert_allclose(moved, predicted, rtol=0, atol=1e-3 * np.abs(predicted).max())


# ---------------------------------------------------------------------------------------------
# Robustness


def test_one_cable_much_too_long_sags(cogiro):
    ik = exact_lengths(cogiro, TABLE_I[0], TABLE_MASS)
    L0 = ik.L0.copy()
    L0[2] *= 1.15
    fk = forward_statics(cogiro, L0, mass=TABLE_MASS)
    assert fk.converged, fk.reason
    assert fk.tension_B[2] < 0.1 * np.median(fk.tension_B)
    assert not fk.within_limits[2]
    w = moorpy_wrench(cogiro, fk.position, fk.euler, L0, TABLE_MASS)
    assert np.linalg.norm(w[:3]) <= 1e-6 * TABLE_MASS * cogiro.gravity


def test_one_cable_much_too_short_strains(cogiro):
    ik = exact_lengths(cogiro, TABLE_I[0], TABLE_MASS)
    L0 = ik.L0.copy()
    L0[5] *= 0.7  # 3 m short: the platform climbs towards its exit point
    fk = forward_statics(cogiro, L0, mass=TABLE_MASS)
    assert fk.converged, fk.reason
    assert fk.strain[5] > 5 * np.median(ik.eta)
    assert fk.strain[5] == fk.strain.max()
    assert not fk.within_limits[5]
    w = moorpy_wrench(cogiro, fk.position, fk.euler, L0, TABLE_MASS)
    assert np.linalg.norm(w[:3]) <= 1e-6 * TABLE_MASS * cogiro.gravity


@pytest.mark.parametrize("mass", [91.058, 1000.0])
def test_light_and_heavy_payloads(cogiro, mass):
    rng = np.random.default_rng(13)
    com, L0 = random_feasible(cogiro, rng, 40, mass)
    fk = forward_statics(cogiro, L0, mass=mass)
    assert np.all(fk.converged), fk.reason
    np.testing.assert_allclose(fk.com, com, rtol=0, atol=1e-7)


def test_near_the_workspace_boundary(cogiro):
    """Poses on a shrinking ring just inside the wrench-feasible boundary at 210 kg."""
    angles = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    coms = []
    for a in angles:
        direction = np.array([np.cos(a) * 7.0, np.sin(a) * 5.0, 0.0])
        radius = np.linspace(1.0, 0.0, 101)
        trial = np.array([0.0, 0.0, 1.0]) + radius[:, None] * direction
        ik = cablesag.inverse_kinematics(
            cogiro, com=trial, mass=TABLE_MASS, analysis="exact", model="elastic-catenary", **QUIET
        )
        first = int(np.argmax(np.asarray(ik.feasible)))
        assert ik.feasible[first]
        coms.append(trial[first])
    coms = np.array(coms)
    ik = exact_lengths(cogiro, coms, TABLE_MASS)
    fk = forward_statics(cogiro, ik.L0, mass=TABLE_MASS)
    assert np.all(fk.converged), fk.reason
    np.testing.assert_allclose(fk.com, coms, rtol=0, atol=1e-7)


def test_failure_is_reported_not_hidden(cogiro):
    ik = exact_lengths(cogiro, TABLE_I[:3], TABLE_MASS)
    fk = forward_statics(cogiro, ik.L0, mass=TABLE_MASS, max_iter=1, guess_com=(0.0, 0.0, 3.0))
    assert not np.any(fk.converged)
    assert set(fk.reason) <= set(REASONS) - {"converged"}
    assert np.all(np.isfinite(fk.position)) and np.all(np.isfinite(fk.residual))
    assert "iterations" in fk.message(0)
    # Lengths far too long for the frame: the platform would fall out of it.
    fk = forward_statics(cogiro, ik.L0[0] * 3.0, mass=TABLE_MASS)
    assert not fk.converged
    assert fk.reason == "left bounds"


# ---------------------------------------------------------------------------------------------
# Shapes, batches and options


def test_batch_equals_single_solves(cogiro):
    ik = exact_lengths(cogiro, TABLE_I[:6], TABLE_MASS)
    L0 = ik.L0.reshape(2, 3, cogiro.m)
    batch = forward_statics(cogiro, L0, mass=TABLE_MASS)
    assert batch.position.shape == (2, 3, 3)
    assert batch.H.shape == (2, 3, cogiro.m)
    assert batch.converged.shape == (2, 3)
    assert batch.stiffness.shape == (2, 3, 6, 6)
    for i in range(2):
        for j in range(3):
            one = forward_statics(cogiro, L0[i, j], mass=TABLE_MASS)
            assert one.position.shape == (3,)
            assert one.H.shape == (cogiro.m,)
            assert np.ndim(one.converged) == 0 and np.ndim(one.residual) == 0
            np.testing.assert_allclose(one.position, batch.position[i, j], rtol=0, atol=1e-10)
            np.testing.assert_allclose(one.H, batch.H[i, j], rtol=1e-8)


def test_warm_start_along_trajectory_agrees(cogiro):
    t = np.linspace(0.0, 1.0, 60)
    com = np.array([-3.0, -2.0, 0.8]) + t[:, None] * np.array([6.0, 4.0, 0.6])
    ik = exact_lengths(cogiro, com, TABLE_MASS)
    cold = forward_statics(cogiro, ik.L0, mass=TABLE_MASS)
    warm = forward_statics(cogiro, ik.L0, mass=TABLE_MASS, warm_start=True)
    assert np.all(warm.converged) and np.all(cold.converged)
    np.testing.assert_allclose(warm.com, cold.com, rtol=0, atol=1e-9)
    np.testing.assert_allclose(warm.com, com, rtol=0, atol=1e-7)


def test_mass_per_pose_and_applied_force(cogiro):
    ik = exact_lengths(cogiro, TABLE_I[:2], TABLE_MASS)
    fk = forward_statics(cogiro, ik.L0, mass=[TABLE_MASS, TABLE_MASS + 20.0])
    assert np.all(fk.converged)
    np.testing.assert_allclose(fk.com[0], TABLE_I[0], atol=1e-7)
    assert fk.com[1, 2] < TABLE_I[1, 2]  # heavier: lower
    # A horizontal applied force: MoorPy's cables balance gravity plus that force.
    applied = np.array([30.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    fk = forward_statics(cogiro, ik.L0[0], mass=TABLE_MASS, applied=applied)
    assert fk.converged
    w = moorpy_wrench(cogiro, fk.position, fk.euler, ik.L0[0], TABLE_MASS) + applied
    assert np.linalg.norm(w[:3]) <= 1e-6 * TABLE_MASS * cogiro.gravity
    assert fk.com[0] > TABLE_I[0, 0]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"L0": np.ones(7)}, r"L0 must have shape \(\.\.\., 8\)"),
        ({"L0": np.ones((2, 9))}, r"L0 must have shape \(\.\.\., 8\)"),
        ({"L0": 5.0}, r"L0 must have shape"),
        ({"L0": np.r_[np.ones(7) * 8.0, 0.0]}, r"L0 must be > 0 \[m\], got 0.0 \(at index 7\)"),
        ({"L0": np.r_[np.ones(7) * 8.0, -1.0]}, r"L0 must be > 0"),
        ({"L0": np.r_[np.ones(7) * 8.0, np.nan]}, r"L0 must be finite \[m\]"),
        ({"L0": ["a"] * 8}, r"L0 must be a real number"),
        ({"mass": -3.0}, r"mass is the total moving mass .* got -3.0"),
        ({"mass": np.nan}, r"mass must be finite"),
        ({"guess_com": (0.0, 1.0)}, r"guess_com must have shape \(\.\.\., 3\)"),
        ({"guess_euler": (0.0, np.inf, 0.0)}, r"guess_euler must be finite"),
        ({"applied": np.zeros(5)}, r"applied must have shape \(\.\.\., 6\)"),
        ({"tol": 0.0}, r"tol must be a finite number > 0"),
        ({"max_iter": 0}, r"max_iter must be an integer >= 1"),
    ],
)
def test_bad_input_is_refused(cogiro, kwargs, match):
    args = {"L0": np.full(8, 8.0), **kwargs}
    L0 = args.pop("L0")
    with pytest.raises(ValueError, match=match):
        forward_statics(cogiro, L0, **args)


def test_platform_stiffness_bad_input(cogiro):
    with pytest.raises(ValueError, match=r"coordinates must be one of 'rotation', 'euler'"):
        platform_stiffness(cogiro, (0, 0, 1), (0, 0, 0), np.full(8, 8.0), coordinates="twist")
    with pytest.raises(ValueError, match=r"position must have shape"):
        platform_stiffness(cogiro, (0, 0), (0, 0, 0), np.full(8, 8.0))


def test_package_entry_point(cogiro):
    assert cablesag.forward_statics is forward_statics


def test_an_empty_batch_gives_an_empty_result():
    # issue 13: L0 of shape (0, m) must give empty results, not a reduction error
    import dataclasses

    robot = cablesag.load_robot("cogiro")
    for kwargs in ({}, {"mass": np.zeros(0) + 210.0}, {"guess_com": np.zeros((0, 3))}):
        fk = cablesag.forward_statics(robot, np.ones((0, 8)), **kwargs)
        shapes = {f.name: np.shape(getattr(fk, f.name)) for f in dataclasses.fields(fk)}
        assert shapes["com"] == (0, 3) and shapes["H"] == (0, 8)
        assert shapes["stiffness"] == (0, 6, 6) and shapes["converged"] == (0,)
    assert cablesag.forward_statics(robot, np.ones((2, 0, 8))).com.shape == (2, 0, 3)
