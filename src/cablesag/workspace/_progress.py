"""Progress reporting for long sweeps: off, a rich bar, a caller's rich Progress, or a callback."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["ProgressLike", "progress_reporter"]

# False/None: silent; True: a rich bar on stderr; a rich.progress.Progress: a task added to it;
# a callable: called with the number of points just finished.
ProgressLike = bool | None | Any


@contextmanager
def progress_reporter(
    progress: ProgressLike, total: int, description: str
) -> Iterator[Callable[[int], None]]:
    """Yield ``advance(points)`` that reports to the chosen sink."""
    if progress is None or progress is False:
        yield lambda _done: None
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    if progress is True:
        from rich.console import Console

        bar = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("points"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=False,
        )
        with bar:
            task = bar.add_task(description, total=total)
            yield lambda done: bar.advance(task, done)
        return
    if isinstance(progress, Progress):
        task = progress.add_task(description, total=total)
        yield lambda done: progress.advance(task, done)
        return
    if callable(progress):
        yield progress
        return
    raise ValueError(
        "progress must be True, False, None, a rich.progress.Progress or a callable "
        f"(points done), got {progress!r}"
    )
