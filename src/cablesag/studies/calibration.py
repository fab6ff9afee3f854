"""The calibration study: the cable stiffness identified from the measured Table I poses.

Six of the twelve poses of the paper's Table I were measured on CoGiRo with a laser tracker
after commanding the massless and the hefty-r1 lengths (``data/cogiro-table1-odd-poses.csv``,
shipped with the package). The study calibrates one EA for all cables on them (robust loss,
the defaults of :func:`cablesag.calibrate`), reports E = EA / A0 with its standard error
against the range of the data sheet, the residuals before and after, the outliers and what
explains them, the leave-one-pose-out prediction error, and what the identified EA changes
in the paper's simulated comparisons (dX per model at the twelve poses). Two more fits show
what the data cannot tell: EA with the moving mass, and EA with per-cable length offsets.
"""

from __future__ import annotations

import csv
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import IO, Any

import numpy as np

from cablesag.calibration import (
    CalibrationResult,
    CalibrationWarning,
    Measurements,
    calibrate,
    read_measurements,
)
from cablesag.output import RunFolder, open_run
from cablesag.studies.common import PAPER_MODELS, StudyTable
from cablesag.studies.poses import run_poses_study

__all__ = [
    "COGIRO_CABLE_AREA",
    "DATA_SHEET_E",
    "CalibrationStudy",
    "run_calibration_study",
    "table1_measurements_file",
]

#: Metallic area of CoGiRo's cables [m^2] (data sheet; the paper's A0).
COGIRO_CABLE_AREA = 8.2051e-6
#: The range of Young's moduli the data sheet says have been used for these cables [Pa].
DATA_SHEET_E = (17e9, 120e9)
_AXES = "xyz"


def table1_measurements_file() -> Path:
    """The measured Table I poses shipped with cablesag (CSV, docs/calibration.md)."""
    return Path(str(resources.files("cablesag.studies") / "data" / "cogiro-table1-odd-poses.csv"))


@dataclass
class CalibrationStudy:
    """What :func:`run_calibration_study` computed and wrote.

    Attributes
    ----------
    measurements : Measurements
        The measured states.
    result : CalibrationResult
        EA alone (the study's answer).
    with_mass, with_offsets : CalibrationResult
        EA with the moving mass, EA with per-cable length offsets (what cannot be told).
    E, E_std : float
        Young's modulus EA / A0 and its standard error [Pa].
    poses_nominal, poses_calibrated : StudyTable
        The simulated Table I study with the nominal and the identified EA.
    explained : dict of int -> str
        For each outlier, the single sign flip of a measured coordinate that brings it within
        the outlier limit, if there is one (e.g. "the sign of y").
    files : list of Path
        The files written.
    markdown : str
        The report's section.
    """

    measurements: Measurements
    result: CalibrationResult
    with_mass: CalibrationResult
    with_offsets: CalibrationResult
    E: float
    E_std: float
    poses_nominal: StudyTable
    poses_calibrated: StudyTable
    explained: dict[int, str] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    markdown: str = ""


FILES = ("calibration.csv", "calibration_models.csv", "calibration.png", "calibration.md")


