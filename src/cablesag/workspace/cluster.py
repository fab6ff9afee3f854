"""Workspace sweeps on a Dask cluster (the optional ``dask`` extra).

Chunks of the grid become Dask tasks; each task runs the same in-process code on a whole
number of chunks, so the masks and margins are identical to an in-process run.  The workers
only receive the robot, the requirements and the grid's axes (for a `Grid`) or their slice of
the points: a grid of 1e7 points is never shipped point by point.

``scheduler`` is an address (``"tcp://10.0.0.5:8786"``, what ``dask scheduler`` prints), a
``distributed.Client`` already connected, or ``"local"`` for a ``LocalCluster`` on this
machine (one single-threaded worker process per core, its scheduler's HTTP server on a free
port of 127.0.0.1), closed afterwards.  The
worker processes of a ``LocalCluster`` import the main script again, so a script that uses
``"local"`` must run the sweep under ``if __name__ == "__main__":``; without it the sweep is
refused with a message naming the line.

What can go wrong, and what it gives:

- an address where no Dask scheduler answers (nothing listening, an HTTP server, the
  dashboard's port, a socket that accepts and never answers, one that sends garbage): a
  ``ValueError`` naming the address within `CONNECT_TIMEOUT` seconds;
- workers lost during the sweep: their tasks run again on the others, with the same results;
  when every worker is gone (its tasks lost, or no worker for `CONNECT_TIMEOUT` seconds) or the
  scheduler goes away: a `ClusterError` saying how far the sweep got.
"""

from __future__ import annotations

import ast
import asyncio
import concurrent.futures
import logging
import multiprocessing
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np

from cablesag._validation import FloatArray
from cablesag.workspace.grid import Grid

__all__ = ["CONNECT_TIMEOUT", "LOCAL", "ClusterError", "client_for", "map_ranges"]

LOCAL = "local"
#: Seconds within which a scheduler must complete the connection (its Dask handshake and the
#: client's registration), and for which a sweep may have no worker before it gives up.
CONNECT_TIMEOUT = 20.0
# How often a waiting sweep checks that it still has workers [s].
_POLL = 1.0
_LOOPBACK = "127.0.0.1"
# Task states that do not change any more ("lost" does: the task runs again).
_FINAL = ("finished", "error", "cancelled")


class ClusterError(ConnectionError):
    """The Dask cluster failed during a sweep: its workers or its scheduler were lost.

    A ``ConnectionError`` (an ``OSError``): the machines failed, not the input.
    """


def _distributed() -> Any:
    """Import ``dask.distributed`` or say how to install it."""
    try:
        import distributed
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "running the workspace sweep on Dask needs the optional 'dask' extra: "
            "pip install 'cablesag[dask]' (dask[distributed])"
        ) from exc
    return distributed


