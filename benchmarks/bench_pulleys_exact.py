"""The exact analysis and forward statics over swivel pulleys against the point model, one pose.

    python benchmarks/bench_pulleys_exact.py [--repeat 200]

Times, in the same run, on cogiro-pulleys and on the same robot without pulleys (cogiro's
point model) at the 12 Table I poses (210 kg):

- one pose's exact inverse kinematics (``inverse_kinematics(..., model="elastic-catenary",
  analysis="exact")``, one centre of mass per call) and a batch of the 12;
- one pose's forward statics from the workspace centre (``forward_statics`` of one set of
  lengths, the straight-chord predictor and Newton) and a batch of the 12;
- ``fk_solver``'s tracker along a path of 1 mm steps (warm-started from its last answer);

and prints the median time per pose and the ratio pulleys / point, with the machine's load.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from references.paper import TABLE_I_COM, TABLE_I_MASS


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200)
    args = parser.parse_args()
    import cablesag
    from cablesag.kinematics.forward import fk_solver
    from cablesag.kinematics.inverse import CableModelValidityWarning

    warnings.simplefilter("ignore", CableModelValidityWarning)
    pulley = cablesag.load_robot("cogiro-pulleys")
    robots = {"point": pulley.without_pulleys(), "pulleys": pulley}
    rows: dict[str, dict[str, float]] = {}
    for name, robot in robots.items():
        ik = cablesag.inverse_kinematics(robot, com=TABLE_I_COM, mass=TABLE_I_MASS,
                                         model="elastic-catenary", analysis="exact")  # fmt: skip
        cablesag.forward_statics(robot, ik.L0[0], mass=TABLE_I_MASS)  # (compiled, cached)
        k = iter(range(10**9))

        def one_ik(robot=robot, k=k):
            cablesag.inverse_kinematics(robot, com=TABLE_I_COM[next(k) % 12], mass=TABLE_I_MASS,
                                        model="elastic-catenary", analysis="exact")  # fmt: skip

        def one_fk(robot=robot, L0=ik.L0, k=k):
            cablesag.forward_statics(robot, L0[next(k) % 12], mass=TABLE_I_MASS)

        track = fk_solver(robot, mass=TABLE_I_MASS)
        path = cablesag.inverse_kinematics(
            robot, com=TABLE_I_COM[0] + np.linspace(0.0, 1.0, 1001)[:, None] * [1.0, 0.0, 0.0],
            mass=TABLE_I_MASS, model="elastic-catenary", analysis="exact",
        ).L0  # fmt: skip
        track(path[0])
        j = iter(range(1, 10**9))

        def tracked(track=track, path=path, j=j):
            track(path[next(j) % 1001])

        def batch_ik(robot=robot):
            cablesag.inverse_kinematics(robot, com=TABLE_I_COM, mass=TABLE_I_MASS,
                                        model="elastic-catenary", analysis="exact")  # fmt: skip

        def batch_fk(robot=robot, L0=ik.L0):
            cablesag.forward_statics(robot, L0, mass=TABLE_I_MASS)

        few = max(args.repeat // 10, 5)
        rows[name] = {
            "exact IK, one pose": median_time(one_ik, args.repeat),
            "exact IK, 12 poses (per pose)": median_time(batch_ik, few) / 12,
            "FK, one pose": median_time(one_fk, args.repeat),
            "FK, 12 poses (per pose)": median_time(batch_fk, few) / 12,
            "fk_solver, 1 mm steps": median_time(tracked, args.repeat),
        }
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, {os.cpu_count()} cores")
    print(f"{'per pose':34s} {'point [ms]':>11s} {'pulleys [ms]':>13s} {'ratio':>7s}")
    for key in rows["point"]:
        a, b = rows["point"][key], rows["pulleys"][key]
        print(f"{key:34s} {1e3 * a:11.3f} {1e3 * b:13.3f} {b / a:7.2f}")


if __name__ == "__main__":
    main()