def run_calibration_study(
    robot: Any,
    out_dir: str | Path | RunFolder,
    *,
    measurements: str | Path | None = None,
    plots: bool = True,
    poses_nominal: StudyTable | None = None,
) -> CalibrationStudy:
    """Calibrate EA on the measured Table I poses and write ``calibration.csv``,
    ``calibration_models.csv``, ``calibration.png`` and ``calibration.md``.

    Parameters
    ----------
    robot : Robot
        The nominal robot (the built-in CoGiRo for the shipped measurements).
    out_dir : str, Path or RunFolder
        Folder for the outputs (created, with its manifest), or the open run folder of a
        larger run (``cablesag.output``).
    measurements : str or Path, optional
        A measurement CSV file; default the shipped Table I poses.
    plots : bool
        Write the figure (needs matplotlib).
    poses_nominal : StudyTable, optional
        The poses study already run on ``robot`` (run here otherwise).

    Returns
    -------
    CalibrationStudy
    """
    meas = read_measurements(
        table1_measurements_file() if measurements is None else measurements, robot
    )
    args = meas.arguments()
    res = calibrate(robot, **args, params=("EA",))
    with warnings.catch_warnings():
        # both are expected to be reported as not separable: the study states it
        warnings.simplefilter("ignore", CalibrationWarning)
        with_mass = calibrate(robot, **args, params=("EA", "mass"))
        with_offsets = calibrate(robot, **args, params=("EA", "length_offset"))
    study = CalibrationStudy(
        measurements=meas,
        result=res,
        with_mass=with_mass,
        with_offsets=with_offsets,
        E=res.values["EA"] / COGIRO_CABLE_AREA,
        E_std=res.std["EA"] / COGIRO_CABLE_AREA,
        poses_nominal=run_poses_study(robot) if poses_nominal is None else poses_nominal,
        poses_calibrated=run_poses_study(res.robot),
        explained=_explain_outliers(meas, res),
    )
    with open_run(out_dir, command="cablesag.studies.calibration", may_write=FILES) as run:
        before = len(run.files)
        with run.open("calibration.csv", newline="") as fh:
            _write_rows(study, fh)
        with run.open("calibration_models.csv", newline="") as fh:
            _write_models(study, fh)
        if plots:
            try:
                from cablesag.plotting.calibration import plot_calibration_study
            except ModuleNotFoundError as exc:
                if exc.name != "matplotlib":
                    raise
            else:
                with run.file("calibration.png") as tmp:
                    plot_calibration_study(study, tmp)
        study.files.extend(run.files[before:])
        study.markdown = _markdown(robot, study)
        run.write_text("calibration.md", study.markdown)
        study.files.append(run.files[-1])
    return study


def _explain_outliers(meas: Measurements, res: CalibrationResult) -> dict[int, str]:
    out: dict[int, str] = {}
    for i in np.flatnonzero(res.outliers).tolist():
        for k in range(3):
            flipped = meas.measured_com[i].copy()
            flipped[k] = -flipped[k]
            if np.max(np.abs(res.com[i] - flipped)) <= res.outlier_limit:
                out[i] = f"the sign of {_AXES[k]}"
    return out


def _mean_dx(table: StudyTable) -> dict[str, float]:
    return {m: float(np.mean(table.column("dX", m))) for m in table.models}


def _write_rows(study: CalibrationStudy, fh: IO[Any]) -> None:
    meas, res = study.measurements, study.result
    head = ["pose", "line", "model", "com_x", "com_y", "com_z", "measured_x", "measured_y"]
    head += ["measured_z"]
    head += [f"before_{a}" for a in _AXES] + [f"after_{a}" for a in _AXES]
    head += ["left_out", "outlier"]
    writer = csv.writer(fh)
    writer.writerow(head)
    for i in range(len(meas)):
        cv = res.cv_residuals
        left_out = "" if cv is None else f"{float(np.linalg.norm(cv[i])):.6g}"
        commanded = meas.commanded_com[i]
        writer.writerow(
            [meas.labels[i], int(meas.lines[i]), meas.model[i]]
            + [f"{v:.6g}" if np.isfinite(v) else "" for v in commanded]
            + [f"{v:.6g}" for v in meas.measured_com[i]]
            + [f"{v:.6g}" for v in res.residuals_before[i]]
            + [f"{v:.6g}" for v in res.residuals[i]]
            + [left_out, int(res.outliers[i])]
        )


def _write_models(study: CalibrationStudy, fh: IO[Any]) -> None:
    before, after = _mean_dx(study.poses_nominal), _mean_dx(study.poses_calibrated)
    writer = csv.writer(fh)
    writer.writerow(["model", "dX_mean_nominal", "dX_max_nominal", "dX_mean_calibrated"])
    for m in study.poses_nominal.models:
        if m not in after:
            continue
        writer.writerow(
            [
                m,
                f"{before[m]:.6g}",
                f"{float(np.max(study.poses_nominal.column('dX', m))):.6g}",
                f"{after[m]:.6g}",
            ]
        )


