"""The core's special functions against 40-digit mpmath, across their series and direct forms."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest

from cablesag._core import special

T = np.concatenate([[0.0, 1e-300, 1e-9], np.geomspace(1e-6, 600.0, 400)])


def _rel(got, want):
    return abs(got - want) / max(abs(want), 1e-300)


@pytest.mark.parametrize(
    ("name", "exact", "tol"),
    [
        ("shc", lambda t: mp.sinh(t) / t if t else mp.mpf(1), 4e-16),
        # where the direct form takes over from the series, it cancels: relative errors up to
        # eps / (t^2/6) (shc_m1, asinhc_m1) or 3 eps / t^2 (dshc, asinh_gap)
        ("shc_m1", lambda t: mp.sinh(t) / t - 1 if t else mp.mpf(0), 2e-13),
        ("dshc", lambda t: (t * mp.cosh(t) - mp.sinh(t)) / t**2 if t else mp.mpf(0), 3e-13),
        ("asinhc_m1", lambda t: mp.asinh(t) / t - 1 if t else mp.mpf(0), 2e-13),
        ("asinh_gap", lambda t: mp.asinh(t) - t / mp.sqrt(1 + t * t), 3e-13),
    ],
)
def test_special_functions_match_mpmath(name, exact, tol):
    fn = getattr(special, name)
    for t in T:
        # 40 digits left after the reference's own cancellation (up to t^3 of t)
        with mp.workdps(40 + int(3 * max(0.0, -math.log10(t))) if t else 40):
            want = exact(mp.mpf(float(t)))
            for sign in (1.0, -1.0) if name != "asinh_gap" else (1.0,):
                got = fn(sign * float(t))
                ref = float(want if name in ("shc", "shc_m1", "asinhc_m1") else sign * want)
                if math.isinf(ref):  # beyond the float range: the kernel says so, not nan
                    assert math.isinf(got) and got * ref > 0, (name, t)
                    continue
                assert _rel(got, ref) <= tol, (name, sign * t, got, ref)


def test_hypot_is_sqrt_of_the_sum_of_squares_everywhere():
    rng = np.random.default_rng(1)
    a = rng.choice([-1.0, 1.0], 2000) * 10.0 ** rng.uniform(-320.0, 308.0, 2000)
    b = rng.choice([-1.0, 1.0], 2000) * 10.0 ** rng.uniform(-320.0, 308.0, 2000)
    for x, y in zip(a, b, strict=True):
        got = special.hypot(float(x), float(y))
        assert _rel(got, math.hypot(x, y)) <= 2.3e-16, (x, y)
    assert special.hypot(0.0, 0.0) == 0.0
    assert math.isnan(special.hypot(math.nan, 1.0))
    assert special.hypot(math.inf, 1.0) == math.inf


def test_solve_shc_inverts_sinh_over_t():
    with mp.workdps(40):
        for r in np.geomspace(1e-15, 1e8, 300):
            h, ok, iterations = special.solve_shc(float(r), 30)
            assert ok and iterations <= 4
            want = mp.findroot(
                lambda x, r=r: mp.log(mp.sinh(x) / x) - mp.log1p(mp.mpf(float(r))), mp.mpf(h)
            )
            assert _rel(h, float(want)) <= 1e-13, r
            # the start is within 0.5 %: one step leaves about 1e-5, what a start needs
            assert _rel(special.solve_shc(float(r), 1)[0], float(want)) <= 1e-5, r
