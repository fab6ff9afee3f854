"""The simplified hefty models: eq. 20 for the forces, eq. 31 to order 1, 2 or 3 of R for L0.

Eq. 31 is evaluated with product identities (sinh(k C_b) - sinh(k C1) =
2 cosh(k m) sinh(k nu/2), m = C1 + nu/2) and sinh(t)/t, so that it keeps its digits when
mu x_b is small:

    L0 = x_b [cosh(m) shc(h)
              - (H/2EA) (1 + cosh(2m) shc(2h))                          (order >= 2)
              + (H/EA)^2/4 (3 cosh(m) shc(h) + cosh(3m) shc(3h))]       (order 3)

with h = nu/2 = w x_b/(2H) and m = asinh(z_b/(x_b shc(h))).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from cablesag.cables._base import (
    CONVERGED,
    MAX_ITER,
    NO_SOLUTION,
    CableModel,
    ForwardResult,
    InverseResult,
    _shc_float,
    dshc,
    shc,
)
from cablesag.cables.catenary import catenary_forward, catenary_shape
from cablesag.cables.elastic_catenary import initial_guess


def hefty_length(x_b, z_b, H, EA, w, order):
    """L0 of eq. 31 to ``order`` of R, and its partial derivatives wrt (x_b, z_b, H)."""
    h, m = catenary_shape(x_b, z_b, H, w)
    e = H / EA
    s1, s2, s3 = shc(h), shc(2.0 * h), shc(3.0 * h)
    d1, d2, d3 = dshc(h), dshc(2.0 * h), dshc(3.0 * h)
    cm, sm = np.cosh(m), np.sinh(m)
    phi = cm * s1
    phi_m = sm * s1
    phi_h = cm * d1
    phi_e = np.zeros_like(phi)
    if order >= 2:
        c2, sh2 = np.cosh(2.0 * m), np.sinh(2.0 * m)
        phi = phi - 0.5 * e * (1.0 + c2 * s2)
        phi_m = phi_m - e * sh2 * s2
        phi_h = phi_h - e * c2 * d2
        phi_e = phi_e - 0.5 * (1.0 + c2 * s2)
    if order >= 3:
        c3, sh3 = np.cosh(3.0 * m), np.sinh(3.0 * m)
        phi = phi + 0.25 * e * e * (3.0 * cm * s1 + c3 * s3)
        phi_m = phi_m + 0.75 * e * e * (sm * s1 + sh3 * s3)
        phi_h = phi_h + 0.75 * e * e * (cm * d1 + c3 * d3)
        phi_e = phi_e + 0.5 * e * (3.0 * cm * s1 + c3 * s3)
    q = z_b / (x_b * s1)
    ratio = d1 / s1
    L0 = x_b * phi
    dl_dz = phi_m / (s1 * cm)
    dl_dx = phi - phi_m * q / cm * (1.0 + h * ratio) + phi_h * h
    dl_dh = x_b * ((h / H) * (phi_m * q * ratio / cm - phi_h) + phi_e / EA)
    return L0, dl_dx, dl_dz, dl_dh


def hefty_L0(x_b, z_b, H, EA, w, order):
    """L0 of eq. 31 to ``order`` of R alone: `hefty_length` without its derivatives.

    The inverse problem's kernel (float arrays that broadcast, x_b > 0, H > 0; no checks).
    """
    h = w * x_b / (2.0 * H)
    s1 = shc(h)
    m = np.arcsinh(z_b / (x_b * s1))  # catenary_shape's m, reusing sinh(h)/h
    cm = np.cosh(m)
    phi = cm * s1
    if order >= 2:
        e = H / EA
        phi = phi - 0.5 * e * (1.0 + np.cosh(2.0 * m) * shc(2.0 * h))
        if order >= 3:
            phi = phi + 0.25 * e * e * (3.0 * cm * s1 + np.cosh(3.0 * m) * shc(3.0 * h))
    return x_b * phi


_FLOATS = 16  # up to this many cables of one shape, the inverse runs in plain floats


def _hefty_floats(x_b, z_b, H, EA, w, orders):
    """`Hefty._inverse`'s L0, V, tension_A, tension_B for each order in ``orders``, cable by
    cable in plain floats, the same formulas (a numpy call on a few numbers costs more than
    its arithmetic); the orders share h, m, V and tension_B. None where the shapes differ or a
    float operation overflows (the array version then)."""
    shape = x_b.shape
    if not (z_b.shape == H.shape == EA.shape == w.shape == shape):
        return None
    n = x_b.size
    V, TB = np.empty(n), np.empty(n)
    L0 = {o: np.empty(n) for o in orders}
    TA = {o: np.empty(n) for o in orders}
    top = max(orders)
    rows = (a.reshape(-1).tolist() for a in (x_b, z_b, H, EA, w))
    try:
        for i, (xb, zb, Hi, EAi, wi) in enumerate(zip(*rows, strict=True)):
            h = wi * xb / (2.0 * Hi)
            s1 = _shc_float(h)
            m = math.asinh(zb / (xb * s1))
            cm = math.cosh(m)
            vi = Hi * zb / xb + 0.5 * wi * math.hypot(xb, zb)
            V[i], TB[i] = vi, math.hypot(Hi, vi)
            phi = cm * s1
            phis = [phi]
            if top >= 2:
                e = Hi / EAi
                phi = phi - 0.5 * e * (1.0 + math.cosh(2.0 * m) * _shc_float(2.0 * h))
                phis.append(phi)
                if top >= 3:
                    phi = phi + 0.25 * e * e * (
                        3.0 * cm * s1 + math.cosh(3.0 * m) * _shc_float(3.0 * h)
                    )
                    phis.append(phi)
            for o in orders:
                li = xb * phis[o - 1]
                L0[o][i] = li
                TA[o][i] = math.hypot(Hi, vi - wi * li)
    except (OverflowError, ZeroDivisionError, ValueError):
        return None
    V, TB = V.reshape(shape), TB.reshape(shape)
    return {o: (L0[o].reshape(shape), V, TA[o].reshape(shape), TB) for o in orders}


def _inverse_orders(x_b, z_b, H, EA, w, orders) -> dict[int, InverseResult]:
    """`Hefty(order)._inverse` for each order in ``orders`` at once, sharing what the orders
    share (the kernel's inputs: float arrays that broadcast, x_b > 0, H > 0; no checks)."""
    out = _hefty_floats(x_b, z_b, H, EA, w, orders) if x_b.size <= _FLOATS else None
    if out is None:
        chord = np.hypot(x_b, z_b)
        V = H * z_b / x_b + 0.5 * w * chord
        tB = np.hypot(H, V)
        out = {}
        for o in orders:
            L0 = hefty_L0(x_b, z_b, H, EA, w, o)
            out[o] = (L0, V, np.hypot(H, V - w * L0), tB)
    converged = np.ones(x_b.shape, dtype=bool)
    iterations = np.zeros(x_b.shape, dtype=np.int64)
    return {
        o: InverseResult(
            L0=L0,
            V=V,
            H=H,
            tension_A=tA,
            tension_B=tB,
            converged=converged,
            iterations=iterations,
        )
        for o, (L0, V, tA, tB) in out.items()
    }


class Hefty(CableModel):
    """Simplified hefty cable (Gouttefarde 2012; Nguyen 2013): V = H z_b/x_b + w L/2 (eq. 20),
    L0 from eq. 31 to order 1, 2 or 3 of R. Needs x_b > 0.

    Forward: L0 -> H by a safeguarded Newton-bisection on eq. 31 (decreasing in H) for H from
    nu/2 = log(2 EA/(w x_b)) (R about 1, where the series of eq. 30 stops making sense) up to
    EA x_b/(2L) (tension EA/2); outside that range converged is False and H is the end of the
    range reached (the tautest or the slackest cable represented). Order 1 is the catenary's
    length: its forward problem is the catenary's.
    """

    needs_span: ClassVar[bool] = True

    def __init__(self, order: int) -> None:
        self.order = order

    @property
    def name(self) -> str:  # type: ignore[override]
        return f"hefty-r{self.order}"

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        return _inverse_orders(x_b, z_b, H, EA, w, (self.order,))[self.order]

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        shape = x_b.shape
        x_b, z_b, L0, EA, w = (a.reshape(-1) for a in (x_b, z_b, L0, EA, w))
        n = x_b.size
        chord = np.hypot(x_b, z_b)
        H = np.zeros(n)
        status = np.full(n, CONVERGED, dtype=np.int64)
        iters = np.zeros(n, dtype=np.int64)
        slack_light = (w == 0.0) & (L0 >= chord)  # weightless and slack: zero forces
        if self.order == 1:
            heavy = w > 0
            status[~heavy] = np.where(L0[~heavy] > chord[~heavy], CONVERGED, NO_SOLUTION)
            if heavy.any():
                h, _, st, _, _, _ = catenary_forward(x_b[heavy], z_b[heavy], L0[heavy], w[heavy])
                H[heavy], status[heavy], iters[heavy] = h, st, 1
        else:
            idx = np.flatnonzero(~slack_light)
            if idx.size:
                h, st, it = self._solve(
                    x_b[idx], z_b[idx], L0[idx], EA[idx], w[idx], chord[idx], guess, idx, max_iter
                )
                H[idx], status[idx], iters[idx] = h, st, it
        zero = H == 0.0
        Hs = np.where(zero, 1.0, H)
        _, l_x, l_z, l_h = hefty_length(x_b, z_b, Hs, EA, w, self.order)
        # where H = 0 (weightless order 1: L0 does not depend on H) the quotients are unused
        l_h = np.where(zero, 1.0, l_h)
        dh_dx = np.where(zero, 0.0, -l_x / l_h)
        dh_dz = np.where(zero, 0.0, -l_z / l_h)
        V = np.where(zero, 0.0, H * z_b / x_b + 0.5 * w * chord)
        dv_dx = np.where(zero, 0.0, dh_dx * z_b / x_b - H * z_b / x_b**2 + 0.5 * w * x_b / chord)
        dv_dz = np.where(zero, 0.0, dh_dz * z_b / x_b + H / x_b + 0.5 * w * z_b / chord)
        out = {
            "H": H,
            "V": V,
            "converged": status == CONVERGED,
            "tension_A": np.hypot(H, V - w * L0),
            "tension_B": np.hypot(H, V),
            "iterations": iters,
            "dH_dx": dh_dx,
            "dH_dz": dh_dz,
            "dV_dx": dv_dx,
            "dV_dz": dv_dz,
            "status": status,
        }
        return ForwardResult(**{k: v.reshape(shape) for k, v in out.items()})

    def _solve(self, x_b, z_b, L0, EA, w, chord, guess, idx, max_iter):
        """Safeguarded Newton-bisection on u = log H over [H_lo, H_hi]."""
        order = self.order
        h_hi = 0.5 * EA * x_b / chord
        # slackest cable: where R = tension/EA of the catenary reaches about 1 (the series of
        # eq. 30 diverges beyond, and eq. 31 with it): nu/2 = log(2 EA/(w x_b)), within [1, 300]
        with np.errstate(divide="ignore"):
            h_max = np.clip(np.log(2.0 * EA / np.where(w > 0, w * x_b, 1.0)), 1.0, 300.0)
        h_lo = np.where(w > 0, w * x_b / (2.0 * h_max), 1e-12 * h_hi)
        f_hi = hefty_length(x_b, z_b, h_hi, EA, w, order)[0] - L0
        f_lo = hefty_length(x_b, z_b, h_lo, EA, w, order)[0] - L0
        status = np.full(x_b.shape, CONVERGED, dtype=np.int64)
        too_short = f_hi > 0
        too_long = f_lo < 0
        status[too_short | too_long] = NO_SOLUTION
        lo, hi = np.log(h_lo), np.log(h_hi)
        ww = np.where(w > 0, w, 0.0)
        g_h, _ = initial_guess(x_b, z_b, L0, EA, np.where(w > 0, ww, 1e-300))
        if guess is not None:
            given = guess[0].reshape(-1)[idx]
            g_h = np.where((given > 0) & np.isfinite(given), given, g_h)
        u = np.clip(np.log(np.where(np.isfinite(g_h) & (g_h > 0), g_h, h_hi)), lo, hi)
        H = np.exp(u)
        iters = np.zeros(x_b.shape, dtype=np.int64)
        act = np.flatnonzero(status == CONVERGED)
        done = np.zeros(x_b.shape, dtype=bool)
        for _ in range(max(max_iter, 60)):
            if act.size == 0:
                break
            ua = u[act]
            ha = np.exp(ua)
            f, _, _, f_h = hefty_length(x_b[act], z_b[act], ha, EA[act], w[act], order)
            f = f - L0[act]
            iters[act] += 1
            # F decreases with H: f > 0 means H is too small
            lo[act] = np.where(f > 0, ua, lo[act])
            hi[act] = np.where(f <= 0, ua, hi[act])
            step = -f / (f_h * ha)
            un = ua + step
            bad = ~np.isfinite(un) | (un <= lo[act]) | (un >= hi[act])
            un = np.where(bad, 0.5 * (lo[act] + hi[act]), un)
            fin = (
                (np.abs(step) <= 1e-13)
                | (np.abs(f) <= 4e-16 * L0[act])
                | (hi[act] - lo[act] < 1e-15)
            )
            u[act] = np.where(fin & ~bad, un, np.where(fin, ua, un))
            done[act[fin]] = True
            act = act[~fin]
        status[(status == CONVERGED) & ~done] = MAX_ITER
        H = np.exp(u)
        H = np.where(too_short, h_hi, np.where(too_long, h_lo, H))
        return H, status, iters

    def _profile(self, x_b, z_b, H, EA, w, n):
        # the parabola of eq. 20: load w L spread uniformly over the span
        t = np.linspace(0.0, 1.0, n)
        x = x_b[..., None] * t
        load = (w * np.hypot(x_b, z_b) / (2.0 * H * x_b))[..., None]
        z = z_b[..., None] * t - load * x * (x_b[..., None] - x)
        return x, z

    def _sag(self, x_b, z_b, H, EA, w):
        return w * np.hypot(x_b, z_b) * x_b / (8.0 * H)
