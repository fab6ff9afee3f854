"""Wrench-feasible workspace: masks, margins and volumes of the three regions on a grid.

Regions (Sec. IV of Nguyen et al. 2013):

``"massless"``
    Wrench-feasible with massless cables: ``W t = -w_ext``, ``tension_min <= t <= tension_max``.
``"simplified"``
    Wrench-feasible with the simplified static analysis (eq. 20, 23): ``W diag(L / x_b) H =
    -w_ext + sum_i (w_i L_i / 2) [e_z; Rb_i x e_z]`` with the bounds of eq. 24 on ``H``.
``"valid"``
    The part of the simplified region where that analysis can be trusted: the lower bound on
    each ``H_i`` raised to ``w_i x_b,i / nu_min`` (eq. 25, i.e. nu = w x_b / H <= nu_min) and,
    with ``eta_max``, the upper bound lowered so that the larger end tension of the simplified
    cable, ``sqrt(H^2 + (H |z_b| / x_b + w L / 2)^2)``, stays below ``eta_max EA``.

A pose counts when it holds for every orientation of the set and every wrench of the required
set: the platform's weight plus, optionally, any wrench of a box (checked at the box vertices,
which suffices because the set of wrenches the cables can balance at a pose is convex).

Over swivel pulleys every region is swept with the straight construction's exit points (exact
for the massless region; for the simplified ones an approximation measured in
docs/workspace.md and carried by the results' ``notes``).
"""

from __future__ import annotations

import itertools
import math
import os
from collections import deque
from collections.abc import Mapping
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cablesag import geometry, pulleys
from cablesag._sizes import check_sweep
from cablesag._validation import (
    FloatArray,
    as_float_array,
    check_choice,
    require_positive,
    require_shape,
    total_mass,
)
from cablesag.workspace import kernel
from cablesag.workspace._progress import ProgressLike, progress_reporter
from cablesag.workspace.grid import Grid

__all__ = [
    "ANALYSES",
    "REGIONS",
    "Requirements",
    "ValiditySweep",
    "WorkspaceResult",
    "compute_workspace",
    "evaluate_chunk",
    "validity_sweep",
    "wrench_feasible",
]

#: The flag of a sweep over swivel pulleys (docs/workspace.md, "Over swivel pulleys").
PULLEY_NOTE = (
    "swivel pulleys: exit points of the straight construction (CASPR's) at every point; exact "
    "for the massless region; the simplified cables' own exit points differ by up to about "
    "1 mm, which moved the simplified regions' margins by at most 0.002 N (simplified) and "
    "0.08 N (valid, through nu's span) on cogiro-pulleys, so that only points that close to a "
    "boundary can differ from the simplified analysis over the pulleys"
)


def pulley_notes(robot: Any) -> tuple[str, ...]:
    """The notes a sweep's results carry: `PULLEY_NOTE` for a robot with pulleys."""
    return (PULLEY_NOTE,) if pulleys.has_pulleys(robot) else ()


ANALYSES = ("simplified", "massless")
REGIONS = ("massless", "simplified", "valid")
# Points per chunk of the in-process sweep: keeps the temporaries in cache (about 2 MB each).
CHUNK_SIZE = 4096
# Most chunks per Dask task (a whole number of chunks, so that the results match bit for bit).
TASK_CHUNKS = 32

# Internal keys: (analysis, with the validity limits).
_KEYS: dict[str, tuple[str, bool]] = {
    "massless": ("massless", False),
    "simplified": ("simplified", False),
    "valid": ("simplified", True),
    "massless-valid": ("massless", True),
}


@dataclass(frozen=True, eq=False)
class Requirements:
    """What each pose must satisfy (validated, picklable: shipped to Dask workers).

    Attributes
    ----------
    euler : ndarray, shape (k, 3)
        Orientations [rad]; a pose counts when it holds at all of them.
    mass : float
        Total moving mass at the platform's centre of mass [kg].
    wrenches : ndarray, shape (v, 6)
        Extra applied wrenches [N, N m] (vertices of the required box; one zero row if none).
    nu_min, eta_max : float or None
        Validity limits (eq. 21, 25 and eq. 36).
    keys : tuple of str
        Regions to compute (internal keys).
    margins : bool
        Compute the Chebyshev margins too.
    """

    euler: FloatArray
    mass: float
    wrenches: FloatArray
    nu_min: float | None
    eta_max: float | None
    keys: tuple[str, ...]
    margins: bool
    nu_min_sweep: tuple[float, ...] = ()


