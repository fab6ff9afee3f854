"""The workspace study (Sec. IV): where the robot holds its load, and where the simplified
model can be trusted.

On the robot's workspace box, with the platform at orientation 0:

1. **maps** at the paper's experimental load (210 kg total for CoGiRo, scaled by the platform
   mass for another robot) and nu_min = 0.02: top-view slices at four heights (20, 40, 60 and
   80 % of the box) and a 3-D view of the three regions (massless WFW, simplified WFW, and its
   valid part, eq. 25);
2. **validity sweep**: the sizes of the three regions for total masses of 100 to 800 kg (the
   payload study's range, scaled likewise) and nu_min = 0.1, 0.05, 0.02, 0.01, 0.005; and the
   same with eta_max = 0.01 too (the tension may not pass 1 % of EA), at nu_min = 0.02.

nu_min and eta_max are choices: the paper calls nu_min "a chosen small value" and gives none.
Writes ``workspace.csv`` (one row per mass, nu_min and eta_max), ``workspace_slices.png``,
``workspace_3d.png``, ``workspace_validity.png`` and ``workspace_summary.json``.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from cablesag.output import RunFolder, open_run
from cablesag.studies.common import study_mass
from cablesag.workspace import (
    ValiditySweep,
    WorkspaceResult,
    compute_workspace,
    make_grid,
    validity_sweep,
)

__all__ = [
    "FILES",
    "MAP_NU_MIN",
    "NU_MIN",
    "SWEEP_ETA_MAX",
    "WorkspaceStudy",
    "run_workspace_study",
]

#: nu_min of the maps, and the values of the sweep [-].
MAP_NU_MIN = 0.02
NU_MIN = (0.1, 0.05, 0.02, 0.01, 0.005)
#: eta_max of the second sweep [-] (at nu_min = MAP_NU_MIN).
SWEEP_ETA_MAX = 0.01
_MAP_MASS = 210.0  # [kg], the paper's experiments (Table I)
_MASSES = tuple(float(m) for m in range(100, 801, 100))  # [kg], the payload study's range
#: The files the study writes.
FILES = (
    "workspace.csv",
    "workspace_slices.png",
    "workspace_3d.png",
    "workspace_validity.png",
    "workspace_summary.json",
)


@dataclass(frozen=True, eq=False)
class WorkspaceStudy:
    """What the workspace study found.

    Attributes
    ----------
    table : dict of str to ndarray
        Columns of the summary table, one row per (mass, nu_min, eta_max): ``mass`` [kg],
        ``nu_min`` [-], ``eta_max`` [-] (0: no eta limit), ``massless_m3``,
        ``simplified_m3``, ``valid_m3`` (or ``_m2`` for a single slice) and
        ``valid_share_of_simplified`` [-].
    maps : WorkspaceResult
        The top-view slices at the map mass.
    volume : WorkspaceResult
        The 3-D grid at the map mass.
    sweep, eta_sweep : ValiditySweep
        Without and with the eta_max limit.
    files : list of Path
        Files written.
    """

    table: dict[str, np.ndarray]
    maps: WorkspaceResult
    volume: WorkspaceResult
    sweep: ValiditySweep
    eta_sweep: ValiditySweep
    files: list[Path] = field(default_factory=list)

    def findings(self) -> list[str]:
        """The study's findings, in words and numbers."""
        return _findings(self)

    def markdown(self) -> str:
        """Summary for ``report.md``."""
        v = self.volume
        unit = self.sweep.unit
        lines = [
            f"Grid of centre-of-mass positions over the workspace box, orientation 0. Maps at "
            f"{v.mass:g} kg with nu_min = {MAP_NU_MIN:g}; sweep over {self.sweep.points} grid "
            f"points, masses {self.sweep.masses.min():g}-{self.sweep.masses.max():g} kg, "
            f"nu_min = {', '.join(f'{x:g}' for x in self.sweep.nu_min)}, and with "
            f"eta_max = {SWEEP_ETA_MAX:g} (nu_min and eta_max are our choices; the paper "
            "gives none).",
            "",
            f"| total mass [kg] | massless WFW [{unit}] | simplified WFW [{unit}] | "
            + " | ".join(f"valid, nu_min {x:g}" for x in self.sweep.nu_min)
            + f" | valid, nu_min {self.eta_sweep.nu_min[0]:g}, eta_max {SWEEP_ETA_MAX:g} |",
            "|---|---|---|" + "---|" * (self.sweep.nu_min.size + 1),
        ]
        for i, m in enumerate(self.sweep.masses):
            lines.append(
                f"| {m:g} | {self.sweep.size('massless')[i]:.1f} | "
                f"{self.sweep.size('simplified')[i]:.1f} | "
                + " | ".join(f"{x:.1f}" for x in self.sweep.size("valid")[i])
                + f" | {self.eta_sweep.size('valid')[i, 0]:.1f} |"
            )
        lines += ["", "Findings:", ""]
        lines += [f"- {text}" for text in self.findings()]
        return "\n".join(lines) + "\n"


