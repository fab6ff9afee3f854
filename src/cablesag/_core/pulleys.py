"""The cable over a swivel pulley: the pulley's plane, and the straight cable's exit point.

A cable enters its pulley at the anchor A (fixed in the world) travelling along the unit
vector e (the swivel axis is the line through A along e). The pulley of radius r lies in the
plane of that line and the attachment point B, its centre C a radius away from A,
perpendicular to e, on B's side. In that plane, with origin C,

    e1 = (A - C) / r      (from the centre to the entry point)
    e2 = e                (the direction of travel at A)

a point of the circle is C + r (cos t e1 + sin t e2): t = 0 at A, and the cable wraps with
increasing t. A straight cable leaves at the wrap angle t = theta where the circle's tangent
(-sin t, cos t) points at B. With (b1, b2) the coordinates of B - C in (e1, e2),
D = |B - C| and s = sqrt(D^2 - r^2) the free chord,

    cos(theta) = (r b1 + s b2) / D^2,   sin(theta) = (r b2 - s b1) / D^2,   theta in (0, 2 pi)

so that wraps beyond 180 degrees (a cable entering from below, over the top and back down on
the entry side of the centre) come out directly. The derivatives with respect to B, for
Newton solvers, with p the distance of B from the swivel axis, t the unit vector from the exit
point X towards B and e3 the unit normal of the plane:

    d theta / d B = [-(b2 + r b1 / s) e1 + (b1 - r b2 / s) e2] / D^2
    d X / d B     = r t (d theta / d B)^T + r (1 - cos theta) / p  e3 e3^T

(the first term: X slides along the circle; the second: the plane swivels about the axis).

The scalar kernels take A, e and B as 3-tuples of floats (1-d arrays of 3 work too, but a row
of an array passed per call is a new array object, which costs about as much as the
arithmetic) and return tuples; the batch kernels loop over them. Callers have checked their
inputs: e is a unit vector, r >= 0, everything finite. A radius of 0 is no pulley: the cable
leaves from A.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from cablesag._core._jit import jit

__all__ = [
    "AXIS_TOL",
    "INSIDE",
    "OK",
    "ON_AXIS",
    "pulley_plane",
    "straight_exit",
    "straight_exit_derivatives",
    "straight_exits",
    "straight_exits_serial",
]

#: Status: the construction succeeded.
OK = 0
#: Status: B lies on the swivel axis (within ``AXIS_TOL``): the pulley's plane is undefined.
ON_AXIS = 1
#: Status: B lies inside the pulley's circle or on it: no line from B is tangent to it.
INSIDE = 2

#: B counts as on the swivel axis when its distance from the axis is at most this fraction of
#: |B - A|: the plane's direction is then known only to about eps / AXIS_TOL rad (the exit
#: point to 2 r eps / AXIS_TOL).
AXIS_TOL = 1e-9

_TWO_PI = 2.0 * math.pi


@jit
def pulley_plane(a, e, r, b):
    """The plane and circle of a pulley for the attachment point B.

    Parameters
    ----------
    a : 3-tuple of float
        Anchor A, the fixed entry point [m].
    e : 3-tuple of float
        Unit entry direction (the swivel axis) [-].
    r : float
        Pulley radius [m], > 0.
    b : 3-tuple of float
        Attachment point B [m].

    Returns
    -------
    status : int
        ``OK`` or ``ON_AXIS``.
    c : 3-tuple of float
        Centre C of the pulley [m].
    e1 : 3-tuple of float
        Unit vector from C to A [-] (with e, the plane's axes; e1 x e is its normal).
    b1, b2 : float
        Coordinates of B - C along e1 and e [m].
    p : float
        Distance of B from the swivel axis [m].
    """
    d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    along = d0 * e[0] + d1 * e[1] + d2 * e[2]
    q0, q1, q2 = d0 - along * e[0], d1 - along * e[1], d2 - along * e[2]
    p = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
    if not p > AXIS_TOL * math.sqrt(d0 * d0 + d1 * d1 + d2 * d2):
        nan = math.nan
        return ON_AXIS, (nan, nan, nan), (nan, nan, nan), nan, along, p
    n0, n1, n2 = q0 / p, q1 / p, q2 / p  # unit, from the axis towards B
    c = (a[0] + r * n0, a[1] + r * n1, a[2] + r * n2)
    return OK, c, (-n0, -n1, -n2), r - p, along, p


@jit
def _tangent(a, e, r, b):
    """The plane and the tangent point of a straight cable, r > 0: (status, c, e1, b1, b2,
    p, s, D2, cos_t, sin_t, theta), the values NaN where the status is not ``OK``."""
    status, c, e1, b1, b2, p = pulley_plane(a, e, r, b)
    nan = math.nan
    if status != OK:
        return status, c, e1, b1, b2, p, nan, nan, nan, nan, nan
    s2 = b2 * b2 + p * (p - 2.0 * r)  # D^2 - r^2 without cancellation near the circle
    if not s2 > 0.0:
        return INSIDE, c, e1, b1, b2, p, nan, nan, nan, nan, nan
    s = math.sqrt(s2)
    D2 = b1 * b1 + b2 * b2
    cos_t = (r * b1 + s * b2) / D2
    sin_t = (r * b2 - s * b1) / D2
    theta = math.atan2(r * b2 - s * b1, r * b1 + s * b2)
    if theta < 0.0:
        theta += _TWO_PI
    return OK, c, e1, b1, b2, p, s, D2, cos_t, sin_t, theta


@jit
def _on_circle(c, e1, e, r, cos_t, sin_t):
    """The point C + r (cos t e1 + sin t e) of the circle [m]."""
    return (
        c[0] + r * (cos_t * e1[0] + sin_t * e[0]),
        c[1] + r * (cos_t * e1[1] + sin_t * e[1]),
        c[2] + r * (cos_t * e1[2] + sin_t * e[2]),
    )


@jit
def straight_exit(a, e, r, b):
    """Exit point, wrap angle and free chord of a straight cable (CASPR's construction).

    Parameters
    ----------
    a, e, r, b
        As in `pulley_plane`; ``r >= 0`` (0: no pulley).

    Returns
    -------
    status : int
        ``OK``, ``ON_AXIS`` or ``INSIDE`` (then the values are NaN).
    c : 3-tuple of float
        Centre of the pulley [m] (A when r = 0).
    x : 3-tuple of float
        Exit point X, where the cable leaves the pulley [m].
    wrap : float
        Wrap angle theta, in (0, 2 pi) [rad] (0 when r = 0).
    arc : float
        Length of cable on the pulley, r theta [m].
    chord : float
        Free chord |B - X| [m].
    """
    if r == 0.0:
        d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        x = (a[0], a[1], a[2])
        return OK, x, x, 0.0, 0.0, math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    status, c, e1, _, _, _, s, _, cos_t, sin_t, theta = _tangent(a, e, r, b)
    if status != OK:
        nan = math.nan
        return status, c, (nan, nan, nan), nan, nan, nan
    return OK, c, _on_circle(c, e1, e, r, cos_t, sin_t), theta, r * theta, s


@jit
def straight_exit_derivatives(a, e, r, b):
    """`straight_exit` and the derivatives of its exit point and wrap angle with respect to B.

    Parameters
    ----------
    a, e, r, b
        As in `pulley_plane`; ``r >= 0`` (0: no pulley).

    Returns
    -------
    status, c, x, wrap, arc, chord
        As in `straight_exit`.
    dx_db : 3-tuple of 3-tuples of float
        d X / d B, rows the components of X [-] (zero when r = 0).
    dwrap_db : 3-tuple of float
        d theta / d B [rad/m].
    """
    if r == 0.0:
        zero3 = (0.0, 0.0, 0.0)
        status, c, x, theta, arc, chord = straight_exit(a, e, r, b)
        return status, c, x, theta, arc, chord, (zero3, zero3, zero3), zero3
    status, c, e1, b1, b2, p, s, D2, cos_t, sin_t, theta = _tangent(a, e, r, b)
    if status != OK:
        nan = math.nan
        nan3 = (nan, nan, nan)
        return status, c, nan3, nan, nan, nan, (nan3, nan3, nan3), nan3
    x = _on_circle(c, e1, e, r, cos_t, sin_t)
    # t: unit tangent from X towards B; e3 = e1 x e, the plane's normal.
    t = (
        -sin_t * e1[0] + cos_t * e[0],
        -sin_t * e1[1] + cos_t * e[1],
        -sin_t * e1[2] + cos_t * e[2],
    )
    e3 = (
        e1[1] * e[2] - e1[2] * e[1],
        e1[2] * e[0] - e1[0] * e[2],
        e1[0] * e[1] - e1[1] * e[0],
    )
    g1 = -(b2 + r * b1 / s) / D2
    g2 = (b1 - r * b2 / s) / D2
    dw = (g1 * e1[0] + g2 * e[0], g1 * e1[1] + g2 * e[1], g1 * e1[2] + g2 * e[2])
    k = r * (1.0 - cos_t) / p
    dx = (
        (
            r * t[0] * dw[0] + k * e3[0] * e3[0],
            r * t[0] * dw[1] + k * e3[0] * e3[1],
            r * t[0] * dw[2] + k * e3[0] * e3[2],
        ),
        (
            r * t[1] * dw[0] + k * e3[1] * e3[0],
            r * t[1] * dw[1] + k * e3[1] * e3[1],
            r * t[1] * dw[2] + k * e3[1] * e3[2],
        ),
        (
            r * t[2] * dw[0] + k * e3[2] * e3[0],
            r * t[2] * dw[1] + k * e3[2] * e3[1],
            r * t[2] * dw[2] + k * e3[2] * e3[2],
        ),
    )
    return OK, c, x, theta, r * theta, s, dx, dw


@jit
def _pose(
    A, E, r, B, i, derivatives, status, centre, exit_point, wrap, arc, chord, dx_db, dwrap_db
):
    """Every cable of pose i of a batch, written into the result arrays (one call per pose:
    the arrays are passed once for its m cables)."""
    for j in range(B.shape[1]):
        # Tuples, not rows: a row of an array is a new array object in every call.
        a = (A[j, 0], A[j, 1], A[j, 2])
        e = (E[j, 0], E[j, 1], E[j, 2])
        b = (B[i, j, 0], B[i, j, 1], B[i, j, 2])
        if derivatives:
            st, c, x, th, ar, ch, dx, dw = straight_exit_derivatives(a, e, r[j], b)
            for u in range(3):
                dwrap_db[i, j, u] = dw[u]
                for v in range(3):
                    dx_db[i, j, u, v] = dx[u][v]
        else:
            st, c, x, th, ar, ch = straight_exit(a, e, r[j], b)
        status[i, j] = st
        wrap[i, j] = th
        arc[i, j] = ar
        chord[i, j] = ch
        for u in range(3):
            centre[i, j, u] = c[u]
            exit_point[i, j, u] = x[u]


@jit
def _allocate(n, m, derivatives):
    """The result arrays of a batch of n poses of m cables."""
    nd = n if derivatives else 0
    return (
        np.empty((n, m), np.int64),
        np.empty((n, m, 3)),
        np.empty((n, m, 3)),
        np.empty((n, m)),
        np.empty((n, m)),
        np.empty((n, m)),
        np.empty((nd, m, 3, 3)),
        np.empty((nd, m, 3)),
    )


@jit(parallel=True)
def straight_exits(A, E, r, B, derivatives):
    """`straight_exit` (or `straight_exit_derivatives`) over a batch of poses, shared between
    the cores.

    Parameters
    ----------
    A : ndarray, shape (m, 3)
        Anchors [m].
    E : ndarray, shape (m, 3)
        Unit entry directions [-].
    r : ndarray, shape (m,)
        Pulley radii [m], >= 0.
    B : ndarray, shape (n, m, 3)
        Attachment points of n poses [m].
    derivatives : bool
        Also compute d X / d B and d theta / d B.

    Returns
    -------
    status : ndarray of int64, shape (n, m)
    centre, exit_point : ndarray, shape (n, m, 3) [m]
    wrap : ndarray, shape (n, m) [rad]
    arc, chord : ndarray, shape (n, m) [m]
    dx_db : ndarray, shape (n, m, 3, 3), or (0, m, 3, 3) without derivatives [-]
    dwrap_db : ndarray, shape (n, m, 3), or (0, m, 3) without derivatives [rad/m]
    """
    status, centre, exit_point, wrap, arc, chord, dx_db, dwrap_db = _allocate(
        B.shape[0], B.shape[1], derivatives
    )
    for i in numba.prange(B.shape[0]):
        _pose(
            A,
            E,
            r,
            B,
            i,
            derivatives,
            status,
            centre,
            exit_point,
            wrap,
            arc,
            chord,
            dx_db,
            dwrap_db,
        )
    return status, centre, exit_point, wrap, arc, chord, dx_db, dwrap_db


@jit
def straight_exits_serial(A, E, r, B, derivatives):
    """`straight_exits` on one core (small batches, where starting threads costs more)."""
    status, centre, exit_point, wrap, arc, chord, dx_db, dwrap_db = _allocate(
        B.shape[0], B.shape[1], derivatives
    )
    for i in range(B.shape[0]):
        _pose(
            A,
            E,
            r,
            B,
            i,
            derivatives,
            status,
            centre,
            exit_point,
            wrap,
            arc,
            chord,
            dx_db,
            dwrap_db,
        )
    return status, centre, exit_point, wrap, arc, chord, dx_db, dwrap_db
