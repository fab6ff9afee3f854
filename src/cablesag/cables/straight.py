"""Straight-cable models: ``massless`` (rigid) and ``elastic`` (eq. 32).

The formulas are the core's (``cablesag._core.cables``: `straight_inverse`,
`elastic_forward`).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cablesag._core import cables as core
from cablesag.cables._base import (
    CableModel,
    ForwardResult,
    InverseResult,
    flat,
    forward_result,
    inverse_result,
)


def _line(x_b, z_b, n):
    t = np.linspace(0.0, 1.0, n)
    return x_b[..., None] * t, z_b[..., None] * t


class Massless(CableModel):
    """Massless, rigid cable: the straight chord, (H, V) along it, L0 = L.

    There is no forward problem: a rigid cable's tension is not set by its length.
    """

    name: ClassVar[str] = "massless"
    has_forward: ClassVar[bool] = False
    elastic: ClassVar[bool] = False

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        values, counts = core.straight_inverse_batch(
            *(flat(a) for a in (x_b, z_b, H, EA)), self.elastic
        )
        return inverse_result(values, counts, H)

    def _profile(self, x_b, z_b, H, EA, w, n):
        return _line(x_b, z_b, n)

    def _sag(self, x_b, z_b, H, EA, w):
        return np.zeros(x_b.shape)


class Elastic(Massless):
    """Massless elastic cable: the straight chord, L0 = L / (1 + tension/EA) (eq. 32).

    Forward: taut when L > L0, tension EA (L/L0 - 1) along the chord; a slack cable
    (L <= L0) has zero forces and counts as converged.
    """

    name: ClassVar[str] = "elastic"
    has_forward: ClassVar[bool] = True
    elastic: ClassVar[bool] = True

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        values, counts = core.elastic_forward_batch(*(flat(a) for a in (x_b, z_b, L0, EA)))
        return forward_result(values, counts, x_b.shape)
