"""Every cable model: analytic limits, symmetry, derivatives, edge cases, input checks."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from cablesag import cables
from cablesag._core import cables as core
from references import mpmath_ref

EC = cables.model("elastic-catenary")
CAT = cables.model("catenary")
FORWARD_MODELS = [n for n in cables.MODEL_NAMES if cables.model(n).has_forward]


def test_model_names_and_lookup():
    assert cables.MODEL_NAMES == (
        "massless",
        "elastic",
        "hefty-r1",
        "hefty-r2",
        "hefty-r3",
        "catenary",
        "elastic-catenary",
    )
    for name in cables.MODEL_NAMES:
        assert cables.model(name).name == name
    with pytest.raises(
        ValueError, match=r"name must be one of .*'elastic-catenary'.*got 'parabola'"
    ):
        cables.model("parabola")


# ----- limits ------------------------------------------------------------------------------


def test_stiff_elastic_catenary_tends_to_the_catenary():
    rng = np.random.default_rng(1)
    x = rng.uniform(1.0, 20.0, 50)
    z = rng.uniform(-10.0, 10.0, 50)
    L0 = np.hypot(x, z) * rng.uniform(1.01, 1.3, 50)
    w = rng.uniform(0.5, 10.0, 50)
    cat = CAT.forward(x, z, L0, EA=1.0, w=w)
    diffs = []
    for EA in (1e6, 1e7, 1e8):
        f = EC.forward(x, z, L0, EA=EA, w=w)
        diffs.append(np.max(np.abs(f.H - cat.H) / cat.H))
    # the difference vanishes like 1/EA
    np.testing.assert_allclose(np.array(diffs[:-1]) / np.array(diffs[1:]), 10.0, rtol=0.05)
    f = EC.forward(x, z, L0, EA=1e13, w=w)
    np.testing.assert_allclose(f.H, cat.H, rtol=1e-8)
    np.testing.assert_allclose(f.V, cat.V, rtol=1e-8, atol=1e-8 * np.max(cat.tension_A))


def test_small_sag_gives_the_hefty_relation_within_eq_18():
    # eq. 18 in our variables: tan(beta) = z/x + L mu/2 + (x z/12) mu^2 + x^4/(48 L) mu^3 + O(mu^4)
    x, z, w = 10.0, -6.0, 1.0
    L = np.hypot(x, z)
    heft = cables.model("hefty-r1")
    res2, res3 = [], []
    for H in (50.0, 100.0, 200.0, 400.0):
        mu = w / H
        tan_cat = float(CAT.inverse(x, z, H, EA=1.0, w=w).V) / H
        tan_lin = float(heft.inverse(x, z, H, EA=1.0, w=w).V) / H
        second = x * z / 12.0 * mu**2
        third = x**4 / (48.0 * L) * mu**3
        res2.append(abs(tan_cat - tan_lin))
        res3.append(abs(tan_cat - tan_lin - second - third))
        assert abs(tan_cat - tan_lin - second) < 2.0 * abs(third)
    res2, res3 = np.array(res2), np.array(res3)
    np.testing.assert_allclose(res2[:-1] / res2[1:], 4.0, rtol=0.1)  # eq. 20 errs as mu^2
    np.testing.assert_allclose(res3[:-1] / res3[1:], 16.0, rtol=0.1)  # eq. 18 to mu^3: mu^4


def test_paper_cable_order_2_tracks_the_elastic_catenary_far_better_than_order_1():
    EA, w = 35e9 * 8.2051e-6, 0.62784  # the paper's cable
    rng = np.random.default_rng(7)
    x = rng.uniform(1.0, 15.0, 200)
    z = rng.uniform(-6.0, -0.5, 200)
    H = rng.uniform(100.0, 3000.0, 200)
    ref = EC.inverse(x, z, H, EA=EA, w=w).L0
    err = {
        k: np.abs(cables.model(f"hefty-r{k}").inverse(x, z, H, EA=EA, w=w).L0 - ref)
        for k in (1, 2, 3)
    }
    # measured: err2/err1 has median 0.006 and max 0.03; errors 50 mm (r1) vs 0.3 mm (r2)
    ratio = err[2] / err[1]
    assert np.all(ratio < 0.05) and np.median(ratio) < 0.01
    assert np.median(err[1]) > 0.02 and np.median(err[2]) < 1e-3
    # order 2 is truncated at eta^2 L (the rest of 1/(1 + eta)): order 3 removes it
    tension = EC.inverse(x, z, H, EA=EA, w=w).tension_A
    np.testing.assert_allclose(
        np.median(err[2]), np.median((tension / EA) ** 2 * np.hypot(x, z)), rtol=0.3
    )
    assert np.median(err[3]) < np.median(err[2]) / 50.0


def test_hefty_length_equals_the_series_of_eq_31_at_high_precision():
    # eq. 31 literally at 60 digits against our cancellation-free form, for mu x_b down to 1e-9
    EA, w = 2.9e5, 0.62784
    for x, z, H in ((10.0, -5.0, 500.0), (3.0, 4.0, 2e4), (10.0, -5.0, 6.2784e9)):
        with mp.workdps(60):
            mu = mp.mpf(w) / H
            nu = mu * x
            c1 = mp.asinh(mu * z / (2 * mp.sinh(nu / 2))) - nu / 2
            cb = c1 + nu
            o1 = (mp.sinh(cb) - mp.sinh(c1)) / mu
            o2 = -(H / (4 * EA * mu)) * (2 * nu - mp.sinh(2 * c1) + mp.sinh(2 * cb))
            o3 = -(mp.mpf(H) ** 2 / (12 * EA**2 * mu)) * (
                9 * mp.sinh(c1) - 9 * mp.sinh(cb) + mp.sinh(3 * c1) - mp.sinh(3 * cb)
            )
        for k, ref in ((1, o1), (2, o1 + o2), (3, o1 + o2 + o3)):
            # the formula (the core's kernel, any R), then the model (flags R > HEFTY_R_MAX)
            assert core.hefty_length(x, z, H, EA, w, k)[0] == pytest.approx(float(ref), rel=1e-14)
            got = cables.model(f"hefty-r{k}").inverse(x, z, H, EA=EA, w=w)
            R = float(max(got.tension_A, got.tension_B)) / EA if bool(got.converged) else None
            if k == 1 or H < 1e4:
                assert bool(got.converged) and (k == 1 or R < cables.HEFTY_R_MAX)
                assert float(got.L0) == pytest.approx(float(ref), rel=1e-14)
            else:  # R = 0.115 and 2.4e4
                assert int(got.status) == cables.OUT_OF_DOMAIN and np.isnan(got.L0)


def test_taut_catenary_keeps_its_digits():
    # mu x_b from 1e-3 down to 1e-10, where the printed eq. 15 cancels: 60-digit reference
    x, z, w = 20.0, 7.0, 1.0
    for H in (2e4, 2e7, 2e11):  # mu x_b = 1e-3, 1e-6, 1e-10
        got = CAT.inverse(x, z, H, EA=1.0, w=w)
        with mp.workdps(60):
            mu = mp.mpf(w) / H
            e = mp.exp(mu * x)
            c1 = mp.log((mp.sqrt(mu**2 * z**2 + e + 1 / e - 2) + mu * z) / (e - 1))
            cb = mu * x + c1
            L0 = (mp.sinh(cb) - mp.sinh(c1)) / mu
            V = H * mp.sinh(cb)
        assert float(got.L0) == pytest.approx(float(L0), rel=1e-15)
        assert float(got.V) == pytest.approx(float(V), rel=1e-13)
        if H > 1e10:  # L0 - L = 2e-20 L: the length is the chord in floating point
            continue
        back = CAT.forward(x, z, got.L0, EA=1.0, w=w)
        assert bool(back.converged)
        # H is ill-conditioned there (dH/H = dL0/L0 / (L0/L - 1)): compare through L0
        assert float(CAT.inverse(x, z, back.H, EA=1.0, w=w).L0) == pytest.approx(
            float(got.L0), rel=1e-15
        )


def test_elastic_model_is_the_weightless_elastic_catenary():
    rng = np.random.default_rng(3)
    x, z = rng.uniform(0.5, 20.0, 30), rng.uniform(-10.0, 10.0, 30)
    L0 = np.hypot(x, z) * rng.uniform(0.95, 1.05, 30)
    a = cables.model("elastic").forward(x, z, L0, EA=1e5, w=0.0)
    b = EC.forward(x, z, L0, EA=1e5, w=0.0)
    np.testing.assert_allclose(a.H, b.H, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(a.V, b.V, rtol=1e-12, atol=1e-9)
    taut = L0 < np.hypot(x, z)
    assert np.all(a.H[~taut] == 0.0) and np.all(a.converged)
    T = 1e5 * (np.hypot(x, z) / L0 - 1.0)
    np.testing.assert_allclose(np.hypot(a.H, a.V)[taut], T[taut], rtol=1e-12)
    inv = cables.model("elastic").inverse(x, z, 100.0, EA=1e5, w=1.0)
    np.testing.assert_allclose(inv.L0, np.hypot(x, z) / (1.0 + inv.tension_B / 1e5), rtol=1e-15)


# ----- invariants ------------------------------------------------------------------------


@pytest.mark.parametrize("name", FORWARD_MODELS)
def test_mirror_symmetry(name):
    # the same cable seen from B: z -> -z, V -> w L0 - V (the heavy models), ends swapped
    m = cables.model(name)
    rng = np.random.default_rng(5)
    x, z = rng.uniform(1.0, 20.0, 40), rng.uniform(-10.0, 10.0, 40)
    L0 = np.hypot(x, z) * rng.uniform(1.001, 1.3, 40)
    a = m.forward(x, z, L0, EA=1e5, w=2.0)
    b = m.forward(x, -z, L0, EA=1e5, w=2.0)
    # the hefty models flag the slackest of these cables (nu = w x_b/H > HEFTY_NU_MAX), the
    # same in both directions
    np.testing.assert_array_equal(a.status, b.status)
    ok = a.converged
    assert ok.mean() > (0.3 if name.startswith("hefty") else 0.999)
    np.testing.assert_allclose(a.H, b.H, rtol=1e-10)
    if name.startswith("hefty"):  # eq. 20 puts half the chord's weight (w L) at each end
        assert np.all(a.status[~ok] == cables.OUT_OF_DOMAIN)
        assert np.all(cables.nu(x, a.H, 2.0)[~ok] > 0.999 * cables.HEFTY_NU_MAX)
        np.testing.assert_allclose(a.V + b.V, 2.0 * np.hypot(x, z), rtol=1e-10)
    elif name != "elastic":
        np.testing.assert_allclose(a.V + b.V, 2.0 * L0, rtol=1e-10)
        np.testing.assert_allclose(a.tension_A, b.tension_B, rtol=1e-10)


@pytest.mark.parametrize("name", FORWARD_MODELS)
def test_forward_inverts_the_inverse(name):
    m = cables.model(name)
    rng = np.random.default_rng(6)
    x, z = rng.uniform(1.0, 20.0, 40), rng.uniform(-10.0, 10.0, 40)
    H = rng.uniform(20.0, 2000.0, 40)
    inv = m.inverse(x, z, H, EA=3e5, w=1.5)
    f = m.forward(x, z, inv.L0, EA=3e5, w=1.5)
    assert f.converged.all()
    np.testing.assert_allclose(f.H, H, rtol=1e-7)
    np.testing.assert_allclose(f.V, inv.V, rtol=1e-7, atol=1e-7 * H.max())


@pytest.mark.parametrize("name", FORWARD_MODELS)
def test_stiffness_matches_finite_differences(name):
    m = cables.model(name)
    rng = np.random.default_rng(8)
    x, z = rng.uniform(2.0, 20.0, 20), rng.uniform(-10.0, 10.0, 20)
    L0 = np.hypot(x, z) * rng.uniform(1.02, 1.3, 20)
    if name == "elastic":
        L0 = np.hypot(x, z) * rng.uniform(0.97, 0.99, 20)
    kw = {"EA": 2e4, "w": 3.0}
    f = m.forward(x, z, L0, **kw)
    d = 1e-6 * np.hypot(x, z)

    def fd(dx, dz):
        p = m.forward(x + dx, z + dz, L0, **kw)
        q = m.forward(x - dx, z - dz, L0, **kw)
        return (p.H - q.H) / (2 * d), (p.V - q.V) / (2 * d)

    hx, vx = fd(d, 0.0)
    hz, vz = fd(0.0, d)
    scale = np.abs(f.dH_dx) + np.abs(f.dV_dz)
    # where the hefty models flag a slack cable (nu > HEFTY_NU_MAX), H is a placeholder
    ok = f.converged
    assert ok.mean() > (0.3 if name.startswith("hefty") else 0.999)
    for got, want in ((f.dH_dx, hx), (f.dH_dz, hz), (f.dV_dx, vx), (f.dV_dz, vz)):
        np.testing.assert_array_less(np.abs(got - want)[ok], 1e-6 * scale[ok])


def test_elastic_catenary_stiffness_is_symmetric_and_positive():
    rng = np.random.default_rng(9)
    x, z = rng.uniform(0.1, 30.0, 200), rng.uniform(-20.0, 20.0, 200)
    L0 = np.hypot(x, z) * rng.uniform(0.9, 1.5, 200)
    f = EC.forward(x, z, L0, EA=1e5, w=2.0)
    np.testing.assert_allclose(f.dH_dz, f.dV_dx, rtol=1e-12)
    assert np.all(f.dH_dx > 0) and np.all(f.dV_dz > 0)
    assert np.all(f.dH_dx * f.dV_dz - f.dH_dz**2 > 0)


# ----- edge cases --------------------------------------------------------------------------


@pytest.mark.parametrize("z_b", [-10.0, 10.0])
@pytest.mark.parametrize("ratio", [0.99, 1.2])
def test_vertical_cable_is_the_limit_of_near_vertical_ones(z_b, ratio):
    EA, w, L0 = 1e4, 5.0, ratio * abs(z_b)
    f = EC.forward(0.0, z_b, L0, EA=EA, w=w)
    assert bool(f.converged) and float(f.H) == 0.0
    # the 40-digit Newton reference just off the vertical
    s = mpmath_ref.forward(1e-7, z_b, L0, EA, w)
    T = max(s.tension_A, s.tension_B)
    assert float(f.V) == pytest.approx(s.V, abs=1e-6 * T)
    assert float(f.tension_A) == pytest.approx(s.tension_A, abs=1e-6 * T)
    near = EC.forward(1e-7, z_b, L0, EA=EA, w=w)
    assert float(near.H) == pytest.approx(s.H, rel=1e-9)


def test_vertical_taut_cable_closed_form():
    # B 10 m above A on a 9.9 m cable of 1e4 N/m: V at B carries the stretch and the weight
    f = EC.forward(0.0, 10.0, 9.9, EA=1e4, w=5.0)
    stretch = (10.0 - 9.9) / 9.9 * 1e4  # the mean tension
    assert float(f.V) == pytest.approx(stretch + 0.5 * 5.0 * 9.9, rel=1e-13)
    assert float(f.tension_A) == pytest.approx(stretch - 0.5 * 5.0 * 9.9, rel=1e-13)
    assert float(f.dV_dz) == pytest.approx(1e4 / 9.9, rel=1e-13)
    # lateral stiffness: H grows linearly as B moves sideways
    side = EC.forward(1e-7, 10.0, 9.9, EA=1e4, w=5.0)
    assert float(f.dH_dx) == pytest.approx(float(side.H) / 1e-7, rel=1e-9)


@pytest.mark.parametrize("z_b", [-15.0, 15.0])
def test_nearly_vertical_cables_down_to_1e_6(z_b):
    x = 1e-6 * abs(z_b)
    for ratio in (0.999, 1.0, 1.001, 1.5):
        L0 = ratio * np.hypot(x, z_b)
        f = EC.forward(x, z_b, L0, EA=5e4, w=3.0)
        s = mpmath_ref.forward(x, z_b, L0, 5e4, 3.0)
        assert bool(f.converged)
        assert float(f.H) == pytest.approx(s.H, rel=1e-9)
        assert float(f.V) == pytest.approx(s.V, abs=1e-9 * max(s.tension_A, s.tension_B))


def test_length_within_1e_9_of_the_chord():
    x, z = 12.0, -5.0
    chord = np.hypot(x, z)
    for eps in (-1e-9, -1e-12, 0.0, 1e-12, 1e-9):
        for EA, w in ((1e7, 0.05), (1e4, 20.0)):
            L0 = chord * (1.0 + eps)
            f = EC.forward(x, z, L0, EA=EA, w=w)
            s = mpmath_ref.forward(x, z, L0, EA, w)
            assert bool(f.converged)
            assert float(f.H) == pytest.approx(s.H, rel=1e-9)


@pytest.mark.parametrize("name", FORWARD_MODELS)
def test_length_exactly_the_chord_is_finite_and_silent(name):
    # inclined, B above A, horizontal, nearly and exactly vertical (up and down), weightless
    x = np.array([12.0, 12.0, 30.0, 1e-6, 0.0, 0.0, 12.0, 12.0])
    z = np.array([-5.0, 5.0, 0.0, -10.0, -7.0, 7.0, -5.0, 5.0])
    w = np.array([0.62784, 2.0, 20.0, 1.0, 1.0, 1.0, 0.0, 0.0])
    model = cables.model(name)
    if model.needs_span:
        x[x == 0.0] = 1e-6
    L0 = np.hypot(x, z)
    with np.errstate(all="raise"):  # not a single floating-point warning on the way
        f = model.forward(x, z, L0, EA=1e5, w=w)
        g = model.forward(x, z, L0, EA=1e5, w=w, H0=1.01 * f.H + 1.0, V0=f.V)
    for r in (f, g):
        for key in ("H", "V", "tension_A", "tension_B", "dH_dx", "dH_dz", "dV_dx", "dV_dz"):
            assert np.all(np.isfinite(getattr(r, key))), key
    if name == "elastic-catenary":
        assert f.converged.all() and g.converged.all()
        np.testing.assert_allclose(g.H, f.H, rtol=1e-10, atol=1e-10 * np.max(f.tension_B))
        for i in np.flatnonzero(w > 0):
            s = mpmath_ref.forward(x[i], z[i], L0[i], 1e5, w[i])
            assert float(f.H[i]) == pytest.approx(s.H, rel=1e-9, abs=1e-12 * s.tension_B)
            assert float(f.V[i]) == pytest.approx(s.V, abs=1e-9 * max(s.tension_A, s.tension_B))
        # weightless and straight: no stretch, no force
        np.testing.assert_array_equal(f.H[w == 0], 0.0)


def test_very_slack_and_b_above_a():
    for x, z in ((10.0, 8.0), (10.0, -8.0), (0.5, 18.0)):
        L0 = 1.5 * np.hypot(x, z)
        f = EC.forward(x, z, L0, EA=1e5, w=4.0)
        s = mpmath_ref.forward(x, z, L0, 1e5, 4.0)
        assert bool(f.converged)
        assert float(f.H) == pytest.approx(s.H, rel=1e-9)
        assert float(f.V) == pytest.approx(s.V, rel=1e-9)
    # B above A: V pulls up at B (tension at B is the largest)
    f = EC.forward(10.0, 8.0, 14.0, EA=1e5, w=4.0)
    assert float(f.V) > 0 and float(f.tension_B) > float(f.tension_A)


def test_weightless_slack_elastic_catenary_has_zero_forces():
    f = EC.forward(3.0, 4.0, 6.0, EA=1e5, w=0.0)
    assert bool(f.converged) and float(f.H) == 0.0 and float(f.V) == 0.0


def test_catenary_shorter_than_chord_reports_no_solution():
    f = CAT.forward([10.0, 10.0], [-5.0, -5.0], [10.0, 12.0], EA=1.0, w=1.0)
    assert f.converged.tolist() == [False, True]
    assert int(f.status[0]) == cables.NO_SOLUTION
    assert np.all(np.isfinite(f.H)) and np.all(np.isfinite(f.V))
    assert "no solution" in f.message(0)
    assert f.message(1) == "converged"


def test_catenary_vertical_cable_folds():
    f = CAT.forward(0.0, -4.0, 10.0, EA=1.0, w=2.0)
    assert bool(f.converged) and float(f.H) == 0.0
    assert float(f.V) == pytest.approx(2.0 * (10.0 - 4.0) / 2.0)


def test_hefty_models_out_of_range_report_it():
    m = cables.model("hefty-r2")
    f = m.forward(10.0, -5.0, [1.0, 11.3, 1e6], EA=2.9e5, w=0.6)
    assert f.converged.tolist() == [False, True, False]
    assert np.all(np.isfinite(f.H)) and np.all(f.H > 0)


def test_hefty_models_need_a_span():
    for k in (1, 2, 3):
        m = cables.model(f"hefty-r{k}")
        with pytest.raises(ValueError, match=r"x_b must be > 0 \[m\] .*got 0.0"):
            m.forward(0.0, -5.0, 6.0, EA=1e5, w=1.0)
        with pytest.raises(ValueError, match=r"x_b must be > 0"):
            m.inverse([1.0, 0.0], -5.0, 100.0, EA=1e5, w=1.0)


def test_massless_has_no_forward_problem():
    m = cables.model("massless")
    assert m.has_forward is False
    with pytest.raises(ValueError, match="no forward problem"):
        m.forward(1.0, 1.0, 1.5, EA=1e5, w=1.0)
    inv = m.inverse(3.0, -4.0, 30.0, EA=1e5, w=1.0)
    assert float(inv.L0) == 5.0 and float(inv.V) == -40.0
    assert float(inv.tension_A) == float(inv.tension_B) == 50.0


# ----- profiles and sag ----------------------------------------------------------------------


@pytest.mark.parametrize("name", cables.MODEL_NAMES)
def test_profile_runs_from_a_to_b_and_sag_is_below_the_chord(name):
    m = cables.model(name)
    x, z = np.array([10.0, 4.0]), np.array([-5.0, 3.0])
    px, pz = m.profile(x, z, 50.0, EA=1e5, w=2.0, n=201)
    assert px.shape == pz.shape == (2, 201)
    np.testing.assert_allclose(px[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(pz[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(px[:, -1], x)
    np.testing.assert_allclose(pz[:, -1], z)
    sag = m.sag(x, z, 50.0, EA=1e5, w=2.0)
    below = (z[:, None] / x[:, None]) * px - pz
    np.testing.assert_allclose(sag, below.max(axis=-1), rtol=1e-3, atol=1e-12)


def test_sags_agree_in_the_parabolic_limit():
    x, z, H, w = 20.0, -4.0, 2000.0, 1.0
    exact = float(EC.sag(x, z, H, EA=1e9, w=w))
    cat = float(CAT.sag(x, z, H, EA=1.0, w=w))
    par = float(cables.model("hefty-r1").sag(x, z, H, EA=1.0, w=w))
    assert cat == pytest.approx(exact, rel=1e-5)
    assert par == pytest.approx(cat, rel=1e-2)  # nu = 0.01


# ----- API: shapes, warm starts, indicators, bad input ---------------------------------------


def test_broadcasting_scalars_and_loops():
    x = np.linspace(1.0, 10.0, 4)
    z = np.array([[-3.0], [2.0], [5.0]])
    f = EC.forward(x, z, 12.0, EA=1e5, w=2.0)
    assert f.H.shape == (3, 4) and f.converged.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            g = EC.forward(x[j], z[i, 0], 12.0, EA=1e5, w=2.0)
            assert g.H.shape == ()
            assert float(g.H) == pytest.approx(f.H[i, j], rel=1e-14)
    inv = EC.inverse(x, z, f.H, EA=1e5, w=2.0)
    assert inv.L0.shape == (3, 4)
    assert np.asarray(cables.nu(2.0, 10.0, 1.0)).shape == ()


def test_warm_start_cuts_iterations():
    rng = np.random.default_rng(10)
    x, z = rng.uniform(1.0, 20.0, 500), rng.uniform(-10.0, 10.0, 500)
    L0 = np.hypot(x, z) * rng.uniform(0.95, 1.3, 500)
    cold = EC.forward(x, z, L0, EA=1e5, w=2.0)
    warm = EC.forward(x * (1 + 1e-4), z, L0, EA=1e5, w=2.0, H0=cold.H, V0=cold.V)
    again = EC.forward(x * (1 + 1e-4), z, L0, EA=1e5, w=2.0)
    assert warm.converged.all()
    np.testing.assert_allclose(warm.H, again.H, rtol=1e-10)
    assert warm.iterations.mean() < cold.iterations.mean()
    assert warm.iterations.mean() < 3.2 and warm.iterations.max() <= 4


def test_warm_start_from_a_slack_state_towards_a_taut_one():
    # The forces of a slack state (H ~ 70 N) as the start of a cable that has become taut: Newton
    # from there runs away; the solver must go back to its own start and converge.
    x, z, L0, EA, w = 9.130954975912939, -4.518562819719968, 10.124515151252753, 287178.5, 0.62784
    f = EC.forward(x, z, L0, EA=EA, w=w, H0=69.545, V0=-30.081)
    s = mpmath_ref.forward(x, z, L0, EA, w)
    assert bool(f.converged)
    assert float(f.H) == pytest.approx(s.H, rel=1e-9)
    assert float(f.V) == pytest.approx(s.V, abs=1e-9 * max(s.tension_A, s.tension_B))
    assert int(f.iterations) <= int(EC.forward(x, z, L0, EA=EA, w=w).iterations) + 2


@pytest.mark.parametrize("start", ["slack", "taut", "wild"])
def test_any_warm_start_converges_to_the_cold_solution(start):
    rng = np.random.default_rng(12)
    n = 400
    x, z = rng.uniform(0.05, 30.0, n), rng.uniform(-20.0, 20.0, n)
    EA = 10.0 ** rng.uniform(4.0, 7.0, n)
    w = 10.0 ** rng.uniform(np.log10(0.05), np.log10(20.0), n)
    L0 = np.hypot(x, z) * rng.uniform(0.97, 1.2, n)
    cold = EC.forward(x, z, L0, EA=EA, w=w)
    if start == "slack":  # the forces of the same cable 10 % longer
        other = EC.forward(x, z, 1.1 * L0, EA=EA, w=w)
        H0, V0 = other.H, other.V
    elif start == "taut":  # 2 % shorter
        other = EC.forward(x, z, 0.98 * L0, EA=EA, w=w)
        H0, V0 = other.H, other.V
    else:  # H off by up to a factor 1000 either way, V of either sign
        H0 = cold.H * 10.0 ** rng.uniform(-3.0, 3.0, n)
        V0 = cold.V * rng.uniform(-3.0, 3.0, n)
    warm = EC.forward(x, z, L0, EA=EA, w=w, H0=H0, V0=V0)
    assert warm.converged.all()
    np.testing.assert_allclose(warm.H, cold.H, rtol=1e-10)
    np.testing.assert_allclose(warm.V, cold.V, rtol=0, atol=1e-10 * np.max(cold.tension_B))
    # a start that does not help costs a few steps more than the cold start, never many
    assert warm.iterations.max() <= cold.iterations.max() + 4


def test_indicators():
    np.testing.assert_allclose(cables.nu([10.0, 20.0], 100.0, 0.5), [0.05, 0.1])
    np.testing.assert_allclose(cables.eta(1000.0, [1e5, 1e6]), [1e-2, 1e-3])
    with pytest.raises(ValueError, match=r"H must be > 0 \[N\], got 0.0"):
        cables.nu(1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"EA must be > 0 \[N\], got -1.0"):
        cables.eta(1.0, -1.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"EA": 0.0}, r"EA must be > 0 \[N\], got 0.0"),
        ({"EA": [1e5, -3.0]}, r"EA must be > 0 \[N\], got -3.0 \(at index 1\)"),
        ({"w": -1.0}, r"w must be >= 0 \[N/m\], got -1.0"),
        ({"L0": 0.0}, r"L0 must be > 0 \[m\], got 0.0"),
        ({"x_b": -1.0}, r"x_b must be >= 0 \[m\], got -1.0"),
        ({"z_b": np.nan}, r"z_b must be finite \[m\], got nan"),
        ({"L0": np.inf}, r"L0 must be finite \[m\], got inf"),
        (
            {"x_b": [1.0, 2.0], "z_b": [1.0, 2.0, 3.0]},
            r"shapes do not broadcast.*x_b \(2,\).*z_b \(3,\)",
        ),
        ({"x_b": "far"}, r"x_b must be a real number"),
    ],
)
def test_bad_forward_input(kwargs, message):
    args = {"x_b": 5.0, "z_b": -2.0, "L0": 6.0, "EA": 1e5, "w": 1.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        EC.forward(args.pop("x_b"), args.pop("z_b"), args.pop("L0"), **args)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"H": 0.0}, r"H must be > 0 \[N\], got 0.0"),
        ({"H": -5.0}, r"H must be > 0 \[N\], got -5.0"),
        ({"x_b": 0.0}, r"x_b must be > 0 \[m\].*got 0.0"),
        ({"EA": -1.0}, r"EA must be > 0"),
        ({"w": -0.1}, r"w must be >= 0"),
    ],
)
def test_bad_inverse_input(kwargs, message):
    args = {"x_b": 5.0, "z_b": -2.0, "H": 60.0, "EA": 1e5, "w": 1.0}
    args.update(kwargs)
    for name in cables.MODEL_NAMES:
        with pytest.raises(ValueError, match=message):
            cables.model(name).inverse(
                args["x_b"], args["z_b"], args["H"], EA=args["EA"], w=args["w"]
            )


def test_bad_options():
    with pytest.raises(ValueError, match=r"tol must be in \(0, 1\), got 0.0"):
        EC.forward(5.0, -2.0, 6.0, EA=1e5, w=1.0, tol=0.0)
    with pytest.raises(ValueError, match=r"max_iter must be an integer >= 1, got 0"):
        EC.forward(5.0, -2.0, 6.0, EA=1e5, w=1.0, max_iter=0)
    with pytest.raises(ValueError, match="H0 and V0 must be given together"):
        EC.forward(5.0, -2.0, 6.0, EA=1e5, w=1.0, H0=10.0)
    with pytest.raises(ValueError, match=r"H0 \(3,\) and V0 \(\) must broadcast"):
        EC.forward([5.0, 6.0], -2.0, 6.0, EA=1e5, w=1.0, H0=[1.0, 2.0, 3.0], V0=1.0)
    with pytest.raises(ValueError, match=r"n must be an integer >= 2, got 1"):
        EC.profile(5.0, -2.0, 60.0, EA=1e5, w=1.0, n=1)


def test_not_converged_is_reported_not_hidden():
    f = EC.forward([10.0, 10.0], [-5.0, -5.0], [11.0, 30.0], EA=1e5, w=2.0, max_iter=1)
    assert not f.converged.all()
    assert np.all(np.isfinite(f.H)) and np.all(np.isfinite(f.V))
    bad = int(np.flatnonzero(~f.converged)[0])
    assert "max_iter" in f.message(bad)
