"""Import of CASPR models: a ``*_bodies.xml`` and ``*_cables.xml`` pair becomes a `Robot`.

CASPR (Cable-robot Analysis and Simulation Platform for Research, BSD-3-Clause) describes a
robot by its rigid bodies and its cables. Only single-platform models are read: one
``link_rigid`` with a ``SPATIAL_EULER_XYZ`` joint, each cable running from the base (link 0) to
the platform (link 1), or over a swivel pulley (``base_rotating_pulley``: its fixed entry point
becomes the anchor, with its radius and entry vector) to the platform. CASPR's cables are ideal,
so the user gives EA and w.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from cablesag._validation import FloatArray
from cablesag.robot.description import Robot, RobotFieldError

__all__ = ["caspr_pair", "load_caspr"]


def caspr_pair(path: str | Path) -> tuple[Path, Path]:
    """The (bodies, cables) files of a CASPR model from either of them.

    Parameters
    ----------
    path : str or Path
        ``<model>_cables.xml`` or ``<model>_bodies.xml``.
    """
    path = Path(path)
    name = path.name
    for suffix in ("_cables.xml", "_bodies.xml"):
        if name.endswith(suffix):
            stem = name[: -len(suffix)]
            bodies = path.with_name(f"{stem}_bodies.xml")
            cables = path.with_name(f"{stem}_cables.xml")
            for f in (bodies, cables):
                if not f.is_file():
                    raise ValueError(
                        f"{path}: a CASPR model needs {f.name} beside it, and it is not there"
                    )
            return bodies, cables
    raise ValueError(
        f"{path}: a CASPR model file must be named <model>_cables.xml (with <model>_bodies.xml "
        f"beside it), got {name!r}"
    )


def _parse(path: Path) -> ET.Element:
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"{path.name}: not valid XML: {exc}{_encoding_hint(path)}") from exc
    except OSError as exc:
        raise ValueError(f"{path}: cannot read: {exc.strerror}") from exc


def _encoding_hint(path: Path) -> str:
    """Why a file that fails to parse may do so: bytes that are not UTF-8 in a UTF-8 file."""
    try:
        raw = path.read_bytes()
    except OSError:  # pragma: no cover - it was just read
        return ""
    declared = re.match(rb"<\?xml[^>]*encoding=[\"']([A-Za-z0-9._-]+)", raw)
    if declared is not None and declared.group(1).lower() not in (b"utf-8", b"utf8"):
        return ""
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        return (
            f" (byte {raw[exc.start]:#04x} on line {line} is not UTF-8, the file's encoding: "
            "save it as UTF-8)"
        )
    return ""


def _text(source: str, elem: ET.Element | None, where: str) -> str:
    if elem is None or elem.text is None or not elem.text.strip():
        raise ValueError(f"{source}: {where} is missing")
    return elem.text.strip()


def _numbers(source: str, text: str, where: str, n: int, unit: str) -> list[float]:
    parts = text.split()
    try:
        values = [float(p) for p in parts]
    except ValueError as exc:
        raise ValueError(f"{source}: {where} must hold {n} numbers [{unit}], got {text!r}") from exc
    if len(values) != n:
        raise ValueError(f"{source}: {where} must hold {n} numbers [{unit}], got {text!r}")
    return values


def _platform(bodies: Path) -> dict[str, Any]:
    src = bodies.name
    root = _parse(bodies)
    links = root.findall("./links/link_rigid")
    if len(links) != 1:
        raise ValueError(
            f"{src}: links must hold exactly one link_rigid (a single platform), got {len(links)}"
        )
    link = links[0]
    joint = link.find("joint")
    if joint is None:
        raise ValueError(f"{src}: link_rigid.joint is missing")
    jtype = joint.get("type", "")
    if jtype != "SPATIAL_EULER_XYZ":
        raise ValueError(
            f"{src}: link_rigid.joint type must be 'SPATIAL_EULER_XYZ' (a 6-DOF platform), "
            f"got {jtype!r}"
        )
    parent = link.find("./parent/location")
    offset = np.zeros(3)
    if parent is not None and parent.text and parent.text.strip():
        offset = np.array(_numbers(src, parent.text, "link_rigid.parent.location", 3, "m"))
    q_min = _numbers(src, joint.get("q_min", ""), "link_rigid.joint q_min", 6, "m, rad")
    q_max = _numbers(src, joint.get("q_max", ""), "link_rigid.joint q_max", 6, "m, rad")
    phys = link.find("physical")
    if phys is None:
        raise ValueError(f"{src}: link_rigid.physical is missing")
    mass_text = _text(src, phys.find("mass"), "link_rigid.physical.mass")
    mass = _numbers(src, mass_text, "link_rigid.physical.mass", 1, "kg")[0]
    com = np.array(
        _numbers(
            src,
            _text(src, phys.find("com_location"), "link_rigid.physical.com_location"),
            "link_rigid.physical.com_location",
            3,
            "m",
        )
    )
    inertia_el = phys.find("inertia")
    if inertia_el is None:
        raise ValueError(f"{src}: link_rigid.physical.inertia is missing")
    entries = {}
    for key in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"):
        where = f"link_rigid.physical.inertia.{key}"
        entries[key] = _numbers(src, _text(src, inertia_el.find(key), where), where, 1, "kg m^2")[0]
    # CASPR assembles the matrix from the entries as written, off-diagonals included.
    e = entries
    inertia = np.array(
        [
            [e["Ixx"], e["Ixy"], e["Ixz"]],
            [e["Ixy"], e["Iyy"], e["Iyz"]],
            [e["Ixz"], e["Iyz"], e["Izz"]],
        ]
    )
    ref = inertia_el.get("ref", "com")
    if ref == "joint":
        # Parallel-axis theorem: from the joint frame origin to the centre of mass.
        inertia = inertia - mass * (com @ com * np.eye(3) - np.outer(com, com))
    elif ref != "com":
        raise ValueError(
            f"{src}: link_rigid.physical.inertia ref must be 'com' or 'joint', got {ref!r}"
        )
    return {
        "link_name": link.get("name", ""),
        "mass": mass,
        "com": com,
        "inertia": inertia,
        "bounds": np.array([q_min[:3], q_max[:3]]) + offset,
        "offset": offset,
    }


def _pulley(source: str, pulley: ET.Element, where: str) -> tuple[np.ndarray, float, list[float]]:
    """A ``base_rotating_pulley``: its fixed entry point [m], radius [m] and entry vector."""
    values = [
        _numbers(source, _text(source, pulley.find(tag), f"{where}.{tag}"), f"{where}.{tag}", n, u)
        for tag, n, u in (
            ("fixed_location", 3, "m"),
            ("pulley_radius", 1, "m"),
            ("cable_entry_vector", 3, "-"),
        )
    ]
    return np.array(values[0]), values[1][0], values[2]


def _cables(cables: Path, cable_set: str | None, com: np.ndarray) -> dict[str, Any]:
    src = cables.name
    root = _parse(cables)
    sets = root.findall("cable_set")
    ids = [s.get("id", "") for s in sets]
    wanted = cable_set or root.get("default_cable_set") or (ids[0] if ids else "")
    chosen = [s for s in sets if s.get("id") == wanted]
    if not chosen:
        raise ValueError(
            f"{src}: cable_set {wanted!r} not found; the file has {', '.join(map(repr, ids))}"
        )
    names: list[str] = []
    anchors, attachments, fmin, fmax = [], [], [], []
    radii: list[float] = []
    entries: list[list[float]] = []
    any_pulley = False
    for i, cable in enumerate(c for c in chosen[0] if c.tag.startswith("cable_")):
        name = cable.get("name", f"cable {i + 1}")
        where = f"cable_set {wanted!r}, cable {i} ({name!r})"
        points = cable.findall("./attachments/attachment")
        pulleys = cable.findall("./attachments/base_rotating_pulley")
        unread = sorted(
            {e.tag for e in cable.findall("./attachments/*")}
            - {"attachment", "base_rotating_pulley"}
        )
        if unread:
            raise ValueError(
                f"{src}: {where}: attachments holds {unread[0]!r}, which cablesag does not read "
                f"(it reads attachment and base_rotating_pulley)"
            )
        if pulleys and (len(pulleys) != 1 or len(points) != 1):
            raise ValueError(
                f"{src}: {where}: with a base_rotating_pulley, attachments must hold that pulley "
                f"and 1 attachment point (platform), got {len(pulleys)} pulleys and "
                f"{len(points)} attachment points"
            )
        if not pulleys and len(points) != 2:
            raise ValueError(
                f"{src}: {where}: attachments must hold 2 attachment points (base and "
                f"platform), got {len(points)}"
            )
        by_link: dict[int, np.ndarray] = {}
        for point in points:
            link_text = _text(src, point.find("link"), f"{where}: attachment.link")
            if link_text not in ("0", "1"):
                raise ValueError(
                    f"{src}: {where}: attachment.link must be 0 (base) or 1 (platform), "
                    f"got {link_text!r}"
                )
            loc = _text(src, point.find("location"), f"{where}: attachment.location")
            by_link[int(link_text)] = np.array(
                _numbers(src, loc, f"{where}: attachment.location", 3, "m")
            )
        radius, entry = 0.0, [0.0, 0.0, 1.0]  # no pulley (the entry is then not used)
        if pulleys:
            if 1 not in by_link:
                raise ValueError(
                    f"{src}: {where}: with a base_rotating_pulley, the attachment must be on "
                    f"link 1 (platform), got link 0"
                )
            by_link[0], radius, entry = _pulley(src, pulleys[0], f"{where}: base_rotating_pulley")
            any_pulley = True
        if set(by_link) != {0, 1}:
            raise ValueError(
                f"{src}: {where}: needs one attachment on link 0 (base) and one on link 1 "
                f"(platform), got links {sorted(by_link)}"
            )
        radii.append(radius)
        entries.append(entry)
        reference = cable.get("attachment_reference", "joint")
        b = by_link[1]
        if reference == "com":
            b = b + com
        elif reference != "joint":
            raise ValueError(
                f"{src}: {where}: attachment_reference must be 'joint' or 'com', got {reference!r}"
            )
        props = cable.find("properties")
        limits = []
        for key in ("force_min", "force_max"):
            el = props.find(key) if props is not None else None
            limits.append(
                _numbers(
                    src,
                    _text(src, el, f"{where}: properties.{key}"),
                    f"{where}: properties.{key}",
                    1,
                    "N",
                )[0]
            )
        if name in names:
            raise ValueError(
                f"{src}: {where}: cable names must be unique, but cable {names.index(name)} "
                f"of the set is also named {name!r}"
            )
        names.append(name)
        anchors.append(by_link[0])
        attachments.append(b)
        fmin.append(limits[0])
        fmax.append(limits[1])
    if not names:
        raise ValueError(f"{src}: cable_set {wanted!r} holds no cable")
    return {
        "set": wanted,
        "names": tuple(names),
        "anchors": np.array(anchors),
        "attachments": np.array(attachments),
        "tension_min": np.array(fmin),
        "tension_max": np.array(fmax),
        "pulleys": (np.array(radii), np.array(entries)) if any_pulley else None,
    }


def load_caspr(
    path: str | Path,
    *,
    EA: ArrayLike | None,
    w: ArrayLike | None,
    tension_min: ArrayLike | None = None,
    tension_max: ArrayLike | None = None,
    mass: float | None = None,
    cable_set: str | None = None,
    gravity: float = 9.81,
    name: str | None = None,
) -> Robot:
    """Build a robot from a CASPR model.

    Parameters
    ----------
    path : str or Path
        ``<model>_cables.xml`` (or ``<model>_bodies.xml``); the other file must be beside it.
    EA : array_like, shape (m,) or scalar
        Axial stiffness of the cables [N]; CASPR's cables are ideal, so it must be given.
    w : array_like, shape (m,) or scalar
        Weight per unit length of the cables [N/m]; must be given.
    tension_min, tension_max : array_like, shape (m,) or scalar, optional
        Tension limits [N]; default CASPR's force_min and force_max.
    mass : float, optional
        Platform mass [kg]; default the model's.
    cable_set : str, optional
        Id of the cable set; default the file's ``default_cable_set``.
    gravity : float
        [m/s^2].
    name : str, optional
        Name of the robot; default the model's file prefix in lower case.

    Returns
    -------
    Robot
        Poses are those of the platform frame in CASPR's base frame: the workspace box is
        CASPR's q_min, q_max (position part) shifted by the joint's ``parent`` location.
    """
    bodies, cables = caspr_pair(path)
    platform = _platform(bodies)
    data = _cables(cables, cable_set, platform["com"])
    m = len(data["names"])
    missing = [k for k, v in (("EA", EA), ("w", w)) if v is None]
    if missing:
        raise ValueError(
            f"{cables.name}: CASPR cables are ideal (no stiffness, no weight), so pass "
            f"{' and '.join(f'{k}=' for k in missing)} to load_robot (--EA and --w on the "
            f"command line): EA [N] and w [N/m], each a number or {m} values, one per cable "
            f"(e.g. EA=287178.5, w=0.62784 for CoGiRo's 4 mm steel cables)"
        )
    stem = bodies.name[: -len("_bodies.xml")]
    try:
        robot = Robot(
            name=name or stem.lower(),
            anchors=data["anchors"],
            attachments=data["attachments"],
            # The Robot converts and checks these values itself.
            EA=cast(FloatArray, EA),
            w=cast(FloatArray, w),
            tension_min=data["tension_min"]
            if tension_min is None
            else cast(FloatArray, tension_min),
            tension_max=data["tension_max"]
            if tension_max is None
            else cast(FloatArray, tension_max),
            mass=platform["mass"] if mass is None else mass,
            com=platform["com"],
            inertia=platform["inertia"],
            gravity=gravity,
            dof=6,
            cable_names=data["names"],
            bounds=platform["bounds"],
            description=(
                f"Imported from the CASPR model {stem} ({bodies.name}, {cables.name}, link "
                f"{platform['link_name']!r}, cable set {data['set']!r}); cable EA and w given "
                f"by the user."
                + (
                    ""
                    if data["pulleys"] is None
                    else " Swivel pulleys (base_rotating_pulley): the anchors are their fixed "
                    "entry points."
                )
            ),
        )
        return robot if data["pulleys"] is None else robot.with_pulleys(*data["pulleys"])
    except RobotFieldError as exc:
        raise ValueError(f"{cables.name} / {bodies.name}: {exc}") from exc
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{cables.name}: {exc}") from exc
