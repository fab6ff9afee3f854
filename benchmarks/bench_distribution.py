"""Benchmark: tension distribution on arrays (massless analysis, CoGiRo) against per-pose scipy.

Run: ``python benchmarks/bench_distribution.py`` (``--help`` for the options).

On the same random poses of CoGiRo (8 cables, 500 kg, bounds 100-5000 N), in the same run:

- ``distribute`` for one pose and for a batch of N poses with every method (polygon,
  closed-form, improved closed-form, QP), and ``feasible`` alone and with the geometry
  (cable vectors and wrench matrix) included;
- the baselines a user would otherwise write, per pose: feasibility and a feasible point by
  ``scipy.optimize.linprog`` (HiGHS), the least-distance QP by ``scipy.optimize.minimize``
  (SLSQP), and the closed form with ``numpy.linalg.pinv`` (the CASPR / cdpyr style);

and prints poses per second and the ratios. The baselines run on the first ``--baseline-poses``
poses; rates are per pose, so the ratios compare like with like. As a check it also reports
how often ``feasible`` agrees with linprog, and the largest difference between the QP
solutions of DAQP (cablesag) and SLSQP. Batches run on one thread per core and on one
(``cablesag._batching.CHUNK`` set above the batch), and the first call of a fresh process is
timed with an empty and with a filled kernel cache.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from rich.console import Console
from rich.table import Table
from scipy.optimize import linprog, minimize

import cablesag
from cablesag import _batching, geometry
from cablesag.statics.distribution import METHODS, distribute, feasible
from first_call import report
from timing import best_of

MASS = 500.0  # [kg]


def random_poses(robot, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Positions in the robot's box (shrunk a little) and small random orientations."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.bounds
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    pos = rng.uniform(centre - 0.9 * half, centre + 0.9 * half, (count, 3))
    euler = rng.uniform(-0.1, 0.1, (count, 3))
    return pos, euler


def system(robot, pos, euler):
    """W (..., 6, m) and the wrench f = -w_ext the cables must produce."""
    W = geometry.wrench_matrix(geometry.cable_geometry(robot, pos, euler))
    f = -geometry.external_wrench(robot, euler, mass=MASS)
    return W, f


# --------------------------------------------------------------------------------------------
# Per-pose baselines (no cablesag inside)


def linprog_point(W, f, lo, up):
    res = linprog(np.zeros(W.shape[1]), A_eq=W, b_eq=f, bounds=np.c_[lo, up], method="highs")
    return res.status == 0, res.x


def slsqp_qp(W, f, lo, up):
    mid = 0.5 * (lo + up)
    res = minimize(
        lambda t: 0.5 * np.sum((t - mid) ** 2),
        mid,
        jac=lambda t: t - mid,
        method="SLSQP",
        bounds=np.c_[lo, up],
        constraints=[{"type": "eq", "fun": lambda t: W @ t - f, "jac": lambda t: W}],
        options={"ftol": 1e-12, "maxiter": 200},
    )
    return res.success, res.x


def pinv_closed_form(W, f, lo, up):
    mid = 0.5 * (lo + up)
    t = mid + np.linalg.pinv(W) @ (f - W @ mid)
    return bool(np.all((t >= lo) & (t <= up))), t


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000, help="poses in the batch")
    parser.add_argument("--baseline-poses", type=int, default=300, help="poses per baseline")
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)

    robot = cablesag.load_robot("cogiro")
    lo, up = robot.tension_min, robot.tension_max
    pos, euler = random_poses(robot, args.n, args.seed)
    W, f = system(robot, pos, euler)
    nb = min(args.baseline_poses, args.n)
    console = Console(width=120)
    console.print(
        f"CoGiRo, {MASS:g} kg, bounds {lo[0]:g}-{up[0]:g} N, {args.n} poses "
        f"(baselines on {nb}), best of {args.repeat}"
    )

    rates: dict[str, float] = {}
    single: dict[str, float] = {}
    for method in METHODS:
        reps = max(1, args.repeat // 2) if method == "qp" else args.repeat
        t = best_of(lambda m=method: distribute(W, f, lo, up, method=m), reps)
        rates[method] = args.n / t
        single[method] = best_of(
            lambda m=method: distribute(W[0], f[0], lo, up, method=m), 50 * args.repeat
        )
    t = best_of(lambda: feasible(W, f, lo, up), args.repeat)
    rates["feasible"] = args.n / t
    single["feasible"] = best_of(lambda: feasible(W[0], f[0], lo, up), 50 * args.repeat)
    t = best_of(lambda: feasible(*system(robot, pos, euler), lo, up), args.repeat)
    rates["feasible + geometry"] = args.n / t
    chunk = _batching.CHUNK
    _batching.CHUNK = args.n  # one chunk: one thread
    one_thread = {
        "polygon": args.n / best_of(lambda: distribute(W, f, lo, up), args.repeat),
        "feasible": args.n / best_of(lambda: feasible(W, f, lo, up), args.repeat),
    }
    _batching.CHUNK = chunk

    def loop(fn):
        return [fn(W[j], f[j], lo, up) for j in range(nb)]

    base_rates: dict[str, float] = {}
    base_out: dict[str, list] = {}
    for name, fn in (
        ("linprog", linprog_point),
        ("SLSQP", slsqp_qp),
        ("pinv closed form", pinv_closed_form),
    ):
        t0 = time.perf_counter()
        base_out[name] = loop(fn)
        base_rates[name] = nb / (time.perf_counter() - t0)

    # Checks against the baselines.
    ours_feas = feasible(W[:nb], f[:nb], lo, up)
    lp_feas = np.array([ok for ok, _ in base_out["linprog"]])
    qp = distribute(W[:nb], f[:nb], lo, up, method="qp")
    both = qp.success & np.array([ok for ok, _ in base_out["SLSQP"]])
    qp_diff = max(
        (np.abs(qp.tensions[j] - base_out["SLSQP"][j][1]).max() for j in np.flatnonzero(both)),
        default=np.nan,
    )
    poly = distribute(W, f, lo, up)
    resid = np.abs(np.einsum("bnm,bm->bn", W, poly.tensions) - f)[poly.success].max()

    table = Table(title="Tension distribution, CoGiRo (poses per second; ratio vs baseline)")
    table.add_column("what")
    table.add_column(f"batch of {args.n} [poses/s]", justify="right")
    table.add_column("one pose [us]", justify="right")
    table.add_column("baseline", justify="left")
    table.add_column("baseline [poses/s]", justify="right")
    table.add_column("ratio", justify="right")
    pairs = {
        "polygon": "linprog",
        "closed-form": "pinv closed form",
        "improved-closed-form": "pinv closed form",
        "qp": "SLSQP",
        "feasible": "linprog",
        "feasible + geometry": "linprog",
    }
    for name, base in pairs.items():
        table.add_row(
            name,
            f"{rates[name]:,.0f}",
            f"{single[name] * 1e6:,.0f}" if name in single else "",
            base,
            f"{base_rates[base]:,.0f}",
            f"{rates[name] / base_rates[base]:,.0f}x",
        )
    console.print(table)
    for name, rate in one_thread.items():
        console.print(
            f"{name}, {args.n} poses on one thread: {rate:,.0f} poses/s "
            f"({rates[name] / rate:.2f}x on every core)"
        )
    for name in ("polygon", "feasible"):
        console.print(
            f"one pose, {name}: {single[name] * 1e6:,.0f} us vs linprog "
            f"{1e6 / base_rates['linprog']:,.0f} us "
            f"({1.0 / (single[name] * base_rates['linprog']):,.1f}x)"
        )
    console.print(
        f"feasible() agrees with linprog on {np.mean(ours_feas == lp_feas):.2%} of {nb} poses "
        f"({lp_feas.mean():.0%} feasible); QP DAQP vs SLSQP: max |dt| = {qp_diff:.2e} N on "
        f"{both.sum()} poses; polygon: {poly.success.mean():.1%} feasible, "
        f"max |W t - f| = {resid:.1e}"
    )
    console.print(
        report(
            "distribute, one pose",
            "from cablesag import geometry\n"
            "from cablesag.statics.distribution import distribute\n"
            "W = geometry.wrench_matrix(geometry.cable_geometry(robot, [0.0, 0.0, 1.0]))\n"
            "distribute(W, -geometry.external_wrench(robot, mass=500.0), 100.0, 5000.0)",
        )
    )


if __name__ == "__main__":
    main()
