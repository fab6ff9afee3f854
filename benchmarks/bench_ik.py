"""Benchmark: tension distribution and inverse kinematics on CoGiRo, against per-pose scipy.

Run: ``python benchmarks/bench_ik.py`` (``--help`` for the options).

What is timed, on the same random poses in the same run:

- cablesag's tension distribution (simplified analysis, eq. 20/23) for one pose and for a batch
  of N poses, with the polygon method (the default) and the QP method;
- the baseline a user would otherwise write: per pose, the same simplified wrench matrix
  assembled in numpy and the bounded least-distance QP ``min |H - H_mid|^2, A H = b,
  H_min <= H <= H_max`` solved by ``scipy.optimize.minimize(method="SLSQP")``, or a feasible
  point by ``scipy.optimize.linprog`` (HiGHS);
- full inverse kinematics for one pose (the median time of repeated calls, over several poses)
  and for N poses, for the default model (hefty-r2) and for every model at once (``--ik-only``:
  just these, without the baselines), and the first call of a fresh process with an empty and
  with a filled kernel cache;
- the baseline IK per pose: the SLSQP distribution, then hefty-r2's eq. 31 (order 2) in numpy
  and the elastic catenary's L0 by ``scipy.optimize.fsolve`` on Irvine's equations per cable.

The baselines run on the first ``--baseline-poses`` of the poses (they take seconds per
hundred); rates are poses per second, so the ratios compare like with like.  The QP solutions of
cablesag and SLSQP are compared as a check, and so are the baseline's L0 and cablesag's.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from scipy.optimize import fsolve, linprog, minimize

import cablesag
from cablesag.kinematics.inverse import CableModelValidityWarning, inverse_kinematics
from cablesag.statics.analysis import tension_distribution
from first_call import report
from timing import best_of, median_of

MASS = 210.0  # [kg], the paper's Table I
IK_FIRST_CALL = "cablesag.inverse_kinematics(robot, com=(0.0, 0.0, 1.0), mass=210.0)"


# --------------------------------------------------------------------------------------------
# The straightforward baseline, written from the equations (no cablesag inside)


def simplified_system(robot, com):
    """A = W diag(L/x_b), b = -w_ext + sum (w L/2)[e_z; Rb x e_z], orientation 0; and x_b, z_b."""
    Rb = robot.attachments
    B = com - robot.com + Rb
    AB = B - robot.anchors
    L = np.linalg.norm(AB, axis=1)
    x_b = np.hypot(AB[:, 0], AB[:, 1])
    u = -AB / L[:, None]
    W = np.vstack([u.T, np.cross(Rb, u).T])
    A = W * (L / x_b)
    weight = np.array([0.0, 0.0, -MASS * robot.gravity])
    w_ext = np.concatenate([weight, np.cross(robot.com, weight)])
    half = robot.w * L / 2
    ez = np.array([0.0, 0.0, 1.0])
    b = -w_ext + np.concatenate([ez * half.sum(), (np.cross(Rb, ez) * half[:, None]).sum(0)])
    return A, b, x_b, AB[:, 2]


def baseline_qp(robot, com):
    A, b, x_b, z_b = simplified_system(robot, com)
    lo, hi = robot.tension_min, robot.tension_max
    mid = 0.5 * (lo + hi)
    res = minimize(
        lambda H: 0.5 * np.sum((H - mid) ** 2),
        mid,
        jac=lambda H: H - mid,
        method="SLSQP",
        bounds=list(zip(lo, hi, strict=True)),
        constraints=[{"type": "eq", "fun": lambda H: A @ H - b, "jac": lambda H: A}],
        options={"ftol": 1e-12, "maxiter": 200},
    )
    return res.x, bool(res.success), x_b, z_b


def baseline_lp(robot, com):
    A, b, _, _ = simplified_system(robot, com)
    res = linprog(
        np.ones(A.shape[1]),
        A_eq=A,
        b_eq=b,
        bounds=list(zip(robot.tension_min, robot.tension_max, strict=True)),
        method="highs",
    )
    return res.x, res.status == 0


def hefty_r2_length(x_b, z_b, H, EA, w):
    """Eq. 31 to order 2 of R (mass and elasticity), with C1 from eq. 15."""
    mu = w / H
    e = np.exp(mu * x_b)
    C1 = np.log((np.sqrt(mu**2 * z_b**2 + e + 1 / e - 2) + mu * z_b) / (e - 1))
    Cb = mu * x_b + C1
    return (np.sinh(Cb) - np.sinh(C1)) / mu - H / (4 * EA * mu) * (
        2 * mu * x_b - np.sinh(2 * C1) + np.sinh(2 * Cb)
    )


def elastic_catenary_length(x_b, z_b, H, EA, w, guess):
    """L0 of Irvine's elastic catenary at a given H, by fsolve on (V, L0)."""

    def eqs(v):
        V, L0 = v
        a, c = V / H, (V - w * L0) / H
        x = H * L0 / EA + H / w * (np.arcsinh(a) - np.arcsinh(c))
        z = H / w * (np.hypot(1, a) - np.hypot(1, c)) + (V * L0 - w * L0**2 / 2) / EA
        return [x - x_b, z - z_b]

    L = np.hypot(x_b, z_b)
    V0 = H * z_b / x_b + w * L / 2
    with warnings.catch_warnings():
        # fsolve says "not making good progress" when it sits at the root already
        warnings.simplefilter("ignore", RuntimeWarning)
        return fsolve(eqs, [V0, guess], xtol=1e-13)[1]


