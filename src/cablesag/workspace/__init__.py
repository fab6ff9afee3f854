"""Wrench-feasible workspace on grids, validity maps of the simplified model, Dask sweeps.

- `wrench_feasible` -- per-point feasibility under one analysis (massless or simplified,
  optionally within the simplified model's validity limits);
- `compute_workspace` -- the three regions (massless, simplified, simplified-and-valid) with
  margins, areas and volumes, over a set of orientations and a box of required wrenches;
- `Grid`, `make_grid` -- regular grids generated chunk by chunk;
- ``scheduler=`` on both runs the sweep on a Dask cluster (`cablesag.workspace.cluster`).
"""

from cablesag.workspace.grid import Grid, make_grid
from cablesag.workspace.sweep import (
    ANALYSES,
    REGIONS,
    WorkspaceResult,
    compute_workspace,
    wrench_feasible,
)

__all__ = [
    "ANALYSES",
    "REGIONS",
    "Grid",
    "WorkspaceResult",
    "compute_workspace",
    "make_grid",
    "wrench_feasible",
]
