"""Which robot parameters a calibration identifies, and how they enter the model.

A parameter is given by name, optionally restricted to some cables or coordinates:

==================  ==========  =========================================================
name                shape       meaning
==================  ==========  =========================================================
``EA``              scalar      one axial stiffness for every cable [N]
``EA_per_cable``    (m,)        the axial stiffness of each cable [N]
``w``               scalar      one weight per unit length for every cable [N/m]
``mass``            scalar      the total moving mass, the same at every measurement [kg]
``com_offset``      (3,)        added to the robot's centre of mass, platform frame [m]
``length_offset``   (m,)        the real unstrained length is the commanded one plus this [m]
``anchors``         (m, 3)      the exit points A_i, world frame [m]
==================  ==========  =========================================================

Subsets: ``NAME[i,j,...]`` keeps cables i, j, ... (0-based, the robot's cable order) of a
per-cable parameter; ``.x``, ``.y``, ``.z`` or several letters (``.xy``) keep coordinates of
``anchors`` or ``com_offset``. Examples: ``"anchors[0,3]"`` (cables 0 and 3, all three
coordinates), ``"anchors.z"`` (the height of every anchor), ``"anchors[2].xy"``,
``"length_offset[0,1,2]"``, ``"com_offset.z"``. Entries not selected keep the robot's value.

Inside the solver each identified entry is a dimensionless *scaled* parameter u: the relative
change for EA, w and mass (theta = theta_0 (1 + u)), and for the lengths the change in units
of 1 % of the robot's size D, the largest extent of its anchors (theta = theta_0 + 0.01 D u).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from cablesag._validation import FloatArray

__all__ = ["PARAMETER_NAMES", "ParameterSet", "parse_parameters", "split_parameter_list"]

#: The parameters ``calibrate`` can identify.
PARAMETER_NAMES = (
    "EA",
    "EA_per_cable",
    "w",
    "mass",
    "com_offset",
    "length_offset",
    "anchors",
)
_PER_CABLE = ("EA_per_cable", "length_offset", "anchors")
_WITH_AXES = ("com_offset", "anchors")
_RELATIVE = ("EA", "EA_per_cable", "w", "mass")
_UNITS = {
    "EA": "N",
    "EA_per_cable": "N",
    "w": "N/m",
    "mass": "kg",
    "com_offset": "m",
    "length_offset": "m",
    "anchors": "m",
}
_AXES = "xyz"
_SPEC = re.compile(r"^(?P<name>[A-Za-z_]+)(?:\[(?P<cables>[^\]]*)\])?(?:\.(?P<axes>[a-z]+))?$")
# Scaled lengths are in units of this fraction of the robot's size: the least-squares trust
# region starts at a unit step (1 % of the robot, 14 cm on CoGiRo).
_LENGTH_SCALE = 0.01
# Scaled parameters may not push EA, w or mass below this fraction of their start.
_MIN_FRACTION = 1e-3


@dataclass(frozen=True)
class Entry:
    """One identified scalar: ``name``, its index in the parameter's array, its label."""

    name: str
    index: tuple[int, ...]
    label: str


def split_parameter_list(text: str) -> list[str]:
    """Split ``"EA,anchors[0,3].z"`` at the commas outside brackets."""
    parts, depth, current = [], 0, ""
    for ch in text:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(current.strip())
            current = ""
        else:
            current += ch
    parts.append(current.strip())
    return parts


