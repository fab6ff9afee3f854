"""``cablesag fk``: where the platform settles for given unstrained cable lengths."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from cablesag.cli._common import (
    HelpFormatter,
    add_json_argument,
    add_mass_argument,
    add_robot_arguments,
    console,
    epilog,
    floats,
    print_json,
    robot_from_args,
    table,
)
from cablesag.pulleys import has_pulleys

_P1_LENGTHS = ("10.261", "9.604", "9.945", "9.870", "10.226", "9.554", "9.984", "9.913")


def register(subparsers: Any) -> None:
    """Add the ``fk`` sub-command to the ``cablesag`` parser."""
    parser = subparsers.add_parser(
        "fk",
        help="forward statics: the equilibrium pose for given cable lengths",
        formatter_class=HelpFormatter,
        description=(
            "Find the pose where the platform is in static equilibrium when its cables, of the "
            "given unstrained lengths, are elastic catenaries; print the pose, the cable forces "
            "and how the solve went."
        ),
        epilog=epilog(
            "The lengths that hold a pose: 'cablesag ik --com X Y Z --model elastic-catenary "
            "--analysis exact'. Lengths of other models give the pose they would really reach.",
            "Over swivel pulleys with vertical axes (e.g. --robot cogiro-pulleys) the lengths "
            "count from the anchors over the pulleys, and the output gives where each cable "
            "leaves its pulley at the equilibrium (--json: exit_points [m], wrap [rad], "
            "L0_free [m]).",
            "Exit status: 0 if the equilibrium was found, 1 if not, 2 on bad input.",
            # Table I's P1 (0, 0, 1) with CoGiRo at 210 kg, in hefty-r2's lengths.
            examples=("cablesag fk --mass 210 --lengths " + " ".join(_P1_LENGTHS),),
        ),
    )
    add_robot_arguments(parser)
    parser.add_argument(
        "--lengths",
        nargs="+",
        type=float,
        required=True,
        metavar="L",
        help="unstrained length of every cable, in cable order [m]",
    )
    add_mass_argument(parser)
    parser.add_argument(
        "--guess-com",
        nargs=3,
        type=float,
        default=None,
        metavar=("X", "Y", "Z"),
        help="initial guess of the centre of mass [m] (default: straight-chord fit)",
    )
    add_json_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve and print; exit code 0 when the equilibrium was found, 1 otherwise."""
    from cablesag.kinematics.forward import forward_statics

    robot = robot_from_args(args)
    result = forward_statics(robot, args.lengths, mass=args.mass, guess_com=args.guess_com)
    if args.json:
        print_json(_as_dict(robot, result))
    else:
        _print_table(robot, result)
    return 0 if bool(result.converged) else 1


def _as_dict(robot: Any, r: Any) -> dict[str, Any]:
    over = (
        {"exit_points": floats(r.exit_points), "wrap": floats(r.wrap), "L0_free": floats(r.L0_free)}
        if has_pulleys(robot)
        else {}
    )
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
        **over,
    }


def _print_table(robot: Any, r: Any) -> None:
    from rich.markup import escape

    out = console()
    status = "[green]converged[/green]" if bool(r.converged) else f"[red]{r.reason}[/red]"
    out.print(
        f"[bold]{robot.name}[/bold], total mass {float(r.mass):g} kg: {status}, "
        f"{int(r.iterations)} iterations, residual {float(r.residual):.3g} "
        f"(force {float(r.force_residual):.3g} N, moment {float(r.moment_residual):.3g} N m)"
    )
    pose = table("equilibrium pose")
    for column in ("", "x", "y", "z"):
        pose.add_column(column, justify="right")
    # Units in brackets are escaped: rich would read "[m]" as markup and drop it.
    pose.add_row(escape("position [m]"), *(f"{v:.6f}" for v in np.asarray(r.position)))
    pose.add_row(escape("centre of mass [m]"), *(f"{v:.6f}" for v in np.asarray(r.com)))
    pose.add_row(escape("Euler a, b, c [rad]"), *(f"{v:.3e}" for v in np.asarray(r.euler)))
    out.print(pose)
    cables = table("cables")
    for column in ("cable", "L0 [m]", "H [N]", "V [N]", "tension A [N]", "tension B [N]", "strain"):
        cables.add_column(escape(column), justify="right")
    for i, name in enumerate(robot.cable_names):
        flag = "" if bool(r.within_limits[i]) else " [yellow](outside limits)[/yellow]"
        cables.add_row(
            escape(name) + flag,
            f"{r.L0[i]:.6f}",
            f"{r.H[i]:.2f}",
            f"{r.V[i]:.2f}",
            f"{r.tension_A[i]:.2f}",
            f"{r.tension_B[i]:.2f}",
            f"{r.strain[i]:.2e}",
        )
    out.print(cables)
    if has_pulleys(robot):
        over = table("over the pulleys: where each cable leaves its pulley")
        for col in ("cable", "exit point x, y, z [m]", "wrap [deg]", "L0_free [m]"):
            over.add_column(escape(col), justify="left" if col == "cable" else "right")
        for i, name in enumerate(robot.cable_names):
            over.add_row(
                escape(name),
                " ".join(f"{v:.6f}" for v in np.asarray(r.exit_points)[i]),
                f"{np.rad2deg(r.wrap[i]):.4f}",
                f"{r.L0_free[i]:.6f}",
            )
        out.print(over)
