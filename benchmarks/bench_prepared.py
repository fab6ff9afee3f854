"""Benchmark: the prepared one-pose solvers of a control loop (``ik_solver``, ``fk_solver``) on
CoGiRo, against the per-pose loops a user would otherwise write.

Run: ``python benchmarks/bench_prepared.py`` (``--help`` for the options).

What is timed, in the same run (each call on its own pose, after a warm-up; median and 99th
percentile of the per-call times):

- ``ik_solver``: one pose per call over ``--poses`` random poses of the workspace (210 kg,
  small rotations): hefty-r2 with the simplified analysis, the elastic catenary with the exact
  analysis, and every model at once; and ``inverse_kinematics`` of one pose (the same kernel
  behind the public checks);
- the IK baseline per pose (``bench_ik.baseline_ik``: the simplified wrench matrix in numpy,
  ``scipy.optimize.minimize(SLSQP)`` for the distribution, hefty-r2's eq. 31 in numpy and the
  elastic catenary's L0 by ``scipy.optimize.fsolve`` per cable), and MoorPy's ``catenary`` on
  the pose's 8 cables once (only the forces of the lengths: what one check of a pose costs);
- ``fk_solver``'s tracker along a trajectory with 1 mm between poses (lengths from the exact
  IK), each pose checked converged and back on the commanded pose; ``forward_statics`` of one
  pose from the workspace centre (cold); and the baselines on the same poses, each from the
  previous answer: ``scipy.optimize.least_squares`` on the 6 equilibrium equations with
  cablesag's elastic-catenary forward per cable (``bench_forward.ScipyProblem``), and the same
  with MoorPy's ``catenary`` per cable;
- the first call in a fresh process, with an empty kernel cache (compiling) and with the cache
  it filled (``--no-compile`` skips it).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

import cablesag
from bench_forward import ScipyProblem
from bench_ik import baseline_ik
from first_call import report
from timing import per_call, summary

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from references.moorpy_ref import moorpy_forward_batch

MASS = 210.0  # [kg]
QUIET = {"nu_warn": np.inf, "eta_warn": np.inf}
POSE = "com=(0.0, 0.0, 1.0), mass=210.0"
FIRST_CALLS = (
    ("ik_solver hefty-r2, one pose", f"cablesag.ik_solver(robot)({POSE})"),
    (
        "ik_solver exact, one pose",
        f"cablesag.ik_solver(robot, model='elastic-catenary', analysis='exact')({POSE})",
    ),
    (
        "fk_solver, one pose",
        f"cablesag.fk_solver(robot, mass=210.0)(cablesag.ik_solver(robot)({POSE}).L0)",
    ),
)


def random_poses(robot, n: int, rng: np.random.Generator) -> tuple[list, list]:
    """n wrench-feasible poses (centre of mass, Euler angles) as tuples, as a loop has them."""
    com = rng.uniform([-4.0, -3.0, 0.5], [4.0, 3.0, 2.5], (2 * n, 3))
    euler = rng.uniform(-0.05, 0.05, (2 * n, 3))
    ok = inverse_kinematics(robot, com=com, euler=euler).feasible
    com, euler = com[ok][:n], euler[ok][:n]
    return [tuple(c) for c in com.tolist()], [tuple(e) for e in euler.tolist()]


def inverse_kinematics(robot, **kw):
    return cablesag.inverse_kinematics(robot, mass=MASS, **kw, **QUIET)


class MoorPyProblem(ScipyProblem):
    """The same equations with MoorPy's catenary per cable."""

    def residual(self, q: np.ndarray) -> np.ndarray:
        from cablesag import geometry

        self.evaluations += 1
        g = geometry.cable_geometry(self.robot, q[:3], q[3:])
        H, V, _, _, _ = moorpy_forward_batch(g.x_b, g.z_b, self.L0, self.robot.EA, self.robot.w)
        f = -(H[:, None] * g.h + V[:, None] * np.array([0.0, 0.0, 1.0]))
        w = np.array(geometry.external_wrench(self.robot, q[3:], mass=self.mass))
        w[:3] += f.sum(axis=0)
        w[3:] += np.cross(g.Rb, f).sum(axis=0)
        return w * self.scale


