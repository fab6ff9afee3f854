"""Our robot file format (TOML): read and write.

The format is documented field by field, with units, in ``docs/robot-format.md``. Reading
refuses unknown keys, values of the wrong type and every value the `Robot` refuses, with a
message naming the file and the field, e.g. ``"cogiro.toml: cables[3].EA must be > 0 [N],
got -1.0"``.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from cablesag.robot.description import MAX_CABLES, Pulleys, Robot, RobotFieldError

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "read_robot", "robot_from_toml", "save_robot"]

FORMAT_NAME = "cablesag-robot"
FORMAT_VERSION = 1

# Per-cable values, with their unit; each may be given per cable or once in [cable_defaults].
_PER_CABLE = {"EA": "N", "w": "N/m", "tension_min": "N", "tension_max": "N"}
_TOP_KEYS = {
    "format",
    "format_version",
    "name",
    "description",
    "gravity",
    "dof",
    "platform",
    "workspace",
    "cable_defaults",
    "cables",
}
_PLATFORM_KEYS = {"mass", "com", "inertia"}
_WORKSPACE_KEYS = {"lower", "upper"}
_CABLE_KEYS = {"name", "anchor", "attachment", "pulley", *_PER_CABLE}
_PULLEY_KEYS = {"radius", "entry"}
# The entry of a cable without a pulley (radius 0) in a robot with pulleys: not used.
_NO_PULLEY = (0.0, [0.0, 0.0, 1.0])
_CABLE_TABLE = re.compile(r"^[ \t]*\[\[[ \t]*cables[ \t]*\]\]", re.MULTILINE)


class _FileError(ValueError):
    pass


def _fail(source: str, text: str) -> _FileError:
    return _FileError(f"{source}: {text}")


def _check_keys(source: str, table: Mapping[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        place = f"{where}." if where else ""
        raise _fail(
            source,
            f"{place}{unknown[0]} is not a known field; allowed here: {', '.join(sorted(allowed))}",
        )


def _number(source: str, path: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(source, f"{path} must be a number [{unit}], got {value!r}")
    return float(value)


def _vector(source: str, path: str, value: Any, unit: str) -> list[float]:
    if not isinstance(value, list) or len(value) != 3:
        raise _fail(source, f"{path} must be a list of 3 numbers [x, y, z] [{unit}], got {value!r}")
    return [_number(source, f"{path}[{k}]", v, unit) for k, v in enumerate(value)]


def _table(source: str, path: str, value: Any) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _fail(source, f"{path} must be a table, got {value!r}")
    return value


def _require(source: str, table: Mapping[str, Any], key: str, path: str, what: str) -> Any:
    if key not in table:
        raise _fail(source, f"{path} is missing: {what}")
    return table[key]


def _pulley(source: str, path: str, value: Any) -> tuple[float, list[float]]:
    """A pulley table: (radius [m], entry direction)."""
    table = _table(source, path, value)
    _check_keys(source, table, _PULLEY_KEYS, path)
    radius = _number(
        source,
        f"{path}.radius",
        _require(source, table, "radius", f"{path}.radius", "the pulley radius [m], >= 0"),
        "m",
    )
    entry = _vector(
        source,
        f"{path}.entry",
        _require(
            source,
            table,
            "entry",
            f"{path}.entry",
            "the direction [x, y, z] in which the cable enters the pulley at its anchor",
        ),
        "-",
    )
    return radius, entry


def robot_from_toml(data: Mapping[str, Any], *, source: str = "<robot>") -> Robot:
    """Build a robot from the parsed content of one of our TOML files.

    Parameters
    ----------
    data : mapping
        The parsed TOML document.
    source : str
        Name of the file, used at the start of every error text.
    """
    _check_keys(source, data, _TOP_KEYS, "")
    fmt = data.get("format", FORMAT_NAME)
    if fmt != FORMAT_NAME:
        raise _fail(source, f"format must be {FORMAT_NAME!r}, got {fmt!r}")
    version = data.get("format_version", FORMAT_VERSION)
    if isinstance(version, bool) or version != FORMAT_VERSION:
        raise _fail(source, f"format_version must be {FORMAT_VERSION}, got {version!r}")

    name = _require(source, data, "name", "name", "a short name for the robot, e.g. 'cogiro'")
    if not isinstance(name, str):
        raise _fail(source, f"name must be a string, got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _fail(source, f"description must be a string, got {description!r}")
    gravity = _number(source, "gravity", data.get("gravity", 9.81), "m/s^2")
    dof = data.get("dof", 6)
    if isinstance(dof, bool) or not isinstance(dof, int):
        raise _fail(source, f"dof must be an integer from 1 to 6, got {dof!r}")

    platform = _table(
        source,
        "platform",
        _require(source, data, "platform", "[platform]", "a table with mass [kg] and com [m]"),
    )
    _check_keys(source, platform, _PLATFORM_KEYS, "platform")
    mass = _number(
        source,
        "platform.mass",
        _require(source, platform, "mass", "platform.mass", "the platform mass [kg], > 0"),
        "kg",
    )
    com = _vector(
        source,
        "platform.com",
        _require(
            source,
            platform,
            "com",
            "platform.com",
            "the centre of mass [x, y, z] in the platform frame [m]",
        ),
        "m",
    )
    inertia_raw = platform.get("inertia", [[0.0] * 3] * 3)
    if not isinstance(inertia_raw, list) or len(inertia_raw) != 3:
        raise _fail(
            source,
            f"platform.inertia must be a 3 x 3 list of lists [kg m^2], got {inertia_raw!r}",
        )
    inertia = [
        _vector(source, f"platform.inertia[{r}]", row, "kg m^2")
        for r, row in enumerate(inertia_raw)
    ]

    bounds = None
    if "workspace" in data:
        workspace = _table(source, "workspace", data["workspace"])
        _check_keys(source, workspace, _WORKSPACE_KEYS, "workspace")
        bounds = [
            _vector(
                source,
                f"workspace.{key}",
                _require(
                    source,
                    workspace,
                    key,
                    f"workspace.{key}",
                    f"the {key} corner [x, y, z] of the workspace box [m]",
                ),
                "m",
            )
            for key in ("lower", "upper")
        ]

    defaults = _table(source, "cable_defaults", data.get("cable_defaults", {}))
    _check_keys(source, defaults, {*_PER_CABLE, "pulley"}, "cable_defaults")
    default_values = {
        k: _number(source, f"cable_defaults.{k}", v, _PER_CABLE[k])
        for k, v in defaults.items()
        if k != "pulley"
    }
    default_pulley = (
        _pulley(source, "cable_defaults.pulley", defaults["pulley"])
        if "pulley" in defaults
        else None
    )

    cables = _require(source, data, "cables", "[[cables]]", "one [[cables]] table per cable")
    if not isinstance(cables, list) or not all(isinstance(c, Mapping) for c in cables):
        raise _fail(source, "cables must be an array of tables, one [[cables]] per cable")
    anchors, attachments, names = [], [], []
    per_cable: dict[str, list[float]] = {k: [] for k in _PER_CABLE}
    origin: dict[str, list[str]] = {k: [] for k in (*_PER_CABLE, "pulleys.radius", "pulleys.entry")}
    pulleys: list[tuple[float, list[float]]] = []
    for i, cable in enumerate(cables):
        where = f"cables[{i}]"
        _check_keys(source, cable, _CABLE_KEYS, where)
        name_i = cable.get("name", f"cable {i + 1}")
        if not isinstance(name_i, str):
            raise _fail(source, f"{where}.name must be a string, got {name_i!r}")
        names.append(name_i)
        anchors.append(
            _vector(
                source,
                f"{where}.anchor",
                _require(
                    source,
                    cable,
                    "anchor",
                    f"{where}.anchor",
                    "the exit point A [x, y, z], world frame [m]",
                ),
                "m",
            )
        )
        attachments.append(
            _vector(
                source,
                f"{where}.attachment",
                _require(
                    source,
                    cable,
                    "attachment",
                    f"{where}.attachment",
                    "the attachment point b [x, y, z], platform frame [m]",
                ),
                "m",
            )
        )
        for key, unit in _PER_CABLE.items():
            if key in cable:
                per_cable[key].append(_number(source, f"{where}.{key}", cable[key], unit))
                origin[key].append(f"{where}.{key}")
            elif key in default_values:
                per_cable[key].append(default_values[key])
                origin[key].append(f"cable_defaults.{key}")
            else:
                raise _fail(
                    source,
                    f"{where}.{key} is missing [{unit}]: give it in this cable's table or once "
                    f"for all cables in [cable_defaults]",
                )
        if "pulley" in cable:
            pulleys.append(_pulley(source, f"{where}.pulley", cable["pulley"]))
            place = f"{where}.pulley"
        elif default_pulley is not None:
            pulleys.append(default_pulley)
            place = "cable_defaults.pulley"
        else:
            pulleys.append(_NO_PULLEY)
            place = f"{where} (no pulley)"
        origin["pulleys.radius"].append(f"{place}.radius")
        origin["pulleys.entry"].append(f"{place}.entry")
    if not cables:
        raise _fail(source, "cables is empty: give one [[cables]] table per cable")
    with_pulleys = default_pulley is not None or any("pulley" in c for c in cables)

    try:
        return Robot(
            name=name,
            anchors=np.array(anchors),
            attachments=np.array(attachments),
            EA=np.array(per_cable["EA"]),
            w=np.array(per_cable["w"]),
            tension_min=np.array(per_cable["tension_min"]),
            tension_max=np.array(per_cable["tension_max"]),
            mass=mass,
            com=np.array(com),
            inertia=np.array(inertia),
            gravity=gravity,
            dof=dof,
            cable_names=tuple(names),
            **({} if bounds is None else {"bounds": np.array(bounds)}),
            description=description,
            pulleys=Pulleys(
                radius=np.array([p[0] for p in pulleys]), entry=np.array([p[1] for p in pulleys])
            )
            if with_pulleys
            else None,
        )
    except RobotFieldError as exc:
        raise _fail(source, _restate(exc, origin, len(cables))) from exc


def _restate(exc: RobotFieldError, origin: dict[str, list[str]], m: int) -> str:
    """The text of a refusal of the `Robot`, with the field named as in the file."""
    f, c, k = exc.field, exc.cable, exc.component
    tail = f"{exc.requirement}, got {exc.value!r}"
    if f == "anchors" and c is None:
        return f"cables holds {m} cables: {exc.requirement.replace('must hold', 'need')}"
    cable_field = {"anchors": "anchor", "attachments": "attachment", "cable_names": "name"}
    if c is not None and (f in cable_field or f in origin):
        path = f"cables[{c}].{cable_field[f]}" if f in cable_field else origin[f][c]
        if path.startswith("cable_defaults"):
            path += f" (for cables[{c}])"
        return f"{path}{f'[{k}]' if k is not None else ''} {tail}"
    simple = {
        "mass": "platform.mass",
        "com": "platform.com",
        "inertia": "platform.inertia",
        "gravity": "gravity",
        "dof": "dof",
        "name": "name",
        "description": "description",
    }
    if f in simple:
        return f"{simple[f]}{f'[{k}]' if k is not None else ''} {tail}"
    match = re.fullmatch(r"(inertia|bounds)\[(\d)\]", f)
    if match:
        row = int(match.group(2))
        path = (
            f"platform.inertia[{row}]"
            if match.group(1) == "inertia"
            else f"workspace.{('lower', 'upper')[row]}"
        )
        return f"{path}{f'[{k}]' if k is not None else ''} {tail}"
    if f == "bounds":
        return f"workspace.lower{f'[{k}]' if k is not None else ''} {tail}"
    return str(exc)


def read_robot(path: str | Path, *, source: str | None = None) -> Robot:
    """Read a robot from one of our TOML files.

    Parameters
    ----------
    path : str or Path
        The ``.toml`` file.
    source : str, optional
        Name of the file in error texts; default the path as given.
    """
    path = Path(path)
    label = source or str(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"{label}: cannot read the robot file: {exc.strerror}") from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ValueError(
            f"{label}: a robot file must be UTF-8 text, but byte {raw[exc.start]:#04x} on line "
            f"{line} is not UTF-8 (save the file as UTF-8)"
        ) from None
    # Counted before parsing, which takes a minute for a million cables.
    tables = len(_CABLE_TABLE.findall(text))
    if tables > MAX_CABLES:
        raise ValueError(
            f"{label}: cables holds {tables} [[cables]] tables, more than MAX_CABLES = "
            f"{MAX_CABLES} (the tension distribution needs m x m matrices per pose)"
        )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{label}: not valid TOML: {_decode_context(exc, text)}") from exc
    return robot_from_toml(data, source=label)


def _decode_context(exc: tomllib.TOMLDecodeError, text: str) -> str:
    """Quote the offending line, so that the message shows which field is wrong."""
    match = re.search(r"line (\d+)", str(exc))
    if not match:
        return str(exc)
    lines = text.splitlines()
    number = int(match.group(1))
    if 1 <= number <= len(lines):
        return f"{exc} in {lines[number - 1].strip()!r} (a text value needs quotes, a number none)"
    return str(exc)


def robot_to_toml(robot: Robot) -> dict[str, Any]:
    """The TOML document of a robot (values shared by all cables go into [cable_defaults])."""
    doc: dict[str, Any] = {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "name": robot.name,
        "description": robot.description,
        "gravity": robot.gravity,
        "dof": robot.dof,
        "platform": {
            "mass": robot.mass,
            "com": robot.com.tolist(),
            "inertia": robot.inertia.tolist(),
        },
        "workspace": {"lower": robot.bounds[0].tolist(), "upper": robot.bounds[1].tolist()},
    }
    shared: dict[str, Any] = {
        k: float(getattr(robot, k)[0])
        for k in _PER_CABLE
        if np.all(getattr(robot, k) == getattr(robot, k)[0])
    }
    pulleys = robot.pulleys
    own_pulleys = pulleys is not None and not (
        np.all(pulleys.radius == pulleys.radius[0]) and np.all(pulleys.entry == pulleys.entry[0])
    )
    if pulleys is not None and not own_pulleys:
        shared["pulley"] = {
            "radius": float(pulleys.radius[0]),
            "entry": pulleys.entry[0].tolist(),
        }
    if shared:
        doc["cable_defaults"] = shared
    cables = []
    for i in range(robot.m):
        cable: dict[str, Any] = {
            "name": robot.cable_names[i],
            "anchor": robot.anchors[i].tolist(),
            "attachment": robot.attachments[i].tolist(),
        }
        for key in _PER_CABLE:
            if key not in shared:
                cable[key] = float(getattr(robot, key)[i])
        if own_pulleys:
            assert pulleys is not None
            cable["pulley"] = {
                "radius": float(pulleys.radius[i]),
                "entry": pulleys.entry[i].tolist(),
            }
        cables.append(cable)
    doc["cables"] = cables
    return doc


def save_robot(robot: Robot, path: str | Path) -> Path:
    """Write a robot to one of our TOML files; `read_robot` gives the same robot back.

    Parameters
    ----------
    robot : Robot
        The robot.
    path : str or Path
        The ``.toml`` file to write (replaced atomically: a temporary file renamed).

    Returns
    -------
    Path
        The file written.
    """
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a Robot, got {type(robot).__name__}")
    path = Path(path)
    doc = robot_to_toml(robot)
    # tomli_w writes floats with repr, which reads back to the same float64.
    header = (
        "# cablesag robot description; fields and units: docs/robot-format.md\n"
        "# lengths [m], forces [N], EA [N], w [N/m], mass [kg], inertia [kg m^2], "
        "gravity [m/s^2]\n"
    )
    from cablesag.output import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(header + tomli_w.dumps(doc, multiline_strings=True), encoding="utf-8")
    return path
