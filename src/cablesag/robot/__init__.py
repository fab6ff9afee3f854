"""Robot descriptions: the `Robot` value, our TOML files, the built-in robots, CASPR models.

>>> from cablesag.robot import load_robot
>>> robot = load_robot("cogiro")
>>> robot.m, robot.mass
(8, 91.058)
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

from numpy.typing import ArrayLike

from cablesag.robot.description import Pulleys, Robot, RobotFieldError
from cablesag.robot.files import read_robot, save_robot

__all__ = ["Pulleys", "Robot", "RobotFieldError", "builtin_robots", "load_robot", "save_robot"]

DEFAULT_ROBOT = "cogiro"
_BUILTIN = ("cogiro", "cogiro-pulleys", "fast")


def builtin_robots() -> dict[str, Path]:
    """The robots shipped with cablesag: name -> its TOML file (the default first)."""
    folder = resources.files("cablesag.robot") / "data"
    return {name: Path(str(folder / f"{name}.toml")) for name in _BUILTIN}


def load_robot(
    name_or_path: str | Path = DEFAULT_ROBOT,
    *,
    EA: ArrayLike | None = None,
    w: ArrayLike | None = None,
    tension_min: ArrayLike | None = None,
    tension_max: ArrayLike | None = None,
    mass: float | None = None,
    cable_set: str | None = None,
) -> Robot:
    """Load a robot by built-in name, from one of our TOML files or from a CASPR model.

    Parameters
    ----------
    name_or_path : str or Path
        A built-in name (``"cogiro"``, the default, ``"cogiro-pulleys"`` or ``"fast"``), the
        path of one of our ``.toml`` files, or the path of a CASPR ``*_cables.xml`` file (its
        ``*_bodies.xml`` beside it).
    EA : array_like, shape (m,) or scalar, optional
        Axial stiffness of the cables [N]; required for a CASPR model, whose cables are ideal;
        replaces the file's values otherwise.
    w : array_like, shape (m,) or scalar, optional
        Weight per unit length of the cables [N/m]; required for a CASPR model.
    tension_min, tension_max : array_like, shape (m,) or scalar, optional
        Tension limits [N], replacing those of the file.
    mass : float, optional
        Platform mass [kg], replacing that of the file.
    cable_set : str, optional
        For a CASPR model: the id of the cable set (default: the file's default set).

    Returns
    -------
    Robot
    """
    if isinstance(name_or_path, str) and name_or_path.lower() in _BUILTIN:
        name = name_or_path.lower()
        robot = read_robot(builtin_robots()[name], source=f"{name}.toml (built-in)")
        path = None
    else:
        if not isinstance(name_or_path, str | Path):
            raise ValueError(
                f"name_or_path must be a built-in robot name or a file path, got {name_or_path!r}"
            )
        path = Path(name_or_path)
        if not path.is_file():
            raise ValueError(
                f"robot {str(name_or_path)!r} is neither a built-in robot "
                f"({', '.join(_BUILTIN)}) nor an existing file"
            )
        robot = None
    if path is not None and path.name.lower().endswith(".xml"):
        from cablesag.robot.caspr import load_caspr

        return load_caspr(
            path,
            EA=EA,
            w=w,
            tension_min=tension_min,
            tension_max=tension_max,
            mass=mass,
            cable_set=cable_set,
        )
    if path is not None:
        if path.suffix.lower() != ".toml":
            raise ValueError(
                f"robot file {str(path)!r} must be one of our .toml files or a CASPR "
                f"*_cables.xml, got the suffix {path.suffix!r}"
            )
        robot = read_robot(path)
    assert robot is not None
    if cable_set is not None:
        raise ValueError(f"cable_set applies to CASPR models only, got {cable_set!r}")
    changes: dict[str, Any] = {
        k: v
        for k, v in {
            "EA": EA,
            "w": w,
            "tension_min": tension_min,
            "tension_max": tension_max,
            "mass": mass,
        }.items()
        if v is not None
    }
    return robot.replace(**changes) if changes else robot
