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

**The sagging cable** (docs/pulleys.md) leaves where its own tangent, (H h' + V_A e_z) /
tension_A at its A end (h' the horizontal unit vector from the exit point X towards B, V_A =
V - w L0_free), is the circle's direction of travel tau = -sin t e1 + cos t e. Given H
(`sagging_exit`, the inverse problem): the pulley's plane must then hold that tangent, so the
tangent gives the plane and the wrap at once (n = the tangent's part across the axis, made
unit; cos t = its component along e), and the fixed-point iteration X <- X(tangent of the free
span from X) converges by about r / span per step (0.005 on CoGiRo) whatever the axis: for a
vertical axis the plane stays the straight construction's (the swivel angle psi is 0 by
symmetry), for a tilted one it swivels by psi, both exactly. The forward problem of the
elastic catenary over a vertical-axis pulley (`sagging_forward`, given the length from the
anchor) is Newton on (log tension_A, t) with the analytic Jacobian of docs/pulleys.md (b).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from cablesag._core._jit import jit
from cablesag._core.cables import (
    CONVERGED,
    MODEL_ELASTIC,
    MODEL_ELASTIC_CATENARY,
    MODEL_MASSLESS,
    PARALLEL_MIN,
    elastic_catenary_dV_dH,
    elastic_catenary_forward,
    hefty_forces,
    irvine,
    model_inverse,
    model_stretches,
)
from cablesag._core.special import EPS, hypot

