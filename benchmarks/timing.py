"""The benchmarks' timing helpers (one copy for every ``bench_*.py``).

- `best_of`: the best wall time of repeated calls (a batch: the machine's jitter hidden);
- `median_of`: the median of repeated calls after a warm-up (what one call costs a user who
  calls it again and again);
- `per_call`: each call's own time over a sequence of different inputs (poses along a
  trajectory, random poses), for medians and percentiles.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np


def best_of(fn: Callable[[], object], repeat: int) -> float:
    """Best wall time of ``repeat`` calls [s]."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def median_of(fn: Callable[[], object], repeat: int, warmup: int = 20) -> float:
    """Median wall time of ``repeat`` calls after ``warmup`` ones [s]."""
    return float(np.median(per_call(lambda _: fn(), repeat, warmup)))


def per_call(fn: Callable[[int], object], n: int, warmup: int = 20) -> np.ndarray:
    """Wall time [s] of each of ``fn(0)`` ... ``fn(n - 1)`` (n,), after ``warmup`` calls of
    ``fn(0)`` ... (not timed)."""
    for k in range(min(warmup, n)):
        fn(k)
    times = np.empty(n)
    clock = time.perf_counter
    for k in range(n):
        t0 = clock()
        fn(k)
        times[k] = clock() - t0
    return times


def summary(times: np.ndarray) -> str:
    """Median and 99th percentile of per-call times [s], in microseconds."""
    return f"median {np.median(times) * 1e6:7.1f} us, p99 {np.percentile(times, 99) * 1e6:7.1f} us"
