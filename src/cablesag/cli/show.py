"""``cablesag show``: a readable summary of a robot, and optionally its 3D drawing at a pose."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np


def register(subparsers: Any) -> None:
    """Add the ``show`` sub-command to the ``cablesag`` parser."""
    p = subparsers.add_parser(
        "show",
        help="summary of a robot (cables, limits, mass), optionally drawn in 3D at a pose",
        description=(
            "Print a robot's cables (exit and attachment points, EA, w, tension limits) and "
            "platform (mass, centre of mass, inertia, workspace box). With a pose, also each "
            "cable's chord and span; with --plot, draw the robot at that pose (straight "
            "cables)."
        ),
    )
    p.add_argument(
        "robot",
        nargs="?",
        default="cogiro",
        help="built-in name, our .toml file or a CASPR *_cables.xml (default: cogiro)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--position",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="platform origin in the world frame [m] (default for --plot: the workspace middle)",
    )
    where.add_argument(
        "--com",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        help="platform centre of mass in the world frame [m]",
    )
    p.add_argument(
        "--euler",
        nargs=3,
        type=float,
        metavar=("A", "B", "C"),
        default=(0.0, 0.0, 0.0),
        help="intrinsic X-Y-Z Euler angles [rad, or deg with --degrees] (default: 0 0 0)",
    )
    p.add_argument("--degrees", action="store_true", help="--euler is in degrees")
    p.add_argument(
        "--EA",
        type=float,
        default=None,
        metavar="N",
        help="cable axial stiffness [N] (needed for a CASPR model; replaces the file's)",
    )
    p.add_argument(
        "--w",
        type=float,
        default=None,
        metavar="N_PER_M",
        help="cable weight per unit length [N/m] (needed for a CASPR model)",
    )
    p.add_argument("--plot", default=None, metavar="FILE.png", help="draw the robot to FILE")
    p.set_defaults(func=run)


def _vec(v: Any, digits: int = 4) -> str:
    return " ".join(f"{x:.{digits}f}" for x in np.asarray(v))


def run(args: argparse.Namespace) -> int:
    """Run ``cablesag show``; returns the exit status."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from cablesag import geometry
    from cablesag.robot import load_robot

    if args.plot is not None and Path(args.plot).suffix.lower() not in (".png", ".svg", ".pdf"):
        raise ValueError(f"--plot must end in .png, .svg or .pdf, got {args.plot!r}")
    robot = load_robot(args.robot, EA=args.EA, w=args.w)
    euler = np.asarray(args.euler, dtype=np.float64)
    if args.degrees:
        euler = np.deg2rad(euler)
    position = None
    if args.position is not None:
        position = np.asarray(args.position, dtype=np.float64)
    elif args.com is not None:
        position = geometry.position_from_com(robot, args.com, euler)

    console = Console(width=max(Console().width, 120))
    summary = Table(title=escape(f"robot {robot.name}"), show_header=False)
    summary.add_column("field")
    summary.add_column("value")
    summary.add_row("cables", f"{robot.m} ({robot.dof}-DOF platform)")
    summary.add_row("platform mass", f"{robot.mass:g} kg")
    summary.add_row("centre of mass", f"({_vec(robot.com)}) m, platform frame")
    inertia = "; ".join(" ".join(f"{v:.4g}" for v in row) for row in robot.inertia)
    summary.add_row("inertia about it", f"[{inertia}] kg m^2")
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
    g = None
    if position is not None:
        g = geometry.cable_geometry(robot, position, euler)
    cables = Table(title="cables" + ("" if g is None else " at the pose"))
    columns = ["#", "name", "A x, y, z (world) [m]", "b x, y, z (platform) [m]", *varying]
    if g is not None:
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
        if g is not None:
            row += [f"{g.L[i]:.4f}", f"{g.x_b[i]:.4f}", f"{g.z_b[i]:.4f}"]
        cables.add_row(*row)
    console.print(summary)
    console.print(cables)
    if position is not None:
        com = geometry.com_from_position(robot, position, euler)
        console.print(
            f"pose: origin ({_vec(position)}) m, centre of mass ({_vec(com)}) m, "
            f"Euler X-Y-Z ({_vec(np.rad2deg(euler), 2)}) deg"
        )

    if args.plot is not None:
        from cablesag.plotting import robot3d

        written = robot3d.save_robot_plot(robot, args.plot, position, euler)
        console.print(f"figure written to {escape(str(written))}")
    return 0
