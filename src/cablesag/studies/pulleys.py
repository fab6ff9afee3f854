"""The pulley study: what ignoring the swivel pulleys costs, beside the cable models' errors.

CoGiRo's cables leave the frame over swivelling pulleys of radius 0.05 m (built-in robot
``cogiro-pulleys``, docs/pulleys.md); the paper, like the other studies, takes point exit
points at the anchors. Here the real robot is the one with pulleys: its behaviour is the
elastic catenary over the pulleys (forward statics on ``cogiro-pulleys``). For every cable
model and at the Table I poses (210 kg) and along the trajectory study's path (500 kg):

- **ignored**: the model's unstrained lengths computed with point exit points (the same robot
  ``without_pulleys()``, its inverse kinematics from the anchors) drive the robot with pulleys;
- **modelled**: the model's own inverse kinematics over the pulleys (exit points, wraps and
  arcs) drives the same robot;
- **point**: the paper's question, for comparison: lengths and reality both without pulleys
  (the poses and trajectory studies' dX).

The trajectory is the trajectory study's path and sampling (:mod:`cablesag.studies.trajectory`).

Per sample and model: dX, the distance between the commanded centre of mass and the one
reached [m], and the angle of the orientation reached [rad] (commanded 0), for each case, and
dL_pulleys = max_i |L0_i(over the pulleys) - L0_i(point exit points)| [m], what the pulleys
change in the lengths.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from typing import IO, Any

import numpy as np

from cablesag.output import open_run
from cablesag.studies.common import MODELS, ProgressCallback, evaluate, study_mass, study_points
from cablesag.studies.poses import MASS as POSES_MASS
from cablesag.studies.poses import PAPER_POSES
from cablesag.studies.trajectory import MASS as TRAJECTORY_MASS
from cablesag.studies.trajectory import default_trajectory

__all__ = ["CASES", "FILES", "PulleyStudy", "pulley_robot", "run_pulley_study"]

#: Files the study writes.
FILES = ("pulleys.csv", "pulleys.png", "pulleys.md")
#: The three cases compared, in the order of the tables.
CASES = ("point", "ignored", "modelled")
#: Trajectory samples per batch (one progress step each).
CHUNK = 32


@dataclass
class PulleyStudy:
    """What :func:`run_pulley_study` computed.

    Attributes
    ----------
    robot : str
        The robot with pulleys (the reality).
    parts : dict of str -> dict
        Per part (``"poses"``, ``"trajectory"``): ``samples`` (N, 3) commanded centres of mass
        [m], ``labels`` (N,) (P1.. or the time [s]), ``mass`` [kg], and per case of `CASES`
        and model: ``dX`` (N,) [m] and ``turned`` (N,) [rad] (NaN where a sample failed),
        ``dL_pulleys`` per model (N,) [m].
    failures : list of str
        Samples left out and why.
    files : list of Path
        Files written.
    markdown : str
        The report's section.
    """

    robot: str
    parts: dict[str, dict[str, Any]] = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)
    files: list[Any] = field(default_factory=list)
    markdown: str = ""


def pulley_robot(robot: Any) -> Any:
    """The robot with pulleys that the study takes as the reality for ``robot``: its own
    pulleys, or for the paper's CoGiRo the built-in ``cogiro-pulleys``; None if there is
    none."""
    from cablesag import load_robot, pulleys
    from cablesag.studies.common import is_cogiro

    if pulleys.has_pulleys(robot):
        return robot
    if is_cogiro(robot):
        return load_robot("cogiro-pulleys")
    return None


def _part(
    real: Any,
    samples: np.ndarray,
    mass: float,
    models: tuple[str, ...],
    progress: ProgressCallback | None,
    failures: list[str],
    name: str,
) -> dict[str, Any]:
    """Every case of one part, in chunks of `CHUNK` samples."""
    point = real.without_pulleys()
    n = len(samples)
    out: dict[str, Any] = {
        case: {key: {m: np.full(n, np.nan) for m in models} for key in ("dX", "turned")}
        for case in CASES
    }
    out["dL_pulleys"] = {m: np.full(n, np.nan) for m in models}
    if progress is not None:
        progress(0, n)
    for start in range(0, n, CHUNK):
        index = np.arange(start, min(start + CHUNK, n))
        com = samples[index]
        runs = {
            "point": evaluate(point, com, mass=mass, models=models),
            "ignored": evaluate(point, com, mass=mass, models=models, driven=real),
            "modelled": evaluate(real, com, mass=mass, models=models),
        }
        ok = np.logical_and.reduce([ev.ok for ev in runs.values()])
        for case, ev in runs.items():
            failures.extend(f"{name}, {case}: {why}" for why in ev.reasons)
            for m in models:
                out[case]["dX"][m][index[ok]] = ev.dX[m][ok]
                out[case]["turned"][m][index[ok]] = ev.turned[m][ok]
        for m in models:
            change = np.abs(runs["modelled"].L0[m] - runs["point"].L0[m]).max(axis=-1)
            out["dL_pulleys"][m][index[ok]] = change[ok]
        if progress is not None:
            progress(int(index[-1]) + 1, n)
    return out


def run_pulley_study(
    robot: Any,
    out_dir: Any = None,
    *,
    quick: bool = False,
    plots: bool = True,
    models: tuple[str, ...] = MODELS,
    progress: ProgressCallback | None = None,
) -> PulleyStudy:
    """What ignoring the pulleys costs, per cable model, at Table I and along the trajectory.

    Parameters
    ----------
    robot : Robot
        A robot with pulleys, or the paper's CoGiRo (the study then takes ``cogiro-pulleys``).
    out_dir : str, Path or RunFolder, optional
        Where to write `FILES` (None: nothing written).
    quick : bool
        The trajectory sampled at 0.5 Hz (for tests), else the trajectory study's 10 Hz.
    plots : bool
        Write ``pulleys.png``.
    models : tuple of str
        The cable models (rows of `cablesag.studies.common.MODELS`).
    progress : callable, optional
        ``progress(done, total)`` in samples.

    Returns
    -------
    PulleyStudy
    """
    real = pulley_robot(robot)
    if real is None:
        raise ValueError(
            f"the pulley study needs a robot with pulleys (or the paper's cogiro), got "
            f"{getattr(robot, 'name', robot)!r} without pulleys"
        )
    study = PulleyStudy(robot=str(real.name))
    trajectory = default_trajectory(real.without_pulleys(), quick=quick)
    parts = {
        "poses": (
            study_points(real, PAPER_POSES),
            study_mass(real, POSES_MASS),
            np.array([f"P{k + 1}" for k in range(len(PAPER_POSES))]),
        ),
        "trajectory": (
            trajectory.position,
            study_mass(real, TRAJECTORY_MASS),
            trajectory.t,
        ),
    }
    total = sum(len(p[0]) for p in parts.values())
    done = 0
    for name, (samples, mass, labels) in parts.items():

        def tick(k: int, n: int, base: int = done) -> None:
            if progress is not None:
                progress(base + k, total)

        part = _part(real, samples, mass, models, tick, study.failures, name)
        part.update(samples=samples, labels=labels, mass=mass)
        study.parts[name] = part
        done += len(samples)
    study.markdown = pulley_markdown(study, models)
    if out_dir is None:
        return study
    with open_run(out_dir, command="cablesag.studies.pulleys", may_write=FILES) as run:
        before = len(run.files)
        with run.open("pulleys.csv", newline="") as fh:
            _write_rows(study, models, fh)
        if plots:
            try:
                from cablesag.plotting.studies import plot_pulley_study
            except ModuleNotFoundError:
                pass
            else:
                with run.file("pulleys.png") as tmp:
                    plot_pulley_study(study, tmp, models=models)
        run.write_text("pulleys.md", study.markdown)
        study.files.extend(run.files[before:])
    return study


def _write_rows(study: PulleyStudy, models: tuple[str, ...], fh: IO[Any]) -> None:
    """One row per part, sample and model."""
    writer = csv.writer(fh)
    head = ["part", "sample", "x", "y", "z", "mass", "model", "dL_pulleys"]
    head += [f"{k}_{case}" for case in CASES for k in ("dX", "turned")]
    writer.writerow(head)
    for name, part in study.parts.items():
        for k, (p, label) in enumerate(zip(part["samples"], part["labels"], strict=True)):
            for m in models:
                row = [name, label, *(f"{v:.6g}" for v in p), f"{part['mass']:g}", m]
                row.append(f"{part['dL_pulleys'][m][k]:.6e}")
                for case in CASES:
                    row += [f"{part[case]['dX'][m][k]:.6e}", f"{part[case]['turned'][m][k]:.6e}"]
                writer.writerow(row)


def _stat(values: np.ndarray, how: str) -> float:
    finite = values[np.isfinite(values)]
    if not finite.size:
        return float("nan")
    return float(np.max(finite) if how == "max" else np.median(finite))


def pulley_markdown(study: PulleyStudy, models: tuple[str, ...] = MODELS) -> str:
    """The report's section: per model the largest (and median) dX of each case at Table I
    and along the trajectory, in mm, and the largest orientation error, in mrad."""
    lines = [
        "## Swivel pulleys: what ignoring them costs\n",
        f"The real robot is `{study.robot}`: each cable leaves its pulley (radius "
        "0.05 m) where its own tangent is the circle's, and the unstrained length counts from "
        "the anchor over the pulley. *point*: lengths and robot without pulleys (the paper's "
        "setting, the studies above); *ignored*: each model's lengths computed with point exit "
        "points drive the robot with pulleys; *modelled*: each model's own inverse kinematics "
        "over the pulleys drives it. dX [mm] is the error of the centre of mass reached, "
        "max (median); rot [mrad] the largest orientation error; dL [mm] the largest change "
        "of a length that the pulleys make.\n",
    ]
    for name, part in study.parts.items():
        n = len(part["samples"])
        title = (
            f"Table I poses ({n}, {part['mass']:g} kg)"
            if name == "poses"
            else f"Trajectory ({n} samples, {part['mass']:g} kg)"
        )
        lines.append(f"**{title}**\n")
        lines.append(
            "| model | dX point | dX ignored | dX modelled | rot ignored | rot modelled | "
            "dL pulleys |"
        )
        lines.append("|---|---|---|---|---|---|---|")
        for m in models:
            cells = [f"`{m}`"]
            for case in CASES:
                dx = part[case]["dX"][m]
                cells.append(f"{1e3 * _stat(dx, 'max'):.3g} ({1e3 * _stat(dx, 'median'):.3g})")
            for case in ("ignored", "modelled"):
                cells.append(f"{1e3 * _stat(part[case]['turned'][m], 'max'):.3g}")
            cells.append(f"{1e3 * _stat(part['dL_pulleys'][m], 'max'):.3g}")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    poses = study.parts.get("poses")
    if poses is not None:
        ignored = min(_stat(poses["ignored"]["dX"][m], "max") for m in models)
        spread = [_stat(poses["point"]["dX"][m], "max") for m in models]
        lines.append(
            f"At the Table I poses ignoring the pulleys costs at least {1e3 * ignored:.3g} mm "
            f"of position with every cable model, against cable-model errors of "
            f"{1e3 * min(spread):.3g} to {1e3 * max(spread):.3g} mm without pulleys: "
            + (
                "the pulleys matter more than the choice among the models."
                if ignored > max(spread)
                else "comparable to the differences between the models."
            )
            + " Modelled, the pulleys leave each model its own error.\n"
        )
    if study.failures:
        lines.append("Samples left out: " + "; ".join(study.failures) + "\n")
    return "\n".join(lines)
