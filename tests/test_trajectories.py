"""Smoothed trapezoidal profiles: limits, continuity, rest to rest, waypoints reached."""

from __future__ import annotations

import numpy as np
import pytest

from cablesag.trajectories import profile_duration, smoothed_trapezoid, through_waypoints

CASES = [
    # distance [m], v_max [m/s], a_max [m/s^2], tau [s]
    (5.0, 0.5, 0.4, 0.3),  # full trapezoid, long cruise
    (0.1, 0.5, 0.4, 0.3),  # triangle, acceleration phase shorter than tau
    (0.7, 0.5, 0.4, 0.3),  # short cruise, shorter than tau
    (3.0, 1.0, 2.0, 0.0),  # plain trapezoid
    (2.0, 0.2, 5.0, 1.5),  # tau longer than t_a
]


def _fine(D, v, a, tau, n=200_001):
    T = float(profile_duration(D, v_max=v, a_max=a, smoothing_time=tau))
    t = np.linspace(-0.5, T + 0.5, n)
    return t, smoothed_trapezoid(t, D, v_max=v, a_max=a, smoothing_time=tau), T


@pytest.mark.parametrize(("D", "v", "a", "tau"), CASES)
def test_limits_and_rest_to_rest(D, v, a, tau):
    t, p, T = _fine(D, v, a, tau)
    tol = 1e-12
    assert np.all(np.abs(p.v) <= v * (1 + tol))
    assert np.all(np.abs(p.a) <= a * (1 + tol))
    if tau > 0:
        # a_max / tau on the ramps; twice that where a short cruise makes two ramps overlap.
        t_c = max(D / v - v / a, 0.0)
        jerk_limit = a / tau if t_c >= tau else 2 * a / tau
        assert np.all(np.abs(p.jerk) <= jerk_limit * (1 + tol))
        if t_c >= tau:
            assert np.max(np.abs(p.jerk)) == pytest.approx(a / tau, rel=1e-12)
    assert np.all(p.v >= -tol)  # never moves backwards
    before, after = t <= 0, t >= T
    np.testing.assert_allclose(p.s[before], 0.0, atol=1e-12)
    np.testing.assert_allclose(p.s[after], D, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(p.v[before | after], 0.0, atol=1e-12)
    np.testing.assert_allclose(p.a[before | after], 0.0, atol=1e-12)


@pytest.mark.parametrize(("D", "v", "a", "tau"), CASES)
def test_derivatives_are_consistent_and_continuous(D, v, a, tau):
    # Integrating the acceleration and the velocity numerically must give back v and s: the
    # three are computed independently from the closed form, so this ties them together.
    t, p, _ = _fine(D, v, a, tau)
    dt = t[1] - t[0]
    v_int = np.concatenate([[0.0], np.cumsum(0.5 * (p.a[1:] + p.a[:-1]) * dt)])
    s_int = np.concatenate([[0.0], np.cumsum(0.5 * (p.v[1:] + p.v[:-1]) * dt)])
    if tau > 0:  # acceleration is continuous: the trapezoid rule is second order
        np.testing.assert_allclose(v_int, p.v, atol=1e-7 * max(v, 1))
    else:  # acceleration jumps: first-order error at the steps only
        np.testing.assert_allclose(v_int, p.v, atol=a * dt)
    np.testing.assert_allclose(s_int, p.s, atol=1e-7 * max(D, 1))
    # Continuity: no jumps between neighbouring samples larger than the limits allow.
    assert np.max(np.abs(np.diff(p.s))) <= v * dt * (1 + 1e-6)
    assert np.max(np.abs(np.diff(p.v))) <= a * dt * (1 + 1e-6)
    if tau > 0:
        assert np.max(np.abs(np.diff(p.a))) <= 2 * a / tau * dt * (1 + 1e-6)


def test_equals_moving_average_of_the_trapezoid():
    # Independent construction: sample the plain trapezoid's velocity and average it over a
    # sliding window of tau with a discrete convolution.
    D, v, a, tau = 4.0, 0.8, 0.5, 0.4
    dt = 1e-4
    T0 = float(profile_duration(D, v_max=v, a_max=a))
    t = np.arange(0.0, T0 + tau + dt / 2, dt)
    t_a = v / a
    v_trap = np.clip(np.minimum(a * t, a * (T0 - t)), 0.0, v)
    k = round(tau / dt)
    v_avg = np.convolve(v_trap, np.ones(k) / k)[: t.size]
    p = smoothed_trapezoid(t - dt / 2, D, v_max=v, a_max=a, smoothing_time=tau)
    np.testing.assert_allclose(p.v, v_avg, atol=2 * a * dt)
    assert t_a > tau  # the case where the peak acceleration is reached
    assert np.max(p.a) == pytest.approx(a, rel=1e-12)
    assert np.max(p.v) == pytest.approx(v, rel=1e-12)


def test_duration_formula():
    # Full trapezoid: D/v + v/a + tau; triangle: 2 sqrt(D/a) + tau.
    assert float(profile_duration(5.0, v_max=0.5, a_max=0.25, smoothing_time=0.1)) == (
        pytest.approx(5.0 / 0.5 + 0.5 / 0.25 + 0.1, rel=1e-14)
    )
    assert float(profile_duration(0.5, v_max=1.0, a_max=2.0, smoothing_time=0.3)) == (
        pytest.approx(2 * np.sqrt(0.25) + 0.3, rel=1e-14)
    )
    assert float(profile_duration(0.0, v_max=1.0, a_max=1.0, smoothing_time=0.2)) == 0.2


def test_broadcast_equals_loop(rng):
    D = rng.uniform(0.0, 5.0, size=(3, 1))
    v = rng.uniform(0.1, 1.0, size=(1, 4))
    t = rng.uniform(-1.0, 20.0, size=(3, 4))
    batch = smoothed_trapezoid(t, D, v_max=v, a_max=0.7, smoothing_time=0.25)
    assert batch.s.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            one = smoothed_trapezoid(
                t[i, j], D[i, 0], v_max=v[0, j], a_max=0.7, smoothing_time=0.25
            )
            assert one.s.shape == ()
            np.testing.assert_allclose(batch.s[i, j], one.s, rtol=0, atol=0)
            np.testing.assert_allclose(batch.a[i, j], one.a, rtol=0, atol=0)


def test_path_reaches_waypoints_at_rest(rng):
    wp = rng.uniform(-3, 3, size=(5, 3))
    tr = through_waypoints(wp, v_max=0.6, a_max=0.5, smoothing_time=0.2, rate=1000.0, dwell=0.5)
    assert tr.t[0] == 0.0
    assert tr.t[-1] == pytest.approx(tr.waypoint_times[-1], abs=1e-12)
    assert np.all(np.diff(tr.t) > 0)
    for k, tk in enumerate(tr.waypoint_times):
        i = int(np.argmin(np.abs(tr.t - tk)))
        assert abs(tr.t[i] - tk) <= 5e-4
        np.testing.assert_allclose(tr.position[i], wp[k], atol=1e-6)
        np.testing.assert_allclose(tr.velocity[i], 0.0, atol=1e-3)
    np.testing.assert_allclose(tr.position[-1], wp[-1], atol=1e-12)
    np.testing.assert_allclose(tr.velocity[[0, -1]], 0.0, atol=1e-12)
    speed = np.linalg.norm(tr.velocity, axis=1)
    assert speed.max() <= 0.6 * (1 + 1e-12)
    assert np.linalg.norm(tr.acceleration, axis=1).max() <= 0.5 * (1 + 1e-12)
    # Straight segments: between waypoints k and k+1 every sample lies on the segment.
    for k in range(4):
        on = tr.segment == k
        d = wp[k + 1] - wp[k]
        rel = tr.position[on] - wp[k]
        cross = np.cross(rel, d) / np.linalg.norm(d)
        np.testing.assert_allclose(cross, 0.0, atol=1e-9)
    # Position is continuous at the sampling rate.
    step = np.linalg.norm(np.diff(tr.position, axis=0), axis=1)
    assert step.max() <= 0.6 / 1000.0 * (1 + 1e-9)


def test_sampling_rate_and_orientation():
    tr = through_waypoints(
        [[0, 0, 1], [2, 0, 1]],
        v_max=0.5,
        a_max=0.5,
        smoothing_time=0.0,
        rate=4.0,
        euler=(0, 0, 0.1),
    )
    # D/v + v/a = 5 s at 4 Hz: 21 samples, 0.25 s apart.
    assert tr.t.shape == (21,)
    np.testing.assert_allclose(np.diff(tr.t), 0.25, rtol=1e-12)
    np.testing.assert_allclose(tr.euler, [0, 0, 0.1])
    assert tr.position.shape == (21, 3)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"waypoints": [[0, 0, 0]]}, r"waypoints must have shape \(K, 3\) with K >= 2"),
        ({"waypoints": [[0, 0], [1, 1]]}, r"waypoints must have shape \(\.\.\., 3\)"),
        ({"waypoints": [[0, 0, 0], [1, np.nan, 0]]}, r"waypoints must be finite \[m\]"),
        ({"v_max": 0.0}, r"v_max must be > 0 \[m/s\], got 0.0"),
        ({"a_max": -1.0}, r"a_max must be > 0 \[m/s\^2\], got -1.0"),
        ({"smoothing_time": -0.1}, r"smoothing_time must be >= 0 \[s\], got -0.1"),
        ({"rate": 0.0}, r"rate must be > 0 \[Hz\], got 0.0"),
        ({"dwell": "long"}, r"dwell must be a real number"),
        ({"rate": [1.0, 2.0]}, r"rate must be a scalar \[Hz\]"),
        ({"euler": (0, 0)}, r"euler must have shape \(3,\)"),
    ],
)
def test_bad_input(kwargs, match):
    args = {
        "waypoints": [[0, 0, 0], [1, 0, 0]],
        "v_max": 1.0,
        "a_max": 1.0,
        "smoothing_time": 0.1,
        "rate": 10.0,
    }
    args.update(kwargs)
    waypoints = args.pop("waypoints")
    with pytest.raises(ValueError, match=match):
        through_waypoints(waypoints, **args)


def test_profile_bad_input():
    with pytest.raises(ValueError, match=r"distance must be >= 0 \[m\], got -1.0"):
        smoothed_trapezoid(0.0, -1.0, v_max=1.0, a_max=1.0)
    with pytest.raises(ValueError, match=r"t must be finite \[s\]"):
        smoothed_trapezoid(np.inf, 1.0, v_max=1.0, a_max=1.0)
    with pytest.raises(ValueError, match="shapes do not broadcast"):
        smoothed_trapezoid(np.zeros(3), np.ones(2), v_max=1.0, a_max=1.0)
