"""Straight-cable models: ``massless`` (rigid) and ``elastic`` (eq. 32)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cablesag.cables._base import CONVERGED, CableModel, ForwardResult, InverseResult
from cablesag.cables.elastic_catenary import straight_elastic


def _line(x_b, z_b, n):
    t = np.linspace(0.0, 1.0, n)
    return x_b[..., None] * t, z_b[..., None] * t


class Massless(CableModel):
    """Massless, rigid cable: the straight chord, (H, V) along it, L0 = L.

    There is no forward problem: a rigid cable's tension is not set by its length.
    """

    name: ClassVar[str] = "massless"
    has_forward: ClassVar[bool] = False

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        chord = np.hypot(x_b, z_b)
        T = H * chord / x_b
        return InverseResult(
            L0=chord,
            V=H * z_b / x_b,
            H=H,
            tension_A=T,
            tension_B=T.copy(),
            converged=np.ones(x_b.shape, dtype=bool),
            iterations=np.zeros(x_b.shape, dtype=np.int64),
        )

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

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        r = super()._inverse(x_b, z_b, H, EA, w)
        L0 = r.L0 / (1.0 + r.tension_B / EA)
        return InverseResult(
            L0=L0,
            V=r.V,
            H=H,
            tension_A=r.tension_A,
            tension_B=r.tension_B,
            converged=r.converged,
            iterations=r.iterations,
        )

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        H, V, dh_dx, dh_dz, dv_dz = straight_elastic(x_b, z_b, L0, EA)
        T = np.hypot(H, V)
        return ForwardResult(
            H=H,
            V=V,
            converged=np.ones(x_b.shape, dtype=bool),
            tension_A=T,
            tension_B=T.copy(),
            iterations=np.zeros(x_b.shape, dtype=np.int64),
            dH_dx=dh_dx,
            dH_dz=dh_dz,
            dV_dx=dh_dz.copy(),
            dV_dz=dv_dz,
            status=np.full(x_b.shape, CONVERGED, dtype=np.int64),
        )
