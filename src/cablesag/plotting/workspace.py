"""Maps of the wrench-feasible workspace and of where the simplified model is valid.

- `plot_slices`: top views at chosen heights, one panel each, showing the three regions of a
  `cablesag.workspace.WorkspaceResult` (massless WFW, simplified WFW, simplified and valid);
- `plot_regions_3d`: the same regions as points in 3D;
- `plot_validity_shrink`: the paper-style curves of how the valid region shrinks as nu_min
  falls, against the payload (a `cablesag.workspace.ValiditySweep`).

Each function returns the figure and writes it when given a path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from cablesag.plotting import style

__all__ = ["REGION_COLORS", "plot_regions_3d", "plot_slices", "plot_validity_shrink"]

#: Colours of the map categories: outside, massless only, simplified (not valid), valid.
REGION_COLORS = ("#f2f2f2", "#b8b8b8", "#f0b36b", "#1b9e77")
_LABELS = (
    "not wrench-feasible",
    "massless WFW only",
    "simplified WFW, outside validity",
    "simplified WFW and valid",
)


def _categories(result: Any) -> np.ndarray:
    """Per grid point: 0 outside, 1 massless only, 2 simplified not valid, 3 valid."""
    m = result.mask_grid("massless")
    s = result.mask_grid("simplified")
    v = result.mask_grid("valid")
    cat = np.zeros(m.shape, dtype=np.int8)
    cat[m & ~s] = 1
    cat[s & ~v] = 2
    cat[v] = 3
    return cat


def _shell(mask: np.ndarray) -> np.ndarray:
    """Points of a 3-D mask with a neighbour (6-connected) outside it or off the grid."""
    padded = np.pad(mask, 1, constant_values=False)
    inside = np.ones_like(mask)
    for axis in range(3):
        for step in (-1, 1):
            inside &= np.roll(padded, step, axis=axis)[1:-1, 1:-1, 1:-1]
    return mask & ~inside


def _limits_text(result: Any) -> str:
    parts = []
    if result.nu_min is not None:
        parts.append(f"nu_min = {result.nu_min:g}")
    if result.eta_max is not None:
        parts.append(f"eta_max = {result.eta_max:g}")
    return ", ".join(parts) if parts else "no validity limit"


def _edges(values: np.ndarray) -> np.ndarray:
    if values.size == 1:
        return np.array([values[0] - 0.5, values[0] + 0.5])
    mid = 0.5 * (values[1:] + values[:-1])
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def _finish(fig: Figure, path: str | Path | None) -> Figure:
    if path is not None:
        style.save(fig, path)
    return fig


def plot_slices(
    result: Any,
    path: str | Path | None = None,
    *,
    z: Any = None,
    anchors: Any = None,
    title: str | None = None,
) -> Figure:
    """Top views of the three regions at chosen heights.

    Parameters
    ----------
    result : WorkspaceResult
        Computed on a `Grid`.
    path : str or Path, optional
        Write the figure there (PNG, SVG or PDF).
    z : sequence of float, optional
        Heights to show [m]; the nearest grid heights are used. Default: every grid height
        (at most 6, evenly picked).
    anchors : array_like, shape (m, 3), optional
        Exit points A_i [m], drawn as triangles.
    title : str, optional
        Figure title; default robot, mass and validity limits.

    Returns
    -------
    Figure
    """
    grid = result.grid
    if grid is None:
        raise ValueError("plot_slices needs a result computed on a Grid, got explicit points")
    if z is None:
        index = np.unique(np.linspace(0, grid.z.size - 1, min(6, grid.z.size)).round().astype(int))
    else:
        wanted = np.atleast_1d(np.asarray(z, dtype=np.float64))
        index = np.unique(np.abs(grid.z[None, :] - wanted[:, None]).argmin(axis=1))
    cat = _categories(result)
    n = index.size
    cols = 2 if n == 4 else min(n, 3)
    rows = -(-n // cols)
    with style.style():
        fig = style.figure(figsize=(4.8 * cols, 3.9 * rows + 0.9))
        axes = fig.subplots(rows, cols, squeeze=False)
        cmap = ListedColormap(REGION_COLORS)
        xe, ye = _edges(grid.x), _edges(grid.y)
        cell = grid.cell_area if grid.x.size > 1 and grid.y.size > 1 else float("nan")
        for ax, k in zip(axes.flat, index, strict=False):
            ax.pcolormesh(xe, ye, cat[:, :, k].T, cmap=cmap, vmin=-0.5, vmax=3.5, shading="flat")
            s = cat[:, :, k] >= 2
            v = cat[:, :, k] == 3
            if grid.x.size > 1 and grid.y.size > 1:
                massless = result.mask_grid("massless")[:, :, k].astype(float)
                if 0 < massless.sum() < massless.size:
                    ax.contour(
                        grid.x,
                        grid.y,
                        massless.T,
                        levels=[0.5],
                        colors="k",
                        linewidths=0.8,
                        linestyles="--",
                    )
            if anchors is not None:
                a = np.asarray(anchors, dtype=np.float64)
                ax.plot(a[:, 0], a[:, 1], "k^", ms=5)
            ax.set_title(
                f"z = {grid.z[k]:.2f} m: simplified {s.sum() * cell:.1f} m$^2$, "
                f"valid {v.sum() * cell:.1f} m$^2$",
                fontsize=9,
            )
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.set_aspect("equal")
            ax.grid(False)
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        handles = [
            Patch(facecolor=c, edgecolor="0.5", label=lab)
            for c, lab in zip(REGION_COLORS, _LABELS, strict=True)
        ]
        handles.append(
            Patch(facecolor="none", edgecolor="k", linestyle="--", label="massless WFW boundary")
        )
        fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False)
        fig.suptitle(title or _title(result))
        fig.tight_layout(rect=(0, 0.1 if rows == 1 else 0.06, 1, 0.97))
    return _finish(fig, path)


def _title(result: Any) -> str:
    return (
        f"Wrench-feasible workspace of {result.robot_name or 'the robot'} "
        f"(centre of mass), {result.mass:g} kg, {_limits_text(result)}"
    )


def plot_regions_3d(
    result: Any,
    path: str | Path | None = None,
    *,
    anchors: Any = None,
    max_points: int = 25_000,
    title: str | None = None,
) -> Figure:
    """The three regions as points in 3D (centre-of-mass positions).

    Parameters
    ----------
    result : WorkspaceResult
    path : str or Path, optional
        Write the figure there.
    anchors : array_like, shape (m, 3), optional
        Exit points A_i [m].
    max_points : int
        Points drawn at most (a regular subsample beyond).
    title : str, optional

    Returns
    -------
    Figure
    """
    m, s, v = (result.mask(r) for r in ("massless", "simplified", "valid"))
    if result.grid is not None:
        pts = result.grid.points
        # Only the surface of each region: the inside would hide the region within it.
        shell_s = _shell(result.mask_grid("simplified")).reshape(-1)
        shell_v = _shell(result.mask_grid("valid")).reshape(-1)
        outer = s & ~v & shell_s
        inner = v & shell_v
        what = "surfaces of the regions"
    else:
        pts = result.points
        outer, inner = s & ~v, v
        what = "points"
    groups = [
        (m & ~s, REGION_COLORS[1], _LABELS[1], 2, 0.5),
        (outer, REGION_COLORS[2], _LABELS[2], 2, 0.15),
        (inner, REGION_COLORS[3], _LABELS[3], 4, 0.9),
    ]
    shown = int(sum(g[0].sum() for g in groups))
    stride = max(1, -(-shown // max_points))
    with style.style():
        fig = style.figure(figsize=(8.0, 6.5))
        ax: Any = fig.add_subplot(projection="3d")
        for mask, color, label, size, alpha in groups:
            idx = np.flatnonzero(mask)[::stride]
            if idx.size:
                p = pts[idx]
                ax.scatter(
                    p[:, 0],
                    p[:, 1],
                    p[:, 2],
                    s=size,
                    color=color,
                    label=label,
                    depthshade=False,
                    alpha=alpha,
                )
        if anchors is not None:
            a = np.asarray(anchors, dtype=np.float64)
            ax.scatter(a[:, 0], a[:, 1], a[:, 2], marker="^", c="k", s=25, label="exit points A_i")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.legend(loc="upper left", markerscale=3)
        extra = f"\n{what}" + (f", 1 in {stride} drawn" if stride > 1 else "")
        ax.set_title(title or _title(result) + extra, fontsize=9)
        try:
            ax.set_box_aspect(np.ptp(pts, axis=0) + 1e-9)
        except (AttributeError, ValueError):  # pragma: no cover - old matplotlib
            pass
    return _finish(fig, path)


def plot_validity_shrink(
    sweep: Any,
    path: str | Path | None = None,
    *,
    eta_sweep: Any = None,
    title: str | None = None,
) -> Figure:
    """How the valid workspace shrinks as nu_min falls, against the payload.

    Left: size of the valid region against nu_min (log axis), one curve per mass, with the
    simplified WFW as the ceiling. Right: sizes against mass, the massless and simplified WFW
    and the valid region for each nu_min.

    Parameters
    ----------
    sweep : ValiditySweep
    path : str or Path, optional
        Write the figure there.
    eta_sweep : ValiditySweep, optional
        The same sweep with an eta_max limit, drawn dashed on the right panel.
    title : str, optional

    Returns
    -------
    Figure
    """
    unit = sweep.unit.replace("^3", "$^3$").replace("^2", "$^2$")
    with style.style():
        fig = style.figure(figsize=(13.0, 4.6))
        ax1, ax2 = fig.subplots(1, 2)
        cmap = _cmap(sweep.masses.size)
        order = np.argsort(sweep.nu_min)
        for i, mass in enumerate(sweep.masses):
            c = cmap[i]
            ax1.plot(
                sweep.nu_min[order],
                sweep.size("valid")[i, order],
                "o-",
                color=c,
                label=f"{mass:g} kg",
            )
            ax1.axhline(sweep.size("simplified")[i], color=c, lw=0.7, ls=":")
        ax1.set_xscale("log")
        ax1.set_xlabel("nu_min (eq. 21, 25) [-]")
        ax1.set_ylabel(f"valid workspace [{unit}]")
        ax1.set_title("valid part of the simplified WFW (dotted: the whole WFW)", fontsize=9)
        ax1.legend(title="total mass", ncol=2)
        ax2.plot(sweep.masses, sweep.size("massless"), "k--", label="massless WFW")
        ax2.plot(
            sweep.masses, sweep.size("simplified"), "k-", lw=3, alpha=0.5, label="simplified WFW"
        )
        ncmap = _cmap(sweep.nu_min.size, name="plasma")
        for k in order[::-1]:
            ax2.plot(
                sweep.masses,
                sweep.size("valid")[:, k],
                "o-",
                ms=3,
                color=ncmap[k],
                label=f"valid, nu_min = {sweep.nu_min[k]:g}",
            )
        if eta_sweep is not None:
            for k in range(eta_sweep.nu_min.size):
                ax2.plot(
                    eta_sweep.masses,
                    eta_sweep.size("valid")[:, k],
                    "s--",
                    ms=3,
                    color="#444444",
                    label=f"valid, nu_min = {eta_sweep.nu_min[k]:g}, "
                    f"eta_max = {_g(eta_sweep.eta_max)}",
                )
        ax2.set_xlabel("total moving mass [kg]")
        ax2.set_ylabel(f"workspace [{unit}]")
        ax2.set_title("against the payload", fontsize=9)
        ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
        ax2.set_ylim(bottom=0)
        ax1.set_ylim(bottom=0)
        fig.suptitle(
            title
            or f"Where the simplified model is valid: {sweep.robot_name} "
            f"({sweep.points} grid points)"
        )
        fig.tight_layout()
    return _finish(fig, path)


def _g(value: float | None) -> str:
    return "none" if value is None else f"{value:g}"


def _cmap(n: int, name: str = "viridis") -> list[Any]:
    from matplotlib import colormaps

    cm = colormaps[name]
    return [cm(x) for x in np.linspace(0.05, 0.85, max(n, 1))]
