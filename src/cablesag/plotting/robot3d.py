"""3D drawing of a robot at one pose: frame, exit points, pulleys, platform and cables.

Cables are straight chords by default (over a robot's pulleys, CASPR's straight construction:
each cable wraps its pulley from the anchor to where the line to B is tangent); pass per-cable
profile points (world frame) to draw sagging cables, e.g. those of an inverse-kinematics result
(``cablesag.kinematics.inverse.cable_profiles``): over a pulley each starts at its own exit
point, and the pulley is drawn turned about its axis to that point.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import ConvexHull, QhullError

from cablesag import geometry, pulleys
from cablesag._validation import as_float_array, require_shape
from cablesag.plotting import style

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.axes3d import Axes3D

    from cablesag.robot.description import Robot

__all__ = ["default_position", "draw_robot", "plot_robot", "save_robot_plot"]


def default_position(robot: Robot) -> np.ndarray:
    """Platform origin at the middle of the robot's workspace box [m], shape (3,)."""
    return np.asarray(robot.bounds.mean(axis=0))


def _platform_faces(points: np.ndarray) -> list[np.ndarray]:
    """Faces of the convex hull of the attachment points; a polygon if they are coplanar."""
    unique = np.unique(np.round(points, 12), axis=0)
    if len(unique) >= 4:
        try:
            hull = ConvexHull(unique)
            return [unique[s] for s in hull.simplices]
        except QhullError:
            pass
    if len(unique) < 3:
        return []
    # Coplanar: order the points by angle around their centroid in their best-fit plane.
    centred = unique - unique.mean(axis=0)
    _, _, vt = np.linalg.svd(centred)
    angle = np.arctan2(centred @ vt[1], centred @ vt[0])
    return [unique[np.argsort(angle)]]


def _centre(
    anchor: np.ndarray, entry: np.ndarray, radius: float, start: np.ndarray, straight: np.ndarray
) -> np.ndarray:
    """The centre of a pulley whose circle passes through the free span's first point
    ``start`` (the pulley swivels about its axis, the line through the anchor along ``entry``):
    a radius from the anchor towards that point, across the axis; the straight construction's
    ``straight`` where the point is on the axis."""
    across = start - anchor
    across = across - (across @ entry) * entry
    size = float(np.linalg.norm(across))
    if not size > 1e-9 * radius:
        return straight
    return anchor + radius * across / size


def _on_pulley(
    anchor: np.ndarray, centre: np.ndarray, entry: np.ndarray, end: np.ndarray | None
) -> np.ndarray:
    """Points of a pulley's circle from the anchor, along the cable's travel, to the angle of
    ``end`` (the first point of the free span), or all round for None; shape (k, 3)."""
    e1 = anchor - centre
    radius = float(np.linalg.norm(e1))
    e1 = e1 / radius
    if end is None:
        stop = 2.0 * np.pi
    else:
        rel = end - centre
        stop = float(np.arctan2(rel @ entry, rel @ e1)) % (2.0 * np.pi)
    t = np.linspace(0.0, stop, int(16 * stop) + 2)[:, None]
    return centre + radius * (np.cos(t) * e1 + np.sin(t) * entry)


