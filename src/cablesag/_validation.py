"""Input checks shared by every part of cablesag.

Every refusal is a ``ValueError`` whose text names the argument, the value given and what
is allowed, e.g. ``"EA must be > 0 [N], got -3.0 (at index 2)"``.

Three checks that every entry point shares:

- `as_float_array`: numbers only (text such as ``"8"`` and bools such as ``True``, which
  numpy would silently turn into 8.0 and 1.0, are refused);
- `total_mass`: a total moving mass is at least the platform's own mass;
- `check_memory`: a request whose arrays cannot fit in the memory available is refused
  before anything is allocated, saying how big it would be and what to change.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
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


_TEXT = (str, bytes, np.str_, np.bytes_)
_BOOL = (bool, np.bool_)


def not_a_number(value: Any) -> str | None:
    """Why ``value`` is no number or array of numbers although numpy would convert it.

    numpy reads the text ``"8"`` as 8.0 and ``True`` as 1.0; neither is a number that a user
    meant. Lists and tuples are searched element by element (``[1.0, True]`` converts to
    ``[1.0, 1.0]``); arrays by their dtype (and the elements of an object array).

    Returns
    -------
    str or None
        ``"text is not a number"``, ``"a bool is not a number"``, or None when ``value`` holds
        neither.
    """
    if isinstance(value, np.ndarray):
        kind = value.dtype.kind
        if kind in "US":
            return "text is not a number"
        if kind == "b":
            return "a bool is not a number"
        if kind != "O":
            return None
        return next(filter(None, map(not_a_number, value.flat)), None)
    if isinstance(value, _TEXT):
        return "text is not a number"
    if isinstance(value, _BOOL):
        return "a bool is not a number"
    if isinstance(value, list | tuple):
        for item in value:
            if isinstance(item, float | int) and not isinstance(item, bool):
                continue  # the common case, checked without a call
            why = not_a_number(item)
            if why is not None:
                return why
    return None


def as_float_array(
    name: str, value: ArrayLike, *, unit: str = "", finite: bool = True
) -> FloatArray:
    """Convert ``value`` to a float64 array, refusing text, bools and (by default) non-finite
    values.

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
    why = not_a_number(value)
    if why is not None:
        raise ValueError(
            f"{name} must be a real number or an array of real numbers{_unit(unit)}, "
            f"got {_shown(value)} ({why})"
        )
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be a real number or an array of real numbers{_unit(unit)}, got {value!r}"
        ) from exc
    if finite and not _all_finite(arr):
        raise ValueError(f"{name} must be finite{_unit(unit)}, {_where(arr, ~np.isfinite(arr))}")
    return arr


# Above this many elements the checks reduce the array (min, max) instead of building a mask
# of its size: a batch is checked before its memory is (no temporary as large as the input).
_STREAMED = 1 << 16


def _all_finite(arr: FloatArray) -> bool:
    if arr.size > _STREAMED:  # NaN propagates through min
        return bool(np.isfinite(arr.min()) and np.isfinite(arr.max()))
    return bool(np.isfinite(arr).all())


def _all_at_least(arr: FloatArray, bound: float, *, strict: bool) -> bool:
    """Every element > bound (strict) or >= bound; False for NaN."""
    if arr.size > _STREAMED:
        low = arr.min()
        return bool(low > bound if strict else low >= bound)
    return bool((arr > bound).all() if strict else (arr >= bound).all())


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def require_positive(name: str, arr: FloatArray, *, unit: str = "") -> FloatArray:
    """Refuse elements that are not strictly positive."""
    if not _all_at_least(arr, 0.0, strict=True):
        raise ValueError(f"{name} must be > 0{_unit(unit)}, {_where(arr, ~(arr > 0))}")
    return arr


def require_nonnegative(name: str, arr: FloatArray, *, unit: str = "") -> FloatArray:
    """Refuse negative elements."""
    if not _all_at_least(arr, 0.0, strict=False):
        raise ValueError(f"{name} must be >= 0{_unit(unit)}, {_where(arr, ~(arr >= 0))}")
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


def total_mass(robot: Any, mass: ArrayLike | None, *, name: str = "mass") -> FloatArray:
    """A total moving mass, checked against the robot's platform: None gives the platform's.

    The mass that the cables hold is the platform and its payload together, so it is never
    below the platform's own mass (a payload of 50 kg is ``mass = robot.mass + 50``).

    Parameters
    ----------
    robot : Robot
        Gives the platform's mass ``robot.mass`` [kg] and its name.
    mass : array_like, optional
        Total moving mass [kg], finite, >= ``robot.mass``.
    name : str
        Name of the argument in the error text.

    Returns
    -------
    ndarray
        The masses [kg], float64, of the shape given (0-d for None).
    """
    if mass is None:
        return np.asarray(float(robot.mass))
    if type(mass) is float and robot.mass <= mass < math.inf:  # one pose: no array checks
        return np.asarray(mass)
    arr = as_float_array(name, mass, unit="kg")
    if not _all_at_least(arr, robot.mass, strict=False):
        bad = ~(arr >= robot.mass)
        raise ValueError(
            f"{name} is the total moving mass (platform and payload) [kg] and must be >= the "
            f"platform's own mass {robot.mass:g} kg of robot {robot.name!r}, {_where(arr, bad)}"
        )
    return arr


