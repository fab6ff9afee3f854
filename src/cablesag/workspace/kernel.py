"""The hot path of the workspace sweeps: wrench feasibility of a chunk of poses, compiled.

One call of `cablesag._core.statics.feasibility_batch` per chunk and orientation: for every
pose it builds the cables' chords and the massless or simplified system (eq. 20, 23) of each
wrench, factorises it once, and tests every set of bounds (the tension limits, raised and
lowered to the validity limits of eq. 25 and 36) with the exact feasibility test of
`cablesag.statics.distribution.feasible`. The kernel releases the GIL: the sweep's threads run
chunks side by side. Over swivel pulleys the exit points are the straight construction's, per
pose (docs/workspace.md: exact for the massless region, within a measured approximation for
the simplified ones).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cablesag import pulleys
from cablesag._core import statics as core
from cablesag._validation import FloatArray

__all__ = ["BoundSets", "bound_sets", "feasibility"]

_ANALYSIS_CODES = {"massless": core.MASSLESS, "simplified": core.SIMPLIFIED}


@dataclass(frozen=True, eq=False)
class BoundSets:
    """Sets of bounds a sweep tests, as the core takes them (one entry per set).

    Attributes
    ----------
    analyses : ndarray of int64, shape (K,)
        The analysis of each set (the core's MASSLESS or SIMPLIFIED).
    nu_min, eta_max : ndarray, shape (K,)
        Validity limits of each set [-] (NaN: none).
    """

    analyses: NDArray[np.int64]
    nu_min: FloatArray
    eta_max: FloatArray


def bound_sets(sets: Sequence[tuple[str, float | None, float | None]]) -> BoundSets:
    """`BoundSets` of (analysis, nu_min, eta_max) triples ("massless" or "simplified"; None:
    no limit)."""
    return BoundSets(
        analyses=np.array([_ANALYSIS_CODES[a] for a, _, _ in sets], dtype=np.int64),
        nu_min=np.array([np.nan if nu is None else nu for _, nu, _ in sets], dtype=np.float64),
        eta_max=np.array([np.nan if eta is None else eta for _, _, eta in sets], dtype=float),
    )


def feasibility(
    robot: Any,
    com: FloatArray,
    R: FloatArray,
    wrenches: FloatArray,
    sets: BoundSets,
    masks: NDArray[np.bool_],
    margins: FloatArray,
    *,
    margin: bool,
) -> None:
    """Update the masks and margins of a chunk of poses at one orientation, in place.

    Parameters
    ----------
    robot : Robot
    com : ndarray, shape (n, 3)
        Centre-of-mass positions [m], world frame.
    R : ndarray, shape (3, 3)
        The platform's orientation.
    wrenches : ndarray, shape (v, 6)
        External wrenches on the platform [N, N m] (moments about the platform origin): a
        pose counts for a set when it balances every one.
    sets : BoundSets
    masks : ndarray of bool, shape (K, n)
        ANDed with each set's feasibility.
    margins : ndarray, shape (K, n)
        With ``margin``, lowered to each set's Chebyshev margin [N] (-inf where the analysis is
        undefined: a vertical cable of the simplified analysis, or a singular matrix).
    margin : bool
        Compute the margins.
    """
    core.feasibility_batch(
        np.ascontiguousarray(robot.anchors)[None],
        np.ascontiguousarray(robot.attachments),
        np.ascontiguousarray(robot.com, dtype=np.float64),
        *pulleys.core_arrays(robot),
        np.ascontiguousarray(com, dtype=np.float64),
        np.ascontiguousarray(R, dtype=np.float64),
        np.ascontiguousarray(wrenches, dtype=np.float64),
        robot.w,
        robot.EA,
        robot.tension_min,
        robot.tension_max,
        sets.analyses,
        sets.nu_min,
        sets.eta_max,
        margin,
        masks,
        margins,
    )
