"""Every figure of cablesag; the only part of the package that imports matplotlib.

- `cablesag.plotting.style`: the shared look (settings, colours, saving);
- `cablesag.plotting.robot3d`: the robot in 3D at a pose, straight or sagging cables;
- `cablesag.plotting.studies`: the figures of the paper's studies.

The submodules are imported on demand, so that ``import cablesag.plotting`` stays cheap.
"""

from __future__ import annotations
