"""One cable in its vertical plane: every cable model's formulas as compiled kernels.

Conventions (docs/glossary.md): origin at A, B = (x_b, z_b) with x_b >= 0, z up; H >= 0 the
horizontal tension; V the vertical tension at B along increasing arc length A -> B;
tension_A = sqrt(H^2 + (V - w L0)^2), tension_B = sqrt(H^2 + V^2). Units: m, N, N/m.

Scalar kernels take floats and return tuples of floats and ints. They never raise: a failure
is a status code (`CONVERGED`, `MAX_ITER`, `NO_SOLUTION`, `OUT_OF_DOMAIN`), and an inverse
never gives a non-positive or non-finite length, or a non-finite force, with another status
than `OUT_OF_DOMAIN` (its values are then NaN). Batch kernels (``*_batch``) loop over flat,
contiguous float64 arrays of one length n, in parallel from `PARALLEL_MIN` elements on.
The formulas and their stable forms are derived in docs/cables.md; the interface is listed in
docs/core.md.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from cablesag._core._jit import jit
from cablesag._core.special import EPS, asinh_gap, asinhc_m1, dshc, hypot, shc, solve_shc

#: status codes of every kernel
CONVERGED = 0
MAX_ITER = 1
NO_SOLUTION = 2
OUT_OF_DOMAIN = 3

#: the hefty models' domain: R = tension/EA of eq. 30-31 (orders 2 and 3) and nu = w x_b/H
HEFTY_R_MAX = 0.1
HEFTY_NU_MAX = 2.0

#: from this many elements on, a batch kernel shares its loop between the cores
PARALLEL_MIN = 2048

#: iteration limit of the elastic-catenary inverse
INVERSE_MAX_ITER = 50

#: r - 1 of the tautest inextensible catenary represented (an unreachable length's placeholder)
TAUT_LIMIT = 1e-15

_NAN = math.nan
# a caller's start whose first Newton step is larger than this (relative) is replaced by the
# model's own start: Newton from there costs more than from the model's start
_WARM_STEP = 0.3
# the elastic-catenary start uses the stretched catenary where sqrt(l^2 - z^2)/x - 1 passes this
_CAT_SLACK = 0.1


@jit
def end_tensions(H: float, V: float, L0: float, w: float) -> tuple[float, float]:
    """Tensions at A and at B [N] of a cable whose forces at B are (H, V)."""
    return hypot(H, V - w * L0), hypot(H, V)


@jit
def checked_inverse(
    L0: float, V: float, tension_A: float, tension_B: float, iterations: int, status: int
) -> tuple[float, float, float, float, int, int]:
    """An inverse's result as every inverse kernel returns it, or NaN and `OUT_OF_DOMAIN`
    where L0 is not > 0 and finite or a force is not finite (a length or force beyond the
    floating-point range, or a formula outside its domain)."""
    good = L0 > 0.0 and math.isfinite(L0) and math.isfinite(V)
    if good and math.isfinite(tension_A) and math.isfinite(tension_B):
        return L0, V, tension_A, tension_B, iterations, status
    return _NAN, _NAN, _NAN, _NAN, iterations, OUT_OF_DOMAIN


# ----- straight cables: massless and elastic (eq. 32) ------------------------------------


@jit
def straight_inverse(
    x_b: float, z_b: float, H: float, EA: float, elastic: bool
) -> tuple[float, float, float, float, int, int]:
    """The massless (``elastic`` False: L0 = L) or elastic (eq. 32: L0 = L/(1 + T/EA)) cable
    with the horizontal tension H, x_b > 0.
    Returns L0, V, tension_A, tension_B, iterations (0), status."""
    chord = hypot(x_b, z_b)
    T = H * chord / x_b
    L0 = chord / (1.0 + T / EA) if elastic else chord
    return checked_inverse(L0, H * z_b / x_b, T, T, 0, CONVERGED)


@jit
def elastic_forward(
    x_b: float, z_b: float, L0: float, EA: float
) -> tuple[float, float, float, float, float, float, int, int]:
    """A straight elastic cable of length L0 (zero forces when slack, L <= L0).

    Returns H, V, dH_dx, dH_dz, dV_dx, dV_dz [N, N/m], iterations (0), status (CONVERGED).
    """
    chord = hypot(x_b, z_b)
    if not chord > L0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0, CONVERGED
    T = EA * (chord / L0 - 1.0)
    cs, sn = x_b / chord, z_b / chord
    kl = EA / L0  # along the chord
    kt = T / chord  # across it
    k_xz = (kl - kt) * cs * sn
    return (
        T * cs,
        T * sn,
        kl * cs * cs + kt * sn * sn,
        k_xz,
        k_xz,
        kl * sn * sn + kt * cs * cs,
        0,
        CONVERGED,
    )


# ----- the inextensible catenary (eq. 10-17) ---------------------------------------------


@jit
def catenary_shape(x_b: float, z_b: float, H: float, w: float) -> tuple[float, float, float]:
    """h = nu/2 = w x_b/(2H), m = C1 + h = asinh(z_b/(x_b shc(h))) (eq. 15 without its
    cancellation) and shc(h) of the catenary through B with the horizontal tension H."""
    h = w * x_b / (2.0 * H)
    s1 = shc(h)
    return h, math.asinh(z_b / (x_b * s1)), s1


@jit
def catenary_inverse(
    x_b: float, z_b: float, H: float, w: float
) -> tuple[float, float, float, float, int, int]:
    """L0 = x_b cosh(m) shc(h), V = H sinh(m + h), tension_A = H cosh(m - h), tension_B =
    H cosh(m + h), for x_b > 0, H > 0.
    Returns L0, V, tension_A, tension_B, iterations (0), status."""
    h, m, s1 = catenary_shape(x_b, z_b, H, w)
    L0 = x_b * math.cosh(m) * s1
    return checked_inverse(
        L0, H * math.sinh(m + h), H * math.cosh(m - h), H * math.cosh(m + h), 0, CONVERGED
    )


@jit
def span_ratio_m1(x_b: float, z_b: float, L0: float) -> tuple[float, float]:
    """sqrt(L0^2 - z_b^2)/x_b - 1 without cancellation (not > 0: L0 not longer than the
    chord), and sqrt(max(L0^2 - z_b^2, 0))."""
    chord = hypot(x_b, z_b)
    span_len = math.sqrt(max(L0 * L0 - z_b * z_b, 0.0))
    return (L0 - chord) * (L0 + chord) / (x_b * (span_len + x_b)), span_len


@jit
def catenary_forward(
    x_b: float, z_b: float, L0: float, w: float
) -> tuple[float, float, float, float, float, float, int, int]:
    """H, V of the inextensible catenary of length L0, with its stiffness.

    Solves sqrt(L0^2 - z_b^2) = x_b shc(h) for h = w x_b/(2H). L0 not longer than the chord:
    `NO_SOLUTION`, with H and V of the tautest catenary represented (r - 1 = `TAUT_LIMIT`).
    A vertical cable (x_b = 0) longer than |z_b| folds: H = 0, V = w (L0 + z_b)/2.
    A weightless cable: slack (zero forces) when longer than its chord.
    Returns H, V, dH_dx, dH_dz, dV_dx, dV_dz, iterations, status.
    """
    if x_b == 0.0:
        zc = min(max(z_b, -L0), L0)
        status = CONVERGED if L0 > abs(z_b) else NO_SOLUTION
        return 0.0, 0.5 * w * (L0 + zc), 0.0, 0.0, 0.0, 0.5 * w, 0, status
    if w == 0.0:
        status = CONVERGED if L0 > hypot(x_b, z_b) else NO_SOLUTION
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0, status
    r_m1, span_len = span_ratio_m1(x_b, z_b, L0)
    reach = r_m1 > 0.0
    h, ok, it = solve_shc(r_m1 if reach else TAUT_LIMIT, 30)
    status = (CONVERGED if ok else MAX_ITER) if reach else NO_SOLUTION
    if not reach:
        span_len = x_b * (1.0 + TAUT_LIMIT)
    H = w * x_b / (2.0 * h)
    m = math.asinh(z_b / span_len)
    cb = m + h
    sb, chb = math.sinh(cb), math.cosh(cb)
    # implicit derivatives of x shc(h) - sqrt(L0^2 - z^2) = 0, h = w x/(2H)
    ds = dshc(h)
    phi_x = shc(h) + h * ds
    phi_h = -x_b * ds * h / H
    phi_z = z_b / span_len
    dh_dx = -phi_x / phi_h
    dh_dz = -phi_z / phi_h
    dhh_dx = h / x_b - h / H * dh_dx
    dhh_dz = -h / H * dh_dz
    dm_dz = L0 / (span_len * span_len) if reach else 1.0 / x_b
    dv_dx = dh_dx * sb + H * chb * dhh_dx
    dv_dz = dh_dz * sb + H * chb * (dm_dz + dhh_dz)
    return H, H * sb, dh_dx, dh_dz, dv_dx, dv_dz, it, status


# ----- the simplified hefty models: eq. 20 and eq. 31 to order 1, 2 or 3 -----------------


@jit
def hefty_series(
    h: float, m: float, s1: float, e: float, top: int, derivatives: bool
) -> tuple[float, float, float, float, float, float]:
    """Eq. 31 divided by x_b, in the catenary's h and m and e = H/EA:

        phi = cosh(m) shc(h)                                        order 1 (Kozak)
              - (e/2) (1 + cosh(2m) shc(2h))                        order 2 (the paper)
              + (e^2/4) (3 cosh(m) shc(h) + cosh(3m) shc(3h))       order 3

    (sinh(k C_b) - sinh(k C1) = 2 cosh(k m) sinh(k h) removes eq. 31's cancellation).
    Returns phi to orders 1, 2, 3 (NaN above ``top``) and, with ``derivatives`` (NaN
    without), the partial derivatives of phi to order ``top`` with respect to m, h and e.
    """
    cm = math.cosh(m)
    c2 = s2 = c3 = s3 = 0.0
    p1, p2, p3 = cm * s1, _NAN, _NAN
    if top >= 2:
        c2, s2 = math.cosh(2.0 * m), shc(2.0 * h)
        p2 = p1 - 0.5 * e * (1.0 + c2 * s2)
    if top >= 3:
        c3, s3 = math.cosh(3.0 * m), shc(3.0 * h)
        p3 = p2 + 0.25 * e * e * (3.0 * cm * s1 + c3 * s3)
    if not derivatives:
        return p1, p2, p3, _NAN, _NAN, _NAN
    sm = math.sinh(m)
    d1 = dshc(h)
    phi_m, phi_h, phi_e = sm * s1, cm * d1, 0.0
    if top >= 2:
        phi_m -= e * math.sinh(2.0 * m) * s2
        phi_h -= e * c2 * dshc(2.0 * h)
        phi_e -= 0.5 * (1.0 + c2 * s2)
    if top >= 3:
        ee = e * e
        phi_m += 0.75 * ee * (sm * s1 + math.sinh(3.0 * m) * s3)
        phi_h += 0.75 * ee * (cm * d1 + c3 * dshc(3.0 * h))
        phi_e += 0.5 * e * (3.0 * cm * s1 + c3 * s3)
    return p1, p2, p3, phi_m, phi_h, phi_e


@jit
def hefty_in_domain(h: float, m: float, H: float, EA: float, order: int) -> bool:
    """Whether (h, m, H) is inside the hefty models' domain: nu = 2h <= `HEFTY_NU_MAX` (eq. 20
    is the first term of a series in nu) and, for orders 2 and 3, R = H cosh(|m| + h)/EA (the
    largest of R = tension/EA along the cable, eq. 30) <= `HEFTY_R_MAX`."""
    if not 2.0 * h <= HEFTY_NU_MAX:
        return False
    return order < 2 or H * math.cosh(abs(m) + h) / EA <= HEFTY_R_MAX


@jit
def hefty_length(
    x_b: float, z_b: float, H: float, EA: float, w: float, order: int
) -> tuple[float, float, float, float]:
    """L0 of eq. 31 to ``order`` of R and its partial derivatives with respect to x_b, z_b
    and H (x_b > 0, H > 0; no domain check). Returns L0 [m], dL0_dx, dL0_dz [-], dL0_dH [m/N].
    """
    h, m, s1 = catenary_shape(x_b, z_b, H, w)
    p1, p2, p3, phi_m, phi_h, phi_e = hefty_series(h, m, s1, H / EA, order, True)
    phi = p1 if order == 1 else (p2 if order == 2 else p3)
    cm = math.cosh(m)
    q = z_b / (x_b * s1)
    ratio = dshc(h) / s1
    dl_dz = phi_m / (s1 * cm)
    dl_dx = phi - phi_m * q / cm * (1.0 + h * ratio) + phi_h * h
    dl_dh = x_b * ((h / H) * (phi_m * q * ratio / cm - phi_h) + phi_e / EA)
    return x_b * phi, dl_dx, dl_dz, dl_dh


@jit
def hefty_forces(x_b: float, z_b: float, H: float, w: float) -> tuple[float, float]:
    """V = H z_b/x_b + w L/2 (eq. 20) and the tension at B."""
    V = H * z_b / x_b + 0.5 * w * hypot(x_b, z_b)
    return V, hypot(H, V)


@jit
def hefty_inverse(
    x_b: float, z_b: float, H: float, EA: float, w: float, order: int
) -> tuple[float, float, float, float, int, int]:
    """L0 of eq. 31 to ``order``, V of eq. 20 and the end tensions, for x_b > 0 and H > 0;
    `OUT_OF_DOMAIN` (and NaN) outside the domain (`hefty_in_domain`).
    Returns L0, V, tension_A, tension_B, iterations (0), status."""
    h, m, s1 = catenary_shape(x_b, z_b, H, w)
    p1, p2, p3, _, _, _ = hefty_series(h, m, s1, H / EA, order, False)
    phi = p1 if order == 1 else (p2 if order == 2 else p3)
    V, tension_B = hefty_forces(x_b, z_b, H, w)
    return _hefty_result(H, V, tension_B, w, x_b * phi, hefty_in_domain(h, m, H, EA, order))


@jit
def _hefty_result(
    H: float, V: float, tension_B: float, w: float, L0: float, inside: bool
) -> tuple[float, float, float, float, int, int]:
    """`hefty_inverse`'s result for the length L0 of eq. 31 and the forces of eq. 20, inside
    the domain or not."""
    if not inside:
        return _NAN, _NAN, _NAN, _NAN, 0, OUT_OF_DOMAIN
    return checked_inverse(L0, V, end_tensions(H, V, L0, w)[0], tension_B, 0, CONVERGED)


@jit
def _hefty_solve(
    x_b: float, z_b: float, L0: float, EA: float, w: float, order: int, H0: float, max_iter: int
) -> tuple[float, int, int]:
    """H of eq. 31 (order >= 2) for the length L0: safeguarded Newton-bisection on log H over
    [w x_b/nu_max, R_max EA x_b/L], which holds the domain (R >= H L/(x_b EA)) and where L0
    decreases with H. Returns H, iterations, status (`OUT_OF_DOMAIN` with H the end of that
    range when L0 is outside its lengths)."""
    chord = hypot(x_b, z_b)
    h_hi = HEFTY_R_MAX * EA * x_b / chord
    h_lo = w * x_b / HEFTY_NU_MAX if w > 0.0 else 1e-12 * h_hi
    if not h_lo < h_hi:
        return h_hi, 0, OUT_OF_DOMAIN
    if hefty_length(x_b, z_b, h_hi, EA, w, order)[0] > L0:  # shorter than the tautest cable
        return h_hi, 0, OUT_OF_DOMAIN
    if hefty_length(x_b, z_b, h_lo, EA, w, order)[0] < L0:  # longer than the slackest
        return h_lo, 0, OUT_OF_DOMAIN
    lo, hi = math.log(h_lo), math.log(h_hi)
    if H0 > 0.0 and math.isfinite(H0):
        g = H0
    else:
        g = elastic_catenary_guess(x_b, z_b, L0, EA, w if w > 0.0 else 1e-300)[0]
    u = math.log(g) if g > 0.0 and math.isfinite(g) else hi
    u = min(max(u, lo), hi)
    it = 0
    while it < max(max_iter, 60):
        ha = math.exp(u)
        f, _, _, f_h = hefty_length(x_b, z_b, ha, EA, w, order)
        f -= L0
        it += 1
        # L0 decreases with H: f > 0 means H is too small
        if f > 0.0:
            lo = u
        else:
            hi = u
        step = -f / (f_h * ha)
        un = u + step
        bad = not math.isfinite(un) or un <= lo or un >= hi
        if bad:
            un = 0.5 * (lo + hi)
        if abs(step) <= 1e-13 or abs(f) <= 4e-16 * L0 or hi - lo < 1e-15:
            return math.exp(u if bad else un), it, CONVERGED
        u = un
    return math.exp(u), it, MAX_ITER


@jit
def hefty_forward(
    x_b: float, z_b: float, L0: float, EA: float, w: float, order: int, H0: float, max_iter: int
) -> tuple[float, float, float, float, float, float, int, int]:
    """H of eq. 31 to ``order`` for the length L0, V of eq. 20, and their stiffness, x_b > 0.

    Order 1 is the inextensible catenary's length: its H is the catenary's (`NO_SOLUTION`
    for L0 not longer than the chord). Orders 2, 3: `_hefty_solve`, from ``H0`` where it is
    > 0 and finite. A weightless slack cable has zero forces. A solution outside the domain
    is `OUT_OF_DOMAIN` (H, V stay finite).
    Returns H, V, dH_dx, dH_dz, dV_dx, dV_dz, iterations, status.
    """
    chord = hypot(x_b, z_b)
    if order == 1:
        if w == 0.0:
            H, it, status = 0.0, 0, CONVERGED if L0 > chord else NO_SOLUTION
        else:
            H, _, _, _, _, _, it, status = catenary_forward(x_b, z_b, L0, w)
    elif w == 0.0 and L0 >= chord:
        H, it, status = 0.0, 0, CONVERGED
    else:
        H, it, status = _hefty_solve(x_b, z_b, L0, EA, w, order, H0, max_iter)
    if H == 0.0:  # weightless (order 1: L0 does not depend on H)
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, it, status
    _, l_x, l_z, l_h = hefty_length(x_b, z_b, H, EA, w, order)
    dh_dx = -l_x / l_h
    dh_dz = -l_z / l_h
    q = z_b / x_b
    dv_dx = dh_dx * q - H * q / x_b + 0.5 * w * x_b / chord
    dv_dz = dh_dz * q + H / x_b + 0.5 * w * z_b / chord
    if status == CONVERGED:
        h, m, _ = catenary_shape(x_b, z_b, H, w)
        if not hefty_in_domain(h, m, H, EA, order):
            status = OUT_OF_DOMAIN
    return H, hefty_forces(x_b, z_b, H, w)[0], dh_dx, dh_dz, dv_dx, dv_dz, it, status


# ----- Irvine's elastic catenary (eq. 1-3) -----------------------------------------------


@jit
def irvine(
    H: float, V: float, L0: float, EA: float, w: float
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """End point of a cable for the end forces (H, V), and its derivatives (stable forms).

    H >= 0 (0 only for a straight or folded vertical cable), L0 > 0, EA > 0, w >= 0.
    Returns x, z [m] of B; the compliance dx_dH, dx_dV (= dz_dH), dz_dV [m/N] at fixed L0;
    dx_dL0, dz_dL0 [-] at fixed (H, V); tension_A, tension_B [N].
    """
    wl = w * L0
    b = V - wl  # vertical tension at A (along increasing arc length)
    tb = hypot(H, V)
    ta = hypot(H, b)
    tsum = ta + tb
    tab = ta * tb
    vb = V + b
    e_l = L0 / EA
    if V * b < 0.0:
        # a low point strictly inside the cable: the two asinh add, and w L0 = V - b > 0
        a_b, a_a = V / H, -b / H
        g = (math.asinh(a_b) + math.asinh(a_a)) / w
        gp = (asinh_gap(a_b) + asinh_gap(a_a)) / w
        p = (V / tb - b / ta) / w
    else:
        # same sign: asinh(V/H) - asinh(b/H) = asinh(w L0 K), K = (V + b)/(V TA + b TB)
        k = 1.0 / tb if w == 0.0 else vb / (V * ta + b * tb)
        s1 = asinhc_m1(wl * k)
        lk = L0 * k
        g = lk * (1.0 + s1)
        h2, v2, b2 = H * H, V * V, b * b
        # 1 - H^2/(TA TB) as a sum of positive terms
        q = (h2 * (v2 + b2) + v2 * b2) / ((tab + h2) * tab)
        gp = lk * (s1 + q)  # G - P
        p = lk * h2 / tab
    x = H * (e_l + g)
    z = L0 * (V - 0.5 * wl) * (1.0 / EA + 2.0 / tsum)
    dx_dv = -H * L0 * vb / (tsum * tab)
    dx_dl = H * (1.0 / EA + 1.0 / ta)
    if H == 0.0:  # vertical cable: x = 0 exactly, and the limits of the terms in H
        x, dx_dv, dx_dl = 0.0, 0.0, 0.0
        if not tsum > 0.0:
            z = L0 * V / EA
    return x, z, e_l + gp, dx_dv, e_l + p, dx_dl, b * (1.0 / EA + 1.0 / ta), ta, tb


@jit
def irvine_parameter_derivatives(
    H: float, V: float, L0: float, EA: float, w: float
) -> tuple[float, float, float, float]:
    """Derivatives of Irvine's end point (x, z) with respect to EA and w at fixed (H, V, L0),
    H >= 0: dx_dEA, dz_dEA [m/N], dx_dw, dz_dw [m^2/N].

    With b = V - w L0, T_A = hypot(H, b), T_B = hypot(H, V) and x = H L0/EA + x_c, z =
    L0 (V - w L0/2)/EA + z_c (docs/cables.md): dx/dEA = -H L0/EA^2, dz/dEA = -L0 (V - w L0/2)
    /EA^2, dz/dw = -L0^2/(2 EA) + L0^2 (V b - T_A T_B - H^2)/(T_A (T_A + T_B)^2), and dx/dw =
    (H L0/T_A - x_c)/w without cancellation: with V and b of one sign, H L0^2 K [b/(T_A (T_A +
    T_B)) - K (asinh(e) - e)/e^2], K = (V + b)/(V T_A + b T_B), e = w L0 K; with a low point
    inside the cable (V > 0 > b), -H [g(V/H) + g(-b/H)]/w^2 + H V L0 (V + b)/(w T_A T_B (T_A +
    T_B)), g = `special.asinh_gap`.
    """
    b = V - w * L0
    ta = hypot(H, b)
    tb = hypot(H, V)
    tsum = ta + tb
    h2 = H * H
    vb = V * b
    dx_dea = -H * L0 / (EA * EA)
    dz_dea = -L0 * (V - 0.5 * w * L0) / (EA * EA)
    # V b - T_A T_B = -(H^4 + H^2 (V^2 + b^2))/(T_A T_B + V b) when V b > 0
    same = vb >= 0.0
    cross = -(h2 * h2 + h2 * (V * V + b * b)) / (ta * tb + vb) if same else vb - ta * tb
    dz_dw = -L0 * L0 / (2.0 * EA) + L0 * L0 * (cross - h2) / (ta * tsum * tsum)
    if not tsum > 0.0:  # a slack cable folded at rest: z = L0 V/EA does not depend on w
        dz_dw = -L0 * L0 / (2.0 * EA)
    if H == 0.0:  # a vertical cable has x = 0 whatever w
        return dx_dea, dz_dea, 0.0, dz_dw
    if same:
        k = 1.0 / tb if w == 0.0 else (V + b) / (V * ta + b * tb)
        e = w * L0 * k
        tail = asinhc_m1(e) / e if e != 0.0 else 0.0  # (asinh(e) - e)/e^2
        dx_dw = H * L0 * L0 * k * (b / (ta * tsum) - k * tail)
    else:  # a low point inside: V > 0 > b, so w > 0 and w L0 = V - b
        gaps = asinh_gap(abs(V) / H) + asinh_gap(abs(b) / H)
        dx_dw = -H * gaps / (w * w) + H * V * L0 * (V + b) / (w * ta * tb * tsum)
    return dx_dea, dz_dea, dx_dw, dz_dw


@jit
def elastic_catenary_dV_dH(H: float, V: float, L0: float, EA: float, w: float) -> float:
    """dV/dH [-] of the elastic-catenary inverse at a fixed span (x_b, z_b), from the implicit
    derivatives of `irvine`: [x_V x_L0; z_V z_L0] [dV; dL0] = -[x_H; z_H] dH."""
    _, _, x_h, x_v, z_v, x_l, z_l, _, _ = irvine(H, V, L0, EA, w)
    return -(z_l * x_h - x_l * x_v) / (x_v * z_l - x_l * z_v)


@jit
def elastic_catenary_guess(
    x_b: float, z_b: float, L0: float, EA: float, w: float
) -> tuple[float, float]:
    """(H, V) [N] close to the elastic catenary's, for x_b > 0 and w > 0.

    The shallow elastic parabola, L0 (1 + T/EA) = L + q^2 L^3/(24 T^2) (a cubic in the
    tension T, q the load across the chord), for taut and slightly sagging cables; the
    inextensible catenary of the length stretched by that tension where it is clearly longer
    than the chord (steep, slack cables are far from a parabola of uniform tension).
    """
    chord = hypot(x_b, z_b)
    a = L0 / EA
    c = chord - L0
    q = w * (L0 / chord) * (x_b / chord)
    d = q * q * chord * chord * chord / 24.0
    t_sag = np.cbrt(d / a)
    if c > 0.0:
        t = max(c / a, t_sag)
    elif c < 0.0:
        t = min(t_sag, math.sqrt(d / -c))
    else:
        t = t_sag
    t = max(t, 1e-150)
    # F(T) = a T - c - d/T^2 is increasing and concave; 4 steps leave at most 1.5e-7 of T
    for _ in range(4):
        f = a * t - c - d / (t * t)
        df = a + 2.0 * d / (t * t * t)
        t = max(t - f / df, 0.25 * t)
    H = t * x_b / chord
    V = t * z_b / chord + 0.5 * w * L0
    t_par = 0.5 * (hypot(H, V) + hypot(H, V - w * L0))
    stretched = L0 * (1.0 + min(t_par / EA, 1.0))
    r_m1, span_len = span_ratio_m1(x_b, z_b, stretched)
    if r_m1 > _CAT_SLACK:
        hh, _, _ = solve_shc(r_m1, 1)  # (1 step leaves at most 1e-5 of h: enough to start)
        H = w * x_b / (2.0 * hh)
        V = H * math.sinh(math.asinh(z_b / span_len) + hh)
    return H, V


@jit
def _vertical(
    z_b: float, L0: float, EA: float, w: float
) -> tuple[float, float, float, float, float, float, int, int]:
    """x_b = 0: H = 0 and V of the straight (taut) or folded vertical cable, and its stiffness
    (a folded cable has dH/dx = 0)."""
    half = w * L0 * L0 / (2.0 * EA)
    if z_b >= L0 + half:  # B above A, taut everywhere
        V = 0.5 * w * L0 + EA * (z_b - L0) / L0
    elif z_b <= -(L0 + half):  # B below A, taut everywhere
        V = 0.5 * w * L0 + EA * (z_b + L0) / L0
    else:  # folded: both halves hang
        if w > 0.0:
            dv_dz = 1.0 / (L0 / EA + 2.0 / w)
            return 0.0, 0.5 * w * L0 + z_b * dv_dz, 0.0, 0.0, 0.0, dv_dz, 0, CONVERGED
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0, CONVERGED
    b = V - w * L0
    # lateral stiffness 1/(L0/EA + G), G of irvine() at H = 0
    k = (V + b) / (V * abs(b) + b * abs(V)) if w > 0.0 else 1.0 / abs(V)
    dh_dx = 1.0 / (L0 / EA + L0 * k * (1.0 + asinhc_m1(w * L0 * k)))
    return 0.0, V, dh_dx, 0.0, 0.0, EA / L0, 0, CONVERGED


@jit
def elastic_catenary_forward(
    x_b: float,
    z_b: float,
    L0: float,
    EA: float,
    w: float,
    H0: float,
    V0: float,
    tol: float,
    max_iter: int,
) -> tuple[float, float, float, float, float, float, int, int]:
    """H, V of the elastic catenary of length L0 from A to B = (x_b, z_b), and its stiffness.

    Newton on (log H, V) with the analytic compliance of `irvine` and a trust region (|d log
    H| <= 1, |dV| <= the sum of the end tensions), from (H0, V0) where H0 > 0 and both are
    finite, else from `elastic_catenary_guess`. It stops when the step is below ``tol``
    (relative; the error left is about tol^2) or the residual is at rounding level. A start
    given by the caller goes back, once, to the model's own start when a step shows it is far
    (a step larger than 0.3, or damped) or stops contracting (not at most half the previous
    one). x_b = 0 and w = 0 use closed forms. Where it does not converge (`MAX_ITER`), H and
    V are the last finite iterate (0 if none).

    Returns H, V, dH_dx, dH_dz, dV_dx, dV_dz [N, N/m] (symmetric: dH_dz = dV_dx),
    iterations, status.
    """
    if x_b == 0.0:
        return _vertical(z_b, L0, EA, w)
    if w == 0.0:
        return elastic_forward(x_b, z_b, L0, EA)
    warm = H0 > 0.0 and math.isfinite(H0) and math.isfinite(V0)
    if warm:
        h, v = H0, V0
    else:
        h, v = elastic_catenary_guess(x_b, z_b, L0, EA, w)
    half_wl = 0.5 * w * L0
    inv_ea = 1.0 / EA
    x_tol = 8.0 * EPS * x_b
    l0_tol = 8.0 * EPS * L0
    last = math.inf
    ok = False
    it = 0
    c11 = c12 = c22 = _NAN
    for _ in range(max_iter):
        x, z, c11, c12, c22, _, _, ta, tb = irvine(h, v, L0, EA, w)
        it += 1
        rx = x - x_b
        rz = z - z_b
        det = c11 * c22 - c12 * c12
        du = (c12 * rz - c22 * rx) / (det * h)  # step in log H
        dv = (c12 * rx - c11 * rz) / det
        scale = ta + tb
        step = max(abs(du), abs(dv) / scale)
        damp = 1.0 / max(step, 1.0)
        h_new = h * math.exp(damp * du)
        v_new = v + damp * dv
        good = math.isfinite(h_new + v_new)  # then h_new > 0: |damp du| <= 1
        done = step <= tol
        move = good
        if not done:
            # the residual at rounding: the steps left are rounding noise
            z_tol = l0_tol * (abs(v) + half_wl) * (inv_ea + 2.0 / scale)
            if abs(rx) <= x_tol and abs(rz) <= z_tol:
                done, move = True, False
        lost = False
        if warm:  # (a damped step is larger than _WARM_STEP)
            lost = not done and (not good or not step <= min(_WARM_STEP, 0.5 * last))
            last = step
        if move and not lost:
            h, v = h_new, v_new
        if done:
            ok = True
            break
        if lost:
            h, v = elastic_catenary_guess(x_b, z_b, L0, EA, w)
            warm = False
            last = math.inf
        elif not good:
            break
    if not (math.isfinite(h) and math.isfinite(v)):
        h, v = 0.0, 0.0
    det = c11 * c22 - c12 * c12
    k_xz = -c12 / det
    return h, v, c22 / det, k_xz, k_xz, c11 / det, it, CONVERGED if ok else MAX_ITER


@jit
def elastic_catenary_inverse(
    x_b: float, z_b: float, H: float, EA: float, w: float
) -> tuple[float, float, float, float, int, int]:
    """L0 and V of the elastic catenary with the horizontal tension H, x_b > 0, H > 0.

    Irvine's equations in angle form, sinh(c + d) = V/H, sinh(c - d) = (V - w L0)/H,
    d = h delta, h = w x_b/(2H), S = sinh(h delta)/h, C = cosh(h delta), eps = H/EA:

        delta + eps cosh(c) S = 1,    S sinh(c) (1 + eps cosh(c) C) = z_b/x_b,

    smooth in (c, delta) everywhere (no kink where V or V - w L0 changes sign), solved by
    Newton from the inextensible catenary; L0 = x_b cosh(c) S. A weightless cable is the
    elastic straight cable (eq. 32).
    Returns L0, V, tension_A, tension_B, iterations, status.
    """
    if w == 0.0:
        return straight_inverse(x_b, z_b, H, EA, True)
    h = w * x_b / (2.0 * H)
    e = H / EA
    q = z_b / x_b
    sh = shc(h)
    c = math.asinh(q / sh)
    delta = 1.0 / (1.0 + e * math.cosh(c) * sh)
    done = False
    it = 0
    while it < INVERSE_MAX_ITER and not done:
        hd = h * delta
        S = delta * shc(hd)
        C = math.cosh(hd)
        chc, shc_ = math.cosh(c), math.sinh(c)
        g = 1.0 + e * chc * C
        f1 = delta + e * chc * S - 1.0
        f2 = S * shc_ * g - q
        it += 1
        j11 = e * shc_ * S  # d f1 / dc
        j12 = g  # d f1 / d delta
        j21 = S * (chc + e * C * math.cosh(2.0 * c))
        j22 = shc_ * (C * g + e * chc * (h * S) ** 2)
        det = j11 * j22 - j12 * j21
        dc = -(j22 * f1 - j12 * f2) / det
        dd = -(j11 * f2 - j21 * f1) / det
        lim_c = 1.0 / abs(dc) if dc != 0.0 else math.inf
        lim_d = 0.5 * delta / abs(dd) if dd != 0.0 else math.inf
        damp = min(1.0, lim_c, lim_d)  # delta stays > 0
        at_rounding = abs(f1) <= 4.0 * EPS and abs(f2) <= 4.0 * EPS * (abs(S * shc_ * g) + abs(q))
        done = at_rounding or (abs(dc) <= 1e-12 * max(1.0, abs(c)) and abs(dd) <= 1e-12)
        if not at_rounding and math.isfinite(dc) and math.isfinite(dd):
            c += damp * dc
            delta += damp * dd
        elif not done:
            break  # no finite step: not converged
    hd = h * delta
    return checked_inverse(
        x_b * math.cosh(c) * delta * shc(hd),
        H * math.sinh(c + hd),
        H * math.cosh(c - hd),
        H * math.cosh(c + hd),
        it,
        CONVERGED if done else MAX_ITER,
    )


# ----- every model's inverse by its code (for kernels that take the model as an argument) -

#: model codes: the index of each model in ``cablesag.cables.MODEL_NAMES``
MODEL_MASSLESS = 0
MODEL_ELASTIC = 1
MODEL_HEFTY_R1 = 2
MODEL_HEFTY_R2 = 3
MODEL_HEFTY_R3 = 4
MODEL_CATENARY = 5
MODEL_ELASTIC_CATENARY = 6


@jit
def model_inverse(
    model: int, x_b: float, z_b: float, H: float, EA: float, w: float
) -> tuple[float, float, float, float, int, int]:
    """The inverse kernel of the model with code ``model`` (x_b > 0, H > 0).
    Returns L0, V, tension_A, tension_B, iterations, status."""
    if model == MODEL_MASSLESS or model == MODEL_ELASTIC:
        return straight_inverse(x_b, z_b, H, EA, model == MODEL_ELASTIC)
    if model == MODEL_CATENARY:
        return catenary_inverse(x_b, z_b, H, w)
    if model == MODEL_ELASTIC_CATENARY:
        return elastic_catenary_inverse(x_b, z_b, H, EA, w)
    return hefty_inverse(x_b, z_b, H, EA, w, model - MODEL_HEFTY_R1 + 1)


@jit
def model_stretches(model: int) -> bool:
    """Whether the model's length shrinks under tension (its L0 depends on EA): elastic,
    hefty-r2, hefty-r3 and the elastic catenary."""
    return (
        model == MODEL_ELASTIC
        or model == MODEL_HEFTY_R2
        or model == MODEL_HEFTY_R3
        or model == MODEL_ELASTIC_CATENARY
    )


# ----- batch kernels: loops over the scalar kernels --------------------------------------
# Each loops over flat arrays of one length n: serially below PARALLEL_MIN elements (one
# pose's cables cost only the call), with numba.prange from there on. Results come in one
# float array and one int array (returning each array costs a Python object).


@jit
def _store_forward(values, counts, i, r, L0, w):
    H, V = r[0], r[1]
    values[0, i], values[1, i] = H, V
    values[2, i], values[3, i] = end_tensions(H, V, L0, w)
    values[4, i], values[5, i], values[6, i], values[7, i] = r[2], r[3], r[4], r[5]
    counts[0, i], counts[1, i] = r[6], r[7]


@jit
def _store_inverse(values, counts, i, r):
    values[0, i], values[1, i], values[2, i], values[3, i] = r[0], r[1], r[2], r[3]
    counts[0, i], counts[1, i] = r[4], r[5]


@jit
def _outputs(rows, n):
    return np.empty((rows, n)), np.empty((2, n), dtype=np.int64)


@jit(parallel=True)
def elastic_catenary_forward_batch(x_b, z_b, L0, EA, w, H0, V0, tol, max_iter):
    """`elastic_catenary_forward` on arrays (n,). ``H0``, ``V0``: starts (n,), or arrays of
    length 0 for the model's own start everywhere.

    Returns the forward results: values (8, n) float64, rows H, V, tension_A, tension_B,
    dH_dx, dH_dz, dV_dx, dV_dz; counts (2, n) int64, rows iterations, status.
    """
    n = x_b.size
    values, counts = _outputs(8, n)
    given = H0.size == n
    if n < PARALLEL_MIN:
        for i in range(n):
            h0, v0 = (H0[i], V0[i]) if given else (0.0, 0.0)
            r = elastic_catenary_forward(x_b[i], z_b[i], L0[i], EA[i], w[i], h0, v0, tol, max_iter)
            _store_forward(values, counts, i, r, L0[i], w[i])
    else:
        for i in numba.prange(n):
            h0, v0 = (H0[i], V0[i]) if given else (0.0, 0.0)
            r = elastic_catenary_forward(x_b[i], z_b[i], L0[i], EA[i], w[i], h0, v0, tol, max_iter)
            _store_forward(values, counts, i, r, L0[i], w[i])
    return values, counts


@jit(parallel=True)
def hefty_forward_batch(x_b, z_b, L0, EA, w, order, H0, max_iter):
    """`hefty_forward` on arrays (n,); ``H0`` (n,) or of length 0. Returns the forward
    results (`elastic_catenary_forward_batch`)."""
    n = x_b.size
    values, counts = _outputs(8, n)
    given = H0.size == n
    if n < PARALLEL_MIN:
        for i in range(n):
            h0 = H0[i] if given else 0.0
            r = hefty_forward(x_b[i], z_b[i], L0[i], EA[i], w[i], order, h0, max_iter)
            _store_forward(values, counts, i, r, L0[i], w[i])
    else:
        for i in numba.prange(n):
            h0 = H0[i] if given else 0.0
            r = hefty_forward(x_b[i], z_b[i], L0[i], EA[i], w[i], order, h0, max_iter)
            _store_forward(values, counts, i, r, L0[i], w[i])
    return values, counts


@jit(parallel=True)
def catenary_forward_batch(x_b, z_b, L0, w):
    """`catenary_forward` on arrays (n,). Returns the forward results
    (`elastic_catenary_forward_batch`)."""
    n = x_b.size
    values, counts = _outputs(8, n)
    if n < PARALLEL_MIN:
        for i in range(n):
            _store_forward(
                values, counts, i, catenary_forward(x_b[i], z_b[i], L0[i], w[i]), L0[i], w[i]
            )
    else:
        for i in numba.prange(n):
            _store_forward(
                values, counts, i, catenary_forward(x_b[i], z_b[i], L0[i], w[i]), L0[i], w[i]
            )
    return values, counts


@jit(parallel=True)
def elastic_forward_batch(x_b, z_b, L0, EA):
    """`elastic_forward` on arrays (n,). Returns the forward results
    (`elastic_catenary_forward_batch`)."""
    n = x_b.size
    values, counts = _outputs(8, n)
    if n < PARALLEL_MIN:
        for i in range(n):
            _store_forward(
                values, counts, i, elastic_forward(x_b[i], z_b[i], L0[i], EA[i]), 0.0, 0.0
            )
    else:
        for i in numba.prange(n):
            _store_forward(
                values, counts, i, elastic_forward(x_b[i], z_b[i], L0[i], EA[i]), 0.0, 0.0
            )
    return values, counts


@jit(parallel=True)
def elastic_catenary_inverse_batch(x_b, z_b, H, EA, w):
    """`elastic_catenary_inverse` on arrays (n,).

    Returns the inverse results: values (4, n) float64, rows L0, V, tension_A, tension_B;
    counts (2, n) int64, rows iterations, status.
    """
    n = x_b.size
    values, counts = _outputs(4, n)
    if n < PARALLEL_MIN:
        for i in range(n):
            _store_inverse(
                values, counts, i, elastic_catenary_inverse(x_b[i], z_b[i], H[i], EA[i], w[i])
            )
    else:
        for i in numba.prange(n):
            _store_inverse(
                values, counts, i, elastic_catenary_inverse(x_b[i], z_b[i], H[i], EA[i], w[i])
            )
    return values, counts


@jit(parallel=True)
def catenary_inverse_batch(x_b, z_b, H, w):
    """`catenary_inverse` on arrays (n,). Returns the inverse results
    (`elastic_catenary_inverse_batch`)."""
    n = x_b.size
    values, counts = _outputs(4, n)
    if n < PARALLEL_MIN:
        for i in range(n):
            _store_inverse(values, counts, i, catenary_inverse(x_b[i], z_b[i], H[i], w[i]))
    else:
        for i in numba.prange(n):
            _store_inverse(values, counts, i, catenary_inverse(x_b[i], z_b[i], H[i], w[i]))
    return values, counts


@jit(parallel=True)
def straight_inverse_batch(x_b, z_b, H, EA, elastic):
    """`straight_inverse` on arrays (n,). Returns the inverse results
    (`elastic_catenary_inverse_batch`)."""
    n = x_b.size
    values, counts = _outputs(4, n)
    if n < PARALLEL_MIN:
        for i in range(n):
            _store_inverse(
                values, counts, i, straight_inverse(x_b[i], z_b[i], H[i], EA[i], elastic)
            )
    else:
        for i in numba.prange(n):
            _store_inverse(
                values, counts, i, straight_inverse(x_b[i], z_b[i], H[i], EA[i], elastic)
            )
    return values, counts


@jit
def _store_hefty_orders(values, counts, i, x_b, z_b, H, EA, w, top):
    """`hefty_inverse` to orders 1 .. top, sharing h, m and the terms of eq. 31."""
    h, m, s1 = catenary_shape(x_b, z_b, H, w)
    phis = hefty_series(h, m, s1, H / EA, top, False)
    V, tension_B = hefty_forces(x_b, z_b, H, w)
    inside_1 = hefty_in_domain(h, m, H, EA, 1)
    inside_r = inside_1 and top >= 2 and hefty_in_domain(h, m, H, EA, 2)  # orders 2 and 3
    for k in range(top):
        inside = inside_1 if k == 0 else inside_r
        r = _hefty_result(H, V, tension_B, w, x_b * phis[k], inside)
        values[k, 0, i], values[k, 1, i], values[k, 2, i], values[k, 3, i] = r[0], r[1], r[2], r[3]
        counts[k, 0, i], counts[k, 1, i] = r[4], r[5]


@jit(parallel=True)
def hefty_inverse_batch(x_b, z_b, H, EA, w, top):
    """`hefty_inverse` to orders 1 .. ``top`` at once on arrays (n,), sharing what the orders
    share (the catenary's h and m, the terms of eq. 31, eq. 20's V).

    Returns values (top, 4, n) and counts (top, 2, n): index k is order k + 1, and each is
    the inverse results of `elastic_catenary_inverse_batch`.
    """
    n = x_b.size
    values = np.empty((top, 4, n))
    counts = np.empty((top, 2, n), dtype=np.int64)
    if n < PARALLEL_MIN:
        for i in range(n):
            _store_hefty_orders(values, counts, i, x_b[i], z_b[i], H[i], EA[i], w[i], top)
    else:
        for i in numba.prange(n):
            _store_hefty_orders(values, counts, i, x_b[i], z_b[i], H[i], EA[i], w[i], top)
    return values, counts


@jit(parallel=True)
def irvine_batch(H, V, L0, EA, w):
    """`irvine` on arrays (n,). Returns values (9, n), rows x, z, dx_dH, dx_dV, dz_dV,
    dx_dL0, dz_dL0, tension_A, tension_B."""
    n = H.size
    values = np.empty((9, n))
    if n < PARALLEL_MIN:
        for i in range(n):
            r = irvine(H[i], V[i], L0[i], EA[i], w[i])
            for k in range(9):
                values[k, i] = r[k]
    else:
        for i in numba.prange(n):
            r = irvine(H[i], V[i], L0[i], EA[i], w[i])
            for k in range(9):
                values[k, i] = r[k]
    return values


@jit(parallel=True)
def irvine_parameter_derivatives_batch(H, V, L0, EA, w):
    """`irvine_parameter_derivatives` on arrays (n,). Returns values (4, n), rows dx_dEA,
    dz_dEA, dx_dw, dz_dw."""
    n = H.size
    values = np.empty((4, n))
    if n < PARALLEL_MIN:
        for i in range(n):
            r = irvine_parameter_derivatives(H[i], V[i], L0[i], EA[i], w[i])
            for k in range(4):
                values[k, i] = r[k]
    else:
        for i in numba.prange(n):
            r = irvine_parameter_derivatives(H[i], V[i], L0[i], EA[i], w[i])
            for k in range(4):
                values[k, i] = r[k]
    return values


@jit(parallel=True)
def elastic_catenary_dV_dH_batch(H, V, L0, EA, w):
    """`elastic_catenary_dV_dH` on arrays (n,)."""
    n = H.size
    out = np.empty(n)
    if n < PARALLEL_MIN:
        for i in range(n):
            out[i] = elastic_catenary_dV_dH(H[i], V[i], L0[i], EA[i], w[i])
    else:
        for i in numba.prange(n):
            out[i] = elastic_catenary_dV_dH(H[i], V[i], L0[i], EA[i], w[i])
    return out


@jit
def catenary_shape_array(x_b, z_b, H, w):
    """`catenary_shape`'s h and m on arrays (n,), for the profile and sag formulas."""
    n = x_b.size
    out = np.empty((2, n))
    for i in range(n):
        out[0, i], out[1, i], _ = catenary_shape(x_b[i], z_b[i], H[i], w[i])
    return out
