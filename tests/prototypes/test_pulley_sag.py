"""The equations of docs/pulleys.md for a sagging elastic catenary over a vertical-axis swivel
pulley, checked numerically at the paper's Table I poses on cogiro-pulleys: MoorPy from the
exit point ends at B with the given H and leaves along the circle's tangent; the forward
problem gives the inverse problem's state back; the stiffness by implicit differentiation
equals finite differences of the forward problem."""

from __future__ import annotations

import math

import numpy as np
import pytest

from prototypes import pulley_sag
from references.moorpy_ref import moorpy_forward


@pytest.fixture(scope="module")
def rows():
    return pulley_sag.table_i_rows()


def test_the_sagging_exit_is_where_moorpys_catenary_leaves_along_the_circle(rows):
    assert len(rows) == 12 * 8
    for row in rows:
        p, sol = row.plane, row.sol
        x_b, s_x, z_b = p.span(sol.t)
        ref = moorpy_forward(x_b, z_b, sol.L0_free, p.EA, p.w)
        assert ref.ok
        # MoorPy's catenary from the exit point with L0_free has our H and V ...
        assert abs(ref.H - row.H) < 1e-8 * ref.tension_B
        assert abs(ref.V - sol.V) < 1e-8 * ref.tension_B
        # ... and leaves along the circle's direction of travel there.
        leaving = math.atan2(s_x * ref.H, p.sigma * (ref.V - p.w * sol.L0_free))
        assert abs((leaving - sol.t + math.pi) % (2 * math.pi) - math.pi) < 1e-9
        # The length from the anchor: the free span plus the arc, stretched by tension_A.
        arc = p.r * sol.t / (1.0 + ref.tension_A / p.EA)
        assert abs(sol.L0 - (sol.L0_free + arc)) < 1e-9
        assert s_x == 1.0 and math.pi / 2 < sol.t < math.pi  # over the top, down to B


def test_the_sagging_exit_differs_from_the_straight_one_by_the_sag_angle(rows):
    shift = np.array([r.exit_shift for r in rows])
    # The exit angles differ by about the angle between the chord and the cable's tangent at
    # its end, to first order that of the parabola (V_A = H z/x - w L/2, eq. 20 at A), within
    # 10 %: at most about a millimetre on a 5 cm pulley.
    for row in rows:
        p = row.plane
        slope = p.z_B / p.x_B
        sag_angle = math.atan(slope) - math.atan(
            slope - p.w * math.hypot(p.x_B, p.z_B) / (2 * row.H)
        )
        assert abs(row.wrap_sag - row.wrap_straight - sag_angle) < 0.1 * sag_angle
    assert 3e-5 < shift.min() and shift.max() < 1.2e-3
    # The length is stationary at the tangent point: the straight exit point errs on L0 only
    # at second order.
    assert np.abs([r.dL0_straight_exit for r in rows]).max() < 2e-7
    # The pulley itself lengthens every cable by 4 to 11 cm against the point model.
    dl = np.array([r.dL0_point for r in rows])
    assert 0.04 < dl.min() and dl.max() < 0.11


def test_forward_problem_gives_the_inverse_problems_state_back(rows):
    for row in rows[::3]:
        back = pulley_sag.forward(row.plane, row.sol.L0)
        assert abs(back.t - row.sol.t) < 1e-10
        assert abs(back.H - row.H) < 1e-8 * row.sol.tension_A
        assert abs(back.V - row.sol.V) < 1e-8 * row.sol.tension_A
        assert abs(back.L0_free - row.sol.L0_free) < 1e-10


