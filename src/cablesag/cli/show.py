"""``cablesag show``: a readable summary of a robot, and optionally its 3D drawing at a pose."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from cablesag.cli._common import (
    HelpFormatter,
    add_pose_arguments,
    add_robot_arguments,
    console,
    epilog,
    pose_from_args,
    robot_from_args,
    table,
)


def register(subparsers: Any) -> None:
    """Add the ``show`` sub-command to the ``cablesag`` parser."""
    p = subparsers.add_parser(
        "show",
        help="summary of a robot, optionally drawn in 3D at a pose",
        formatter_class=HelpFormatter,
        description=(
            "Print a robot's cables (exit and attachment points, EA, w, tension limits, "
            "pulleys) and platform (mass, centre of mass, inertia, workspace box). With a pose, "
            "also each cable's chord and span (over a pulley: where a straight cable leaves "
            "it, its wrap angle and its free chord); with --plot, draw the robot at that pose "
            "(straight cables)."
        ),
        epilog=epilog(
            "The figure is written under a temporary name and renamed when complete.",
            "Exit status: 0 on success, 1 if writing failed, 2 on bad input (including a "
            "--plot path that is a folder or cannot be written).",
            examples=(
                "cablesag show fast",
                "cablesag show cogiro-pulleys --com 2 1 1",
                "cablesag show cogiro --com 0.5 0 2 --euler 0 0 10 --degrees --plot cogiro.png",
                "cablesag show CoGiRo_cables.xml --EA 287178.5 --w 0.62784",
            ),
        ),
    )
    add_robot_arguments(p, positional=True)
    add_pose_arguments(
        p,
        position_help="platform origin in the world frame [m] (default for --plot: the "
        "workspace middle)",
    )
    p.add_argument(
        "--plot",
        default=None,
        metavar="FILE.png",
        help="draw the robot at the pose to FILE (.png, .svg or .pdf)",
    )
    p.set_defaults(func=run)


def _vec(v: Any, digits: int = 4) -> str:
    return " ".join(f"{x:.{digits}f}" for x in np.asarray(v))


def run(args: argparse.Namespace) -> int:
    """Run ``cablesag show``; returns the exit status."""
    from rich.markup import escape

    from cablesag import geometry

    if args.plot is not None:
        from cablesag.output import check_output_file

        if Path(args.plot).suffix.lower() not in (".png", ".svg", ".pdf"):
            raise ValueError(f"--plot must end in .png, .svg or .pdf, got {args.plot!r}")
        check_output_file(args.plot, what="--plot file")
    robot = robot_from_args(args)
    position, euler = pose_from_args(args, robot)

    out = console()
    summary = table(escape(f"robot {robot.name}"), show_header=False)
    summary.add_column("field")
    summary.add_column("value")
    summary.add_row("cables", f"{robot.m} ({robot.dof}-DOF platform)")
    summary.add_row("platform mass", f"{robot.mass:g} kg")
    summary.add_row("centre of mass", f"({_vec(robot.com)}) m, platform frame")
    inertia = "; ".join(" ".join(f"{v:.4g}" for v in row) for row in robot.inertia)
    summary.add_row("inertia about it", escape(f"[{inertia}] kg m^2"))
    summary.add_row("gravity", f"{robot.gravity:g} m/s^2")
    summary.add_row(
        "workspace box", f"({_vec(robot.bounds[0], 2)}) .. ({_vec(robot.bounds[1], 2)}) m"
    )
    summary.add_row("description", escape(robot.description.strip()))

    # Per-cable values shared by every cable go into the summary, the rest into columns.
    per_cable = {
        "EA [N]": robot.EA,
        "w [N/m]": robot.w,
        "tension min [N]": robot.tension_min,
        "tension max [N]": robot.tension_max,
    }
    varying = {k: v for k, v in per_cable.items() if not np.all(v == v[0])}
    for key, values in per_cable.items():
        if key not in varying:
            label, unit = key.rsplit(" ", 1)
            summary.add_row(f"{label} (every cable)", f"{values[0]:.8g} {unit.strip('[]')}")
    pulleys = robot.pulleys
    shared_pulley = pulleys is not None and bool(
        np.all(pulleys.radius == pulleys.radius[0]) and np.all(pulleys.entry == pulleys.entry[0])
    )
    if pulleys is not None and shared_pulley:
        summary.add_row(
            "pulleys (every cable)",
            f"radius {pulleys.radius[0]:g} m, entry direction ({_vec(pulleys.entry[0], 3)}); "
            "anchors A are where the cables enter them",
        )
    g = None
    exits = None
    if position is not None:
        g = geometry.cable_geometry(robot, position, euler)
        if pulleys is not None:
            from cablesag.pulleys import straight_exits

            exits = straight_exits(robot, g.B)
    cables = table("cables" + ("" if g is None else " at the pose"))
    columns = ["#", "name", "A x, y, z (world) [m]", "b x, y, z (platform) [m]", *varying]
    if pulleys is not None and not shared_pulley:
        columns += ["pulley r [m]", "entry"]
    if exits is not None:
        columns += ["exit x, y, z [m]", "wrap [deg]", "arc [m]", "free chord [m]"]
    elif g is not None:
        columns += ["L [m]", "x_b [m]", "z_b [m]"]
    for c in columns:
        cables.add_column(escape(c), justify="left" if c == "name" else "right", no_wrap=True)
    for i in range(robot.m):
        row = [
            str(i),
            escape(robot.cable_names[i]),
            _vec(robot.anchors[i]),
            _vec(robot.attachments[i]),
            *(f"{v[i]:.8g}" for v in varying.values()),
        ]
        if pulleys is not None and not shared_pulley:
            row += [f"{pulleys.radius[i]:g}", _vec(pulleys.entry[i], 3)]
        if exits is not None:
            row += [
                _vec(exits.exit_points[i]),
                f"{np.rad2deg(exits.wrap[i]):.2f}",
                f"{exits.arc[i]:.4f}",
                f"{exits.chord[i]:.4f}",
            ]
        elif g is not None:
            row += [f"{g.L[i]:.4f}", f"{g.x_b[i]:.4f}", f"{g.z_b[i]:.4f}"]
        cables.add_row(*row)
    out.print(summary)
    out.print(cables)
    if position is not None:
        com = geometry.com_from_position(robot, position, euler)
        out.print(
            f"pose: origin ({_vec(position)}) m, centre of mass ({_vec(com)}) m, "
            f"Euler X-Y-Z ({_vec(np.rad2deg(euler), 2)}) deg"
        )

    if args.plot is not None:
        from cablesag.plotting import robot3d

        written = robot3d.save_robot_plot(robot, args.plot, position, euler)
        out.print(f"figure written to {escape(str(written))}")
    return 0
