"""Run every benchmark of cablesag, one after the other, in this interpreter.

    python benchmarks/run.py            # all of them
    python benchmarks/run.py cables ik  # only bench_cables.py and bench_ik.py

Each ``bench_*.py`` prints its own table: throughput and the ratios against MoorPy, scipy and
per-pose baselines measured in the same run (absolute times on shared machines are noisy; the
ratios are what to compare).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main(argv: list[str]) -> int:
    names = argv or sorted(p.stem.removeprefix("bench_") for p in HERE.glob("bench_*.py"))
    failed = []
    for name in names:
        script = HERE / f"bench_{name}.py"
        if not script.is_file():
            print(f"no benchmark named {name!r} (looked for {script})", file=sys.stderr)
            return 2
        print(f"\n=== {script.name} ===", flush=True)
        if subprocess.call([sys.executable, str(script)]) != 0:
            failed.append(name)
    if failed:
        print(f"\nfailed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
