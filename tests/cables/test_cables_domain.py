"""The hefty models' domain, and no model's result marked valid when it is not (issue 13).

Eq. 31 is a series in R = tension/EA (eq. 30) and eq. 20 the first term of a series in
nu = w x_b/H: outside nu <= HEFTY_NU_MAX and (orders 2 and 3) R <= HEFTY_R_MAX the hefty
models flag their results OUT_OF_DOMAIN. The domain is checked here against its definition
computed independently (R from the inextensible catenary's end tensions), and the error of
eq. 31 inside it against the elastic catenary.
"""

from __future__ import annotations

import numpy as np
import pytest

from cablesag import cables

HEFTY = ("hefty-r1", "hefty-r2", "hefty-r3")
PAPER = {"EA": 287178.5, "w": 0.62784}  # the paper's cable (E A0, w)


def _random(n, seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(1.0, 30.0, n)
    z = rng.uniform(-20.0, 20.0, n)
    w = 10.0 ** rng.uniform(-1.3, 1.3, n)
    EA = 10.0 ** rng.uniform(3.0, 7.0, n)
    nu = rng.uniform(0.0, 2.6, n)  # beyond HEFTY_NU_MAX too
    return x, z, w * x / np.maximum(nu, 1e-6), EA, w


@pytest.mark.parametrize("name", ["hefty-r2", "hefty-r3"])
def test_issue_13_reproducers_are_flagged(name):
    m = cables.model(name)
    # H = 1e-3 N on the paper's cable: nu = 5e3, and cosh(nu/2) overflows (L0 was NaN,
    # "converged")
    r = m.inverse(8.0, -4.0, 1e-3, **PAPER)
    assert not bool(r.converged) and int(r.status) == cables.OUT_OF_DOMAIN
    assert "domain" in r.message()
    # H = EA: R = 1.1 (L0 was -1.06 m for hefty-r2 and 10.1 m for hefty-r3, "converged")
    r = m.inverse(8.0, -4.0, PAPER["EA"], **PAPER)
    assert not bool(r.converged) and int(r.status) == cables.OUT_OF_DOMAIN
    assert np.isnan(r.L0) and np.isnan(r.V) and np.isnan(r.tension_A)


@pytest.mark.parametrize("name", HEFTY)
def test_domain_is_nu_and_R_of_the_catenary(name):
    x, z, H, EA, w = _random(3000, 1)
    got = cables.model(name).inverse(x, z, H, EA=EA, w=w)
    cat = cables.model("catenary").inverse(x, z, H, EA=EA, w=w)  # R = its largest tension / EA
    R = np.maximum(cat.tension_A, cat.tension_B) / EA
    inside = cables.nu(x, H, w) <= cables.HEFTY_NU_MAX
    if name != "hefty-r1":  # order 1 has no term in R: it is the catenary's length
        inside &= R <= cables.HEFTY_R_MAX
    assert 0.2 < inside.mean() < 0.95  # both sides are exercised
    np.testing.assert_array_equal(got.converged, inside)
    np.testing.assert_array_equal(got.status[~inside], cables.OUT_OF_DOMAIN)
    assert np.all(np.isnan(got.L0[~inside])) and np.all(got.L0[inside] > 0)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_error_inside_the_domain_is_the_truncation_and_the_shape_term(order):
    # Against the elastic catenary at the same H: eq. 30 truncated at R^order leaves R^order
    # of L0, and eq. 28 (the inextensible catenary's shape) about 0.1 R nu^2 (measured 0.08).
    x, z, H, EA, w = _random(3000, 2)
    got = cables.model(f"hefty-r{order}").inverse(x, z, H, EA=EA, w=w)
    ref = cables.model("elastic-catenary").inverse(x, z, H, EA=EA, w=w)
    cat = cables.model("catenary").inverse(x, z, H, EA=EA, w=w)
    R = np.maximum(cat.tension_A, cat.tension_B) / EA
    nu = cables.nu(x, H, w)
    ok = got.converged
    err = np.abs(got.L0 - ref.L0)[ok] / ref.L0[ok]
    bound = R[ok] ** order + 0.1 * R[ok] * nu[ok] ** 2
    assert np.all(err <= 1.02 * bound)
    # the bound is tight: the truncation is all of the error of straight, stiff cables
    assert np.max(err / bound) > 0.9
    if order > 1:  # inside the domain: at most about a percent of L0
        assert err.max() < 0.015


@pytest.mark.parametrize("name", HEFTY)
def test_forward_outside_the_domain_is_flagged_with_finite_forces(name):
    m = cables.model(name)
    x, z = 10.0, -5.0
    chord = np.hypot(x, z)
    # far too short (R >> 0.1), within the domain, far too long (nu >> 2)
    L0 = np.array([0.5 * chord, 1.001 * chord, 3.0 * chord])
    f = m.forward(x, z, L0, EA=1e4, w=2.0)
    assert f.converged.tolist() == [False, True, False]
    expected_short = cables.NO_SOLUTION if name == "hefty-r1" else cables.OUT_OF_DOMAIN
    assert f.status.tolist() == [expected_short, cables.CONVERGED, cables.OUT_OF_DOMAIN]
    for key in ("H", "V", "tension_A", "tension_B", "dH_dx", "dH_dz", "dV_dx", "dV_dz"):
        assert np.all(np.isfinite(getattr(f, key))), key
    assert np.all(f.H > 0)
    assert float(cables.nu(x, f.H[1], 2.0)) <= cables.HEFTY_NU_MAX


def test_no_model_marks_an_invalid_result_valid():
    # extreme cables: spans from 1e-9 to 1e4 m, H from 1e-9 to 1e15 N, EA from 1e-300 to
    # 1e15 N: wherever a model says converged, L0 > 0 and every force is finite
    rng = np.random.default_rng(13)
    n = 4000
    x = 10.0 ** rng.uniform(-9.0, 4.0, n)
    z = rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-9.0, 4.0, n)
    H = 10.0 ** rng.uniform(-9.0, 15.0, n)
    EA = 10.0 ** rng.uniform(-300.0, 15.0, n)
    w = np.where(rng.random(n) < 0.1, 0.0, 10.0 ** rng.uniform(-3.0, 3.0, n))
    L0 = np.hypot(x, z) * 10.0 ** rng.uniform(-1.0, 1.0, n)
    for name in cables.MODEL_NAMES:
        m = cables.model(name)
        r = m.inverse(x, z, H, EA=EA, w=w)
        ok = r.converged
        assert np.all(r.L0[ok] > 0), name
        for key in ("L0", "V", "tension_A", "tension_B"):
            assert np.all(np.isfinite(getattr(r, key)[ok])), (name, key)
        assert np.all(np.isnan(r.L0[~ok]) | (r.status[~ok] == cables.MAX_ITER)), name
        if m.has_forward:
            f = m.forward(x, z, L0, EA=EA, w=w)
            for key in ("H", "V", "tension_A", "tension_B"):  # finite even where flagged
                assert np.all(np.isfinite(getattr(f, key))), (name, key)
            assert np.all(f.H >= 0), name