def _entries(spec: str, m: int) -> list[Entry]:
    match = _SPEC.match(spec.strip()) if isinstance(spec, str) else None
    allowed = ", ".join(map(repr, PARAMETER_NAMES))
    if match is None or match["name"] not in PARAMETER_NAMES:
        raise ValueError(
            f"params: unknown parameter {spec!r}; allowed: {allowed}, optionally with cables "
            "NAME[i,j] (per-cable parameters) and coordinates NAME.xyz (anchors, com_offset)"
        )
    name = match["name"]
    if match["cables"] is not None and name not in _PER_CABLE:
        raise ValueError(
            f"params: {spec!r} selects cables, but {name!r} is not per cable "
            f"(per-cable: {', '.join(_PER_CABLE)})"
        )
    if match["axes"] is not None and name not in _WITH_AXES:
        raise ValueError(
            f"params: {spec!r} selects coordinates, but {name!r} has none "
            f"(with coordinates: {', '.join(_WITH_AXES)})"
        )
    cables = list(range(m))
    if match["cables"] is not None:
        try:
            cables = [int(c) for c in match["cables"].split(",")]
        except ValueError:
            raise ValueError(
                f"params: {spec!r}: cables must be integers 0 to {m - 1} separated by commas, "
                f"got {match['cables']!r}"
            ) from None
        bad = [c for c in cables if not 0 <= c < m]
        if bad:
            raise ValueError(
                f"params: {spec!r}: cable {bad[0]} does not exist; the robot has cables "
                f"0 to {m - 1}"
            )
    axes = [0, 1, 2]
    if match["axes"] is not None:
        if any(a not in _AXES for a in match["axes"]):
            raise ValueError(
                f"params: {spec!r}: coordinates must be letters of 'xyz', got {match['axes']!r}"
            )
        axes = [_AXES.index(a) for a in match["axes"]]
    if name in ("EA", "w", "mass"):
        return [Entry(name, (), name)]
    if name == "com_offset":
        return [Entry(name, (k,), f"com_offset.{_AXES[k]}") for k in axes]
    if name == "anchors":
        return [Entry(name, (i, k), f"anchors[{i}].{_AXES[k]}") for i in cables for k in axes]
    return [Entry(name, (i,), f"{name}[{i}]") for i in cables]


@dataclass(frozen=True, eq=False)
class ParameterSet:
    """The identified entries of a calibration, their start values and scales.

    Attributes
    ----------
    entries : tuple of Entry
        One per identified scalar, in the order of the parameter vector.
    names : tuple of str
        The parameters involved (a subset of :data:`PARAMETER_NAMES`), in the order given.
    start : ndarray, shape (P,)
        Value of each entry before the calibration (physical units).
    scale : ndarray, shape (P,)
        theta = start + scale u: start for EA, w and mass, 1 % of the robot's size for lengths.
    """

    entries: tuple[Entry, ...]
    names: tuple[str, ...]
    start: FloatArray
    scale: FloatArray
    robot: Any
    mass: FloatArray

    @property
    def labels(self) -> tuple[str, ...]:
        """Label of each entry, e.g. ``"EA"``, ``"anchors[3].z"``."""
        return tuple(e.label for e in self.entries)

    @property
    def size(self) -> int:
        return len(self.entries)

    def theta(self, u: FloatArray) -> FloatArray:
        """Physical values of the entries for scaled parameters ``u``."""
        return self.start + self.scale * u

    def lower_bounds(self, shortest: FloatArray) -> FloatArray:
        """Lowest scaled value of each entry: EA, w, mass and the lengths stay positive.

        ``shortest`` (m,) is the shortest commanded length of each cable [m]: a length
        offset may not take more than all but ``_MIN_FRACTION`` of it.
        """
        out = np.full(self.size, -np.inf)
        for k, e in enumerate(self.entries):
            if e.name in _RELATIVE:
                out[k] = _MIN_FRACTION - 1.0
            elif e.name == "length_offset":
                out[k] = -(1.0 - _MIN_FRACTION) * float(shortest[e.index[0]]) / self.scale[k]
        return out

    def full_values(self, theta: FloatArray) -> dict[str, Any]:
        """Every named parameter as a float or array of its documented shape."""
        robot = self.robot
        values: dict[str, Any] = {}
        for name in self.names:
            if name == "EA":
                values[name] = float(np.mean(robot.EA))
            elif name == "EA_per_cable":
                values[name] = np.array(robot.EA, dtype=float)
            elif name == "w":
                values[name] = float(np.mean(robot.w))
            elif name == "mass":
                values[name] = float(np.mean(self.mass))
            elif name == "com_offset":
                values[name] = np.zeros(3)
            elif name == "length_offset":
                values[name] = np.zeros(robot.m)
            else:
                values[name] = np.array(robot.anchors, dtype=float)
        for e, v in zip(self.entries, theta, strict=True):
            if e.index:
                values[e.name][e.index] = v
            else:
                values[e.name] = float(v)
        return values

    def _shape(self, name: str) -> tuple[int, ...]:
        m = self.robot.m
        return {
            "EA_per_cable": (m,),
            "length_offset": (m,),
            "com_offset": (3,),
            "anchors": (m, 3),
        }.get(name, ())

    def _in_shapes(self, per_entry: list[Any], fill: Any) -> dict[str, Any]:
        """``per_entry`` (one value per entry) placed in each parameter's shape, ``fill``
        elsewhere."""
        out: dict[str, Any] = {}
        for name in self.names:
            shape = self._shape(name)
            out[name] = np.full(shape, fill) if shape else fill
        for e, v in zip(self.entries, per_entry, strict=True):
            if e.index:
                out[e.name][e.index] = v
            else:
                out[e.name] = v
        return out

    def identified(self) -> dict[str, Any]:
        """For each named parameter: True, or a bool array marking the identified entries."""
        return self._in_shapes([True] * self.size, False)

    def std_arrays(self, std: FloatArray) -> dict[str, Any]:
        """Standard errors in the shapes of :meth:`full_values` (0 for entries not fitted)."""
        return self._in_shapes([float(v) for v in std], 0.0)

    def apply(self, theta: FloatArray) -> tuple[Any, FloatArray, FloatArray]:
        """The robot, the per-measurement masses [kg] and the length offsets [m] for theta."""
        values = self.full_values(theta)
        robot = self.robot
        changes: dict[str, Any] = {}
        if "EA" in values:
            changes["EA"] = values["EA"]
        if "EA_per_cable" in values:
            changes["EA"] = values["EA_per_cable"]
        if "w" in values:
            changes["w"] = values["w"]
        if "com_offset" in values:
            changes["com"] = np.asarray(robot.com) + values["com_offset"]
        if "anchors" in values:
            changes["anchors"] = values["anchors"]
        if "mass" in values and values["mass"] < robot.mass:
            # A trial total mass below the platform's own (EA and mass trade off when the
            # data cannot separate them): forward statics reads the platform's mass only to
            # refuse a total below it, so the solve takes the trial total as the platform's.
            changes["mass"] = values["mass"]
        if changes:
            robot = robot.replace(**changes)
        mass = np.full_like(self.mass, values["mass"]) if "mass" in values else self.mass
        offset = values.get("length_offset", np.zeros(robot.m))
        return robot, mass, np.asarray(offset, dtype=float)


