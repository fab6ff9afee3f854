"""Run every study of the paper on one robot and write the tables, figures and report.

``reproduce(robot, out_dir)`` writes ``trajectory.csv``, ``payload.csv``, ``poses.csv``, their
figures, the calibration, pulley and workspace studies' outputs and ``report.md`` (see
``docs/studies.md``), through a
`cablesag.output.RunFolder`: each file atomically, and ``manifest.json`` complete only once
every study is done. A study added here writes through the same run folder
(``run.open``, ``run.file``, ``run.write_text``) and adds its file names to `OUTPUTS`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cablesag.output import RunFolder, open_run
from cablesag.studies.calibration import FILES as CALIBRATION_FILES
from cablesag.studies.common import StudyTable, is_cogiro
from cablesag.studies.payload import run_payload_study
from cablesag.studies.poses import pose_table, run_poses_study
from cablesag.studies.pulleys import FILES as PULLEY_FILES
from cablesag.studies.trajectory import run_trajectory_study
from cablesag.studies.workspace import FILES as WORKSPACE_FILES

__all__ = ["OUTPUTS", "ReproduceResult", "reproduce"]

_LABELS = {
    "trajectory": "trajectory (Fig. 3)",
    "payload": "payload (Fig. 4)",
    "poses": "poses (Table I)",
    "workspace": "workspace (Sec. IV)",
    "pulleys": "swivel pulleys",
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
    pulleys : PulleyStudy or None
        The pulley study (CoGiRo, on ``cogiro-pulleys``, or a robot with pulleys).
    notes : list of str
        What did not run and why.
    speed : SpeedStudy or None
        One-pose IK times of the exact and the simplified model (`cablesag.studies.speed`).
    """

    out_dir: Path
    tables: dict[str, StudyTable] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    workspace: Any = None
    notes: list[str] = field(default_factory=list)
    calibration: Any = None
    speed: Any = None
    pulleys: Any = None


STUDIES = ("trajectory", "payload", "poses", "pulleys", "workspace", "figures", "report")

#: Every file `reproduce` may write: a rerun into the folder of an earlier run without a
#: manifest removes them first (with one, the manifest's list).
OUTPUTS = (
    "trajectory.csv",
    "payload.csv",
    "poses.csv",
    "poses_table.md",
    *WORKSPACE_FILES,
    *CALIBRATION_FILES,
    *PULLEY_FILES,
    "trajectory.png",
    "payload.png",
    "poses.png",
    "robot_sag.png",
    "report.md",
)


def reproduce(
    robot: Any,
    out_dir: str | Path | RunFolder,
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
    out_dir : str, Path or RunFolder
        Folder to write into (created if needed; the files of an earlier run there are
        replaced), or an open `cablesag.output.RunFolder` (the command line's).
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
    inputs = {
        "robot": str(getattr(robot, "name", "?")),
        "robot_sha256": _robot_digest(robot),
        "quick": quick,
        "plots": plots,
        "workspace": workspace,
    }
    with open_run(
        out_dir, command="cablesag.studies.reproduce", inputs=inputs, may_write=OUTPUTS
    ) as run:
        if isinstance(out_dir, RunFolder):
            run.add_inputs(inputs)
        result = ReproduceResult(out_dir=run.path)
        _run(robot, run, result, quick=quick, plots=plots, workspace=workspace, progress=progress)
        result.files = list(run.files)
    return result


def _robot_digest(robot: Any) -> str:
    """SHA-256 of the robot's description, as its TOML file would hold it."""
    import hashlib

    import tomli_w

    from cablesag.robot.files import robot_to_toml

    return hashlib.sha256(tomli_w.dumps(robot_to_toml(robot)).encode()).hexdigest()


def _run(
    robot: Any,
    run: RunFolder,
    result: ReproduceResult,
    *,
    quick: bool,
    plots: bool,
    workspace: bool,
    progress: Any,
) -> None:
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
    for name, study in runs:
        start = time.perf_counter()
        table = study()
        result.tables[name] = table
        with run.open(f"{name}.csv", newline="") as fh:
            table.write_csv(fh)
        result.seconds[name] = time.perf_counter() - start
    run.write_text("poses_table.md", pose_table(result.tables["poses"]))
    if is_cogiro(robot):  # the measured poses shipped are CoGiRo's
        start = time.perf_counter()
        from cablesag.studies.calibration import run_calibration_study

        result.calibration = run_calibration_study(
            robot, run, plots=plots, poses_nominal=result.tables["poses"]
        )
        result.seconds["calibration"] = time.perf_counter() - start
    from cablesag.studies.pulleys import pulley_robot, run_pulley_study

    if pulley_robot(robot) is not None:
        start = time.perf_counter()
        result.pulleys = run_pulley_study(
            robot, run, quick=quick, plots=plots, progress=tick("pulleys")
        )
        result.seconds["pulleys"] = time.perf_counter() - start

    if workspace:
        start = time.perf_counter()
        try:
            from cablesag.studies.workspace import run_workspace_study
        except ModuleNotFoundError as exc:
            if exc.name != "cablesag.studies.workspace":
                raise
            result.notes.append("the workspace study is not installed in this version")
        else:
            result.workspace = run_workspace_study(
                robot, run, quick=quick, progress=tick("workspace")
            )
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
            _figures(robot, result, run, tick("figures"))
            result.seconds["figures"] = time.perf_counter() - start

    from cablesag.studies.speed import run_speed_study

    start = time.perf_counter()
    result.speed = run_speed_study(robot, quick=quick)
    if result.speed is None:
        result.notes.append(
            "no speed study: it times the one-pose kernel, which serves robots without pulleys"
        )
    result.seconds["speed"] = time.perf_counter() - start

    from cablesag.studies.report import report_markdown

    start = time.perf_counter()
    text = report_markdown(result, robot, run.path, quick=quick)
    run.write_text("report.md", text)
    result.seconds["report"] = time.perf_counter() - start
    tick("report")(1, 1)


def _figures(
    robot: Any, result: ReproduceResult, run: RunFolder, progress: Callable[[int, int], None]
) -> None:
    from cablesag.plotting import studies as plots

    progress(0, 5)
    drawers = {
        "trajectory": plots.plot_trajectory_study,
        "payload": plots.plot_payload_study,
        "poses": lambda t, path: plots.plot_poses_study(t, path, anchors=robot.anchors),
    }
    for k, (name, draw) in enumerate(drawers.items(), start=1):
        table = result.tables[name]
        if len(table):
            with run.file(f"{name}.png") as tmp:
                draw(table, tmp)
        else:
            result.notes.append(f"no {name} figure: no sample of the {name} study was feasible")
        progress(k, 5)
    _sag_figure(robot, result, run)
    progress(5, 5)


def _sag_figure(robot: Any, result: ReproduceResult, run: RunFolder) -> None:
    """The robot at the feasible trajectory sample nearest to waypoint W1, cables sagging."""
    from cablesag.plotting import studies as plots
    from cablesag.studies.common import sagging_pose

    table = result.tables["trajectory"]
    if not len(table):
        result.notes.append("no robot figure: no trajectory sample was feasible")
        return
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
    with run.file("robot_sag.png") as tmp:
        plots.plot_sagging_robot(
            robot,
            view.position,
            view.euler,
            view.profiles,
            tmp,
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