def _mm(v: float) -> str:
    return f"{1e3 * v:.1f}"


def _markdown(robot: Any, s: CalibrationStudy) -> str:
    meas, res = s.measurements, s.result
    EA0 = float(np.mean(robot.EA))
    lo, hi = DATA_SHEET_E
    if s.E + 2 * s.E_std < lo:
        verdict = f"below the data sheet's range ({lo / 1e9:g}-{hi / 1e9:g} GPa)"
    elif s.E - 2 * s.E_std > hi:
        verdict = f"above the data sheet's range ({lo / 1e9:g}-{hi / 1e9:g} GPa)"
    elif s.E < lo:
        verdict = (
            f"at the low end of the data sheet's range ({lo / 1e9:g}-{hi / 1e9:g} GPa): "
            "below it, but within two standard errors"
        )
    else:
        verdict = f"inside the data sheet's range ({lo / 1e9:g}-{hi / 1e9:g} GPa)"
    n_poses = len(set(meas.labels.tolist()))
    lines = [
        "## Calibration of EA on the measured Table I poses\n",
        f"{len(meas)} measured states ({n_poses} poses of Table I, each after commanding the "
        f"lengths of {' and '.join(sorted(set(meas.model.tolist()) - {''}))}), total mass "
        f"{', '.join(f'{v:g}' for v in np.unique(meas.mass))} kg, centre of mass measured by a "
        f"laser tracker (`{Path(meas.source).name}`). One EA for all cables, fitted by "
        f"forward statics with elastic-catenary cables, {res.loss} loss with scale "
        f"{res.scale:g} m (`cablesag calibrate`'s defaults); standard errors by Huber's "
        "estimate for the robust loss (docs/calibration.md).\n",
        "| | nominal (paper) | identified |",
        "|---|---|---|",
        f"| EA [N] | {EA0:.6g} | {res.values['EA']:.6g} +/- {res.std['EA']:.2g} |",
        f"| E = EA / A0 [GPa], A0 = {COGIRO_CABLE_AREA:g} m^2 | {EA0 / COGIRO_CABLE_AREA / 1e9:.3g}"
        f" | {s.E / 1e9:.3g} +/- {s.E_std / 1e9:.2g} |",
        f"| RMS error of the centre of mass, outliers excluded [mm] | {_mm(res.rms_before)} | "
        f"{_mm(res.rms)} |",
        f"| same, each pose predicted by the fit without it (leave one pose out) [mm] | "
        f"{_mm(res.rms_before)} | {_mm(res.cv_rms) if res.cv_rms is not None else 'n/a'} |",
        "",
        f"The identified E is {s.E / 1e9:.3g} +/- {s.E_std / 1e9:.2g} GPa, {verdict}; the "
        f"real cables stretch {EA0 / res.values['EA']:.2f} times as much as the nominal "
        f"{EA0 / COGIRO_CABLE_AREA / 1e9:.3g} GPa says. Left out one pose at a time, the "
        f"calibrated model predicts the pose's centre of mass with an RMS error of "
        f"{_mm(res.cv_rms) if res.cv_rms is not None else 'n/a'} mm against "
        f"{_mm(res.rms_before)} mm with the nominal EA"
        + (f" ({res.rms_before / res.cv_rms:.2f} times better)." if res.cv_rms else ".")
        + "\n",
        "### Outliers\n",
        f"Rule: a measurement whose largest residual component exceeds "
        f"{res.outlier_limit / max(res.robust_sigma, 1e-300):.3g} robust standard deviations "
        f"(1.4826 x the median absolute deviation of every component, here "
        f"{_mm(res.robust_sigma)} mm), i.e. {_mm(res.outlier_limit)} mm. The robust loss keeps "
        "them from pulling the fit; they are listed, not removed from the file.\n",
    ]
    bad = np.flatnonzero(res.outliers).tolist()
    if bad:
        lines += [
            "| pose (line) | model | measured [m] | predicted [m] | residual [m] | explained by |"
        ]
        lines += ["|---|---|---|---|---|---|"]
        for i in bad:
            lines.append(
                f"| {meas.describe(i)} | {meas.model[i] or '-'} | "
                f"({', '.join(f'{v:.3f}' for v in meas.measured_com[i])}) | "
                f"({', '.join(f'{v:.3f}' for v in res.com[i])}) | "
                f"{float(np.linalg.norm(res.residuals[i])):.3f} | "
                f"{s.explained.get(i, 'no single sign flip')} |"
            )
        lines.append("")
    else:
        lines.append("No outliers.\n")
    lines += [
        "### Every measurement\n",
        "| pose (line) | model | |residual| nominal [mm] | calibrated [mm] | left out [mm] | |",
        "|---|---|---|---|---|---|",
    ]
    for i in range(len(meas)):
        cv = "" if res.cv_residuals is None else _mm(float(np.linalg.norm(res.cv_residuals[i])))
        lines.append(
            f"| {meas.describe(i)} | {meas.model[i] or '-'} | "
            f"{_mm(float(np.linalg.norm(res.residuals_before[i])))} | "
            f"{_mm(float(np.linalg.norm(res.residuals[i])))} | {cv} | "
            f"{'outlier' if res.outliers[i] else ''} |"
        )
    lines.append("")
    # the measured accuracy of each commanded model (real data, inliers)
    keep = ~res.outliers & np.all(np.isfinite(meas.commanded_com), axis=-1)
    measured_dx = np.linalg.norm(meas.measured_com - meas.commanded_com, axis=-1)
    models_here = [m for m in dict.fromkeys(meas.model.tolist()) if m]
    before, after = _mean_dx(s.poses_nominal), _mean_dx(s.poses_calibrated)
    inliers = np.flatnonzero(~res.outliers)
    dz = res.residuals_before[inliers, 2]
    horizontal = np.where(~res.outliers, np.linalg.norm(res.residuals[:, :2], axis=-1), 0.0)
    worst = int(np.argmax(horizontal))
    paper = [m for m in PAPER_MODELS if m in before and m in after]
    win_before = min(paper, key=before.__getitem__)
    win_after = min(paper, key=after.__getitem__)
    lines += [
        "### What the identified EA changes in the paper's comparisons\n",
        "Measured (real robot, the measurements above that are not outliers): mean dX = "
        "|X_measured - X_t| per commanded model: "
        + ", ".join(
            f"{m} {_mm(float(np.mean(measured_dx[keep & (meas.model == m)])))} mm"
            for m in models_here
            if np.any(keep & (meas.model == m))
        )
        + ". Simulated at the twelve Table I poses (forward statics of each model's lengths "
        "on the robot with nominal, then identified EA), mean dX per model:\n",
        "| model | nominal EA [mm] | identified EA [mm] |",
        "|---|---|---|",
    ]
    for m in s.poses_nominal.models:
        if m in after:
            lines.append(f"| {m} | {_mm(before[m])} | {_mm(after[m])} |")
    lines += [
        "",
        f"Of the paper's four models, {win_before} has the smallest mean dX with the nominal EA "
        f"and {win_after} with the identified one"
        + (" (the ranking's winner is unchanged)" if win_before == win_after else "")
        + ". A softer cable makes the models that ignore elasticity worse: "
        + ", ".join(
            f"{m} from {_mm(before[m])} to {_mm(after[m])} mm"
            for m in ("massless", "hefty-r1")
            if m in before and m in after
        )
        + ". "
        + _measured_against_simulated(models_here, measured_dx, keep, s)
        + "\n",
        "### What the data can and cannot tell\n",
        f"- **Can:** one effective EA. The vertical errors of the nominal model (the platform "
        f"settles {_cm(np.min(dz))} to {_cm(np.max(dz))} cm lower than it predicts) are "
        "mostly a softer cable: with EA alone the "
        f"RMS error falls from {_mm(res.rms_before)} to {_mm(res.rms)} mm, and the poses left "
        f"out are predicted to {_mm(res.cv_rms) if res.cv_rms is not None else 'n/a'} mm.",
        "- **Cannot: EA against the moving mass.** Both scale the cable tensions' stretch "
        "together; fitted together they are correlated "
        f"{with_mass_corr(s.with_mass):+.3f} and the mass goes to "
        f"{s.with_mass.values['mass']:.3g} +/- {s.with_mass.std['mass']:.2g} kg, which is "
        "not physical: the mass must be weighed, not fitted from these poses.",
        "- **Cannot: per-cable length offsets.** With EA and eight offsets the fit error falls "
        f"to {_mm(s.with_offsets.rms)} mm, but the poses left out are predicted to "
        f"{_mm(s.with_offsets.cv_rms) if s.with_offsets.cv_rms is not None else 'n/a'} mm, "
        f"worse than EA alone: {n_poses} poses (the two rows of a pose have nearly the same "
        "lengths) cannot fix nine parameters. "
        + (
            f"{len(s.with_offsets.inseparable)} combinations are reported as not separable."
            if s.with_offsets.inseparable
            else ""
        ),
        "- **What EA means here.** The commanded lengths count from the exit points A_i; the "
        "cable between A_i and the winch drum is under the same tension and stretches too, "
        "and the pulleys were ignored by the commanded lengths but not by the robot. The "
        "identified EA is therefore an effective stiffness of the whole cable path, not the "
        "rope's material E alone: a lower E than the rope's is what this predicts.",
        f"- **What is left.** After the fit, horizontal residuals up to "
        f"{_mm(float(horizontal[worst]))} mm remain (at {meas.describe(int(worst))}) that no "
        "EA explains: geometry (anchors, pulleys, the tracker's frame) that these "
        f"{n_poses} poses cannot identify. The other six poses of Table I are not in the "
        "shared file, so the prediction there cannot be checked here; the leave-one-pose-out "
        "error above is the estimate of it.",
        "",
    ]
    if plots_written(s):
        lines.append("![calibration.png](calibration.png)\n")
    return "\n".join(lines)