# ---------------------------------------------------------------------------------------------
# Memory

#: Environment variable that caps the memory a request may use, in bytes or with a suffix
#: K, M, G or T (powers of 1024), e.g. ``CABLESAG_MEMORY_LIMIT=4G``.
MEMORY_LIMIT_VARIABLE = "CABLESAG_MEMORY_LIMIT"
_SUFFIXES = {"": 1, "K": 1024, "M": 1024**2, "G": 1024**3, "T": 1024**4}


def format_bytes(n: float) -> str:
    """A size in bytes as text with a binary unit, e.g. ``"1.27 TiB"``."""
    units = ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB")
    k = 0
    while n >= 1024 and k < len(units) - 1:
        n /= 1024
        k += 1
    return f"{n:.0f} bytes" if k == 0 else f"{n:.3g} {units[k]}"


def _limit_from_environment() -> int | None:
    text = os.environ.get(MEMORY_LIMIT_VARIABLE, "").strip().upper().removesuffix("B")
    if not text:
        return None
    suffix = text[-1] if text[-1] in _SUFFIXES else ""
    try:
        value = float(text[: len(text) - len(suffix)]) * _SUFFIXES[suffix]
    except ValueError:
        raise ValueError(
            f"${MEMORY_LIMIT_VARIABLE} must be a number of bytes, optionally with K, M, G or T, "
            f"got {os.environ[MEMORY_LIMIT_VARIABLE]!r}"
        ) from None
    if not value > 0 or not math.isfinite(value):
        raise ValueError(f"${MEMORY_LIMIT_VARIABLE} must be > 0, got {value!r}")
    return int(value)


def _read_int(path: str, key: str | None = None) -> int | None:
    """An integer from a file of /proc or /sys (the value after ``key``, or the whole file)."""
    try:
        text = Path(path).read_text()
    except OSError:
        return None
    if key is not None:
        for line in text.splitlines():
            if line.startswith(key):
                parts = line.split()
                return int(parts[1]) * (1024 if parts[-1] == "kB" else 1)
        return None
    text = text.strip()
    return int(text) if text.isdigit() else None


def available_memory() -> int | None:
    """Bytes that a request may allocate: ``$CABLESAG_MEMORY_LIMIT`` if set, else the memory
    available on this machine (Linux: MemAvailable, within the container's cgroup limit;
    elsewhere the physical memory), None when unknown."""
    own = _limit_from_environment()
    if own is not None:
        return own
    if sys.platform.startswith("linux"):
        free = _read_int("/proc/meminfo", "MemAvailable:")
        cap, used = (
            _read_int("/sys/fs/cgroup/memory.max"),
            _read_int("/sys/fs/cgroup/memory.current"),
        )
        if free is not None and cap is not None and used is not None:
            free = min(free, max(cap - used, 0))
        if free is not None:
            return free
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - platform dependent
        return None


#: Requests below this many bytes are not checked: they fit anywhere, and one pose of a
#: control loop must not pay for reading the system's memory figures.
SMALL_REQUEST = 16 * 1024**2


def check_memory(
    what: str | Callable[[], str], nbytes: float, advice: str | Callable[[], str]
) -> None:
    """Refuse a request whose arrays would not fit in the memory available.

    Parameters
    ----------
    what : str or callable
        The request, e.g. ``"a workspace grid of 2.7e+17 points"``.
    nbytes : float
        Its estimated memory [bytes].
    advice : str or callable
        What to change, e.g. ``"use a coarser step"``. Callables are called only to refuse.

    Raises
    ------
    ValueError
        When ``nbytes`` exceeds `available_memory` (or ``$CABLESAG_MEMORY_LIMIT``).
    """
    if nbytes <= SMALL_REQUEST:
        return
    budget = available_memory()
    if budget is None or nbytes <= budget:
        return
    if callable(what):
        what = what()
    if callable(advice):
        advice = advice()
    source = (
        f"the {MEMORY_LIMIT_VARIABLE} limit"
        if os.environ.get(MEMORY_LIMIT_VARIABLE)
        else "the memory available"
    )
    raise ValueError(
        f"{what} would need about {format_bytes(nbytes)} of memory, more than {source} "
        f"({format_bytes(budget)}): {advice}"
    )
