"""Irvine's elastic catenary (eq. 1-3): the reference model, forward and inverse.

Everything is written without cancellation and, where possible, without dividing by H, so that
taut, light, stiff and vertical cables keep all their digits (see docs/cables.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cablesag._validation import FloatArray
from cablesag.cables._base import (
    CONVERGED,
    MAX_ITER,
    CableModel,
    ForwardResult,
    InverseResult,
    _asinhc_m1,
    _shc_float,
    asinh_gap,
    asinhc_m1,
    shc,
    solve_shc,
)

_EPS = np.finfo(np.float64).eps
_CAT_SLACK = 0.1
# A caller's start whose first Newton step is larger than this (relative) is replaced by the
# model's own: Newton from there costs more than from the model's start.
_WARM_STEP = 0.3


@dataclass(frozen=True)
class IrvineEvaluation:
    """End point of a cable for given end forces, and its compliance.

    ``x``, ``z`` [m]: end point B; ``dx_dH``, ``dx_dV`` (= ``dz_dH``), ``dz_dV`` [m/N]: the
    compliance matrix d(x, z)/d(H, V) at fixed L0; ``dx_dL0``, ``dz_dL0`` [-]: d(x, z)/d(L0) at
    fixed (H, V); ``tension_A``, ``tension_B`` [N].
    """

    x: FloatArray
    z: FloatArray
    dx_dH: FloatArray
    dx_dV: FloatArray
    dz_dV: FloatArray
    dx_dL0: FloatArray
    dz_dL0: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray


def irvine(H, V, L0, EA, w) -> IrvineEvaluation:
    """Evaluate Irvine's equations and their derivatives (vectorised, stable forms).

    Parameters
    ----------
    H : ndarray
        Horizontal tension [N], >= 0 (H = 0 only for a cable that is straight or folded
        vertically).
    V : ndarray
        Vertical tension at B along increasing arc length [N].
    L0 : ndarray
        Unstrained length [m], > 0.
    EA : ndarray
        Axial stiffness [N], > 0.
    w : ndarray
        Weight per unit unstrained length [N/m], >= 0.
    """
    H, V, L0, EA, w = np.broadcast_arrays(
        *(np.asarray(a, dtype=np.float64) for a in (H, V, L0, EA, w))
    )
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x, z, dx_dh, dx_dv, dz_dv, ta, tb = _irvine(H, V, L0, EA, w, light=w == 0.0)
        dx_dl = H * (1.0 / EA + 1.0 / ta)
        dz_dl = (V - w * L0) * (1.0 / EA + 1.0 / ta)
    if np.count_nonzero(H == 0.0):
        dx_dl = np.where(H == 0.0, 0.0, dx_dl)
    return IrvineEvaluation(
        x=x,
        z=z,
        dx_dH=dx_dh,
        dx_dV=dx_dv,
        dz_dV=dz_dv,
        dx_dL0=dx_dl,
        dz_dL0=dz_dl,
        tension_A=ta,
        tension_B=tb,
    )


def _irvine(H, V, L0, EA, w, light=None, cable=None):
    """`irvine` on float arrays of one shape, for callers inside ``np.errstate``: no checks.

    ``light`` marks weightless elements (None: every w > 0). ``cable``: the constants of
    `_cable_terms` for these cables, given by a solver that evaluates them again and again,
    which also promises H > 0. Returns x, z, dx_dH, dx_dV, dz_dV, tension_A, tension_B.
    """
    wl, e_l, half_wl, inv_ea = _cable_terms(L0, EA, w) if cable is None else cable
    b = V - wl  # vertical tension at A (along increasing arc length)
    tb = np.hypot(H, V)
    ta = np.hypot(H, b)
    tsum = ta + tb
    # same sign: asinh(V/H) - asinh(b/H) = asinh(w L0 K), K = (V + b)/(V TA + b TB)
    vb = V + b
    k = vb / (V * ta + b * tb)
    if light is not None and np.count_nonzero(light):
        k = np.where(light, 1.0 / tb, k)
    s1 = _asinhc_m1(wl * k)
    lk = L0 * k
    g = lk * (1.0 + s1)
    h2 = H * H
    tab = ta * tb
    v2, b2 = V * V, b * b
    # 1 - H^2/(TA TB) written as a sum of positive terms
    q = (h2 * (v2 + b2) + v2 * b2) / ((tab + h2) * tab)
    gp = lk * (s1 + q)  # G - P
    p = lk * h2 / tab
    opp = V * b < 0.0  # a low point strictly inside the cable
    if np.count_nonzero(opp):
        # no cancellation there, and w L0 = V - b > 0
        ho, wo = H[opp], w[opp]
        a_b, a_a = V[opp] / ho, -b[opp] / ho
        g[opp] = (np.arcsinh(a_b) + np.arcsinh(a_a)) / wo
        gp[opp] = (asinh_gap(a_b) + asinh_gap(a_a)) / wo
        p[opp] = (V[opp] / tb[opp] - b[opp] / ta[opp]) / wo
    x = H * (e_l + g)
    z = L0 * (V - half_wl) * (inv_ea + 2.0 / tsum)
    dx_dv = -H * L0 * vb / (tsum * tab)
    flat = None if cable is not None else H == 0.0
    if flat is not None and np.count_nonzero(flat):
        # vertical cable: x = 0 exactly, and the limits of the terms in H
        x = np.where(flat, 0.0, x)
        dx_dv = np.where(flat, 0.0, dx_dv)
        z = np.where(tsum > 0, z, L0 * V / EA)
    return x, z, e_l + gp, dx_dv, e_l + p, ta, tb


def _cable_terms(L0, EA, w):
    """w L0, L0/EA, w L0/2 and 1/EA: what `_irvine` needs of a cable besides its forces."""
    wl = w * L0
    return wl, L0 / EA, 0.5 * wl, 1.0 / EA


# ----- initial guesses -------------------------------------------------------------------


def initial_guess(x_b, z_b, L0, EA, w) -> tuple[FloatArray, FloatArray]:
    """(H, V) close to the elastic catenary's, for x_b > 0 and w > 0.

    Two estimates: the shallow elastic parabola (stretch + sag length balance, a cubic in the
    tension) for taut and slightly sagging cables, and the inextensible catenary of the
    stretched length (eq. 15 inverted, a 1-D Newton on sinh(h)/h) for sagging ones.
    """
    chord = np.hypot(x_b, z_b)
    # elastic parabola: L0 (1 + T/EA) = L + q^2 L^3 / (24 T^2), q the load across the chord
    a = L0 / EA
    c = chord - L0
    q = w * (L0 / chord) * (x_b / chord)
    d = q * q * chord**3 / 24.0
    t_el = np.where(c > 0, c / np.where(c > 0, a, 1.0), 0.0)
    t_sag = np.cbrt(d / a)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_slack = np.sqrt(d / np.where(c < 0, -c, np.inf))
    t = np.where(c > 0, np.maximum(t_el, t_sag), np.where(c < 0, np.minimum(t_sag, t_slack), t_sag))
    t = np.maximum(t, 1e-150)
    for _ in range(6):  # F(T) = a T - c - d/T^2 is increasing and concave
        f = a * t - c - d / (t * t)
        df = a + 2.0 * d / t**3
        t = np.maximum(t - f / df, 0.25 * t)
    h_par = t * x_b / chord
    v_par = t * z_b / chord + 0.5 * w * L0

    # sagging cables: the inextensible catenary of the length stretched by the parabola's
    # tension, where that length is clearly longer than the chord (steep, slightly slack
    # cables are far from a parabola of uniform tension)
    t_par = 0.5 * (np.hypot(h_par, v_par) + np.hypot(h_par, v_par - w * L0))
    stretched = L0 * (1.0 + np.minimum(t_par / EA, 1.0))
    span_len = np.sqrt(np.maximum(stretched * stretched - z_b * z_b, 0.0))
    # r - 1 = sqrt(l^2 - z^2)/x - 1 without cancellation
    r_m1 = (stretched - chord) * (stretched + chord) / (x_b * (span_len + x_b))
    sag = np.flatnonzero(r_m1 > _CAT_SLACK)
    if sag.size:
        hh, _ = solve_shc(r_m1[sag], iterations=4)
        h_par[sag] = w[sag] * x_b[sag] / (2.0 * hh)
        m = np.arcsinh(z_b[sag] / span_len[sag])
        v_par[sag] = h_par[sag] * np.sinh(m + hh)
    return h_par, v_par


# ----- closed forms ----------------------------------------------------------------------


def _vertical(z_b, L0, EA, w):
    """x_b = 0: H = 0 and V of the straight (taut) or folded vertical cable, with stiffness."""
    half = w * L0 * L0 / (2.0 * EA)
    up = z_b >= L0 + half  # B above A, taut everywhere
    down = z_b <= -(L0 + half)  # B below A, taut everywhere
    folded = ~(up | down)
    with np.errstate(divide="ignore", invalid="ignore"):
        v_fold = np.where(
            w > 0, 0.5 * w * L0 + z_b / (L0 / EA + 2.0 / np.where(w > 0, w, 1.0)), 0.0
        )
    V = np.where(up, 0.5 * w * L0 + EA * (z_b - L0) / L0, 0.0)
    V = np.where(down, 0.5 * w * L0 + EA * (z_b + L0) / L0, V)
    V = np.where(folded, v_fold, V)
    b = V - w * L0
    # lateral stiffness of a taut vertical cable: 1 / (L0/EA + G), G of irvine() at H = 0
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(w > 0, (V + b) / (V * np.abs(b) + b * np.abs(V)), 1.0 / np.abs(V))
        dh_dx = np.where(folded, 0.0, 1.0 / (L0 / EA + L0 * k * (1.0 + asinhc_m1(w * L0 * k))))
        dv_dz = np.where(
            folded, np.where(w > 0, 1.0 / (L0 / EA + 2.0 / np.where(w > 0, w, 1.0)), 0.0), EA / L0
        )
    return np.zeros_like(V), V, dh_dx, dv_dz


def straight_elastic(x_b, z_b, L0, EA):
    """w = 0: a straight elastic cable (zero forces when slack), with stiffness."""
    chord = np.hypot(x_b, z_b)
    taut = chord > L0
    T = np.where(taut, EA * (chord / L0 - 1.0), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        cs = np.where(chord > 0, x_b / chord, 0.0)
        sn = np.where(chord > 0, z_b / chord, 0.0)
        kl = EA / L0  # along the chord
        kt = np.where(chord > 0, T / chord, 0.0)  # across it
    dh_dx = np.where(taut, kl * cs * cs + kt * sn * sn, 0.0)
    dh_dz = np.where(taut, (kl - kt) * cs * sn, 0.0)
    dv_dz = np.where(taut, kl * sn * sn + kt * cs * cs, 0.0)
    return T * cs, T * sn, dh_dx, dh_dz, dv_dz


# ----- the model -------------------------------------------------------------------------


class ElasticCatenary(CableModel):
    """Irvine's elastic catenary (eq. 1-3), the reference model.

    Forward: Newton on (log H, V) with the analytic compliance, from the better of an elastic
    parabola and an inextensible-catenary guess (or ``H0``/``V0``), iterating only on the
    elements not yet converged. Vertical (x_b = 0) and weightless (w = 0) cables use closed
    forms; a slack weightless cable has zero forces (converged).
    """

    name: ClassVar[str] = "elastic-catenary"

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        shape = x_b.shape
        x_b, z_b, L0, EA, w = (a.reshape(-1) for a in (x_b, z_b, L0, EA, w))
        H0 = V0 = None
        if guess is not None:
            H0, V0 = guess[0].reshape(-1), guess[1].reshape(-1)
        H, V, k_hx, k_hz, k_vx, k_vz, iters, status = _forward_kernel(
            x_b, z_b, L0, EA, w, H0, V0, tol=tol, max_iter=max_iter
        )
        wl = w * L0

        def out(a):
            return a.reshape(shape)

        return ForwardResult(
            H=out(H),
            V=out(V),
            converged=out(status == CONVERGED),
            tension_A=out(np.hypot(H, V - wl)),
            tension_B=out(np.hypot(H, V)),
            iterations=out(iters),
            dH_dx=out(k_hx),
            dH_dz=out(k_hz),
            dV_dx=out(k_vx),
            dV_dz=out(k_vz),
            status=out(status),
        )

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        shape = x_b.shape
        x_b, z_b, H, EA, w = (a.reshape(-1) for a in (x_b, z_b, H, EA, w))
        light = w == 0.0
        if np.count_nonzero(light) == 0:  # every cable heavy: no indexing (a few pay per call)
            out6 = _inverse_newton_floats(x_b, z_b, H, EA, w) if x_b.size <= _FLOATS else None
            if out6 is None:
                out6 = _inverse_newton(x_b, z_b, H, EA, w)
            L0, V, iters, ok, TA, TB = out6
        else:
            L0, V, iters, ok, TA, TB = _inverse_mixed(x_b, z_b, H, EA, w, light)

        def out(a):
            return a.reshape(shape)

        return InverseResult(
            L0=out(L0),
            V=out(V),
            H=out(H),
            tension_A=out(TA),
            tension_B=out(TB),
            converged=out(ok),
            iterations=out(iters),
        )

    def _profile(self, x_b, z_b, H, EA, w, n):
        inv = self._inverse(x_b, z_b, H, EA, w)
        s = np.linspace(0.0, 1.0, n) * inv.L0[..., None]
        vs = inv.V[..., None] - w[..., None] * (inv.L0[..., None] - s)
        with np.errstate(divide="ignore", invalid="ignore"):
            ev = irvine(H[..., None], vs, np.where(s > 0, s, 1.0), EA[..., None], w[..., None])
        x = np.where(s > 0, ev.x, 0.0)
        z = np.where(s > 0, ev.z, 0.0)
        x[..., -1] = x_b
        z[..., -1] = z_b
        return x, z

    def _sag(self, x_b, z_b, H, EA, w):
        inv = self._inverse(x_b, z_b, H, EA, w)
        # deepest point below the chord: where the slope V(s)/H equals the chord's z_b/x_b
        s = inv.L0 - (inv.V - H * z_b / x_b) / np.where(w > 0, w, 1.0)
        s = np.clip(np.where(w > 0, s, 0.0), 0.0, inv.L0)
        vs = inv.V - w * (inv.L0 - s)
        with np.errstate(divide="ignore", invalid="ignore"):
            ev = irvine(H, vs, np.where(s > 0, s, 1.0), EA, w)
        xs = np.where(s > 0, ev.x, 0.0)
        zs = np.where(s > 0, ev.z, 0.0)
        return np.maximum(z_b / x_b * xs - zs, 0.0)


def _inverse_mixed(x_b, z_b, H, EA, w, light):
    """`ElasticCatenary._inverse` on flat arrays with weightless cables (straight, eq. 32)."""
    n = x_b.size
    L0 = np.zeros(n)
    V = np.zeros(n)
    iters = np.zeros(n, dtype=np.int64)
    ok = np.ones(n, dtype=bool)
    if np.count_nonzero(light):
        chord = np.hypot(x_b[light], z_b[light])
        T = H[light] * chord / x_b[light]
        L0[light] = chord / (1.0 + T / EA[light])
        V[light] = H[light] * z_b[light] / x_b[light]
    TA = np.hypot(H, V - w * L0)
    TB = np.hypot(H, V)
    idx = np.flatnonzero(~light)
    if idx.size:
        l0, v, it, conv, ta, tb = _inverse_newton(x_b[idx], z_b[idx], H[idx], EA[idx], w[idx])
        L0[idx], V[idx], iters[idx], ok[idx] = l0, v, it, conv
        TA[idx], TB[idx] = ta, tb
    return L0, V, iters, ok, TA, TB


def _forward_kernel(x_b, z_b, L0, EA, w, H0=None, V0=None, *, tol=1e-10, max_iter=50):
    """The forward problem on validated float arrays of one shape (n,): no checks, no result.

    What `ElasticCatenary.forward` runs after its input checks, and what forward statics calls
    at every evaluation of its equations. ``H0``, ``V0`` (n,) or None: starts, used where
    ``H0 > 0`` and both are finite.

    Returns
    -------
    H, V, dH_dx, dH_dz, dV_dx, dV_dz, iterations, status : ndarray, shape (n,)
    """
    n = x_b.size
    vert = x_b == 0.0
    light = (w == 0.0) & ~vert
    special = np.count_nonzero(vert) + np.count_nonzero(light)
    if special:
        H, V = np.zeros(n), np.zeros(n)
        k_hx, k_hz, k_vx, k_vz = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        iters = np.zeros(n, dtype=np.int64)
        status = np.full(n, CONVERGED, dtype=np.int64)
        if np.count_nonzero(vert):
            h, v, kx, kz = _vertical(z_b[vert], L0[vert], EA[vert], w[vert])
            H[vert], V[vert], k_hx[vert], k_vz[vert] = h, v, kx, kz
        if np.count_nonzero(light):
            h, v, kx, kxz, kz = straight_elastic(x_b[light], z_b[light], L0[light], EA[light])
            H[light], V[light] = h, v
            k_hx[light], k_hz[light], k_vx[light], k_vz[light] = kx, kxz, kxz, kz
        if special == n:
            return H, V, k_hx, k_hz, k_vx, k_vz, iters, status
        idx = np.flatnonzero(~(vert | light))
        args = (x_b[idx], z_b[idx], L0[idx], EA[idx], w[idx])
        g_h = None if H0 is None or V0 is None else H0[idx]
        g_v = None if H0 is None or V0 is None else V0[idx]
    else:
        args = (x_b, z_b, L0, EA, w)
        g_h, g_v = H0, V0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        given = None
        if g_h is None or g_v is None:
            h, v = initial_guess(*args)
        else:
            given = (g_h > 0) & np.isfinite(g_h) & np.isfinite(g_v)
            if np.count_nonzero(given) == given.size:
                h, v = g_h, g_v
            else:
                h, v = initial_guess(*args)
                h = np.where(given, g_h, h)
                v = np.where(given, g_v, v)
        h, v, it, ok, (c11, c12, c22) = _newton(*args, h, v, tol, max_iter, given)
        det = c11 * c22 - c12 * c12
        kx, kxz, kz = c22 / det, -c12 / det, c11 / det
    st = np.where(ok, CONVERGED, MAX_ITER)
    if not special:
        return h, v, kx, kxz, kxz, kz, it, st
    H[idx], V[idx], iters[idx], status[idx] = h, v, it, st
    k_hx[idx], k_hz[idx], k_vx[idx], k_vz[idx] = kx, kxz, kxz, kz
    return H, V, k_hx, k_hz, k_vx, k_vz, iters, status


def _newton(x_b, z_b, L0, EA, w, H, V, tol, max_iter, warm=None):
    """Newton on (log H, V) for x_b > 0, w > 0 (inside ``np.errstate``).

    Elements that have converged are frozen; the working set is compacted to the elements
    still iterating when they are fewer than half of it (so a large batch costs about the
    evaluations it needs, and a small one no indexing). ``warm`` (bool, per element) marks
    starts given by the caller. Such an element goes back once to the model's own start when
    its Newton steps show it is far (a step larger than ``_WARM_STEP``, or damped by the trust
    region) or stop contracting (a step not at most half the previous one): a guess outside
    the region where Newton converges, e.g. the forces of a slack state for a cable that has
    become taut.

    Returns H, V, iterations, converged and the compliance (dx/dH, dx/dV, dz/dV) at the last
    evaluation, arrays (n,).
    """
    n = x_b.size
    outputs: tuple[np.ndarray, ...] | None = None  # made at the first compaction
    pos = None  # positions of the working set in the outputs (None: all, in order)
    xb, zb, l0, ea, ww = x_b, z_b, L0, EA, w
    h, v = H, V  # replaced, never written into, before any restart writes into them
    restart = warm is not None and np.count_nonzero(warm) > 0
    wm = np.array(warm, dtype=bool) if restart else np.zeros(n, dtype=bool)
    last = np.full(n, np.inf)  # size of each element's previous step
    live = np.ones(n, dtype=bool)
    it = np.zeros(n, dtype=np.int64)
    ok = np.zeros(n, dtype=bool)
    c11 = c12 = c22 = h

    def invariants():
        cable = _cable_terms(l0, ea, ww)
        return cable, cable[2], cable[3], (8 * _EPS) * xb, (8 * _EPS) * l0

    cable, half_wl, inv_ea, x_tol, l0_tol = invariants()

    def store() -> None:
        assert outputs is not None
        for out, value in zip(outputs, (h, v, it, ok, c11, c12, c22), strict=True):
            if pos is None:
                out[:] = value
            else:
                out[pos] = value

    for _ in range(max_iter):
        x, z, c11, c12, c22, ta, tb = _irvine(h, v, l0, ea, ww, cable=cable)
        it += live
        rx = x - xb
        rz = z - zb
        det = c11 * c22 - c12 * c12
        du = (c12 * rz - c22 * rx) / (det * h)  # step in log H
        dv = (c12 * rx - c11 * rz) / det
        scale = ta + tb
        step = np.maximum(np.abs(du), np.abs(dv) / scale)
        # trust region: at most a factor e on H and a move of V by the sum of the end tensions
        damp = 1.0 / np.maximum(step, 1.0)
        h_new = h * np.exp(damp * du)
        v_new = v + damp * dv
        # stop when the step is tiny (error left ~ step^2) or the residual is at rounding (looked
        # at only while some element's step is not tiny: its steps may be rounding noise)
        good = np.isfinite(h_new + v_new)  # then h_new > 0: |damp du| <= 1
        done = step <= tol
        move = live & good
        if np.count_nonzero(done) < done.size:
            z_tol = l0_tol * (np.abs(v) + half_wl) * (inv_ea + 2.0 / scale)
            at_rounding = (np.abs(rx) <= x_tol) & (np.abs(rz) <= z_tol)
            done |= at_rounding
            move &= ~at_rounding
        lost = None
        if restart:  # (a damped step is larger than _WARM_STEP)
            far = ~good | ~(step <= np.minimum(_WARM_STEP, 0.5 * last))
            lost = live & wm & ~done & far
            last = step
            move &= ~lost
        h = np.where(move, h_new, h)
        v = np.where(move, v_new, v)
        ok |= live & done
        live &= good & ~done
        if lost is not None and np.count_nonzero(lost):
            back = np.flatnonzero(lost)
            h[back], v[back] = initial_guess(xb[back], zb[back], l0[back], ea[back], ww[back])
            wm[back] = False
            last[back] = np.inf
            live[back] = True
            restart = np.count_nonzero(wm) > 0
        alive = np.count_nonzero(live)
        if alive == 0:
            break
        if alive < 0.5 * live.size and live.size > 16:
            if outputs is None:
                outputs = (h.copy(), v.copy(), it.copy(), ok.copy(), c11, c12, c22)
            store()
            keep = np.flatnonzero(live)
            pos = keep if pos is None else pos[keep]
            xb, zb, l0, ea, ww = x_b[pos], z_b[pos], L0[pos], EA[pos], w[pos]
            h, v, it, ok, wm, last = h[keep], v[keep], it[keep], ok[keep], wm[keep], last[keep]
            cable, half_wl, inv_ea, x_tol, l0_tol = invariants()
            live = np.ones(keep.size, dtype=bool)
    if outputs is None:
        return h, v, it, ok, (c11, c12, c22)
    store()
    return outputs[0], outputs[1], outputs[2], outputs[3], outputs[4:]


_FLOATS = 16  # up to this many cables, the Newton runs in plain floats (one pose's cables)


def _inverse_newton_floats(x_b, z_b, H, EA, w, max_iter=50):
    """`_inverse_newton` cable by cable in plain floats, the same steps and tests.

    A numpy call on a few numbers costs more than its arithmetic: for one pose's cables this
    is several times faster. None where a float operation overflows or divides by zero (the
    array version then handles the special values).
    """
    n = x_b.size
    L0, V, TA, TB = (np.empty(n) for _ in range(4))
    iters = np.zeros(n, dtype=np.int64)
    ok = np.zeros(n, dtype=bool)
    rows = zip(x_b.tolist(), z_b.tolist(), H.tolist(), EA.tolist(), w.tolist(), strict=True)
    eps4 = 4 * _EPS
    try:
        for i, (xb, zb, Hi, EAi, wi) in enumerate(rows):
            h = wi * xb / (2.0 * Hi)
            e = Hi / EAi
            q = zb / xb
            sh = _shc_float(h)
            c = math.asinh(q / sh)
            delta = 1.0 / (1.0 + e * math.cosh(c) * sh)
            done = False
            it = 0
            while it < max_iter and not done:
                hd = h * delta
                S = delta * _shc_float(hd)
                C = math.cosh(hd)
                chc, shc_ = math.cosh(c), math.sinh(c)
                g = 1.0 + e * chc * C
                f1 = delta + e * chc * S - 1.0
                f2 = S * shc_ * g - q
                it += 1
                j11 = e * shc_ * S
                j12 = g
                j21 = S * (chc + e * C * math.cosh(2.0 * c))
                j22 = shc_ * (C * g + e * chc * (h * S) ** 2)
                det = j11 * j22 - j12 * j21
                dc = -(j22 * f1 - j12 * f2) / det
                dd = -(j11 * f2 - j21 * f1) / det
                if dd == 0.0 and not delta > 0.0:
                    return None  # 0/0 in the damping: the array version's values
                lim_c = 1.0 / abs(dc) if dc != 0.0 else math.inf
                lim_d = 0.5 * delta / abs(dd) if dd != 0.0 else math.inf
                damp = min(1.0, lim_c, lim_d)
                f2_scale = abs(S * shc_ * g) + abs(q)
                at_rounding = abs(f1) <= eps4 and abs(f2) <= eps4 * f2_scale
                small_step = abs(dc) <= 1e-12 * max(1.0, abs(c)) and abs(dd) <= 1e-12
                done = at_rounding or small_step
                if not at_rounding and math.isfinite(dc) and math.isfinite(dd):
                    c = c + damp * dc
                    delta = delta + damp * dd
                elif not done:
                    break  # no finite step: not converged (as the array version leaves it)
            hd = h * delta
            S = delta * _shc_float(hd)
            L0[i] = xb * math.cosh(c) * S
            V[i] = Hi * math.sinh(c + hd)
            TA[i] = Hi * math.cosh(c - hd)
            TB[i] = Hi * math.cosh(c + hd)
            iters[i] = it
            ok[i] = done
    except (OverflowError, ZeroDivisionError, ValueError):
        return None
    return L0, V, iters, ok, TA, TB


def _inverse_newton(x_b, z_b, H, EA, w, max_iter=50):
    """(L0, V) for the given H, x_b > 0 and w > 0.

    Irvine's equations in their angle form: with sinh(c + d) = V/H, sinh(c - d) = (V - w L0)/H
    and d = h delta, h = w x_b/(2H), S = sinh(h delta)/h, C = cosh(h delta), eps = H/EA:

        delta + eps cosh(c) S = 1,    S sinh(c) (1 + eps cosh(c) C) = z_b/x_b,

    smooth in (c, delta) for every cable (no kink where V or V - w L0 changes sign), solved by
    Newton from the inextensible catenary (c = m, delta = 1). Then L0 = x_b cosh(c) S.
    """
    h = w * x_b / (2.0 * H)
    e = H / EA
    q = z_b / x_b
    c = np.arcsinh(q / shc(h))
    delta = 1.0 / (1.0 + e * np.cosh(c) * shc(h))
    n = x_b.size
    iters = np.zeros(n, dtype=np.int64)
    ok = np.zeros(n, dtype=bool)
    act = np.arange(n)
    full = True  # act is every element, in order: no gathers and scatters while it is
    for _ in range(max_iter):
        if act.size == 0:
            break
        if full:
            ca, da, ha, ea, qa = c, delta, h, e, q
        else:
            ca, da, ha, ea, qa = c[act], delta[act], h[act], e[act], q[act]
        hd = ha * da
        S = da * shc(hd)
        C = np.cosh(hd)
        chc, shc_ = np.cosh(ca), np.sinh(ca)
        g = 1.0 + ea * chc * C
        f1 = da + ea * chc * S - 1.0
        f2 = S * shc_ * g - qa
        iters[act] += 1  # (all of it when full)
        j11 = ea * shc_ * S  # d f1 / dc
        j12 = g  # d f1 / d delta
        j21 = S * (chc + ea * C * np.cosh(2.0 * ca))
        j22 = shc_ * (C * g + ea * chc * (ha * S) ** 2)
        det = j11 * j22 - j12 * j21
        dc = -(j22 * f1 - j12 * f2) / det
        dd = -(j11 * f2 - j21 * f1) / det
        with np.errstate(divide="ignore"):
            damp = np.minimum(1.0, np.minimum(1.0 / np.abs(dc), 0.5 * da / np.abs(dd)))
        f2_scale = np.abs(S * shc_ * g) + np.abs(qa)
        at_rounding = (np.abs(f1) <= 4 * _EPS) & (np.abs(f2) <= 4 * _EPS * f2_scale)
        small_step = (np.abs(dc) <= 1e-12 * np.maximum(1.0, np.abs(ca))) & (np.abs(dd) <= 1e-12)
        done = at_rounding | small_step
        upd = ~at_rounding & np.isfinite(dc) & np.isfinite(dd)
        keep = ~done & upd
        if full:  # (ca and da are c and delta: the right-hand sides are made first)
            np.copyto(c, ca + damp * dc, where=upd)
            np.copyto(delta, da + damp * dd, where=upd)
            ok |= done
            if np.count_nonzero(keep) == n:
                continue
            full = False
        else:
            c[act[upd]] = ca[upd] + (damp * dc)[upd]
            delta[act[upd]] = da[upd] + (damp * dd)[upd]
            ok[act[done]] = True
        act = act[keep]
    hd = h * delta
    S = delta * shc(hd)
    L0 = x_b * np.cosh(c) * S
    V = H * np.sinh(c + hd)
    return L0, V, iters, ok, H * np.cosh(c - hd), H * np.cosh(c + hd)
