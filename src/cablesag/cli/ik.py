"""``cablesag ik``: unstrained cable lengths and cable forces for one pose, per cable model."""

from __future__ import annotations

import argparse
import warnings
from typing import Any

import numpy as np

from cablesag.cli._common import (
    HelpFormatter,
    add_json_argument,
    add_mass_argument,
    add_pose_arguments,
    add_robot_arguments,
    console,
    epilog,
    euler_from_args,
    floats,
    print_json,
    robot_from_args,
    table,
)
from cablesag.statics.analysis import ANALYSES, BOUNDS, METHODS

_EPILOG = epilog(
    "Which analysis feeds which model: with --analysis simplified, massless and elastic use "
    "the massless tension distribution and the other models the simplified one (the paper's "
    "Sec. VI); with massless or exact, every model uses that analysis' H.",
    "Tension limits: with --bounds H (eq. 24, the paper's choice and the default) the limits "
    "bound the horizontal component H, so an end tension sqrt(H^2 + V^2) may pass "
    "tension_max at a feasible pose; --bounds tension_B bounds the tension at B instead. "
    "Either way 'within limits' (within_limits in --json) says whether both end tensions of "
    "every cable are within the robot's limits.",
    "Over swivel pulleys (e.g. --robot cogiro-pulleys) each model's cable leaves its pulley "
    "where its own tangent is the pulley's: L0 counts from the anchor (the arc plus the free "
    "span L0_free), and the output gives each model's exit points and wrap angles (--json: "
    "exit_points [m], wrap [rad], L0_free [m]).",
    "Exit status: 0 if every model shown has a valid answer at the pose, 1 if one has not "
    "(its analysis found no forces within the bounds, or its inverse failed: the output says "
    "which and why), 2 on bad input.",
    examples=(
        "cablesag ik --com 0 0 1 --mass 210",
        "cablesag ik --com 2 1 1 --euler 0 0 5 --degrees --model hefty-r2 --analysis exact",
        "cablesag ik --robot fast --position 0 0 150 --model elastic-catenary --json",
        "cablesag ik --robot cogiro-pulleys --com 0 0 1 --mass 210 --model hefty-r2",
    ),
)