def draw_robot(
    ax: Axes3D,
    robot: Robot,
    *,
    position: ArrayLike | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    profiles: ArrayLike | None = None,
    label_cables: bool = True,
    show_workspace: bool = True,
) -> None:
    """Draw the robot at one pose into a 3D axes.

    Parameters
    ----------
    ax : Axes3D
        Target axes (``fig.add_subplot(projection="3d")``).
    robot : Robot
        The robot.
    position : array_like, shape (3,), optional
        Platform origin in the world frame [m]; default the middle of the workspace box.
    euler : array_like, shape (3,)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    profiles : array_like, shape (m, n, 3) or sequence of (n_i, 3), optional
        Points along each cable from A_i to B_i, world frame [m]; default straight chords.
        For a cable over a pulley, the free span from where it leaves the pulley to B_i (e.g.
        ``cablesag.kinematics.inverse.cable_profiles``, each model's own exit point): the
        drawing adds the pulley, turned about its axis to hold the free span's first point,
        and the cable on it from A_i to that point.
    label_cables : bool
        Write the cable numbers (1-based) beside the exit points.
    show_workspace : bool
        Draw the workspace box of the platform origin, dashed.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    p = default_position(robot) if position is None else as_float_array("position", position)
    require_shape("position", p, (3,))
    if p.ndim != 1:
        raise ValueError(f"position must be one pose of shape (3,), got shape {p.shape}")
    g = geometry.cable_geometry(robot, p, euler)
    A, B = robot.anchors, g.B
    wheels = [] if robot.pulleys is None else np.flatnonzero(robot.pulleys.radius > 0).tolist()
    exits = pulleys.straight_exits(robot, B) if wheels else None
    if profiles is None:
        start = A if exits is None else exits.exit_points
        curves = [np.stack([start[i], B[i]]) for i in range(robot.m)]
    else:
        curves = [
            as_float_array(f"profiles[{i}]", c, unit="m")
            for i, c in enumerate(cast(Iterable[Any], profiles))
        ]
        if len(curves) != robot.m:
            raise ValueError(
                f"profiles must hold one curve per cable ({robot.m}), got {len(curves)}"
            )
        for i, c in enumerate(curves):
            if c.ndim != 2 or c.shape[1] != 3 or c.shape[0] < 2:
                raise ValueError(f"profiles[{i}] must have shape (n, 3) with n >= 2, got {c.shape}")

    floor = min(float(robot.bounds[0, 2]), 0.0)
    # Posts of the supporting frame: each exit point down to the floor.
    for a in A:
        ax.plot(
            [a[0], a[0]], [a[1], a[1]], [floor, a[2]], color=style.FRAME_COLOR, lw=0.8, alpha=0.5
        )
    ax.scatter(
        *A.T,
        marker="v",
        s=30,
        color=style.FRAME_COLOR,
        depthshade=False,
        label="exit points $A_i$" if exits is None else "anchors $A_i$ (pulley entry points)",
    )
    if show_workspace:
        lo, hi = robot.bounds
        corners = np.array(
            [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        for i in range(8):
            for j in range(i + 1, 8):
                if np.count_nonzero(corners[i] != corners[j]) == 1:
                    ax.plot(
                        *np.stack([corners[i], corners[j]]).T,
                        color=style.FRAME_COLOR,
                        lw=0.6,
                        ls="--",
                        alpha=0.5,
                    )
        ax.plot([], [], color=style.FRAME_COLOR, lw=0.6, ls="--", label="workspace box")

    if exits is not None:
        assert robot.pulleys is not None
        for i in wheels:
            # The circle, thin; the cable on it is drawn with the rest of the cable.
            entry = robot.pulleys.entry[i]
            radius = float(robot.pulleys.radius[i])
            centre = _centre(A[i], entry, radius, curves[i][0], exits.centres[i])
            wheel = (A[i], centre, entry)
            ax.plot(*_on_pulley(*wheel, None).T, color=style.FRAME_COLOR, lw=0.7)
            curves[i] = np.vstack([_on_pulley(*wheel, curves[i][0]), curves[i]])
        ax.plot([], [], color=style.FRAME_COLOR, lw=0.7, label="pulleys")
    for i, c in enumerate(curves):
        ax.plot(*c.T, color=style.cable_color(i), lw=1.3)
        if label_cables:
            ax.text(*A[i], f" {i + 1}", color=style.cable_color(i), fontsize=8)
    straight = "straight chords" if exits is None else "straight, over the pulleys"
    ax.plot(
        [],
        [],
        color=style.cable_color(0),
        lw=1.3,
        label=f"cables ({straight})" if profiles is None else "cables",
    )

    faces = _platform_faces(B)
    if faces:
        ax.add_collection3d(
            Poly3DCollection(
                faces,
                facecolor=style.PLATFORM_COLOR,
                alpha=0.25,
                edgecolor=style.PLATFORM_COLOR,
                linewidth=0.6,
            )
        )
    ax.scatter(
        *B.T,
        marker="o",
        s=12,
        color=style.PLATFORM_COLOR,
        depthshade=False,
        label="attachment points $B_i$",
    )
    com = geometry.com_from_position(robot, p, euler)
    ax.scatter(*com, marker="*", s=80, color="#d62728", depthshade=False, label="centre of mass")
    # Platform frame, with axes as long as the platform's size.
    size = max(float(np.ptp(robot.attachments, axis=0).max()), 1e-3)
    for k, colour in enumerate(style.AXIS_COLORS):
        tip = p + 0.5 * size * g.R[:, k]
        ax.plot(*np.stack([p, tip]).T, color=colour, lw=1.5)

    points = np.concatenate([A, B, *curves, robot.bounds, [[A[0, 0], A[0, 1], floor]]])
    lo, hi = points.min(axis=0), points.max(axis=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-3 * (hi - lo).max())))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def plot_robot(
    robot: Robot,
    position: ArrayLike | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    *,
    profiles: ArrayLike | None = None,
    title: str | None = None,
    view: tuple[float, float] = (25.0, -60.0),
) -> Figure:
    """A figure of the robot at one pose.

    Parameters
    ----------
    robot : Robot
        The robot.
    position : array_like, shape (3,), optional
        Platform origin [m]; default the middle of the workspace box.
    euler : array_like, shape (3,)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    profiles : array_like, shape (m, n, 3), optional
        Cable points in the world frame [m], see `draw_robot`.
    title : str, optional
        Title; default the robot's name and the pose.
    view : tuple of float
        Elevation and azimuth of the camera [deg].

    Returns
    -------
    Figure
    """
    p = default_position(robot) if position is None else as_float_array("position", position)
    e = as_float_array("euler", euler, unit="rad")
    with style.style():
        fig = style.figure(figsize=(9.0, 7.0))
        ax: Any = fig.add_subplot(projection="3d")
        draw_robot(ax, robot, position=p, euler=e, profiles=profiles)
        ax.view_init(elev=view[0], azim=view[1])
        fig.legend(
            *ax.get_legend_handles_labels(),
            loc="lower center",
            bbox_to_anchor=(0.5, 0.08),
            ncols=3,
            fontsize=8,
            frameon=False,
        )
        if title is None:
            deg = np.rad2deg(e)
            title = (
                f"{robot.name}: {robot.m} cables, platform {robot.mass:g} kg\n"
                f"origin ({p[0]:.3g}, {p[1]:.3g}, {p[2]:.3g}) m, "
                f"Euler X-Y-Z ({deg[0]:.3g}, {deg[1]:.3g}, {deg[2]:.3g}) deg"
            )
        ax.set_title(title)
    return fig


def save_robot_plot(
    robot: Robot,
    path: str | Path,
    position: ArrayLike | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    *,
    profiles: ArrayLike | None = None,
    title: str | None = None,
) -> Path:
    """Draw the robot at one pose (see `plot_robot`) and write the figure to ``path``.

    Returns
    -------
    Path
        The file written.
    """
    fig = plot_robot(robot, position, euler, profiles=profiles, title=title)
    return style.save(fig, path)