def _key(key: str, req: Requirements) -> tuple[str, float | None, float | None]:
    """(analysis, nu_min, eta_max) of an internal key; ``"valid#k"`` uses ``nu_min_sweep[k]``."""
    if key.startswith("valid#"):
        return "simplified", req.nu_min_sweep[int(key[6:])], req.eta_max
    analysis, limited = _KEYS[key]
    if limited:
        return analysis, req.nu_min, req.eta_max
    return analysis, None, None


def evaluate_chunk(robot: Any, req: Requirements, com: FloatArray) -> dict[str, np.ndarray]:
    """Masks (and margins) of the requested regions at a chunk of centre-of-mass positions.

    Parameters
    ----------
    robot : Robot
    req : Requirements
    com : ndarray, shape (n, 3)
        Centre of mass positions [m], world frame.

    Returns
    -------
    dict
        ``key`` -> bool (n,) and, with margins, ``key + ":margin"`` -> (n,) [N].
    """
    n = com.shape[0]
    sets = kernel.bound_sets([_key(key, req) for key in req.keys])
    masks = np.ones((len(req.keys), n), dtype=bool)
    margins = np.full((len(req.keys), n), np.inf)
    for euler in req.euler:
        R = geometry.rotation_from_euler(euler)
        wrenches = geometry.external_wrench(robot, euler, mass=req.mass)[None, :] + req.wrenches
        kernel.feasibility(robot, com, R, wrenches, sets, masks, margins, margin=req.margins)
    out: dict[str, np.ndarray] = {key: masks[k] for k, key in enumerate(req.keys)}
    if req.margins:
        out.update({f"{key}:margin": margins[k] for k, key in enumerate(req.keys)})
    return out


