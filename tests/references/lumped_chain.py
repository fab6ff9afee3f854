"""A lumped-mass chain: N elastic segments, the weight lumped at the nodes.

Segment j (j = 1..N from A) has unstrained length L0/N and stiffness EA; each interior node
carries the weight w L0/N of the two half segments around it, and the half segments at the ends
rest on the supports. Equilibrium of the nodes from B backwards gives the force in segment j:
(H, V_j) with V_j = V - w L0 (N - j + 1/2)/N, V the vertical tension of the continuous cable at B
(the midpoint of the last segment sits w L0/(2N) below B). Each segment stretches to
(L0/N)(1 + T_j/EA) along its force, so B is the sum of the segment vectors; Newton on (H, V)
makes that sum land on (x_b, z_b). The end forces are those of a midpoint rule applied to
Irvine's integrals, so they converge to the elastic catenary as O(1/N^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ChainSolution:
    """End forces [N] of the chain, the nodes [m] (shape (N + 1, 2)) and Newton's iterations."""

    H: float
    V: float
    tension_A: float
    tension_B: float
    nodes: np.ndarray
    iterations: int


def _end_point(H, V, L0, EA, w, n):
    """End point B [m] of the chain for the forces (H, V), and d(B)/d(H, V)."""
    j = np.arange(1, n + 1)
    Vj = V - w * L0 * (n - j + 0.5) / n
    T = np.hypot(H, Vj)
    seg = L0 / n
    x = seg * np.sum(H / T + H / EA)
    z = seg * np.sum(Vj / T + Vj / EA)
    T3 = T**3
    jac = seg * np.array(
        [
            [np.sum(Vj**2 / T3) + n / EA, np.sum(-H * Vj / T3)],
            [np.sum(-H * Vj / T3), np.sum(H**2 / T3) + n / EA],
        ]
    )
    return np.array([x, z]), jac, Vj, T


def solve(
    x_b: float,
    z_b: float,
    L0: float,
    EA: float,
    w: float,
    n: int,
    *,
    guess: tuple[float, float] | None = None,
    max_iter: int = 200,
) -> ChainSolution:
    """Static equilibrium of the chain of ``n`` segments between A = 0 and B = (x_b, z_b).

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
        Weight per unit unstrained length [N/m].
    n : int
        Number of segments.
    guess : (float, float), optional
        Start (H, V) [N]; default: a parabolic (Peyrot-Goulois) estimate.
    """
    target = np.array([x_b, z_b], dtype=float)
    chord = math.hypot(x_b, z_b)
    if guess is None:
        if L0 <= chord:
            lam = 0.2
        else:
            lam = math.sqrt(3.0 * ((L0**2 - z_b**2) / x_b**2 - 1.0))
        H = max(0.5 * w * x_b / lam, 1e-9 * (w * L0 + 1.0))
        V = 0.5 * w * (z_b / math.tanh(lam) + L0)
    else:
        H, V = float(guess[0]), float(guess[1])
    iteration = 0
    while iteration < max_iter:
        iteration += 1
        point, jac, _, _ = _end_point(H, V, L0, EA, w, n)
        err = point - target
        if np.max(np.abs(err)) <= 1e-14 * (chord + L0):
            break
        # Newton on (log H, V) keeps H > 0
        jac_log = jac * np.array([H, 1.0])
        du, dV = np.linalg.solve(jac_log, -err)
        H *= math.exp(max(min(du, 1.0), -1.0))
        V += dV
    else:  # no break: not converged
        raise RuntimeError(
            f"lumped chain did not converge for x_b={x_b}, z_b={z_b}, L0={L0}, EA={EA}, w={w}, "
            f"n={n}"
        )
    _, _, Vj, T = _end_point(H, V, L0, EA, w, n)
    seg = L0 / n * (1.0 / T + 1.0 / EA)
    steps = np.stack([H * seg, Vj * seg], axis=1)
    nodes = np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])
    return ChainSolution(
        H=H,
        V=V,
        tension_A=math.hypot(H, V - w * L0),
        tension_B=math.hypot(H, V),
        nodes=nodes,
        iterations=iteration,
    )
