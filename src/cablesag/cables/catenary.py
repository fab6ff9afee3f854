"""The inextensible catenary (eq. 10-17), in numerically stable form."""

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
    solve_shc,
)

#: r - 1 of the tautest cable represented: the placeholder of an unreachable length
TAUT_LIMIT = 1e-15


def catenary_shape(x_b, z_b, H, w):
    """(h, m) of the catenary for H: h = nu/2 = w x_b/(2H) and m = C1 + h (eq. 15).

    C1 + nu/2 = asinh(mu z_b / (2 sinh(nu/2))) = asinh(z_b / (x_b shc(h))), free of the
    cancellation of eq. 15 for small mu x_b.
    """
    h = w * x_b / (2.0 * H)
    m = np.arcsinh(z_b / (x_b * shc(h)))
    return h, m


_FLOATS = 16  # up to this many cables of one shape, the inverse runs in plain floats


def _catenary_floats(x_b, z_b, H, w):
    """`Catenary._inverse`'s L0, V, tension_A, tension_B cable by cable in plain floats, the
    same formulas (a numpy call on a few numbers costs more than its arithmetic). None where
    the shapes differ or a float operation overflows (the array version then)."""
    shape = x_b.shape
    if not (z_b.shape == H.shape == w.shape == shape):
        return None
    n = x_b.size
    L0, V, TA, TB = (np.empty(n) for _ in range(4))
    rows = (a.reshape(-1).tolist() for a in (x_b, z_b, H, w))
    try:
        for i, (xb, zb, Hi, wi) in enumerate(zip(*rows, strict=True)):
            h = wi * xb / (2.0 * Hi)
            s1 = _shc_float(h)
            m = math.asinh(zb / (xb * s1))
            L0[i] = xb * math.cosh(m) * s1
            V[i] = Hi * math.sinh(m + h)
            TA[i] = Hi * math.cosh(m - h)
            TB[i] = Hi * math.cosh(m + h)
    except (OverflowError, ZeroDivisionError, ValueError):
        return None
    return tuple(a.reshape(shape) for a in (L0, V, TA, TB))


def span_ratio_m1(x_b, z_b, L0):
    """sqrt(L0^2 - z_b^2)/x_b - 1 without cancellation (negative: L0 not longer than chord)."""
    chord = np.hypot(x_b, z_b)
    with np.errstate(invalid="ignore"):
        span_len = np.sqrt(np.maximum(L0 * L0 - z_b * z_b, 0.0))
    return (L0 - chord) * (L0 + chord) / (x_b * (span_len + x_b)), span_len


def catenary_forward(x_b, z_b, L0, w):
    """H, V of the catenary of length L0 (x_b > 0, w > 0), its stiffness and a status.

    Solves sqrt(L0^2 - z_b^2) = x_b sinh(h)/h for h = w x_b/(2H); no solution when
    L0 <= chord (status NO_SOLUTION, H and V those of the tautest cable represented).
    """
    r_m1, span_len = span_ratio_m1(x_b, z_b, L0)
    reach = r_m1 > 0
    h, ok = solve_shc(np.where(reach, r_m1, TAUT_LIMIT))
    status = np.where(reach, np.where(ok, CONVERGED, MAX_ITER), NO_SOLUTION)
    span_len = np.where(reach, span_len, x_b * (1.0 + TAUT_LIMIT))
    H = w * x_b / (2.0 * h)
    m = np.arcsinh(z_b / span_len)
    cb = m + h
    V = H * np.sinh(cb)
    # implicit derivatives of Phi = x shc(h) - sqrt(L0^2 - z^2) = 0, h = w x/(2H)
    ds = dshc(h)
    phi_x = shc(h) + h * ds
    phi_h = -x_b * ds * h / H
    phi_z = z_b / span_len
    dh_dx = -phi_x / phi_h
    dh_dz = -phi_z / phi_h
    dhh_dx = h / x_b - h / H * dh_dx
    dhh_dz = -h / H * dh_dz
    dm_dz = np.where(reach, L0 / span_len**2, 1.0 / x_b)
    dv_dx = dh_dx * np.sinh(cb) + H * np.cosh(cb) * dhh_dx
    dv_dz = dh_dz * np.sinh(cb) + H * np.cosh(cb) * (dm_dz + dhh_dz)
    return H, V, status, (dh_dx, dh_dz, dv_dx, dv_dz), h, m