def scipy_tracker(robot, L0: np.ndarray, q0: np.ndarray, problem_type) -> tuple[np.ndarray, ...]:
    """least_squares per pose from the previous answer: per-call times [s] (n,) and the
    poses (n, 6) [m, rad] it found."""
    q = q0.copy()
    poses = np.empty((len(L0), 6))

    def one(k: int) -> None:
        nonlocal q
        sol = least_squares(problem_type(robot, L0[k], MASS).residual, q, xtol=1e-14,
                            ftol=1e-14, gtol=1e-14)  # fmt: skip
        q = sol.x
        poses[k] = q

    times = per_call(one, len(L0), warmup=0)
    return times, poses


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10_000, help="poses of the prepared IK")
    parser.add_argument("--trajectory", type=int, default=2_000, help="poses of the FK track")
    parser.add_argument("--baseline-poses", type=int, default=100, help="poses of the baselines")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--no-compile", action="store_true", help="skip the first-call timing")
    args = parser.parse_args()
    robot = cablesag.load_robot("cogiro")
    rng = np.random.default_rng(args.seed)
    coms, eulers = random_poses(robot, args.poses, rng)
    n = len(coms)
    print(f"CoGiRo, {MASS:g} kg; {n} random wrench-feasible poses, |angles| <= 0.05 rad")
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    print(f"machine: {os.cpu_count()} cores, load average {load} (1, 5, 15 min)")

    print("\ninverse kinematics, one pose per call")
    rows = [
        ("ik_solver hefty-r2, simplified", dict(model="hefty-r2", analysis="simplified")),
        ("ik_solver elastic-catenary, exact", dict(model="elastic-catenary", analysis="exact")),
        ("ik_solver every model, simplified", dict(model="all", analysis="simplified")),
        ("ik_solver every model, exact", dict(model="all", analysis="exact")),
    ]
    medians = {}
    for label, options in rows:
        solve = cablesag.ik_solver(robot, **options)
        times = per_call(lambda k, s=solve: s(com=coms[k], euler=eulers[k], mass=MASS), n)
        medians[label] = float(np.median(times))
        print(f"  {label:44s} {summary(times)}")
    m = min(n, 2_000)
    times = per_call(lambda k: inverse_kinematics(robot, com=coms[k], euler=eulers[k]), m)
    print(f"  {'inverse_kinematics hefty-r2 (one pose)':44s} {summary(times)}")
    nb = min(n, args.baseline_poses)
    points = [np.array(c) for c in coms[:nb]]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = per_call(lambda k: baseline_ik(robot, points[k]), nb, warmup=2)
    print(f"  {'baseline: numpy + SLSQP + fsolve per cable':44s} {summary(base)}")
    chords = [
        inverse_kinematics(robot, com=coms[k], model="elastic-catenary", analysis="exact")
        for k in range(nb)
    ]
    with contextlib.redirect_stdout(io.StringIO()):
        mp = per_call(
            lambda k: moorpy_forward_batch(chords[k].statics.x_b, chords[k].statics.z_b,
                                           chords[k].L0, robot.EA, robot.w),
            nb, warmup=2,
        )  # fmt: skip
    print(f"  {'MoorPy catenary on the 8 cables (forces only)':44s} {summary(mp)}")
    hefty = medians["ik_solver hefty-r2, simplified"]
    exact = medians["ik_solver elastic-catenary, exact"]
    print(
        f"  ratios (medians): hefty-r2 {np.median(base) / hefty:,.0f}x the baseline; the exact "
        f"IK {np.median(mp) / exact:,.1f}x MoorPy's one pass over the cables, "
        f"{exact / hefty:.2f}x the simplified hefty-r2"
    )

    print(f"\nforward statics along a trajectory, 1 mm between poses ({args.trajectory} poses)")
    t = np.arange(args.trajectory) * 1e-3 / np.sqrt(1.25)
    com = np.column_stack([-1.0 + t, 0.5 + 0.5 * t, np.full_like(t, 1.2)])
    L0 = inverse_kinematics(robot, com=com, model="elastic-catenary", analysis="exact").L0
    track = cablesag.fk_solver(robot, mass=MASS)
    results = [None] * len(L0)

    def step(k: int) -> None:
        results[k] = track(L0[k])

    track(L0[0])
    times = per_call(step, len(L0), warmup=0)
    converged = all(bool(r.converged) for r in results)
    error = max(float(np.abs(r.com - com[k]).max()) for k, r in enumerate(results))
    iterations = max(int(r.iterations) for r in results)
    print(f"  {'fk_solver tracker':44s} {summary(times)}")
    print(f"    every pose converged: {converged}; largest distance to the commanded pose "
          f"{error:.1e} m; at most {iterations} Newton iterations")  # fmt: skip
    cold = per_call(lambda k: cablesag.forward_statics(robot, L0[k], mass=MASS), min(300, len(L0)))
    print(f"  {'forward_statics, one pose, cold':44s} {summary(cold)}")
    nb = min(len(L0), args.baseline_poses)
    q0 = np.r_[results[0].position, results[0].euler]
    base, poses = scipy_tracker(robot, L0[:nb], q0, ScipyProblem)
    err = np.abs(poses[:, :3] - np.array([r.position for r in results[:nb]])).max()
    print(f"  {'baseline: least_squares, cablesag cables':44s} {summary(base)}  (|dp| {err:.0e} m)")
    nm = max(nb // 5, 5)
    with contextlib.redirect_stdout(io.StringIO()):
        mp, poses = scipy_tracker(robot, L0[:nm], q0, MoorPyProblem)
    err = np.abs(poses[:, :3] - np.array([r.position for r in results[:nm]])).max()
    print(f"  {'baseline: least_squares, MoorPy cables':44s} {summary(mp)}  (|dp| {err:.0e} m)")
    print(f"  ratios (medians): {np.median(base) / np.median(times):,.0f}x the scipy loop, "
          f"{np.median(mp) / np.median(times):,.0f}x the MoorPy loop")  # fmt: skip

    if not args.no_compile:
        print()
        for what, code in FIRST_CALLS:
            print(report(what, code))


if __name__ == "__main__":
    main()
