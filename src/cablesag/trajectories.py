"""Smoothed trapezoidal velocity profiles along straight segments through waypoints.

The profile is the one of Khalil and Dombre (*Modeling, Identification and Control of Robots*,
2002), the paper's ref. [22]: a trapezoidal velocity profile whose acceleration steps are
replaced by constant-jerk ramps, so that the acceleration is continuous.

Exact definition used here, for one rest-to-rest move of length D [m]:

1. The plain trapezoid with velocity limit ``v_max`` and acceleration limit ``a_max``:
   acceleration a = a_max for t_a = v_p / a_max, cruise at v_p for t_c, deceleration for t_a,
   where v_p = v_max and t_c = D / v_max - v_max / a_max when D >= v_max^2 / a_max, and
   otherwise the triangle v_p = sqrt(D a_max), t_c = 0. Duration T = 2 t_a + t_c.
2. Smoothing over the time ``smoothing_time`` tau [s]: the smoothed velocity is the moving
   average of the trapezoid's velocity over the last tau seconds,
   v(t) = (1/tau) integral_{t - tau}^{t} v_T(u) du, for 0 <= t <= T + tau.
   Each acceleration step becomes a ramp of duration tau with jerk a_max / tau, the distance is
   unchanged, the move lasts T + tau, and |v| <= v_max and |a| <= a_max hold everywhere (the
   peaks are lower when t_a < tau or t_c < tau). The jerk is +-a_max / tau on the ramps when
   the cruise lasts at least tau (t_c >= tau), so a jerk limit j_max corresponds to
   tau = a_max / j_max; on moves too short for that, the end of the acceleration and the start
   of the deceleration overlap and the jerk reaches 2 a_max / tau for less than tau.
   tau = 0 gives the plain trapezoid.

Along a path through waypoints each straight segment is such a rest-to-rest move (the platform
stops at every waypoint, optionally for a dwell time), with a constant orientation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cablesag._validation import (
    FloatArray,
    as_float_array,
    broadcast,
    require_nonnegative,
    require_positive,
    require_shape,
)

__all__ = [
    "Profile",
    "Trajectory",
    "profile_duration",
    "smoothed_trapezoid",
    "through_waypoints",
]


@dataclass(frozen=True)
class Profile:
    """A smoothed trapezoidal profile along a path coordinate, sampled at times ``t``.

    Attributes
    ----------
    s : ndarray
        Distance travelled [m].
    v : ndarray
        Velocity [m/s].
    a : ndarray
        Acceleration [m/s^2].
    jerk : ndarray
        Jerk [m/s^3] (piecewise constant; one-sided at the ramp corners).
    duration : ndarray
        Duration of the move, T + tau [s].
    """

    s: FloatArray
    v: FloatArray
    a: FloatArray
    jerk: FloatArray
    duration: FloatArray


@dataclass(frozen=True)
class Trajectory:
    """Positions along straight segments through waypoints, sampled in time.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times [s], from 0 to the end of the last move.
    position : ndarray, shape (N, 3)
        Position of the guided point [m].
    velocity : ndarray, shape (N, 3)
        Its velocity [m/s].
    acceleration : ndarray, shape (N, 3)
        Its acceleration [m/s^2].
    segment : ndarray of int, shape (N,)
        Index of the segment each sample lies on (waypoint k to k + 1).
    euler : ndarray, shape (3,)
        The constant orientation, intrinsic X-Y-Z Euler angles [rad].
    waypoints : ndarray, shape (K, 3)
        The waypoints [m].
    waypoint_times : ndarray, shape (K,)
        When the path reaches each waypoint at rest [s] (the start of its dwell).
    v_max, a_max, smoothing_time, rate, dwell : float
        The parameters the trajectory was built with [m/s, m/s^2, s, Hz, s].
    """

    t: FloatArray
    position: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    segment: np.ndarray
    euler: FloatArray
    waypoints: FloatArray
    waypoint_times: FloatArray
    v_max: float
    a_max: float
    smoothing_time: float
    rate: float
    dwell: float


def _limits(
    distance: ArrayLike, v_max: ArrayLike, a_max: ArrayLike, smoothing_time: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    D = require_nonnegative("distance", as_float_array("distance", distance, unit="m"), unit="m")
    v = require_positive("v_max", as_float_array("v_max", v_max, unit="m/s"), unit="m/s")
    a = require_positive("a_max", as_float_array("a_max", a_max, unit="m/s^2"), unit="m/s^2")
    tau = require_nonnegative(
        "smoothing_time", as_float_array("smoothing_time", smoothing_time, unit="s"), unit="s"
    )
    return D, v, a, tau


def _trapezoid(D: FloatArray, v: FloatArray, a: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Acceleration time t_a and cruise time t_c of the plain trapezoid [s]."""
    full = D >= v * v / a
    t_a = np.where(full, v / a, np.sqrt(D / a))
    t_c = np.where(full, D / np.where(full, v, 1.0) - v / a, 0.0)
    return t_a, np.maximum(t_c, 0.0)


