"""``cablesag workspace``: the wrench-feasible workspace on a grid, with validity maps."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from cablesag.cli._common import (
    HelpFormatter,
    add_euler_arguments,
    add_json_argument,
    add_mass_argument,
    add_robot_arguments,
    dumps_json,
    epilog,
    euler_from_args,
    print_json,
    robot_from_args,
    run_folder,
)

#: Every file the command may write into --out.
OUTPUTS = (
    "workspace.npz",
    "workspace.csv",
    "workspace_slices.png",
    "workspace_3d.png",
    "summary.json",
    "summary.md",
)
# Rows of the CSV formatted at once (the grid's points are built chunk by chunk).
_CSV_ROWS = 65536

_EPILOG = epilog(
    "Regions: massless WFW (massless cables, bounds on tensions), simplified WFW (eq. 23, "
    "bounds on H) and its valid part (H >= w x_b / nu_min per cable, eq. 25, and with "
    "--eta-max the larger end tension below eta_max EA). Positions are those of the "
    "platform's centre of mass.",
    "Outputs in --out: workspace.npz or workspace.csv (the grid with masks and margins), "
    "workspace_slices.png, workspace_3d.png, summary.json and summary.md, each written under "
    "a temporary name and renamed when complete, and manifest.json (the command, its inputs, "
    'every file with its size and SHA-256, "complete": true once all are written). A rerun '
    "into the folder removes the earlier run's files before it writes.",
    "With --scheduler ADDRESS the scheduler must complete its Dask handshake within 20 s, "
    "else the command stops saying so; workers lost during the sweep are replaced by the "
    "others (same results), and a sweep left without any worker stops with an error.",
    "Exit status: 0 on success, 1 if writing failed or the Dask cluster failed, 2 on bad "
    "input (including a grid too large for the memory, an --out that is a file or cannot be "
    "written, or an address where no Dask scheduler answers), 130 when interrupted.",
    examples=(
        "cablesag workspace --mass 210 --step 0.5 --out cogiro-210kg",
        "cablesag workspace --z 0.5 1 2 --step 0.2 --eta-max 0.004 --format csv",
        "cablesag workspace --robot fast --step 10 --scheduler local --no-plots",
    ),
)


def register(subparsers: Any) -> None:
    """Add the ``workspace`` sub-command to the ``cablesag`` parser."""
    p = subparsers.add_parser(
        "workspace",
        help="wrench-feasible workspace on a grid, with validity maps",
        formatter_class=HelpFormatter,
        description=(
            "Sweep a grid of centre-of-mass positions and map the massless and simplified "
            "wrench-feasible workspaces and the part of the latter where the simplified "
            "cable model is valid (Sec. IV of Nguyen et al. 2013). Runs in process on every "
            "core, or on a Dask cluster with --scheduler."
        ),
        epilog=_EPILOG,
    )
    add_robot_arguments(p)
    add_mass_argument(p)
    p.add_argument(
        "--bounds",
        nargs=6,
        type=float,
        metavar=("XMIN", "YMIN", "ZMIN", "XMAX", "YMAX", "ZMAX"),
        help="box of the grid [m] (default: the robot's workspace box)",
    )
    for axis in "xyz":
        p.add_argument(
            f"--{axis}-range",
            nargs=2,
            type=float,
            metavar=("MIN", "MAX"),
            help=f"range of {axis} [m], overriding that axis of --bounds",
        )
    p.add_argument(
        "--step",
        nargs="+",
        type=float,
        default=[0.25],
        metavar="M",
        help="grid step [m]: one value, or one per axis x y z (default: 0.25)",
    )
    p.add_argument(
        "--z",
        nargs="+",
        type=float,
        default=None,
        metavar="Z",
        help="heights of top-view slices [m]: the grid is made of these slices only",
    )
    add_euler_arguments(
        p,
        help="platform orientation, intrinsic X-Y-Z Euler angles [rad, or deg with --degrees] "
        "(default: 0 0 0)",
    )
    p.add_argument(
        "--nu-min",
        type=float,
        default=0.02,
        metavar="NU",
        help="validity limit nu = w x_b / H <= NU (eq. 21, 25) (default: 0.02)",
    )
    p.add_argument(
        "--eta-max",
        type=float,
        default=None,
        metavar="ETA",
        help="validity limit eta = tension / EA <= ETA (eq. 36) (default: none)",
    )
    p.add_argument(
        "--wrench-box",
        nargs=12,
        type=float,
        default=None,
        metavar="W",
        help="extra wrenches to withstand: lower FX FY FZ MX MY MZ then upper [N, N m], "
        "moments about the platform origin (checked at the box vertices)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("cablesag-workspace"),
        metavar="DIR",
        help="folder for the results (default: ./cablesag-workspace/)",
    )
    p.add_argument(
        "--format", choices=("npz", "csv"), default="npz", help="grid file format (default: npz)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on Dask: a scheduler address (tcp://host:8786; it must answer within 20 s) "
        "or 'local' for a LocalCluster",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="threads when run in process (default: one per core)",
    )
    p.add_argument("--no-plots", action="store_true", help="skip the PNG maps")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_json_argument(p, help="print the summary as JSON instead of Markdown")
    p.set_defaults(func=run)


def _grid(args: argparse.Namespace, robot: Any) -> Any:
    from cablesag.workspace import make_grid

    if args.bounds is not None:
        box = np.array(args.bounds, dtype=np.float64).reshape(2, 3)
    elif robot.bounds is not None:
        box = np.array(robot.bounds, dtype=np.float64)
    else:  # pragma: no cover - robots always carry a box
        raise ValueError("--bounds is needed: the robot has no workspace box")
    for k, axis in enumerate("xyz"):
        value = getattr(args, f"{axis}_range")
        if value is not None:
            box[:, k] = value
    if len(args.step) not in (1, 3):
        raise ValueError(f"--step takes one value or three (x y z) [m], got {args.step}")
    return make_grid(box, args.step if len(args.step) == 3 else args.step[0], z=args.z)


def run(args: argparse.Namespace) -> int:
    """Sweep the workspace for parsed arguments; returns the exit status."""
    from cablesag.output import check_folder
    from cablesag.workspace import compute_workspace

    robot = robot_from_args(args)
    grid = _grid(args, robot)
    euler = euler_from_args(args)
    box = None if args.wrench_box is None else np.reshape(args.wrench_box, (2, 6))
    check_folder(args.out)  # before the sweep, which may take long
    if args.scheduler is not None:
        _quiet_dask()
    result = compute_workspace(
        robot,
        grid,
        euler=euler,
        mass=args.mass,
        nu_min=args.nu_min,
        eta_max=args.eta_max,
        wrench_box=box,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=not args.no_progress,
    )
    summary = result.summary()
    if args.z is not None:
        summary.pop("volume_m3", None)  # chosen slices: areas per height, not a volume
    summary["grid"] = {"shape": list(grid.shape), "bounds": _box(grid)}
    with run_folder(args, args.out, may_write=OUTPUTS) as out:
        write_grid(result, out, f"workspace.{args.format}")
        if not args.no_plots:
            from cablesag.plotting.workspace import plot_regions_3d, plot_slices

            with out.file("workspace_slices.png") as tmp:
                plot_slices(result, tmp, anchors=robot.anchors)
            if grid.z.size > 1:
                with out.file("workspace_3d.png") as tmp:
                    plot_regions_3d(result, tmp, anchors=robot.anchors)
        out.write_text("summary.json", dumps_json(summary) + "\n")
        out.write_text("summary.md", summary_markdown(summary))
    if args.json:
        print_json(summary)
    else:
        print(summary_markdown(summary), end="")
        print("\nWrote " + ", ".join(str(f) for f in out.files) + " and manifest.json")
    return 0


def _quiet_dask() -> None:
    """Keep distributed's own log (tracebacks of its reconnections) off the terminal: a
    failing cluster is reported in one line by the sweep."""
    import logging

    try:
        import distributed  # noqa: F401  (configures its loggers on import)
    except ImportError:
        return  # the sweep says how to install it
    for handler in logging.getLogger("distributed").handlers:
        handler.setLevel(logging.CRITICAL)


def _box(grid: Any) -> list[list[float]]:
    return [
        [float(grid.x[0]), float(grid.y[0]), float(grid.z[0])],
        [float(grid.x[-1]), float(grid.y[-1]), float(grid.z[-1])],
    ]


def write_grid(result: Any, out: Any, name: str) -> Path:
    """Write the swept points with masks and margins into a run folder: NPZ (axes and arrays)
    or CSV (one row per point, written a block of rows at a time)."""
    regions = ("massless", "simplified", "valid")
    if name.endswith(".npz"):
        arrays: dict[str, Any] = {
            "x": result.grid.x,
            "y": result.grid.y,
            "z": result.grid.z,
            "shape": np.array(result.grid.shape),
        }
        for r in regions:
            arrays[r] = result.mask_grid(r)
            if result.margins:
                arrays[f"margin_{r}"] = result.margins[r].reshape(result.grid.shape)
        with out.file(name) as tmp:
            np.savez_compressed(tmp, **arrays)
        return Path(out.path / name)
    header = ["x", "y", "z", *regions]
    fmt = ["%.6g"] * 3 + ["%d"] * 3
    if result.margins:
        header += [f"margin_{r}" for r in regions]
        fmt += ["%.6g"] * 3
    with out.open(name, newline="") as fh:
        fh.write(",".join(header) + "\n")
        for start in range(0, result.size, _CSV_ROWS):
            stop = min(start + _CSV_ROWS, result.size)
            cols = [result.grid.chunk(start, stop).T]
            cols += [result.mask(r)[start:stop].astype(int) for r in regions]
            if result.margins:
                cols += [result.margins[r][start:stop] for r in regions]
            np.savetxt(fh, np.column_stack([*cols[0], *cols[1:]]), delimiter=",", fmt=fmt)
    return Path(out.path / name)


def summary_markdown(summary: dict[str, Any]) -> str:
    """A short Markdown summary of a workspace sweep."""
    limits = []
    if summary.get("nu_min") is not None:
        limits.append(f"nu_min = {summary['nu_min']:g}")
    if summary.get("eta_max") is not None:
        limits.append(f"eta_max = {summary['eta_max']:g}")
    names = {
        "massless": "massless WFW",
        "simplified": "simplified WFW",
        "valid": "simplified WFW, valid",
    }
    volume = summary.get("volume_m3")
    lines = [
        f"# Wrench-feasible workspace of {summary['robot']}",
        "",
        f"{summary['points']} grid points (centre of mass), total mass {summary['mass_kg']:g} kg, "
        f"{summary['orientations']} orientation(s), {summary['wrenches']} required wrench(es); "
        f"validity: {', '.join(limits) or 'none'}.",
        "",
        "| region | points |" + (" volume [m^3] |" if volume else ""),
        "|---|---|" + ("---|" if volume else ""),
    ]
    for r, label in names.items():
        lines.append(
            f"| {label} | {summary['count'][r]} |" + (f" {volume[r]:.2f} |" if volume else "")
        )
    areas = summary.get("area_m2")
    if areas and len(summary.get("z_m", [])) <= 12:
        lines += [
            "",
            "| z [m] | " + " | ".join(f"{names[r]} [m^2]" for r in names) + " |",
            "|---|" + "---|" * len(names),
        ]
        for k, z in enumerate(summary["z_m"]):
            lines.append(f"| {z:g} | " + " | ".join(f"{areas[r][k]:.2f}" for r in names) + " |")
    lines += [
        "",
        f"Valid share of the simplified WFW: {100 * summary['valid_share_of_simplified']:.1f} %. "
        f"Points in the simplified WFW only: {summary['count_simplified_only']}; "
        f"in the massless WFW only: {summary['count_massless_only']}.",
        "",
    ]
    lines += [f"Note: {note}.\n" for note in summary.get("notes", [])]
    return "\n".join(lines)