def _in_thread(call: Any, timeout: float) -> tuple[bool, Any, BaseException | None]:
    """Run ``call()`` in a daemon thread for at most ``timeout`` seconds: (done, result,
    error). A call still running then is abandoned (it holds no lock of ours)."""
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["result"] = call()
        except BaseException as exc:  # handed to the caller
            box["error"] = exc

    thread = threading.Thread(target=target, name="cablesag-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        return False, None, None
    return True, box.get("result"), box.get("error")


def _not_a_scheduler(address: str, why: str) -> ValueError:
    return ValueError(
        f"scheduler {address!r}: no Dask scheduler answered there ({why}); give the address "
        "that 'dask scheduler' prints (tcp://host:8786, not the dashboard's port), or 'local'"
    )


def _handshake(address: str, timeout: float) -> None:
    """Open one Dask connection to ``address`` and close it: the scheduler must complete
    Dask's handshake within ``timeout`` seconds (a ValueError naming the address if not)."""
    from distributed.comm import connect

    async def probe() -> None:
        comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        await comm.close()

    # In a thread of its own: an event loop may already run in this one (a notebook).
    done, _, error = _in_thread(lambda: asyncio.run(probe()), timeout + 1.0)
    if not done or isinstance(error, TimeoutError):
        raise _not_a_scheduler(address, f"no Dask handshake within {timeout:g} s")
    if isinstance(error, OSError) and not type(error).__module__.startswith("distributed"):
        raise ValueError(
            f"scheduler {address!r}: could not connect to a Dask scheduler ({error})"
        ) from None
    if error is not None:
        # What came back was no Dask message (a length of exabytes, a closed stream, ...).
        raise _not_a_scheduler(address, f"its answer is not a Dask message: {error!r}")


def _connect(distributed: Any, address: str) -> Any:
    """A client of the scheduler at ``address``, or a ValueError within CONNECT_TIMEOUT."""
    start = time.monotonic()
    _handshake(address, CONNECT_TIMEOUT)
    left = max(CONNECT_TIMEOUT - (time.monotonic() - start), 1.0)
    done, client, error = _in_thread(lambda: distributed.Client(address, timeout=left), left + 1.0)
    if not done:
        raise _not_a_scheduler(address, f"the client's registration took over {left:.0f} s")
    if error is not None:
        raise ValueError(
            f"scheduler {address!r}: could not connect to a Dask scheduler ({error})"
        ) from error
    return client


def _unguarded_main_line() -> str | None:
    """Where the main script calls the sweep outside ``if __name__ == "__main__":``, when the
    LocalCluster's worker processes would import that script again (spawn); else None."""
    import dask

    if dask.config.get("distributed.worker.multiprocessing-method", "spawn") == "fork":
        return None
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if main is None or path is None or multiprocessing.parent_process() is not None:
        return None  # interactive, python -c, or already a child process
    frame: FrameType | None = sys._getframe()
    outer = None
    while frame is not None:  # the outermost frame of the main script's own code
        if frame.f_globals is vars(main) and frame.f_code.co_name == "<module>":
            outer = frame
        frame = frame.f_back
    if outer is None:
        return None
    try:
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    except (OSError, SyntaxError, ValueError):
        return None
    line = outer.f_lineno
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_main_test(node.test):
            first, last = node.body[0].lineno, node.body[-1].end_lineno or node.body[-1].lineno
            if first <= line <= last:
                return None
    return f"line {line} of {Path(path).name}"


def _is_main_test(test: ast.expr) -> bool:
    """``__name__ == "__main__"`` (either way round)."""
    if not (isinstance(test, ast.Compare) and len(test.ops) == 1):
        return False
    sides = [test.left, test.comparators[0]]
    names = {s.id for s in sides if isinstance(s, ast.Name)}
    texts = {s.value for s in sides if isinstance(s, ast.Constant)}
    return isinstance(test.ops[0], ast.Eq) and names == {"__name__"} and texts == {"__main__"}


@contextmanager
def client_for(scheduler: Any) -> Iterator[Any]:
    """A connected ``distributed.Client`` for ``scheduler``; closes what it opened."""
    distributed = _distributed()
    if isinstance(scheduler, distributed.Client):
        yield scheduler
        return
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise ValueError(
            "scheduler must be a Dask scheduler address such as 'tcp://host:8786', "
            f"'{LOCAL}' for a LocalCluster, or a distributed.Client, got {scheduler!r}"
        )
    if scheduler == LOCAL:
        where = _unguarded_main_line()
        if where is not None:
            raise ValueError(
                f"scheduler={LOCAL!r} starts worker processes that import the main script "
                f"again, so the code that runs the sweep must be under "
                f"'if __name__ == \"__main__\":' ({where} is not)"
            )
        with (
            # The scheduler's HTTP server on a free loopback port: two runs never compete
            # for 8787 (which dashboard_address=None would still take).
            # Its processes' own log stays quiet: what fails reaches the sweep as an error.
            distributed.LocalCluster(
                threads_per_worker=1,
                processes=True,
                dashboard_address=f"{_LOOPBACK}:0",
                silence_logs=logging.CRITICAL,
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            yield client
        return
    client = _connect(distributed, scheduler)
    with client:
        yield client


def _part(
    distributed: Any, future: Any, start: int, stop: int, swept: int, total: int
) -> dict[str, np.ndarray]:
    """The results of a finished task, or a ClusterError saying why there are none."""
    status = future.status
    if status == "finished":
        try:
            return dict(future.result())
        except concurrent.futures.CancelledError:
            # finished, then lost with its worker before it was fetched, and cancelled: the
            # sweep's scattered data went with the workers
            status = "cancelled"
    progress = f"{swept:,} of {total:,} points swept"
    if status == "error":
        error = future.exception()
        if isinstance(error, distributed.KilledWorker):
            raise ClusterError(
                f"the Dask workers running points {start:,} to {stop:,} died each time "
                f"({progress}): {error}"
            )
        future.result()  # the task's own error, raised as it is
    raise ClusterError(
        f"the Dask sweep lost its task of points {start:,} to {stop:,} ({status}, "
        f"{progress}): every worker holding the sweep's data was lost, or the scheduler went "
        "away; start workers again, or run without a scheduler"
    )


def map_ranges(
    robot: Any,
    req: Any,
    source: Grid | FloatArray,
    total: int,
    size: int,
    scheduler: Any,
) -> Iterator[tuple[int, int, dict[str, np.ndarray]]]:
    """Run the sweep's tasks on Dask; yield (start, stop, results) as tasks finish.

    Raises
    ------
    ClusterError
        When a task is lost with every worker, the scheduler goes away, or no worker is left
        for `CONNECT_TIMEOUT` seconds.
    """
    distributed = _distributed()
    from cablesag.workspace import sweep

    with client_for(scheduler) as client:

        def scatter(value: Any) -> Any:
            try:
                return client.scatter(value, broadcast=True, hash=False, timeout=CONNECT_TIMEOUT)
            except TimeoutError:
                raise ClusterError(
                    f"the Dask scheduler at {client.scheduler.address!r} has no worker to send "
                    f"the sweep to (none within {CONNECT_TIMEOUT:g} s): start workers, or run "
                    "without a scheduler"
                ) from None

        robot_f = scatter(robot)
        req_f = scatter(req)
        futures: dict[Any, tuple[int, int]] = {}
        if isinstance(source, Grid):
            grid_f = scatter(source)
            for start in range(0, total, size):
                stop = min(start + size, total)
                fut = client.submit(
                    sweep.grid_task, robot_f, req_f, grid_f, start, stop, pure=False
                )
                futures[fut] = (start, stop)
        else:
            for start in range(0, total, size):
                stop = min(start + size, total)
                fut = client.submit(
                    sweep.points_task, robot_f, req_f, source[start:stop], pure=False
                )
                futures[fut] = (start, stop)
        swept = 0
        pending = set(futures)
        idle_since: float | None = None
        while pending:
            try:
                done, pending = distributed.wait(
                    pending, timeout=_POLL, return_when="FIRST_COMPLETED"
                )
            except concurrent.futures.CancelledError:
                # Some tasks were cancelled (their data lost with the workers): say which.
                done = {f for f in pending if f.status in _FINAL}
                pending -= done
            except TimeoutError:
                # Nothing finished: a sweep with no worker left would wait for ever.
                if client.scheduler_info().get("workers"):
                    idle_since = None
                    continue
                idle_since = idle_since or time.monotonic()
                if time.monotonic() - idle_since > CONNECT_TIMEOUT:
                    raise ClusterError(
                        f"the Dask scheduler has had no worker for {CONNECT_TIMEOUT:g} s "
                        f"({swept:,} of {total:,} points swept): start workers again, or run "
                        "without a scheduler"
                    ) from None
                continue
            idle_since = None
            # A result lost with its worker before it was fetched is computed again.
            lost = {f for f in done if f.status not in _FINAL}
            if lost:
                pending |= lost
                done -= lost
                time.sleep(_POLL / 10)
            for fut in done:
                start, stop = futures.pop(fut)
                part = _part(distributed, fut, start, stop, swept, total)
                swept += stop - start
                yield start, stop, part
