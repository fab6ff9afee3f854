"""Irvine's elastic catenary solved at 40 significant digits with ``mpmath.findroot``.

The equations are the plain ones (Irvine, 1981, in cablesag's convention: origin at A,
V the vertical tension at B along increasing arc length A -> B):

    x_b = H L0/EA + (H/w) [asinh(V/H) - asinh((V - w L0)/H)]
    z_b = (V L0 - w L0^2/2)/EA + (sqrt(H^2 + V^2) - sqrt(H^2 + (V - w L0)^2))/w

At 60 working digits their cancellations cost at most ~10 digits on the cases of the tests,
leaving > 40. A start comes from nested bracketed 1-D solves in double precision
(``scipy.optimize.brentq``: z is increasing in V at fixed H, and x in H along z = z_b), then
``findroot`` (Newton, analytic Jacobian) polishes it and the residual is checked at high
precision: a result is returned only when both equations hold to 1e-35 relative to the size of
the cable, otherwise ``RuntimeError``.
The vertical cable (x_b = 0, H = 0) and the weightless cable (w = 0) use their closed forms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mpmath as mp
from scipy.optimize import brentq

DIGITS = 40
_WORK_DPS = 60


@dataclass(frozen=True)
class Solution:
    """One high-precision solution, rounded to floats: forces [N], unstrained length [m]."""

    H: float
    V: float
    L0: float
    tension_A: float
    tension_B: float


def _residual(x_b, z_b, L0, EA, w, H, V):
    """Irvine's equations minus the end point, in mpmath numbers."""
    b = V - w * L0
    ex = H * L0 / EA + (H / w) * (mp.asinh(V / H) - mp.asinh(b / H)) - x_b
    ez = (V * L0 - w * L0**2 / 2) / EA + (mp.sqrt(H**2 + V**2) - mp.sqrt(H**2 + b**2)) / w - z_b
    return ex, ez


def _jacobian(x_b, z_b, L0, EA, w, H, V):
    """d(x, z)/d(H, V), d(x, z)/d(L0) of Irvine's equations (analytic)."""
    b = V - w * L0
    tb = mp.sqrt(H**2 + V**2)
    ta = mp.sqrt(H**2 + b**2)
    xh = L0 / EA + (mp.asinh(V / H) - mp.asinh(b / H) - V / tb + b / ta) / w
    xv = (H / tb - H / ta) / w
    zv = L0 / EA + (V / tb - b / ta) / w
    xl = H / EA + H / ta
    zl = b / EA + b / ta
    return xh, xv, zv, xl, zl


def _newton(x_b, z_b, L0, EA, w, H, V, *, unknown):
    """``mpmath.findroot`` (multidimensional Newton, analytic Jacobian) on (log H, V) for the
    forward problem or (L0, V) for the inverse one."""
    if unknown == "H":

        def f(u, v):
            return _residual(x_b, z_b, L0, EA, w, mp.exp(u), v)

        def jac(u, v):
            h = mp.exp(u)
            xh, xv, zv, _, _ = _jacobian(x_b, z_b, L0, EA, w, h, v)
            return [[xh * h, xv], [xv * h, zv]]

        u, V = mp.findroot(f, (mp.log(H), V), J=jac, tol=mp.mpf(10) ** (-2 * DIGITS - 10))
        return mp.exp(u), V, L0

    def g(l, v):
        return _residual(x_b, z_b, l, EA, w, H, v)

    def jac_l(l, v):
        _, xv, zv, xl, zl = _jacobian(x_b, z_b, l, EA, w, H, v)
        return [[xl, xv], [zl, zv]]

    L0, V = mp.findroot(g, (L0, V), J=jac_l, tol=mp.mpf(10) ** (-2 * DIGITS - 10))
    return H, V, L0


def _float_residual(x_b, z_b, L0, EA, w, H, V):
    b = V - w * L0
    ex = H * L0 / EA + (H / w) * (math.asinh(V / H) - math.asinh(b / H)) - x_b
    ez = (V * L0 - w * L0**2 / 2) / EA + (math.hypot(H, V) - math.hypot(H, b)) / w - z_b
    return ex, ez


def _v_of(x_b, z_b, L0, EA, w, H):
    """V [N] meeting the z equation for this H and L0 (z is increasing in V)."""

    def fz(V):
        return _float_residual(x_b, z_b, L0, EA, w, H, V)[1]

    lo, hi = -1.0 - w * L0, 1.0 + w * L0
    while fz(lo) > 0:
        lo *= 4
    while fz(hi) < 0:
        hi *= 4
    return brentq(fz, lo, hi, xtol=1e-300, rtol=1e-15, maxiter=400)


def _float_forward(x_b, z_b, L0, EA, w):
    """Double-precision start: nested bracketed 1-D solves (x is increasing in H along z = z_b)."""

    def fx(t):
        H = math.exp(t)
        return _float_residual(x_b, z_b, L0, EA, w, H, _v_of(x_b, z_b, L0, EA, w, H))[0]

    lo, hi = math.log(w * L0) - 30, math.log(w * L0 + EA) + 5
    t = brentq(fx, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=400)
    H = math.exp(t)
    return H, _v_of(x_b, z_b, L0, EA, w, H)


