"""The sagging cable over a swivel pulley, compiled (``cablesag._core.pulleys``, docs/pulleys.md):
the inverse problem (the exit point for a given H) on vertical and tilted axes against
independent references (MoorPy from the exit point, Irvine's plain equations at 50 digits,
the prototype's ``least_squares`` on the tilted axis), its derivatives in H and the forward
problem's stiffness against finite differences, and the batch kernels against the scalar ones."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from cablesag import cables, geometry
from cablesag._core import cables as core_cables
from cablesag._core import pulleys as kernels
from cablesag.pulleys import sagging_exits, straight_exits
from cablesag.robot import load_robot
from prototypes import pulley_sag
from references.moorpy_ref import moorpy_forward
from references.paper import TABLE_I_COM
from references.sag_ref import angle, irvine_end
from references.sag_ref import circle_tangent as tangent
from references.sag_ref import free_span_direction as leaving

EA, W = 287178.5, 0.62784  # CoGiRo's cable [N], [N/m]
EC = core_cables.MODEL_ELASTIC_CATENARY
SAGGING = ("hefty-r1", "hefty-r2", "hefty-r3", "catenary", "elastic-catenary")


def solve(a, e, r, b, H, model=EC):
    """`sagging_exit`, converged: c, x (arrays), wrap, L0f, V, tA, tB, L0, it."""
    out = kernels.sagging_exit(tuple(map(float, a)), tuple(map(float, e)), float(r),
                               tuple(map(float, b)), float(H), EA, W, model)  # fmt: skip
    status, mstatus, it, c, x, wrap, L0f, V, tA, tB, L0 = out
    assert status == kernels.OK and mstatus == core_cables.CONVERGED, out
    return SimpleNamespace(
        c=np.array(c), x=np.array(x), wrap=wrap, L0f=L0f, V=V, tA=tA, tB=tB, L0=L0, it=it
    )


@pytest.fixture(scope="module")
def table_cables():
    """The 96 cables of the Table I poses on cogiro-pulleys: (anchor, entry, radius, B, H),
    H the point model's simplified analysis' (a realistic tension)."""
    import cablesag

    robot = load_robot("cogiro-pulleys")
    point = robot.without_pulleys()
    s = cablesag.tension_distribution(point, com=TABLE_I_COM, mass=210.0)
    B = geometry.cable_geometry(point, geometry.position_from_com(point, TABLE_I_COM)).B
    return [
        (robot.anchors[i], robot.pulleys.entry[i], robot.pulleys.radius[i], B[k, i], s.H[k, i])
        for k in range(len(TABLE_I_COM))
        for i in range(robot.m)
    ]


def test_elastic_catenary_exit_is_where_moorpys_cable_from_it_leaves_along_the_circle(
    table_cables,
):
    worst = {"H": 0.0, "V": 0.0, "angle": 0.0, "end": 0.0, "length": 0.0}
    for a, e, r, b, H in table_cables:
        s = solve(a, e, r, b, H)
        assert 2 <= s.it <= 8
        # on the circle, in the plane of the (vertical) axis and B
        assert abs(np.linalg.norm(s.x - s.c) - r) < 1e-12
        assert abs(np.linalg.norm(s.c - a) - r) < 1e-15
        normal = np.cross(e, b - a)
        assert abs((s.x - a) @ normal / np.linalg.norm(normal)) < 1e-12
        d = b - s.x
        ref = moorpy_forward(math.hypot(d[0], d[1]), d[2], s.L0f, EA, W)
        assert ref.ok
        worst["H"] = max(worst["H"], abs(ref.H - H) / ref.tension_B)
        worst["V"] = max(worst["V"], abs(ref.V - s.V) / ref.tension_B)
        leaves = leaving(s.x, b, ref.H, ref.V - W * s.L0f)
        worst["angle"] = max(worst["angle"], angle(leaves, tangent(a, e, s.c, s.wrap)))
        end = irvine_end(H, s.V, s.L0f, EA, W)
        worst["end"] = max(worst["end"], math.hypot(end[0] - math.hypot(*d[:2]), end[1] - d[2]))
        arc = r * s.wrap / (1.0 + s.tA / EA)
        worst["length"] = max(worst["length"], abs(s.L0 - s.L0f - arc))
    assert worst["H"] < 1e-9 and worst["V"] < 1e-9, worst
    assert worst["angle"] < 1e-9 and worst["end"] < 1e-9 and worst["length"] < 1e-12, worst


@pytest.mark.parametrize("name", SAGGING)
def test_every_sagging_model_leaves_along_its_own_tangent(table_cables, name):
    code = cables.MODEL_NAMES.index(name)
    model = cables.model(name)
    elastic = name in ("hefty-r2", "hefty-r3", "elastic-catenary")
    for a, e, r, b, H in table_cables[::5]:
        s = solve(a, e, r, b, H, code)
        d = b - s.x
        x_b = math.hypot(d[0], d[1])
        # the model's own inverse on the free span from the exit point, and its tangent there
        inv = model.inverse(x_b, d[2], H, EA=EA, w=W)
        assert float(inv.L0) == pytest.approx(s.L0f, rel=1e-14)
        assert float(inv.V) == pytest.approx(s.V, rel=1e-14)
        assert angle(leaving(s.x, b, H, s.V - W * s.L0f), tangent(a, e, s.c, s.wrap)) < 1e-9
        assert abs(s.tA - math.hypot(H, s.V - W * s.L0f)) < 1e-9 * s.tA
        arc = r * s.wrap / (1.0 + s.tA / EA) if elastic else r * s.wrap
        assert abs(s.L0 - (s.L0f + arc)) < 1e-12
        # ... and the curve from the exit point with L0_free ends at B with this H: the
        # model's forward problem (another solver) gives H back; the catenaries' plain
        # equations give B
        fwd = model.forward(x_b, d[2], s.L0f, EA=EA, w=W)
        assert bool(fwd.converged) and abs(float(fwd.H) - H) < 1e-9 * H
        if name in ("catenary", "elastic-catenary"):
            end = irvine_end(H, s.V, s.L0f, EA, W, elastic=name == "elastic-catenary")
            assert math.hypot(end[0] - x_b, end[1] - d[2]) < 1e-9


def test_massless_and_elastic_cables_take_the_straight_construction(table_cables):
    for a, e, r, b, H in table_cables[::7]:
        straight = kernels.straight_exit(tuple(a), tuple(e), float(r), tuple(b))
        for code in (core_cables.MODEL_MASSLESS, core_cables.MODEL_ELASTIC):
            s = solve(a, e, r, b, H, code)
            assert tuple(s.x) == straight[2] and s.wrap == straight[3]
            chord = straight[5]
            if code == core_cables.MODEL_MASSLESS:
                assert s.L0f == pytest.approx(chord, abs=1e-12) and s.L0 == s.L0f + r * s.wrap
            else:
                stretched = (chord + r * s.wrap) / (1.0 + s.tA / EA)
                assert s.L0 == pytest.approx(stretched, abs=1e-12)


@pytest.mark.parametrize("tilt", [5.0, 20.0, 45.0, 70.0])
@pytest.mark.parametrize("H", [100.0, 300.0, 1000.0])
def test_a_tilted_axis_is_solved_exactly_with_its_swivel(tilt, H):
    A, B, r = np.array([0.0, 0.0, 5.4]), np.array([8.0, 1.0, 1.0]), 0.05
    across = np.cross([0.0, 0.0, 1.0], B - A)
    across /= np.linalg.norm(across)
    t = math.radians(tilt)
    e = math.cos(t) * np.array([0.0, 0.0, 1.0]) + math.sin(t) * across
    s = solve(A, e, r, B, H)
    # another solver of the same equations: least_squares on (psi, t) (the prototype)
    ref = pulley_sag.tilted_inverse(A, e, r, B, H, EA, W)
    assert np.abs(s.x - ref.exit_point).max() < 1e-11 and abs(s.wrap - ref.t) < 1e-10
    assert abs(s.L0f - ref.L0_free) < 1e-11
    # the plane swivelled out of CASPR's (which holds B) by psi
    n0 = (B - A) - ((B - A) @ e) * e
    n0 /= np.linalg.norm(n0)
    n = (s.c - A) / r
    psi = math.atan2(n @ np.cross(e, n0), n @ n0)
    assert abs(psi - ref.psi) < 1e-10 and abs(psi) > 1e-5
    # MoorPy's cable from the exit point with L0_free has this H and leaves along the circle
    d = B - s.x
    moor = moorpy_forward(math.hypot(*d[:2]), d[2], s.L0f, EA, W)
    assert moor.ok and abs(moor.H - H) < 1e-9 * moor.tension_B
    leaves = leaving(s.x, B, moor.H, moor.V - W * s.L0f)
    assert angle(leaves, tangent(A, e, s.c, s.wrap)) < 1e-9
    # the pulley swivels freely: the cable's pull at the exit point has no moment about the axis
    moment = np.cross(s.x - A, s.tA * tangent(A, e, s.c, s.wrap)) @ e
    assert abs(moment) < 1e-9 * s.tA * r


def test_a_vertical_axis_keeps_the_straight_constructions_plane():
    A, B = np.array([1.0, -2.0, 5.0]), np.array([6.0, 1.0, 0.5])
    for e in ((0.0, 0.0, 1.0), (0.0, 0.0, -1.0)):
        s = solve(A, e, 0.05, B, 250.0)
        straight = straight_exits(
            load_robot("cogiro").replace(anchors=np.tile(A, (8, 1))).with_pulleys(0.05, e),
            np.tile(B, (8, 1)),
        )
        np.testing.assert_allclose(s.c, straight.centres[0], rtol=0, atol=1e-15)
        normal = np.cross(e, B - A)
        assert abs((s.x - A) @ normal) < 1e-12 * np.linalg.norm(normal)


def test_wraps_past_half_a_turn_leave_downwards_back_towards_the_axis():
    # entering upwards at A, B below the pulley and closer to the axis than its far side:
    # over the top and down on the entry side of the far point, past 180 degrees
    A, e, r = np.array([0.0, 0.0, 5.0]), np.array([0.0, 0.0, 1.0]), 0.5
    for B, H in ((np.array([0.3, 0.1, 1.0]), 30.0), (np.array([0.9, 0.0, -3.0]), 5.0)):
        s = solve(A, e, r, B, H)
        assert math.pi < s.wrap < 2 * math.pi
        ref = moorpy_forward(math.hypot(*(B - s.x)[:2]), (B - s.x)[2], s.L0f, EA, W)
        assert ref.ok and abs(ref.H - H) < 1e-9 * ref.tension_B
        leaves = leaving(s.x, B, ref.H, ref.V - W * s.L0f)
        assert angle(leaves, tangent(A, e, s.c, s.wrap)) < 1e-9
        # the free span heads back towards the axis
        assert math.hypot(*(B - A)[:2]) < math.hypot(*(s.x - A)[:2])


def test_no_pulley_is_the_point_models_inverse():
    a, b = (1.0, 2.0, 5.0), (4.0, -1.0, 1.0)
    for name in cables.MODEL_NAMES:
        out = kernels.sagging_exit(a, (0.0, 0.0, 1.0), 0.0, b, 400.0, EA, W,
                                   cables.MODEL_NAMES.index(name))  # fmt: skip
        x_b, z_b = math.hypot(3.0, -3.0), -4.0
        inv = cables.model(name).inverse(x_b, z_b, 400.0, EA=EA, w=W)
        assert out[4] == a and out[5] == 0.0
        assert out[6] == out[10] == float(inv.L0) and out[7] == float(inv.V)


def test_derivatives_in_H_equal_central_differences():
    A = np.array([0.0, 0.0, 5.4])
    B = np.array([8.0, 1.0, 1.0])
    across = np.cross([0.0, 0.0, 1.0], B - A)
    across /= np.linalg.norm(across)
    for tilt in (0.0, 30.0):
        t = math.radians(tilt)
        e = math.cos(t) * np.array([0.0, 0.0, 1.0]) + math.sin(t) * across
        H, dH = 300.0, 1e-3

        def at(h, e=e):
            s = solve(A, e, 0.05, B, h)
            d = B - s.x
            return s.c, s.x, s.wrap, s.L0f, s.V, np.array([d[0], d[1], 0.0]) / math.hypot(*d[:2])

        c, x, wrap, L0f, V, _ = at(H)
        dV, dh, dx, dt = kernels.sagging_exit_dH(
            tuple(A), tuple(e), 0.05, tuple(B), H, EA, W, tuple(c), tuple(x), wrap, V, L0f
        )
        plus, minus = at(H + dH), at(H - dH)
        fd = [(p - q) / (2 * dH) for p, q in zip(plus, minus, strict=True)]
        assert dV == pytest.approx(fd[4], rel=1e-7)
        assert dt == pytest.approx(fd[2], rel=1e-6)
        np.testing.assert_allclose(dx, fd[1], rtol=0, atol=1e-6 * np.abs(fd[1]).max())
        # (the differences' rounding: eps / dH, 2e-13)
        np.testing.assert_allclose(dh, fd[5], rtol=0, atol=max(1e-6 * np.abs(fd[5]).max(), 1e-12))
        if tilt == 0.0:
            assert np.abs(dh).max() < 1e-18  # the plane does not swivel
        else:
            assert np.abs(dh).max() > 1e-9


def test_forward_problem_gives_the_inverse_problems_state_back(table_cables):
    for a, e, r, b, H in table_cables[::4]:
        s = solve(a, e, r, b, H)
        d = b - a
        out = kernels.sagging_forward(
            math.hypot(*d[:2]), d[2], e[2], r, s.L0, EA, W, 0.0, 0.0, 1e-10, 50
        )
        status, it, t, Hf, Vf, Tf, L0f = out[:7]
        assert status == kernels.OK and it <= 8
        assert abs(t - s.wrap) < 1e-10 and abs(L0f - s.L0f) < 1e-10
        for got, want in ((Hf, H), (Vf, s.V), (Tf, s.tA)):
            assert abs(got - want) < 1e-9 * s.tA
        # from a warm start (the solution moved), the same answer
        warm = kernels.sagging_forward(
            math.hypot(*d[:2]), d[2], e[2], r, s.L0, EA, W, 1.01 * s.tA, s.wrap + 1e-3, 1e-10, 50
        )
        assert warm[0] == kernels.OK and abs(warm[3] - Hf) < 1e-9 * s.tA and warm[1] <= it + 1


def test_forward_stiffness_with_the_pulley_terms_equals_central_differences(table_cables):
    step = 1e-6
    for a, e, r, b, H in table_cables[::11]:
        L0 = solve(a, e, r, b, H).L0
        d = b - a
        x_B, z_B = math.hypot(*d[:2]), d[2]

        def fwd(dx, dz, x_B=x_B, z_B=z_B, r=r, L0=L0):
            out = kernels.sagging_forward(x_B + dx, z_B + dz, 1.0, r, L0, EA, W, 0, 0, 1e-12, 50)
            assert out[0] == kernels.OK
            return np.array([out[3], out[4], out[2]])  # H, V, t

        out = kernels.sagging_forward(x_B, z_B, 1.0, r, L0, EA, W, 0, 0, 1e-12, 50)
        K = np.array([[out[7], out[8]], [out[9], out[10]], [out[11], out[12]]])
        along_x = (fwd(step, 0) - fwd(-step, 0)) / (2 * step)
        fd = np.column_stack([along_x, (fwd(0, step) - fwd(0, -step)) / (2 * step)])
        np.testing.assert_allclose(K[:2], fd[:2], rtol=0, atol=1e-6 * np.abs(K[:2]).max())
        np.testing.assert_allclose(K[2], fd[2], rtol=0, atol=1e-6 * np.abs(K[2]).max())
        # the pulley terms matter: the free span's own stiffness (exit point held) differs
        x = np.array([r * (1 - math.cos(out[2])), r * math.sin(out[2])])
        free = cables.model("elastic-catenary").forward(x_B - x[0], z_B - x[1], out[6], EA=EA, w=W)
        K_free = np.array([[free.dH_dx, free.dH_dz], [free.dV_dx, free.dV_dz]], dtype=float)
        assert np.abs(K[:2] - K_free).max() > 1e-3 * np.abs(K[:2]).max()


def test_forward_without_a_pulley_is_the_elastic_catenarys():
    out = kernels.sagging_forward(8.0, -4.0, 1.0, 0.0, 9.2, EA, W, 0.0, 0.0, 1e-10, 50)
    ref = core_cables.elastic_catenary_forward(8.0, -4.0, 9.2, EA, W, 0.0, 0.0, 1e-10, 50)
    assert out[0] == kernels.OK and out[2] == 0.0 and out[6] == 9.2
    assert (out[3], out[4], out[7], out[8], out[9], out[10]) == ref[:6]


@pytest.mark.parametrize("n", [3, 400])  # serial, and parallel (n m >= PARALLEL_MIN)
def test_batch_kernels_are_their_scalar_kernels_bit_for_bit(rng, n):
    robot = load_robot("cogiro-pulleys")
    com = rng.uniform([-4.0, -3.0, 0.3], [4.0, 3.0, 2.5], (n, 3))
    B = np.ascontiguousarray(geometry.cable_geometry(robot, com - robot.com).B)
    H = rng.uniform(200.0, 2000.0, (n, robot.m))
    A, E, r = (np.ascontiguousarray(v) for v in (robot.anchors, robot.pulleys.entry,
                                                 robot.pulleys.radius))  # fmt: skip
    EAs, ws = np.ascontiguousarray(robot.EA), np.ascontiguousarray(robot.w)
    exits, centres, values, counts = kernels.sagging_exits(EC, A, E, r, EAs, ws, B, H)
    derivs = kernels.sagging_exits_dH(
        A, E, r, EAs, ws, B, H, centres, exits, values[0], values[2], values[1]
    )
    fwd_v, fwd_c = kernels.sagging_forward_batch(
        np.hypot(*(B - A)[..., :2].transpose(2, 0, 1)).ravel(), (B - A)[..., 2].ravel(),
        np.ones(n * robot.m), np.full(n * robot.m, 0.05), values[5].ravel(),
        np.full(n * robot.m, EA), np.full(n * robot.m, W), np.empty(0), np.empty(0), 1e-10, 50,
    )  # fmt: skip
    for k in range(0, n, max(1, n // 7)):
        for j in range(robot.m):
            one = kernels.sagging_exit(tuple(A[j]), tuple(E[j]), r[j], tuple(B[k, j]), H[k, j],
                                       EAs[j], ws[j], EC)  # fmt: skip
            assert (counts[1, k, j], counts[2, k, j], counts[0, k, j]) == one[:3]
            assert tuple(centres[k, j]) == one[3] and tuple(exits[k, j]) == one[4]
            assert tuple(values[:, k, j]) == one[5:]
            d = kernels.sagging_exit_dH(
                tuple(A[j]), tuple(E[j]), r[j], tuple(B[k, j]), H[k, j], EAs[j], ws[j], one[3],
                one[4], one[5], one[7], one[6],
            )  # fmt: skip
            assert tuple(derivs[:, k, j]) == (d[0], *d[1], *d[2], d[3])
            i = k * robot.m + j
            f = kernels.sagging_forward(
                float(np.hypot(*(B[k, j] - A[j])[:2])), float((B[k, j] - A[j])[2]), 1.0, 0.05,
                values[5, k, j], EA, W, 0.0, 0.0, 1e-10, 50,
            )  # fmt: skip
            assert (fwd_c[1, i], fwd_c[0, i]) == f[:2] and tuple(fwd_v[:, i]) == f[2:]


def test_public_sagging_exits_broadcast_and_refuse_bad_input():
    robot = load_robot("cogiro-pulleys")
    B = geometry.cable_geometry(robot, geometry.position_from_com(robot, TABLE_I_COM[:3])).B
    out = sagging_exits(robot, B, 600.0, model="hefty-r2")
    assert out.exit_points.shape == (3, 8, 3) and out.wrap.shape == (3, 8) and out.converged.all()
    one = sagging_exits(robot, B[1], np.full(8, 600.0), model="hefty-r2")
    assert np.array_equal(one.exit_points, out.exit_points[1]) and np.array_equal(one.L0, out.L0[1])
    point = sagging_exits(robot.without_pulleys(), B[1], 600.0, model="hefty-r2")
    np.testing.assert_array_equal(point.exit_points, robot.anchors)
    assert (point.wrap == 0).all() and np.array_equal(point.L0, point.L0_free)
    with pytest.raises(ValueError, match=r"H must be > 0 \[N\]"):
        sagging_exits(robot, B, -1.0)
    with pytest.raises(ValueError, match=r"cable model name must be one of"):
        sagging_exits(robot, B, 600.0, model="hefty")
    with pytest.raises(ValueError, match=r"H of shape \(2,\) must broadcast"):
        sagging_exits(robot, B, [1.0, 2.0])
    inside = B[0].copy()
    inside[2] = robot.anchors[2] + np.array([0.01, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"B of cable 2 \('cable 3'\).*inside or on its pulley"):
        sagging_exits(robot, inside, 600.0)
    # a model that fails on its free span: reported, not raised (hefty outside its domain)
    slack = sagging_exits(robot, B[0], 1e-3, model="hefty-r2")
    assert not slack.converged.any() and np.isnan(slack.L0).all()
    assert "outside the model's domain" in slack.message(0)
