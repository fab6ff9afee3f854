"""How the public modules hand batches to the compiled core: flat rows, chunks and threads.

The core's batch kernels take each input with 1 row (shared by every item of the batch) or n
rows, so that a single orientation, mass or bound set is never copied n times; `flat_rows`
builds those arrays from inputs whose leading axes broadcast. The kernels release the GIL:
`run_chunks` runs one over a large batch in chunks on threads, so that every core works and
the kernels need no parallel launch of their own (safe under any numba threading layer, and
from any thread).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

# Items per chunk of a threaded batch: large enough that a thread's start costs nothing, small
# enough that the chunks' temporaries stay in cache.
CHUNK = 4096


def flat_rows(
    named: dict[str, tuple[np.ndarray, int]],
) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """Broadcast the batch axes of several inputs and flatten each to 1 or n rows.

    Parameters
    ----------
    named : dict of str to (array, int)
        Each input and the number of its trailing (non-batch) axes, by name (for the error).

    Returns
    -------
    batch : tuple of int
        The broadcast batch shape (n = its product).
    arrays : list of ndarray
        Each input as a C-contiguous array of shape (1, *tail) if its batch has one element,
        else (n, *tail).

    Raises
    ------
    ValueError
        If the batch shapes do not broadcast, naming every input and its batch shape.
    """
    own = {k: a.shape[: a.ndim - t] for k, (a, t) in named.items()}
    shapes = set(own.values())
    try:
        batch = shapes.pop() if len(shapes) == 1 else np.broadcast_shapes(*own.values())
    except ValueError as exc:
        listed = ", ".join(f"{k} batch {v}" for k, v in own.items())
        raise ValueError(f"inputs do not broadcast together: {listed}") from exc
    n = math.prod(batch)
    out = []
    for (a, t), shape in zip(named.values(), own.values(), strict=True):
        tail = a.shape[a.ndim - t :]
        if math.prod(shape) == 1 and n != 1:
            rows = a.reshape(1, *tail)
        elif shape == batch:
            rows = a.reshape(n, *tail)
        else:
            rows = np.broadcast_to(a, (*batch, *tail)).reshape(n, *tail)
        out.append(rows if rows.flags.c_contiguous else np.ascontiguousarray(rows))
    return tuple(batch), out


def rows(a: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Rows start:stop of an input of 1 or n rows (a 1-row input serves every chunk)."""
    return a if a.shape[0] == 1 else a[start:stop]


def run_chunks(
    fn: Callable[[int, int], None], n: int, *, chunk: int | None = None, workers: int | None = None
) -> None:
    """Call ``fn(start, stop)`` over [0, n) in chunks, on threads when there are several.

    ``fn`` must write its results into disjoint parts of arrays it owns; exceptions propagate.
    ``chunk`` defaults to `CHUNK`, ``workers`` to the number of cores.
    """
    chunk = chunk or CHUNK
    if n <= chunk:
        if n:
            fn(0, n)
        return
    ranges = [(a, min(a + chunk, n)) for a in range(0, n, chunk)]
    threads = min(workers or os.cpu_count() or 1, len(ranges))
    if threads == 1:
        for a, b in ranges:
            fn(a, b)
        return
    with ThreadPoolExecutor(threads) as pool:
        for future in [pool.submit(fn, a, b) for a, b in ranges]:
            future.result()
