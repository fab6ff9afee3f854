"""A small shared style, so that every figure of cablesag looks alike.

Use `figure` for a new figure in the house style and `save` to write it; colours for the
recurring elements (cables, frame, platform) are named here once.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, cast

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

__all__ = [
    "AXIS_COLORS",
    "CABLE_COLORS",
    "FRAME_COLOR",
    "PLATFORM_COLOR",
    "RC",
    "cable_color",
    "figure",
    "save",
    "style",
]

#: Matplotlib settings of every cablesag figure: legible at 100 % on a screen and in print.
RC: dict[str, Any] = {
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.4,
    "savefig.dpi": 150,
    "savefig.bbox": "tight",
    "figure.dpi": 100,
}

#: One colour per cable, cycling (Okabe-Ito, with brown for its pale yellow).
CABLE_COLORS = (
    "#0072B2",
    "#D55E00",
    "#009E73",
    "#CC79A7",
    "#E69F00",
    "#56B4E9",
    "#000000",
    "#8C564B",
)
FRAME_COLOR = "#7f7f7f"
PLATFORM_COLOR = "#4d4d4d"
#: Colours of the x, y and z axes of a frame.
AXIS_COLORS = ("#d62728", "#2ca02c", "#1f77b4")


def cable_color(i: int) -> str:
    """Colour of cable ``i`` (0-based)."""
    return CABLE_COLORS[i % len(CABLE_COLORS)]


@contextmanager
def style() -> Iterator[None]:
    """Context in which matplotlib uses the cablesag settings `RC`."""
    with plt.rc_context(cast(Any, RC)):
        yield


def figure(*, figsize: tuple[float, float] = (8.0, 6.0), **kwargs: Any) -> Figure:
    """A new figure in the cablesag style (not registered with pyplot, so nothing leaks).

    Parameters
    ----------
    figsize : tuple of float
        Width and height [inch].
    **kwargs
        Passed to `matplotlib.figure.Figure`.
    """
    with style():
        return Figure(figsize=figsize, **kwargs)


def save(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` (PNG, SVG or PDF by suffix), creating the folder; atomically
    (a temporary file renamed into place, ``cablesag.output.atomic_path``).

    Parameters
    ----------
    fig : Figure
        The figure.
    path : str or Path
        The file.

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    if path.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise ValueError(f"path must end in .png, .svg or .pdf, got {str(path)!r}")
    from cablesag.output import atomic_path

    with style(), atomic_path(path) as tmp:
        fig.savefig(tmp)
    return path
