"""Independent evaluations for the sagging cable over a pulley (no :mod:`cablesag` inside).

- `irvine_end`: the end point of a cable from its forces, Irvine's plain equations (the
  catenary's without the elastic terms) at 50 digits;
- `eq31_length`: the paper's eq. 31 to order 1, 2 or 3 in its plain form (C1 from eq. 15), at
  50 digits;
- `pulley_centre`, `circle_tangent`, `free_span_direction`, `angle`: the geometry of a cable
  leaving a swivel pulley, from the anchor A, the entry direction e (the swivel axis), the
  radius r and the exit point X.
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np

Z = np.array([0.0, 0.0, 1.0])


def irvine_end(H, V, L0, EA, w, *, elastic=True):
    """End point (x, z) [m] of a cable from its A end with the forces (H, V) [N] at B."""
    with mp.workdps(50):
        H, V, L0, EA, w = (mp.mpf(float(v)) for v in (H, V, L0, EA, w))
        b = V - w * L0
        x = (H / w) * (mp.asinh(V / H) - mp.asinh(b / H))
        z = (mp.sqrt(H**2 + V**2) - mp.sqrt(H**2 + b**2)) / w
        if elastic:
            x += H * L0 / EA
            z += (V * L0 - w * L0**2 / 2) / EA
        return float(x), float(z)


def eq31_length(x_b, z_b, H, EA, w, order):
    """Eq. 31 to ``order`` (1, 2, 3) for the span (x_b, z_b) [m] and H [N], in m."""
    with mp.workdps(50):
        x_b, z_b, H, EA, w = (mp.mpf(float(v)) for v in (x_b, z_b, H, EA, w))
        mu = w / H
        C1 = mp.asinh(mu * z_b / (2 * mp.sinh(mu * x_b / 2))) - mu * x_b / 2
        Cb = mu * x_b + C1

        def d(k):
            return (mp.sinh(k * Cb) - mp.sinh(k * C1)) / (k * mu)

        L0 = d(1)
        if order >= 2:
            L0 -= H / (2 * EA) * (x_b + d(2))
        if order >= 3:
            L0 += (H / EA) ** 2 / 4 * (3 * d(1) + d(3))
        return float(L0)


def angle(u, v):
    """Angle between two 3-vectors [rad]."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    return math.atan2(float(np.linalg.norm(np.cross(u, v))), float(u @ v))


def pulley_centre(A, e, r, X):
    """The centre of the pulley whose circle through A (centre r from A, across the axis)
    holds X."""
    A, e, X = (np.asarray(v, float) for v in (A, e, X))
    across = (X - A) - ((X - A) @ e) * e
    return A + r * across / np.linalg.norm(across)


def circle_tangent(A, e, C, wrap):
    """The circle's direction of travel at the wrap angle from A (centre C, axis e)."""
    A, e, C = (np.asarray(v, float) for v in (A, e, C))
    n = (C - A) / np.linalg.norm(C - A)
    return math.sin(wrap) * n + math.cos(wrap) * e


def free_span_direction(X, B, H, V_A):
    """Direction (not unit) of a cable at its A end X towards B: H horizontally, V_A up."""
    d = np.asarray(B, float) - np.asarray(X, float)
    h = np.array([d[0], d[1], 0.0]) / math.hypot(d[0], d[1])
    return H * h + V_A * Z
