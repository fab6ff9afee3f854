"""Batched elastic-catenary solves against MoorPy's ``catenary`` and a scipy ``fsolve`` loop.

    python benchmarks/bench_cables.py [--n 100000] [--sample 300] [--seed 1] [--no-compile]

On one batch of random cables spanning large robots (x_b 0.05-30 m, z_b -20..20 m, EA 1e4-1e7 N,
w 0.05-20 N/m, L0 0.9-1.2 chord) it times, in the same run:

- cablesag's batched forward solve (L0 -> H, V, stiffness) and inverse solve (H -> L0, V);
- MoorPy's ``catenary`` called in a loop (Tol = 1e-12 m, and its default 1e-6 m), and a plain
  ``scipy.optimize.fsolve`` on Irvine's equations in a loop, both on a random subsample, timed
  per cable and extrapolated to the batch (every figure the best of 3 runs);

and prints cables per second, the ratios against both MoorPy tolerances, the cost of the
batched forward solve in evaluations of Irvine's equations on the batch, and the largest
difference to MoorPy. Then the compiled core's scaling (one thread against all of them),
one pose's 8 cables through the public API and through the core's batch kernel, and the
first call in a fresh process, with an empty kernel cache (compilation) and a warm one.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numba
import numpy as np
from scipy.optimize import fsolve

from cablesag import cables
from cablesag._core import cables as core
from cablesag.cables import irvine
from timing import median_of

os.environ["PYTHONBREAKPOINT"] = "0"  # MoorPy calls breakpoint() on some error paths


def random_cables(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.05, 30.0, n)
    z = rng.uniform(-20.0, 20.0, n)
    return {
        "x_b": x,
        "z_b": z,
        "L0": np.hypot(x, z) * rng.uniform(0.9, 1.2, n),
        "EA": 10.0 ** rng.uniform(4.0, 7.0, n),
        "w": 10.0 ** rng.uniform(math.log10(0.05), math.log10(20.0), n),
    }


def best_time(fn, repeat: int = 3) -> tuple[float, object]:
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def moorpy_loop(c, idx, tol):
    from moorpy.Catenary import catenary

    H = np.full(idx.size, np.nan)
    ok = np.zeros(idx.size, dtype=bool)
    with (
        contextlib.redirect_stdout(io.StringIO()),
        warnings.catch_warnings(),
        np.errstate(all="ignore"),
    ):
        warnings.simplefilter("ignore")
        for j, i in enumerate(idx):
            x, z, L0 = float(c["x_b"][i]), float(c["z_b"][i]), float(c["L0"][i])
            try:
                fAH, _, _, _, info = catenary(
                    x, z, L0, float(c["EA"][i]), float(c["w"][i]),
                    CB=-(abs(z) + 2.0 * L0 + 1.0), Tol=tol, MaxIter=200,
                )  # fmt: skip
            except Exception:  # MoorPy's failure paths raise
                continue
            good = info.get("ProfileType") == 1 and info["catenary"].get("success", False)
            H[j], ok[j] = fAH, good
    return H, ok


def fsolve_loop(c, idx):
    """Plain fsolve on Irvine's equations per cable, from the Peyrot-Goulois guess."""
    H = np.full(idx.size, np.nan)
    with np.errstate(all="ignore"):
        for j, i in enumerate(idx):
            x, z, L0, EA, w = (float(c[k][i]) for k in ("x_b", "z_b", "L0", "EA", "w"))
            chord = math.hypot(x, z)
            lam = 0.2 if L0 <= chord else math.sqrt(3.0 * ((L0 * L0 - z * z) / (x * x) - 1.0))
            h0, v0 = max(0.5 * w * x / lam, 1e-6), 0.5 * w * (z / math.tanh(lam) + L0)

            def f(p, x=x, z=z, L0=L0, EA=EA, w=w):
                h, v = abs(p[0]), p[1]
                b = v - w * L0
                ex = h * L0 / EA + h / w * (math.asinh(v / h) - math.asinh(b / h)) - x
                ez = (v * L0 - 0.5 * w * L0 * L0) / EA + (math.hypot(h, v) - math.hypot(h, b)) / w
                return [ex, ez - z]

            p, _, ier, _ = fsolve(f, [h0, v0], full_output=True, xtol=1e-12)
            if ier == 1:
                H[j] = abs(p[0])
    return H


