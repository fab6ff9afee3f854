"""Workspace sweeps on a Dask cluster (the optional ``dask`` extra).

Chunks of the grid become Dask tasks; each task runs the same in-process code on a whole
number of chunks, so the masks and margins are identical to an in-process run.  The workers
only receive the robot, the requirements and the grid's axes (for a `Grid`) or their slice of
the points: a grid of 1e7 points is never shipped point by point.

``scheduler`` is an address (``"tcp://10.0.0.5:8786"``, what ``dask scheduler`` prints), a
``distributed.Client`` already connected, or ``"local"`` for a ``LocalCluster`` on this
machine (one single-threaded worker process per core, no dashboard), closed afterwards.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from cablesag._validation import FloatArray
from cablesag.workspace.grid import Grid

__all__ = ["LOCAL", "client_for", "map_ranges"]

LOCAL = "local"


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
        with (
            distributed.LocalCluster(
                threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            yield client
        return
    try:
        client = distributed.Client(scheduler, timeout="20s")
    except OSError as exc:
        raise ValueError(
            f"scheduler {scheduler!r}: could not connect to a Dask scheduler ({exc})"
        ) from exc
    with client:
        yield client


def map_ranges(
    robot: Any,
    req: Any,
    source: Grid | FloatArray,
    total: int,
    size: int,
    scheduler: Any,
) -> Iterator[tuple[int, int, dict[str, np.ndarray]]]:
    """Run the sweep's tasks on Dask; yield (start, stop, results) as tasks finish."""
    distributed = _distributed()
    from cablesag.workspace import sweep

    with client_for(scheduler) as client:
        robot_f = client.scatter(robot, broadcast=True, hash=False)
        req_f = client.scatter(req, broadcast=True, hash=False)
        futures: dict[Any, tuple[int, int]] = {}
        if isinstance(source, Grid):
            grid_f = client.scatter(source, broadcast=True, hash=False)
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
        for fut, part in distributed.as_completed(futures, with_results=True):
            start, stop = futures.pop(fut)
            yield start, stop, part
