"""Parameter sensitivities of the elastic catenary and of the platform's equilibrium.

Two layers, both analytic:

1. **One cable** (Irvine's equations, fixed end forces): the derivatives of the end point
   (x_b, z_b) with respect to the axial stiffness EA and the weight per length w at fixed
   (H, V, L0) (:func:`irvine_parameter_derivatives`, the compiled core's kernel); with the
   compliance and d(x, z)/dL0 of :func:`cablesag.cables.irvine` they give the change
   of the cable's forces at a fixed pose, d(H, V)/dp = -C^-1 d(x, z)/dp
   (:func:`cable_force_sensitivities`).
2. **The platform** (implicit differentiation of the equilibrium r(q, p) = 0): a parameter p
   changes the wrench on the platform at the fixed pose by dF/dp; the pose then moves by
   dq/dp = K^-1 dF/dp, K the platform stiffness (:func:`pose_sensitivities`).

The formulas and their derivation are in docs/calibration.md ("Sensitivities").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cablesag._core.cables import irvine_parameter_derivatives_batch
from cablesag._core.forward import world_stiffness_batch
from cablesag._validation import FloatArray
from cablesag.cables import irvine

__all__ = [
    "CableForceSensitivities",
    "IrvineParameterDerivatives",
    "cable_force_sensitivities",
    "cable_world_stiffness",
    "irvine_parameter_derivatives",
    "rotation_log_jacobian",
]

@dataclass(frozen=True)
class IrvineParameterDerivatives:
    """d(x_b, z_b)/dEA and d(x_b, z_b)/dw of one cable at fixed H, V and L0.

    ``dx_dEA``, ``dz_dEA`` [m/N]; ``dx_dw``, ``dz_dw`` [m/(N/m)] = [m^2/N].
    """

    dx_dEA: FloatArray
    dz_dEA: FloatArray
    dx_dw: FloatArray
    dz_dw: FloatArray


def irvine_parameter_derivatives(
    H: ArrayLike, V: ArrayLike, L0: ArrayLike, EA: ArrayLike, w: ArrayLike
) -> IrvineParameterDerivatives:
    """Derivatives of Irvine's end point (x_b, z_b) with respect to EA and w.

    With b = V - w L0 (the vertical tension at A), T_A = sqrt(H^2 + b^2), T_B = sqrt(H^2 + V^2)
    and x_b = H L0/EA + x_c, z_b = L0 (V - w L0/2)/EA + z_c (docs/cables.md), at fixed H, V, L0:

    - dx_b/dEA = -H L0/EA^2, dz_b/dEA = -L0 (V - w L0/2)/EA^2;
    - dz_b/dw = -L0^2/(2 EA) + L0^2 (V b - T_A T_B - H^2)/(T_A (T_A + T_B)^2);
    - dx_b/dw = (H L0/T_A - x_c)/w, evaluated without cancellation: with V and b of the same
      sign, H L0^2 K [b/(T_A (T_A + T_B)) - K (asinh(e) - e)/e^2], K = (V + b)/(V T_A + b T_B),
      e = w L0 K; with a low point inside the cable (V > 0 > b),
      -H [g(V/H) + g(-b/H)]/w^2 + H V L0 (V + b)/(w T_A T_B (T_A + T_B)),
      g(t) = asinh(t) - t/sqrt(1 + t^2).

    Parameters
    ----------
    H : array_like
        Horizontal tension [N], >= 0.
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
    IrvineParameterDerivatives
        Arrays of the broadcast shape of the inputs.
    """
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (H, V, L0, EA, w)))
    values = irvine_parameter_derivatives_batch(*(_flat(a) for a in arrays))
    dx_dea, dz_dea, dx_dw, dz_dw = (row.reshape(arrays[0].shape) for row in values)
    return IrvineParameterDerivatives(dx_dEA=dx_dea, dz_dEA=dz_dea, dx_dw=dx_dw, dz_dw=dz_dw)


@dataclass(frozen=True)
class CableForceSensitivities:
    """How one cable's end forces (H, V) change with its parameters at a fixed pose.

    Every attribute has the broadcast shape of the inputs. The stiffness ``dH_dx``, ``dH_dz``,
    ``dV_dx``, ``dV_dz`` [N/m] is d(H, V)/d(x_b, z_b) at fixed L0; the others are at fixed
    (x_b, z_b): ``dH_dL0``, ``dV_dL0`` [N/m], ``dH_dEA``, ``dV_dEA`` [-], ``dH_dw``, ``dV_dw`` [m].
    """

    dH_dx: FloatArray
    dH_dz: FloatArray
    dV_dx: FloatArray
    dV_dz: FloatArray
    dH_dL0: FloatArray
    dV_dL0: FloatArray
    dH_dEA: FloatArray
    dV_dEA: FloatArray
    dH_dw: FloatArray
    dV_dw: FloatArray


def cable_force_sensitivities(
    H: ArrayLike, V: ArrayLike, L0: ArrayLike, EA: ArrayLike, w: ArrayLike
) -> CableForceSensitivities:
    """Stiffness and parameter derivatives of cables whose end forces (H, V) are known.

    The end point x(H, V, p) is fixed by the pose, so d(H, V)/dp = -C^-1 d(x, z)/dp with C
    the compliance d(x, z)/d(H, V) of :func:`cablesag.cables.irvine`; its inverse is the
    cable's stiffness.

    Parameters
    ----------
    H, V : array_like
        End forces of the cables at their equilibrium [N] (H > 0).
    L0 : array_like
        Unstrained lengths [m].
    EA : array_like
        Axial stiffness [N].
    w : array_like
        Weight per unit unstrained length [N/m].

    Returns
    -------
    CableForceSensitivities
    """
    H, V, L0, EA, w = np.broadcast_arrays(
        *(np.asarray(a, dtype=np.float64) for a in (H, V, L0, EA, w))
    )
    shape = H.shape
    # (irvine is called on 1-d arrays: with 0-d inputs and a low point inside the cable it
    # fails in its item assignment)
    ev = irvine(*(np.atleast_1d(a) for a in (H, V, L0, EA, w)))
    der = irvine_parameter_derivatives(H, V, L0, EA, w)
    c_hh, c_hv, c_vv = (np.reshape(c, shape) for c in (ev.dx_dH, ev.dx_dV, ev.dz_dV))
    det = c_hh * c_vv - c_hv * c_hv
    s_hx = c_vv / det
    s_hz = -c_hv / det
    s_vz = c_hh / det

    def forces(dx: FloatArray, dz: FloatArray) -> tuple[FloatArray, FloatArray]:
        dx, dz = np.reshape(dx, shape), np.reshape(dz, shape)
        return -(s_hx * dx + s_hz * dz), -(s_hz * dx + s_vz * dz)

    dH_dL0, dV_dL0 = forces(ev.dx_dL0, ev.dz_dL0)
    dH_dEA, dV_dEA = forces(der.dx_dEA, der.dz_dEA)
    dH_dw, dV_dw = forces(der.dx_dw, der.dz_dw)
    return CableForceSensitivities(
        dH_dx=s_hx,
        dH_dz=s_hz,
        dV_dx=s_hz,
        dV_dz=s_vz,
        dH_dL0=dH_dL0,
        dV_dL0=dV_dL0,
        dH_dEA=dH_dEA,
        dV_dEA=dV_dEA,
        dH_dw=dH_dw,
        dV_dw=dV_dw,
    )


def cable_world_stiffness(
    sens: CableForceSensitivities,
    H: FloatArray,
    h: FloatArray,
    x_b: FloatArray,
    L: FloatArray | None = None,
) -> FloatArray:
    """K_i = -df_i/dB_i of each cable in the world frame, shape (..., 3, 3) [N/m].

    f_i = -(H h + V e_z) is the force of the cable on the platform. Moving B by dB changes x_b
    by h . dB, z_b by e_z . dB and turns h by (I_h - h h^T) dB / x_b, so

        K = dH/dx h h^T + dH/dz h e_z^T + dV/dx e_z h^T + dV/dz e_z e_z^T + (H/x_b)(I_h - h h^T).

    For a vertical cable (x_b <= 1e-9 max(L, 1)) H/x_b is replaced by its limit dH/dx. Moving
    the anchor A by dA is moving B by -dA: df_i/dA_i = K_i. The formula is forward statics'
    (the compiled core's ``world_force_stiffness``).

    Parameters
    ----------
    sens : CableForceSensitivities
        The cables' stiffness, shape (...).
    H : ndarray, shape (...)
        Horizontal tensions [N].
    h : ndarray, shape (..., 3)
        Horizontal unit vectors from A towards B.
    x_b : ndarray, shape (...)
        Horizontal spans [m].
    L : ndarray, shape (...), optional
        Chords [m] (for the vertical-cable test; default x_b).
    """
    shape = np.broadcast_shapes(np.shape(H), np.shape(x_b), np.shape(h)[:-1])
    h = np.broadcast_to(np.asarray(h, dtype=np.float64), (*shape, 3))
    args = [
        np.broadcast_to(np.asarray(a, dtype=np.float64), shape)
        for a in (H, sens.dH_dx, sens.dH_dz, sens.dV_dx, sens.dV_dz)
    ]
    span = np.broadcast_to(np.asarray(x_b, dtype=np.float64), shape)
    chord = span if L is None else np.broadcast_to(np.asarray(L, dtype=np.float64), shape)
    K: FloatArray = world_stiffness_batch(
        *(_flat(a) for a in args), _flat(h[..., 0]), _flat(h[..., 1]), _flat(span), _flat(chord)
    ).reshape(*shape, 3, 3)
    return K


def _flat(a: FloatArray) -> FloatArray:
    """The contiguous float64 (n,) array the core's batch kernels take."""
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1)


def rotation_log_jacobian(v: FloatArray) -> FloatArray:
    """d log(exp([dphi]x) E) / d dphi at rotation vectors v = log(E), shape (n, 3, 3).

    The inverse left Jacobian of SO(3): I - [v]x / 2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [v]x^2,
    t = |v| (the coefficient -> 1/12 as t -> 0). It turns a small rotation of the platform
    about the world axes into the change of an orientation error's rotation vector.

    Parameters
    ----------
    v : ndarray, shape (n, 3)
        Rotation vectors [rad], |v| < pi.
    """
    theta = np.linalg.norm(v, axis=-1)
    S = np.zeros((len(v), 3, 3))
    S[:, 0, 1], S[:, 0, 2], S[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    S[:, 1, 0], S[:, 2, 0], S[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    small = theta < 1e-4
    ts = np.where(small, 1.0, theta)
    c = np.where(small, 1.0 / 12.0, 1.0 / ts**2 - (1.0 + np.cos(ts)) / (2.0 * ts * np.sin(ts)))
    J: FloatArray = np.eye(3) - 0.5 * S + c[:, None, None] * (S @ S)
    return J
