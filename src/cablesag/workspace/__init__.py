"""Wrench-feasible workspace on grids, validity maps of the simplified model, Dask sweeps.

- `wrench_feasible` -- per-point feasibility under one analysis (massless or simplified,
  optionally within the simplified model's validity limits);
- `compute_workspace` -- the three regions (massless, simplified, simplified-and-valid) with
  margins, areas and volumes, over a set of orientations and a box of required wrenches;
- `validity_sweep` -- how the valid region shrinks as nu_min falls or the payload grows;
- `Grid`, `make_grid` -- regular grids generated chunk by chunk;
- ``scheduler=`` on both runs the sweep on a Dask cluster (`cablesag.workspace.cluster`).
"""

from cablesag.workspace.grid import Grid, make_grid
from cablesag.workspace.sweep import (
    ANALYSES,
    REGIONS,
    ValiditySweep,
    WorkspaceResult,
    compute_workspace,
    validity_sweep,
    wrench_feasible,
)

__all__ = [
    "ANALYSES",
    "REGIONS",
    "Grid",
    "ValiditySweep",
    "WorkspaceResult",
    "compute_workspace",
    "make_grid",
    "validity_sweep",
    "wrench_feasible",
]
