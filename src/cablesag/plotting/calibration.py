"""Figure of the calibration study: residuals per measurement and dX per model."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from cablesag.plotting import style
from cablesag.plotting.studies import MODEL_LABELS, MODEL_STYLES

__all__ = ["plot_calibration_study"]

# Table I's notation for the model whose lengths were commanded (X_L, X_E, X_R1, X_R2)
_SHORT = {"massless": "L", "elastic": "E", "hefty-r1": "R1", "hefty-r2": "R2", "hefty-r3": "R3"}
_FLOOR = 1e-6  # [mm]


def plot_calibration_study(study: Any, path: str | Path) -> Path:
    """Two panels: |residual| per measurement (nominal, calibrated, left out; outliers
    marked) and the simulated mean dX per model with the nominal and the identified EA.

    Parameters
    ----------
    study : CalibrationStudy
        What ``run_calibration_study`` computed.
    path : str or Path
        The PNG (or SVG, PDF) to write.

    Returns
    -------
    Path
    """
    meas, res = study.measurements, study.result
    fig = style.figure(figsize=(11.0, 4.5))
    ax, bx = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1.0]})
    n = len(meas)
    x = np.arange(n)
    series = [("nominal EA", res.residuals_before, "#7f7f7f")]
    series.append(("identified EA", res.residuals, "#d62728"))
    if res.cv_residuals is not None:
        series.append(("identified EA, pose left out", res.cv_residuals, "#1f77b4"))
    width = 0.8 / len(series)
    for k, (label, r, color) in enumerate(series):
        norm = np.maximum(np.linalg.norm(r, axis=-1), 1e-4)
        ax.bar(x + (k - (len(series) - 1) / 2) * width, 1e3 * norm, width, label=label, color=color)
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xticklabels([f"{meas.labels[i]}\n{_SHORT.get(meas.model[i], '')}" for i in range(n)])
    ax.set_xlabel("measurement: pose and the model commanded (L massless, R1 hefty-r1, ...)")
    for i in np.flatnonzero(res.outliers):
        ax.annotate(
            "outlier",
            (i, 1e3 * np.linalg.norm(res.residuals[i])),
            ha="center",
            va="bottom",
            fontsize=7,
            color="#d62728",
        )
    ax.axhline(
        1e3 * res.outlier_limit,
        color="k",
        lw=0.8,
        ls="--",
        label="outlier limit (on the largest component, calibrated)",
    )
    ax.set_ylabel("|predicted - measured centre of mass| [mm]")
    ax.set_title(f"measured Table I poses: E = {study.E / 1e9:.3g} +/- {study.E_std / 1e9:.2g} GPa")
    # room above the tallest bar for the legend
    tallest = max(float(np.max(np.linalg.norm(r, axis=-1))) for _, r, _ in series)
    ax.set_ylim(top=1e3 * tallest * 60.0)
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    models = [m for m in study.poses_nominal.models if m in study.poses_calibrated.models]
    before = [1e3 * float(np.mean(study.poses_nominal.column("dX", m))) for m in models]
    after = [1e3 * float(np.mean(study.poses_calibrated.column("dX", m))) for m in models]
    y = np.arange(len(models))
    bx.barh(
        y + 0.2,
        np.maximum(before, _FLOOR),
        0.4,
        color="#e0e0e0",
        edgecolor="#7f7f7f",
        hatch="//",
        label="nominal EA",
    )
    bx.barh(
        y - 0.2,
        np.maximum(after, _FLOOR),
        0.4,
        color=[MODEL_STYLES[m]["color"] for m in models],
        label="identified EA",
    )
    bx.set_xscale("log")
    bx.set_yticks(y)
    bx.set_yticklabels([MODEL_LABELS.get(m, m) for m in models], fontsize=7)
    bx.invert_yaxis()
    bx.set_xlabel(f"simulated mean dX at the Table I poses [mm] (below {_FLOOR:g}: drawn at it)")
    bx.legend(fontsize=7)
    fig.tight_layout()
    return style.save(fig, path)
