"""The inextensible catenary (eq. 10-17), in numerically stable form.

The inverse and forward formulas are the core's (``cablesag._core.cables``:
`catenary_inverse`, `catenary_forward`); the profile and the sag are numpy formulas on the
core's h = nu/2 and m = C1 + nu/2.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from cablesag._core import cables as core
from cablesag._core.special import shc_array
from cablesag.cables._base import (
    CableModel,
    ForwardResult,
    InverseResult,
    flat,
    forward_result,
    inverse_result,
)


def _shc(t):
    """sinh(t)/t of an array of any shape."""
    return shc_array(flat(t)).reshape(np.shape(t))


def _shape(x_b, z_b, H, w):
    """h = nu/2 and m = C1 + nu/2 of the catenaries (arrays of x_b's shape)."""
    h, m = core.catenary_shape_array(*(flat(a) for a in (x_b, z_b, H, w)))
    return h.reshape(x_b.shape), m.reshape(x_b.shape)


class Catenary(CableModel):
    """Inextensible catenary: V = H sinh(mu x_b + C1), L0 = (sinh C_b - sinh C1)/mu.

    Forward: a cable not longer than its chord has no solution (converged False; H and V are
    those of the tautest cable represented, sqrt(L0^2 - z_b^2)/x_b - 1 = 1e-15). A vertical
    cable (x_b = 0) longer than |z_b| folds: H = 0, V = w (L0 + z_b)/2. Inverse: a length or
    force beyond the floating-point range is `OUT_OF_DOMAIN`.
    """

    name: ClassVar[str] = "catenary"

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        values, counts = core.catenary_inverse_batch(*(flat(a) for a in (x_b, z_b, H, w)))
        return inverse_result(values, counts, H)

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        values, counts = core.catenary_forward_batch(*(flat(a) for a in (x_b, z_b, L0, w)))
        return forward_result(values, counts, x_b.shape)

    def _profile(self, x_b, z_b, H, EA, w, n):
        h, m = _shape(x_b, z_b, H, w)
        t = np.linspace(0.0, 1.0, n)
        x = x_b[..., None] * t
        hx = h[..., None] * t  # mu x / 2
        # z(x) = (cosh(mu x + C1) - cosh C1)/mu = x sinh(C1 + mu x/2) shc(mu x/2)
        z = x * np.sinh((m - h)[..., None] + hx) * _shc(hx)
        z[..., -1] = z_b
        return x, z

    def _sag(self, x_b, z_b, H, EA, w):
        h, m = _shape(x_b, z_b, H, w)
        mu = w / H
        # deepest point: slope sinh(mu x + C1) = z_b/x_b, mu x* = nu/2 + asinh(q) - asinh(q/s)
        q = z_b / x_b
        s = _shc(h)
        b = q / s
        num = q * q * (s * s - 1.0) / (s * s)
        den = q * np.sqrt(1.0 + b * b) + b * np.sqrt(1.0 + q * q)
        with np.errstate(divide="ignore", invalid="ignore"):
            gap = np.where(q != 0.0, np.arcsinh(num / np.where(q != 0.0, den, 1.0)), 0.0)
            xs = np.where(w > 0, x_b / 2.0 + gap / np.where(w > 0, mu, 1.0), 0.0)
        xs = np.clip(xs, 0.0, x_b)
        hx = 0.5 * mu * xs
        zs = xs * np.sinh(m - h + hx) * _shc(hx)
        return np.maximum(q * xs - zs, 0.0)
