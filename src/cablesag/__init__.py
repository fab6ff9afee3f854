"""cablesag: static analysis of large cable-driven parallel robots with heavy, elastic cables.

The main entry points are imported lazily so that ``import cablesag`` stays cheap:

- :func:`load_robot` -- a robot by name (``"cogiro"``), from our TOML file or a CASPR model;
- :func:`inverse_kinematics` -- unstrained cable lengths for a pose, with every cable model;
- :func:`tension_distribution` -- the cable tensions that hold a pose;
- :func:`forward_statics` -- where the platform settles for given unstrained lengths;
- :func:`ik_solver`, :func:`fk_solver` -- prepared one-pose solvers for a control loop;
- :func:`wrench_feasible` -- the wrench-feasible workspace on a grid;
- :func:`calibrate` -- cable stiffness, mass and geometry identified from measured poses.

Cable models live in :mod:`cablesag.cables`.  Symbols (H, V, L0, EA, w, mu, nu, eta) are
defined once in ``docs/glossary.md``.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.2.0"

_LAZY = {
    "Robot": "cablesag.robot",
    "load_robot": "cablesag.robot",
    "save_robot": "cablesag.robot",
    "inverse_kinematics": "cablesag.kinematics.inverse",
    "lengths_by_model": "cablesag.kinematics.inverse",
    "CableModelValidityWarning": "cablesag.kinematics.inverse",
    "ik_solver": "cablesag.kinematics.inverse",
    "tension_distribution": "cablesag.statics.analysis",
    "forward_statics": "cablesag.kinematics.forward",
    "fk_solver": "cablesag.kinematics.forward",
    "wrench_feasible": "cablesag.workspace",
    "calibrate": "cablesag.calibration",
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'cablesag' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
