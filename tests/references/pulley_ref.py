"""Two independent constructions of a straight cable leaving a swivel pulley.

- `caspr_exit`: the steps of CASPR's ``BaseRotatingPulleyAttachment.ComputePulleyLeavingLocation``
  (cross products for the plane and the centre, the tangent point from rho = r / |B - C|), in
  numpy, with the wrap angle measured over the full turn about the plane's normal (CASPR's own
  ``acos`` is wrong past 180 degrees).
- `tangency_exit`: the tangency condition (X - C) . (B - X) = 0 on the circle parametrised by
  its angle from the entry point, solved by ``scipy.optimize.brentq`` on a bracket found by
  sampling, keeping the root where the cable's direction of travel points at B.

Neither imports :mod:`cablesag`. Both take the anchor A (where the cable enters), the entry
direction e (any length), the radius r > 0 and B, all in metres, and return
(exit point (3,), wrap angle [rad] in [0, 2 pi), centre (3,)).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq


def caspr_exit(A, e, r, B):
    A, e, B = (np.asarray(v, dtype=float) for v in (A, e, B))
    n_plane = np.cross(e, B - A)
    n_unit = n_plane / np.linalg.norm(n_plane)
    v_fc = np.cross(n_plane, e)
    C = A + r * v_fc / np.linalg.norm(v_fc)
    rho = r / np.linalg.norm(B - C)
    X = C + rho**2 * (B - C) - rho * math.sqrt(1.0 - rho**2) * np.cross(n_unit, B - C)
    u, v = A - C, X - C
    wrap = math.atan2(np.dot(np.cross(u, v), n_unit), np.dot(u, v)) % (2.0 * math.pi)
    return X, wrap, C


def tangency_exit(A, e, r, B, *, samples=720):
    A, e, B = (np.asarray(v, dtype=float) for v in (A, e, B))
    e = e / np.linalg.norm(e)
    d = B - A
    perp = d - np.dot(d, e) * e
    towards = perp / np.linalg.norm(perp)
    C = A + r * towards
    u = -towards  # centre -> entry point; the cable runs from u towards e

    def point(t):
        return C + r * (math.cos(t) * u + math.sin(t) * e)

    def travel(t):
        return -math.sin(t) * u + math.cos(t) * e

    def tangency(t):
        X = point(t)
        return float(np.dot(X - C, B - X))

    grid = np.linspace(0.0, 2.0 * math.pi, samples + 1)
    ring = C + r * (np.cos(grid)[:, None] * u + np.sin(grid)[:, None] * e)
    values = np.einsum("ij,ij->i", ring - C, B - ring)
    for k in range(samples):
        if values[k] == 0.0 or values[k] * values[k + 1] < 0.0:
            t = brentq(tangency, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15, maxiter=200)
            if np.dot(B - point(t), travel(t)) > 0.0:
                return point(t), t % (2.0 * math.pi), C
    raise ValueError("no tangent point found")
