"""Grids generated chunk by chunk."""

from __future__ import annotations

import numpy as np
import pytest

from cablesag.workspace import Grid, compute_workspace, make_grid


def test_make_grid_spans_the_box_in_whole_steps():
    g = make_grid([[-1.0, 0.0, 0.0], [1.0, 1.0, 0.95]], [0.5, 0.25, 0.5])
    np.testing.assert_allclose(g.x, [-1.0, -0.5, 0.0, 0.5, 1.0])
    np.testing.assert_allclose(g.y, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(g.z, [0.0, 0.5])
    assert g.shape == (5, 5, 2) and g.size == 50
    assert g.cell_volume == pytest.approx(0.5 * 0.25 * 0.5, rel=1e-12)
    sliced = make_grid([[0, 0, 0], [1, 1, 1]], 0.5, z=[0.3, 0.7])
    np.testing.assert_allclose(sliced.z, [0.3, 0.7])
    assert sliced.cell_area == pytest.approx(0.25)


def test_chunks_cover_the_points_in_order(rng):
    g = Grid(np.sort(rng.uniform(0, 1, 7)), np.sort(rng.uniform(0, 1, 5)), [0.0, 2.0, 3.0])
    pts = g.points
    X, Y, Z = np.meshgrid(g.x, g.y, g.z, indexing="ij")
    np.testing.assert_array_equal(pts, np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=-1))
    parts = [g.chunk(a, b) for a, b in g.chunks(16)]
    np.testing.assert_array_equal(np.concatenate(parts), pts)
    assert max(len(p) for p in parts) == 16


def test_a_grid_result_reshapes_and_measures(cogiro):
    g = make_grid(cogiro.bounds, 1.0)
    res = compute_workspace(cogiro, g, mass=300.0, nu_min=0.02)
    cube = res.mask_grid("simplified")
    assert cube.shape == g.shape
    com = g.points[np.flatnonzero(cube.ravel())[0]]
    i, j, k = (
        int(np.argmin(np.abs(axis - c))) for axis, c in zip((g.x, g.y, g.z), com, strict=True)
    )
    assert cube[i, j, k]
    assert res.volume("valid") == pytest.approx(res.count("valid") * 1.0)
    np.testing.assert_allclose(res.areas("valid").sum(), res.count("valid") * 1.0)
    points = compute_workspace(cogiro, g.points, mass=300.0, nu_min=0.02)
    np.testing.assert_array_equal(points.mask("valid"), res.mask("valid"))
    with pytest.raises(ValueError, match="needs a result computed on a Grid"):
        points.volume("valid")


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        (([[0, 0, 0], [1, 1, 1]], 0.0), {}, r"step must be > 0 \[m\]"),
        (([[0, 0], [1, 1]], 0.1), {}, r"bounds must have shape \(2, 3\)"),
        (([[0, 0, 1], [1, 1, 0]], 0.1), {}, "upper corner must be >= lower corner"),
        (([[0, 0, 0], [1, 1, 1]], 0.5), {"z": [1.0, 0.5]}, "z must be strictly increasing"),
    ],
)
def test_bad_grids_are_refused(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_grid(*args, **kwargs)


def test_uneven_axis_has_no_spacing():
    g = Grid([0.0, 1.0, 3.0], [0.0], [0.0])
    with pytest.raises(ValueError, match="not evenly spaced"):
        g.spacing("x")
    with pytest.raises(ValueError, match="single value"):
        g.spacing("y")
    with pytest.raises(ValueError, match="chunk bounds"):
        g.chunk(2, 9)
