"""The plain-float kernels used for one pose's cables agree with the array kernels."""

import numpy as np
import pytest

from cablesag.cables import catenary, elastic_catenary, hefty


def _cables(rng, n=8):
    x_b = rng.uniform(0.1, 30.0, n)
    z_b = rng.uniform(-20.0, 20.0, n)
    H = 10.0 ** rng.uniform(0.0, 5.0, n)
    EA = 10.0 ** rng.uniform(3.0, 7.0, n)
    w = rng.uniform(0.01, 5.0, n)
    return x_b, z_b, H, EA, w


def test_elastic_catenary_newton_floats_match_arrays():
    rng = np.random.default_rng(11)
    for _ in range(300):
        args = _cables(rng)
        ref = elastic_catenary._inverse_newton(*args)
        got = elastic_catenary._inverse_newton_floats(*args)
        assert got is not None
        for r, g in zip(ref[:2] + ref[4:], got[:2] + got[4:], strict=True):
            np.testing.assert_allclose(g, r, rtol=1e-14, atol=0.0)
        np.testing.assert_array_equal(got[2], ref[2])  # same iterations
        np.testing.assert_array_equal(got[3], ref[3])  # same convergence flags


@pytest.mark.parametrize("order", [1, 2, 3])
def test_hefty_floats_match_arrays(order):
    rng = np.random.default_rng(12 + order)
    for _ in range(200):
        x_b, z_b, H, EA, w = _cables(rng)
        w[rng.random(w.size) < 0.2] = 0.0  # weightless cables take shc's series at 0
        L0 = hefty.hefty_L0(x_b, z_b, H, EA, w, order)
        V = H * z_b / x_b + 0.5 * w * np.hypot(x_b, z_b)
        ref = (L0, V, np.hypot(H, V - w * L0), np.hypot(H, V))
        got = hefty._hefty_floats(x_b, z_b, H, EA, w, (order,))
        assert got is not None
        got = got[order]
        for r, g in zip(ref, got, strict=True):
            np.testing.assert_allclose(g, r, rtol=1e-14, atol=0.0)


def test_catenary_floats_match_arrays():
    rng = np.random.default_rng(15)
    for _ in range(200):
        x_b, z_b, H, _, w = _cables(rng)
        h, m = catenary.catenary_shape(x_b, z_b, H, w)
        ref = (
            x_b * np.cosh(m) * catenary.shc(h),
            H * np.sinh(m + h),
            H * np.cosh(m - h),
            H * np.cosh(m + h),
        )
        got = catenary._catenary_floats(x_b, z_b, H, w)
        assert got is not None
        for r, g in zip(ref, got, strict=True):
            np.testing.assert_allclose(g, r, rtol=1e-14, atol=0.0)


def test_float_kernels_leave_overflow_and_mixed_shapes_to_arrays():
    # cosh of a huge catenary parameter overflows a float: the array kernel takes it
    x_b, z_b, H, w = (np.array([1000.0]), np.array([0.0]), np.array([1e-3]), np.array([5.0]))
    assert catenary._catenary_floats(x_b, z_b, H, w) is None
    assert hefty._hefty_floats(x_b, z_b, H, np.array([1e6]), w, (2,)) is None
    assert catenary._catenary_floats(x_b, z_b, H, np.array([[5.0]])) is None
    with np.errstate(over="ignore"):
        r = catenary.Catenary()._inverse(x_b, z_b, H, np.array([1e6]), w)
    assert np.isinf(r.tension_B).all()


@pytest.mark.parametrize("n", [8, 40])  # the plain-float and the array paths
def test_hefty_orders_at_once_match_each_order_alone(n):
    rng = np.random.default_rng(16)
    args = _cables(rng, n)
    together = hefty._inverse_orders(*args, (1, 2, 3))
    for order in (1, 2, 3):
        alone = hefty.Hefty(order).inverse(*args[:3], EA=args[3], w=args[4])
        for field in ("L0", "V", "tension_A", "tension_B", "converged"):
            np.testing.assert_array_equal(getattr(together[order], field), getattr(alone, field))
