"""Figures of the paper's studies: Fig. 3 (trajectory), Fig. 4 (payload), Table I (poses).

Each figure shows dL (eq. 33) and dX (eq. 34) per model on log axes (the models span several
decades), and nu_max (eq. 35) and eta_max (eq. 36) on their own axes. ``plot_sagging_robot``
draws the robot at one pose with its cables drawn from their elastic-catenary profiles.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from cablesag.plotting import style

__all__ = [
    "MODEL_LABELS",
    "MODEL_STYLES",
    "plot_payload_study",
    "plot_poses_study",
    "plot_pulley_study",
    "plot_sagging_robot",
    "plot_trajectory_study",
]

#: Legend labels: the paper's names in brackets.
MODEL_LABELS = {
    "massless": "massless",
    "elastic": "elastic (eq. 32)",
    "hefty-r1": "hefty-r1 (Simplified$_{R1}$)",
    "hefty-r2": "hefty-r2 (Simplified$_{R2}$)",
    "hefty-r3": "hefty-r3 (eq. 31, order 3)",
    "elastic-catenary": "elastic catenary, simplified H (reference L0)",
    "exact": "exact analysis (elastic catenary)",
}
MODEL_STYLES: dict[str, dict[str, Any]] = {
    "massless": {"color": "#1f77b4", "linestyle": "-", "marker": "o", "lw": 3.2, "alpha": 0.55},
    "elastic": {"color": "#ff7f0e", "linestyle": "--", "marker": "s"},
    "hefty-r1": {"color": "#2ca02c", "linestyle": "-.", "marker": "^"},
    "hefty-r2": {"color": "#d62728", "linestyle": "-", "marker": "v"},
    "hefty-r3": {"color": "#9467bd", "linestyle": ":", "marker": "D"},
    "elastic-catenary": {"color": "#7f7f7f", "linestyle": "-", "marker": "x"},
    "exact": {"color": "#000000", "linestyle": ":", "marker": "+"},
}
#: nu_max and eta_max come from the static analysis that fed the model: one curve per analysis.
ANALYSIS_ROWS = {
    "massless": "massless analysis (massless, elastic)",
    "hefty-r2": "simplified analysis (hefty models)",
    "exact": "exact analysis",
}
_FLOOR = 1e-9  # [m] values below (solver precision) are drawn at this level on log axes
_F = TypeVar("_F", bound=Callable[..., Path])


def _styled(func: _F) -> _F:
    """Run a plotting function inside the cablesag matplotlib settings."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Path:
        with style.style():
            return func(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


def _log_positive(values: np.ndarray, floor: float = _FLOOR) -> np.ndarray:
    return np.maximum(np.asarray(values, dtype=float), floor)


def _present(table: Any, models: Sequence[str]) -> list[str]:
    return [m for m in models if m in table.models]


def _lines(
    ax: Axes, table: Any, x: str, y: str, models: Sequence[str], *, log: bool, markers: bool
) -> None:
    for model in models:
        look = dict(MODEL_STYLES.get(model, {}))
        if not markers:
            look.pop("marker", None)
        xs = table.column(x, model)
        ys = table.column(y, model)
        if log:
            ys = _log_positive(ys)
        look.setdefault("lw", 1.5)
        ax.plot(xs, ys, label=MODEL_LABELS.get(model, model), markersize=4, **look)
    if log:
        ax.set_yscale("log")
    ax.grid(True, which="major", alpha=0.4)
    ax.grid(True, which="minor", alpha=0.12)


def _indicators(ax_nu: Axes, ax_eta: Axes, table: Any, x: str, *, markers: bool) -> None:
    for model, label in ANALYSIS_ROWS.items():
        if model not in table.models:
            continue
        look = dict(MODEL_STYLES[model])
        if not markers:
            look.pop("marker", None)
        xs = table.column(x, model)
        look.setdefault("lw", 1.5)
        ax_nu.plot(xs, table.column("nu_max", model), label=label, markersize=4, **look)
        ax_eta.plot(xs, table.column("eta_max", model), label=label, markersize=4, **look)
    ax_nu.set_ylabel(r"$\nu_{max} = \max_i\, w x_{b,i} / H_i$  [-]")
    ax_eta.set_ylabel(r"$\eta_{max} = \max_i\, \tau_i / EA$  [-]")
    for ax in (ax_nu, ax_eta):
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize=8, loc="best")