def test_stiffness_with_the_pulley_terms_equals_finite_differences(rows):
    for row in rows[::7]:
        sol = pulley_sag.forward(row.plane, row.sol.L0)
        K = pulley_sag.stiffness(row.plane, sol)
        K_fd = pulley_sag.stiffness_fd(row.plane, row.sol.L0, h=1e-6)
        np.testing.assert_allclose(K, K_fd, rtol=0, atol=2e-5 * np.abs(K).max())
        # The pulley terms are not negligible: the stiffness of the free span alone (its exit
        # point held) differs.
        p = row.plane
        x_b, _, z_b = p.span(sol.t)
        free = pulley_sag.EC.forward(x_b, z_b, sol.L0_free, EA=p.EA, w=p.w)
        K_free = np.array([[free.dH_dx, free.dH_dz], [free.dV_dx, free.dV_dz]], dtype=float)
        assert np.abs(K - K_free).max() > 1e-3 * np.abs(K).max()


def test_a_tilted_axis_swivels_the_pulley_out_of_the_plane_of_b():
    A = np.array([0.0, 0.0, 5.4])
    B = np.array([8.0, 1.0, 1.0])
    EA, w, H, r = 287178.5, 0.62784, 300.0, 0.05
    # A vertical axis: the pulley stays in the vertical plane through A and B (psi = 0), and
    # the exit angle is that of the problem in the plane.
    vertical = pulley_sag.tilted_inverse(A, (0.0, 0.0, 1.0), r, B, H, EA, w)
    plane = pulley_sag.PlaneCable(
        x_B=float(np.hypot(*(B - A)[:2])), z_B=float(B[2] - A[2]), r=r, sigma=1.0, EA=EA, w=w
    )
    assert abs(vertical.psi) < 1e-12
    assert abs(vertical.t - pulley_sag.inverse(plane, H).t) < 1e-10
    # Tilted by 20 degrees across the cable's plane: the sagging cable pulls the pulley out of
    # the plane that holds B (CASPR's), and the exit point moves sideways.
    tilt = math.radians(20.0)
    across = np.cross([0.0, 0.0, 1.0], B - A)
    across /= np.linalg.norm(across)
    e = math.cos(tilt) * np.array([0.0, 0.0, 1.0]) + math.sin(tilt) * across
    tilted = pulley_sag.tilted_inverse(A, e, r, B, H, EA, w)
    np.testing.assert_allclose(tilted.tangent, tilted.leaving, rtol=0, atol=1e-12)
    assert abs(np.linalg.norm(tilted.exit_point - tilted.centre) - r) < 1e-15
    assert abs(tilted.psi) > 1e-3  # the plane turns by more than a milliradian
    straight = pulley_sag.kernels.straight_exit(tuple(A), tuple(e), r, tuple(B))
    assert np.linalg.norm(tilted.exit_point - np.array(straight[2])) > 1e-5
    # To first order in the sag: psi = delta (k . N0) / (u . (e x N0)).
    u = B - np.array(straight[2])
    u /= np.linalg.norm(u)
    k = np.array([0.0, 0.0, 1.0]) - u[2] * u
    k /= np.linalg.norm(k)
    n0 = (B - A) - ((B - A) @ e) * e
    N0 = np.cross(n0 / np.linalg.norm(n0), e)
    delta = math.acos(tilted.leaving @ u)
    assert abs(delta * (k @ N0) / (u @ np.cross(e, N0)) - tilted.psi) < 0.01 * abs(tilted.psi)
    # MoorPy from the exit point with L0_free: ends at B with this H, leaving along the tangent.
    span = B - tilted.exit_point
    ref = moorpy_forward(float(np.hypot(*span[:2])), float(span[2]), tilted.L0_free, EA, w)
    assert ref.ok and abs(ref.H - H) < 1e-8 * ref.tension_B
    h = np.array([span[0], span[1], 0.0]) / np.hypot(*span[:2])
    direction = ref.H * h + (ref.V - w * tilted.L0_free) * np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(direction / ref.tension_A, tilted.tangent, rtol=0, atol=1e-9)
    # The pulley swivels freely: the cable's pull at the exit point has no moment about the
    # swivel axis.
    moment = np.cross(tilted.exit_point - A, tilted.tension_A * tilted.tangent) @ e
    assert abs(moment) < 1e-9 * tilted.tension_A * r
