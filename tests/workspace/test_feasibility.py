"""Wrench feasibility of many poses, against HiGHS (scipy linprog) per pose."""

from __future__ import annotations

import io

import numpy as np
import pytest

import cablesag
from cablesag.statics import distribution
from cablesag.workspace import Grid, compute_workspace, wrench_feasible

MASS = 500.0  # [kg], the paper's trajectory load: both feasible and infeasible points abound


@pytest.fixture(scope="module")
def grid10k() -> Grid:
    """A 10,000-point grid over CoGiRo's workspace box (25 x 20 x 20)."""
    return Grid(np.linspace(-7.0, 7.0, 25), np.linspace(-5.0, 5.0, 20), np.linspace(0.0, 5.0, 20))


@pytest.mark.parametrize("analysis", ["massless", "simplified"])
def test_same_mask_as_linprog_on_every_point_of_a_10k_grid(cogiro, lp, grid10k, analysis):
    com = grid10k.points
    mask = cablesag.wrench_feasible(cogiro, com, mass=MASS, analysis=analysis)
    assert mask.shape == (10_000,)
    A, f, _ = lp["system"](cogiro, com, analysis=analysis, mass=MASS)
    # Every point's own phase-1 LP (least violation of the equilibrium within the bounds).
    violation = lp["violations"](A, f, cogiro.tension_min, cogiro.tension_max)
    ref = violation <= 1e-6
    assert 0.2 < ref.mean() < 0.95  # the grid crosses the boundary of the workspace
    np.testing.assert_array_equal(mask, ref)
    assert violation[~ref].min() > 1e-2  # no point sits on the boundary, where both could err
    res = compute_workspace(cogiro, grid10k, mass=MASS)
    np.testing.assert_array_equal(res.masks[analysis], mask)
    # The joint LP equals the per-point feasibility LP (a sample of each side).
    rng = np.random.default_rng(7)
    sample = np.concatenate(
        [rng.choice(np.flatnonzero(ref), 60), rng.choice(np.flatnonzero(~ref), 60)]
    )
    per_point = [lp["feasible"](A[i], f[i], cogiro.tension_min, cogiro.tension_max) for i in sample]
    np.testing.assert_array_equal(per_point, ref[sample])


@pytest.mark.parametrize("analysis", ["massless", "simplified"])
def test_chebyshev_margin_matches_the_lp_optimum(cogiro, lp, rng, analysis):
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (150, 3))
    res = compute_workspace(cogiro, com, mass=MASS)
    A, f, _ = lp["system"](cogiro, com, analysis=analysis, mass=MASS)
    ref = np.array(
        [lp["margin"](A[i], f[i], cogiro.tension_min, cogiro.tension_max) for i in range(len(com))]
    )
    np.testing.assert_allclose(res.margins[analysis], ref, rtol=1e-7, atol=1e-6)
    # Inside the region the margin is >= 0, outside it is < 0.
    assert np.all(res.margins[analysis][res.masks[analysis]] >= -1e-6)
    assert np.all(res.margins[analysis][~res.masks[analysis]] < 0)


def test_same_mask_as_the_tension_distribution_module(cogiro, lp, rng):
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (3000, 3))
    for analysis in ("massless", "simplified"):
        A, f, _ = lp["system"](cogiro, com, analysis=analysis, mass=MASS)
        ref = distribution.feasible(A, f, cogiro.tension_min, cogiro.tension_max)
        got = wrench_feasible(cogiro, com, mass=MASS, analysis=analysis)
        np.testing.assert_array_equal(got, ref)


@pytest.mark.parametrize("analysis", ["massless", "simplified"])
def test_masks_and_margins_at_an_orientation_equal_linprog(cogiro, lp, rng, analysis):
    """The compiled sweep builds its own chords and systems: at a tilted, turned platform they
    give linprog's answers on the reference system (built from the glossary's formulas)."""
    com = rng.uniform([-6, -4, 0.5], [6, 4, 4], (120, 3))
    euler = np.array([0.1, -0.2, 0.3])
    res = compute_workspace(cogiro, com, euler=euler, mass=MASS)
    A, f, _ = lp["system"](cogiro, com, analysis=analysis, euler=euler, mass=MASS)
    lo, up = cogiro.tension_min, cogiro.tension_max
    ref = np.array([lp["margin"](A[i], f[i], lo, up) for i in range(len(com))])
    np.testing.assert_allclose(res.margins[analysis], ref, rtol=1e-7, atol=1e-6)
    np.testing.assert_array_equal(res.masks[analysis], ref > 0)
    assert res.masks[analysis].any() and not res.masks[analysis].all()