def profile_duration(
    distance: ArrayLike, *, v_max: ArrayLike, a_max: ArrayLike, smoothing_time: ArrayLike = 0.0
) -> FloatArray:
    """Duration of a smoothed trapezoidal rest-to-rest move.

    Parameters
    ----------
    distance : array_like
        Length of the move [m], >= 0.
    v_max : array_like
        Velocity limit [m/s], > 0.
    a_max : array_like
        Acceleration limit [m/s^2], > 0.
    smoothing_time : array_like
        Duration tau of the constant-jerk ramps [s], >= 0.

    Returns
    -------
    ndarray
        T + tau [s], broadcast over the arguments.

    Examples
    --------
    >>> float(profile_duration(2.0, v_max=1.0, a_max=1.0, smoothing_time=0.5))
    3.5
    """
    D, v, a, tau = _limits(distance, v_max, a_max, smoothing_time)
    D, v, a, tau = broadcast(distance=D, v_max=v, a_max=a, smoothing_time=tau)
    t_a, t_c = _trapezoid(D, v, a)
    return np.asarray(2.0 * t_a + t_c + tau)


def _trap_pieces(
    u: FloatArray, D: FloatArray, a: FloatArray, t_a: FloatArray, t_c: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Plain trapezoid at times u: integral of position, position, velocity, acceleration."""
    vp = a * t_a
    t1 = t_a + t_c
    T = t1 + t_a
    uc = np.clip(u, 0.0, T)
    # Position and its integral, piece by piece (u <= 0: at rest at 0; u >= T: at rest at D).
    s_acc = 0.5 * a * uc**2
    S_acc = a * uc**3 / 6.0
    du = uc - t_a
    s_cru = 0.5 * a * t_a**2 + vp * du
    S_ta = a * t_a**3 / 6.0
    S_cru = S_ta + 0.5 * a * t_a**2 * du + 0.5 * vp * du**2
    r = T - uc
    s_dec = D - 0.5 * a * r**2
    S_t1 = S_ta + 0.5 * a * t_a**2 * t_c + 0.5 * vp * t_c**2
    S_dec = S_t1 + D * (uc - t1) - a / 6.0 * (t_a**3 - r**3)
    in_acc = uc < t_a
    in_cru = ~in_acc & (uc < t1)
    s = np.where(in_acc, s_acc, np.where(in_cru, s_cru, s_dec))
    S = np.where(in_acc, S_acc, np.where(in_cru, S_cru, S_dec))
    S = S + D * np.maximum(u - T, 0.0)
    inside = (u > 0.0) & (u < T)
    v = np.where(in_acc, a * uc, np.where(in_cru, vp, a * r))
    v = np.where(inside, v, 0.0)
    acc = np.where(in_acc, a, np.where(in_cru, 0.0, -a))
    acc = np.where(inside, acc, 0.0)
    return S, s, v, acc


def smoothed_trapezoid(
    t: ArrayLike,
    distance: ArrayLike,
    *,
    v_max: ArrayLike,
    a_max: ArrayLike,
    smoothing_time: ArrayLike = 0.0,
) -> Profile:
    """Evaluate a smoothed trapezoidal rest-to-rest move at times ``t``.

    Parameters
    ----------
    t : array_like
        Times since the start of the move [s]; before 0 the move has not started, after its
        duration it rests at ``distance``.
    distance : array_like
        Length of the move [m], >= 0.
    v_max : array_like
        Velocity limit [m/s], > 0.
    a_max : array_like
        Acceleration limit [m/s^2], > 0.
    smoothing_time : array_like
        Duration tau of the constant-jerk ramps [s], >= 0 (0: the plain trapezoid).

    Returns
    -------
    Profile
        ``s`` [m], ``v`` [m/s], ``a`` [m/s^2], ``jerk`` [m/s^3] broadcast over all arguments,
        and ``duration`` [s].

    Examples
    --------
    >>> p = smoothed_trapezoid([0.0, 1.75, 3.5], 2.0, v_max=1.0, a_max=1.0, smoothing_time=0.5)
    >>> p.s.round(12).tolist(), p.v.round(12).tolist()
    ([0.0, 1.0, 2.0], [0.0, 1.0, 0.0])
    """
    tt = as_float_array("t", t, unit="s")
    D, v, a, tau = _limits(distance, v_max, a_max, smoothing_time)
    tt, D, v, a, tau = broadcast(t=tt, distance=D, v_max=v, a_max=a, smoothing_time=tau)
    t_a, t_c = _trapezoid(D, v, a)
    # Avoid 0/0 for zero-length moves: any acceleration gives the same (empty) motion.
    a_eff = np.where(t_a > 0, a, 1.0)
    S1, s1, v1, a1 = _trap_pieces(tt, D, a_eff, t_a, t_c)
    smooth = tau > 0
    tau_safe = np.where(smooth, tau, 1.0)
    S0, s0, v0, a0 = _trap_pieces(tt - tau_safe, D, a_eff, t_a, t_c)
    s = np.where(smooth, (S1 - S0) / tau_safe, s1)
    vel = np.where(smooth, (s1 - s0) / tau_safe, v1)
    acc = np.where(smooth, (v1 - v0) / tau_safe, a1)
    jerk = np.where(smooth, (a1 - a0) / tau_safe, 0.0)
    duration = 2.0 * t_a + t_c + tau
    return Profile(
        s=np.asarray(np.clip(s, 0.0, D)),
        v=np.asarray(vel),
        a=np.asarray(acc),
        jerk=np.asarray(jerk),
        duration=np.asarray(duration),
    )


def through_waypoints(
    waypoints: ArrayLike,
    *,
    v_max: float,
    a_max: float,
    smoothing_time: float = 0.0,
    rate: float,
    dwell: float = 0.0,
    euler: ArrayLike = (0.0, 0.0, 0.0),
) -> Trajectory:
    """Straight segments through waypoints, each a smoothed trapezoidal rest-to-rest move.

    Parameters
    ----------
    waypoints : array_like, shape (K, 3)
        Points to pass through in order [m], K >= 2.
    v_max : float
        Velocity limit along each segment [m/s], > 0.
    a_max : float
        Acceleration limit along each segment [m/s^2], > 0.
    smoothing_time : float
        Duration of the constant-jerk ramps [s], >= 0.
    rate : float
        Sampling rate [Hz], > 0. Samples are at t = k / rate, plus the final time.
    dwell : float
        Time spent at rest at each intermediate waypoint [s], >= 0.
    euler : array_like, shape (3,)
        Constant orientation, intrinsic X-Y-Z Euler angles [rad].

    Returns
    -------
    Trajectory

    Examples
    --------
    >>> tr = through_waypoints([[0, 0, 0], [1, 0, 0], [1, 1, 0]], v_max=0.5, a_max=0.5,
    ...                        smoothing_time=0.2, rate=10)
    >>> tr.position[-1].tolist(), tr.waypoint_times.round(3).tolist()
    ([1.0, 1.0, 0.0], [0.0, 3.2, 6.4])
    """
    wp = as_float_array("waypoints", waypoints, unit="m")
    require_shape("waypoints", wp, (3,), what="K points x, y, z")
    if wp.ndim != 2 or wp.shape[0] < 2:
        raise ValueError(f"waypoints must have shape (K, 3) with K >= 2, got shape {wp.shape}")
    scalars = {}
    for name, value, unit, positive in (
        ("v_max", v_max, "m/s", True),
        ("a_max", a_max, "m/s^2", True),
        ("smoothing_time", smoothing_time, "s", False),
        ("rate", rate, "Hz", True),
        ("dwell", dwell, "s", False),
    ):
        arr = as_float_array(name, value, unit=unit)
        if arr.ndim != 0:
            raise ValueError(f"{name} must be a scalar [{unit}], got shape {arr.shape}")
        check = require_positive if positive else require_nonnegative
        scalars[name] = float(check(name, arr, unit=unit))
    eul = as_float_array("euler", euler, unit="rad")
    if eul.shape != (3,):
        raise ValueError(f"euler must have shape (3,) [rad], got shape {eul.shape}")

    delta = np.diff(wp, axis=0)
    lengths = np.linalg.norm(delta, axis=1)
    directions = delta / np.where(lengths > 0, lengths, 1.0)[:, None]
    durations = profile_duration(
        lengths,
        v_max=scalars["v_max"],
        a_max=scalars["a_max"],
        smoothing_time=scalars["smoothing_time"],
    )
    # Segment k starts at starts[k]; a dwell separates consecutive moves.
    gaps = np.concatenate([[0.0], durations[:-1] + scalars["dwell"]])
    starts = np.cumsum(gaps)
    end = float(starts[-1] + durations[-1])
    n = int(np.floor(end * scalars["rate"] + 1e-9))
    t = np.arange(n + 1) / scalars["rate"]
    if end - t[-1] > 1e-9:
        t = np.append(t, end)
    t[-1] = min(t[-1], end)

    segment = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(lengths) - 1)
    # Every segment's move evaluated at every sample (before: 0, after: its full length), so
    # that the position is the sum of the completed and current displacements.
    prof = smoothed_trapezoid(
        t[:, None] - starts[None, :],
        lengths[None, :],
        v_max=scalars["v_max"],
        a_max=scalars["a_max"],
        smoothing_time=scalars["smoothing_time"],
    )
    position = wp[0] + prof.s @ directions
    velocity = prof.v @ directions
    acceleration = prof.a @ directions
    waypoint_times = np.concatenate([[0.0], starts + durations])
    return Trajectory(
        t=t,
        position=position,
        velocity=velocity,
        acceleration=acceleration,
        segment=segment,
        euler=eul,
        waypoints=wp,
        waypoint_times=waypoint_times,
        v_max=scalars["v_max"],
        a_max=scalars["a_max"],
        smoothing_time=scalars["smoothing_time"],
        rate=scalars["rate"],
        dwell=scalars["dwell"],
    )
