"""d(x_b, z_b)/dEA, d(x_b, z_b)/dw of the elastic catenary and the cable-force sensitivities,
against 50-digit mpmath derivatives of Irvine's plain equations and finite differences of the
public cable solvers."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from cablesag import cables
from cablesag.calibration import cable_force_sensitivities, irvine_parameter_derivatives

# (H, V, L0, EA, w): taut CoGiRo cables, a low point inside the cable (V > 0 > V - w L0),
# nearly horizontal, slack and sagging, a FAST cable, a nearly weightless one, B above A.
CASES = [
    (1000.0, -500.0, 10.0, 2.87e5, 0.628),
    (1000.0, 3.0, 10.0, 2.87e5, 0.628),
    (1000.0, -3e-3, 10.0, 2.87e5, 0.628),
    (50.0, 2.0, 10.0, 2.87e5, 0.628),
    (5.0, -1.0, 12.0, 2.87e5, 0.628),
    (1.5e5, -2.0e5, 300.0, 1.9e8, 98.55),
    (1000.0, -500.0, 10.0, 2.87e5, 1e-7),
    (100.0, 300.0, 20.0, 1e6, 30.0),
]


def _plain(H, V, L0, EA, w):
    """Irvine's equations as printed (no rewriting), at the working precision of mpmath."""
    b = V - w * L0
    x = H * L0 / EA + H / w * (mp.asinh(V / H) - mp.asinh(b / H))
    z = (V * L0 - w * L0**2 / 2) / EA + (mp.sqrt(H**2 + V**2) - mp.sqrt(H**2 + b**2)) / w
    return x, z


def _mp_derivatives(H, V, L0, EA, w):
    with mp.workdps(50):
        args = [mp.mpf(a) for a in (H, V, L0, EA, w)]
        out = {}
        for name, k in (("EA", 3), ("w", 4)):
            for coord, c in (("x", 0), ("z", 1)):

                def f(t, k=k, c=c):
                    a = list(args)
                    a[k] = t
                    return _plain(*a)[c]

                out[f"d{coord}_d{name}"] = float(mp.diff(f, args[k]))
        return out


@pytest.mark.parametrize("case", CASES)
def test_against_mpmath(case):
    d = irvine_parameter_derivatives(*case)
    ref = _mp_derivatives(*case)
    for name, value in ref.items():
        got = float(getattr(d, name))
        assert got == pytest.approx(value, rel=1e-11, abs=1e-30), name


def test_random_cables_against_mpmath(rng):
    worst = 0.0
    for _ in range(60):
        H = 10 ** rng.uniform(0, 4)
        V = rng.uniform(-2, 2) * H * rng.choice([1e-4, 1e-2, 1.0, 3.0])
        L0 = 10 ** rng.uniform(0, 2.5)
        EA = 10 ** rng.uniform(5, 9)
        w = 10 ** rng.uniform(-3, 2)
        d = irvine_parameter_derivatives(H, V, L0, EA, w)
        ref = _mp_derivatives(H, V, L0, EA, w)
        for name, value in ref.items():
            worst = max(worst, abs(float(getattr(d, name)) - value) / abs(value))
    assert worst < 1e-11


def test_against_finite_differences_of_irvine():
    # (not the nearly weightless cable: a step of 1e-13 N/m is below the round-off of x, z)
    H, V, L0, EA, w = (np.array(c) for c in zip(*(c for c in CASES if c[4] > 1e-3), strict=True))
    d = irvine_parameter_derivatives(H, V, L0, EA, w)
    for name, arg, base in (("EA", 3, EA), ("w", 4, w)):
        step = 1e-6 * base
        args_p = [H, V, L0, EA, w]
        args_m = [H, V, L0, EA, w]
        args_p[arg] = base + step
        args_m[arg] = base - step
        ep, em = cables.irvine(*args_p), cables.irvine(*args_m)
        np.testing.assert_allclose(d.__dict__[f"dx_d{name}"], (ep.x - em.x) / (2 * step), rtol=2e-5)
        np.testing.assert_allclose(d.__dict__[f"dz_d{name}"], (ep.z - em.z) / (2 * step), rtol=2e-5)


def test_weightless_limit():
    # w -> 0: a straight elastic cable; dx/dw -> H V L0^2 / (2 T^3), dz/dw -> -L0^2 H^2/(2 T^3)
    # - L0^2 / (2 EA)
    H, V, L0, EA = 800.0, -600.0, 10.0, 2.87e5
    T = np.hypot(H, V)
    d = irvine_parameter_derivatives(H, V, L0, EA, 0.0)
    assert float(d.dx_dw) == pytest.approx(H * V * L0**2 / (2 * T**3), rel=1e-14)
    assert float(d.dz_dw) == pytest.approx(
        -(L0**2) * H**2 / (2 * T**3) - L0**2 / (2 * EA), rel=1e-14
    )
    tiny = irvine_parameter_derivatives(H, V, L0, EA, 1e-9)
    assert float(tiny.dx_dw) == pytest.approx(float(d.dx_dw), rel=1e-6)


def test_vertical_cable_has_no_horizontal_sensitivity():
    d = irvine_parameter_derivatives(0.0, -500.0, 10.0, 2.87e5, 0.628)
    assert float(d.dx_dw) == 0.0 and float(d.dx_dEA) == 0.0
    assert np.isfinite(float(d.dz_dw))


def test_shapes_broadcast():
    d = irvine_parameter_derivatives(np.full((2, 3), 1000.0), -500.0, 10.0, np.full(3, 2.87e5), 0.6)
    assert d.dx_dw.shape == d.dz_dEA.shape == (2, 3)


@pytest.mark.parametrize("case", CASES[:6])
def test_cable_forces_against_the_forward_solver(case):
    # At the end point (x_b, z_b) of the forces, the public forward solver with EA, w or L0
    # perturbed gives the force change the sensitivities predict.
    H, V, L0, EA, w = case
    ev = cables.irvine([H], [V], L0, EA, w)  # (1-d: 0-d inputs fail with a low point inside)
    x_b, z_b = float(ev.x[0]), float(ev.z[0])
    s = cable_force_sensitivities(H, V, L0, EA, w)
    model = cables.model("elastic-catenary")
    scale = np.hypot(H, V)
    for name, index, base in (("L0", 2, L0), ("EA", 3, EA), ("w", 4, w)):
        step = 1e-6 * base
        args = [L0, EA, w]
        hi, lo = list(args), list(args)
        hi[index - 2] = base + step
        lo[index - 2] = base - step
        fp = model.forward(x_b, z_b, hi[0], EA=hi[1], w=hi[2])
        fm = model.forward(x_b, z_b, lo[0], EA=lo[1], w=lo[2])
        assert bool(fp.converged) and bool(fm.converged)
        dH = (float(fp.H) - float(fm.H)) / (2 * step)
        dV = (float(fp.V) - float(fm.V)) / (2 * step)
        # the solver's forces are exact to ~1e-10 of the tension: the differences to ~1e-5
        tol = 1e-5 * scale / step
        assert float(getattr(s, f"dH_d{name}")) == pytest.approx(dH, rel=1e-6, abs=tol), name
        assert float(getattr(s, f"dV_d{name}")) == pytest.approx(dV, rel=1e-6, abs=tol), name
    f = model.forward(x_b, z_b, L0, EA=EA, w=w)
    np.testing.assert_allclose(
        [s.dH_dx, s.dH_dz, s.dV_dx, s.dV_dz],
        [f.dH_dx, f.dH_dz, f.dV_dx, f.dV_dz],
        rtol=1e-7,
    )