def _float_inverse(x_b, z_b, H, EA, w):
    """Double-precision start of the inverse: bracketed solve in L0 (x increases with L0)."""
    chord = math.hypot(x_b, z_b)

    def fx(L0):
        return _float_residual(x_b, z_b, L0, EA, w, H, _v_of(x_b, z_b, L0, EA, w, H))[0]

    lo, hi = chord / 2, chord * 2
    while fx(lo) > 0:
        lo /= 2
    while fx(hi) < 0:
        hi *= 2
    L0 = brentq(fx, lo, hi, xtol=1e-300, rtol=1e-15, maxiter=400)
    return L0, _v_of(x_b, z_b, L0, EA, w, H)


def _solution(H, V, L0, w) -> Solution:
    return Solution(
        H=float(H),
        V=float(V),
        L0=float(L0),
        tension_A=float(mp.sqrt(H**2 + (V - w * L0) ** 2)),
        tension_B=float(mp.sqrt(H**2 + V**2)),
    )


def _check(x_b, z_b, L0, EA, w, H, V) -> None:
    ex, ez = _residual(x_b, z_b, L0, EA, w, H, V)
    scale = abs(x_b) + abs(z_b) + L0
    if abs(ex) > mp.mpf(10) ** -35 * scale or abs(ez) > mp.mpf(10) ** -35 * scale:
        raise RuntimeError(
            f"mpmath reference did not converge for x_b={x_b}, z_b={z_b}, L0={L0}, EA={EA}, "
            f"w={w}: residual ({float(ex):.3g}, {float(ez):.3g}) m"
        )


def _vertical_forward(z_b, L0, EA, w):
    """x_b = 0: H = 0 and V from the straight (or folded) vertical cable, in closed form."""
    half = w * L0**2 / (2 * EA)
    if z_b >= L0 + half:  # hanging from B above A, taut everywhere
        return mp.mpf(0), w * L0 / 2 + EA * (z_b - L0) / L0
    if z_b <= -(L0 + half):  # B below A, taut everywhere
        return mp.mpf(0), w * L0 / 2 + EA * (z_b + L0) / L0
    if w == 0:
        return mp.mpf(0), mp.mpf(0)
    # folded: both halves hang down from the ends, T_A + T_B = w L0
    return mp.mpf(0), w * L0 / 2 + z_b / (L0 / EA + 2 / w)


def forward(x_b: float, z_b: float, L0: float, EA: float, w: float, *, guess=None) -> Solution:
    """Forward problem: (H, V) for the unstrained length ``L0`` [m], at 40 digits.

    Parameters
    ----------
    x_b, z_b : float
        End point B relative to A [m], ``x_b >= 0``.
    L0 : float
        Unstrained length [m].
    EA : float
        Axial stiffness [N].
    w : float
        Weight per unit unstrained length [N/m].
    guess : (float, float), optional
        Start (H, V) [N] used when the built-in double-precision start fails.
    """
    with mp.workdps(_WORK_DPS):
        xb, zb, l0, ea, ww = (mp.mpf(v) for v in (x_b, z_b, L0, EA, w))
        chord = mp.sqrt(xb**2 + zb**2)
        if xb == 0:
            H, V = _vertical_forward(zb, l0, ea, ww)
            return _solution(H, V, l0, ww)
        if ww == 0:
            T = ea * max(chord / l0 - 1, 0)
            return _solution(T * xb / chord, T * zb / chord, l0, ww)
        H0, V0 = _float_forward(x_b, z_b, L0, EA, w) if guess is None else guess
        try:
            H, V, _ = _newton(xb, zb, l0, ea, ww, mp.mpf(H0), mp.mpf(V0), unknown="H")
        except (RuntimeError, ValueError, ZeroDivisionError) as exc:
            raise RuntimeError(
                f"mpmath forward reference failed for x_b={x_b}, z_b={z_b}, L0={L0}, EA={EA}, w={w}"
            ) from exc
        _check(xb, zb, l0, ea, ww, H, V)
        return _solution(H, V, l0, ww)


def inverse(x_b: float, z_b: float, H: float, EA: float, w: float) -> Solution:
    """Inverse problem: (L0, V) giving the horizontal tension ``H`` [N], at 40 digits.

    Parameters
    ----------
    x_b, z_b : float
        End point B relative to A [m], ``x_b > 0``.
    H : float
        Horizontal tension [N], > 0.
    EA : float
        Axial stiffness [N].
    w : float
        Weight per unit unstrained length [N/m], > 0.
    """
    with mp.workdps(_WORK_DPS):
        xb, zb, hh, ea, ww = (mp.mpf(v) for v in (x_b, z_b, H, EA, w))
        L00, V0 = _float_inverse(x_b, z_b, H, EA, w)
        try:
            _, V, l0 = _newton(xb, zb, mp.mpf(L00), ea, ww, hh, mp.mpf(V0), unknown="L0")
        except (RuntimeError, ValueError, ZeroDivisionError) as exc:
            raise RuntimeError(
                f"mpmath inverse reference failed for x_b={x_b}, z_b={z_b}, H={H}, EA={EA}, w={w}"
            ) from exc
        _check(xb, zb, l0, ea, ww, hh, V)
        return _solution(hh, V, l0, ww)
