"""Numerically stable special functions of the cable models, on one float each.

Each takes and returns floats and is exact to rounding over the whole real line (a series
where the direct formula cancels). They are plain kernels: the cable kernels call them, and
the batch helpers at the end apply them to arrays for the profile plots.
"""

from __future__ import annotations

import math

import numpy as np

from cablesag._core._jit import jit

#: the float64 machine epsilon
EPS = 2.220446049250313e-16


@jit
def hypot(a: float, b: float) -> float:
    """sqrt(a^2 + b^2): the plain formula where a^2 + b^2 neither overflows nor underflows
    (within 1 ulp, and eight times faster than libm's), ``math.hypot`` elsewhere."""
    s = a * a + b * b
    if 1e-290 < s < 1e290:  # (False for nan: math.hypot then)
        return math.sqrt(s)
    return math.hypot(a, b)


@jit
def shc(t: float) -> float:
    """sinh(t)/t (1 at t = 0)."""
    if abs(t) < 1e-3:
        t2 = t * t
        return 1.0 + t2 / 6.0 * (1.0 + t2 / 20.0 * (1.0 + t2 / 42.0))
    return math.sinh(t) / t


@jit
def shc_m1(t: float) -> float:
    """sinh(t)/t - 1 (0 at t = 0)."""
    if abs(t) < 0.1:
        t2 = t * t
        return (
            t2
            / 6.0
            * (1.0 + t2 / 20.0 * (1.0 + t2 / 42.0 * (1.0 + t2 / 72.0 * (1.0 + t2 / 110.0))))
        )
    return math.sinh(t) / t - 1.0


@jit
def dshc(t: float) -> float:
    """Derivative of sinh(t)/t: (t cosh t - sinh t)/t^2 (inf, not nan, where it overflows)."""
    a = abs(t)
    if a < 0.05:
        t2 = t * t
        return (
            t / 3.0 * (1.0 + t2 / 10.0 * (1.0 + t2 / 28.0 * (1.0 + t2 / 54.0 * (1.0 + t2 / 88.0))))
        )
    if a > 30.0:  # cosh t = sinh t to rounding: e^a/2 (a - 1)/a^2, odd in t
        return math.copysign(0.5 * math.exp(a - 2.0 * math.log(a)) * (a - 1.0), t)
    return (t * math.cosh(t) - math.sinh(t)) / (t * t)


@jit
def asinhc_m1(e: float) -> float:
    """asinh(e)/e - 1 (0 at e = 0)."""
    if abs(e) < 0.1:  # (the direct form loses up to eps / (e^2/6) = 1.3e-13 from 0.1 on)
        e2 = e * e
        p = -143.0 / 10240.0 + e2 * 6435.0 / 557056.0
        p = -63.0 / 2816.0 + e2 * (231.0 / 13312.0 + e2 * p)
        return e2 * (
            -1.0 / 6.0 + e2 * (3.0 / 40.0 + e2 * (-5.0 / 112.0 + e2 * (35.0 / 1152.0 + e2 * p)))
        )
    return math.asinh(e) / e - 1.0


@jit
def asinh_gap(t: float) -> float:
    """asinh(t) - t/sqrt(1 + t^2) for t >= 0."""
    if t < 0.05:  # (the direct form loses up to 3 eps / t^2 = 2.7e-13 from 0.05 on)
        t2 = t * t
        p = -35.0 / 144.0 + t2 * (315.0 / 1408.0 - t2 * 693.0 / 3328.0)
        return t * t2 * (1.0 / 3.0 + t2 * (-3.0 / 10.0 + t2 * (15.0 / 56.0 + t2 * p)))
    return math.asinh(t) - t / math.sqrt(1.0 + t * t)


@jit
def solve_shc(r_m1: float, max_iter: int) -> tuple[float, bool, int]:
    """h > 0 with sinh(h)/h = 1 + r_m1, for r_m1 > 0.

    Newton on log(sinh(h)/h) = log1p(r_m1), with ``r_m1`` given accurately so that a cable
    within 1e-15 of its chord keeps its digits. Returns h, whether the last step was below
    1e-13 h (or the residual at rounding), and the iterations taken.
    """
    # start within 0.5 % of h: h^2 = 6 r (1 + a r)/(1 + b r) fitted on r_m1 <= 10 (it is the
    # series h^2 = 6 r - 1.8 r^2 + ... for small r), three steps of h = log(2 (1 + r) h) above
    if r_m1 < 10.0:
        h = math.sqrt(6.0 * r_m1 * (1.0 + 0.04957828 * r_m1) / (1.0 + 0.31604914 * r_m1))
    else:
        lr = math.log(2.0 * (1.0 + r_m1))
        h = lr + math.log(lr + math.log(lr + math.log(lr)))
    target = math.log1p(r_m1)
    ok = False
    it = 0
    while it < max_iter:
        it += 1
        if h < 0.05:
            h2 = h * h
            d = h / 3.0 * (1.0 - h2 / 15.0 * (1.0 - 2.0 * h2 / 63.0))
        else:
            d = 1.0 / math.tanh(h) - 1.0 / h
        f = math.log1p(shc_m1(h)) - target
        step = f / d
        h_new = min(max(h - step, 0.5 * h), 2.0 * h + 1.0)
        ok = abs(step) <= 1e-13 * h or abs(f) <= 4.0 * EPS * target
        if math.isfinite(h_new):
            h = h_new
        if ok:
            break
    return h, ok, it


# ----- on arrays, for the numpy profile and sag formulas ----------------------------------


@jit
def shc_array(t: np.ndarray) -> np.ndarray:
    """`shc` of every element of a float array (n,)."""
    out = np.empty(t.size)
    for i in range(t.size):
        out[i] = shc(t[i])
    return out