def grid_task(
    robot: Any, req: Requirements, grid: Grid, start: int, stop: int
) -> dict[str, np.ndarray]:
    """Evaluate flat indices ``start:stop`` of a grid in chunks of `CHUNK_SIZE` (a Dask task)."""
    parts = [
        evaluate_chunk(robot, req, grid.chunk(a, min(a + CHUNK_SIZE, stop)))
        for a in range(start, stop, CHUNK_SIZE)
    ]
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def points_task(robot: Any, req: Requirements, com: FloatArray) -> dict[str, np.ndarray]:
    """Evaluate an array of points in chunks of `CHUNK_SIZE` (a Dask task)."""
    parts = [
        evaluate_chunk(robot, req, com[a : a + CHUNK_SIZE]) for a in range(0, len(com), CHUNK_SIZE)
    ]
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def _sweep(
    robot: Any,
    req: Requirements,
    source: Grid | FloatArray,
    *,
    scheduler: Any,
    progress: ProgressLike,
    description: str,
    workers: int | None,
    count: bool = False,
) -> dict[str, np.ndarray]:
    """Run `evaluate_chunk` over every point, in process or on a Dask cluster.

    Returns the results per point or, with ``count``, only the number of points in each
    region (0-d int arrays), so that a sweep that only counts holds no per-point array.
    """
    total = source.size if isinstance(source, Grid) else source.shape[0]
    out: dict[str, np.ndarray] = {}
    if count:
        out = {key: np.zeros((), dtype=np.int64) for key in req.keys}
    else:
        for key in req.keys:
            out[key] = np.zeros(total, dtype=bool)
            if req.margins:
                out[f"{key}:margin"] = np.zeros(total)
    if total == 0:
        return out

    def put(start: int, stop: int, part: dict[str, np.ndarray]) -> None:
        for key, value in part.items():
            if count:
                out[key] += np.count_nonzero(value)
            else:
                out[key][start:stop] = value

    with progress_reporter(progress, total, description) as advance:
        if scheduler is not None:
            from cablesag.workspace import cluster

            # At least ~16 tasks when the sweep allows it, so that every worker gets some.
            n_chunks = -(-total // CHUNK_SIZE)
            size = CHUNK_SIZE * max(1, min(TASK_CHUNKS, n_chunks // 16))
            for start, stop, part in cluster.map_ranges(robot, req, source, total, size, scheduler):
                put(start, stop, part)
                advance(stop - start)
            return out
        # lazily: a sweep that only counts may have more chunks than a list should hold
        ranges = ((a, min(a + CHUNK_SIZE, total)) for a in range(0, total, CHUNK_SIZE))

        def run(bounds: tuple[int, int]) -> dict[str, np.ndarray]:
            a, b = bounds
            com = source.chunk(a, b) if isinstance(source, Grid) else source[a:b]
            return evaluate_chunk(robot, req, com)

        def store(bounds: tuple[int, int], part: dict[str, np.ndarray]) -> None:
            put(bounds[0], bounds[1], part)
            advance(bounds[1] - bounds[0])

        n_workers = _workers(workers, -(-total // CHUNK_SIZE))
        if n_workers == 1:
            for bounds in ranges:
                store(bounds, run(bounds))
            return out
        # The compiled kernel releases the GIL, so threads share the cores; a bounded window
        # of chunks in flight keeps the memory bounded.
        with ThreadPoolExecutor(n_workers) as pool:
            pending: deque[tuple[tuple[int, int], Future[dict[str, np.ndarray]]]] = deque()
            for bounds in ranges:
                pending.append((bounds, pool.submit(run, bounds)))
                if len(pending) >= 2 * n_workers:
                    done, fut = pending.popleft()
                    store(done, fut.result())
            while pending:
                done, fut = pending.popleft()
                store(done, fut.result())
    return out


def _workers(workers: int | None, n_chunks: int) -> int:
    """Threads of the in-process sweep: ``workers``, or one per core (at most one per chunk)."""
    if workers is None:
        workers = os.cpu_count() or 1
    elif isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(
            f"workers must be a positive integer or None (one per core), got {workers!r}"
        )
    return max(1, min(workers, n_chunks))


# --------------------------------------------------------------------------------------------
# Inputs


def _orientations(euler: ArrayLike) -> FloatArray:
    e = as_float_array("euler", euler, unit="rad")
    require_shape("euler", e, (3,), what="Euler angles (a, b, c), or a set of them (k, 3)")
    return np.ascontiguousarray(e.reshape(-1, 3))


def _wrench_vertices(wrench_box: ArrayLike | None) -> FloatArray:
    """Vertices of the box of extra wrenches (one zero wrench if no box)."""
    if wrench_box is None:
        return np.zeros((1, 6))
    box = as_float_array("wrench_box", wrench_box, unit="N, N m")
    if box.shape != (2, 6):
        raise ValueError(
            "wrench_box must have shape (2, 6) (lower and upper wrench, force [N] then moment "
            f"[N m] about the platform origin), got shape {box.shape}"
        )
    if not np.all(box[1] >= box[0]):
        raise ValueError(f"wrench_box upper row must be >= lower row [N, N m], got {box.tolist()}")
    choices = [[lo] if lo == hi else [lo, hi] for lo, hi in zip(box[0], box[1], strict=True)]
    return np.array(list(itertools.product(*choices)), dtype=np.float64)


def _positive_or_none(name: str, value: float | None, unit: str = "") -> float | None:
    if value is None:
        return None
    return float(require_positive(name, as_float_array(name, value, unit=unit), unit=unit))


def _requirements(
    robot: Any,
    *,
    euler: ArrayLike,
    mass: float | None,
    wrench_box: ArrayLike | None,
    nu_min: float | None,
    eta_max: float | None,
    keys: tuple[str, ...],
    margins: bool,
    nu_min_sweep: tuple[float, ...] = (),
) -> Requirements:
    if getattr(robot, "dof", 6) != 6:
        raise ValueError(f"the workspace sweeps need a 6-DOF robot, got dof={robot.dof}")
    m = robot.anchors.shape[0]
    if not 6 <= m <= 8:
        raise ValueError(
            f"the workspace sweeps handle 6 to 8 cables (up to 2 degrees of redundancy), "
            f"got a robot with {m} cables"
        )
    mass_value = total_mass(robot, mass)
    if mass_value.ndim != 0:
        raise ValueError(f"mass must be one number [kg], got shape {mass_value.shape}")
    return Requirements(
        euler=_orientations(euler),
        mass=float(mass_value),
        wrenches=_wrench_vertices(wrench_box),
        nu_min=_positive_or_none("nu_min", nu_min),
        eta_max=_positive_or_none("eta_max", eta_max),
        keys=keys,
        margins=margins,
        nu_min_sweep=nu_min_sweep,
    )


def _points(com: ArrayLike) -> FloatArray:
    pts = as_float_array("com", com, unit="m")
    require_shape("com", pts, (3,), what="centre of mass positions (x, y, z)")
    return pts


# --------------------------------------------------------------------------------------------
# Public API


def wrench_feasible(
    robot: Any,
    com: ArrayLike,
    *,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    mass: float | None = None,
    analysis: str = "simplified",
    nu_min: float | None = None,
    eta_max: float | None = None,
    wrench_box: ArrayLike | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    progress: ProgressLike = False,
) -> NDArray[np.bool_]:
    """Which centre-of-mass positions are wrench-feasible.

    Parameters
    ----------
    robot : Robot
    com : array_like, shape (..., 3)
        Positions of the platform's centre of mass [m], world frame.
    euler : array_like, shape (3,) or (k, 3)
        Orientation [rad] (intrinsic X-Y-Z), or a set of them: a pose counts when it is
        feasible at every one.
    mass : float, optional
        Total moving mass at the centre of mass [kg]; default the platform's ``robot.mass``.
    analysis : {"simplified", "massless"}
        Static analysis: eq. 23 with bounds on H, or massless cables with bounds on tensions.
    nu_min : float, optional
        Validity limit of the simplified model (eq. 21): the lower bound on each H_i is
        raised to ``w x_b / nu_min`` (eq. 25); with ``"massless"``, the tension's lower bound
        to ``w L / nu_min`` (the same condition on H = t x_b / L).
    eta_max : float, optional
        Upper limit of eta = tension / EA (eq. 36), lowering the upper bounds accordingly.
    wrench_box : array_like, shape (2, 6), optional
        Lower and upper extra wrench [N, N m] (force, then moment about the platform origin)
        the cables must also balance on top of the weight; checked at the box vertices.
    scheduler : str or distributed.Client, optional
        Run on Dask: a scheduler address (``"tcp://host:8786"``, which must answer within
        ``cluster.CONNECT_TIMEOUT`` = 20 s, else a ValueError), ``"local"`` for a
        LocalCluster on this machine, or a ``distributed.Client``.  Same result as in process;
        a sweep that loses every worker raises ``cluster.ClusterError``.  The LocalCluster's
        worker processes import the main script again: a script using ``"local"`` must run
        the sweep under ``if __name__ == "__main__":`` (refused otherwise, naming the line).
    workers : int, optional
        Threads of the in-process sweep (default one per core); ignored with ``scheduler``.
    progress : bool, rich.progress.Progress or callable
        Show a progress bar (off by default).

    Returns
    -------
    ndarray of bool, shape (...)
        True where the pose is wrench-feasible (and within the validity limits given).
        Poses with a vertical cable (simplified) or a singular wrench matrix are False. Over
        swivel pulleys, with the straight construction's exit points (`PULLEY_NOTE`: exact for
        ``"massless"``, within a measured approximation for ``"simplified"``).

    Examples
    --------
    >>> import cablesag
    >>> robot = cablesag.load_robot("cogiro")
    >>> cablesag.wrench_feasible(robot, [[0.0, 0.0, 1.0], [6.5, 0.0, 4.8]], mass=200.0).tolist()
    [True, False]
    """
    check_choice("analysis", analysis, ANALYSES)
    pts = _points(com)
    limited = nu_min is not None or eta_max is not None
    key = {
        ("simplified", False): "simplified",
        ("simplified", True): "valid",
        ("massless", False): "massless",
        ("massless", True): "massless-valid",
    }[(analysis, limited)]
    req = _requirements(
        robot,
        euler=euler,
        mass=mass,
        wrench_box=wrench_box,
        nu_min=nu_min,
        eta_max=eta_max,
        keys=(key,),
        margins=False,
    )
    check_sweep(math.prod(pts.shape[:-1]), len(req.keys), req.margins)
    flat = np.ascontiguousarray(pts.reshape(-1, 3))
    out = _sweep(
        robot,
        req,
        flat,
        scheduler=scheduler,
        progress=progress,
        description=f"{analysis} feasibility",
        workers=workers,
    )
    return out[key].reshape(pts.shape[:-1])


@dataclass(frozen=True, eq=False)
class WorkspaceResult:
    """The three regions of a workspace sweep, per point, with margins and sizes.

    Attributes
    ----------
    robot_name : str
    grid : Grid or None
        The grid swept (None when explicit points were given).
    points : ndarray, shape (N, 3) or None
        The explicit points swept [m] (None for a grid: use ``grid.chunk``).
    masks : mapping of str to ndarray of bool, shape (N,)
        ``"massless"``, ``"simplified"``, ``"valid"``: True where the pose is in the region.
    margins : mapping of str to ndarray, shape (N,)
        Chebyshev margin per region [N] (tension for massless, H otherwise): the largest s
        such that the distributed forces can all stay s inside their bounds, minimum over the
        orientations and wrenches; negative outside the region (how much the bounds would
        have to widen), -inf where the analysis is undefined (vertical cable, singular
        wrench matrix). Empty if margins were not computed.
    euler : ndarray, shape (k, 3)
        Orientations [rad].
    mass : float
        Total moving mass [kg].
    wrenches : ndarray, shape (v, 6)
        Extra wrenches checked [N, N m].
    nu_min, eta_max : float or None
        Validity limits of the ``"valid"`` region (both None: it equals ``"simplified"``).
    notes : tuple of str
        What the user should know about these results (over swivel pulleys: how their exit
        points were taken, `PULLEY_NOTE`).
    """

    robot_name: str
    grid: Grid | None
    points: FloatArray | None
    masks: Mapping[str, NDArray[np.bool_]]
    margins: Mapping[str, FloatArray]
    euler: FloatArray
    mass: float
    wrenches: FloatArray
    nu_min: float | None
    eta_max: float | None
    notes: tuple[str, ...] = ()

    @property
    def size(self) -> int:
        """Number of points swept."""
        return int(next(iter(self.masks.values())).size)

    def mask(self, region: str) -> NDArray[np.bool_]:
        """Mask of a region, shape (N,)."""
        check_choice("region", region, REGIONS)
        return self.masks[region]

    def mask_grid(self, region: str) -> NDArray[np.bool_]:
        """Mask of a region on the grid, shape (nx, ny, nz)."""
        if self.grid is None:
            raise ValueError("mask_grid needs a result computed on a Grid, got explicit points")
        return self.mask(region).reshape(self.grid.shape)

    def count(self, region: str) -> int:
        """Number of points in a region."""
        return int(self.mask(region).sum())

    def fraction(self, region: str) -> float:
        """Share of the swept points in a region."""
        return self.count(region) / self.size if self.size else 0.0

    def volume(self, region: str) -> float:
        """Volume of a region [m^3]: points times the grid's cell volume."""
        if self.grid is None:
            raise ValueError("volume needs a result computed on a Grid, got explicit points")
        return self.count(region) * self.grid.cell_volume

    def areas(self, region: str) -> FloatArray:
        """Area of a region in each top-view slice (one per grid height) [m^2], shape (nz,)."""
        if self.grid is None:
            raise ValueError("areas need a result computed on a Grid, got explicit points")
        return self.mask_grid(region).sum(axis=(0, 1)) * self.grid.cell_area

    def summary(self) -> dict[str, Any]:
        """Counts, shares and sizes of the regions and of their differences (JSON-ready)."""
        m, s, v = (self.mask(r) for r in REGIONS)
        out: dict[str, Any] = {
            "robot": self.robot_name,
            "points": self.size,
            "mass_kg": self.mass,
            "nu_min": self.nu_min,
            "eta_max": self.eta_max,
            "orientations": int(self.euler.shape[0]),
            "wrenches": int(self.wrenches.shape[0]),
            "count": {r: int(self.mask(r).sum()) for r in REGIONS},
            "count_simplified_only": int((s & ~m).sum()),
            "count_massless_only": int((m & ~s).sum()),
            "count_valid_outside_simplified": int((v & ~s).sum()),
            "valid_share_of_simplified": float(v.sum() / s.sum()) if s.any() else 0.0,
        }
        if self.notes:
            out["notes"] = list(self.notes)
        if self.grid is not None:
            try:
                out["volume_m3"] = {r: self.volume(r) for r in REGIONS}
            except ValueError:
                pass
            try:
                out["z_m"] = self.grid.z.tolist()
                out["area_m2"] = {r: self.areas(r).tolist() for r in REGIONS}
            except ValueError:
                out.pop("z_m", None)
        if self.margins:
            out["max_margin_N"] = {
                r: float(self.margins[r][self.masks[r]].max()) if self.masks[r].any() else None
                for r in REGIONS
            }
        return out


def compute_workspace(
    robot: Any,
    where: Grid | ArrayLike,
    *,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    mass: float | None = None,
    nu_min: float | None = None,
    eta_max: float | None = None,
    wrench_box: ArrayLike | None = None,
    margins: bool = True,
    scheduler: Any = None,
    workers: int | None = None,
    progress: ProgressLike = False,
) -> WorkspaceResult:
    """The massless, simplified and simplified-and-valid workspaces on a grid.

    Parameters
    ----------
    robot : Robot
    where : Grid or array_like, shape (N, 3)
        Centre-of-mass positions [m]: a `Grid` (generated chunk by chunk, so a grid of 1e7
        points only costs its results) or explicit points.
    euler, mass, wrench_box, scheduler, workers, progress
        As in `wrench_feasible`.
    nu_min, eta_max : float, optional
        Validity limits of the ``"valid"`` region (eq. 25, eq. 36).
    margins : bool
        Compute the Chebyshev margins [N] too (cheap: same numbers as the test).

    Returns
    -------
    WorkspaceResult
    """
    req = _requirements(
        robot,
        euler=euler,
        mass=mass,
        wrench_box=wrench_box,
        nu_min=nu_min,
        eta_max=eta_max,
        keys=REGIONS,
        margins=margins,
    )
    if isinstance(where, Grid):
        check_sweep(where.size, len(req.keys), req.margins, where.shape)
        source: Grid | FloatArray = where
        points = None
    else:
        pts = _points(where)
        if pts.ndim != 2:
            raise ValueError(
                f"where must be a Grid or points of shape (N, 3), got shape {pts.shape}"
            )
        check_sweep(pts.shape[0], len(req.keys), req.margins)
        source = points = np.ascontiguousarray(pts)
    out = _sweep(
        robot,
        req,
        source,
        scheduler=scheduler,
        progress=progress,
        description="workspace",
        workers=workers,
    )
    return WorkspaceResult(
        robot_name=getattr(robot, "name", ""),
        grid=where if isinstance(where, Grid) else None,
        points=points,
        masks={r: out[r] for r in REGIONS},
        margins={r: out[f"{r}:margin"] for r in REGIONS} if margins else {},
        euler=req.euler,
        mass=req.mass,
        wrenches=req.wrenches,
        nu_min=req.nu_min,
        eta_max=req.eta_max,
        notes=pulley_notes(robot),
    )


@dataclass(frozen=True, eq=False)
class ValiditySweep:
    """How the valid part of the workspace shrinks as nu_min falls or the payload grows.

    Attributes
    ----------
    robot_name : str
    masses : ndarray, shape (M,)
        Total moving masses [kg].
    nu_min : ndarray, shape (K,)
        Validity limits of eq. 21 / 25 [-].
    eta_max : float or None
        Upper limit of eta applied to every valid region.
    count_massless, count_simplified : ndarray of int, shape (M,)
        Grid points in the massless and simplified wrench-feasible workspaces.
    count_valid : ndarray of int, shape (M, K)
        Grid points in the simplified workspace within the limits (mass, nu_min).
    cell : float
        Volume of a grid cell [m^3], or its area [m^2] for a single top-view slice.
    unit : str
        ``"m^3"`` or ``"m^2"``.
    points : int
        Points of the grid.
    notes : tuple of str
        As `WorkspaceResult.notes`.
    """

    robot_name: str
    masses: FloatArray
    nu_min: FloatArray
    eta_max: float | None
    count_massless: NDArray[np.int64]
    count_simplified: NDArray[np.int64]
    count_valid: NDArray[np.int64]
    cell: float
    unit: str
    points: int
    notes: tuple[str, ...] = ()

    def size(self, region: str) -> FloatArray:
        """Volume (or area) of ``"massless"``, ``"simplified"`` (M,) or ``"valid"`` (M, K)."""
        check_choice("region", region, REGIONS)
        counts = {
            "massless": self.count_massless,
            "simplified": self.count_simplified,
            "valid": self.count_valid,
        }[region]
        return np.asarray(counts * self.cell, dtype=np.float64)

    def rows(self) -> list[dict[str, Any]]:
        """One row per (mass, nu_min): the sizes of the three regions and the valid share."""
        out = []
        for i, mass in enumerate(self.masses):
            for k, nu in enumerate(self.nu_min):
                s = int(self.count_simplified[i])
                out.append(
                    {
                        "mass": float(mass),
                        "nu_min": float(nu),
                        f"massless_{self.unit}": float(self.count_massless[i] * self.cell),
                        f"simplified_{self.unit}": float(s * self.cell),
                        f"valid_{self.unit}": float(self.count_valid[i, k] * self.cell),
                        "valid_share_of_simplified": float(self.count_valid[i, k] / s)
                        if s
                        else 0.0,
                    }
                )
        return out


def _cell(grid: Grid) -> tuple[float, str]:
    if grid.z.size == 1:
        return grid.cell_area, "m^2"
    return grid.cell_volume, "m^3"


def validity_sweep(
    robot: Any,
    grid: Grid,
    *,
    nu_min: ArrayLike,
    mass: ArrayLike | None = None,
    eta_max: float | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    wrench_box: ArrayLike | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    progress: ProgressLike = False,
) -> ValiditySweep:
    """Sizes of the three regions for several payloads and several nu_min, in one pass per mass.

    Each grid point's equilibrium is factorised once per mass and reused for every nu_min.

    Parameters
    ----------
    robot : Robot
    grid : Grid
        Evenly spaced in x and y, and in z unless it has a single height.
    nu_min : array_like, shape (K,)
        Validity limits [-], > 0.
    mass : array_like, shape (M,), optional
        Total moving masses [kg]; default the platform's alone.
    eta_max, euler, wrench_box, scheduler, workers, progress
        As in `compute_workspace`.

    Returns
    -------
    ValiditySweep
    """
    if not isinstance(grid, Grid):
        raise ValueError(f"grid must be a Grid (see make_grid), got {type(grid).__name__}")
    nus = np.atleast_1d(as_float_array("nu_min", nu_min))
    if nus.ndim != 1 or nus.size == 0:
        raise ValueError(f"nu_min must be a non-empty 1-D sequence, got shape {nus.shape}")
    require_positive("nu_min", nus)
    masses = np.atleast_1d(total_mass(robot, mass))
    if masses.ndim != 1 or masses.size == 0:
        raise ValueError(f"mass must be a non-empty 1-D sequence [kg], got shape {masses.shape}")
    cell, unit = _cell(grid)
    keys = ("massless", "simplified", *(f"valid#{k}" for k in range(nus.size)))
    counts = np.zeros((masses.size, len(keys)), dtype=np.int64)
    with progress_reporter(progress, grid.size * masses.size, "validity sweep") as advance:
        for i, m in enumerate(masses):
            req = _requirements(
                robot,
                euler=euler,
                mass=float(m),
                wrench_box=wrench_box,
                nu_min=None,
                eta_max=eta_max,
                keys=keys,
                margins=False,
                nu_min_sweep=tuple(nus.tolist()),
            )
            out = _sweep(
                robot,
                req,
                grid,
                scheduler=scheduler,
                progress=advance,
                description="",
                workers=workers,
                count=True,
            )
            counts[i] = [int(out[k]) for k in keys]
    return ValiditySweep(
        robot_name=getattr(robot, "name", ""),
        masses=masses,
        nu_min=nus,
        eta_max=req.eta_max,
        count_massless=counts[:, 0],
        count_simplified=counts[:, 1],
        count_valid=counts[:, 2:],
        cell=cell,
        unit=unit,
        points=grid.size,
        notes=pulley_notes(robot),
    )
