"""Wrench-feasible workspace of CoGiRo: grid points per second against scipy linprog per point.

    python benchmarks/bench_workspace.py [--points 1000000] [--lp-grid 25 20 20] [--mass 500]
                                         [--large] [--dask]

In one run, on CoGiRo at orientation 0 (centre-of-mass grid over its workspace box):

- ``cablesag.wrench_feasible`` (geometry, equilibrium, exact feasibility test; every core and
  one thread) for the massless and the simplified analysis on a grid of ``--points`` points;
- scipy ``linprog`` (HiGHS), one feasibility LP per point, on a 10,000-point grid (25 x 20 x
  20), for both analyses: its points per second, and whether its mask equals ours on every
  point of that grid;
- the ratios;
- with ``--large``, a 1e7-point grid through ``compute_workspace`` (three regions and margins)
  with its peak memory; with ``--dask``, the same million points on a LocalCluster.

Absolute times on a shared machine are noisy: each timing is the best of a few repeats. The
first call of a fresh process is timed with an empty and with a filled kernel cache.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import linprog

import cablesag
from cablesag import geometry as geo
from cablesag.workspace import Grid, compute_workspace, make_grid, wrench_feasible
from first_call import report


def best(fn: Callable[[], Any], repeat: int = 3) -> tuple[float, Any]:
    """Best wall time of ``repeat`` calls [s], and the last result."""
    t_best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        t_best = min(t_best, time.perf_counter() - t0)
    return t_best, out


def grid_of(robot: Any, n: int) -> Grid:
    """A grid over the robot's box with about ``n`` points, cells as cubic as the box allows."""
    box = np.asarray(robot.bounds)
    extent = box[1] - box[0]
    step = (np.prod(extent) / n) ** (1 / 3)
    counts = np.maximum(np.round(extent / step).astype(int), 1)
    return Grid(*(np.linspace(box[0, k], box[1, k], counts[k]) for k in range(3)))


def lp_system(robot: Any, com: np.ndarray, analysis: str, mass: float):
    """Equilibrium of each point built from cablesag.geometry as the glossary states it."""
    g = geo.cable_geometry(robot, geo.position_from_com(robot, com))
    W = geo.wrench_matrix(g)
    w_ext = geo.external_wrench(robot, mass=mass)
    if analysis == "massless":
        return W, np.broadcast_to(-w_ext, (len(com), 6))
    A = W * (g.L / g.x_b)[..., None, :]
    half = 0.5 * robot.w * g.L
    ez = np.array([0.0, 0.0, 1.0])
    col = np.concatenate([np.broadcast_to(ez, g.Rb.shape), np.cross(g.Rb, ez)], axis=-1)
    return A, -w_ext + np.einsum("ni,nik->nk", half, col)


def linprog_mask(robot: Any, com: np.ndarray, analysis: str, mass: float) -> np.ndarray:
    A, f = lp_system(robot, com, analysis, mass)
    bounds = np.stack([robot.tension_min, robot.tension_max], axis=1)
    c = np.zeros(A.shape[-1])
    out = np.empty(len(com), dtype=bool)
    for i in range(len(com)):
        res = linprog(c, A_eq=A[i], b_eq=f[i], bounds=bounds, method="highs")
        out[i] = res.status == 0
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--lp-grid", type=int, nargs=3, default=[25, 20, 20])
    parser.add_argument("--mass", type=float, default=500.0)
    parser.add_argument("--large", action="store_true", help="also a 1e7-point grid")
    parser.add_argument("--dask", action="store_true", help="also on a Dask LocalCluster")
    args = parser.parse_args()

    robot = cablesag.load_robot("cogiro")
    mass = args.mass
    grid = grid_of(robot, args.points)
    com = grid.points
    box = np.asarray(robot.bounds)
    nx, ny, nz = args.lp_grid
    lp_grid = Grid(*(np.linspace(box[0, k], box[1, k], n) for k, n in enumerate((nx, ny, nz))))
    lp_com = lp_grid.points
    print(f"CoGiRo, total mass {mass:g} kg, orientation 0, {os.cpu_count()} cores")
    print(
        f"grid: {grid.shape} = {grid.size} points; linprog grid: {lp_grid.shape} = "
        f"{lp_grid.size} points\n"
    )
    rows = []
    for analysis in ("massless", "simplified"):
        wrench_feasible(robot, com[:20_000], mass=mass, analysis=analysis)  # warm up
        t_all, mask = best(lambda a=analysis: wrench_feasible(robot, com, mass=mass, analysis=a))
        t_one, _ = best(
            lambda a=analysis: wrench_feasible(robot, com, mass=mass, analysis=a, workers=1),
            repeat=2,
        )
        ours_lp = wrench_feasible(robot, lp_com, mass=mass, analysis=analysis)
        t_lp, ref = best(lambda a=analysis: linprog_mask(robot, lp_com, a, mass), repeat=1)
        rate, rate1, rate_lp = grid.size / t_all, grid.size / t_one, lp_grid.size / t_lp
        same = int((ours_lp == ref).sum())
        rows.append((analysis, rate, rate1, rate_lp, same, lp_grid.size, mask.mean()))
    head = (
        f"{'analysis':<11} {'cablesag pts/s':>15} {'(1 thread)':>12} {'linprog pts/s':>14} "
        f"{'ratio':>8} {'(1 thread)':>11} {'same mask':>14} {'feasible':>9}"
    )
    print(head)
    print("-" * len(head))
    for analysis, rate, rate1, rate_lp, same, n, frac in rows:
        print(
            f"{analysis:<11} {rate:>15,.0f} {rate1:>12,.0f} {rate_lp:>14,.0f} "
            f"{rate / rate_lp:>7,.0f}x {rate1 / rate_lp:>10,.0f}x {same:>7}/{n:<6} "
            f"{100 * frac:>8.1f}%"
        )

    print(report("one point", "cablesag.wrench_feasible(robot, [[0.0, 0.0, 1.0]])"))
    t_ws, res = best(lambda: compute_workspace(robot, grid, mass=mass, nu_min=0.02), repeat=1)
    print(f"\ncompute_workspace (3 regions + margins, nu_min 0.02): {grid.size / t_ws:,.0f} pts/s")
    if args.dask:
        from distributed import Client, LocalCluster

        ref = wrench_feasible(robot, com, mass=mass)
        with (
            LocalCluster(threads_per_worker=1, processes=True, dashboard_address=None) as lc,
            Client(lc) as client,
        ):
            workers = len(lc.workers)
            wrench_feasible(robot, com[:50_000], mass=mass, scheduler=client)  # start-up
            t_d, got = best(
                lambda: wrench_feasible(robot, com, mass=mass, scheduler=client), repeat=2
            )
        print(
            f"Dask LocalCluster ({workers} workers), simplified: {grid.size / t_d:,.0f} pts/s, "
            f"same mask as in process: {bool(np.array_equal(got, ref))}"
        )
    if args.large:
        big = make_grid(box, grid_of(robot, 10_000_000).spacing("x"))
        t0 = time.perf_counter()
        res = compute_workspace(robot, big, mass=mass, nu_min=0.02, progress=True)
        dt = time.perf_counter() - t0
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
        print(
            f"1e7-point grid {big.shape} = {big.size} points: {dt:.1f} s "
            f"({big.size / dt:,.0f} pts/s), valid {res.count('valid')}, peak RSS {peak:.2f} GiB"
        )


if __name__ == "__main__":
    main()
