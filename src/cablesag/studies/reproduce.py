"""Run every study of the paper on one robot and write the tables, figures and report.

``reproduce(robot, out_dir)`` writes ``trajectory.csv``, ``payload.csv``, ``poses.csv``, their
figures, the workspace study's outputs and ``report.md`` (see ``docs/studies.md``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cablesag.studies.common import StudyTable, is_cogiro
from cablesag.studies.payload import run_payload_study
from cablesag.studies.poses import pose_table, run_poses_study
from cablesag.studies.trajectory import run_trajectory_study

__all__ = ["ReproduceResult", "reproduce"]

_LABELS = {
    "trajectory": "trajectory (Fig. 3)",
    "payload": "payload (Fig. 4)",
    "poses": "poses (Table I)",
    "workspace": "workspace (Sec. IV)",
    "figures": "figures",
    "report": "report",
}


@dataclass
class ReproduceResult:
    """What ``reproduce`` produced.

    Attributes
    ----------
    out_dir : Path
        Folder of the results.
    tables : dict of StudyTable
        The tables by study name.
    files : list of Path
        Every file written.
    seconds : dict of float
        Wall time per study [s].
    workspace : object
        What the workspace study returned (None if it did not run).
    calibration : CalibrationStudy or None
        The calibration on the measured Table I poses (CoGiRo only).
    notes : list of str
        What did not run and why.
    """

    out_dir: Path
    tables: dict[str, StudyTable] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    workspace: Any = None
    notes: list[str] = field(default_factory=list)
    calibration: Any = None


STUDIES = ("trajectory", "payload", "poses", "workspace", "figures", "report")


def reproduce(
    robot: Any,
    out_dir: str | Path,
    *,
    quick: bool = False,
    plots: bool = True,
    workspace: bool = True,
    progress: Any = None,
) -> ReproduceResult:
    """Run the trajectory, payload, poses and workspace studies and write their results.

    Parameters
    ----------
    robot : Robot
        The robot (the built-in CoGiRo reproduces the paper).
    out_dir : str or Path
        Folder to write into (created if needed).
    quick : bool
        Few samples per study, for tests (seconds instead of a minute).
    plots : bool
        Write the PNG figures.
    workspace : bool
        Run the workspace study (``cablesag.studies.workspace``).
    progress : rich.progress.Progress, optional
        A running rich progress display: one task is added per study. None: silent.

    Returns
    -------
    ReproduceResult
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = ReproduceResult(out_dir=out)
    tasks: dict[str, Any] = {}

    def tick(study: str) -> Callable[[int, int], None]:
        def report(done: int, total: int) -> None:
            if progress is None:
                return
            if study not in tasks:
                tasks[study] = progress.add_task(_LABELS.get(study, study), total=total)
            progress.update(tasks[study], completed=done, total=total)

        return report

    runs: list[tuple[str, Callable[[], StudyTable]]] = [
        (
            "trajectory",
            lambda: run_trajectory_study(robot, quick=quick, progress=tick("trajectory")),
        ),
        ("payload", lambda: run_payload_study(robot, quick=quick, progress=tick("payload"))),
        ("poses", lambda: run_poses_study(robot, progress=tick("poses"))),
    ]
    for name, run in runs:
        start = time.perf_counter()
        table = run()
        result.tables[name] = table
        result.files.append(table.to_csv(out / f"{name}.csv"))
        result.seconds[name] = time.perf_counter() - start
    result.files.append(_write(out / "poses_table.md", pose_table(result.tables["poses"])))
    if is_cogiro(robot):  # the measured poses shipped are CoGiRo's
        start = time.perf_counter()
        from cablesag.studies.calibration import run_calibration_study

        result.calibration = run_calibration_study(
            robot, out, plots=plots, poses_nominal=result.tables["poses"]
        )
        result.files.extend(result.calibration.files)
        result.seconds["calibration"] = time.perf_counter() - start

    if workspace:
        start = time.perf_counter()
        try:
            from cablesag.studies.workspace import run_workspace_study
        except ModuleNotFoundError as exc:
            if exc.name != "cablesag.studies.workspace":
                raise
            result.notes.append("the workspace study is not installed in this version")
        else:
            before = set(out.iterdir())
            result.workspace = run_workspace_study(
                robot, out, quick=quick, progress=tick("workspace")
            )
            result.files.extend(sorted(set(out.iterdir()) - before))
            result.seconds["workspace"] = time.perf_counter() - start

    if plots:
        start = time.perf_counter()
        try:
            import matplotlib  # noqa: F401
        except ModuleNotFoundError:
            result.notes.append(
                "no figures: matplotlib is not installed (pip install 'cablesag[plot]')"
            )
        else:
            result.files.extend(_figures(robot, result, out, tick("figures")))
            result.seconds["figures"] = time.perf_counter() - start

    from cablesag.studies.report import write_report

    start = time.perf_counter()
    result.files.append(write_report(result, robot, out / "report.md", quick=quick))
    result.seconds["report"] = time.perf_counter() - start
    tick("report")(1, 1)
    return result


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _figures(
    robot: Any, result: ReproduceResult, out: Path, progress: Callable[[int, int], None]
) -> list[Path]:
    from cablesag.plotting import studies as plots

    progress(0, 5)
    files: list[Path] = []
    drawers = {
        "trajectory": lambda t: plots.plot_trajectory_study(t, out / "trajectory.png"),
        "payload": lambda t: plots.plot_payload_study(t, out / "payload.png"),
        "poses": lambda t: plots.plot_poses_study(t, out / "poses.png", anchors=robot.anchors),
    }
    for k, (name, draw) in enumerate(drawers.items(), start=1):
        table = result.tables[name]
        if len(table):
            files.append(draw(table))
        else:
            result.notes.append(f"no {name} figure: no sample of the {name} study was feasible")
        progress(k, 5)
    sag = _sag_figure(robot, result, out)
    if sag is not None:
        files.append(sag)
    progress(5, 5)
    return files


