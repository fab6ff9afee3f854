"""``cablesag cache``: where the compiled kernels are kept, compiling them ahead, clearing them."""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path
from typing import Any

from cablesag.cli._common import HelpFormatter, epilog


def register(subparsers: Any) -> None:
    """Add the ``cache`` sub-command to the ``cablesag`` parser."""
    p = subparsers.add_parser(
        "cache",
        help="the compiled kernels' cache: where it is, compile ahead, clear",
        formatter_class=HelpFormatter,
        description=(
            "cablesag compiles its kernels on first use and keeps the machine code on disk, "
            "so that only the first call after an installation pays for compilation (about a "
            "minute for the inverse kinematics of one pose, a few minutes for everything). "
            "Print where the cache is and what it holds, compile the kernels of the common "
            "calls ahead (--warm), or delete the cache (--clear)."
        ),
        epilog=epilog(
            "The folder: $CABLESAG_CACHE_DIR, else $NUMBA_CACHE_DIR/cablesag, else the user's "
            "cache folder (~/.cache/cablesag); one subfolder per version of the kernels.",
        ),
    )
    what = p.add_mutually_exclusive_group()
    what.add_argument("--info", action="store_true", help="where the cache is (the default)")
    what.add_argument(
        "--warm",
        action="store_true",
        help="compile the kernels of IK, tension distribution, forward statics, the prepared "
        "solvers and the workspace now",
    )
    what.add_argument(
        "--clear",
        action="store_true",
        help="delete the compiled kernels of every version (they compile again on first use)",
    )
    p.set_defaults(func=run)


def _folder_size(path: Path) -> tuple[int, int]:
    """(files, bytes) under ``path``."""
    files = [f for f in path.rglob("*") if f.is_file()]
    return len(files), sum(f.stat().st_size for f in files)


def _versions(root: Path) -> list[Path]:
    """The kernel caches of every version under the cache root."""
    return sorted(p for p in root.glob("numba-*") if p.is_dir()) if root.is_dir() else []


def warm() -> list[tuple[str, float]]:
    """Run each common call once (compiling what it needs); (what, seconds) of each."""
    import numpy as np

    import cablesag
    from cablesag import cables

    robot = cablesag.load_robot("cogiro")
    com = (0.0, 0.0, 1.0)
    coms = np.array([com, (1.0, -1.0, 1.5)])
    quiet = {"nu_warn": np.inf, "eta_warn": np.inf}
    steps: list[tuple[str, Any]] = [
        ("cable models", lambda: [
            cables.model(name).inverse(5.0, -3.0, 200.0, EA=robot.EA[0], w=robot.w[0])
            for name in cables.MODEL_NAMES
        ]),
        ("inverse kinematics, one pose", lambda: [
            cablesag.inverse_kinematics(robot, com=com, model="all", analysis=a, **quiet)
            for a in ("simplified", "massless", "exact")
        ]),
        ("inverse kinematics, a batch", lambda: [
            cablesag.inverse_kinematics(robot, com=coms, model="all", analysis=a, **quiet)
            for a in ("simplified", "massless", "exact")
        ]),
        ("tension distribution", lambda: cablesag.tension_distribution(robot, com=coms)),
        ("prepared solvers", lambda: cablesag.fk_solver(robot)(
            cablesag.ik_solver(robot, model="elastic-catenary", analysis="exact")(com=com).L0
        )),
        ("forward statics", lambda: cablesag.forward_statics(
            robot, cablesag.inverse_kinematics(robot, com=coms, **quiet).L0
        )),
        ("workspace", lambda: cablesag.wrench_feasible(robot, coms)),
    ]  # fmt: skip
    done = []
    for what, step in steps:
        t0 = time.perf_counter()
        step()
        done.append((what, time.perf_counter() - t0))
    return done


def run(args: argparse.Namespace) -> int:
    """Run ``cablesag cache``; returns the exit status."""
    from cablesag._core._jit import cache_dir

    here = cache_dir()
    root = here.parent
    if args.clear:
        gone = _versions(root)
        for folder in gone:
            shutil.rmtree(folder)
        print(f"removed {len(gone)} kernel cache folder(s) under {root}")
        return 0
    if args.warm:
        t0 = time.perf_counter()
        for what, seconds in warm():
            print(f"  {what:32s} {seconds:7.2f} s")
        files, size = _folder_size(here) if here.is_dir() else (0, 0)
        print(
            f"compiled in {time.perf_counter() - t0:.1f} s: {files} files, "
            f"{size / 1e6:.1f} MB in {here}"
        )
        return 0
    files, size = _folder_size(here) if here.is_dir() else (0, 0)
    print(f"kernel cache of this version: {here}")
    print(f"  {files} files, {size / 1e6:.1f} MB" + ("" if files else " (empty: nothing compiled)"))
    others = [p for p in _versions(root) if p != here]
    if others:
        total = sum(_folder_size(p)[1] for p in others)
        print(f"  and {len(others)} folder(s) of other versions, {total / 1e6:.1f} MB "
              f"('cablesag cache --clear' removes every version)")  # fmt: skip
    return 0
