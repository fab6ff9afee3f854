"""How the public modules hand batches to the compiled core (flat rows, chunks and threads)
and wrap what comes back.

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
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")

# Items per chunk of a threaded batch: large enough that a thread's start costs nothing, small
# enough that the chunks' temporaries stay in cache.
CHUNK = 1024


class BroadcastError(ValueError):
    """The batch shapes of several inputs do not broadcast together."""


def flat_rows(
    named: dict[str, tuple[np.ndarray, int]],
    *,
    before: Callable[[int], None] | None = None,
) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """Broadcast the batch axes of several inputs and flatten each to 1 or n rows.

    Parameters
    ----------
    named : dict of str to (array, int)
        Each input and the number of its trailing (non-batch) axes, by name (for the error).
    before : callable, optional
        Called with the batch size n before any input is copied to it (a size check).

    Returns
    -------
    batch : tuple of int
        The broadcast batch shape (n = its product).
    arrays : list of ndarray
        Each input as a C-contiguous array of shape (1, *tail) if its batch has one element,
        else (n, *tail).

    Raises
    ------
    BroadcastError
        If the batch shapes do not broadcast, naming every input and its batch shape.
    """
    own = [a.shape[: a.ndim - t] for a, t in named.values()]
    batch = own[0]
    if any(shape != batch for shape in own):
        try:
            batch = np.broadcast_shapes(*own)
        except ValueError as exc:
            listed = ", ".join(f"{k} batch {v}" for k, v in zip(named, own, strict=True))
            raise BroadcastError(f"inputs do not broadcast together: {listed}") from exc
    n = math.prod(batch)
    if before is not None:
        before(n)
    out = []
    for (a, t), shape in zip(named.values(), own, strict=True):
        tail = a.shape[a.ndim - t :]
        if shape == batch:
            rows = a.reshape(n, *tail)
        elif math.prod(shape) == 1:
            rows = a.reshape(1, *tail)
        else:
            rows = np.broadcast_to(a, (*batch, *tail)).reshape(n, *tail)
        out.append(rows if rows.flags.c_contiguous else np.ascontiguousarray(rows))
    return tuple(batch), out


def rows(a: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Rows start:stop of an input of 1 or n rows (a 1-row input serves every chunk)."""
    return a if a.shape[0] == 1 else a[start:stop]


def run_chunks(
    fn: Callable[[int, int], None], n: int, *, chunk: int | None = None, threads: bool = True
) -> None:
    """Call ``fn(start, stop)`` over [0, n) in chunks of ``chunk`` (default `CHUNK`), on the
    threads of a shared pool (one per core) when there are several chunks and ``threads``.

    ``fn`` must write its results into disjoint parts of arrays it owns; exceptions propagate.
    """
    chunk = chunk or CHUNK
    if n <= chunk:
        if n:
            fn(0, n)
        return
    ranges = [(a, min(a + chunk, n)) for a in range(0, n, chunk)]
    if not threads or (os.cpu_count() or 1) == 1:
        for a, b in ranges:
            fn(a, b)
        return
    # One pool shared by every call (starting threads costs milliseconds). A chunk run by a
    # pool thread runs its own chunks in place, so that nested calls cannot deadlock.
    if threading.current_thread().name.startswith(_POOL_PREFIX):
        for a, b in ranges:
            fn(a, b)
        return
    pool = _pool()
    for future in [pool.submit(fn, a, b) for a, b in ranges]:
        future.result()


_POOL_PREFIX = "cablesag-chunk"
_POOL: list[ThreadPoolExecutor] = []
_POOL_LOCK = threading.Lock()


def _pool() -> ThreadPoolExecutor:
    """The shared pool of chunk threads, one per core, made on first use."""
    with _POOL_LOCK:
        if not _POOL:
            workers = os.cpu_count() or 1
            _POOL.append(ThreadPoolExecutor(workers, thread_name_prefix=_POOL_PREFIX))
        return _POOL[0]


def _forget_pool() -> None:
    """A forked child has none of its parent's threads: it makes its own pool if it needs one."""
    global _POOL_LOCK
    _POOL.clear()
    _POOL_LOCK = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool)


def frozen_result(cls: type[T], fields: dict[str, Any]) -> T:
    """A frozen dataclass built from all its fields without its ``__init__``, whose
    per-field ``object.__setattr__`` costs microseconds that a one-pose call notices (a result
    of 21 fields: 7 us, against 1 us). Only for dataclasses without ``__post_init__``."""
    if len(fields) != len(cls.__dataclass_fields__):  # type: ignore[attr-defined]
        missing = set(cls.__dataclass_fields__) ^ set(fields)  # type: ignore[attr-defined]
        raise TypeError(f"{cls.__name__} needs every field, got a mismatch in {sorted(missing)}")
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj
