"""Parameter sensitivities of the elastic catenary and of the platform's equilibrium.

Two layers, both analytic:

1. **One cable** (Irvine's equations, fixed end forces): the derivatives of the end point
   (x_b, z_b) with respect to the axial stiffness EA and the weight per length w at fixed
   (H, V, L0) (:func:`irvine_parameter_derivatives`), which the cable models do not have yet;
   with the compliance and d(x, z)/dL0 of :func:`cablesag.cables.irvine` they give the change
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

# Below these arguments (asinh(e) - e)/e^2 and asinh(t) - t/sqrt(1 + t^2) come from their
# series to e^11 and t^13: the direct forms lose ~6 eps/e^2 and ~3 eps/t^2 (relative) to
# cancellation, the series' omitted terms ~0.1 e^12 and ~0.6 t^12: both ~1e-13 at 0.1.
_SERIES_E = 0.1
_SERIES_GAP = 0.1


@dataclass(frozen=True)
class IrvineParameterDerivatives:
    """d(x_b, z_b)/dEA and d(x_b, z_b)/dw of one cable at fixed H, V and L0.

    ``dx_dEA``, ``dz_dEA`` [m/N]; ``dx_dw``, ``dz_dw`` [m/(N/m)] = [m^2/N].
    """

    dx_dEA: FloatArray
    dz_dEA: FloatArray
    dx_dw: FloatArray
    dz_dw: FloatArray


def _asinh_m1_over_e2(e: FloatArray) -> FloatArray:
    """(asinh(e) - e)/e^2 (0 at e = 0), without cancellation for small e."""
    small = np.abs(e) < _SERIES_E
    e2 = e * e
    # asinh(e) = e - e^3/6 + 3 e^5/40 - 5 e^7/112 + 35 e^9/1152 - 63 e^11/2816 + 231 e^13/13312
    series = e * (
        -1.0 / 6.0
        + e2
        * (
            3.0 / 40.0
            + e2
            * (-5.0 / 112.0 + e2 * (35.0 / 1152.0 + e2 * (-63.0 / 2816.0 + e2 * 231.0 / 13312.0)))
        )
    )
    safe = np.where(small, 1.0, e)
    direct = (np.arcsinh(safe) - safe) / (safe * safe)
    return np.where(small, series, direct)


def _asinh_gap(t: FloatArray) -> FloatArray:
    """asinh(t) - t/sqrt(1 + t^2) for t >= 0, without cancellation near 0.

    The cable models' ``asinh_gap`` (cables/_base.py, being moved into the compiled core)
    switches to its series at 0.02, where the direct form keeps only ~1e-12; this one at 0.1
    with two more terms (~1e-13). One of them should serve both once the core has it.
    """
    small = t < _SERIES_GAP
    t2 = t * t
    # t^3/3 - 3 t^5/10 + 15 t^7/56 - 35 t^9/144 + 315 t^11/1408 - 693 t^13/3328
    series = (
        t
        * t2
        * (
            1.0 / 3.0
            + t2
            * (
                -3.0 / 10.0
                + t2
                * (15.0 / 56.0 + t2 * (-35.0 / 144.0 + t2 * (315.0 / 1408.0 - t2 * 693.0 / 3328.0)))
            )
        )
    )
    direct = np.arcsinh(t) - t / np.sqrt(1.0 + t2)
    return np.where(small, series, direct)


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
    H, V, L0, EA, w = np.broadcast_arrays(
        *(np.asarray(a, dtype=np.float64) for a in (H, V, L0, EA, w))
    )
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        b = V - w * L0
        ta = np.hypot(H, b)
        tb = np.hypot(H, V)
        tsum = ta + tb
        h2 = H * H
        vb = V * b
        dx_dea = -H * L0 / (EA * EA)
        dz_dea = -L0 * (V - 0.5 * w * L0) / (EA * EA)
        # V b - T_A T_B = -(H^4 + H^2 (V^2 + b^2))/(T_A T_B + V b) when V b > 0
        same = vb >= 0.0
        cross = np.where(same, -(h2 * h2 + h2 * (V * V + b * b)) / (ta * tb + vb), vb - ta * tb)
        dz_dw = -L0 * L0 / (2.0 * EA) + L0 * L0 * (cross - h2) / (ta * tsum * tsum)
        # same sign (no low point inside): K as in the cable model's x_b, 1/T for w = 0
        k = np.where(w == 0.0, 1.0 / tb, (V + b) / (V * ta + b * tb))
        e = w * L0 * k
        dx_same = H * L0 * L0 * k * (b / (ta * tsum) - k * _asinh_m1_over_e2(e))
        # low point inside: V > 0 > b, so w > 0 and w L0 = V - b
        ho = np.where(H > 0.0, H, 1.0)
        wo = np.where(w > 0.0, w, 1.0)
        gaps = _asinh_gap(np.abs(V) / ho) + _asinh_gap(np.abs(b) / ho)
        dx_opp = -H * gaps / (wo * wo) + H * V * L0 * (V + b) / (wo * ta * tb * tsum)
        dx_dw = np.where(same, dx_same, dx_opp)
        # a vertical cable (H = 0) has x_b = 0 whatever w; a slack one folded at rest has
        # T_A + T_B = 0: its z_b = L0 V/EA does not depend on w at V = 0
        dx_dw = np.where(H == 0.0, 0.0, dx_dw)
        dz_dw = np.where(tsum > 0.0, dz_dw, -L0 * L0 / (2.0 * EA))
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
    sens: CableForceSensitivities, H: FloatArray, h: FloatArray, x_b: FloatArray
) -> FloatArray:
    """K_i = -df_i/dB_i of each cable in the world frame, shape (..., 3, 3) [N/m].

    f_i = -(H h + V e_z) is the force of the cable on the platform. Moving B by dB changes x_b
    by h . dB, z_b by e_z . dB and turns h by (I_h - h h^T) dB / x_b, so

        K = dH/dx h h^T + dH/dz h e_z^T + dV/dx e_z h^T + dV/dz e_z e_z^T + (H/x_b)(I_h - h h^T).

    For a vertical cable (x_b ~ 0) H/x_b is replaced by its limit dH/dx. Moving the anchor A
    by dA is moving B by -dA: df_i/dA_i = K_i.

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
    """
    ez = np.array([0.0, 0.0, 1.0])
    hh = h[..., :, None] * h[..., None, :]
    hz = h[..., :, None] * ez
    zh = ez[:, None] * h[..., None, :]
    zz = np.outer(ez, ez)
    flat = x_b < 1e-9
    lateral = np.where(flat, sens.dH_dx, H / np.where(flat, 1.0, x_b))
    ih = np.diag([1.0, 1.0, 0.0])
    K: FloatArray = (
        sens.dH_dx[..., None, None] * hh
        + sens.dH_dz[..., None, None] * hz
        + sens.dV_dx[..., None, None] * zh
        + sens.dV_dz[..., None, None] * zz
        + lateral[..., None, None] * (ih - hh)
    )
    return K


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
