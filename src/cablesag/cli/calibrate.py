"""``cablesag calibrate``: identify robot parameters from a file of measured poses."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from cablesag.cli._common import (
    HelpFormatter,
    add_json_argument,
    add_robot_arguments,
    console,
    epilog,
    print_json,
    robot_from_args,
    table,
)


def register(subparsers: Any) -> None:
    """Add the ``calibrate`` sub-command to the ``cablesag`` parser."""
    from cablesag.calibration import LOSSES, PARAMETER_NAMES

    parser = subparsers.add_parser(
        "calibrate",
        help="identify EA, mass, geometry from measured poses",
        formatter_class=HelpFormatter,
        description=(
            "Find the robot parameters that make forward statics (elastic-catenary cables) "
            "reproduce measured centres of mass, by robust nonlinear least squares; print the "
            "parameters with their standard errors, the residuals of every measurement, the "
            "outliers and what the data cannot separate, and write the calibrated robot."
        ),
        epilog=epilog(
            "The measurement file is a CSV with one row per measured state: the commanded "
            "lengths L0_1..L0_m, or the commanded centre of mass com_x, com_y, com_z with the "
            "model whose lengths were commanded; mass; measured_x, measured_y, measured_z; "
            "optional pose label and orientation (docs/calibration.md).",
            f"Parameters: {', '.join(PARAMETER_NAMES)}; subsets as anchors[0,3].z, "
            "length_offset[2], com_offset.z.",
            "Exit status: 0 if the calibration converged, 1 if not, 2 on bad input.",
            examples=(
                "cablesag calibrate --measurements table1.csv --params EA --out calibrated.toml",
                "cablesag calibrate --robot my.toml --measurements m.csv "
                "--params 'EA,anchors[0,1].z' --loss cauchy --scale 0.005",
            ),
        ),
    )
    add_robot_arguments(parser)
    parser.add_argument(
        "--measurements", required=True, metavar="FILE", help="measurement CSV file"
    )
    parser.add_argument(
        "--params",
        default="EA",
        metavar="P1,P2",
        help="parameters to identify, separated by commas (default: EA)",
    )
    parser.add_argument(
        "--loss",
        default="soft_l1",
        choices=LOSSES,
        help="loss of the least squares; linear is plain least squares (default: soft_l1)",
    )
    parser.add_argument(
        "--scale",
        type=float,
        default=0.01,
        metavar="M",
        help="residual size where a robust loss starts to discount [m] (default: 0.01)",
    )
    parser.add_argument(
        "--outlier-threshold",
        type=float,
        default=5.0,
        metavar="K",
        help="outlier: a residual component beyond K robust standard deviations (default: 5)",
    )
    parser.add_argument(
        "--no-cross-validation",
        action="store_true",
        help="skip the leave-one-pose-out cross-validation (one refit per pose label)",
    )
    parser.add_argument(
        "--out", default=None, metavar="FILE.toml", help="write the calibrated robot here"
    )
    add_json_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Calibrate, print and write; exit code 0 when the calibration converged, 1 otherwise."""
    from cablesag.calibration import (
        CalibrationWarning,
        calibrate,
        read_measurements,
        split_parameter_list,
    )
    from cablesag.robot import save_robot

    out = None
    if args.out is not None:
        out = Path(args.out)
        if out.suffix.lower() != ".toml":
            raise ValueError(f"--out must be a .toml file, got {args.out!r}")
        if not out.parent.is_dir():
            raise ValueError(f"--out: folder {str(out.parent)!r} does not exist")
    robot = robot_from_args(args)
    meas = read_measurements(args.measurements, robot)
    params = split_parameter_list(args.params)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", CalibrationWarning)
        res = calibrate(
            robot,
            **meas.arguments(),
            params=params,
            loss=args.loss,
            scale=args.scale,
            outlier_threshold=args.outlier_threshold,
            cross_validate=not args.no_cross_validation,
        )
    notes = [str(w.message) for w in caught if issubclass(w.category, CalibrationWarning)]
    if out is not None:
        note = f"Measurements: {meas.source} ({len(meas)} states, {res.loss} loss)."
        save_robot(res.robot.replace(description=f"{res.robot.description}\n{note}"), out)
    if args.json:
        print_json(_as_dict(robot, meas, res, out, notes))
    else:
        _print(robot, meas, res, out, notes)
    return 0 if res.success else 1