def _accuracy_panels(
    fig: Figure, table: Any, x: str, xlabel: str, *, markers: bool
) -> tuple[Axes, Axes, Axes, Axes]:
    axes = fig.subplots(2, 2, sharex=True)
    ax_dl, ax_dx = axes[0]
    ax_nu, ax_eta = axes[1]
    dl_models = _present(table, [m for m in table.models if m != "elastic-catenary"])
    _lines(ax_dl, table, x, "dL", dl_models, log=True, markers=markers)
    ax_dl.set_ylabel(r"$dL = \max_i |L_{0,i} - L_{0,i}^{ref}|$  [m]")
    ax_dl.set_title("Differences in cable unstrained length (eq. 33)", fontsize=11)
    _lines(ax_dx, table, x, "dX", list(table.models), log=True, markers=markers)
    ax_dx.set_ylabel(r"$dX = \|X_{reached} - X_t\|$  [m]")
    ax_dx.set_title(
        "Position error of the centre of mass (eq. 34); below 1 nm drawn at 1 nm",
        fontsize=11,
    )
    _indicators(ax_nu, ax_eta, table, x, markers=markers)
    ax_nu.set_title(r"Sag indicator $\nu_{max}$ (eq. 35)", fontsize=11)
    ax_eta.set_title(r"Strain indicator $\eta_{max}$ (eq. 36)", fontsize=11)
    for ax in (ax_nu, ax_eta):
        ax.set_xlabel(xlabel)
    handles, labels = ax_dx.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.955), ncol=4, fontsize=9)
    return ax_dl, ax_dx, ax_nu, ax_eta


def _save(fig: Figure, path: str | Path) -> Path:
    return style.save(fig, path)


@_styled
def plot_trajectory_study(table: Any, path: str | Path) -> Path:
    """Fig. 3: dL, dX, nu_max and eta_max against time along the trajectory.

    Parameters
    ----------
    table : StudyTable
        Result of ``run_trajectory_study``.
    path : str or Path
        PNG file to write.

    Returns
    -------
    Path
        The file written.
    """
    fig = style.figure(figsize=(13, 8.5))
    s = table.settings
    axes = _accuracy_panels(fig, table, "t", "time t [s]", markers=False)
    # Waypoints: the platform is at rest at each of them.
    for k, tk in enumerate(s.get("waypoint_times", [])):
        for ax in axes:
            ax.axvline(tk, color="0.55", lw=0.8, ls=":", zorder=0)
        for ax in axes[:2]:
            ax.text(
                tk,
                0.985,
                f"W{k}",
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="top",
                fontsize=8,
                color="0.35",
            )
    fig.suptitle(
        f"Trajectory study (cf. Fig. 3): {s.get('robot', '')}, total mass "
        f"{s.get('mass', float('nan')):.0f} kg, orientation 0, "
        f"v_max {s.get('v_max', 0):g} m/s, a_max {s.get('a_max', 0):g} m/s$^2$, "
        f"smoothing {s.get('smoothing_time', 0):g} s",
        y=0.995,
        fontsize=12,
    )
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.07, top=0.86, wspace=0.22, hspace=0.25)
    return _save(fig, path)


@_styled
def plot_payload_study(table: Any, path: str | Path) -> Path:
    """Fig. 4: dL, dX, nu_max and eta_max against the total mass at a fixed centre of mass.

    Parameters
    ----------
    table : StudyTable
        Result of ``run_payload_study``.
    path : str or Path
        PNG file to write.

    Returns
    -------
    Path
        The file written.
    """
    fig = style.figure(figsize=(13, 8.5))
    com = table.settings.get("com", [np.nan] * 3)
    _accuracy_panels(fig, table, "mass", "total mass m_p [kg]", markers=len(table) < 200)
    fig.suptitle(
        f"Payload study (cf. Fig. 4): {table.settings.get('robot', '')}, centre of mass "
        f"P_c = ({com[0]:g}, {com[1]:g}, {com[2]:g}) m, orientation 0",
        y=0.995,
        fontsize=12,
    )
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.07, top=0.86, wspace=0.22, hspace=0.25)
    return _save(fig, path)