__all__ = [
    "ALONG_AXIS",
    "AXIS_TOL",
    "EXIT_MAX_ITER",
    "EXIT_TOL",
    "INSIDE",
    "MODEL_FAILED",
    "NOT_CONVERGED",
    "OK",
    "ON_AXIS",
    "SIMPLIFIED_CABLE",
    "VERTICAL_SPAN",
    "pose_sagging_exits",
    "pose_straight_exits",
    "pulley_exact_cable",
    "pulley_plane",
    "sagging_exit",
    "sagging_exit_dH",
    "sagging_exits",
    "sagging_exits_dH",
    "sagging_forward",
    "sagging_forward_batch",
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
#: Status: the sagging cable's exit point (or the forward problem's Newton) did not converge.
NOT_CONVERGED = 3
#: Status: the free span from the exit point is vertical (x_b = 0): no cable with H > 0 ends there.
VERTICAL_SPAN = 4
#: Status: the cable model's inverse failed on the free span (its own status says why).
MODEL_FAILED = 5
#: Status: the free span's tangent at the exit point lies along the swivel axis: no plane.
ALONG_AXIS = 6

#: Model code of the simplified analysis' own cable in `sagging_exit`: eq. 20, V = H z_b/x_b
#: + w L/2, its chord's weight w L shared by its ends, so that it leaves its A end along
#: (H h' + (V - w L) e_z) (its "L0" is the chord L).
SIMPLIFIED_CABLE = -1

#: [m] the sagging exit point has converged when an iteration moves it by at most this.
EXIT_TOL = 1e-12
#: Iterations of the sagging exit point (each one model inverse) before `NOT_CONVERGED`.
EXIT_MAX_ITER = 30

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


# --------------------------------------------------------------------------------------------
# The sagging cable over a pulley: given B and the free span's H (the inverse problem)


@jit
def _free_span(model, x_b, z_b, H, EA, w):
    """The free span's inverse: the model's (`cables.model_inverse`), or for
    `SIMPLIFIED_CABLE` eq. 20's cable with its chord's weight (L0 := the chord). Returns L0,
    V, tension_A, tension_B, iterations, status."""
    if model == SIMPLIFIED_CABLE:
        chord = hypot(x_b, z_b)
        V, tension_B = hefty_forces(x_b, z_b, H, w)
        return chord, V, hypot(H, V - w * chord), tension_B, 0, CONVERGED
    return model_inverse(model, x_b, z_b, H, EA, w)


@jit
def _failed(status, model_status, iterations):
    """`sagging_exit`'s result where it failed: the statuses, NaN values."""
    nan = math.nan
    nan3 = (nan, nan, nan)
    return status, model_status, iterations, nan3, nan3, nan, nan, nan, nan, nan, nan


@jit
def _from_exit(model, c, x, t, r, b, H, EA, w, iterations):
    """`sagging_exit`'s result for the exit point x at wrap t (centre c): the free span's
    inverse, and the length from the anchor with the arc stretched by tension_A (elastic
    models) or not."""
    d0, d1, d2 = b[0] - x[0], b[1] - x[1], b[2] - x[2]
    x_b = hypot(d0, d1)
    if not x_b > 0.0:
        return _failed(VERTICAL_SPAN, CONVERGED, iterations)
    L0f, V, tA, tB, _, mst = _free_span(model, x_b, d2, H, EA, w)
    if mst != CONVERGED:
        return _failed(MODEL_FAILED, mst, iterations)
    arc = r * t / (1.0 + tA / EA) if model_stretches(model) else r * t
    return OK, CONVERGED, iterations, c, x, t, L0f, V, tA, tB, L0f + arc


@jit
def sagging_exit(a, e, r, b, H, EA, w, model, start=math.nan):
    """Where a cable with the horizontal tension H leaves its pulley, and its length from A.

    The massless and elastic models leave along their chord: CASPR's construction
    (`straight_exit`). Every other model (and `SIMPLIFIED_CABLE`) leaves where its own
    tangent at its A end is the circle's direction of travel: the fixed point of X <- the
    exit point that the free span from X asks for (the module text), from the straight
    construction (or from the wrap ``start`` in the straight construction's plane), until X
    moves by at most `EXIT_TOL` (or 8 eps of the coordinates); the returned values are those
    of the free span from the returned X.

    Parameters
    ----------
    a : 3-tuple of float
        Anchor A, where the cable enters the pulley [m].
    e : 3-tuple of float
        Unit entry direction (the swivel axis), any direction [-].
    r : float
        Pulley radius [m], >= 0 (0: the free span starts at A).
    b : 3-tuple of float
        Attachment point B [m].
    H : float
        Horizontal tension of the free span [N], > 0.
    EA : float
        Axial stiffness [N], > 0.
    w : float
        Weight per unit unstrained length [N/m], >= 0.
    model : int
        The cable model's code (`cables.MODEL_*`), or `SIMPLIFIED_CABLE`.
    start : float, optional
        Wrap to start the iteration from [rad] (e.g. a nearby H's, within (0, 2 pi)); NaN (the
        default): the straight construction's.

    Returns
    -------
    status : int
        ``OK``; ``ON_AXIS`` or ``INSIDE`` (the straight construction that starts it failed);
        ``ALONG_AXIS`` (the free span's tangent lies along the axis), ``NOT_CONVERGED``
        (after `EXIT_MAX_ITER`), ``VERTICAL_SPAN`` or ``MODEL_FAILED``; the values are NaN
        unless ``OK``.
    model_status : int
        The model inverse's status (`cables.CONVERGED` unless ``MODEL_FAILED``).
    iterations : int
        Model inverses evaluated (0 for the straight construction's models: 1 inverse).
    c : 3-tuple of float
        Centre of the pulley [m] (A when r = 0).
    x : 3-tuple of float
        Exit point X [m] (A when r = 0).
    wrap : float
        Wrap angle t from A to X, in (0, 2 pi) [rad] (0 when r = 0).
    L0_free : float
        Unstrained length of the free span from X to B [m].
    V : float
        Vertical tension of the free span at B [N].
    tension_A, tension_B : float
        Tension at X (carried by the arc, and pulled by the winch) and at B [N].
    L0 : float
        Unstrained length from A: L0_free + r t / (1 + tension_A / EA) (elastic models) or
        L0_free + r t [m].
    """
    if r == 0.0:
        x = (a[0], a[1], a[2])
        return _from_exit(model, x, x, 0.0, r, b, H, EA, w, 0)
    if model == MODEL_MASSLESS or model == MODEL_ELASTIC:
        status, c, x, theta, _, _ = straight_exit(a, e, r, b)
        if status != OK:
            return _failed(status, CONVERGED, 0)
        return _from_exit(model, c, x, theta, r, b, H, EA, w, 0)
    status, _, e1, _, _, _, _, _, ct, st, _ = _tangent(a, e, r, b)
    if status != OK:
        return _failed(status, CONVERGED, 0)
    n0, n1, n2 = -e1[0], -e1[1], -e1[2]  # unit, from the axis towards the centre
    if start > 0.0 and start < _TWO_PI:  # (False for NaN)
        ct, st = math.cos(start), math.sin(start)
    scale = r
    for k in range(3):
        scale = max(scale, abs(a[k]), abs(b[k]))
    tol = max(EXIT_TOL, 8.0 * EPS * scale)
    for it in range(1, EXIT_MAX_ITER + 1):
        x = (
            a[0] + r * ((1.0 - ct) * n0 + st * e[0]),
            a[1] + r * ((1.0 - ct) * n1 + st * e[1]),
            a[2] + r * ((1.0 - ct) * n2 + st * e[2]),
        )
        d0, d1, d2 = b[0] - x[0], b[1] - x[1], b[2] - x[2]
        x_b = hypot(d0, d1)
        if not x_b > 0.0:
            return _failed(VERTICAL_SPAN, CONVERGED, it)
        L0f, V, tA, tB, _, mst = _free_span(model, x_b, d2, H, EA, w)
        if mst != CONVERGED:
            return _failed(MODEL_FAILED, mst, it)
        # The free span's direction at X, and the circle that has it as its tangent there.
        VA = V - w * L0f
        T = hypot(H, VA)
        k = H / (x_b * T)
        c0, c1, c2 = k * d0, k * d1, VA / T
        ce = c0 * e[0] + c1 * e[1] + c2 * e[2]
        p0, p1, p2 = c0 - ce * e[0], c1 - ce * e[1], c2 - ce * e[2]
        pn = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        if not pn > 0.0:
            return _failed(ALONG_AXIS, CONVERGED, it)
        # The branch of the plane nearest the current one (sin t < 0 past 180 degrees).
        sgn = 1.0 if p0 * n0 + p1 * n1 + p2 * n2 >= 0.0 else -1.0
        m0, m1, m2 = sgn * p0 / pn, sgn * p1 / pn, sgn * p2 / pn
        st_new, ct_new = sgn * pn, ce
        step0 = r * ((1.0 - ct_new) * m0 + st_new * e[0]) + a[0] - x[0]
        step1 = r * ((1.0 - ct_new) * m1 + st_new * e[1]) + a[1] - x[1]
        step2 = r * ((1.0 - ct_new) * m2 + st_new * e[2]) + a[2] - x[2]
        if math.sqrt(step0 * step0 + step1 * step1 + step2 * step2) <= tol:
            t = math.atan2(st, ct)
            if t < 0.0:
                t += _TWO_PI
            c = (a[0] + r * n0, a[1] + r * n1, a[2] + r * n2)
            arc = r * t / (1.0 + tA / EA) if model_stretches(model) else r * t
            return OK, CONVERGED, it, c, x, t, L0f, V, tA, tB, L0f + arc
        n0, n1, n2, ct, st = m0, m1, m2, ct_new, st_new
    return _failed(NOT_CONVERGED, CONVERGED, EXIT_MAX_ITER)


@jit
def _solve4(M, y):
    """Solve M z = y for M (4, 4), y (4,) by Gaussian elimination with partial pivoting, in
    place (y becomes z)."""
    for k in range(4):
        p = k
        for i in range(k + 1, 4):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if p != k:
            for j in range(4):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            y[k], y[p] = y[p], y[k]
        for i in range(k + 1, 4):
            f = M[i, k] / M[k, k]
            for j in range(k, 4):
                M[i, j] -= f * M[k, j]
            y[i] -= f * y[k]
    for k in range(3, -1, -1):
        acc = y[k]
        for j in range(k + 1, 4):
            acc -= M[k, j] * y[j]
        y[k] = acc / M[k, k]


@jit
def sagging_exit_dH(a, e, r, b, H, EA, w, c, x, wrap, V, L0_free):
    """Derivatives with respect to H, at fixed B, of the elastic catenary over its pulley at a
    solution of `sagging_exit` (what the exact analysis' Newton needs: the force on the
    platform is -(H h' + V e_z), h' the free span's horizontal unit vector).

    By implicit differentiation of the four equations of the solution in the unknowns
    (psi, t, V, L0_free): the free span from X(psi, t) ends at B (Irvine's x and z) and leaves
    X along the circle's direction of travel (its horizontal part along h', its slope
    V_A / H). For a vertical axis (or one in the cable's vertical plane) psi and h' do not
    move.

    Parameters
    ----------
    a, e, r, b, H, EA, w
        As in `sagging_exit` (the elastic catenary).
    c, x : 3-tuples of float
        The solution's centre and exit point [m].
    wrap, V, L0_free : float
        The solution's wrap [rad], V [N] and free length [m].

    Returns
    -------
    dV_dH : float
        dV/dH [-] with the exit point moving.
    dh_dH : 3-tuple of float
        d h'/dH [1/N].
    dexit_dH : 3-tuple of float
        d X/dH [m/N].
    dwrap_dH : float
        d t/dH [rad/N].
    """
    zero3 = (0.0, 0.0, 0.0)
    if r == 0.0:
        return elastic_catenary_dV_dH(H, V, L0_free, EA, w), zero3, zero3, 0.0
    ct, st = math.cos(wrap), math.sin(wrap)
    n = ((c[0] - a[0]) / r, (c[1] - a[1]) / r, (c[2] - a[2]) / r)
    m = (e[1] * n[2] - e[2] * n[1], e[2] * n[0] - e[0] * n[2], e[0] * n[1] - e[1] * n[0])
    tau = (st * n[0] + ct * e[0], st * n[1] + ct * e[1], st * n[2] + ct * e[2])
    d0, d1 = b[0] - x[0], b[1] - x[1]
    x_b = hypot(d0, d1)
    h0, h1 = d0 / x_b, d1 / x_b
    _, _, x_h, x_v, z_v, x_l, z_l, tA, _ = irvine(H, V, L0_free, EA, w)
    VA = V - w * L0_free
    along = tau[0] * h0 + tau[1] * h1  # tau_h . h'
    # Per unknown psi, t: dX and dtau.
    k = r * (1.0 - ct)
    dX = ((k * m[0], k * m[1], k * m[2]), (r * tau[0], r * tau[1], r * tau[2]))
    dtau = (
        (st * m[0], st * m[1], st * m[2]),
        (ct * n[0] - st * e[0], ct * n[1] - st * e[1], ct * n[2] - st * e[2]),
    )
    M = np.zeros((4, 4))
    y = np.empty(4)
    dh = np.empty((2, 2))
    for j in range(2):
        g = dX[j]
        gh = g[0] * h0 + g[1] * h1
        dh0 = -(g[0] - gh * h0) / x_b  # d h' (horizontal)
        dh1 = -(g[1] - gh * h1) / x_b
        dh[j, 0], dh[j, 1] = dh0, dh1
        q = dtau[j]
        M[0, j] = -gh
        M[1, j] = -g[2]
        M[2, j] = q[0] * h1 - q[1] * h0 + tau[0] * dh1 - tau[1] * dh0
        M[3, j] = (q[2] * H - VA * (q[0] * h0 + q[1] * h1 + tau[0] * dh0 + tau[1] * dh1)) / tA
    # Columns V (scaled by tension_A) and L0_free; rows 1, 2 the end point, 4 scaled by 1/tA.
    M[0, 2], M[0, 3] = -x_v * tA, -x_l
    M[1, 2], M[1, 3] = -z_v * tA, -z_l
    M[3, 2], M[3, 3] = -along, w * along / tA
    y[0], y[1], y[2], y[3] = x_h, x_v, 0.0, -tau[2] / tA
    _solve4(M, y)
    dpsi, dt, dV = y[0], y[1], y[2] * tA
    dexit = (
        dX[0][0] * dpsi + dX[1][0] * dt,
        dX[0][1] * dpsi + dX[1][1] * dt,
        dX[0][2] * dpsi + dX[1][2] * dt,
    )
    dhh = (dh[0, 0] * dpsi + dh[1, 0] * dt, dh[0, 1] * dpsi + dh[1, 1] * dt, 0.0)
    return dV, dhh, dexit, dt


@jit
def pulley_exact_cable(a, e, r, b, H, EA, w, start):
    """The per-cable function of the exact analysis for an elastic catenary over a swivel
    pulley: given the free span's horizontal tension H > 0 [N], where it leaves the pulley
    (`sagging_exit`, from the wrap ``start`` [rad], e.g. the previous iterate's, or NaN: the
    straight construction's) and the derivatives in H that Newton needs
    (`sagging_exit_dH`: the exit point moves with H; for a vertical axis the free span's
    horizontal direction does not, for a tilted one it does).

    Parameters
    ----------
    a, e, r, b, H, EA, w
        As in `sagging_exit`; any swivel axis.
    start : float
        Wrap to start from [rad], or NaN.

    Returns
    -------
    status : int
        `sagging_exit`'s (``OK``, else every value is NaN).
    x : 3-tuple of float
        Exit point [m].
    wrap : float
        [rad].
    x_b, z_b, L : float
        The free span from the exit point: horizontal span, height of B above the exit point
        and chord [m].
    hx, hy : float
        Its horizontal unit vector h' [-].
    L0_free : float
        [m].
    V, tension_A : float
        Vertical force at B and tension at the exit point [N].
    dV_dH : float
        dV/dH at fixed B, the exit point moving [-].
    dhx_dH, dhy_dH : float
        d h'/dH [1/N] (0 for a vertical axis).
    """
    res = sagging_exit(a, e, r, b, H, EA, w, MODEL_ELASTIC_CATENARY, start)
    if res[0] != OK:
        nan = math.nan
        return res[0], (nan, nan, nan), nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan
    c, x, t, L0f, V, tA = res[3], res[4], res[5], res[6], res[7], res[8]
    dV, dh, _, _ = sagging_exit_dH(a, e, r, b, H, EA, w, c, x, t, V, L0f)
    d0, d1, d2 = b[0] - x[0], b[1] - x[1], b[2] - x[2]
    x_b = hypot(d0, d1)
    return (OK, x, t, x_b, d2, hypot(x_b, d2), d0 / x_b, d1 / x_b, L0f, V, tA, dV, dh[0], dh[1])


@jit
def _sag_store(i, j, r, exit_points, centres, values, counts):
    """One `sagging_exit` result into the batch arrays."""
    counts[0, i, j], counts[1, i, j], counts[2, i, j] = r[2], r[0], r[1]
    for u in range(3):
        centres[i, j, u] = r[3][u]
        exit_points[i, j, u] = r[4][u]
    values[0, i, j], values[1, i, j], values[2, i, j] = r[5], r[6], r[7]
    values[3, i, j], values[4, i, j], values[5, i, j] = r[8], r[9], r[10]


@jit(parallel=True)
def sagging_exits(model, A, E, r, EA, w, B, H):
    """`sagging_exit` over a batch of poses, shared between the cores from `PARALLEL_MIN`
    cables on.

    Parameters
    ----------
    model : int
        The cable model's code, or `SIMPLIFIED_CABLE`.
    A, E : ndarray, shape (m, 3)
        Anchors [m] and unit entry directions [-].
    r, EA, w : ndarray, shape (m,)
        Radii [m], stiffness [N] and weights [N/m].
    B : ndarray, shape (n, m, 3)
        Attachment points [m].
    H : ndarray, shape (n, m)
        Horizontal tensions of the free spans [N].

    Returns
    -------
    exit_points, centres : ndarray, shape (n, m, 3) [m]
    values : ndarray, shape (6, n, m)
        Rows wrap [rad], L0_free [m], V [N], tension_A [N], tension_B [N], L0 [m].
    counts : ndarray of int64, shape (3, n, m)
        Rows iterations, status, model_status.
    """
    n, m = B.shape[0], B.shape[1]
    exit_points = np.empty((n, m, 3))
    centres = np.empty((n, m, 3))
    values = np.empty((6, n, m))
    counts = np.empty((3, n, m), dtype=np.int64)
    if n * m < PARALLEL_MIN:
        for k in range(n * m):
            i, j = k // m, k % m
            res = sagging_exit(
                (A[j, 0], A[j, 1], A[j, 2]), (E[j, 0], E[j, 1], E[j, 2]), r[j],
                (B[i, j, 0], B[i, j, 1], B[i, j, 2]), H[i, j], EA[j], w[j], model,
            )  # fmt: skip
            _sag_store(i, j, res, exit_points, centres, values, counts)
    else:
        for k in numba.prange(n * m):
            i, j = k // m, k % m
            res = sagging_exit(
                (A[j, 0], A[j, 1], A[j, 2]), (E[j, 0], E[j, 1], E[j, 2]), r[j],
                (B[i, j, 0], B[i, j, 1], B[i, j, 2]), H[i, j], EA[j], w[j], model,
            )  # fmt: skip
            _sag_store(i, j, res, exit_points, centres, values, counts)
    return exit_points, centres, values, counts


@jit
def sagging_exits_dH(A, E, r, EA, w, B, H, centres, exit_points, wrap, V, L0_free):
    """`sagging_exit_dH` over a batch (shapes as `sagging_exits`' inputs and results).

    Returns values (8, n, m): rows dV_dH [-], dh_dH (3 rows) [1/N], dexit_dH (3 rows) [m/N],
    dwrap_dH [rad/N].
    """
    n, m = B.shape[0], B.shape[1]
    out = np.empty((8, n, m))
    for i in range(n):
        for j in range(m):
            dv, dh, dx, dt = sagging_exit_dH(
                (A[j, 0], A[j, 1], A[j, 2]), (E[j, 0], E[j, 1], E[j, 2]), r[j],
                (B[i, j, 0], B[i, j, 1], B[i, j, 2]), H[i, j], EA[j], w[j],
                (centres[i, j, 0], centres[i, j, 1], centres[i, j, 2]),
                (exit_points[i, j, 0], exit_points[i, j, 1], exit_points[i, j, 2]),
                wrap[i, j], V[i, j], L0_free[i, j],
            )  # fmt: skip
            out[0, i, j] = dv
            for u in range(3):
                out[1 + u, i, j] = dh[u]
                out[4 + u, i, j] = dx[u]
            out[7, i, j] = dt
    return out


# --------------------------------------------------------------------------------------------
# One pose's exit points, for the static analyses' kernels


@jit
def pose_straight_exits(A, E, r, B, exits, wrap):
    """The straight construction for every cable of one pose: A, E (m, 3), r (m,), B (m, 3);
    writes exits (m, 3) [m] and wrap (m,) [rad]. Returns (the first cable where it failed,
    its status), or (-1, OK)."""
    bad, bad_status = -1, OK
    for j in range(A.shape[0]):
        st, _, x, th, _, _ = straight_exit(
            (A[j, 0], A[j, 1], A[j, 2]), (E[j, 0], E[j, 1], E[j, 2]), r[j],
            (B[j, 0], B[j, 1], B[j, 2]),
        )  # fmt: skip
        if st != OK and bad < 0:
            bad, bad_status = j, st
        wrap[j] = th
        for u in range(3):
            exits[j, u] = x[u]
    return bad, bad_status


@jit
def pose_sagging_exits(A, E, r, B, H, w, exits, wrap):
    """The exit points of the simplified analysis' cables (`SIMPLIFIED_CABLE`) of one pose at
    the horizontal tensions H (m,) [N]: replaces exits (m, 3) and wrap (m,). Returns (how far
    the exit points moved, largest [m]; the first cable where `sagging_exit` failed and its
    status, or -1 and OK); where it failed the exit point is kept."""
    moved = 0.0
    bad, bad_status = -1, OK
    for j in range(A.shape[0]):
        res = sagging_exit(
            (A[j, 0], A[j, 1], A[j, 2]), (E[j, 0], E[j, 1], E[j, 2]), r[j],
            (B[j, 0], B[j, 1], B[j, 2]), H[j], 1.0, w[j], SIMPLIFIED_CABLE,
        )  # fmt: skip
        if res[0] != OK:
            if bad < 0:
                bad, bad_status = j, res[0]
            continue
        x = res[4]
        d0, d1, d2 = x[0] - exits[j, 0], x[1] - exits[j, 1], x[2] - exits[j, 2]
        moved = max(moved, math.sqrt(d0 * d0 + d1 * d1 + d2 * d2))
        wrap[j] = res[5]
        for u in range(3):
            exits[j, u] = x[u]
    return moved, bad, bad_status


# --------------------------------------------------------------------------------------------
# The forward problem: the elastic catenary over a vertical-axis pulley, given L0 from A


@jit
def _forward_state(x_B, z_B, sigma, r, L0, EA, w, T, t):
    """The state of unknowns (tension_A, t) of `sagging_forward`: (s_x, H, V, V_A, L0_free,
    eps, residual (2), Jacobian of the residual in (tension_A, t) (2 x 2), dH, dV (d/dT,
    d/dt))."""
    ct, st = math.cos(t), math.sin(t)
    s_x = 1.0 if st >= 0.0 else -1.0
    H = s_x * T * st
    VA = sigma * T * ct
    eps = 1.0 + T / EA
    L0f = L0 - r * t / eps
    V = VA + w * L0f
    x, z, x_h, x_v, z_v, x_l, z_l, _, _ = irvine(H, V, L0f, EA, w)
    e1 = r * (1.0 - ct) + s_x * x - x_B
    e2 = sigma * r * st + z - z_B
    dh_dT, dh_dt = s_x * st, s_x * T * ct
    dl_dT, dl_dt = r * t / (EA * eps * eps), -r / eps
    dv_dT = sigma * ct + w * dl_dT
    dv_dt = -sigma * T * st + w * dl_dt
    j11 = s_x * (x_h * dh_dT + x_v * dv_dT + x_l * dl_dT)
    j12 = s_x * (x_h * dh_dt + x_v * dv_dt + x_l * dl_dt) + r * st
    j21 = x_v * dh_dT + z_v * dv_dT + z_l * dl_dT
    j22 = x_v * dh_dt + z_v * dv_dt + z_l * dl_dt + sigma * r * ct
    return H, V, L0f, e1, e2, j11, j12, j21, j22, dh_dT, dh_dt, dv_dT, dv_dt


@jit
def sagging_forward(x_B, z_B, sigma, r, L0, EA, w, T0, t0, tol, max_iter):
    """The elastic catenary of unstrained length L0 from the anchor over a vertical-axis
    pulley to B, and its stiffness with the pulley's terms (docs/pulleys.md (b)).

    In the pulley's plane (the vertical plane through A and B, origin A, x horizontal towards
    B): unknowns u = (tension_A, t) give H = s_x tension_A sin t, V_A = sigma tension_A cos t
    (tangency), L0_free = L0 - r t / (1 + tension_A / EA) and V = V_A + w L0_free; Irvine's
    end point of the free span from X(t) = (r (1 - cos t), sigma r sin t) must be B. Newton on
    (log tension_A, t) with the analytic Jacobian and a trust region (|d log tension_A| <= 1,
    |dt| <= 0.5 rad), from (T0, t0) where T0 > 0 and both are finite (once replaced by the own
    start if a step is damped or does not at most halve the previous one), else from the
    straight wrap and the tension of the free span from the straight exit point with
    L0 - r t0. It stops when the step is below ``tol`` (relative in tension_A, in rad for t)
    or the end point is at rounding. The stiffness by implicit differentiation: du/dB = J^-1.

    Parameters
    ----------
    x_B : float
        Horizontal distance of B from the swivel axis [m], > 0.
    z_B : float
        Height of B above the anchor [m].
    sigma : float
        +1: the cable enters travelling upward (e = e_z); -1: downward.
    r : float
        Radius [m], >= 0 (0: the point model's elastic-catenary forward).
    L0 : float
        Unstrained length from the anchor [m], > 0.
    EA, w : float
        Stiffness [N] and weight per unit length [N/m], > 0.
    T0, t0 : float
        Start (tension_A [N], wrap [rad]), e.g. the last solution; T0 <= 0 or NaN: the own.
    tol : float
        Newton step at which to stop (1e-10: the error left is about its square).
    max_iter : int
        Iteration limit.

    Returns
    -------
    status : int
        ``OK``, ``ON_AXIS`` or ``INSIDE`` (no straight start), ``NOT_CONVERGED``.
    iterations : int
    t : float
        Wrap [rad].
    H, V, tension_A : float
        Forces of the free span at B and the tension at the exit point [N].
    L0_free : float
        [m].
    dH_dx, dH_dz, dV_dx, dV_dz : float
        d(H, V)/d(x_B, z_B) at fixed L0, the exit point moving [N/m].
    dt_dx, dt_dz : float
        d t/d(x_B, z_B) [rad/m].
    """
    nan = math.nan
    if r == 0.0:
        H, V, kx, kxz, kvx, kz, it, st = elastic_catenary_forward(
            x_B, z_B, L0, EA, w, 0.0, 0.0, tol, max_iter
        )
        status = OK if st == CONVERGED else NOT_CONVERGED
        return status, it, 0.0, H, V, hypot(H, V - w * L0), L0, kx, kxz, kvx, kz, 0.0, 0.0
    origin = (0.0, 0.0, 0.0)
    status, _, x0, th, _, _ = straight_exit(origin, (0.0, 0.0, sigma), r, (x_B, 0.0, z_B))
    if status != OK:
        return status, 0, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan
    warm = T0 > 0.0 and math.isfinite(T0) and math.isfinite(t0)
    own_T = 0.0
    xb0, zb0, l0f = abs(x_B - x0[0]), z_B - x0[2], L0 - r * th
    if xb0 > 0.0 and l0f > 0.0:
        H0, V0, _, _, _, _, _, _ = elastic_catenary_forward(
            xb0, zb0, l0f, EA, w, 0.0, 0.0, tol, max_iter
        )
        own_T = hypot(H0, V0 - w * l0f)
    if not own_T > 0.0:
        own_T = max(w * L0, 1e-3 * EA * 1e-9)
    T, t = (T0, t0) if warm else (own_T, th)
    bound = 8.0 * EPS * (abs(x_B) + abs(z_B) + L0)
    last = math.inf
    done = False
    it = 0
    for _ in range(max_iter):
        it += 1
        _, _, _, e1, e2, j11, j12, j21, j22, _, _, _, _ = _forward_state(
            x_B, z_B, sigma, r, L0, EA, w, T, t
        )
        if abs(e1) <= bound and abs(e2) <= bound:
            done = True
            break
        det = j11 * j22 - j12 * j21
        dT = -(j22 * e1 - j12 * e2) / det
        dt = -(j11 * e2 - j21 * e1) / det
        du = dT / T
        step = max(abs(du), abs(dt))
        damp = 1.0 / max(abs(du), 2.0 * abs(dt), 1.0)
        good = math.isfinite(du) and math.isfinite(dt)
        if warm and (not good or damp < 1.0 or not step <= 0.5 * last):
            T, t, warm, last = own_T, th, False, math.inf  # back to the own start, once
            continue
        if not good:
            break
        last = step
        T *= math.exp(damp * du)
        t += damp * dt
        if step <= tol:
            done = True
            break
    H, V, L0f, _, _, j11, j12, j21, j22, dh_dT, dh_dt, dv_dT, dv_dt = _forward_state(
        x_B, z_B, sigma, r, L0, EA, w, T, t
    )
    det = j11 * j22 - j12 * j21
    # J^-1 = [j22, -j12; -j21, j11] / det: rows d(T, t)/d(x_B, z_B)
    i11, i12, i21, i22 = j22 / det, -j12 / det, -j21 / det, j11 / det
    return (
        OK if done else NOT_CONVERGED,
        it,
        t,
        H,
        V,
        T,
        L0f,
        dh_dT * i11 + dh_dt * i21,
        dh_dT * i12 + dh_dt * i22,
        dv_dT * i11 + dv_dt * i21,
        dv_dT * i12 + dv_dt * i22,
        i21,
        i22,
    )


@jit
def _forward_store(i, res, values, counts):
    """One `sagging_forward` result into the batch arrays."""
    counts[0, i], counts[1, i] = res[1], res[0]
    values[0, i], values[1, i], values[2, i], values[3, i] = res[2], res[3], res[4], res[5]
    values[4, i], values[5, i], values[6, i], values[7, i] = res[6], res[7], res[8], res[9]
    values[8, i], values[9, i], values[10, i] = res[10], res[11], res[12]


@jit(parallel=True)
def sagging_forward_batch(x_B, z_B, sigma, r, L0, EA, w, T0, t0, tol, max_iter):
    """`sagging_forward` on arrays (n,) (T0, t0 (n,) or of length 0: the own start).

    Returns values (11, n), rows t, H, V, tension_A, L0_free, dH_dx, dH_dz, dV_dx, dV_dz,
    dt_dx, dt_dz; counts (2, n) int64, rows iterations, status.
    """
    n = x_B.size
    values = np.empty((11, n))
    counts = np.empty((2, n), dtype=np.int64)
    given = T0.size == n
    if n < PARALLEL_MIN:
        for i in range(n):
            t_, s_ = (T0[i], t0[i]) if given else (0.0, 0.0)
            res = sagging_forward(
                x_B[i], z_B[i], sigma[i], r[i], L0[i], EA[i], w[i], t_, s_, tol, max_iter
            )
            _forward_store(i, res, values, counts)
    else:
        for i in numba.prange(n):
            t_, s_ = (T0[i], t0[i]) if given else (0.0, 0.0)
            res = sagging_forward(
                x_B[i], z_B[i], sigma[i], r[i], L0[i], EA[i], w[i], t_, s_, tol, max_iter
            )
            _forward_store(i, res, values, counts)
    return values, counts
