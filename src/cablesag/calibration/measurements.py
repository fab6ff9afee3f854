"""Measurement files: one row per measured equilibrium state of the robot.

The CSV format (docs/calibration.md): a header row, then one row per state. Columns, in any
order (blank lines and lines starting with ``#`` are skipped):

=====================================  =====  ==========================================
column                                 unit   meaning
=====================================  =====  ==========================================
``pose``                               -      optional label; rows with one label form one
                                              group for cross-validation
``L0_1`` ... ``L0_m``                  m      commanded unstrained length of each cable
``com_x``, ``com_y``, ``com_z``        m      or: the commanded centre of mass ...
``model``                              -      ... and the cable model whose lengths were
                                              commanded (``cablesag.cables.MODEL_NAMES``)
``euler_a``, ``euler_b``, ``euler_c``  rad    optional commanded orientation (default 0)
``mass``                               kg     total moving mass, > 0
``measured_x``, ``_y``, ``_z``         m      measured centre of mass, world frame
``measured_a``, ``_b``, ``_c``         rad    optional measured orientation (empty cells:
                                              not measured on that row)
=====================================  =====  ==========================================

A row gives either its lengths or its commanded pose and model; the lengths of a commanded
pose are those cablesag's inverse kinematics gives for that model on the robot given to the
reader (the nominal robot, which is what the controller commanded), with its default analysis
(massless tensions for ``massless`` and ``elastic``, the simplified one otherwise) and the
polygon tension distribution (the bounded QP for robots without m = dof + 2 cables).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cablesag._validation import FloatArray

__all__ = ["Measurements", "read_measurements"]

_COM = ("com_x", "com_y", "com_z")
_EULER = ("euler_a", "euler_b", "euler_c")
_MEASURED = ("measured_x", "measured_y", "measured_z")
_MEASURED_EULER = ("measured_a", "measured_b", "measured_c")


@dataclass(frozen=True, eq=False)
class Measurements:
    """The measured states of a file, ready for :func:`cablesag.calibrate`.

    Attributes
    ----------
    source : str
        The file read.
    labels : ndarray of str, shape (N,)
        The ``pose`` column (default: ``"row <line>"``).
    lines : ndarray of int, shape (N,)
        Line of each state in the file (1-based, the header is line 1).
    L0 : ndarray, shape (N, m)
        Commanded unstrained lengths [m] (given, or from the commanded pose and model).
    mass : ndarray, shape (N,)
        Total moving mass [kg].
    measured_com : ndarray, shape (N, 3)
        Measured centre of mass [m].
    measured_euler : ndarray, shape (N, 3) or None
        Measured Euler angles [rad], NaN rows where not measured; None if no row has them.
    commanded_com : ndarray, shape (N, 3)
        Commanded centre of mass [m], NaN rows where the row gave lengths.
    model : ndarray of str, shape (N,)
        The model whose lengths were commanded ("" where the row gave lengths).
    """

    source: str
    labels: np.ndarray
    lines: np.ndarray
    L0: FloatArray
    mass: FloatArray
    measured_com: FloatArray
    measured_euler: FloatArray | None
    commanded_com: FloatArray
    model: np.ndarray

    def __len__(self) -> int:
        return len(self.L0)

    def arguments(self) -> dict[str, Any]:
        """Keyword arguments of :func:`cablesag.calibrate` for these states."""
        known = np.all(np.isfinite(self.commanded_com))
        return {
            "L0": self.L0,
            "measured_com": self.measured_com,
            "mass": self.mass,
            "measured_euler": self.measured_euler,
            "groups": list(self.labels),
            "guess_com": self.commanded_com if known else None,
        }

    def describe(self, index: int) -> str:
        """``"P7 (line 8)"``: how messages name state ``index``."""
        return f"{self.labels[index]} (line {int(self.lines[index])})"


class _Where:
    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, line: int, column: str | None, text: str) -> ValueError:
        where = f"line {line}" + (f", column {column!r}" if column else "")
        return ValueError(f"{self.source}: {where}: {text}")


def _number(
    where: _Where, line: int, column: str, cell: str, unit: str, *, positive=False
) -> float:
    try:
        value = float(cell)
    except ValueError:
        raise where.error(line, column, f"must be a number [{unit}], got {cell!r}") from None
    if not math.isfinite(value):
        raise where.error(line, column, f"must be finite [{unit}], got {cell!r}")
    if positive and not value > 0:
        raise where.error(line, column, f"must be > 0 [{unit}], got {cell!r}")
    return value


def read_measurements(path: str | Path, robot: Any) -> Measurements:
    """Read a measurement CSV file (format in the module text and docs/calibration.md).

    Parameters
    ----------
    path : str or Path
        The CSV file.
    robot : Robot
        The nominal robot: the number of cables, and the lengths of commanded poses.

    Returns
    -------
    Measurements

    Raises
    ------
    ValueError
        Naming the file, the line, the column, the value and what is allowed.
    """
    from cablesag.cables import MODEL_NAMES

    path = Path(path)
    where = _Where(str(path))
    if not path.is_file():
        raise ValueError(f"measurements file {str(path)!r} does not exist")
    m = robot.m
    length_cols = tuple(f"L0_{i + 1}" for i in range(m))
    allowed = ("pose", *length_cols, *_COM, "model", *_EULER, "mass", *_MEASURED, *_MEASURED_EULER)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a UTF-8 text file ({exc.reason})") from None
    rows: list[tuple[int, list[str]]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        if raw.strip() and not raw.lstrip().startswith("#"):
            rows.append((number, next(csv.reader([raw]))))
    if not rows:
        raise ValueError(f"{path}: empty: need a header row and one row per measured state")
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    for k, name in enumerate(header):
        if name not in allowed:
            hint = ""
            if name.startswith("L0_"):
                hint = f" (the robot {robot.name!r} has {m} cables: L0_1 to L0_{m})"
            raise where.error(
                header_line,
                None,
                f"unknown column {name!r} (column {k + 1}){hint}; allowed: pose, L0_1..L0_{m}, "
                f"{', '.join(_COM)}, model, {', '.join(_EULER)}, mass, {', '.join(_MEASURED)}, "
                f"{', '.join(_MEASURED_EULER)}",
            )
        if header.count(name) > 1:
            raise where.error(header_line, None, f"column {name!r} appears twice")
    cols = set(header)
    for group in (_MEASURED, ("mass",)):
        missing = [c for c in group if c not in cols]
        if missing:
            raise where.error(header_line, None, f"missing column {missing[0]!r} (required)")
    has_lengths = any(c in cols for c in length_cols)
    has_pose = any(c in cols for c in (*_COM, "model"))
    if has_lengths:
        missing = [c for c in length_cols if c not in cols]
        if missing:
            raise where.error(
                header_line, None, f"missing column {missing[0]!r}: give L0_1 to L0_{m}"
            )
    if has_pose:
        missing = [c for c in (*_COM, "model") if c not in cols]
        if missing:
            raise where.error(
                header_line,
                None,
                f"missing column {missing[0]!r}: a commanded pose needs com_x, com_y, com_z and "
                "model",
            )
    if not (has_lengths or has_pose):
        raise where.error(
            header_line,
            None,
            f"no commanded state: give the lengths L0_1..L0_{m}, or com_x, com_y, com_z and model",
        )
    for angles in (_EULER, _MEASURED_EULER):
        present = [c for c in angles if c in cols]
        if present and len(present) < 3:
            absent = next(c for c in angles if c not in cols)
            raise where.error(header_line, None, f"missing column {absent!r} (with {present[0]!r})")
    index = {name: k for k, name in enumerate(header)}
    data = rows[1:]
    if not data:
        raise ValueError(f"{path}: no measured state after the header (line {header_line})")

    n = len(data)
    L0 = np.full((n, m), np.nan)
    mass = np.empty(n)
    measured = np.empty((n, 3))
    measured_euler = np.full((n, 3), np.nan)
    commanded = np.full((n, 3), np.nan)
    euler = np.zeros((n, 3))
    model = np.full(n, "", dtype=object)
    labels = np.empty(n, dtype=object)
    lines = np.array([number for number, _ in data])
    for j, (line, cells) in enumerate(data):
        if len(cells) != len(header):
            raise where.error(
                line, None, f"{len(cells)} cells, but the header has {len(header)} columns"
            )
        cell = {name: cells[k].strip() for name, k in index.items()}
        labels[j] = cell.get("pose") or f"row {line}"
        mass[j] = _number(where, line, "mass", cell["mass"], "kg", positive=True)
        for k, c in enumerate(_MEASURED):
            measured[j, k] = _number(where, line, c, cell[c], "m")
        if _MEASURED_EULER[0] in cell:
            given = [cell[c] for c in _MEASURED_EULER]
            if any(given) and not all(given):
                c = _MEASURED_EULER[[bool(g) for g in given].index(False)]
                raise where.error(line, c, "empty: give all three measured angles or none [rad]")
            if all(given):
                for k, c in enumerate(_MEASURED_EULER):
                    measured_euler[j, k] = _number(where, line, c, cell[c], "rad")
        lengths = [cell.get(c, "") for c in length_cols]
        pose = [cell.get(c, "") for c in (*_COM, "model")]
        if any(lengths) and any(pose):
            raise where.error(
                line,
                None,
                "gives both lengths (L0_*) and a commanded pose (com_*, model): give one",
            )
        if any(lengths):
            for k, c in enumerate(length_cols):
                if not cell[c]:
                    raise where.error(line, c, "empty: give every cable's length [m]")
                L0[j, k] = _number(where, line, c, cell[c], "m", positive=True)
        else:
            for k, c in enumerate(_COM):
                if c not in cell or not cell[c]:
                    raise where.error(
                        line,
                        c if c in cell else None,
                        f"no commanded state: give L0_1..L0_{m}, or com_x, com_y, com_z and model",
                    )
                commanded[j, k] = _number(where, line, c, cell[c], "m")
            name = cell["model"]
            if name not in MODEL_NAMES:
                raise where.error(
                    line,
                    "model",
                    f"must be one of {', '.join(MODEL_NAMES)}, got {name!r}",
                )
            model[j] = name
            for k, c in enumerate(_EULER):
                if cell.get(c):
                    euler[j, k] = _number(where, line, c, cell[c], "rad")
    _commanded_lengths(robot, L0, commanded, euler, mass, model, lines, where)
    return Measurements(
        source=str(path),
        labels=labels.astype(str),
        lines=lines,
        L0=L0,
        mass=mass,
        measured_com=measured,
        measured_euler=None if np.isnan(measured_euler).all() else measured_euler,
        commanded_com=commanded,
        model=model.astype(str),
    )


def _commanded_lengths(
    robot: Any,
    L0: FloatArray,
    com: FloatArray,
    euler: FloatArray,
    mass: FloatArray,
    model: np.ndarray,
    lines: np.ndarray,
    where: _Where,
) -> None:
    """Fill the rows of L0 given as a commanded pose with that model's lengths."""
    from cablesag.kinematics.inverse import InverseKinematicsResult, inverse_kinematics

    for name in dict.fromkeys(model.tolist()):
        if not name:
            continue
        rows = np.flatnonzero(model == name)
        ik = inverse_kinematics(
            robot,
            com=com[rows],
            euler=euler[rows],
            mass=mass[rows],
            model=name,
            method="polygon" if robot.m == robot.dof + 2 else "qp",
            nu_warn=math.inf,
            eta_warn=math.inf,
        )
        assert isinstance(ik, InverseKinematicsResult)  # one model: a single result
        lengths = np.asarray(ik.L0, dtype=float)
        bad = ~np.all(np.isfinite(lengths), axis=-1)
        if bad.any():
            j = int(rows[np.flatnonzero(bad)[0]])
            raise where.error(
                int(lines[j]),
                None,
                f"the commanded pose {com[j].tolist()} with {mass[j]:g} kg is not "
                f"wrench-feasible for robot {robot.name!r}: no {name} lengths",
            )
        L0[rows] = lengths
