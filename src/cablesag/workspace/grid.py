"""Regular grids of centre-of-mass positions, generated chunk by chunk.

A `Grid` is three axes; its points are never all held in memory by the sweeps: `Grid.chunk`
builds the points of a range of flat indices, so that a grid of 1e7 points costs only its
result arrays.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cablesag._sizes import check_grid_axes, check_grid_points
from cablesag._validation import FloatArray, as_float_array, require_positive

__all__ = ["Grid", "make_grid"]

_AXES = ("x", "y", "z")


def _axis(name: str, values: ArrayLike) -> FloatArray:
    arr = as_float_array(name, values, unit="m")
    arr = np.atleast_1d(arr)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(
            f"{name} must be a non-empty 1-D array of coordinates [m], got shape {arr.shape}"
        )
    if arr.size > 1 and not np.all(np.diff(arr) > 0):
        raise ValueError(f"{name} must be strictly increasing [m], got {arr.tolist()}")
    return np.ascontiguousarray(arr)


@dataclass(frozen=True, eq=False)
class Grid:
    """A regular grid of positions, points in C order (x slowest, z fastest).

    Attributes
    ----------
    x, y, z : ndarray, shape (nx,), (ny,), (nz,)
        Coordinates along each world axis [m], strictly increasing.
    """

    x: FloatArray
    y: FloatArray
    z: FloatArray

    def __post_init__(self) -> None:
        for name in _AXES:
            object.__setattr__(self, name, _axis(name, getattr(self, name)))

    @property
    def shape(self) -> tuple[int, int, int]:
        """(nx, ny, nz)."""
        return (self.x.size, self.y.size, self.z.size)

    @property
    def size(self) -> int:
        """Number of points."""
        return self.x.size * self.y.size * self.z.size

    def spacing(self, axis: str) -> float:
        """Uniform step along ``axis`` [m] ("x", "y" or "z").

        Raises
        ------
        ValueError
            If the axis has a single value or is not evenly spaced (1e-9 relative).
        """
        values = getattr(self, axis)
        if values.size < 2:
            raise ValueError(f"grid axis {axis} has a single value {values.tolist()}: no spacing")
        steps = np.diff(values)
        if not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
            raise ValueError(f"grid axis {axis} is not evenly spaced, steps {steps.tolist()} [m]")
        return float(steps[0])

    @property
    def cell_area(self) -> float:
        """Area dx dy of one cell of a top-view slice [m^2]."""
        return self.spacing("x") * self.spacing("y")

    @property
    def cell_volume(self) -> float:
        """Volume dx dy dz of one cell [m^3]."""
        return self.cell_area * self.spacing("z")

    def chunk(self, start: int, stop: int) -> FloatArray:
        """Points of flat indices ``start`` to ``stop`` (excluded), shape (stop - start, 3) [m]."""
        if not 0 <= start <= stop <= self.size:
            raise ValueError(
                f"chunk bounds must satisfy 0 <= start <= stop <= {self.size}, "
                f"got start={start}, stop={stop}"
            )
        check_grid_points(stop - start)
        i, j, k = np.unravel_index(np.arange(start, stop), self.shape)
        return np.stack([self.x[i], self.y[j], self.z[k]], axis=-1)

    @property
    def points(self) -> FloatArray:
        """Every point, shape (size, 3) [m]; prefer `chunk` on large grids."""
        return self.chunk(0, self.size)

    def chunks(self, chunk_size: int) -> Iterator[tuple[int, int]]:
        """Flat index ranges (start, stop) of at most ``chunk_size`` points."""
        for start in range(0, self.size, chunk_size):
            yield start, min(start + chunk_size, self.size)


def make_grid(
    bounds: ArrayLike,
    step: ArrayLike,
    *,
    z: ArrayLike | None = None,
) -> Grid:
    """A grid spanning a box with a given step, optionally at chosen heights only.

    Parameters
    ----------
    bounds : array_like, shape (2, 3)
        Lower and upper corner of the box [m].
    step : float or array_like, shape (3,)
        Grid step along x, y, z [m], > 0. Each axis runs from its lower bound in whole steps
        up to the upper bound (included when it falls on a step, to 1e-9 of a step).
    z : array_like, optional
        Heights of top-view slices [m]; replaces the z axis of the box.

    Returns
    -------
    Grid

    Examples
    --------
    >>> g = make_grid([[0, 0, 0], [1, 2, 1]], 0.5, z=[0.25])
    >>> g.shape
    (3, 5, 1)
    """
    box = as_float_array("bounds", bounds, unit="m")
    if box.shape != (2, 3):
        raise ValueError(
            f"bounds must have shape (2, 3) (lower and upper corner), got shape {box.shape}"
        )
    if not np.all(box[1] >= box[0]):
        raise ValueError(f"bounds upper corner must be >= lower corner [m], got {box.tolist()}")
    steps = require_positive(
        "step", np.broadcast_to(as_float_array("step", step, unit="m"), (3,)), unit="m"
    )
    counts = [
        int(np.floor((hi - lo) / h + 1e-9)) + 1
        for lo, hi, h in zip(box[0], box[1], steps, strict=True)
    ]
    heights = None if z is None else _axis("z", z)
    if heights is not None:
        counts[2] = heights.size
    check_grid_axes(counts, steps.tolist())
    axes = [lo + h * np.arange(n) for lo, h, n in zip(box[0][:2], steps[:2], counts, strict=False)]
    axes.append(box[0, 2] + steps[2] * np.arange(counts[2]) if heights is None else heights)
    return Grid(*axes)