@pytest.mark.parametrize("analysis", ["massless", "simplified"])
def test_validity_limits_against_linprog_with_raised_bounds(cogiro, lp, rng, analysis):
    nu_min = 0.01
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (300, 3))
    got = wrench_feasible(cogiro, com, mass=MASS, analysis=analysis, nu_min=nu_min)
    A, f, g = lp["system"](cogiro, com, analysis=analysis, mass=MASS)
    # nu = w x_b / H <= nu_min, with H = t x_b / L for massless cables.
    span = g.L if analysis == "massless" else g.x_b
    lower = np.maximum(cogiro.tension_min, cogiro.w * span / nu_min)
    ref = np.array(
        [
            bool(np.all(lower[i] <= cogiro.tension_max))
            and lp["feasible"](A[i], f[i], lower[i], cogiro.tension_max)
            for i in range(len(com))
        ]
    )
    np.testing.assert_array_equal(got, ref)
    assert ref.any() and (~ref & wrench_feasible(cogiro, com, mass=MASS, analysis=analysis)).any()


def test_eta_limit_bounds_the_larger_end_tension(cogiro, lp, rng):
    """The eta bound on H, sqrt(H^2 + (H |z_b|/x_b + w L / 2)^2) <= eta_max EA, by bisection."""
    eta_max = 0.006  # 1723 N on CoGiRo's cable
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (200, 3))
    got = wrench_feasible(cogiro, com, mass=MASS, eta_max=eta_max)
    A, f, g = lp["system"](cogiro, com, analysis="simplified", mass=MASS)
    a = np.abs(g.z_b) / g.x_b
    c = 0.5 * cogiro.w * g.L
    T = eta_max * cogiro.EA

    def tension(H):
        return np.hypot(H, a * H + c)

    lo, hi = np.zeros_like(a), np.full_like(a, 1e5)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        big = tension(mid) > T
        hi = np.where(big, mid, hi)
        lo = np.where(big, lo, mid)
    upper = np.minimum(cogiro.tension_max, lo)
    ref = np.array(
        [lp["feasible"](A[i], f[i], cogiro.tension_min, upper[i]) for i in range(len(com))]
    )
    np.testing.assert_array_equal(got, ref)
    assert ref.any() and not ref.all()


def test_a_set_of_orientations_needs_every_one(cogiro, rng):
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (2000, 3))
    eulers = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, -0.1, 0.2]])
    each = [wrench_feasible(cogiro, com, euler=e, mass=MASS) for e in eulers]
    both = wrench_feasible(cogiro, com, euler=eulers, mass=MASS)
    np.testing.assert_array_equal(both, each[0] & each[1] & each[2])
    assert (each[0] & ~both).any()


def test_wrench_box_is_checked_at_its_vertices_and_holds_inside(cogiro, lp, rng):
    com = rng.uniform([-6, -4, 0.5], [6, 4, 4.5], (400, 3))
    box = np.array([[-200.0, 0.0, -300.0, 0.0, -50.0, 0.0], [200.0, 0.0, 300.0, 0.0, 50.0, 0.0]])
    got = wrench_feasible(cogiro, com, mass=MASS, wrench_box=box)
    corners = [
        wrench_feasible(cogiro, com, mass=MASS, wrench_box=np.stack([v, v]))
        for v in (
            np.array([sx, 0, sz, 0, sm, 0]) * box[1]
            for sx in (-1, 1)
            for sz in (-1, 1)
            for sm in (-1, 1)
        )
    ]
    np.testing.assert_array_equal(got, np.logical_and.reduce(corners))
    assert (wrench_feasible(cogiro, com, mass=MASS) & ~got).any()
    # Convexity: a random wrench inside the box is feasible wherever the box is.
    inside = np.flatnonzero(got)[:60]
    extra = rng.uniform(box[0], box[1], (inside.size, 6))
    A, f, _ = lp["system"](cogiro, com[inside], analysis="simplified", mass=MASS, applied=extra)
    for i in range(inside.size):
        assert lp["feasible"](A[i], f[i], cogiro.tension_min, cogiro.tension_max)


