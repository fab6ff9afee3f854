"""Independent references for the workspace tests: the equilibrium built from
`cablesag.geometry` as the glossary states it, and feasibility by scipy's HiGHS LP per pose."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from scipy import sparse
from scipy.optimize import linprog

from cablesag import geometry as geo
from cablesag.robot import Robot, load_robot


@pytest.fixture(scope="session")
def cogiro() -> Robot:
    return load_robot("cogiro")


def reference_system(
    robot: Robot,
    com: np.ndarray,
    *,
    analysis: str,
    euler=(0.0, 0.0, 0.0),
    mass: float | None = None,
    applied=None,
) -> tuple[np.ndarray, np.ndarray, object]:
    """(A, f, geometry) of the massless (W t = -w_ext) or simplified (eq. 23) equilibrium."""
    position = geo.position_from_com(robot, com, euler)
    g = geo.cable_geometry(robot, position, euler)
    W = geo.wrench_matrix(g)
    w_ext = geo.external_wrench(robot, euler, mass=mass, applied=applied)
    if analysis == "massless":
        return W, np.broadcast_to(-w_ext, (*W.shape[:-2], 6)), g
    A = W * (g.L / g.x_b)[..., None, :]
    half = 0.5 * robot.w * g.L
    ez = np.array([0.0, 0.0, 1.0])
    column = np.concatenate([np.broadcast_to(ez, g.Rb.shape), np.cross(g.Rb, ez)], axis=-1)
    f = -w_ext + np.einsum("...i,...ik->...k", half, column)
    return A, f, g


def lp_feasible(A: np.ndarray, f: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """HiGHS feasibility of A t = f, lower <= t <= upper (one pose)."""
    m = A.shape[-1]
    res = linprog(
        np.zeros(m), A_eq=A, b_eq=f, bounds=np.stack([lower, upper], axis=1), method="highs"
    )
    assert res.status in (0, 2), res.message
    return bool(res.status == 0)


def lp_margin(A: np.ndarray, f: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Largest s with A t = f and lower + s <= t <= upper - s (HiGHS, one pose)."""
    m = A.shape[-1]
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_eq = np.concatenate([A, np.zeros((A.shape[0], 1))], axis=1)
    eye = np.eye(m)
    ones = np.ones((m, 1))
    A_ub = np.block([[-eye, ones], [eye, ones]])
    b_ub = np.concatenate([-lower, upper])
    res = linprog(
        c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=f, bounds=[(None, None)] * (m + 1), method="highs"
    )
    assert res.status == 0, res.message
    return float(res.x[-1])


def lp_violations(
    A: np.ndarray, f: np.ndarray, lower: np.ndarray, upper: np.ndarray, *, block: int = 500
) -> np.ndarray:
    """Per pose, the least equilibrium violation sum |A t - f|_1 over lower <= t <= upper
    (HiGHS phase-1 LP): zero exactly where the pose is feasible.

    The poses' LPs share no variable or constraint and the objective is the sum of their
    violations, so the joint optimum is every pose's own: ``block`` poses per HiGHS solve.
    """
    n, _, m = A.shape
    lower = np.broadcast_to(lower, (n, m))
    upper = np.broadcast_to(upper, (n, m))
    out = np.empty(n)
    for s in range(0, n, block):
        b = slice(s, min(s + block, n))
        out[b] = _violations(A[b], f[b], lower[b], upper[b])
    return out


def _violations(A, f, lower, upper):
    n, rows, m = A.shape
    nv = m + 2 * rows  # per pose: t, then e+ and e- with A t + e+ - e- = f
    eye = np.broadcast_to(np.eye(rows), (n, rows, rows))
    block = np.concatenate([A, eye, -eye], axis=2)
    r = np.arange(n)[:, None, None] * rows + np.arange(rows)[None, :, None]
    c = np.arange(n)[:, None, None] * nv + np.arange(nv)[None, None, :]
    r, c = np.broadcast_arrays(r, c)
    M = sparse.csr_matrix((block.ravel(), (r.ravel(), c.ravel())), shape=(n * rows, n * nv))
    cost = np.zeros((n, nv))
    cost[:, m:] = 1.0
    lo = np.zeros((n, nv))
    hi = np.full((n, nv), np.inf)
    lo[:, :m], hi[:, :m] = lower, upper
    res = linprog(
        cost.ravel(),
        A_eq=M,
        b_eq=f.ravel(),
        bounds=np.stack([lo.ravel(), hi.ravel()], 1),
        method="highs-ds",
    )
    assert res.status == 0, res.message
    return res.x.reshape(n, nv)[:, m:].sum(axis=1)


@pytest.fixture(scope="session")
def lp() -> dict[str, Callable]:
    return {
        "system": reference_system,
        "feasible": lp_feasible,
        "margin": lp_margin,
        "violations": lp_violations,
    }
