"""Straight cables over swivel pulleys: the compiled kernels against CASPR's steps in numpy.

    python benchmarks/bench_pulleys.py [--poses 100000] [--sample 2000] [--seed 1] [--cold]

On random poses of cogiro-pulleys (platform origin in x -5..5, y -3.5..3.5, z 0.2..3 m,
angles up to 0.2 rad) it times, in the same run:

- cablesag's batch kernels (`_core.pulleys.straight_exits`, on every core, and
  `straight_exits_serial`), without and with the derivatives d(exit point)/dB, and one pose
  (8 cables) through the one-core kernel and through the public `pulleys.straight_exits`;
- CASPR's construction (``BaseRotatingPulleyAttachment``: cross products for the plane, the
  tangent point from rho = r / |B - C|, the wrap from the angle between the radii) as a user
  would port it: a loop over the cables with numpy on 3-vectors (timed on ``--sample`` cables
  and extrapolated), and the same steps vectorised over the whole batch;

and prints cables per second, the ratios, the first call's cost (compilation, or loading the
on-disk cache; ``--cold`` compiles into a fresh cache folder) and the largest difference to
the baselines.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# CASPR's steps for one cable: the reference the tests use.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from references.pulley_ref import caspr_exit


def caspr_vectorised(A, e, r, B):
    """The same steps on (N, m, 3) arrays."""
    A = np.broadcast_to(A, B.shape)
    e = np.broadcast_to(e, B.shape)
    n_plane = np.cross(e, B - A)
    n_unit = n_plane / np.linalg.norm(n_plane, axis=-1, keepdims=True)
    v_fc = np.cross(n_plane, e)
    C = A + r[:, None] * v_fc / np.linalg.norm(v_fc, axis=-1, keepdims=True)
    BC = B - C
    rho = (r / np.linalg.norm(BC, axis=-1))[..., None]
    X = C + rho**2 * BC - rho * np.sqrt(1.0 - rho**2) * np.cross(n_unit, BC)
    u, v = A - C, X - C
    wrap = np.arctan2(
        np.einsum("...i,...i", np.cross(u, v), n_unit), np.einsum("...i,...i", u, v)
    ) % (2.0 * math.pi)
    return X, wrap


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=100_000)
    parser.add_argument("--sample", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cold", action="store_true", help="compile into a fresh cache folder")
    args = parser.parse_args()
    if args.cold:
        os.environ["CABLESAG_CACHE_DIR"] = tempfile.mkdtemp(prefix="cablesag-bench-")

    # (imported once the cache folder is set: cablesag fixes it on import)
    from bench_workspace import best
    from cablesag import geometry, pulleys
    from cablesag._core import pulleys as kernels
    from cablesag.robot import load_robot

    robot = load_robot("cogiro-pulleys")
    rng = np.random.default_rng(args.seed)
    position = rng.uniform([-5.0, -3.5, 0.2], [5.0, 3.5, 3.0], (args.poses, 3))
    euler = rng.uniform(-0.2, 0.2, (args.poses, 3))
    B = np.ascontiguousarray(geometry.cable_geometry(robot, position, euler).B)
    A = np.ascontiguousarray(robot.anchors)
    E = np.ascontiguousarray(robot.pulleys.entry)
    r = np.ascontiguousarray(robot.pulleys.radius)
    n = B.shape[0] * robot.m
    one = np.ascontiguousarray(B[:1])

    t0 = time.perf_counter()
    kernels.straight_exits_serial(A, E, r, one, True)
    first_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    kernels.straight_exits(A, E, r, one, True)
    first_parallel = time.perf_counter() - t0

    rows = []
    for name, kernel in (
        ("all cores", kernels.straight_exits),
        ("one core", kernels.straight_exits_serial),
    ):
        for derivatives in (False, True):
            t, out = best(lambda k=kernel, d=derivatives: k(A, E, r, B, d))
            rows.append((f"cablesag {name}{', with d/dB' if derivatives else ''}", n / t))
            if name == "all cores" and not derivatives:
                ours = out
    t_loop = best(
        lambda: [kernels.straight_exits_serial(A, E, r, one, False) for _ in range(1000)]
    )[0]
    t_public = best(lambda: [pulleys.straight_exits(robot, one[0]) for _ in range(1000)])[0]

    flat_B = B.reshape(-1, 3)
    idx = rng.choice(n, size=min(args.sample, n), replace=False)
    cable = idx % robot.m
    t_caspr, caspr = best(
        lambda: [caspr_exit(A[i], E[i], r[i], flat_B[k]) for k, i in zip(idx, cable, strict=True)],
        repeat=1,
    )
    t_vec, (X_vec, wrap_vec) = best(lambda: caspr_vectorised(A, E, r, B))
    caspr_rate = len(idx) / t_caspr
    rows.append(("CASPR's steps, numpy loop per cable", caspr_rate))
    rows.append(("CASPR's steps, numpy vectorised", n / t_vec))

    exit_ours, wrap_ours = ours[2].reshape(-1, 3), ours[3].reshape(-1)
    err_loop = max(np.abs(exit_ours[k] - X).max() for k, (X, _, _) in zip(idx, caspr, strict=True))
    err_vec = np.abs(ours[2] - X_vec).max()
    err_wrap = np.abs(wrap_ours - wrap_vec.reshape(-1)).max()

    print(f"straight cables over pulleys, cogiro-pulleys, {args.poses} poses = {n} cables")
    how = "compiled" if args.cold else "compiled, or loaded from the on-disk cache"
    print(
        f"  first call (one pose): one core {first_serial * 1e3:.1f} ms, all cores "
        f"{first_parallel * 1e3:.1f} ms ({how})"
    )
    print(
        f"  one pose (8 cables): kernel {t_loop * 1e3:.1f} us, public straight_exits "
        f"{t_public * 1e3:.1f} us"
    )
    print(f"  {'solver':48s} {'cables/s':>12s} {'vs numpy loop':>14s} {'vs numpy vectorised':>20s}")
    for label, rate in rows:
        print(f"  {label:48s} {rate:12.3g} {rate / caspr_rate:14.0f} {rate / (n / t_vec):20.1f}")
    print(
        f"  largest difference to CASPR's steps: exit points {max(err_loop, err_vec):.2g} m, "
        f"wraps {err_wrap:.2g} rad"
    )
    print(f"  load average during the run: {', '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