@_styled
def plot_poses_study(table: Any, path: str | Path, *, anchors: Any = None) -> Path:
    """Table I as a figure: dX per pose and model, nu_max and eta_max per pose, a top view.

    Parameters
    ----------
    table : StudyTable
        Result of ``run_poses_study``.
    path : str or Path
        PNG file to write.
    anchors : array_like, shape (m, 3), optional
        Exit points [m], drawn in the top view.

    Returns
    -------
    Path
        The file written.
    """
    models = list(table.models)
    ref = "hefty-r2" if "hefty-r2" in models else models[0]
    names = [str(n) for n in table.column("pose", ref)]
    k = np.arange(len(names))
    fig = style.figure(figsize=(14, 9))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.6, 1.0))
    ax_dx = fig.add_subplot(grid[0, :])
    width = 0.8 / max(len(models), 1)
    for j, model in enumerate(models):
        look = MODEL_STYLES.get(model, {})
        ax_dx.bar(
            k + (j - (len(models) - 1) / 2) * width,
            _log_positive(100 * table.column("dX", model), 100 * _FLOOR),
            width,
            color=look.get("color"),
            label=MODEL_LABELS.get(model, model),
        )
    ax_dx.set_yscale("log")
    ax_dx.set_xticks(k, names)
    ax_dx.set_ylabel("dX = |X_reached - X_t|  [cm]")
    ax_dx.set_title(
        "Position error of the centre of mass at each pose (eq. 34); below 1 nm drawn at 1 nm",
        fontsize=11,
    )
    ax_dx.grid(True, axis="y", which="major", alpha=0.4)
    ax_dx.legend(fontsize=8, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.08))

    ax_nu = fig.add_subplot(grid[1, 0])
    ax_eta = ax_nu.twinx()
    nu = table.column("nu_max", ref)
    eta = table.column("eta_max", ref)
    ax_nu.bar(k - 0.2, nu, 0.4, color="#2ca02c", label=r"$\nu_{max}$ (left axis)")
    ax_eta.bar(k + 0.2, eta, 0.4, color="#8c564b", label=r"$\eta_{max}$ (right axis)")
    ax_nu.set_xticks(k, names)
    ax_nu.set_ylabel(r"$\nu_{max}$ (eq. 35)  [-]", color="#2ca02c")
    ax_eta.set_ylabel(r"$\eta_{max}$ (eq. 36)  [-]", color="#8c564b")
    ax_nu.set_title("Validity indicators, simplified analysis", fontsize=11)
    h_nu, l_nu = ax_nu.get_legend_handles_labels()
    h_eta, l_eta = ax_eta.get_legend_handles_labels()
    ax_nu.legend(h_nu + h_eta, l_nu + l_eta, fontsize=8, loc="upper left")
    ax_nu.grid(True, axis="y", alpha=0.4)

    ax_top = fig.add_subplot(grid[1, 1])
    x = table.column("x", ref)
    y = table.column("y", ref)
    sc = ax_top.scatter(x, y, c=nu, cmap="viridis", s=60, zorder=3)
    for name, xi, yi in zip(names, x, y, strict=True):
        ax_top.annotate(name, (xi, yi), textcoords="offset points", xytext=(5, 4), fontsize=8)
    if anchors is not None:
        a = np.asarray(anchors, dtype=float)
        ax_top.scatter(a[:, 0], a[:, 1], marker="s", color="k", s=25)
    fig.colorbar(sc, ax=ax_top, label=r"$\nu_{max}$ [-]")
    ax_top.set_aspect("equal")
    ax_top.set_xlabel("x [m]")
    ax_top.set_ylabel("y [m]")
    ax_top.set_title(
        "Poses, top view (cf. Fig. 5)" + ("; squares: exit points" if anchors is not None else ""),
        fontsize=11,
    )
    ax_top.grid(True, alpha=0.3)
    s = table.settings
    fig.suptitle(
        f"Static poses (cf. Table I): {s.get('robot', '')}, total mass "
        f"{s.get('mass', float('nan')):.0f} kg, orientation 0",
        fontsize=12,
    )
    fig.subplots_adjust(left=0.06, right=0.95, bottom=0.06, top=0.92, wspace=0.25, hspace=0.45)
    return _save(fig, path)


