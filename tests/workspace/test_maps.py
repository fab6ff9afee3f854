"""The valid region lies inside the wrench-feasible one and shrinks as nu_min falls: by the
computed areas, and by the pixels of the rendered maps."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from cablesag.plotting import workspace as plots
from cablesag.workspace import compute_workspace, make_grid, validity_sweep

NU = (0.05, 0.02, 0.01)


@pytest.fixture(scope="module")
def slices(cogiro):
    grid = make_grid(cogiro.bounds, 0.2, z=[1.0, 2.5, 4.0])
    return [compute_workspace(cogiro, grid, mass=210.0, nu_min=nu) for nu in NU]


def test_valid_region_is_nested_and_shrinks_as_nu_min_falls(slices):
    for res in slices:
        assert not (res.mask("valid") & ~res.mask("simplified")).any()
    for wide, narrow in itertools.pairwise(slices):
        np.testing.assert_array_equal(narrow.mask("simplified"), wide.mask("simplified"))
        assert not (narrow.mask("valid") & ~wide.mask("valid")).any()
        a_wide, a_narrow = wide.areas("valid"), narrow.areas("valid")
        assert np.all(a_narrow <= a_wide) and a_narrow.sum() < 0.9 * a_wide.sum()
    # With a generous limit the valid region is most of the simplified one.
    assert slices[0].areas("valid").sum() > 0.5 * slices[0].areas("simplified").sum()


def _pixels(path, color, tol=0.02):
    img = imread(path)[..., :3]
    return int((np.abs(img - np.array(to_rgb(color))).max(axis=-1) < tol).sum())


def test_rendered_slices_show_the_regions_shrinking(slices, cogiro, tmp_path):
    counts = []
    for res, nu in zip(slices, NU, strict=True):
        path = tmp_path / f"slices_{nu}.png"
        plots.plot_slices(res, path, anchors=cogiro.anchors)
        counts.append(
            (_pixels(path, plots.REGION_COLORS[3]), _pixels(path, plots.REGION_COLORS[2]))
        )
    valid_px = [c[0] for c in counts]
    outside_px = [c[1] for c in counts]
    assert valid_px[0] > valid_px[1] > valid_px[2] > 0
    assert outside_px[0] < outside_px[1] < outside_px[2]


def test_3d_view_and_shrink_plot_render(cogiro, tmp_path):
    grid = make_grid(cogiro.bounds, 0.7)
    res = compute_workspace(cogiro, grid, mass=210.0, nu_min=0.02)
    fig = plots.plot_regions_3d(res, tmp_path / "r3d.png", anchors=cogiro.anchors, max_points=500)
    assert _pixels(tmp_path / "r3d.png", plots.REGION_COLORS[3], tol=0.08) > 0
    assert len(fig.axes) == 1
    sweep = validity_sweep(
        cogiro, make_grid(cogiro.bounds, 1.4), nu_min=[0.05, 0.01], mass=[150.0, 450.0]
    )
    fig = plots.plot_validity_shrink(sweep, tmp_path / "shrink.png", eta_sweep=sweep)
    assert imread(tmp_path / "shrink.png").shape[1] > 800
    assert len(fig.axes) == 2


def test_validity_sweep_equals_separate_runs(cogiro):
    grid = make_grid(cogiro.bounds, 1.0)
    sweep = validity_sweep(cogiro, grid, nu_min=[0.05, 0.01], mass=[200.0, 600.0], eta_max=0.01)
    for i, mass in enumerate((200.0, 600.0)):
        for k, nu in enumerate((0.05, 0.01)):
            res = compute_workspace(cogiro, grid, mass=mass, nu_min=nu, eta_max=0.01, margins=False)
            assert sweep.count_valid[i, k] == res.count("valid")
            assert sweep.count_simplified[i] == res.count("simplified")
            assert sweep.count_massless[i] == res.count("massless")
    assert sweep.unit == "m^3" and sweep.size("valid").shape == (2, 2)
    assert len(sweep.rows()) == 4
    with pytest.raises(ValueError, match="nu_min must be > 0"):
        validity_sweep(cogiro, grid, nu_min=[0.0])
