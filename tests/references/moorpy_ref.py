"""MoorPy's elastic catenary as a reference, in cablesag's sign convention.

MoorPy's ``catenary`` has traps that this wrapper handles:

- it calls ``breakpoint()`` on some error paths: ``PYTHONBREAKPOINT=0`` makes that a no-op;
- a seabed is assumed unless ``CB`` is negative and deeper than both ends and the sag;
- its default ``Tol`` (1e-6) is an absolute error in metres: we pass 1e-12;
- near L0 = chord on light, stiff cables it silently returns a seabed or a weightless-spring
  approximation: a result counts only when ``ProfileType == 1`` and the Newton solve succeeded;
- it prints and warns on failure paths: both are silenced here.

MoorPy returns the forces on the end points: (H, V - w L0) at A and (-H, -V) at B, whichever end
is higher (it reverses the line internally when B is below A), so H = fAH and V = -fBV.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

os.environ["PYTHONBREAKPOINT"] = "0"

from moorpy.Catenary import catenary


@dataclass(frozen=True)
class MoorPyForward:
    """End forces of one cable from MoorPy, in cablesag's convention.

    ``H`` [N] horizontal tension, ``V`` [N] vertical tension at B along increasing arc length
    (A -> B), ``tension_A`` and ``tension_B`` [N], and ``ok``: False when MoorPy failed or fell
    back to an approximation (the forces are then NaN).
    """

    H: float
    V: float
    tension_A: float
    tension_B: float
    ok: bool


def moorpy_call(
    x_b: float, z_b: float, L0: float, EA: float, w: float, *, tol: float = 1e-12
) -> tuple[float, float, float, float, dict]:
    """Call MoorPy's ``catenary`` for a fully suspended line, silenced; raw outputs."""
    seabed = -(abs(z_b) + 2.0 * L0 + 1.0)
    with (
        contextlib.redirect_stdout(io.StringIO()),
        warnings.catch_warnings(),
        np.errstate(all="ignore"),
    ):
        warnings.simplefilter("ignore")
        fAH, fAV, fBH, fBV, info = catenary(
            float(x_b), float(z_b), float(L0), float(EA), float(w), CB=seabed, Tol=tol, MaxIter=200
        )
    return float(fAH), float(fAV), float(fBH), float(fBV), info


def moorpy_forward(
    x_b: float, z_b: float, L0: float, EA: float, w: float, *, tol: float = 1e-12
) -> MoorPyForward:
    """Forward elastic catenary by MoorPy for one cable.

    Parameters
    ----------
    x_b : float
        Horizontal span [m], > 0.
    z_b : float
        Height of B above A [m].
    L0 : float
        Unstrained length [m].
    EA : float
        Axial stiffness [N].
    w : float
        Weight per unit unstrained length [N/m], > 0.
    tol : float
        MoorPy's absolute tolerance on the end position [m].
    """
    nan = MoorPyForward(math.nan, math.nan, math.nan, math.nan, False)
    try:
        fAH, _fAV, _fBH, fBV, info = moorpy_call(x_b, z_b, L0, EA, w, tol=tol)
    except Exception:  # MoorPy raises its own CatenaryError and others on failure paths
        return nan
    solve = info.get("catenary")
    success = bool(solve.get("success", False)) if isinstance(solve, dict) else False
    if info.get("ProfileType") != 1 or not success or info.get("error", False):
        return nan
    H, V = fAH, -fBV
    if not (math.isfinite(H) and math.isfinite(V)):
        return nan
    return MoorPyForward(
        H=H,
        V=V,
        tension_A=math.hypot(H, V - w * L0),
        tension_B=math.hypot(H, V),
        ok=True,
    )


def moorpy_forward_batch(
    x_b: ArrayLike,
    z_b: ArrayLike,
    L0: ArrayLike,
    EA: ArrayLike,
    w: ArrayLike,
    *,
    tol: float = 1e-12,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.bool_],
]:
    """Loop of :func:`moorpy_forward` over broadcast arrays: (H, V, tension_A, tension_B, ok)."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x_b, z_b, L0, EA, w)))
    shape = arrays[0].shape
    out = np.full((4, *shape), np.nan)
    ok = np.zeros(shape, dtype=bool)
    for index in np.ndindex(shape):
        r = moorpy_forward(*(float(a[index]) for a in arrays), tol=tol)
        out[(slice(None), *index)] = (r.H, r.V, r.tension_A, r.tension_B)
        ok[index] = r.ok
    return out[0], out[1], out[2], out[3], ok
