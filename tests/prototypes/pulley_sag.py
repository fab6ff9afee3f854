"""Prototype: a sagging elastic catenary over a swivel pulley with a vertical axis.

The equations of ``docs/pulleys.md``, sections (a) and (b), solved with cablesag's public
cable model (``cablesag.cables.model("elastic-catenary")`` and ``cablesag.cables.irvine``) and
scipy, one cable at a time, in the pulley's plane: the vertical plane through the anchor A and
B, origin A, x horizontal towards B, z up. The pulley of radius r is entered at A along
sigma e_z (sigma = +1: the cable travels upward into it, as on CoGiRo); its centre is (r, 0)
and the point at wrap angle t is

    P(t) = (r (1 - cos t), sigma r sin t),   direction of travel (sin t, sigma cos t).

The free span runs from P(t) to B = (x_B, z_B): span x_b = |x_B - r (1 - cos t)| along
s_x = sign(x_B - r (1 - cos t)) times the plane's x, height z_b = z_B - sigma r sin t. It
leaves the pulley along its own tangent at its A end, (s_x H, V_A) / tension_A with
V_A = V - w L0_free, which must be the circle's direction of travel:

    s_x H = tension_A sin t,   V_A = sigma tension_A cos t.

The unstrained length from the anchor is L0 = L0_free + r t / (1 + tension_A / EA) (the
frictionless pulley's arc carries the tension at the exit point, its own weight neglected).

Run ``python tests/prototypes/pulley_sag.py`` for the per-pose table of the paper's Table I
poses on cogiro-pulleys quoted in ``docs/pulleys.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, least_squares, root

from cablesag import cables
from cablesag._core import pulleys as kernels

EC = cables.model("elastic-catenary")


@dataclass(frozen=True)
class PlaneCable:
    """A cable over a pulley with a vertical axis, in the pulley's plane.

    ``x_B`` > 0 horizontal distance of B from the swivel axis [m], ``z_B`` height of B above the
    anchor [m], ``r`` radius [m], ``sigma`` +1 (entering upward) or -1, ``EA`` [N], ``w`` [N/m].
    """

    x_B: float
    z_B: float
    r: float
    sigma: float
    EA: float
    w: float

    def exit_point(self, t: float) -> tuple[float, float]:
        """P(t) in the plane [m]."""
        return self.r * (1.0 - math.cos(t)), self.sigma * self.r * math.sin(t)

    def span(self, t: float) -> tuple[float, float, float]:
        """(x_b, s_x, z_b) of the free span from P(t)."""
        x, z = self.exit_point(t)
        dx = self.x_B - x
        return abs(dx), (1.0 if dx >= 0.0 else -1.0), self.z_B - z

    def straight_wrap(self) -> float:
        """The straight construction's wrap angle (the compiled kernel), the start of both
        problems."""
        out = kernels.straight_exit(
            (0.0, 0.0, 0.0), (0.0, 0.0, self.sigma), self.r, (self.x_B, 0.0, self.z_B)
        )
        assert out[0] == kernels.OK
        return float(out[3])


@dataclass(frozen=True)
class SagExit:
    """Where the sagging cable leaves the pulley, and its free span."""

    t: float  # wrap angle [rad]
    H: float  # [N]
    V: float  # vertical tension at B [N]
    V_A: float  # vertical tension at the exit point, along the cable [N]
    tension_A: float  # tension at the exit point, carried by the arc [N]
    L0_free: float  # unstrained length of the free span [m]
    L0: float  # unstrained length from the anchor [m]
    iterations: int  # fixed-point iterations (inverse) or function evaluations (forward)


def _wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def inverse(p: PlaneCable, H: float) -> SagExit:
    """Problem (a): given B and the free span's H, the exit angle and the length from A.

    One unknown, the wrap t: the free span from P(t) with this H (the model's inverse) leaves
    at the angle phi(t) = atan2(s_x H, sigma V_A(t)); solve t = phi(t) by ``brentq`` around the
    straight wrap. The fixed-point iteration t <- phi(t) from the straight wrap is counted too
    (it is the method proposed for the compiled core).
    """

    def phi(t: float) -> float:
        x_b, s_x, z_b = p.span(t)
        inv = EC.inverse(x_b, z_b, H, EA=p.EA, w=p.w)
        return math.atan2(s_x * H, p.sigma * float(inv.V - p.w * inv.L0)) % (2.0 * math.pi)

    t0 = p.straight_wrap()
    t, iterations = t0, 0
    while iterations < 100:
        new = phi(t)
        iterations += 1
        step, t = abs(_wrap_pi(new - t)), new
        if step < 1e-14:
            break
    lo, hi = max(t0 - 0.3, 1e-9), min(t0 + 0.3, 2.0 * math.pi - 1e-9)
    t = brentq(lambda u: _wrap_pi(u - phi(u)), lo, hi, xtol=1e-15, rtol=1e-15)
    x_b, _, z_b = p.span(t)
    inv = EC.inverse(x_b, z_b, H, EA=p.EA, w=p.w)
    L0_free, V = float(inv.L0), float(inv.V)
    tension_A = float(inv.tension_A)
    return SagExit(
        t=t,
        H=H,
        V=V,
        V_A=V - p.w * L0_free,
        tension_A=tension_A,
        L0_free=L0_free,
        L0=L0_free + p.r * t / (1.0 + tension_A / p.EA),
        iterations=iterations,
    )


def _state(p: PlaneCable, L0: float, tension_A: float, t: float):
    """Forces, free length and the free span's end point for the unknowns (tension_A, t)."""
    s_x = 1.0 if math.sin(t) >= 0.0 else -1.0
    H = s_x * tension_A * math.sin(t)
    V_A = p.sigma * tension_A * math.cos(t)
    L0_free = L0 - p.r * t / (1.0 + tension_A / p.EA)
    V = V_A + p.w * L0_free
    ev = cables.irvine(H, V, L0_free, p.EA, p.w)
    return s_x, H, V, V_A, L0_free, ev


def _residual(p: PlaneCable, L0: float, u) -> np.ndarray:
    tension_A, t = u
    s_x, _, _, _, _, ev = _state(p, L0, tension_A, t)
    x, z = p.exit_point(t)
    return np.array([x + s_x * float(ev.x) - p.x_B, z + float(ev.z) - p.z_B])


def forward(p: PlaneCable, L0: float) -> SagExit:
    """Problem (b): given B and L0 from the anchor, the exit angle and the free span's forces.

    Unknowns (tension_A, t): they give H, V_A (tangency), L0_free (the length) and V, and
    Irvine's equations give the free span's end explicitly; two equations say it is B. Start:
    the straight wrap, and the tension of the free span from the straight exit point with
    L0 - r t0 (the model's forward).
    """
    t0 = p.straight_wrap()
    x_b, _, z_b = p.span(t0)
    f = EC.forward(x_b, z_b, L0 - p.r * t0, EA=p.EA, w=p.w)
    start = np.array([float(f.tension_A), t0])
    sol = root(lambda u: _residual(p, L0, u), start, method="hybr", options={"xtol": 1e-15})
    tension_A, t = sol.x
    _, H, V, V_A, L0_free, _ = _state(p, L0, tension_A, t)
    assert np.abs(_residual(p, L0, sol.x)).max() < 1e-11, sol.message
    return SagExit(
        t=float(t),
        H=H,
        V=V,
        V_A=V_A,
        tension_A=float(tension_A),
        L0_free=L0_free,
        L0=L0,
        iterations=int(sol.nfev),
    )


def stiffness(p: PlaneCable, sol: SagExit) -> np.ndarray:
    """d(H, V)/d(x_B, z_B) at fixed L0 with the pulley terms, by implicit differentiation.

    With u = (tension_A, t) and E(u) = P(t) + (s_x x, z)(H, V, L0_free) - B = 0: dE/dB = -I, so
    du/dB = J^-1 with J = dE/du, and d(H, V)/dB = (d(H, V)/du) J^-1.
    """
    T, t, r, EA, w, sigma = sol.tension_A, sol.t, p.r, p.EA, p.w, p.sigma
    s_x = 1.0 if math.sin(t) >= 0.0 else -1.0
    ev = cables.irvine(sol.H, sol.V, sol.L0_free, EA, w)
    # d(H, V, L0_free)/d(tension_A, t)
    dL = np.array([r * t / (EA * (1.0 + T / EA) ** 2), -r / (1.0 + T / EA)])
    dH = np.array([s_x * math.sin(t), s_x * T * math.cos(t)])
    dV = np.array([sigma * math.cos(t), -sigma * T * math.sin(t)]) + w * dL
    compliance = np.array(
        [
            [float(ev.dx_dH), float(ev.dx_dV), float(ev.dx_dL0)],
            [float(ev.dx_dV), float(ev.dz_dV), float(ev.dz_dL0)],
        ]
    )
    end = compliance @ np.stack([dH, dV, dL])  # d(x, z of the free span)/du
    J = np.diag([s_x, 1.0]) @ end
    J[0, 1] += r * math.sin(t)  # dP/dt
    J[1, 1] += sigma * r * math.cos(t)
    return np.stack([dH, dV]) @ np.linalg.inv(J)


def stiffness_fd(p: PlaneCable, L0: float, h: float = 1e-6) -> np.ndarray:
    """d(H, V)/d(x_B, z_B) by central differences of `forward`."""
    out = np.empty((2, 2))
    for k, field in enumerate(("x_B", "z_B")):
        plus = forward(_moved(p, field, h), L0)
        minus = forward(_moved(p, field, -h), L0)
        out[:, k] = [(plus.H - minus.H) / (2 * h), (plus.V - minus.V) / (2 * h)]
    return out


def _moved(p: PlaneCable, field: str, h: float) -> PlaneCable:
    values = dict(p.__dict__)
    values[field] += h
    return PlaneCable(**values)


# ----------------------------------------------------------------------------------------------
# A tilted swivel axis (docs/pulleys.md, section c)


@dataclass(frozen=True)
class TiltedExit:
    """The sagging cable over a pulley with any swivel axis, in the world frame."""

    psi: float  # swivel of the pulley's plane away from the plane of the axis and B [rad]
    t: float  # wrap angle [rad]
    exit_point: np.ndarray  # (3,) [m]
    centre: np.ndarray  # (3,) [m]
    tangent: np.ndarray  # (3,) the circle's direction of travel at the exit point
    leaving: np.ndarray  # (3,) the catenary's direction at its A end
    L0_free: float  # [m]
    V: float  # [N]
    tension_A: float  # [N]


def tilted_inverse(A, e, r: float, B, H: float, EA: float, w: float) -> TiltedExit:
    """Problem (c) for a given H: the swivel angle psi and the wrap t together.

    The plane of the pulley turns about the axis by psi from the straight construction's
    plane (which holds B); at wrap t the circle's direction of travel must be the direction in
    which the catenary from the exit point to B (in the vertical plane through them) leaves
    it. Two unknowns, solved by ``least_squares`` on the cross product of the two directions
    (zero iff they are parallel), from the straight construction (psi = 0).
    """
    A, e, B = (np.asarray(v, dtype=float) for v in (A, e, B))
    d = B - A
    n0 = d - (d @ e) * e
    n0 /= np.linalg.norm(n0)
    m0 = np.cross(e, n0)

    def state(u):
        psi, t = u
        n = math.cos(psi) * n0 + math.sin(psi) * m0
        C = A + r * n
        X = C + r * (-math.cos(t) * n + math.sin(t) * e)
        tangent = math.sin(t) * n + math.cos(t) * e
        span = B - X
        x_b = math.hypot(span[0], span[1])
        h = np.array([span[0], span[1], 0.0]) / x_b
        inv = EC.inverse(x_b, span[2], H, EA=EA, w=w)
        V_A = float(inv.V - w * inv.L0)
        leaving = (H * h + V_A * np.array([0.0, 0.0, 1.0])) / float(inv.tension_A)
        return C, X, tangent, leaving, inv

    t0 = float(kernels.straight_exit(tuple(A), tuple(e), r, tuple(B))[3])
    sol = least_squares(
        lambda u: np.cross(state(u)[2], state(u)[3]),
        [0.0, t0],
        method="lm",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
    )
    C, X, tangent, leaving, inv = state(sol.x)
    return TiltedExit(
        psi=float(sol.x[0]),
        t=float(sol.x[1]),
        exit_point=X,
        centre=C,
        tangent=tangent,
        leaving=leaving,
        L0_free=float(inv.L0),
        V=float(inv.V),
        tension_A=float(inv.tension_A),
    )


# ----------------------------------------------------------------------------------------------
# The paper's Table I poses on cogiro-pulleys


@dataclass(frozen=True)
class CableRow:
    """One cable at one pose: the sagging exit against the straight one and the point model."""

    pose: int
    cable: int
    H: float  # the exact point-model analysis' H [N]
    wrap_straight: float  # [rad]
    wrap_sag: float  # [rad]
    exit_shift: float  # |sagging exit point - straight exit point| [m]
    exit_from_anchor: float  # |sagging exit point - anchor| [m]
    dL0_point: float  # L0 over the pulley - L0 of the point model, same H [m]
    dL0_straight_exit: float  # L0 from the straight exit point - L0 of the sagging exit [m]
    L0: float  # from the anchor [m]
    plane: PlaneCable
    sol: SagExit


def table_i_rows() -> list[CableRow]:
    """Problem (a) at the 12 poses of Table I (210 kg, orientation 0) with the H of the
    point model's exact analysis."""
    import cablesag
    from cablesag import geometry
    from references.paper import TABLE_I_COM, TABLE_I_MASS

    robot = cablesag.load_robot("cogiro-pulleys")
    point = robot.without_pulleys()
    ik = cablesag.inverse_kinematics(
        point, com=TABLE_I_COM, mass=TABLE_I_MASS, model="elastic-catenary", analysis="exact"
    )
    g = geometry.cable_geometry(point, geometry.position_from_com(point, TABLE_I_COM, np.zeros(3)))
    rows = []
    for n in range(len(TABLE_I_COM)):
        for i in range(robot.m):
            p = PlaneCable(
                x_B=float(g.x_b[n, i]),
                z_B=float(g.z_b[n, i]),
                r=float(robot.pulleys.radius[i]),
                sigma=float(robot.pulleys.entry[i, 2]),
                EA=float(robot.EA[i]),
                w=float(robot.w[i]),
            )
            H = float(ik.H[n, i])
            sol = inverse(p, H)
            t0 = p.straight_wrap()
            straight = np.array(p.exit_point(t0))
            sag = np.array(p.exit_point(sol.t))
            # The straight exit point with the sagging cable from it (not tangent there).
            x_b, _, z_b = p.span(t0)
            from_straight = EC.inverse(x_b, z_b, H, EA=p.EA, w=p.w)
            L0_straight = float(from_straight.L0) + p.r * t0 / (
                1.0 + float(from_straight.tension_A) / p.EA
            )
            rows.append(
                CableRow(
                    pose=n,
                    cable=i,
                    H=H,
                    wrap_straight=t0,
                    wrap_sag=sol.t,
                    exit_shift=float(np.linalg.norm(sag - straight)),
                    exit_from_anchor=float(np.linalg.norm(sag)),
                    dL0_point=sol.L0 - float(ik.L0[n, i]),
                    dL0_straight_exit=L0_straight - sol.L0,
                    L0=sol.L0,
                    plane=p,
                    sol=sol,
                )
            )
    return rows


def main() -> None:
    rows = table_i_rows()
    print(
        "pose | wrap [deg] | arc [mm] | exit shift, sag vs straight [mm] | exit from anchor "
        "[mm] | L0 pulley - point [mm] | L0 from straight exit - exact [um] | fixed-point "
        "iterations"
    )
    print("|".join(["---"] * 8))
    for n in range(12):
        rs = [r for r in rows if r.pose == n]
        wrap = np.rad2deg([r.wrap_sag for r in rs])
        shift = [1e3 * r.exit_shift for r in rs]
        anchor = [1e3 * r.exit_from_anchor for r in rs]
        dl = [1e3 * r.dL0_point for r in rs]
        ds = [1e6 * r.dL0_straight_exit for r in rs]
        its = [r.sol.iterations for r in rs]
        arc = [1e3 * r.plane.r * r.wrap_sag for r in rs]
        print(
            f"P{n + 1} | {wrap.min():.1f}-{wrap.max():.1f} | {min(arc):.1f}-{max(arc):.1f} | "
            f"{min(shift):.3f}-{max(shift):.3f} | "
            f"{min(anchor):.1f}-{max(anchor):.1f} | {min(dl):+.2f} to {max(dl):+.2f} | "
            f"{min(ds):.3f}-{max(ds):.3f} | {min(its)}-{max(its)}"
        )


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    main()