class Catenary(CableModel):
    """Inextensible catenary: V = H sinh(mu x_b + C1), L0 = (sinh C_b - sinh C1)/mu.

    Forward: a cable not longer than its chord has no solution (converged False; H and V are
    those of the tautest cable represented, sqrt(L0^2 - z_b^2)/x_b - 1 = 1e-15). A vertical
    cable (x_b = 0) longer than |z_b| folds: H = 0, V = w (L0 + z_b)/2.
    """

    name: ClassVar[str] = "catenary"

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        out = _catenary_floats(x_b, z_b, H, w) if x_b.size <= _FLOATS else None
        if out is None:
            h, m = catenary_shape(x_b, z_b, H, w)
            L0 = x_b * np.cosh(m) * shc(h)
            out = L0, H * np.sinh(m + h), H * np.cosh(m - h), H * np.cosh(m + h)
        return InverseResult(
            L0=out[0],
            V=out[1],
            H=H,
            tension_A=out[2],
            tension_B=out[3],
            converged=np.ones(x_b.shape, dtype=bool),
            iterations=np.zeros(x_b.shape, dtype=np.int64),
        )

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        shape = x_b.shape
        x_b, z_b, L0, w = (a.reshape(-1) for a in (x_b, z_b, L0, w))
        n = x_b.size
        H, V = np.zeros(n), np.zeros(n)
        k = [np.zeros(n) for _ in range(4)]
        status = np.full(n, CONVERGED, dtype=np.int64)
        chord = np.hypot(x_b, z_b)
        vert = x_b == 0.0
        light = (w == 0.0) & ~vert
        heavy = ~(vert | light)
        if vert.any():
            zc = np.clip(z_b[vert], -L0[vert], L0[vert])
            V[vert] = 0.5 * w[vert] * (L0[vert] + zc)
            k[3][vert] = 0.5 * w[vert]
            status[vert] = np.where(L0[vert] > np.abs(z_b[vert]), CONVERGED, NO_SOLUTION)
        if light.any():  # weightless and inextensible: slack or impossible
            status[light] = np.where(L0[light] > chord[light], CONVERGED, NO_SOLUTION)
        if heavy.any():
            h, v, st, ks, _, _ = catenary_forward(x_b[heavy], z_b[heavy], L0[heavy], w[heavy])
            H[heavy], V[heavy], status[heavy] = h, v, st
            for dst, src in zip(k, ks, strict=True):
                dst[heavy] = src
        return ForwardResult(
            H=H.reshape(shape),
            V=V.reshape(shape),
            converged=(status == CONVERGED).reshape(shape),
            tension_A=np.hypot(H, V - w * L0).reshape(shape),
            tension_B=np.hypot(H, V).reshape(shape),
            iterations=np.where(heavy, 1, 0).reshape(shape),
            dH_dx=k[0].reshape(shape),
            dH_dz=k[1].reshape(shape),
            dV_dx=k[2].reshape(shape),
            dV_dz=k[3].reshape(shape),
            status=status.reshape(shape),
        )

    def _profile(self, x_b, z_b, H, EA, w, n):
        h, m = catenary_shape(x_b, z_b, H, w)
        t = np.linspace(0.0, 1.0, n)
        x = x_b[..., None] * t
        hx = h[..., None] * t  # mu x / 2
        # z(x) = (cosh(mu x + C1) - cosh C1)/mu = x sinh(C1 + mu x/2) shc(mu x/2)
        z = x * np.sinh((m - h)[..., None] + hx) * shc(hx)
        z[..., -1] = z_b
        return x, z

    def _sag(self, x_b, z_b, H, EA, w):
        h, m = catenary_shape(x_b, z_b, H, w)
        mu = w / H
        # deepest point: slope sinh(mu x + C1) = z_b/x_b, mu x* = nu/2 + asinh(q) - asinh(q/s)
        q = z_b / x_b
        s = shc(h)
        b = q / s
        num = q * q * (s * s - 1.0) / (s * s)
        den = q * np.sqrt(1.0 + b * b) + b * np.sqrt(1.0 + q * q)
        with np.errstate(divide="ignore", invalid="ignore"):
            gap = np.where(q != 0.0, np.arcsinh(num / np.where(q != 0.0, den, 1.0)), 0.0)
            xs = np.where(w > 0, x_b / 2.0 + gap / np.where(w > 0, mu, 1.0), 0.0)
        xs = np.clip(xs, 0.0, x_b)
        hx = 0.5 * mu * xs
        zs = xs * np.sinh(m - h + hx) * shc(hx)
        return np.maximum(q * xs - zs, 0.0)