def register(subparsers: Any) -> None:
    """Add the ``ik`` sub-command to the ``cablesag`` parser."""
    p = subparsers.add_parser(
        "ik",
        help="inverse kinematics: cable lengths and forces at a pose",
        formatter_class=HelpFormatter,
        description=(
            "Tension distribution and inverse kinematics at one pose: the unstrained length "
            "L0, the horizontal and vertical tension components H and V and the end tensions "
            "of every cable, for one cable model or all of them, with the validity indicators "
            "nu_max (eq. 35) and eta_max (eq. 36)."
        ),
        epilog=_EPILOG,
    )
    add_robot_arguments(p)
    add_pose_arguments(p, required=True)
    add_mass_argument(p)
    p.add_argument(
        "--model",
        default="all",
        metavar="NAME|all",
        help="cable model name, or all (default: all)",
    )
    p.add_argument(
        "--analysis",
        default="simplified",
        metavar="|".join(ANALYSES),
        help="static analysis (default: simplified)",
    )
    p.add_argument(
        "--method",
        default=None,
        metavar="|".join(METHODS),
        help="tension distribution method (default: polygon for m = n + 2 cables, else qp)",
    )
    p.add_argument(
        "--bounds",
        default="H",
        metavar="|".join(BOUNDS),
        help="quantity the tension limits bound in the simplified and exact analyses: H "
        "(eq. 24, the default; end tensions may then pass the limits) or tension_B",
    )
    p.add_argument(
        "--nu-warn",
        type=float,
        default=None,
        metavar="NU",
        help="warn when nu_max passes this (default: the library's)",
    )
    p.add_argument(
        "--eta-warn",
        type=float,
        default=None,
        metavar="ETA",
        help="warn when eta_max passes this (default: the library's)",
    )
    add_json_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``cablesag ik``; returns the exit status."""
    from cablesag.geometry import com_from_position
    from cablesag.kinematics import inverse
    from cablesag.pulleys import has_pulleys

    robot = robot_from_args(args)
    method = args.method
    if method is None:
        method = "polygon" if robot.m == robot.dof + 2 else "qp"
    euler = euler_from_args(args)
    options: dict[str, Any] = {}
    if args.nu_warn is not None:
        options["nu_warn"] = args.nu_warn
    if args.eta_warn is not None:
        options["eta_warn"] = args.eta_warn
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", inverse.CableModelValidityWarning)
        out = inverse.inverse_kinematics(
            robot,
            com=args.com,
            position=args.position,
            euler=euler,
            mass=args.mass,
            model=args.model,
            analysis=args.analysis,
            method=method,
            bounds=args.bounds,
            **options,
        )
    notes = [str(w.message) for w in caught if issubclass(w.category, Warning)]
    results = dict(out) if isinstance(out, inverse.InverseKinematicsSet) else {out.model: out}
    first = next(iter(results.values()))
    statics = first.statics
    mass = robot.mass if args.mass is None else args.mass
    valid = {name: r for name, r in results.items() if bool(r.feasible)}
    feasible = len(valid) == len(results)
    notes += [note for note in [_limits_note(robot, valid, args.bounds)] if note]
    position = np.asarray(statics.position)
    com = com_from_position(robot, position, euler)
    over_pulleys = has_pulleys(robot)
    summary = {
        "robot": robot.name,
        "analysis": args.analysis,
        "method": method,
        "bounds": args.bounds,
        "mass": float(mass),
        "position": floats(position),
        "com": floats(com),
        "euler": floats(euler),
        "feasible": feasible,
        "reason": _reasons(results),
        "within_limits": bool(valid) and all(bool(r.within_limits) for r in valid.values()),
        # The worst case over the models with an answer.
        "nu_max": floats(max(float(r.nu_max) for r in valid.values())) if valid else None,
        "eta_max": floats(max(float(r.eta_max) for r in valid.values())) if valid else None,
        "models": {
            name: {
                "analysis": r.analysis,
                "feasible": bool(r.feasible),
                "reason": str(r.reason),
                "within_limits": bool(r.within_limits),
                "L0": floats(r.L0),
                "H": floats(r.H),
                "V": floats(r.V),
                "tension_B": floats(r.tension_B),
                "tension_A": floats(r.tension_A),
                "nu_max": floats(r.nu_max),
                "eta_max": floats(r.eta_max),
                **(
                    {
                        "exit_points": floats(r.exit_points),
                        "wrap": floats(r.wrap),
                        "L0_free": floats(r.L0_free),
                    }
                    if over_pulleys
                    else {}
                ),
            }
            for name, r in results.items()
        },
        "warnings": notes,
    }
    if args.json:
        print_json(summary)
    else:
        _print_tables(robot, summary, results)
    return 0 if feasible else 1


def _reasons(results: dict[str, Any]) -> str:
    """Why the models without an answer have none, models of the same reason together."""
    groups: dict[str, list[str]] = {}
    for name, r in results.items():
        if not bool(r.feasible):
            groups.setdefault(str(r.reason) or "no valid answer", []).append(name)
    return "; ".join(f"{', '.join(names)}: {why}" for why, names in groups.items())


def _limits_note(robot: Any, valid: dict[str, Any], bounds: str) -> str:
    """A warning when an end tension of a feasible model passes the robot's limits ("" if
    none): the worst cable of each such model, models of the same finding together."""
    groups: dict[str, list[str]] = {}
    for name, r in valid.items():
        if bool(r.within_limits):
            continue
        ends = (np.asarray(r.tension_A), np.asarray(r.tension_B))
        excess = np.stack(
            [*(t - robot.tension_max for t in ends), *(robot.tension_min - t for t in ends)]
        )
        k, i = np.unravel_index(int(np.argmax(excess)), excess.shape)
        limit = (
            f"above tension_max = {robot.tension_max[i]:g} N"
            if k < 2
            else f"below tension_min = {robot.tension_min[i]:g} N"
        )
        end = ("tension_A", "tension_B")[k % 2]
        finding = f"{end} of {robot.cable_names[i]} is {ends[k % 2][i]:.5g} N, {limit}"
        groups.setdefault(finding, []).append(name)
    if not groups:
        return ""
    why = "--bounds H bounds H (eq. 24)" if bounds == "H" else "--bounds tension_B bounds B's"
    listed = "; ".join(f"{finding} ({', '.join(names)})" for finding, names in groups.items())
    return f"an end tension passes the tension limits at this feasible pose ({why}): {listed}"


def _print_pulleys(out: Any, robot: Any, results: dict[str, Any]) -> None:
    """Where each model's cables leave their pulleys: one table per model shown."""
    from rich.markup import escape

    for name, r in results.items():
        over = table(escape(f"{name} over the pulleys: where each cable leaves its pulley"))
        for col in ("cable", "exit point x, y, z [m]", "wrap [deg]", "L0_free [m]"):
            over.add_column(
                escape(col), justify="left" if col == "cable" else "right", no_wrap=True
            )
        for i, cable in enumerate(robot.cable_names):
            over.add_row(
                escape(cable),
                " ".join(f"{v:.6f}" for v in r.exit_points[i]),
                f"{np.rad2deg(r.wrap[i]):.4f}",
                f"{r.L0_free[i]:.6f}",
            )
        out.print(over)