def scaling(c, f) -> None:
    """Batch kernels on one thread and on all of them (numba.set_num_threads)."""
    n = c["x_b"].size
    args = [c[k] for k in ("x_b", "z_b", "L0", "EA", "w")]
    H = np.ascontiguousarray(f.H)
    none = np.empty(0)
    kernels = [
        ("elastic-catenary forward", lambda: core.elastic_catenary_forward_batch(
            *args, none, none, 1e-10, 50)),
        ("elastic-catenary inverse", lambda: core.elastic_catenary_inverse_batch(
            args[0], args[1], H, args[3], args[4])),
        ("hefty r1-r3 inverse at once", lambda: core.hefty_inverse_batch(
            args[0], args[1], H, args[3], args[4], 3)),
        ("catenary inverse", lambda: core.catenary_inverse_batch(args[0], args[1], H, args[4])),
        ("irvine evaluation", lambda: core.irvine_batch(H, f.V, args[2], args[3], args[4])),
    ]  # fmt: skip
    threads = numba.get_num_threads()
    print(f"compiled core on {n} cables: one thread against {threads} (speed-up)")
    for name, fn in kernels:
        numba.set_num_threads(1)
        t1, _ = best_time(fn)
        numba.set_num_threads(threads)
        tn, _ = best_time(fn)
        print(f"  {name:30s} {n / t1:10.3g} -> {n / tn:10.3g} cables/s  ({t1 / tn:.2f}x)")


def one_pose(seed: int) -> None:
    """8 cables of CoGiRo's size (one pose) through the public API and the core."""
    rng = np.random.default_rng(seed)
    x, z = rng.uniform(2.0, 15.0, 8), rng.uniform(-6.0, -1.0, 8)
    H = rng.uniform(200.0, 2000.0, 8)
    EA, w = 287178.5, 0.62784  # the paper's cable
    EAs, ws = np.full(8, EA), np.full(8, w)
    ec = cables.model("elastic-catenary")
    L0 = ec.inverse(x, z, H, EA=EA, w=w).L0
    none = np.empty(0)
    rows = [
        ("elastic-catenary inverse (public)", lambda: ec.inverse(x, z, H, EA=EA, w=w)),
        ("elastic-catenary forward (public)", lambda: ec.forward(x, z, L0, EA=EA, w=w)),
        ("hefty-r2 inverse (public)", lambda: cables.model("hefty-r2").inverse(
            x, z, H, EA=EA, w=w)),
        ("elastic-catenary inverse, inverse_unchecked", lambda: ec.inverse_unchecked(
            x, z, H, EAs, ws)),
        ("elastic-catenary inverse, core batch kernel", lambda: core.elastic_catenary_inverse_batch(
            x, z, H, EAs, ws)),
        ("elastic-catenary forward, core batch kernel", lambda: core.elastic_catenary_forward_batch(
            x, z, L0, EAs, ws, none, none, 1e-10, 50)),
    ]  # fmt: skip
    print("one pose (8 cables of CoGiRo's size), median of 2000 calls")
    for name, fn in rows:
        print(f"  {name:46s} {median_of(fn, 2000, warmup=1) * 1e6:8.1f} us")


_FIRST_CALL = """
import time
t0 = time.perf_counter()
import numpy as np
from cablesag import cables
t1 = time.perf_counter()
x = np.linspace(2.0, 15.0, 8); z = -0.4 * x; H = 100.0 * x
ec = cables.model("elastic-catenary")
ec.forward(x, z, 1.01 * np.hypot(x, z), EA=287178.5, w=0.62784)
ec.inverse(x, z, H, EA=287178.5, w=0.62784)
t2 = time.perf_counter()
for name in cables.MODEL_NAMES:
    m = cables.model(name)
    m.inverse(x, z, H, EA=287178.5, w=0.62784)
    if m.has_forward:
        m.forward(x, z, 1.01 * np.hypot(x, z), EA=287178.5, w=0.62784)
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
"""


