"""``cablesag fk``: where the platform settles for given unstrained cable lengths."""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np


def register(subparsers: Any) -> None:
    """Add the ``fk`` sub-command to the ``cablesag`` parser."""
    parser = subparsers.add_parser(
        "fk",
        help="forward statics: the equilibrium pose for given unstrained cable lengths",
        description=(
            "Find the pose where the platform is in static equilibrium when its cables, of the "
            "given unstrained lengths, are elastic catenaries; print the pose, the cable forces "
            "and how the solve went."
        ),
    )
    parser.add_argument(
        "--robot", default="cogiro", help="built-in robot name or robot file (default: cogiro)"
    )
    parser.add_argument(
        "--lengths",
        nargs="+",
        type=float,
        required=True,
        metavar="L",
        help="unstrained length of every cable, in cable order [m]",
    )
    parser.add_argument(
        "--mass", type=float, default=None, help="total moving mass at the centre of mass [kg]"
    )
    parser.add_argument(
        "--guess-com",
        nargs=3,
        type=float,
        default=None,
        metavar=("X", "Y", "Z"),
        help="initial guess of the centre of mass [m] (default: straight-chord fit)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve and print; exit code 0 when the equilibrium was found, 1 otherwise."""
    from cablesag.kinematics.forward import forward_statics
    from cablesag.robot import load_robot

    robot = load_robot(args.robot)
    result = forward_statics(robot, args.lengths, mass=args.mass, guess_com=args.guess_com)
    if args.json:
        print(json.dumps(_as_dict(robot, result)))
    else:
        _print_table(robot, result)
    return 0 if bool(result.converged) else 1


def _as_dict(robot: Any, r: Any) -> dict[str, Any]:
    def floats(a: Any) -> Any:
        return np.asarray(a, dtype=float).tolist()

    return {
        "robot": robot.name,
        "converged": bool(r.converged),
        "reason": str(r.reason),
        "iterations": int(r.iterations),
        "residual": float(r.residual),
        "force_residual": float(r.force_residual),
        "moment_residual": float(r.moment_residual),
        "mass": float(r.mass),
        "position": floats(r.position),
        "com": floats(r.com),
        "euler": floats(r.euler),
        "stable": bool(r.stable),
        "cables": list(robot.cable_names),
        "L0": floats(r.L0),
        "H": floats(r.H),
        "V": floats(r.V),
        "tension_A": floats(r.tension_A),
        "tension_B": floats(r.tension_B),
        "strain": floats(r.strain),
        "within_limits": [bool(v) for v in np.asarray(r.within_limits)],
        "stiffness": floats(r.stiffness),
    }


def _print_table(robot: Any, r: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    status = "[green]converged[/green]" if bool(r.converged) else f"[red]{r.reason}[/red]"
    console.print(
        f"[bold]{robot.name}[/bold], total mass {float(r.mass):g} kg: {status}, "
        f"{int(r.iterations)} iterations, residual {float(r.residual):.3g} "
        f"(force {float(r.force_residual):.3g} N, moment {float(r.moment_residual):.3g} N m)"
    )
    pose = Table(title="equilibrium pose")
    for column in ("", "x", "y", "z"):
        pose.add_column(column, justify="right")
    pose.add_row("position [m]", *(f"{v:.6f}" for v in np.asarray(r.position)))
    pose.add_row("centre of mass [m]", *(f"{v:.6f}" for v in np.asarray(r.com)))
    pose.add_row("Euler a, b, c [rad]", *(f"{v:.3e}" for v in np.asarray(r.euler)))
    console.print(pose)
    table = Table(title="cables")
    for column in ("cable", "L0 [m]", "H [N]", "V [N]", "tension A [N]", "tension B [N]", "strain"):
        table.add_column(column, justify="right")
    for i, name in enumerate(robot.cable_names):
        flag = "" if bool(r.within_limits[i]) else " [yellow](outside limits)[/yellow]"
        table.add_row(
            name + flag,
            f"{r.L0[i]:.6f}",
            f"{r.H[i]:.2f}",
            f"{r.V[i]:.2f}",
            f"{r.tension_A[i]:.2f}",
            f"{r.tension_B[i]:.2f}",
            f"{r.strain[i]:.2e}",
        )
    console.print(table)
