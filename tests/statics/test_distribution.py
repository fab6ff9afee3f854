"""Tension distribution on arrays: the polygon centroid against a brute-force vertex enumeration,
feasibility against HiGHS, the QP against Clarabel, analytic polygons, batches, bad input.

The wrench matrices come from a CoGiRo-like geometry built here with numpy alone.
"""

from __future__ import annotations

import dataclasses

import clarabel
import numpy as np
import pytest
import scipy.linalg
from scipy import sparse
from scipy.optimize import linprog

from cablesag.statics.distribution import (
    METHODS,
    DistributionStatus,
    distribute,
    feasible,
    null_space,
)

G = 9.81
LOWER, UPPER = 100.0, 5000.0


# ---------------------------------------------------------------------------------------------
# A CoGiRo-like robot, from first principles


def _robot(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """8 exit points near (+-7.3, +-5.3, 5.4), two per corner; 8 attachments ~0.5 m, crossed."""
    corners = np.array([[1, 1], [1, 1], [-1, 1], [-1, 1], [-1, -1], [-1, -1], [1, -1], [1, -1]])
    A = np.column_stack([7.3 * corners[:, 0], 5.3 * corners[:, 1], np.full(8, 5.4)])
    A += rng.uniform(-0.3, 0.3, (8, 3))
    b = 0.5 * np.array(
        [
            [1, -1, 1],
            [-1, 1, -1],
            [-1, -1, 1],
            [1, 1, -1],
            [-1, 1, 1],
            [1, -1, -1],
            [1, 1, 1],
            [-1, -1, -1],
        ]
    )
    b += rng.uniform(-0.05, 0.05, (8, 3))
    return A, b


def _rotation(a: float, b: float, c: float) -> np.ndarray:
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    Rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    Ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    Rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return Rx @ Ry @ Rz


def _poses(
    rng: np.random.Generator, count: int, *, box: float = 1.0, mass: float = 500.0
) -> tuple[np.ndarray, np.ndarray]:
    """Wrench matrices (count, 6, 8) and the wrench the cables must produce (count, 6)."""
    A, b = _robot(rng)
    Ws, fs = [], []
    for _ in range(count):
        p = rng.uniform([-5.0 * box, -3.5 * box, 0.3], [5.0 * box, 3.5 * box, 4.5])
        R = _rotation(*rng.uniform(-0.15, 0.15, 3))
        Rb = b @ R.T
        u = A - (p + Rb)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        Ws.append(np.vstack([u.T, np.cross(Rb, u).T]))
        weight = np.array([0.0, 0.0, -mass * G])
        com = R @ rng.uniform(-0.05, 0.05, 3)
        fs.append(-np.concatenate([weight, np.cross(com, weight)]))  # W t + w_ext = 0
    return np.array(Ws), np.array(fs)


def _brute_polygon(
    W: np.ndarray, f: np.ndarray, lo: np.ndarray, up: np.ndarray
) -> tuple[np.ndarray, float] | None:
    """Centroid (in tensions) and area of the feasible polygon by vertex enumeration.

    Independent of the code under test: scipy's SVD null space, lstsq, all pairwise line
    intersections, the feasible ones ordered by angle, the shoelace formula.
    """
    N = scipy.linalg.null_space(W)
    tp = np.linalg.lstsq(W, f, rcond=None)[0]
    a = np.vstack([N, -N])
    c = np.concatenate([up - tp, tp - lo])
    i, j = np.triu_indices(len(a), 1)
    det = a[i, 0] * a[j, 1] - a[i, 1] * a[j, 0]
    keep = np.abs(det) > 1e-12
    i, j, det = i[keep], j[keep], det[keep]
    x = (c[i] * a[j, 1] - c[j] * a[i, 1]) / det
    y = (a[i, 0] * c[j] - a[j, 0] * c[i]) / det
    P = np.column_stack([x, y])
    scale = max(np.abs(lo).max(), np.abs(up).max())
    P = P[np.all(P @ a.T <= c + 1e-9 * scale, axis=1)]
    if len(P) == 0:
        return None
    P = P[np.unique(np.round(P / (1e-7 * scale)), axis=0, return_index=True)[1]]
    centre = P.mean(axis=0)
    P = P[np.argsort(np.arctan2(*(P - centre).T[::-1]))] - centre
    x, y = P.T
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    area2 = cross.sum()
    if area2 <= 1e-9 * scale**2:
        return tp + N @ centre, 0.0
    cen = np.array([((x + x1) * cross).sum(), ((y + y1) * cross).sum()]) / (3 * area2)
    return tp + N @ (cen + centre), 0.5 * area2


def _margin(W: np.ndarray, f: np.ndarray, lo: np.ndarray, up: np.ndarray) -> float:
    """Largest s with W t = f, lo + s <= t <= up - s (HiGHS); negative when infeasible."""
    m = W.shape[1]
    eye = np.eye(m)
    A_ub = np.block([[-eye, np.ones((m, 1))], [eye, np.ones((m, 1))]])
    b_ub = np.concatenate([-lo, up])
    res = linprog(
        np.r_[np.zeros(m), -1.0],
        A_ub=A_ub,
        b_ub=b_ub,
        A_eq=np.hstack([W, np.zeros((W.shape[0], 1))]),
        b_eq=f,
        bounds=[(None, None)] * m + [(None, 0.5 * (up - lo).min())],
        method="highs",
    )
    if res.status == 2:  # W t = f has no solution at all
        return -np.inf
    assert res.status == 0, res.message
    return float(-res.fun)


def _clarabel_qp(W: np.ndarray, f: np.ndarray, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
    """min |t - mid|^2 s.t. W t = f, lo <= t <= up with Clarabel (interior point)."""
    n, m = W.shape
    mid = 0.5 * (lo + up)
    P = sparse.csc_matrix(np.eye(m))
    A = sparse.csc_matrix(np.vstack([W, np.eye(m), -np.eye(m)]))
    b = np.concatenate([f, up, -lo])
    cones = [clarabel.ZeroConeT(n), clarabel.NonnegativeConeT(2 * m)]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
    sol = clarabel.DefaultSolver(P, -mid, A, b, cones, settings).solve()
    assert str(sol.status) == "Solved"
    return np.array(sol.x)


@pytest.fixture(scope="module")
def cogiro() -> tuple[np.ndarray, np.ndarray]:
    return _poses(np.random.default_rng(20131103), 1500)


# ---------------------------------------------------------------------------------------------
# The polygon method


def test_polygon_centroid_equals_vertex_enumeration(cogiro):
    W, f = cogiro
    rng = np.random.default_rng(7)
    # The nominal bounds, and per-cable random bounds that make smaller, more varied polygons.
    lo = np.full((len(W), 8), LOWER)
    up = np.full((len(W), 8), UPPER)
    lo[1100:] = rng.uniform(50.0, 700.0, (len(W) - 1100, 8))
    up[1100:] = rng.uniform(1200.0, 3000.0, (len(W) - 1100, 8))
    res = distribute(W, f, lo, up)
    checked = 0
    for j in range(len(W)):
        ref = _brute_polygon(W[j], f[j], lo[j], up[j])
        if ref is None:
            assert not res.success[j]
            assert res.status[j] == DistributionStatus.INFEASIBLE
            continue
        assert res.success[j], res.message(j)
        np.testing.assert_allclose(res.tensions[j], ref[0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.area[j], ref[1], rtol=1e-9, atol=1e-6)
        checked += 1
    assert checked >= 1000


def test_one_pose_polygon_equals_vertex_enumeration(cogiro):
    """One pose at a time (no batch axis): the same answers as the enumeration."""
    W, f = cogiro[0][:400], cogiro[1][:400]
    rng = np.random.default_rng(11)
    lo = rng.uniform(50.0, 700.0, (len(W), 8))
    up = rng.uniform(1200.0, 3000.0, (len(W), 8))
    lo[:100], up[:100] = LOWER, UPPER
    counts = {True: 0, False: 0}
    for j in range(len(W)):
        res = distribute(W[j], f[j], lo[j], up[j])
        ref = _brute_polygon(W[j], f[j], lo[j], up[j])
        counts[ref is not None] += 1
        if ref is None:
            assert not res.success and res.status == DistributionStatus.INFEASIBLE
            assert np.all((res.tensions >= lo[j]) & (res.tensions <= up[j]))
            continue
        assert res.success, res.message()
        np.testing.assert_allclose(res.tensions, ref[0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.area, ref[1], rtol=1e-9, atol=1e-6)
    assert counts[True] >= 150 and counts[False] >= 50


def test_polygon_result_is_in_the_null_space_form(cogiro):
    W, f = cogiro[0][:200], cogiro[1][:200]
    res = distribute(W, f, LOWER, UPPER)
    ok = res.success
    assert ok.sum() > 150
    t = res.t_p + np.einsum("bmk,bk->bm", res.N, res.lam)
    np.testing.assert_allclose(t[ok], res.tensions[ok], rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("bnm,bm->bn", W, res.t_p), f, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("bnm,bmk->bnk", W, res.N), 0.0, atol=1e-12)
    np.testing.assert_allclose(
        np.einsum("bmk,bml->bkl", res.N, res.N), np.broadcast_to(np.eye(2), (200, 2, 2)), atol=1e-12
    )


def _rectangle_case(f1, f2, lo, up):
    """t1 + t2 = f1, t3 + t4 = f2: the polygon is a rectangle with parallel null-space rows."""
    W = np.array([[1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
    return W, np.array([f1, f2]), np.asarray(lo, float), np.asarray(up, float)


def _interval_mid(total, lo_a, up_a, lo_b, up_b):
    """Middle of {x : lo_a <= x <= up_a, lo_b <= total - x <= up_b}."""
    return 0.5 * (max(lo_a, total - up_b) + min(up_a, total - lo_b))


@pytest.mark.parametrize(
    ("f1", "f2", "lo", "up"),
    [
        (5.0, 7.0, [1.0, 1.0, 1.0, 1.0], [4.0, 4.0, 6.0, 6.0]),
        # Bound lines that coincide: t1 = 0 is t2 = 2, t1 = 2 is t2 = 0.
        (2.0, 3.0, [0.0, 0.0, 0.0, 0.0], [2.0, 2.0, 3.0, 3.0]),
        (2.0, 3.0, [0.0, 0.0, 1.0, 0.5], [2.0, 3.0, 3.0, 3.0]),
        # A slab of zero width: the polygon is a segment (t1 = 1 fixed).
        (4.0, 5.0, [1.0, 0.0, 1.0, 1.0], [1.0, 9.0, 3.0, 3.0]),
        # Both zero width: a point.
        (4.0, 5.0, [1.0, 0.0, 2.0, 0.0], [1.0, 9.0, 2.0, 9.0]),
    ],
)
def test_polygon_rectangle_centroid_is_analytic(f1, f2, lo, up):
    W, f, lo, up = _rectangle_case(f1, f2, lo, up)
    res = distribute(W, f, lo, up)
    assert res.success, res.message()
    t1 = _interval_mid(f1, lo[0], up[0], lo[1], up[1])
    t3 = _interval_mid(f2, lo[2], up[2], lo[3], up[3])
    np.testing.assert_allclose(res.tensions, [t1, f1 - t1, t3, f2 - t3], rtol=0, atol=1e-12)
    width_1 = min(up[0], f1 - lo[1]) - max(lo[0], f1 - up[1])
    width_3 = min(up[2], f2 - lo[3]) - max(lo[2], f2 - up[3])
    # The rectangle's sides in the orthonormal null-space coordinates are sqrt(2) x its width.
    np.testing.assert_allclose(res.area, 2.0 * width_1 * width_3, rtol=1e-12, atol=1e-12)
    assert feasible(W, f, lo, up)


def test_polygon_with_a_cable_fixed_by_W():
    """Cable 1 alone holds row 1, so its null-space row is zero: t1 = f1 must lie in bounds."""
    W = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 1.0, 1.0]])
    lo, up = np.zeros(4), np.full(4, 5.0)
    res = distribute(W, [2.0, 6.0], lo, up)
    assert res.success, res.message()
    # The hexagon {t2 + t3 + t4 = 6, 0 <= t <= 5} is symmetric about t2 = t3 = t4 = 2.
    np.testing.assert_allclose(res.tensions, [2.0, 2.0, 2.0, 2.0], atol=1e-12)
    out = distribute(W, [6.0, 6.0], lo, up)
    assert out.status == DistributionStatus.INFEASIBLE
    assert not feasible(W, [6.0, 6.0], lo, up)
    assert feasible(W, [2.0, 6.0], lo, up)


def test_polygon_needs_two_redundant_cables(cogiro):
    W, f = cogiro
    with pytest.raises(ValueError, match=r"m = 7 cables for n = 6"):
        distribute(W[0, :, :7], f[0], LOWER, UPPER)


# ---------------------------------------------------------------------------------------------
# Every method


@pytest.mark.parametrize("method", METHODS)
def test_every_method_balances_the_wrench_within_bounds(cogiro, method):
    W, f = cogiro[0][:300], cogiro[1][:300]
    res = distribute(W, f, LOWER, UPPER, method=method)
    assert res.success.mean() > 0.5
    t = res.tensions
    resid = np.abs(np.einsum("bnm,bm->bn", W, t) - f).max(axis=1)
    scale = np.abs(f).max(axis=1)
    assert np.all(resid[res.success] <= 1e-9 * scale[res.success])
    # Every returned tension, success or not, lies within its bounds.
    assert np.all((t >= LOWER) & (t <= UPPER))
    np.testing.assert_array_equal(res.success, res.status == DistributionStatus.SUCCESS)
    # Whatever a method finds, the pose must be feasible.
    assert np.all(feasible(W, f, LOWER, UPPER)[res.success])


@pytest.mark.parametrize("method", METHODS)
def test_infeasible_poses_are_reported(cogiro, method):
    W, f = _poses(np.random.default_rng(3), 40, box=2.2)  # many outside the frame
    lo = np.full(8, LOWER)
    up = np.full(8, UPPER)
    feas = np.array([_margin(W[j], f[j], lo, up) > 0 for j in range(len(W))])
    assert 5 <= (~feas).sum() <= 35
    res = distribute(W, f, lo, up, method=method)
    assert not res.success[~feas].any()
    assert np.all((res.tensions >= LOWER) & (res.tensions <= UPPER))
    for j in np.flatnonzero(~feas):
        msg = res.message(int(j))
        assert method in msg
        if method == "polygon":
            assert res.status[j] == DistributionStatus.INFEASIBLE
            assert "not wrench-feasible" in msg
        elif method == "qp":
            assert res.status[j] == DistributionStatus.SOLVER_FAILED
            assert "infeasible" in msg
        else:
            assert res.status[j] == DistributionStatus.BOUND_VIOLATED
            assert "bound violated, cable index" in msg


@pytest.mark.parametrize("method", METHODS)
def test_bounds_too_tight_for_the_weight(cogiro, method):
    W, f = cogiro[0][:20], cogiro[1][:20]
    # Eight cables of at most 300 N cannot hold 500 kg.
    res = distribute(W, f, LOWER, 300.0, method=method)
    assert not res.success.any()
    assert np.all((res.tensions >= LOWER) & (res.tensions <= 300.0))
    assert not feasible(W, f, LOWER, 300.0).any()


def test_closed_form_is_pott_formula(cogiro):
    W, f = cogiro[0][:50], cogiro[1][:50]
    mid = np.full(8, 0.5 * (LOWER + UPPER))
    expected = mid + np.einsum("bmn,bn->bm", np.linalg.pinv(W), f - W @ mid)
    res = distribute(W, f, LOWER, UPPER, method="closed-form")
    inside = np.all((expected >= LOWER) & (expected <= UPPER), axis=1)
    np.testing.assert_array_equal(res.success, inside)
    np.testing.assert_allclose(res.tensions[inside], expected[inside], rtol=0, atol=1e-9)
    # Where it fails the compromise is the same formula clipped into the bounds.
    np.testing.assert_allclose(
        res.tensions[~inside], np.clip(expected[~inside], LOWER, UPPER), rtol=0, atol=1e-9
    )


def test_improved_closed_form_extends_the_closed_form(cogiro):
    W, f = cogiro[0][:400], cogiro[1][:400]
    lo, up = LOWER, 2200.0  # tight enough that the plain closed form often fails
    plain = distribute(W, f, lo, up, method="closed-form")
    improved = distribute(W, f, lo, up, method="improved-closed-form")
    assert (~plain.success).sum() > 20
    np.testing.assert_allclose(
        improved.tensions[plain.success], plain.tensions[plain.success], rtol=0, atol=1e-9
    )
    assert improved.success.sum() > plain.success.sum()
    # Cables fixed by the iteration sit exactly at a bound.
    rescued = improved.success & ~plain.success
    t = improved.tensions[rescued]
    at_bound = np.isclose(t, lo, rtol=0, atol=1e-9) | np.isclose(t, up, rtol=0, atol=1e-9)
    assert at_bound.any(axis=1).all()


def test_qp_agrees_with_clarabel(cogiro):
    W, f = cogiro[0][:200], cogiro[1][:200]
    lo, up = np.full(8, LOWER), np.full(8, 3500.0)
    res = distribute(W, f, lo, up, method="qp")
    assert res.success.sum() > 100
    poly = distribute(W, f, lo, up, method="polygon")
    mid = 0.5 * (lo + up)
    for j in np.flatnonzero(res.success):
        ref = _clarabel_qp(W[j], f[j], lo, up)
        np.testing.assert_allclose(res.tensions[j], ref, rtol=0, atol=1e-5)
        # The QP is the closest feasible point to the middle: no other method gets closer.
        d_qp = np.linalg.norm(res.tensions[j] - mid)
        assert d_qp <= np.linalg.norm(poly.tensions[j] - mid) + 1e-9
    np.testing.assert_array_equal(res.success, poly.success)


# ---------------------------------------------------------------------------------------------
# The feasibility test


def test_feasible_agrees_with_highs(cogiro):
    rng = np.random.default_rng(11)
    W, f = _poses(rng, 2000, box=1.6, mass=rng.uniform(100.0, 1500.0))
    lo = rng.uniform(10.0, 400.0, (len(W), 8))
    up = lo + rng.uniform(500.0, 4000.0, (len(W), 8))
    ours = feasible(W, f, lo, up)
    margins = np.array([_margin(W[j], f[j], lo[j], up[j]) for j in range(len(W))])
    clear = np.abs(margins) > 1e-6 * up.max(axis=1)
    assert clear.sum() > 1950
    assert 0.2 < ours.mean() < 0.8
    np.testing.assert_array_equal(ours[clear], margins[clear] > 0)


@pytest.mark.parametrize("m", [6, 7, 9])
def test_feasible_other_cable_counts_agree_with_highs(m):
    rng = np.random.default_rng(m)
    W8, f = _poses(rng, 300, box=1.4)
    if m <= 8:
        W = W8[:, :, :m]
    else:
        W = np.concatenate([W8, W8[:, :, :1] + rng.normal(0, 0.05, (300, 6, 1))], axis=2)
    lo = np.full(m, LOWER)
    up = np.full(m, 8000.0 if m < 8 else UPPER)
    ours = feasible(W, f, lo, up)
    margins = np.array([_margin(W[j], f[j], lo, up) for j in range(len(W))])
    clear = np.abs(margins) > 1e-6 * UPPER
    assert clear.sum() > 250
    np.testing.assert_array_equal(ours[clear], margins[clear] > 0)
    if m in (6, 7):
        # The closed forms then agree with feasibility where m = n (a unique solution).
        res = distribute(W, f, lo, up, method="improved-closed-form")
        assert np.all(ours[res.success])
        if m == 6:
            np.testing.assert_array_equal(res.success[clear], ours[clear])


def test_feasible_and_distribute_agree(cogiro):
    W, f = cogiro
    rng = np.random.default_rng(5)
    up = rng.uniform(1000.0, 3000.0, (len(W), 8))
    np.testing.assert_array_equal(feasible(W, f, LOWER, up), distribute(W, f, LOWER, up).success)


# ---------------------------------------------------------------------------------------------
# Degenerate matrices, batches, results, bad input


@pytest.mark.parametrize("method", METHODS)
def test_rank_deficient_W_is_degenerate(cogiro, method):
    W = cogiro[0][0].copy()
    W[5] = W[3]  # two equal rows: rank 5
    f = cogiro[1][0]
    res = distribute(W, f, LOWER, UPPER, method=method)
    assert res.status == DistributionStatus.DEGENERATE
    assert not res.success
    assert "rank-deficient" in res.message()
    assert np.all((res.tensions >= LOWER) & (res.tensions <= UPPER))
    _, _, full = null_space(W, f)
    assert not full


@pytest.mark.parametrize("method", METHODS)
def test_rank_deficient_poses_in_a_large_batch(cogiro, method):
    """The vectorised QR path: degenerate poses are flagged, the others are not disturbed."""
    W, f = cogiro[0][:40].copy(), cogiro[1][:40]
    bad = np.zeros(40, dtype=bool)
    bad[[3, 17, 31]] = True
    W[3, 5] = W[3, 3]
    W[17, :, 2] = W[17, :, 1] = 0.0  # two slack cables, then rank 6 needs all six others
    W[17, 4] = 0.0
    W[31] = 0.0
    res = distribute(W, f, LOWER, UPPER, method=method)
    np.testing.assert_array_equal(res.status[bad], DistributionStatus.DEGENERATE)
    assert np.all(res.status[~bad] != DistributionStatus.DEGENERATE)
    assert np.all(np.isfinite(res.tensions)) and np.all(np.isfinite(res.lam))
    assert np.all((res.tensions >= LOWER) & (res.tensions <= UPPER))
    for j in np.flatnonzero(~bad)[:6]:
        one = distribute(W[j], f[j], LOWER, UPPER, method=method)
        np.testing.assert_allclose(res.tensions[j], one.tensions, rtol=0, atol=1e-9)
    # The feasibility test falls back to HiGHS where W is rank-deficient.
    ours = feasible(W, f, LOWER, UPPER)
    for j in np.flatnonzero(bad):
        assert ours[j] == (_margin(W[j], f[j], np.full(8, LOWER), np.full(8, UPPER)) > 0)


def test_null_space_matches_scipy(cogiro):
    W, f = cogiro[0][:100], cogiro[1][:100]
    t_p, N, full = null_space(W, f)
    assert full.all()
    for j in range(100):
        np.testing.assert_allclose(t_p[j], np.linalg.lstsq(W[j], f[j], rcond=None)[0], atol=1e-9)
        ref = scipy.linalg.null_space(W[j])
        # Same subspace: the projectors agree.
        np.testing.assert_allclose(N[j] @ N[j].T, ref @ ref.T, atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("batch", [(), (4,), (2, 3, 2)])
def test_batch_equals_loop(cogiro, method, batch):
    size = int(np.prod(batch))
    W = cogiro[0][:size].reshape(*batch, 6, 8)
    f = cogiro[1][:size].reshape(*batch, 6)
    rng = np.random.default_rng(2)
    up = rng.uniform(1500.0, 5000.0, (*batch, 8))
    res = distribute(W, f, LOWER, up, method=method)
    assert res.tensions.shape == (*batch, 8)
    assert res.success.shape == res.status.shape == batch
    assert res.N.shape == (*batch, 8, 2) and res.lam.shape == (*batch, 2)
    assert feasible(W, f, LOWER, up).shape == batch
    for index in np.ndindex(*batch):
        one = distribute(W[index], f[index], LOWER, up[index], method=method)
        np.testing.assert_allclose(res.tensions[index], one.tensions, rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.lam[index], one.lam, rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.N[index], one.N, rtol=0, atol=1e-12)
        assert res.status[index] == one.status
        assert res.message(index) == one.message()


@pytest.mark.parametrize("method", METHODS)
def test_a_batch_on_threads_equals_small_calls(cogiro, method, monkeypatch):
    """A batch larger than a chunk runs on threads, chunk by chunk: the same numbers, bit for
    bit, as calls of a few poses (and feasible's chunks as well)."""
    from cablesag import _batching

    W, f = cogiro[0][:300], cogiro[1][:300]
    up = np.random.default_rng(9).uniform(1500.0, 5000.0, (300, 8))
    monkeypatch.setattr(_batching, "CHUNK", 32)
    big = distribute(W, f, LOWER, up, method=method)
    ok, margin = feasible(W, f, LOWER, up, margin=True)
    monkeypatch.undo()
    small = [distribute(W[s : s + 20], f[s : s + 20], LOWER, up[s : s + 20], method=method)
             for s in range(0, 300, 20)]  # fmt: skip
    for field in ("tensions", "status", "t_p", "N", "lam"):
        np.testing.assert_array_equal(
            getattr(big, field), np.concatenate([getattr(r, field) for r in small])
        )
    ok_1, margin_1 = feasible(W, f, LOWER, up, margin=True)
    np.testing.assert_array_equal(ok, ok_1)
    np.testing.assert_array_equal(margin, margin_1)


def test_bounds_broadcast_against_poses(cogiro):
    W, f = cogiro[0][:5], cogiro[1][:5]
    up = np.linspace(1500.0, 5000.0, 5)[:, None]  # one bound for all cables of each pose
    res = distribute(W, f, LOWER, up)
    for j in range(5):
        one = distribute(W[j], f[j], np.full(8, LOWER), np.full(8, up[j, 0]))
        np.testing.assert_allclose(res.tensions[j], one.tensions, atol=1e-9)


def test_result_is_frozen_and_statuses_have_reasons(cogiro):
    res = distribute(cogiro[0][:3], cogiro[1][:3], LOWER, UPPER)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.tensions = None  # type: ignore[misc]
    assert res.message(0) == "polygon: tensions within bounds satisfy W t = f"
    assert res.status[0] == DistributionStatus.SUCCESS
    assert {s.name for s in DistributionStatus} == {
        "SUCCESS",
        "INFEASIBLE",
        "BOUND_VIOLATED",
        "SOLVER_FAILED",
        "DEGENERATE",
    }


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"W": np.ones(6)}, r"W must have shape \(\.\.\., n, m\) .* got shape \(6,\)"),
        ({"W": np.ones((6, 5))}, r"W must have shape .* got shape \(6, 5\)"),
        ({"f": np.ones(5)}, r"f must have shape \(\.\.\., 6\) .* got shape \(5,\)"),
        ({"lower": np.ones(7)}, r"lower must have shape \(\.\.\., 8\) .* got shape \(7,\)"),
        ({"upper": [np.nan] * 8}, r"upper must be finite \[N\], got nan \(at index 0\)"),
        ({"f": [0, 0, np.inf, 0, 0, 0]}, r"f must be finite \[N\], got inf \(at index 2\)"),
        ({"lower": [100.0] * 7 + [6000.0]}, r"lower must be <= upper \[N\], got lower 6000.0 "),
        ({"method": "simplex"}, r"method must be one of 'polygon', .*, got 'simplex'"),
        ({"f": np.ones((3, 6)), "W": np.ones((2, 6, 8))}, r"batch shapes do not broadcast"),
        ({"lower": "abc"}, r"lower must be a real number"),
    ],
)
def test_bad_input_is_refused(cogiro, kwargs, match):
    args = {"W": cogiro[0][0], "f": cogiro[1][0], "lower": LOWER, "upper": UPPER}
    args.update(kwargs)
    method = args.pop("method", "polygon")
    with pytest.raises(ValueError, match=match):
        distribute(args["W"], args["f"], args["lower"], args["upper"], method=method)
    if method == "polygon":
        with pytest.raises(ValueError, match=match):
            feasible(args["W"], args["f"], args["lower"], args["upper"])


@pytest.mark.parametrize("m", [6, 7, 8, 9])
def test_feasible_margin_is_the_chebyshev_lp_optimum(m):
    """margin=True: the largest s with forces in [lower + s, upper - s], against HiGHS."""
    rng = np.random.default_rng(40 + m)
    W8, f = _poses(rng, 120, box=1.4)
    if m <= 8:
        W = W8[:, :, :m]
    else:
        W = np.concatenate([W8, W8[:, :, :1] + rng.normal(0, 0.05, (120, 6, 1))], axis=2)
    lo = rng.uniform(10.0, 400.0, (120, m))
    up = lo + rng.uniform(2000.0, 8000.0, (120, m))
    ok, margin = feasible(W, f, lo, up, margin=True)
    ref = np.array([_margin(W[j], f[j], lo[j], up[j]) for j in range(len(W))])
    np.testing.assert_allclose(margin, ref, rtol=1e-7, atol=1e-6)
    np.testing.assert_array_equal(ok, feasible(W, f, lo, up))
    assert ok.any() and not ok.all()
    assert np.all(margin[ok] >= -1e-6) and np.all(margin[~ok] < 0)


def test_feasible_margin_where_W_is_rank_deficient(cogiro):
    """The HiGHS fallback: -inf where W t = f has no solution, the LP optimum where it has."""
    W = np.repeat(cogiro[0][:1], 2, axis=0)
    W[:, 5] = W[:, 3]  # rank 5
    t_in = np.linspace(800.0, 1500.0, 8)
    f = np.stack([W[0] @ t_in, W[1] @ t_in + np.array([0, 0, 0, 0, 0, 50.0])])
    ok, margin = feasible(W, f, LOWER, UPPER, margin=True)
    np.testing.assert_array_equal(ok, [True, False])
    lo, up = np.full(8, LOWER), np.full(8, UPPER)
    np.testing.assert_allclose(margin[0], _margin(W[0], f[0], lo, up), rtol=1e-7)
    assert margin[1] == -np.inf


@pytest.mark.parametrize("method", METHODS)
def test_empty_batches_give_empty_results(cogiro, method):
    W, f = np.zeros((0, 6, 8)), np.zeros((0, 6))
    res = distribute(W, f, LOWER, UPPER, method=method)
    assert res.tensions.shape == (0, 8) and res.success.shape == res.status.shape == (0,)
    assert res.N.shape == (0, 8, 2) and res.lam.shape == (0, 2)
    assert res.message  # no pose to describe, but the result is whole
    ok, margin = feasible(W, f, LOWER, UPPER, margin=True)
    assert ok.shape == margin.shape == (0,)
    t_p, N, full = null_space(W, f)
    assert t_p.shape == (0, 8) and N.shape == (0, 8, 2) and full.shape == (0,)
    # Empty along another axis of the batch, and a single W over no right-hand sides.
    assert distribute(cogiro[0][0], np.zeros((3, 0, 6)), LOWER, UPPER).tensions.shape == (3, 0, 8)
    assert feasible(np.zeros((2, 0, 6, 9)), np.zeros(6), LOWER, UPPER).shape == (2, 0)


@pytest.mark.parametrize("m", [6, 7, 8])
def test_feasible_agrees_with_highs_on_random_systems(m):
    """Random matrices (not wrench matrices), right-hand sides inside and outside the range."""
    rng = np.random.default_rng(100 + m)
    n = 200
    A = rng.normal(size=(n, 6, m))
    t_in = rng.uniform(1.0, 4.0, (n, m))
    f = np.where(
        np.arange(n)[:, None] % 2 == 0,
        np.einsum("nij,nj->ni", A, t_in),
        rng.normal(scale=8.0, size=(n, 6)),
    )
    lower, upper = np.full(m, 1.0), np.full(m, 4.0)
    ref = np.array([_margin(A[i], f[i], lower, upper) for i in range(n)])
    ok, margin = feasible(A, f, lower, upper, margin=True)
    np.testing.assert_array_equal(ok, ref > 0)
    # The shortcut (an explicit solution well inside the bounds) gives the same answer.
    np.testing.assert_array_equal(feasible(A, f, lower, upper), ref > 0)
    assert ok.any() and not ok.all()
    np.testing.assert_allclose(margin, ref, rtol=1e-7, atol=1e-9)


def test_feasible_with_dependent_columns_and_a_singular_matrix():
    """Two parallel cables (W keeps rank 6) need no special care; rank 5 goes to HiGHS."""
    rng = np.random.default_rng(12)
    n = 60
    A = rng.normal(size=(n, 6, 8))
    A[: n // 2, :, 1] = 2.0 * A[: n // 2, :, 0]
    A[n // 2 :, 5] = A[n // 2 :, 4]  # rank 5: the last rows repeat
    t_in = rng.uniform(1.0, 4.0, (n, 8))
    f = np.einsum("nij,nj->ni", A, t_in) + rng.normal(scale=0.5, size=(n, 6))
    lower, upper = np.full(8, 1.0), np.full(8, 4.0)
    got = feasible(A, f, lower, upper)
    for i in range(n):
        res = linprog(np.zeros(8), A_eq=A[i], b_eq=f[i], bounds=(1.0, 4.0), method="highs")
        assert got[i] == (res.status == 0), i
    _, _, full = null_space(A, f)
    np.testing.assert_array_equal(full, np.arange(n) < n // 2)
    assert got[: n // 2].any() and not got[: n // 2].all()