def _as_dict(robot: Any, meas: Any, res: Any, out: Path | None, notes: list[str]) -> dict:
    return {
        "robot": robot.name,
        "measurements": meas.source,
        "success": res.success,
        "message": res.message,
        "loss": res.loss,
        "scale": res.scale,
        "parameters": [
            {"name": label, "value": v, "std": s, "unit": unit, "start": float(start)}
            for (label, v, s, unit), start in zip(res.parameter_rows(), res.start, strict=True)
        ],
        "correlation": res.correlation,
        "singular_values": res.singular_values,
        "inseparable": list(res.inseparable),
        "rms_before": res.rms_before,
        "rms": res.rms,
        "cv_rms": res.cv_rms,
        "sigma": res.sigma,
        "outlier_limit": res.outlier_limit,
        "rows": [
            {
                "pose": str(meas.labels[i]),
                "line": int(meas.lines[i]),
                "residual_before": res.residuals_before[i],
                "residual": res.residuals[i],
                "cv_residual": None if res.cv_residuals is None else res.cv_residuals[i],
                "outlier": bool(res.outliers[i]),
            }
            for i in range(len(meas))
        ],
        "warnings": notes,
        "out": None if out is None else str(out),
    }


def _mm(v: float) -> str:
    return f"{1e3 * v:.1f}"


def _print(robot: Any, meas: Any, res: Any, out: Path | None, notes: list[str]) -> None:
    from rich.markup import escape

    con = console()
    status = "[green]converged[/green]" if res.success else "[red]not converged[/red]"
    con.print(
        f"[bold]{escape(robot.name)}[/bold] calibrated on {len(meas)} measurements of "
        f"{escape(meas.source)} ({res.loss} loss, scale {res.scale:g} m): {status}, "
        f"{res.nfev} forward-statics evaluations"
    )
    params = table("identified parameters (standard errors: Huber's estimate, docs/calibration.md)")
    for column in ("parameter", "start", "value", "std error", "unit"):
        params.add_column(column, justify="right")
    for (label, v, s, unit), start in zip(res.parameter_rows(), res.start, strict=True):
        params.add_row(escape(label), f"{start:.6g}", f"{v:.6g}", f"{s:.2g}", escape(f"[{unit}]"))
    con.print(params)
    rows = table(escape("residuals: predicted minus measured centre of mass [mm]"))
    columns = ["pose", "line", "before x", "y", "z", "after x", "y", "z", "|after|"]
    if res.cv_residuals is not None:
        columns.append("|left out|")
    columns.append("")
    for column in columns:
        rows.add_column(escape(column), justify="right")
    for i in range(len(meas)):
        cells = [escape(str(meas.labels[i])), str(int(meas.lines[i]))]
        cells += [_mm(v) for v in res.residuals_before[i]]
        cells += [_mm(v) for v in res.residuals[i]]
        cells.append(_mm(float(np.linalg.norm(res.residuals[i]))))
        if res.cv_residuals is not None:
            cells.append(_mm(float(np.linalg.norm(res.cv_residuals[i]))))
        cells.append("[red]outlier[/red]" if res.outliers[i] else "")
        rows.add_row(*cells)
    con.print(rows)
    fit = f"RMS error (outliers excluded): {_mm(res.rms_before)} mm before, {_mm(res.rms)} mm after"
    if res.cv_rms is not None:
        fit += f", {_mm(res.cv_rms)} mm predicting each pose left out"
    con.print(fit)
    bad = np.flatnonzero(res.outliers)
    if bad.size:
        con.print(
            f"[red]outliers[/red] (a residual component beyond {res.outlier_limit * 1e3:.1f} mm "
            f"= {res.outlier_limit / max(res.robust_sigma, 1e-300):.3g} x the robust standard "
            f"deviation {_mm(res.robust_sigma)} mm): "
            + ", ".join(escape(meas.describe(int(i))) for i in bad)
        )
    else:
        con.print(f"no outliers (limit {res.outlier_limit * 1e3:.1f} mm)")
    for note in notes:
        con.print(f"[yellow]warning:[/yellow] {escape(note)}")
    if out is not None:
        con.print(f"calibrated robot written to {escape(str(out))}")