def _trend(values: np.ndarray) -> str:
    d = np.diff(values)
    if np.all(d == 0):
        return "stays constant"
    if np.all(d >= 0):
        return "grows"
    if np.all(d <= 0):
        return "shrinks"
    return "rises and falls" if np.argmax(values) not in (0, values.size - 1) else "varies"


def _findings(study: WorkspaceStudy) -> list[str]:
    s, e, v, maps = study.sweep, study.eta_sweep, study.volume, study.maps
    unit = s.unit
    cell = v.grid.cell_volume if v.grid is not None else 0.0
    vol = {r: v.count(r) * cell for r in ("massless", "simplified", "valid")}
    summary = v.summary()
    out = []
    gap = abs(vol["simplified"] - vol["massless"]) / max(vol["massless"], 1e-300)
    out.append(
        f"At {v.mass:g} kg the massless and simplified wrench-feasible workspaces measure "
        f"{vol['massless']:.4g} and {vol['simplified']:.4g} m^3 "
        + ("(within 5 % of each other" if gap < 0.05 else f"({100 * gap:.0f} % apart")
        + f"; {summary['count_simplified_only']} grid points are in the simplified one only, "
        f"{summary['count_massless_only']} in the massless one only)."
    )
    share = vol["valid"] / vol["simplified"] if vol["simplified"] else 0.0
    areas = maps.areas("valid") if maps.grid is not None else np.zeros(0)
    heights = maps.grid.z if maps.grid is not None else np.zeros(0)
    shape = ""
    if areas.size > 1:
        shape = (
            f" Its top-view area {_trend(areas)} with height, from {areas[0]:.4g} m^2 at "
            f"z = {heights[0]:.3g} m to {areas[-1]:.4g} m^2 at z = {heights[-1]:.3g} m."
        )
    out.append(
        f"{100 * share:.0f} % of the simplified WFW keeps nu <= {MAP_NU_MIN:g} "
        f"({vol['valid']:.4g} m^3).{shape}"
    )
    i = int(np.argmin(np.abs(s.masses - v.mass)))
    order = np.argsort(s.nu_min)[::-1]
    valid_i = s.size("valid")[i, order]
    out.append(
        f"As nu_min falls from {s.nu_min[order[0]]:g} to {s.nu_min[order[-1]]:g} at "
        f"{s.masses[i]:g} kg, the valid region {_trend(valid_i)}, from {valid_i[0]:.4g} to "
        f"{valid_i[-1]:.4g} {unit} (the paper's Sec. IV expects it to shrink: "
        + ("agrees)." if _trend(valid_i) == "shrinks" else "does not agree).")
    )
    k = int(np.argmin(np.abs(s.nu_min - MAP_NU_MIN)))
    ws = s.size("simplified")
    va = s.size("valid")[:, k]
    out.append(
        f"Against the payload ({s.masses[0]:g} to {s.masses[-1]:g} kg) the simplified WFW "
        f"{_trend(ws)} (largest {ws.max():.4g} {unit} at {s.masses[int(np.argmax(ws))]:g} kg, "
        f"{ws[-1]:.4g} {unit} at the heaviest), while its part with nu <= {s.nu_min[k]:g} "
        f"{_trend(va)}, from {va[0]:.4g} to {va[-1]:.4g} {unit}. A heavier load raises H, so "
        "nu = w x_b / H falls (the paper's Fig. 4 shows nu_max falling with the payload): "
        "the nu limit alone does not make the valid region shrink with the payload."
    )
    ve = e.size("valid")[:, 0]
    out.append(
        f"With eta <= {e.eta_max:g} as well, the valid region {_trend(ve)} with the payload "
        f"(largest {ve.max():.4g} {unit} at {e.masses[int(np.argmax(ve))]:g} kg, {ve[-1]:.4g} "
        f"{unit} at the heaviest)"
        + (
            ": the trade-off between the two assumptions that the paper describes, small "
            "loads breaking nu << 1 and large loads tau << EA."
            if _trend(ve) == "rises and falls"
            else "."
        )
    )
    return out


def _box(robot: Any) -> np.ndarray:
    return np.asarray(robot.bounds, dtype=np.float64)


