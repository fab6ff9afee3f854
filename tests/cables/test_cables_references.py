"""The elastic catenary against independent references: mpmath (40 digits), MoorPy, a chain."""

from __future__ import annotations

import numpy as np
import pytest
from cable_cases import random_cases

from cablesag import cables
from references import lumped_chain, moorpy_ref, mpmath_ref

EC = cables.model("elastic-catenary")


@pytest.fixture(scope="module")
def cases():
    rng = np.random.default_rng(20131103)
    c = random_cases(rng, 240)
    c["ref"] = [
        mpmath_ref.forward(*(float(c[k][i]) for k in ("x_b", "z_b", "L0", "EA", "w")))
        for i in range(c["x_b"].size)
    ]
    return c


def test_forward_matches_mpmath_to_1e_9(cases):
    f = EC.forward(cases["x_b"], cases["z_b"], cases["L0"], EA=cases["EA"], w=cases["w"])
    assert f.converged.all()
    ref = cases["ref"]
    H = np.array([r.H for r in ref])
    V = np.array([r.V for r in ref])
    TA = np.array([r.tension_A for r in ref])
    TB = np.array([r.tension_B for r in ref])
    T = np.maximum(TA, TB)
    assert np.max(np.abs(f.H - H) / H) < 1e-9
    assert np.max(np.abs(f.V - V) / T) < 1e-9
    assert np.max(np.abs(f.tension_A - TA) / T) < 1e-9
    assert np.max(np.abs(f.tension_B - TB) / T) < 1e-9


def test_inverse_matches_mpmath_to_1e_9(cases):
    ref = cases["ref"]
    H = np.array([r.H for r in ref])
    inv = EC.inverse(cases["x_b"], cases["z_b"], H, EA=cases["EA"], w=cases["w"])
    assert inv.converged.all()
    # the forward reference's L0 is exact (an input): the inverse must give it back, and the
    # 40-digit inverse reference too
    assert np.max(np.abs(inv.L0 - cases["L0"]) / cases["L0"]) < 1e-9
    T = np.array([max(r.tension_A, r.tension_B) for r in ref])
    V = np.array([r.V for r in ref])
    assert np.max(np.abs(inv.V - V) / T) < 1e-9
    TA = np.array([r.tension_A for r in ref])
    TB = np.array([r.tension_B for r in ref])
    assert np.max(np.abs(inv.tension_A - TA) / T) < 1e-9
    assert np.max(np.abs(inv.tension_B - TB) / T) < 1e-9
    for i in range(0, H.size, 20):
        s = mpmath_ref.inverse(
            cases["x_b"][i], cases["z_b"][i], H[i], cases["EA"][i], cases["w"][i]
        )
        assert inv.L0[i] == pytest.approx(s.L0, rel=1e-12)


def test_forward_matches_moorpy_where_it_is_exact(cases):
    c = cases
    H, V, TA, TB, ok = moorpy_ref.moorpy_forward_batch(c["x_b"], c["z_b"], c["L0"], c["EA"], c["w"])
    # MoorPy declines (or approximates) the near-vertical cases; it must solve most others
    assert ok[c["x_b"].size // 6 :].mean() > 0.8
    f = EC.forward(c["x_b"], c["z_b"], c["L0"], EA=c["EA"], w=c["w"])
    T = np.maximum(TA, TB)
    assert np.max(np.abs(f.H - H)[ok] / H[ok]) < 1e-5
    assert np.max(np.abs(f.V - V)[ok] / T[ok]) < 1e-5
    assert np.max(np.abs(f.tension_A - TA)[ok] / T[ok]) < 1e-5


@pytest.mark.parametrize(
    ("x_b", "z_b", "ratio", "EA", "w"),
    [(20.0, -10.0, 1.03, 1e5, 10.0), (8.0, 6.0, 1.2, 3e4, 5.0), (15.0, -3.0, 0.999, 3e4, 20.0)],
)
def test_lumped_chain_converges_as_one_over_n_squared(x_b, z_b, ratio, EA, w):
    L0 = ratio * np.hypot(x_b, z_b)
    f = EC.forward(x_b, z_b, L0, EA=EA, w=w)
    errors = []
    for n in (8, 16, 32, 64):
        c = lumped_chain.solve(x_b, z_b, L0, EA, w, n, guess=(float(f.H), float(f.V)))
        errors.append(abs(c.H - float(f.H)) / float(f.H))
    errors = np.array(errors)
    rates = errors[:-1] / errors[1:]
    assert np.all((rates > 3.8) & (rates < 4.2)), rates  # halving the segments: error / 4
    assert errors[-1] < 1e-3


def test_lumped_chain_nodes_lie_on_the_profile():
    x_b, z_b, EA, w = 12.0, -4.0, 2e4, 8.0
    L0 = 1.1 * np.hypot(x_b, z_b)
    f = EC.forward(x_b, z_b, L0, EA=EA, w=w)
    chain = lumped_chain.solve(x_b, z_b, L0, EA, w, 400)
    px, pz = EC.profile(x_b, z_b, f.H, EA=EA, w=w, n=400)
    z_at = np.interp(chain.nodes[1:-1, 0], px, pz)
    np.testing.assert_allclose(z_at, chain.nodes[1:-1, 1], atol=2e-3)