def _sag_figure(robot: Any, result: ReproduceResult, out: Path) -> Path | None:
    """The robot at the feasible trajectory sample nearest to waypoint W1, cables sagging."""
    from cablesag.plotting import studies as plots
    from cablesag.studies.common import sagging_pose

    table = result.tables["trajectory"]
    if not len(table):
        result.notes.append("no robot figure: no trajectory sample was feasible")
        return None
    ref = table.models[0]
    path = np.column_stack([table.column(c, ref) for c in ("x", "y", "z")])
    target = np.asarray(table.settings["waypoints"])[1]
    pick = path[int(np.argmin(np.linalg.norm(path - target, axis=1)))]
    mass = float(table.settings["mass"])
    true = sagging_pose(robot, pick, mass=mass)
    # Exaggerate so that the largest drawn sag is about 8 % of the robot's size.
    size = float(np.max(np.ptp(np.asarray(robot.anchors), axis=0)))
    scale = float(max(1, round(0.08 * size / max(true.max_sag, 1e-12))))
    view = sagging_pose(robot, pick, mass=mass, sag_scale=scale)
    where = "waypoint W1" if np.allclose(pick, target) else "sample nearest to waypoint W1"
    return plots.plot_sagging_robot(
        robot,
        view.position,
        view.euler,
        view.profiles,
        out / "robot_sag.png",
        sag_scale=view.sag_scale,
        title=(
            f"{robot.name} at the trajectory's {where}, centre of mass "
            f"({pick[0]:.3g}, {pick[1]:.3g}, {pick[2]:.3g}) m, {mass:.0f} kg; "
            f"largest sag {_sag_text(view.max_sag)} (true scale)"
        ),
        path_points=path,
    )


def _sag_text(sag: float) -> str:
    return f"{sag:.2f} m" if sag >= 1.0 else f"{100 * sag:.1f} cm"
