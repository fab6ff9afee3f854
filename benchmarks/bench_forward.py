"""Benchmark: forward statics on CoGiRo, against scipy solvers with finite-difference Jacobians.

Run: ``python benchmarks/bench_forward.py`` (``--help`` for the options).

What is timed, in the same run:

- one forward-statics solve (hefty-r2 lengths of a Table I pose, 210 kg), best of repeats;
- a batch of N poses along a trajectory (smoothed trapezoidal moves through four waypoints),
  hefty-r2 lengths: one vectorised call, cold (straight-chord predictor per pose) and with
  ``warm_start=True``;
- the baseline a user would otherwise write, per pose, on the same equations (the 6 platform
  equilibrium equations, each evaluation solving the 8 elastic catenaries with cablesag's own
  forward solver, forces scaled as cablesag scales them), from the same initial guess (the
  stretched straight-chord pose): ``scipy.optimize.least_squares`` (trust-region reflective) and
  ``scipy.optimize.fsolve`` (MINPACK hybrd), both with finite-difference Jacobians. They run on
  the first ``--baseline-poses`` poses; rates are poses per second, so ratios compare like with
  like. Their solutions are compared with cablesag's as a check.

Then the convergence study of the issue: ``--convergence-poses`` random wrench-feasible poses
of CoGiRo (300 kg), lengths from every cable model, every solve started from the workspace
centre; the fraction converged, the largest residual and iterations, per model. And the
round trip: exact-analysis IK lengths at the same poses, FK, largest pose error.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.optimize import fsolve, least_squares

import cablesag
from cablesag import cables, geometry
from cablesag.kinematics.forward import forward_statics, predicted_pose, workspace_centre
from cablesag.trajectories import through_waypoints
from timing import best_of

MASS = 210.0  # [kg], the paper's Table I
QUIET = {"nu_warn": math.inf, "eta_warn": math.inf}
WAYPOINTS = np.array([[-4.0, -3.0, 0.8], [4.0, -2.5, 1.2], [3.5, 3.0, 0.7], [-4.5, 2.5, 1.1]])


def trajectory(n: int) -> np.ndarray:
    """``n`` centres of mass along the benchmark trajectory, evenly in time [m]."""
    tr = through_waypoints(WAYPOINTS, v_max=0.5, a_max=0.5, smoothing_time=0.2, rate=50.0)
    t = np.linspace(tr.t[0], tr.t[-1], n)
    return np.stack([np.interp(t, tr.t, tr.position[:, k]) for k in range(3)], axis=-1)


class ScipyProblem:
    """The same 6 equilibrium equations, for scipy, one pose at a time."""

    def __init__(self, robot: cablesag.Robot, L0: np.ndarray, mass: float) -> None:
        self.robot, self.L0, self.mass = robot, L0, mass
        self.model = cables.model("elastic-catenary")
        weight = mass * robot.gravity
        size = float(np.max(np.linalg.norm(robot.attachments - robot.com, axis=-1)))
        self.scale = np.r_[np.full(3, 1.0 / weight), np.full(3, 1.0 / (weight * size))]
        self.evaluations = 0

    def residual(self, q: np.ndarray) -> np.ndarray:
        self.evaluations += 1
        g = geometry.cable_geometry(self.robot, q[:3], q[3:])
        fw = self.model.forward(g.x_b, g.z_b, self.L0, EA=self.robot.EA, w=self.robot.w)
        f = -(fw.H[:, None] * g.h + fw.V[:, None] * np.array([0.0, 0.0, 1.0]))
        w = np.array(geometry.external_wrench(self.robot, q[3:], mass=self.mass))
        w[:3] += f.sum(axis=0)
        w[3:] += np.cross(g.Rb, f).sum(axis=0)
        return w * self.scale


def baseline(robot, L0, q0, solver: str) -> tuple[np.ndarray, np.ndarray, int]:
    """Solve every pose with scipy; returns poses (N, 6), success (N,), evaluations."""
    out = np.empty((len(L0), 6))
    ok = np.zeros(len(L0), dtype=bool)
    evaluations = 0
    for k in range(len(L0)):
        problem = ScipyProblem(robot, L0[k], MASS)
        if solver == "least_squares":
            sol = least_squares(problem.residual, q0[k], xtol=1e-14, ftol=1e-14, gtol=1e-14)
            out[k], ok[k] = sol.x, sol.success and np.max(np.abs(sol.fun)) < 1e-9
        else:
            x, info, ier, _ = fsolve(problem.residual, q0[k], xtol=1e-13, full_output=True)
            out[k], ok[k] = x, ier == 1 and np.max(np.abs(info["fvec"])) < 1e-9
        evaluations += problem.evaluations
    return out, ok, evaluations


def straight_chord_guess(robot, L0) -> np.ndarray:
    """The initial guess cablesag starts from by default, for the baselines: the straight-chord
    fit from the workspace centre, stretched by one Newton step of straight elastic cables."""
    return predicted_pose(robot, L0, mass=MASS)


def convergence_study(robot, n: int, rng: np.random.Generator) -> None:
    box = np.asarray(robot.bounds, dtype=float)
    com = box[0] + (box[1] - box[0]) * rng.random((4 * n, 3))
    mass = 300.0
    t0 = time.perf_counter()
    results = cablesag.inverse_kinematics(robot, com=com, mass=mass, model="all", **QUIET)
    exact = cablesag.inverse_kinematics(
        robot, com=com, mass=mass, model="elastic-catenary", analysis="exact", **QUIET
    )
    feasible = np.all([np.asarray(r.feasible) for r in results.values()], axis=0)
    feasible &= np.asarray(exact.feasible)
    keep = np.flatnonzero(feasible)[:n]
    print(
        f"\nconvergence from the workspace centre: {keep.size} random feasible poses of "
        f"{robot.name}, {mass:g} kg (IK of every model in {time.perf_counter() - t0:.1f} s)"
    )
    centre = geometry.com_from_position(robot, workspace_centre(robot))
    print(f"  {'lengths of':<22}{'converged':>12}{'max residual':>15}{'max iter':>10}{'s':>8}")
    lengths = {name: r.L0[keep] for name, r in results.items()}
    lengths["elastic-catenary (exact)"] = exact.L0[keep]
    for name, L0 in lengths.items():
        t0 = time.perf_counter()
        fk = forward_statics(robot, L0, mass=mass, guess_com=centre)
        dt = time.perf_counter() - t0
        rate = 100.0 * np.mean(fk.converged)
        print(
            f"  {name:<22}{rate:>11.2f}%{np.max(fk.residual):>15.2e}"
            f"{int(np.max(fk.iterations)):>10d}{dt:>8.2f}"
        )
        if name.endswith("(exact)"):
            dp = np.max(np.linalg.norm(fk.com - com[keep], axis=-1))
            de = np.max(np.abs(fk.euler))
            print(
                f"  round trip IK(exact) -> FK: max |dP_c| = {dp:.2e} m, max |euler| = {de:.2e} rad"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1000, help="trajectory batch size")
    parser.add_argument("--baseline-poses", type=int, default=30, help="poses for scipy")
    parser.add_argument("--repeat", type=int, default=5, help="repeats of each timing")
    parser.add_argument(
        "--convergence-poses", type=int, default=2000, help="poses of the convergence study"
    )
    args = parser.parse_args()
    robot = cablesag.load_robot("cogiro")
    rng = np.random.default_rng(2013)

    com = trajectory(args.poses)
    L0 = cablesag.inverse_kinematics(robot, com=com, mass=MASS, model="hefty-r2", **QUIET).L0

    one = L0[0]
    t_one = best_of(lambda: forward_statics(robot, one, mass=MASS), args.repeat * 4)
    fk_one = forward_statics(robot, one, mass=MASS)
    t_batch = best_of(lambda: forward_statics(robot, L0, mass=MASS), args.repeat)
    t_warm = best_of(lambda: forward_statics(robot, L0, mass=MASS, warm_start=True), args.repeat)
    fk = forward_statics(robot, L0, mass=MASS)
    fk_warm = forward_statics(robot, L0, mass=MASS, warm_start=True)

    nb = min(args.baseline_poses, args.poses)
    q0 = straight_chord_guess(robot, L0[:nb])
    rates = {}
    checks = {}
    for solver in ("least_squares", "fsolve"):
        t0 = time.perf_counter()
        q, ok, evaluations = baseline(robot, L0[:nb], q0, solver)
        dt = time.perf_counter() - t0
        rates[solver] = nb / dt
        ours = np.concatenate([fk.position[:nb], fk.euler[:nb]], axis=-1)
        checks[solver] = (np.mean(ok), np.max(np.abs(q[ok] - ours[ok])) if ok.any() else math.nan)
        checks[solver] += (evaluations / nb,)

    print(f"forward statics, CoGiRo, {MASS:g} kg, hefty-r2 lengths, elastic-catenary cables")
    print(
        f"  one solve: {t_one * 1e3:.2f} ms ({int(fk_one.iterations)} Newton iterations, "
        f"residual {float(fk_one.residual):.1e}, {fk_one.reason})"
    )
    print(f"  trajectory batch of {args.poses} poses:")
    batch_rate = args.poses / t_batch
    warm_rate = args.poses / t_warm
    print(
        f"    cold (predictor per pose): {batch_rate:10.0f} poses/s, converged "
        f"{100 * np.mean(fk.converged):.1f}%, mean iterations {np.mean(fk.iterations):.2f}"
    )
    print(
        f"    warm_start=True:           {warm_rate:10.0f} poses/s, converged "
        f"{100 * np.mean(fk_warm.converged):.1f}%, max |cold - warm| "
        f"{np.max(np.abs(fk.com - fk_warm.com)):.1e} m"
    )
    print(f"  baselines, per pose, on the first {nb} poses, finite-difference Jacobians:")
    best = max(batch_rate, warm_rate)
    for solver, rate in rates.items():
        success, diff, evals = checks[solver]
        print(
            f"    scipy.optimize.{solver:<14}{rate:10.1f} poses/s  ({evals:.0f} equation "
            f"evaluations per pose, success {100 * success:.0f}%, max |pose - cablesag| "
            f"{diff:.1e})"
        )
    for solver, rate in rates.items():
        print(
            f"  ratio batch / {solver}: {best / rate:8.1f} x;  one solve / {solver}: "
            f"{(1.0 / t_one) / rate:6.1f} x"
        )

    if args.convergence_poses > 0:
        convergence_study(robot, args.convergence_poses, rng)


if __name__ == "__main__":
    main()