def test_shapes_threads_and_chunks_do_not_change_the_answer(cogiro, rng):
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (2, 3, 5000, 3))
    ref = wrench_feasible(cogiro, com.reshape(-1, 3), mass=MASS, workers=1)
    got = wrench_feasible(cogiro, com, mass=MASS, workers=2)
    assert got.shape == (2, 3, 5000)
    np.testing.assert_array_equal(got.reshape(-1), ref)
    single = wrench_feasible(cogiro, com[0, 0, 7], mass=MASS)
    assert single.shape == () and bool(single) == ref[7]
    assert wrench_feasible(cogiro, np.zeros((0, 3))).shape == (0,)
    empty = compute_workspace(cogiro, np.zeros((0, 3)), mass=MASS)
    assert empty.size == 0 and empty.masks["valid"].shape == empty.margins["valid"].shape == (0,)
    assert empty.summary()["count"] == {"massless": 0, "simplified": 0, "valid": 0}


def test_default_mass_is_the_platform_and_a_heavier_load_shrinks_the_region(cogiro, rng):
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (5000, 3))
    own = wrench_feasible(cogiro, com, analysis="massless")
    np.testing.assert_array_equal(
        own, wrench_feasible(cogiro, com, mass=cogiro.mass, analysis="massless")
    )
    heavy = wrench_feasible(cogiro, com, mass=1500.0, analysis="massless")
    assert heavy.sum() < own.sum()


def test_progress_reports_every_point(cogiro, rng):
    from rich.console import Console
    from rich.progress import Progress

    com = rng.uniform([-7, -5, 0], [7, 5, 5], (10_000, 3))
    done: list[int] = []
    wrench_feasible(cogiro, com, progress=done.append)
    assert sum(done) == 10_000 and len(done) > 1
    with Progress(console=Console(file=io.StringIO())) as bar:
        wrench_feasible(cogiro, com, progress=bar)
        assert bar.tasks[0].completed == 10_000


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(analysis="exact"), "analysis must be one of"),
        (dict(nu_min=0.0), "nu_min must be > 0"),
        (dict(eta_max=-1.0), "eta_max must be > 0"),
        (dict(mass=-5.0), r"mass is the total moving mass .* >= the platform's own mass"),
        (dict(euler=[0.0, 0.0]), r"euler must have shape \(\.\.\., 3\)"),
        (dict(wrench_box=np.zeros((2, 3))), r"wrench_box must have shape \(2, 6\)"),
        (dict(wrench_box=[[1.0] * 6, [0.0] * 6]), "upper row must be >= lower row"),
        (dict(workers=0), "workers must be a positive integer"),
        (dict(progress="yes"), "progress must be True, False"),
        (dict(scheduler=42), "scheduler must be a Dask scheduler address"),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(cogiro, kwargs, match):
    with pytest.raises(ValueError, match=match):
        wrench_feasible(cogiro, [[0.0, 0.0, 1.0]] * 3, **kwargs)


def test_bad_points_and_robots_are_refused(cogiro):
    with pytest.raises(ValueError, match=r"com must have shape \(\.\.\., 3\)"):
        wrench_feasible(cogiro, [[0.0, 1.0]])
    with pytest.raises(ValueError, match="com must be finite"):
        wrench_feasible(cogiro, [[0.0, np.nan, 1.0]])
    nine = cogiro.replace(
        anchors=np.vstack([cogiro.anchors, [0.0, 0.0, 6.0]]),
        attachments=np.vstack([cogiro.attachments, [0.0, 0.0, 1.0]]),
        EA=np.append(cogiro.EA, cogiro.EA[0]),
        w=np.append(cogiro.w, cogiro.w[0]),
        tension_min=np.append(cogiro.tension_min, 100.0),
        tension_max=np.append(cogiro.tension_max, 5000.0),
        cable_names=(),
    )
    with pytest.raises(ValueError, match="handle 6 to 8 cables"):
        wrench_feasible(nine, [[0.0, 0.0, 1.0]])
