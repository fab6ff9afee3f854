"""Every public model's batch equals a loop of the core's scalar kernel on each element.

The public models check, flatten, call a batch kernel and reshape; the batch kernels loop
over the scalar kernels (serially below ``PARALLEL_MIN`` elements, in parallel above). Here
each result, for inputs with 0, 1 and 3 leading dimensions and for a batch large enough to
run in parallel, is held bitwise against the scalar kernel called element by element.
"""

from __future__ import annotations

import numpy as np
import pytest

from cablesag import cables
from cablesag._core import cables as core
from cablesag.cables import hefty
from cablesag.statics.analysis import elastic_catenary_dV_dH

SHAPES = [(), (7,), (2, 3, 4), (core.PARALLEL_MIN + 5,)]
INVERSE_FIELDS = ("L0", "V", "tension_A", "tension_B", "iterations", "status")
FORWARD_FIELDS = ("H", "V", "dH_dx", "dH_dz", "dV_dx", "dV_dz", "iterations", "status")


def _cables(shape, *, forward):
    """Random cables of large robots, with weightless ones, hefty cables outside their
    domain (small H, huge EA/H) and, for the forward problem, vertical ones."""
    rng = np.random.default_rng(sum(shape) + 17 * len(shape) + forward)
    x = rng.uniform(0.05, 30.0, shape)
    z = rng.uniform(-20.0, 20.0, shape)
    EA = 10.0 ** rng.uniform(2.0, 7.0, shape)
    w = 10.0 ** rng.uniform(-1.3, 1.3, shape)
    w = np.where(rng.random(shape) < 0.1, 0.0, w)
    L0 = np.hypot(x, z) * rng.uniform(0.95, 1.3, shape)
    H = 10.0 ** rng.uniform(-2.0, 5.0, shape)
    if forward:
        x = np.where(rng.random(shape) < 0.05, 0.0, x)
    return x, z, L0, H, EA, w


def _scalar_rows(fn, *arrays):
    """fn on every element of the broadcast arrays: one array per result, of their shape."""
    flat = [np.ravel(a) for a in np.broadcast_arrays(*arrays)]
    rows = [fn(*(float(a[i]) for a in flat)) for i in range(flat[0].size)]
    shape = np.broadcast_shapes(*(np.shape(a) for a in arrays))
    return [np.array(col).reshape(shape) for col in zip(*rows, strict=True)]


def _inverse_kernel(name):
    if name in ("massless", "elastic"):
        elastic = name == "elastic"
        return lambda x, z, H, EA, w: core.straight_inverse(x, z, H, EA, elastic)
    if name.startswith("hefty"):
        order = int(name[-1])
        return lambda x, z, H, EA, w: core.hefty_inverse(x, z, H, EA, w, order)
    if name == "catenary":
        return lambda x, z, H, EA, w: core.catenary_inverse(x, z, H, w)
    return core.elastic_catenary_inverse


def _forward_kernel(name):
    if name == "elastic":
        return lambda x, z, L0, EA, w: core.elastic_forward(x, z, L0, EA)
    if name.startswith("hefty"):
        order = int(name[-1])
        return lambda x, z, L0, EA, w: core.hefty_forward(x, z, L0, EA, w, order, 0.0, 50)
    if name == "catenary":
        return lambda x, z, L0, EA, w: core.catenary_forward(x, z, L0, w)
    return lambda x, z, L0, EA, w: core.elastic_catenary_forward(
        x, z, L0, EA, w, 0.0, 0.0, 1e-10, 50
    )


@pytest.mark.parametrize("shape", SHAPES, ids=str)
@pytest.mark.parametrize("name", cables.MODEL_NAMES)
def test_inverse_is_the_scalar_kernel_on_each_cable(name, shape):
    x, z, _, H, EA, w = _cables(shape, forward=False)
    got = cables.model(name).inverse(x, z, H, EA=EA, w=w)
    want = _scalar_rows(_inverse_kernel(name), x, z, H, EA, w)
    for field, ref in zip(INVERSE_FIELDS, want, strict=True):
        value = getattr(got, field)
        assert value.shape == shape, field
        np.testing.assert_array_equal(value, ref, err_msg=field)
    np.testing.assert_array_equal(got.converged, want[-1] == cables.CONVERGED)
    assert np.all(np.isnan(got.L0) == (got.status == cables.OUT_OF_DOMAIN))