def _print_tables(robot: Any, summary: dict[str, Any], results: dict[str, Any]) -> None:
    from rich.markup import escape

    from cablesag.pulleys import has_pulleys

    out = console()
    pose = ", ".join(f"{v:.4f}" for v in summary["com"])
    out.print(
        f"[bold]{robot.name}[/bold]  centre of mass ({pose}) m, mass {summary['mass']:g} kg, "
        f"analysis {summary['analysis']}, method {summary['method']}"
    )
    if not summary["feasible"]:
        out.print(f"[bold red]no valid answer[/bold red] for {escape(summary['reason'])}")
    results = {name: r for name, r in results.items() if bool(r.feasible)}
    if not results:
        return
    names = list(results)
    ref = "elastic-catenary" if "elastic-catenary" in results else names[0]
    others = [n for n in names if n != ref]
    title = f"unstrained lengths L0: {ref} [m]"
    if has_pulleys(robot):
        title = f"unstrained lengths L0 from the anchors, over the pulleys: {ref} [m]"
    if others:
        title += ", the others' difference [mm]"
    lengths = table(escape(title))
    lengths.add_column("cable")
    lengths.add_column(ref, justify="right")
    for name in others:
        lengths.add_column(name, justify="right")
    base = results[ref].L0
    for i, cable in enumerate(robot.cable_names):
        diffs = (f"{1e3 * (results[n].L0[i] - base[i]):+.3f}" for n in others)
        lengths.add_row(escape(cable), f"{base[i]:.6f}", *diffs)
    lengths.add_row("nu_max", *(f"{float(results[n].nu_max):.4g}" for n in [ref, *others]))
    lengths.add_row("eta_max", *(f"{float(results[n].eta_max):.4g}" for n in [ref, *others]))
    lengths.add_row(
        "within limits",
        *("yes" if bool(results[n].within_limits) else "[red]no[/red]" for n in [ref, *others]),
    )
    out.print(lengths)
    # One force table per analysis, from its reference model (the elastic catenary, if shown).
    groups: dict[str, list[str]] = {}
    for name in names:
        groups.setdefault(results[name].analysis, []).append(name)
    for analysis, members in groups.items():
        name = "elastic-catenary" if "elastic-catenary" in members else members[0]
        r = results[name]
        forces = table(escape(f"{name} forces [N] (H from the {analysis} analysis)"))
        for col in ("cable", "H", "V", "tension_B", "tension_A"):
            forces.add_column(col, justify="left" if col == "cable" else "right")
        inside = robot.within_limits(r.tension_A, r.tension_B)
        for i, cable in enumerate(robot.cable_names):
            flag = "" if inside[i] else " [yellow](outside limits)[/yellow]"
            forces.add_row(
                escape(cable) + flag,
                *(f"{getattr(r, q)[i]:.3f}" for q in ("H", "V", "tension_B", "tension_A")),
            )
        out.print(forces)
    if has_pulleys(robot):
        _print_pulleys(out, robot, results)
    for note in summary["warnings"]:
        out.print(f"[yellow]warning[/yellow]: {escape(note)}")