def robot_size(robot: Any) -> float:
    """Largest extent of the robot's anchors [m] (1 m for a degenerate robot)."""
    size = float(np.max(np.ptp(np.asarray(robot.anchors), axis=0)))
    return size if size > 0 else 1.0


def parse_parameters(params: Iterable[str] | str, robot: Any, mass: FloatArray) -> ParameterSet:
    """Read the ``params`` of :func:`cablesag.calibrate` into a :class:`ParameterSet`."""
    if isinstance(params, str):
        params = split_parameter_list(params)
    specs = list(params)
    if not specs:
        raise ValueError("params must name at least one parameter, got none")
    entries: list[Entry] = []
    names: list[str] = []
    for spec in specs:
        if not isinstance(spec, str):
            raise TypeError(f"params must be parameter names (str), got {spec!r}")
        for e in _entries(spec, robot.m):
            if any(e.label == f.label for f in entries):
                raise ValueError(f"params: {e.label!r} is given twice (in {spec!r})")
            entries.append(e)
            if e.name not in names:
                names.append(e.name)
    if "EA" in names and "EA_per_cable" in names:
        raise ValueError("params: give 'EA' (one for all cables) or 'EA_per_cable', not both")
    size = robot_size(robot)
    start = np.empty(len(entries))
    scale = np.empty(len(entries))
    for k, e in enumerate(entries):
        if e.name == "EA":
            start[k] = float(np.mean(robot.EA))
        elif e.name == "EA_per_cable":
            start[k] = float(robot.EA[e.index])
        elif e.name == "w":
            start[k] = float(np.mean(robot.w))
        elif e.name == "mass":
            start[k] = float(np.mean(mass))
        elif e.name == "anchors":
            start[k] = float(robot.anchors[e.index])
        else:
            start[k] = 0.0
        if e.name in _RELATIVE:
            if not start[k] > 0:
                raise ValueError(
                    f"params: {e.label!r} starts at {start[k]!r} [{_UNITS[e.name]}]; it must "
                    "start > 0 to be identified (set it in the robot first)"
                )
            scale[k] = start[k]
        else:
            scale[k] = _LENGTH_SCALE * size
    return ParameterSet(
        entries=tuple(entries),
        names=tuple(names),
        start=start,
        scale=scale,
        robot=robot,
        mass=mass,
    )


def unit_of(name: str) -> str:
    """Unit of a parameter name (a label such as ``"anchors[3].z"`` works too)."""
    base = _SPEC.match(name)
    return _UNITS[base["name"]] if base and base["name"] in _UNITS else ""
