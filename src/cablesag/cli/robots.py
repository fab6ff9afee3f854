"""``cablesag robots``: the robots shipped with cablesag."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from cablesag.cli._common import HelpFormatter, console, table


def register(subparsers: Any) -> None:
    """Add the ``robots`` sub-command to the ``cablesag`` parser."""
    p = subparsers.add_parser(
        "robots",
        help="list the built-in robots",
        formatter_class=HelpFormatter,
        description=(
            "List the robots shipped with cablesag, loadable by name (the first is the "
            "default). 'cablesag show NAME' prints one in detail."
        ),
    )
    p.set_defaults(func=run)


def _span(values: Any) -> str:
    """One value, or the range of values."""
    lo, hi = float(values.min()), float(values.max())
    return f"{lo:.4g}" if lo == hi else f"{lo:.4g}-{hi:.4g}"


def run(args: argparse.Namespace) -> int:
    """Run ``cablesag robots``; returns the exit status."""
    from rich.markup import escape

    from cablesag.robot import builtin_robots, load_robot

    listing = table("built-in robots (the first is the default)")
    columns = (
        "name",
        "cables",
        "mass [kg]",
        "frame x, y [m]",
        "exit z [m]",
        "EA [N]",
        "w [N/m]",
        "tensions [N]",
        "pulleys r [m]",
        "description",
    )
    for column in columns:
        listing.add_column(
            escape(column),
            justify="left" if column in ("name", "description") else "right",
            no_wrap=column != "description",
        )
    for name in builtin_robots():
        robot = load_robot(name)
        extent = np.ptp(robot.anchors, axis=0)
        listing.add_row(
            name,
            str(robot.m),
            f"{robot.mass:g}",
            f"{extent[0]:.4g} x {extent[1]:.4g}",
            _span(robot.anchors[:, 2]),
            _span(robot.EA),
            _span(robot.w),
            f"{_span(robot.tension_min)}..{_span(robot.tension_max)}",
            "-" if robot.pulleys is None else _span(robot.pulleys.radius),
            escape(robot.description.strip().splitlines()[0].split(" (")[0]),
        )
    console().print(listing)
    return 0