def baseline_ik(robot, com):
    H, ok, x_b, z_b = baseline_qp(robot, com)
    r2 = hefty_r2_length(x_b, z_b, H, robot.EA, robot.w)
    ec = np.array(
        [
            elastic_catenary_length(x_b[i], z_b[i], H[i], robot.EA[i], robot.w[i], r2[i])
            for i in range(len(H))
        ]
    )
    return r2, ec, ok


# --------------------------------------------------------------------------------------------


def time_ik(robot, coms, args) -> dict[str, float]:
    """cablesag's IK (simplified analysis, polygon): one pose (the median over the first
    ``--one-pose-poses`` poses of each pose's median time) and the batch, hefty-r2 and all."""

    def one_pose(model: str, repeat: int) -> float:
        return float(
            np.median(
                [
                    median_of(
                        lambda c=c: inverse_kinematics(robot, com=c, mass=MASS, model=model),
                        repeat,
                    )
                    for c in coms[: args.one_pose_poses]
                ]
            )
        )

    return {
        "one": one_pose("hefty-r2", 200),
        "one_all": one_pose("all", 100),
        "batch": best_of(lambda: inverse_kinematics(robot, com=coms, mass=MASS), args.repeat),
        "batch_all": best_of(
            lambda: inverse_kinematics(robot, com=coms, mass=MASS, model="all"), args.repeat
        ),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10_000, help="batch size (default 1e4)")
    parser.add_argument(
        "--baseline-poses", type=int, default=200, help="poses for the per-pose baselines"
    )
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs")
    parser.add_argument("--seed", type=int, default=2013)
    parser.add_argument(
        "--one-pose-poses", type=int, default=10, help="poses timed one at a time (median)"
    )
    parser.add_argument(
        "--ik-only", action="store_true", help="only cablesag's inverse kinematics, no baselines"
    )
    args = parser.parse_args()
    warnings.simplefilter("ignore", CableModelValidityWarning)

    robot = cablesag.load_robot("cogiro")
    rng = np.random.default_rng(args.seed)
    coms = rng.uniform([-4.0, -3.0, 0.3], [4.0, 3.0, 2.5], size=(args.poses, 3))
    nb = min(args.baseline_poses, args.poses)
    print(
        f"CoGiRo, {args.poses} random poses (centre of mass in [-4, 4] x [-3, 3] x "
        f"[0.3, 2.5] m, orientation 0, {MASS:g} kg); baselines on the first {nb}"
    )
    if args.ik_only:
        times = time_ik(robot, coms, args)
        print(
            f"IK one pose (median), hefty-r2: {1e3 * times['one']:.3f} ms; all models: "
            f"{1e3 * times['one_all']:.3f} ms\nIK batch of {args.poses}: "
            f"{args.poses / times['batch']:.4g} poses/s (hefty-r2), "
            f"{args.poses / times['batch_all']:.4g} poses/s (all models)"
        )
        print(report("IK, one pose", IK_FIRST_CALL))
        return
    rows: list[tuple[str, float, float, float | None]] = []

    def record(label, seconds, poses, base_rate=None):
        rate = poses / seconds
        rows.append((label, seconds, rate, None if base_rate is None else rate / base_rate))

    # --- tension distribution
    one = coms[0]
    t = best_of(lambda: tension_distribution(robot, com=one, mass=MASS), 50 * args.repeat)
    t_b = best_of(lambda: baseline_qp(robot, one), args.repeat * 5)
    record("distribution, 1 pose, polygon", t, 1, 1 / t_b)
    record("  baseline SLSQP, 1 pose", t_b, 1)

    t_poly = best_of(lambda: tension_distribution(robot, com=coms, mass=MASS), args.repeat)
    t_qp = best_of(
        lambda: tension_distribution(robot, com=coms, mass=MASS, method="qp"), args.repeat
    )
    t0 = time.perf_counter()
    base = [baseline_qp(robot, c) for c in coms[:nb]]
    t_base = time.perf_counter() - t0
    t0 = time.perf_counter()
    lp = [baseline_lp(robot, c) for c in coms[:nb]]
    t_lp = time.perf_counter() - t0
    base_rate = nb / t_base
    record(f"distribution, {args.poses} poses, polygon", t_poly, args.poses, base_rate)
    record(f"distribution, {args.poses} poses, qp", t_qp, args.poses, base_rate)
    record(f"  baseline SLSQP per pose ({nb})", t_base, nb)
    record(f"  baseline linprog per pose ({nb})", t_lp, nb)

    ours_qp = tension_distribution(robot, com=coms[:nb], mass=MASS, method="qp")
    both = ours_qp.feasible & np.array([b[1] for b in base])
    diff = np.abs(ours_qp.H[both] - np.array([b[0] for b in base])[both]).max()
    agree_feasible = np.mean(ours_qp.feasible == np.array([ok for _, ok in lp]))

    # --- inverse kinematics
    ik_times = time_ik(robot, coms, args)
    t1, t1_all, tn, tn_all = (ik_times[k] for k in ("one", "one_all", "batch", "batch_all"))
    t1_base = best_of(lambda: baseline_ik(robot, one), args.repeat)
    record("IK, 1 pose, hefty-r2 (median)", t1, 1, 1 / t1_base)
    record("IK, 1 pose, all models (median)", t1_all, 1, 1 / t1_base)
    record("  baseline IK, 1 pose (SLSQP + eq. 31 + fsolve)", t1_base, 1)
    t0 = time.perf_counter()
    base_ik = [baseline_ik(robot, c) for c in coms[:nb]]
    tn_base = time.perf_counter() - t0
    record(f"IK, {args.poses} poses, hefty-r2", tn, args.poses, nb / tn_base)
    record(f"IK, {args.poses} poses, all models", tn_all, args.poses, nb / tn_base)
    record(f"  baseline IK per pose ({nb})", tn_base, nb)
    t_exact = best_of(
        lambda: inverse_kinematics(robot, com=coms, mass=MASS, model="all", analysis="exact"),
        max(1, args.repeat // 2),
    )
    record(f"IK, {args.poses} poses, all models, exact analysis", t_exact, args.poses)

    ik = inverse_kinematics(robot, com=coms[:nb], mass=MASS, model="all", method="qp")
    r2_base = np.array([b[0] for b in base_ik])
    ec_base = np.array([b[1] for b in base_ik])
    ok = ik["hefty-r2"].feasible & np.array([b[2] for b in base_ik])
    dr2 = np.abs(ik["hefty-r2"].L0[ok] - r2_base[ok]).max()
    dec = np.abs(ik["elastic-catenary"].L0[ok] - ec_base[ok]).max()

    print(f"\n{'what':58s} {'time [s]':>11s} {'poses/s':>11s} {'vs baseline':>12s}")
    for label, seconds, rate, ratio in rows:
        shown = f"{ratio:10.1f}x" if ratio is not None else ""
        print(f"{label:58s} {seconds:11.3e} {rate:11.4g} {shown:>12s}")
    print(
        f"\nchecks on the {nb} baseline poses: |H_qp - H_SLSQP| max {diff:.2e} N; "
        f"feasibility agrees with linprog on {100 * agree_feasible:.1f}% of poses; "
        f"|L0 - baseline| max {dr2:.2e} m (hefty-r2), {dec:.2e} m (elastic catenary)"
    )
    print(report("IK, one pose", IK_FIRST_CALL))


if __name__ == "__main__":
    main()
