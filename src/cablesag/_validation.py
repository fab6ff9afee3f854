"""Input checks shared by every part of cablesag.

Every refusal is a ``ValueError`` whose text names the argument, the value given and what
is allowed, e.g. ``"EA must be > 0 [N], got -3.0 (at index 2)"``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def _where(arr: NDArray[Any], bad: NDArray[np.bool_]) -> str:
    """Describe the first offending element of ``arr`` (value and index)."""
    if arr.ndim == 0:
        return f"got {arr.item()!r}"
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    shown = index[0] if len(index) == 1 else index
    return f"got {arr[index].item()!r} (at index {shown})"


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def as_float_array(
    name: str, value: ArrayLike, *, unit: str = "", finite: bool = True
) -> FloatArray:
    """Convert ``value`` to a float64 array, refusing text and (by default) non-finite values.

    Parameters
    ----------
    name : str
        Name of the argument, used in the error text.
    value : array_like
        The value to convert.
    unit : str
        Unit shown in the error text, e.g. ``"N"``.
    finite : bool
        Refuse NaN and infinities.
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be a real number or an array of real numbers{_unit(unit)}, got {value!r}"
        ) from exc
    if finite:
        bad = ~np.isfinite(arr)
        if bad.any():
            raise ValueError(f"{name} must be finite{_unit(unit)}, {_where(arr, bad)}")
    return arr


def require_positive(name: str, arr: FloatArray, *, unit: str = "") -> FloatArray:
    """Refuse elements that are not strictly positive."""
    bad = ~(arr > 0)
    if bad.any():
        raise ValueError(f"{name} must be > 0{_unit(unit)}, {_where(arr, bad)}")
    return arr


def require_nonnegative(name: str, arr: FloatArray, *, unit: str = "") -> FloatArray:
    """Refuse negative elements."""
    bad = ~(arr >= 0)
    if bad.any():
        raise ValueError(f"{name} must be >= 0{_unit(unit)}, {_where(arr, bad)}")
    return arr


def require_shape(name: str, arr: NDArray[Any], trailing: Sequence[int], *, what: str = "") -> None:
    """Refuse an array whose trailing axes are not ``trailing`` (leading axes are a batch)."""
    trailing = tuple(trailing)
    if arr.ndim < len(trailing) or arr.shape[arr.ndim - len(trailing) :] != trailing:
        expected = ", ".join(["..."] + [str(n) for n in trailing])
        extra = f" ({what})" if what else ""
        raise ValueError(f"{name} must have shape ({expected}){extra}, got shape {arr.shape}")


def broadcast(**arrays: FloatArray) -> list[FloatArray]:
    """Broadcast named arrays together, naming them all when their shapes clash."""
    try:
        return list(np.broadcast_arrays(*arrays.values()))
    except ValueError as exc:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise ValueError(f"shapes do not broadcast together: {shapes}") from exc


def check_choice(name: str, value: str, allowed: Sequence[str]) -> str:
    """Refuse a string option that is not one of ``allowed``."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value