def _cm(v: float) -> str:
    return f"{1e2 * v:.1f}"


def _simulated_dx(table: StudyTable, model: str, labels: np.ndarray) -> float | None:
    """Mean simulated dX of ``model`` at the poses named ``labels`` (None if any is absent)."""
    if model not in table.models:
        return None
    names = table.column("pose", model).astype(str).tolist()
    dx = table.column("dX", model)
    if not all(str(label) in names for label in labels):
        return None
    return float(np.mean([dx[names.index(str(label))] for label in labels]))


def _measured_against_simulated(
    models: list[str], measured_dx: np.ndarray, keep: np.ndarray, s: CalibrationStudy
) -> str:
    """How the simulated dX of the commanded models compares with the measured one, at the
    same poses."""
    meas = s.measurements
    parts = []
    for m in models:
        rows = keep & (meas.model == m)
        nominal = _simulated_dx(s.poses_nominal, m, meas.labels[rows])
        identified = _simulated_dx(s.poses_calibrated, m, meas.labels[rows])
        if not rows.any() or nominal is None or identified is None:
            continue
        parts.append(
            f"{m}: measured {_mm(float(np.mean(measured_dx[rows])))} mm, simulated "
            f"{_mm(nominal)} mm with the nominal EA and {_mm(identified)} mm with the "
            "identified one"
        )
    if not parts:
        return ""
    return (
        "At the poses measured (outliers excluded), mean dX on the real robot against the "
        "simulation: " + "; ".join(parts) + "."
    )


def with_mass_corr(res: CalibrationResult) -> float:
    """Correlation of EA and mass in a fit of both."""
    return float(res.correlation[0, 1])


def plots_written(study: CalibrationStudy) -> bool:
    """The figure is among the files written."""
    return any(p.name == "calibration.png" for p in study.files)
