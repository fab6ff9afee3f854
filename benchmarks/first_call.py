"""The first call's cost: a fresh process with an empty kernel cache (it compiles) and again
with the cache it filled (it loads the compiled kernels), as a user meets them.

Used by the ``bench_*.py`` scripts: ``first_call(code)`` runs ``code`` (Python statements that
use ``robot``, the built-in CoGiRo) twice in fresh interpreters and returns the wall times of
import + load + the code, cold and warm [s].
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

_PRELUDE = "import numpy as np\nimport cablesag\nrobot = cablesag.load_robot('cogiro')\n"


def first_call(code: str) -> tuple[float, float]:
    """(cold, warm) wall time [s] of a fresh process running ``code`` after the prelude."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "CABLESAG_CACHE_DIR": cache}
        times = []
        for _ in range(2):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", _PRELUDE + code], env=env, check=True)
            times.append(time.perf_counter() - t0)
    return times[0], times[1]


def report(what: str, code: str) -> str:
    """One line: the cold and warm first call of ``code``."""
    cold, warm = first_call(code)
    return f"first call in a fresh process ({what}): {cold:.1f} s compiling, {warm:.2f} s cached"
