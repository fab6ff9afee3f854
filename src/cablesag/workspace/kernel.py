"""The hot path of the workspace sweeps: cable geometry and equilibrium of a chunk of poses.

Cables on axis 0 and poses last, so that every operation of the sweep is one vectorised loop
over the chunk. The simplified system itself is `cablesag.statics.analysis.simplified_system`
and the feasibility test `cablesag.statics.distribution.batch_null_space` and
`batch_feasible`, both called on these arrays without copies of the matrices.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from cablesag._validation import FloatArray
from cablesag.statics.analysis import X_B_MIN
from cablesag.statics.analysis import simplified_system as _simplified

__all__ = ["CableArrays", "massless_system", "simplified_system"]


class _Chords(NamedTuple):
    """Cables-last views of a `CableArrays`, as `simplified_system` reads a geometry."""

    x_b: FloatArray  # (n, m)
    L: FloatArray  # (n, m)
    Rb: FloatArray  # (m, 3)


@dataclass(frozen=True, eq=False)
class CableArrays:
    """Cable geometry of a chunk of poses at one orientation, cables on axis 0.

    Attributes
    ----------
    dx, dy, dz : ndarray, shape (m, n)
        Components of the vector from B_i to A_i [m].
    x_b, L : ndarray, shape (m, n)
        Horizontal span and chord [m].
    Rb : ndarray, shape (m, 3)
        Lever arms R b_i [m] (the same for every pose of the chunk).
    """

    dx: FloatArray
    dy: FloatArray
    dz: FloatArray
    x_b: FloatArray
    L: FloatArray
    Rb: FloatArray

    @classmethod
    def build(
        cls, anchors: FloatArray, attachments: FloatArray, R: FloatArray, position: FloatArray
    ) -> CableArrays:
        """Geometry from the exit points (m, 3), attachments (m, 3), R (3, 3), origins (n, 3)."""
        Rb = attachments @ R.T
        base = anchors - Rb  # A_i - R b_i, so that A_i - B_i = base - p
        dx = base[:, 0:1] - position[:, 0]
        dy = base[:, 1:2] - position[:, 1]
        dz = base[:, 2:3] - position[:, 2]
        x_b = np.hypot(dx, dy)
        L = np.hypot(x_b, dz)
        return cls(dx=dx, dy=dy, dz=dz, x_b=x_b, L=L, Rb=Rb)

    @property
    def z_b(self) -> FloatArray:
        """Height of B_i above A_i [m], shape (m, n)."""
        return -self.dz


def _matrix(cab: CableArrays, scale: FloatArray) -> FloatArray:
    """Wrench matrix with columns [d_i; Rb_i x d_i] / scale_i, batch last: shape (6, m, n)."""
    m, n = cab.dx.shape
    rx, ry, rz = (cab.Rb[:, k : k + 1] for k in range(3))
    A = np.empty((6, m, n))
    ux, uy, uz = A[0], A[1], A[2]
    np.divide(cab.dx, scale, out=ux)
    np.divide(cab.dy, scale, out=uy)
    np.divide(cab.dz, scale, out=uz)
    A[3] = ry * uz - rz * uy
    A[4] = rz * ux - rx * uz
    A[5] = rx * uy - ry * ux
    return A


def massless_system(cab: CableArrays, wrench: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Massless equilibrium ``W t = -w_ext``, batch last.

    Parameters
    ----------
    cab : CableArrays
    wrench : ndarray, shape (v, 6)
        External wrenches on the platform [N, N m] (moments about the platform origin).

    Returns
    -------
    W : ndarray, shape (6, m, n)
    f : ndarray, shape (6, v, n)
        Right-hand sides [N, N m].
    """
    n = cab.dx.shape[1]
    return _matrix(cab, cab.L), np.broadcast_to(-wrench.T[:, :, None], (6, wrench.shape[0], n))


def simplified_system(
    robot: Any, cab: CableArrays, wrench: FloatArray, *, W: FloatArray | None = None
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Simplified equilibrium (eq. 20, 23), batch last.

    `cablesag.statics.analysis.simplified_system` on the chunk's arrays.

    Parameters
    ----------
    robot : Robot
        Only its cable weights ``w`` [N/m] are read.
    cab : CableArrays
    wrench : ndarray, shape (v, 6)
        External wrenches on the platform [N, N m].
    W : ndarray, shape (6, m, n), optional
        The massless wrench matrix of `massless_system`, if already built.

    Returns
    -------
    W_s : ndarray, shape (6, m, n)
        W diag(L / x_b).
    f_s : ndarray, shape (6, v, n)
    vertical : ndarray of bool, shape (n,)
        A cable of the pose is vertical: the analysis is undefined there.
    """
    if W is None:
        W = _matrix(cab, cab.L)
    chords = _Chords(x_b=cab.x_b.T, L=cab.L.T, Rb=cab.Rb)
    W_s, f_s = _simplified(robot, chords, wrench[:, None, :], W=W.transpose(2, 0, 1))
    vertical: NDArray[np.bool_] = np.asarray((cab.x_b < X_B_MIN).any(axis=0))
    # W_s keeps the layout of W: its batch-last transpose is contiguous, no copy.
    return np.ascontiguousarray(W_s.transpose(1, 2, 0)), f_s.transpose(2, 0, 1), vertical
