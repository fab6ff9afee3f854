"""Irvine's elastic catenary (eq. 1-3): the reference model, forward and inverse.

The formulas are the core's (``cablesag._core.cables``: `irvine`, the forward Newton, the
inverse in angle form, the closed forms), written without cancellation and, where possible,
without dividing by H, so that taut, light, stiff and vertical cables keep all their digits
(see docs/cables.md). This module checks nothing that `CableModel` has checked: it flattens,
calls a batch kernel and reshapes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from cablesag._core import cables as core
from cablesag._validation import FloatArray
from cablesag.cables._base import (
    NO_GUESS,
    CableModel,
    ForwardResult,
    InverseResult,
    flat,
    forward_result,
    inverse_result,
)


@dataclass(frozen=True)
class IrvineEvaluation:
    """End point of a cable for given end forces, and its compliance.

    ``x``, ``z`` [m]: end point B; ``dx_dH``, ``dx_dV`` (= ``dz_dH``), ``dz_dV`` [m/N]: the
    compliance matrix d(x, z)/d(H, V) at fixed L0; ``dx_dL0``, ``dz_dL0`` [-]: d(x, z)/d(L0) at
    fixed (H, V); ``tension_A``, ``tension_B`` [N].
    """

    x: FloatArray
    z: FloatArray
    dx_dH: FloatArray
    dx_dV: FloatArray
    dz_dV: FloatArray
    dx_dL0: FloatArray
    dz_dL0: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray


def irvine(
    H: ArrayLike, V: ArrayLike, L0: ArrayLike, EA: ArrayLike, w: ArrayLike
) -> IrvineEvaluation:
    """Evaluate Irvine's equations and their derivatives (vectorised, stable forms).

    Parameters
    ----------
    H : array_like
        Horizontal tension [N], >= 0 (H = 0 only for a cable that is straight or folded
        vertically).
    V : array_like
        Vertical tension at B along increasing arc length [N].
    L0 : array_like
        Unstrained length [m], > 0.
    EA : array_like
        Axial stiffness [N], > 0.
    w : array_like
        Weight per unit unstrained length [N/m], >= 0.

    Returns
    -------
    IrvineEvaluation
        Arrays of the broadcast shape.
    """
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (H, V, L0, EA, w)))
    shape = arrays[0].shape
    values = core.irvine_batch(*(flat(a) for a in arrays)).reshape(9, *shape)
    return IrvineEvaluation(*values)


class ElasticCatenary(CableModel):
    """Irvine's elastic catenary (eq. 1-3), the reference model.

    Forward: Newton on (log H, V) with the analytic compliance, from an elastic-parabola or
    inextensible-catenary start (or ``H0``/``V0``). Vertical (x_b = 0) and weightless
    (w = 0) cables use closed forms; a slack weightless cable has zero forces (converged).
    Where it does not converge, H and V are the last iterate. Inverse: Newton in angle form;
    a length or force beyond the floating-point range is `OUT_OF_DOMAIN`.
    """

    name: ClassVar[str] = "elastic-catenary"

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        H0, V0 = (NO_GUESS, NO_GUESS) if guess is None else guess
        values, counts = core.elastic_catenary_forward_batch(
            *(flat(a) for a in (x_b, z_b, L0, EA, w)), H0, V0, tol, max_iter
        )
        return forward_result(values, counts, x_b.shape)

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        values, counts = core.elastic_catenary_inverse_batch(
            *(flat(a) for a in (x_b, z_b, H, EA, w))
        )
        return inverse_result(values, counts, H)

    def _profile(self, x_b, z_b, H, EA, w, n):
        inv = self._inverse(x_b, z_b, H, EA, w)
        s = np.linspace(0.0, 1.0, n) * inv.L0[..., None]
        vs = inv.V[..., None] - w[..., None] * (inv.L0[..., None] - s)
        ev = irvine(H[..., None], vs, np.where(s > 0, s, 1.0), EA[..., None], w[..., None])
        x = np.where(s > 0, ev.x, 0.0)
        z = np.where(s > 0, ev.z, 0.0)
        x[..., -1] = x_b
        z[..., -1] = z_b
        return x, z

    def _sag(self, x_b, z_b, H, EA, w):
        inv = self._inverse(x_b, z_b, H, EA, w)
        # deepest point below the chord: where the slope V(s)/H equals the chord's z_b/x_b
        s = inv.L0 - (inv.V - H * z_b / x_b) / np.where(w > 0, w, 1.0)
        s = np.clip(np.where(w > 0, s, 0.0), 0.0, inv.L0)
        vs = inv.V - w * (inv.L0 - s)
        ev = irvine(H, vs, np.where(s > 0, s, 1.0), EA, w)
        xs = np.where(s > 0, ev.x, 0.0)
        zs = np.where(s > 0, ev.z, 0.0)
        return np.maximum(z_b / x_b * xs - zs, 0.0)
