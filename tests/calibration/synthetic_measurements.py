"""Synthetic measurements: a 'true' robot, commanded lengths, forward statics, noise.

The true robot differs from the nominal one by known parameters; the commanded lengths are
the nominal robot's (what a controller would send), the real lengths add the true offsets,
and the measured centre of mass is where forward statics puts the true robot, plus Gaussian
noise. Nothing here calls the calibration code.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

import cablesag


@dataclass
class Truth:
    """Known parameters of the true robot (None: as nominal)."""

    EA: Any = None  # float or (m,)
    w: float | None = None
    mass: float | None = None
    com_offset: Any = None  # (3,)
    length_offset: Any = None  # (m,)
    anchors: Any = None  # (m, 3)
    extra: dict[str, Any] = field(default_factory=dict)

    def robot(self, nominal: Any) -> Any:
        changes: dict[str, Any] = {}
        if self.EA is not None:
            changes["EA"] = self.EA
        if self.w is not None:
            changes["w"] = self.w
        if self.com_offset is not None:
            changes["com"] = np.asarray(nominal.com) + self.com_offset
        if self.anchors is not None:
            changes["anchors"] = self.anchors
        return nominal.replace(**changes) if changes else nominal


def ik_method(robot: Any) -> str:
    """The polygon method where it applies (m = dof + 2), the QP otherwise."""
    return "polygon" if robot.m == robot.dof + 2 else "qp"


def commanded_lengths(robot: Any, com: Any, *, mass: float, euler: Any = (0.0, 0.0, 0.0)) -> Any:
    """hefty-r2 lengths of the nominal robot: what a controller would command."""
    return cablesag.inverse_kinematics(
        robot,
        com=com,
        euler=euler,
        mass=mass,
        model="hefty-r2",
        method=ik_method(robot),
        nu_warn=np.inf,
        eta_warn=np.inf,
    )


def feasible_poses(robot: Any, n: int, rng: np.random.Generator, *, mass: float) -> np.ndarray:
    """n centres of mass inside the inner part of the workspace box where the IK is feasible."""
    box = np.asarray(robot.bounds, dtype=float)
    lo = box[0] + 0.2 * (box[1] - box[0])
    hi = box[1] - 0.2 * (box[1] - box[0])
    hi[2] = box[0, 2] + 0.5 * (box[1, 2] - box[0, 2])
    out: list[np.ndarray] = []
    while len(out) < n:
        com = rng.uniform(lo, hi, size=(4 * n, 3))
        ik = commanded_lengths(robot, com, mass=mass)
        out.extend(com[np.asarray(ik.feasible)])
    return np.array(out[:n])


@dataclass
class Synthetic:
    L0: np.ndarray  # commanded (N, m)
    com: np.ndarray  # commanded (N, 3)
    mass: np.ndarray  # given (N,)
    exact: np.ndarray  # noise-free measured centre of mass (N, 3)
    euler: np.ndarray  # noise-free orientation (N, 3)


def make(nominal: Any, truth: Truth, n: int, rng: np.random.Generator, *, mass: float) -> Synthetic:
    """Noise-free synthetic measurements of ``n`` poses."""
    com = feasible_poses(nominal, n, rng, mass=mass)
    L0 = commanded_lengths(nominal, com, mass=mass).L0
    true = truth.robot(nominal)
    real = L0 + (0.0 if truth.length_offset is None else np.asarray(truth.length_offset))
    m_true = mass if truth.mass is None else truth.mass
    fk = cablesag.forward_statics(true, real, mass=m_true, guess_com=com)
    assert fk.success, "synthetic forward statics failed"
    return Synthetic(
        L0=np.asarray(L0), com=com, mass=np.full(n, mass), exact=fk.com, euler=fk.euler
    )