def run_workspace_study(
    robot: Any,
    out_dir: str | Path | RunFolder,
    *,
    quick: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> WorkspaceStudy:
    """Run the workspace study on ``robot`` and write its CSV, PNGs and JSON to ``out_dir``.

    Parameters
    ----------
    robot : Robot
    out_dir : str, Path or RunFolder
        Folder for the outputs (created, with its manifest), or the open run folder of a
        larger run (``cablesag.output``).
    quick : bool
        Coarse grids and fewer masses and nu_min (a second or two; for tests).
    progress : callable, optional
        Called as ``progress(done, total)`` in grid points.

    Returns
    -------
    WorkspaceStudy
    """
    box = _box(robot)
    extent = box[1] - box[0]
    z_slices = box[0, 2] + extent[2] * np.array([0.2, 0.4, 0.6, 0.8])
    masses: tuple[float, ...]
    nus: tuple[float, ...]
    if quick:
        step_map, step_3d, step_sweep = extent[:2].min() / 25, extent.max() / 14, extent.max() / 8
        masses, nus = (100.0, 400.0, 800.0), (0.05, 0.02, 0.01)
    else:
        step_map, step_3d, step_sweep = extent[:2].min() / 100, extent.max() / 56, extent.max() / 35
        masses, nus = _MASSES, NU_MIN
    map_grid = make_grid(box, [step_map, step_map, 1.0], z=z_slices)
    grid3d = make_grid(box, step_3d)
    sweep_grid = make_grid(box, step_sweep)
    mass = study_mass(robot, _MAP_MASS)
    scaled = [study_mass(robot, m) for m in masses]
    total = map_grid.size + grid3d.size + 2 * sweep_grid.size * len(scaled)
    done = 0

    def advance(points: int) -> None:
        nonlocal done
        done += points
        if progress is not None:
            progress(done, total)

    maps = compute_workspace(robot, map_grid, mass=mass, nu_min=MAP_NU_MIN, progress=advance)
    volume = compute_workspace(robot, grid3d, mass=mass, nu_min=MAP_NU_MIN, progress=advance)
    sweep = validity_sweep(robot, sweep_grid, nu_min=nus, mass=scaled, progress=advance)
    eta_sweep = validity_sweep(
        robot,
        sweep_grid,
        nu_min=[MAP_NU_MIN],
        mass=scaled,
        eta_max=SWEEP_ETA_MAX,
        progress=advance,
    )
    table = _table(sweep, eta_sweep)
    from cablesag.plotting import workspace as plots

    files: list[Path] = []
    inputs = {"robot": getattr(robot, "name", "?"), "quick": quick}
    with open_run(
        out_dir, command="cablesag.studies.workspace.run_workspace_study", inputs=inputs
    ) as run:
        with run.open("workspace.csv", newline="") as fh:
            _write_csv(table, fh)
        with run.file("workspace_slices.png") as tmp:
            plots.plot_slices(maps, tmp, anchors=robot.anchors)
        with run.file("workspace_3d.png") as tmp:
            plots.plot_regions_3d(volume, tmp, anchors=robot.anchors)
        with run.file("workspace_validity.png") as tmp:
            plots.plot_validity_shrink(sweep, tmp, eta_sweep=eta_sweep)
        files += [run.path / name for name in FILES[:4]]
        study = WorkspaceStudy(
            table=table, maps=maps, volume=volume, sweep=sweep, eta_sweep=eta_sweep, files=files
        )
        summary = {
            "maps": maps.summary(),
            "volume": volume.summary(),
            "sweep": table_rows(table),
            "findings": study.findings(),
        }
        files.append(run.write_text("workspace_summary.json", json.dumps(summary, indent=2) + "\n"))
    return study


def _table(sweep: ValiditySweep, eta_sweep: ValiditySweep) -> dict[str, np.ndarray]:
    rows = [dict(r, eta_max=0.0) for r in sweep.rows()]
    rows += [dict(r, eta_max=float(eta_sweep.eta_max or 0.0)) for r in eta_sweep.rows()]
    names = {"mass": "mass", "nu_min": "nu_min", "eta_max": "eta_max"}
    for region in ("massless", "simplified", "valid"):
        names[f"{region}_{sweep.unit.replace('^', '')}"] = f"{region}_{sweep.unit}"
    names["valid_share_of_simplified"] = "valid_share_of_simplified"
    return {col: np.array([r[key] for r in rows], dtype=np.float64) for col, key in names.items()}


def _write_csv(table: dict[str, np.ndarray], fh: IO[str]) -> None:
    names = list(table)
    for name in names:
        if not np.all(np.isfinite(table[name])):
            raise ValueError(f"column {name!r} of the workspace table must be finite")
    writer = csv.writer(fh)
    writer.writerow(names)
    for i in range(table[names[0]].size):
        writer.writerow([f"{table[n][i]:.10g}" for n in names])


def table_rows(table: dict[str, np.ndarray]) -> list[dict[str, float]]:
    """The table as a list of rows (JSON-ready)."""
    names = list(table)
    return [{n: float(table[n][i]) for n in names} for i in range(table[names[0]].size)]