@_styled
def plot_sagging_robot(
    robot: Any,
    position: Any,
    euler: Any,
    profiles: Any,
    path: str | Path,
    *,
    sag_scale: float = 1.0,
    title: str = "",
    path_points: Any = None,
) -> Path:
    """The robot at one pose with its cables drawn from their sagging profiles.

    Parameters
    ----------
    robot : Robot
        The robot.
    position : array_like, shape (3,)
        Platform origin [m].
    euler : array_like, shape (3,)
        Orientation, intrinsic X-Y-Z Euler angles [rad].
    profiles : array_like, shape (m, n, 3)
        Points along each cable, world frame [m] (sag already exaggerated by ``sag_scale``).
    path : str or Path
        PNG file to write.
    sag_scale : float
        Exaggeration of the sag in ``profiles``, stated in the figure [-].
    title : str
        Title above the figure.
    path_points : array_like, shape (K, 3), optional
        A path of the centre of mass drawn as a line [m].

    Returns
    -------
    Path
        The file written.
    """
    from cablesag.plotting import robot3d

    fig = style.figure(figsize=(10, 8))
    ax = fig.add_subplot(projection="3d")
    robot3d.draw_robot(ax, robot, position=position, euler=euler, profiles=profiles)
    ax.set_proj_type("ortho")  # no perspective: the near exit points do not look low
    ax.view_init(elev=12.0, azim=-62.0)
    if path_points is not None:
        p = np.asarray(path_points, dtype=float)
        ax.plot(
            p[:, 0], p[:, 1], p[:, 2], color="#d62728", lw=1.2, label="path of the centre of mass"
        )
        ax.legend(fontsize=8, loc="upper left")
    sag = "true scale" if sag_scale == 1 else f"sag exaggerated x{sag_scale:g}"
    fig.suptitle(f"{title}\ncables: elastic-catenary profiles, {sag}", fontsize=11)
    return _save(fig, path)


@_styled
def plot_pulley_study(study: Any, path: str | Path, *, models: Sequence[str] = ()) -> Path:
    """The pulley study (`cablesag.studies.pulleys`): dX per model at the Table I poses (top)
    and along the trajectory (bottom), with the pulleys ignored (left: point exit points'
    lengths drive the robot with pulleys) and modelled (right), on one log scale; the faint
    thin lines are each model's own error without pulleys (the paper's setting)."""
    names = list(models) or list(MODEL_STYLES)
    parts = [p for p in ("poses", "trajectory") if p in study.parts]
    fig = style.figure(figsize=(12.0, 4.0 * len(parts) + 1.2))
    axes = fig.subplots(len(parts), 2, squeeze=False, sharey=True)
    for row, name in enumerate(parts):
        part = study.parts[name]
        poses = name == "poses"
        x = np.arange(len(part["labels"])) if poses else np.asarray(part["labels"], float)
        for col, case in enumerate(("ignored", "modelled")):
            ax = axes[row, col]
            for m in names:
                st = dict(MODEL_STYLES.get(m, {}))
                if not poses:
                    st.pop("marker", None)
                faint = {"color": st.get("color"), "lw": 1.0, "alpha": 0.35}
                ax.plot(x, _log_positive(part["point"]["dX"][m]), **faint)
                ax.plot(x, _log_positive(part[case]["dX"][m]), label=MODEL_LABELS.get(m, m), **st)
            ax.set_yscale("log")
            ax.set_title(
                ("Table I poses" if poses else "trajectory")
                + (": pulleys ignored" if case == "ignored" else ": pulleys modelled")
            )
            if poses:
                ax.set_xticks(x, [str(v) for v in part["labels"]])
            else:
                ax.set_xlabel("t [s]")
            if col == 0:
                ax.set_ylabel("dX, centre of mass error [m]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize="small",
               title="faint thin lines: the same model without pulleys (the paper's setting); "
               "below 1e-9 m drawn at 1e-9 m")  # fmt: skip
    fig.suptitle(
        f"{study.robot}: error of the platform driven by each model's lengths, the pulleys "
        "ignored or modelled"
    )
    fig.subplots_adjust(bottom=0.17)
    return _save(fig, path)
