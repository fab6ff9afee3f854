"""Benchmark: calibration by implicit-differentiation Jacobians, against finite differences.

Run: ``python benchmarks/bench_calibration.py``.

What is timed, in the same run, on CoGiRo:

- ``cablesag.calibrate`` of EA on the measured Table I poses (12 states, soft_l1), without
  and with the leave-one-pose-out cross-validation;
- ``cablesag.calibrate`` of EA, eight length offsets and two anchor heights (11 parameters)
  on 40 synthetic poses with 0.5 mm noise;
- the baseline a user would otherwise write: ``scipy.optimize.least_squares`` (same loss,
  same scaled parameters, same start) on the same residual (one batched ``forward_statics``
  per evaluation of robots perturbed through ``Robot.replace``), with a finite-difference
  Jacobian (``jac="2-point"``: one more batched forward statics per parameter). The estimates
  of the two are compared as a check.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.optimize import least_squares

import cablesag
from cablesag.calibration import CalibrationWarning, read_measurements
from cablesag.studies.calibration import table1_measurements_file
from timing import best_of

QUIET = {"nu_warn": math.inf, "eta_warn": math.inf}


def fd_baseline(robot, L0, measured, mass, params, guess):
    """least_squares with a 2-point Jacobian on forward statics of hand-built robots."""
    size = float(np.max(np.ptp(robot.anchors, axis=0)))
    m = robot.m

    def build(u):
        k = 0
        EA = float(robot.EA[0]) * (1.0 + u[k])
        k += 1
        offsets = np.zeros(m)
        anchors = np.array(robot.anchors)
        if "length_offset" in params:
            offsets = 0.01 * size * u[k : k + m]
            k += m
        for i in (0, m - 1) if any(p.startswith("anchors") for p in params) else ():
            anchors[i, 2] += 0.01 * size * u[k]
            k += 1
        return robot.replace(EA=EA, anchors=anchors), offsets

    def residual(u):
        r, offsets = build(u)
        fk = cablesag.forward_statics(r, L0 + offsets, mass=mass, guess_com=guess)
        return (fk.com - measured).ravel()

    n = 1 + (m if "length_offset" in params else 0) + (2 if len(params) > 2 else 0)
    res = least_squares(
        residual,
        np.zeros(n),
        jac="2-point",
        loss="soft_l1",
        f_scale=0.01,
        xtol=1e-10,
        ftol=1e-12,
        gtol=1e-10,
        bounds=(np.r_[-0.999, np.full(n - 1, -np.inf)], np.inf),  # EA > 0, as calibrate
    )
    return float(robot.EA[0]) * (1.0 + res.x[0]), res.nfev + res.njev * n


def timed(fn, repeat=3):
    """The result of ``fn()`` (a first call that compiles what it needs) and the best wall
    time [s] of ``repeat`` further calls."""
    out = fn()
    return best_of(fn, repeat), out


def main() -> None:
    robot = cablesag.load_robot("cogiro")
    meas = read_measurements(table1_measurements_file(), robot)
    args = meas.arguments()
    t1, r1 = timed(lambda: cablesag.calibrate(robot, **args, cross_validate=False))
    t2, r2 = timed(lambda: cablesag.calibrate(robot, **args))
    tb, (EA_b, nfk_b) = timed(
        lambda: fd_baseline(
            robot, meas.L0, meas.measured_com, meas.mass, ("EA",), meas.commanded_com
        )
    )
    print("Table I, EA (12 states)")
    print(f"  calibrate, no cross-validation : {t1 * 1e3:8.1f} ms, {r1.nfev} forward solves")
    print(f"  calibrate, leave one pose out  : {t2 * 1e3:8.1f} ms, {r2.nfev} forward solves")
    print(f"  least_squares, 2-point Jacobian: {tb * 1e3:8.1f} ms, {nfk_b} forward solves")
    print(f"  ratio baseline / calibrate     : {tb / t1:8.2f}")
    print(f"  EA {r1.values['EA']:.6g} N, baseline {EA_b:.6g} N")

    rng = np.random.default_rng(1)
    com = rng.uniform([-4, -3, 0.5], [4, 3, 2.0], size=(60, 3))
    ik = cablesag.inverse_kinematics(robot, com=com, mass=210.0, model="hefty-r2", **QUIET)
    ok = np.flatnonzero(np.asarray(ik.feasible))[:40]
    com, L0 = com[ok], np.asarray(ik.L0)[ok]
    anchors = np.array(robot.anchors)
    anchors[[0, 7], 2] += [0.01, -0.014]
    offsets = rng.normal(0.0, 0.01, 8)
    true = robot.replace(EA=0.55 * robot.EA, anchors=anchors)
    exact = cablesag.forward_statics(true, L0 + offsets, mass=210.0, guess_com=com).com
    measured = exact + rng.normal(0.0, 5e-4, exact.shape)
    params = ("EA", "length_offset", "anchors[0,7].z")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)
        t3, r3 = timed(
            lambda: cablesag.calibrate(
                robot,
                L0=L0,
                measured_com=measured,
                mass=210.0,
                params=params,
                guess_com=com,
                cross_validate=False,
            )
        )
    tb3, (EA_b3, nfk_b3) = timed(lambda: fd_baseline(robot, L0, measured, 210.0, params, com))
    print("Synthetic, 40 poses, EA + 8 length offsets + 2 anchor heights (11 parameters)")
    print(f"  calibrate                      : {t3 * 1e3:8.1f} ms, {r3.nfev} forward solves")
    print(f"  least_squares, 2-point Jacobian: {tb3 * 1e3:8.1f} ms, {nfk_b3} forward solves")
    print(f"  ratio baseline / calibrate     : {tb3 / t3:8.2f}")
    print(
        f"  EA {r3.values['EA']:.6g} +/- {r3.std['EA']:.2g} N, baseline {EA_b3:.6g} N, "
        f"true {0.55 * float(robot.EA[0]):.6g} N"
    )


if __name__ == "__main__":
    main()