def first_call() -> None:
    """A fresh process: import, the elastic catenary's forward and inverse, then every other
    model, with an empty kernel cache (compilation) and again with the cache it left."""
    print("first call in a fresh process [s]: import | elastic catenary fwd + inv | all others")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "CABLESAG_CACHE_DIR": cache}
        for label in ("cold (empty cache)", "warm (cache on disk)"):
            t0 = time.perf_counter()
            out = subprocess.run(
                [sys.executable, "-c", _FIRST_CALL], env=env, capture_output=True, text=True
            )
            wall = time.perf_counter() - t0
            if out.returncode:
                print(f"  {label}: failed\n{out.stderr}")
                return
            t_import, t_ec, t_rest = (float(v) for v in out.stdout.split())
            print(
                f"  {label:22s} {t_import:6.2f} | {t_ec:6.2f} | {t_rest:6.2f}   "
                f"(process wall time {wall:.2f})"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="cables in the batch")
    parser.add_argument("--sample", type=int, default=300, help="cables timed in the loops")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--no-compile", action="store_true", help="skip the fresh-process first-call timing"
    )
    args = parser.parse_args()

    c = random_cables(args.n, args.seed)
    model = cables.model("elastic-catenary")
    kw = {"EA": c["EA"], "w": c["w"]}

    t_fwd, f = best_time(lambda: model.forward(c["x_b"], c["z_b"], c["L0"], **kw))
    assert isinstance(f, cables.ForwardResult)
    t_inv, inv = best_time(lambda: model.inverse(c["x_b"], c["z_b"], f.H, **kw))
    assert isinstance(inv, cables.InverseResult)
    t_eval, _ = best_time(lambda: irvine(f.H, f.V, c["L0"], c["EA"], c["w"]))

    rng = np.random.default_rng(args.seed + 1)
    idx = rng.choice(args.n, size=min(args.sample, args.n), replace=False)
    moorpy_loop(c, idx[:3], 1e-6)  # (MoorPy's import, outside the timing)
    # the loops as cablesag's solves: the best of 3 runs
    t_mp, (h_mp, ok_mp) = best_time(lambda: moorpy_loop(c, idx, 1e-12))
    t_mp6, _ = best_time(lambda: moorpy_loop(c, idx, 1e-6))
    t_fs, h_fs = best_time(lambda: fsolve_loop(c, idx))
    t_mp, t_mp6, t_fs = (t / idx.size for t in (t_mp, t_mp6, t_fs))

    n = args.n
    rate_fwd = n / t_fwd
    rate_inv = n / t_inv
    print(f"elastic catenary, batch of {n} random cables (seed {args.seed})")
    print(f"  converged forward {f.converged.mean():.6f}, inverse {inv.converged.mean():.6f}")
    head = f"  {'solver':44s} {'cables/s':>12s} {'vs MoorPy':>10s} {'vs MoorPy':>10s}"
    print(f"{head} {'vs fsolve':>10s}")
    print(f"  {'':44s} {'':>12s} {'Tol 1e-12':>10s} {'Tol 1e-6':>10s}")
    rows = [
        ("cablesag forward (batched, with stiffness)", rate_fwd),
        ("cablesag inverse (batched)", rate_inv),
        ("MoorPy catenary loop, Tol 1e-12 m", 1.0 / t_mp),
        ("MoorPy catenary loop, Tol 1e-6 m (default)", 1.0 / t_mp6),
        ("scipy fsolve loop on Irvine's equations", 1.0 / t_fs),
    ]
    for name, rate in rows:
        print(
            f"  {name:44s} {rate:12.4g} {rate * t_mp:10.1f} {rate * t_mp6:10.1f} "
            f"{rate * t_fs:10.1f}"
        )
    print(
        f"  (loops timed on {idx.size} cables and extrapolated; MoorPy counted "
        f"{ok_mp.mean():.1%} of them as exact catenaries)"
    )
    print("cost of the batched forward solve, in evaluations of Irvine's equations on the batch")
    print(f"  element evaluations / batch size: {f.iterations.sum() / n:.2f}")
    print(f"  largest iteration count: {int(f.iterations.max())}")
    print(f"  time / time of one batched evaluation of irvine(): {t_fwd / t_eval:.2f}")
    print(f"  iteration histogram: {np.bincount(f.iterations.ravel()).tolist()}")
    ok = ok_mp & np.isfinite(h_mp)
    rel = np.abs(f.H[idx][ok] - h_mp[ok]) / f.H[idx][ok]
    fs = np.isfinite(h_fs)
    rel_fs = np.abs(f.H[idx][fs] - h_fs[fs]) / f.H[idx][fs]
    print(f"largest |H - H_MoorPy|/H: {rel.max():.2e} (median {np.median(rel):.1e})")
    print(f"largest |H - H_fsolve|/H: {rel_fs.max():.2e} (fsolve converged on {fs.mean():.1%})")
    scaling(c, f)
    one_pose(args.seed)
    if not args.no_compile:
        first_call()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} (1 min)")


if __name__ == "__main__":
    main()