@pytest.mark.parametrize("shape", SHAPES, ids=str)
@pytest.mark.parametrize("name", [n for n in cables.MODEL_NAMES if n != "massless"])
def test_forward_is_the_scalar_kernel_on_each_cable(name, shape):
    x, z, L0, _, EA, w = _cables(shape, forward=True)
    model = cables.model(name)
    if model.needs_span:
        x = np.where(x == 0.0, 1e-3, x)
    got = model.forward(x, z, L0, EA=EA, w=w)
    want = _scalar_rows(_forward_kernel(name), x, z, L0, EA, w)
    for field, ref in zip(FORWARD_FIELDS, want, strict=True):
        value = getattr(got, field)
        assert value.shape == shape, field
        np.testing.assert_array_equal(value, ref, err_msg=field)
    tensions = _scalar_rows(core.end_tensions, got.H, got.V, L0, 0.0 if name == "elastic" else w)
    np.testing.assert_array_equal(got.tension_A, tensions[0])
    np.testing.assert_array_equal(got.tension_B, tensions[1])
    np.testing.assert_array_equal(got.converged, got.status == cables.CONVERGED)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_warm_started_forward_is_the_scalar_kernel_from_that_start(shape):
    x, z, L0, _, EA, w = _cables(shape, forward=True)
    rng = np.random.default_rng(3)
    cold = cables.model("elastic-catenary").forward(x, z, L0, EA=EA, w=w)
    H0 = cold.H * 10.0 ** rng.uniform(-1.0, 1.0, shape)
    V0 = cold.V * rng.uniform(-2.0, 2.0, shape)
    got = cables.model("elastic-catenary").forward(x, z, L0, EA=EA, w=w, H0=H0, V0=V0, tol=1e-9)
    want = _scalar_rows(
        lambda *a: core.elastic_catenary_forward(*a, 1e-9, 50), x, z, L0, EA, w, H0, V0
    )
    for field, ref in zip(FORWARD_FIELDS, want, strict=True):
        np.testing.assert_array_equal(getattr(got, field), ref, err_msg=field)
    hefty_got = cables.model("hefty-r2").forward(
        np.where(x == 0.0, 1e-3, x), z, L0, EA=EA, w=w, H0=H0, V0=V0
    )
    hefty_want = _scalar_rows(
        lambda x_, z_, L0_, EA_, w_, H0_: core.hefty_forward(x_, z_, L0_, EA_, w_, 2, H0_, 50),
        np.where(x == 0.0, 1e-3, x),
        z,
        L0,
        EA,
        w,
        H0,
    )
    np.testing.assert_array_equal(hefty_got.H, hefty_want[0])
    np.testing.assert_array_equal(hefty_got.status, hefty_want[-1])


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_hefty_orders_at_once_are_each_order_alone(shape):
    x, z, _, H, EA, w = _cables(shape, forward=False)
    together = hefty.inverse_orders(x, z, H, EA, w, (1, 2, 3))
    for order in (1, 2, 3):
        alone = cables.model(f"hefty-r{order}").inverse(x, z, H, EA=EA, w=w)
        for field in (*INVERSE_FIELDS, "converged"):
            np.testing.assert_array_equal(
                getattr(together[order], field), getattr(alone, field), err_msg=field
            )
    assert set(hefty.inverse_orders(x, z, H, EA, w, [2])) == {2}


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_irvine_and_dV_dH_are_the_scalar_kernels(shape):
    x, z, L0, H, EA, w = _cables(shape, forward=False)
    V = H * z / x + 0.5 * w * L0 * np.random.default_rng(4).uniform(0.0, 2.0, shape)
    got = cables.irvine(H, V, L0, EA, w)
    want = _scalar_rows(core.irvine, H, V, L0, EA, w)
    fields = ("x", "z", "dx_dH", "dx_dV", "dz_dV", "dx_dL0", "dz_dL0", "tension_A", "tension_B")
    for field, ref in zip(fields, want, strict=True):
        value = getattr(got, field)
        assert value.shape == shape
        np.testing.assert_array_equal(value, ref, err_msg=field)
    dv = elastic_catenary_dV_dH(H, V, L0, EA=EA, w=w)
    assert dv.shape == shape
    (want_dv,) = _scalar_rows(lambda *a: (core.elastic_catenary_dV_dH(*a),), H, V, L0, EA, w)
    np.testing.assert_array_equal(dv, want_dv)


def test_empty_batches_give_empty_results():
    empty = np.zeros((0, 8))
    for name in cables.MODEL_NAMES:
        model = cables.model(name)
        r = model.inverse(empty + 1.0, empty, empty + 1.0, EA=1e5, w=1.0)
        assert r.L0.shape == r.status.shape == (0, 8)
        if model.has_forward:
            f = model.forward(empty + 1.0, empty, empty + 2.0, EA=1e5, w=1.0)
            assert f.H.shape == f.dV_dz.shape == (0, 8)
