"""``cablesag reproduce``: run all the paper's studies and write tables, figures and a report."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from cablesag.cli._common import (
    HelpFormatter,
    add_robot_arguments,
    epilog,
    robot_from_args,
    run_folder,
)


def register(subparsers: Any) -> None:
    """Add the ``reproduce`` sub-command to the ``cablesag`` parser."""
    p = subparsers.add_parser(
        "reproduce",
        help="run the paper's studies: CSV tables, figures and a report",
        formatter_class=HelpFormatter,
        description=(
            "Run the studies of Nguyen et al. (IROS 2013) on a robot: the trajectory study "
            "(Fig. 3), the payload study (Fig. 4), the static poses (Table I) and the "
            "wrench-feasible workspace with the simplified model's validity (Sec. IV). Writes "
            "trajectory.csv, payload.csv, poses.csv, their figures, the workspace outputs and "
            "report.md, which sets what the paper claims beside what the numbers show."
        ),
        epilog=epilog(
            "Every file is written under a temporary name and renamed when complete; "
            "manifest.json, written first and completed last, lists the command, its inputs "
            'and every file with its size and SHA-256, and says "complete": true only '
            "when the run finished. A rerun into the folder first marks the manifest "
            "incomplete and removes the earlier run's files.",
            "Exit status: 0 on success, 1 if writing failed (a full disk), 2 on bad input "
            "(including an --out that is a file or cannot be written), 130 when interrupted "
            "(Ctrl-C: the manifest then says the run is incomplete).",
            examples=(
                "cablesag reproduce --out results",
                "cablesag reproduce --robot fast --quick --no-workspace",
            ),
        ),
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("cablesag-results"),
        metavar="DIR",
        help="folder for the results (default: ./cablesag-results/)",
    )
    add_robot_arguments(p)
    p.add_argument(
        "--quick", action="store_true", help="few samples per study (a few seconds; for tests)"
    )
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--no-workspace", action="store_true", help="skip the workspace study")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the studies for parsed arguments; returns the exit status."""
    from cablesag.studies.reproduce import OUTPUTS, reproduce

    robot = robot_from_args(args)
    start = time.perf_counter()
    kwargs = {
        "quick": args.quick,
        "plots": not args.no_plots,
        "workspace": not args.no_workspace,
    }
    with run_folder(args, args.out, may_write=OUTPUTS) as folder:
        if args.no_progress:
            result = reproduce(robot, folder, **kwargs)
        else:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
            )

            with Progress(
                TextColumn("{task.description:<24}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                transient=False,
            ) as bar:
                result = reproduce(robot, folder, progress=bar, **kwargs)
    elapsed = time.perf_counter() - start
    failures = sum(len(t.failures) for t in result.tables.values())
    print(
        f"{robot.name}: {len(folder.files)} files and manifest.json in {args.out} ({elapsed:.1f} s)"
    )
    for name, table in result.tables.items():
        print(f"  {name}.csv: {len(table)} rows, {len(table.models)} models")
    if failures:
        print(f"  {failures} samples left out (see report.md)", file=sys.stderr)
    print(f"  report: {Path(args.out) / 'report.md'}")
    return 0
