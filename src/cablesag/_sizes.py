"""How much memory a request will take, estimated before any of it is allocated.

Each estimate bounds from above the peak memory that the request was measured to take (with
``tracemalloc``, which sees numpy's allocations; ``tests/test_sizes.py`` keeps every estimate
between that peak and three times it), so that a request which cannot fit is refused at once
with its size and what to change, instead of a ``MemoryError`` minutes later. What fits runs
as before: the static analyses work in blocks of poses and the workspace sweeps in chunks of
points, so their memory is that of their results.

``check_*`` refuse with a ``ValueError`` (`cablesag._validation.check_memory`) when the
estimate exceeds the memory available or ``$CABLESAG_MEMORY_LIMIT``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from cablesag._validation import available_memory, check_memory, format_bytes

__all__ = [
    "check_distribution",
    "check_forward",
    "check_grid_axes",
    "check_grid_points",
    "check_poses",
    "check_sweep",
    "distribution_bytes",
    "forward_bytes",
    "pose_bytes",
    "sweep_bytes",
]

# Per pose of m cables [bytes]: a m^2 + b m + c. The static analyses work one pose at a time in
# the compiled core and keep per pose only their results (forces, chords, status: linear in m),
# and inverse kinematics each model's lengths and forces; measured (tracemalloc, 1000 poses,
# every model or the exact analysis) 5.2 kB at m = 8, 13.5 kB at m = 30, 25 kB at m = 60: these
# coefficients are about 1.4 times that. A distribution returns its null-space basis, m (m - n)
# per pose (7.8 m^2 bytes measured at m = 60 with the QP, 0.95 kB at m = 8).
_POSE = (0, 520, 3000)
# Over swivel pulleys every analysis and every model also keeps its exit points, wrap angles
# and free lengths (40 bytes per cable each), and the attachment points.
_POSE_PULLEYS = (0, 900, 3000)
_DISTRIBUTION = (11, 0, 1500)
# Forward statics solves one pose at a time in the compiled core and keeps its results (pose,
# 6 x 6 stiffness, per cable forces and flags: about 0.4 kB + 50 m bytes) and the warm start's
# poses; 1.1 kB measured per pose at m = 8.
_FORWARD = (0, 100, 1000)
# A workspace sweep keeps per point a mask (1 byte) and a margin (8 bytes) of each region;
# its chunks in flight (two per thread, a few hundred kB each: the compiled kernel builds no
# arrays of the chunk) take about a MB per core whatever the grid (2.5 MB measured for a
# 49,077-point grid with margins on 2 cores).
_SWEEP_FIXED = (2 + (os.cpu_count() or 1)) * 1024**2
# A grid's points built at once: flat indices, three unravelled indices, three coordinates.
_GRID_POINT = 80


def _quadratic(coefficients: tuple[int, int, int], m: int) -> int:
    a, b, c = coefficients
    return a * m * m + b * m + c


def _most(per_item: float, fixed: float = 0.0) -> int:
    """How many items of ``per_item`` bytes fit beside ``fixed`` in the memory available."""
    budget = available_memory()
    if budget is None:
        return 0
    return max(int((budget - fixed) // per_item), 0)


def _check_batch(n: int, m: int, coefficients: tuple[int, int, int], what: str, split: str) -> None:
    """Refuse ``n`` items of m cables, ``coefficients`` the bytes of one (a m^2 + b m + c).
    ``what`` and ``split`` are templates (``{n}``, ``{m}``; ``{most}``, the items that fit),
    filled only to refuse: one pose of a control loop pays for an integer product."""
    per = _quadratic(coefficients, m)
    check_memory(
        lambda: what.format(n=f"{n:,}", m=m) + f" (about {format_bytes(per)} each)",
        n * per,
        lambda: split.format(most=f"{_most(per):,}"),
    )


def pose_bytes(n: int, m: int, *, pulleys: bool = False) -> int:
    """Memory of a static analysis or inverse kinematics of ``n`` poses of ``m`` cables
    [bytes], the worst case (every model, massless and simplified analyses together;
    ``pulleys``: a robot with swivel pulleys)."""
    return n * _quadratic(_POSE_PULLEYS if pulleys else _POSE, m)


def check_poses(n: int, m: int, *, pulleys: bool = False) -> None:
    """Refuse a batch of poses whose analysis would not fit in memory (``pulleys``: a robot
    with swivel pulleys)."""
    _check_batch(
        n,
        m,
        _POSE_PULLEYS if pulleys else _POSE,
        "a batch of {n} poses of a {m}-cable robot",
        "split it into batches of at most {most} poses",
    )


def distribution_bytes(n: int, m: int) -> int:
    """Memory of a tension distribution of ``n`` poses of ``m`` cables [bytes]."""
    return n * _quadratic(_DISTRIBUTION, m)


def check_distribution(n: int, m: int) -> None:
    """Refuse a tension distribution that would not fit (its null-space basis and QR factors
    are m x m per pose)."""
    _check_batch(
        n,
        m,
        _DISTRIBUTION,
        "a tension distribution of {n} poses of {m} cables (m x m matrices per pose)",
        "distribute at most {most} poses per call",
    )


def forward_bytes(n: int, m: int) -> int:
    """Memory of forward statics of ``n`` sets of ``m`` lengths [bytes]."""
    return n * _quadratic(_FORWARD, m)


def check_forward(n: int, m: int) -> None:
    """Refuse a forward statics batch that would not fit in memory."""
    _check_batch(
        n,
        m,
        _FORWARD,
        "forward statics of {n} sets of {m} lengths",
        "split them into batches of at most {most}",
    )


def _per_point(regions: int, margins: bool, grid: bool) -> int:
    # explicit points are copied into one contiguous (N, 3) array
    return regions * (9 if margins else 1) + (0 if grid else 24)


def sweep_bytes(points: int, regions: int, margins: bool, *, grid: bool = True) -> int:
    """Memory of a workspace sweep of ``points`` points (of a `Grid`, or explicit) and
    ``regions`` results [bytes]."""
    return points * _per_point(regions, margins, grid) + _SWEEP_FIXED


def check_sweep(points: int, regions: int, margins: bool, shape: Sequence[int] = ()) -> None:
    """Refuse a workspace sweep whose results would not fit in memory (``shape``: that of
    its grid, empty for explicit points)."""
    per = _per_point(regions, margins, bool(shape))
    grid = f" (a grid of {' x '.join(str(n) for n in shape)})" if shape else ""
    check_memory(
        f"a workspace sweep of {points:,} points{grid}",
        points * per + _SWEEP_FIXED,
        lambda: (
            "use a coarser step, a smaller box or fewer heights (at most "
            f"{_most(per, _SWEEP_FIXED):,} points fit)"
        ),
    )


def check_grid_axes(counts: Sequence[int], steps: Sequence[float]) -> None:
    """Refuse grid axes whose coordinates alone would not fit in memory."""
    check_memory(
        f"grid axes of {' x '.join(f'{n:,}' for n in counts)} coordinates (steps "
        f"{', '.join(f'{h:g}' for h in steps)} m)",
        8 * sum(counts),
        "use a coarser step",
    )


def check_grid_points(points: int) -> None:
    """Refuse building ``points`` grid points at once when they would not fit in memory."""
    check_memory(
        f"the coordinates of {points:,} grid points",
        points * _GRID_POINT,
        "take them a chunk at a time (Grid.chunk) or use a coarser grid",
    )
