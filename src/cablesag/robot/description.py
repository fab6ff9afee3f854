"""The robot description: a frozen, validated value.

A robot is data: per cable the exit point A_i (world frame) and the attachment point b_i
(platform frame), the axial stiffness EA, the weight per unit length w and the tension limits;
the platform's mass, centre of mass and inertia; gravity; optionally a swivel pulley per cable
(`Pulleys`), A_i then being the fixed point where the cable enters it. Every array is stored as
a read-only float64 copy and checked on construction, so a ``Robot`` that exists is a valid one.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cablesag._validation import FloatArray, not_a_number

__all__ = [
    "LIMITS_RTOL",
    "MAX_CABLES",
    "Pulleys",
    "Robot",
    "RobotFieldError",
    "tensions_within_limits",
]

_AXES = "xyz"

#: Most cables a robot may have. The tension distribution works on m x m matrices per pose
#: (its null-space basis and QR factors), so memory grows as m^2 and time faster; 1,000 cables
#: is far beyond any cable robot built and still takes megabytes per pose.
MAX_CABLES = 1000

#: Relative slack of `Robot.within_limits`: a tension that passes a limit by rounding only
#: (a distribution that put it on the bound) still counts as within it.
LIMITS_RTOL = 1e-9


def tensions_within_limits(
    tension_A: ArrayLike, tension_B: ArrayLike, tension_min: ArrayLike, tension_max: ArrayLike
) -> NDArray[np.bool_]:
    """Whether both end tensions of each cable lie within its tension limits.

    Parameters
    ----------
    tension_A, tension_B : array_like, shape (..., m)
        Tensions at the exit point A and at the attachment point B [N].
    tension_min, tension_max : array_like, shape (m,)
        The limits [N].

    Returns
    -------
    ndarray of bool, shape (..., m)
        ``tension_min <= tension_A, tension_B <= tension_max``, to `LIMITS_RTOL` of
        ``tension_max`` (rounding); False where a tension is NaN.
    """
    low, high = limit_band(tension_min, tension_max)
    tA = np.asarray(tension_A, dtype=np.float64)
    tB = np.asarray(tension_B, dtype=np.float64)
    inside = tA >= low
    inside &= tB >= low
    inside &= tA <= high
    inside &= tB <= high
    return inside


def limit_band(
    tension_min: ArrayLike, tension_max: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The band (low, high) (m,) [N] that `tensions_within_limits` accepts: the limits widened
    by `LIMITS_RTOL` of ``tension_max`` (internal interface: a one-pose solver precomputes it)."""
    high = np.asarray(tension_max, dtype=np.float64)
    slack = LIMITS_RTOL * high
    return np.asarray(tension_min, dtype=np.float64) - slack, high + slack


class RobotFieldError(ValueError):
    """A refused value of one field of a robot.

    It is a ``ValueError`` whose text names the field, the cable index (when the field is per
    cable), the value and what is allowed. The parts are kept as attributes so that the file
    readers can restate the error with the name the field has in their file.

    Attributes
    ----------
    field : str
        Name of the ``Robot`` field, e.g. ``"EA"``.
    requirement : str
        What is allowed, e.g. ``"must be > 0 [N]"``.
    value : object
        The offending value.
    cable : int or None
        Index of the cable (0-based) for per-cable fields.
    component : int or None
        Index of the component inside the cable's or the field's vector.
    """

    def __init__(
        self,
        field: str,
        requirement: str,
        value: Any,
        *,
        cable: int | None = None,
        component: int | None = None,
        cable_name: str | None = None,
    ) -> None:
        self.field = field
        self.requirement = requirement
        self.value = value
        self.cable = cable
        self.component = component
        index = [str(i) for i in (cable, component) if i is not None]
        if index and field.endswith("]"):
            label = f"{field[:-1]}, {', '.join(index)}]"  # e.g. "inertia[0, 1]"
        else:
            label = f"{field}[{', '.join(index)}]" if index else field
        text = f"{label} {requirement}, got {value!r}"
        if cable_name is not None:
            text += f" (cable {cable_name!r})"
        super().__init__(text)


def _readonly(arr: NDArray[Any]) -> FloatArray:
    out = np.array(arr, dtype=np.float64, copy=True)
    out.setflags(write=False)
    return out


def _float_array(name: str, value: Any, unit: str) -> FloatArray:
    why = not_a_number(value)
    if why is not None:
        raise RobotFieldError(
            name, f"must be a real number or an array of them [{unit}] ({why})", value
        )
    try:
        return np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise RobotFieldError(
            name, f"must be a real number or an array of them [{unit}]", value
        ) from exc


def _first(bad: NDArray[np.bool_]) -> tuple[int, ...]:
    return tuple(int(i) for i in np.argwhere(bad)[0])


@dataclass(frozen=True, eq=False, repr=False)
class Robot:
    """A cable-driven parallel robot with heavy, elastic cables.

    Per-cable values (``EA``, ``w``, ``tension_min``, ``tension_max``) may be given as one
    number for all cables.

    Parameters
    ----------
    name : str
        Short name, e.g. ``"cogiro"``.
    anchors : array_like, shape (m, 3)
        Cable exit points A_i in the world frame [m], 1 <= m <= `MAX_CABLES`; with
        ``pulleys``, the fixed points where the cables enter their pulleys.
    attachments : array_like, shape (m, 3)
        Cable attachment points b_i in the platform frame [m]. Shared points are allowed.
    EA : array_like, shape (m,) or scalar
        Axial stiffness E A0 of each cable [N], > 0.
    w : array_like, shape (m,) or scalar
        Weight per unit unstrained length of each cable [N/m], >= 0.
    tension_min, tension_max : array_like, shape (m,) or scalar
        Admissible cable tensions [N], 0 <= tension_min < tension_max.
    mass : float
        Mass of the platform [kg], > 0.
    com : array_like, shape (3,)
        Centre of mass of the platform in the platform frame [m].
    inertia : array_like, shape (3, 3)
        Inertia matrix of the platform about its centre of mass, axes of the platform frame
        [kg m^2]; symmetric positive semi-definite.
    gravity : float
        Acceleration of gravity along -z [m/s^2], > 0.
    dof : int
        Degrees of freedom of the platform (1 to 6); at least ``dof`` cables are needed.
    cable_names : tuple of str
        One name per cable, each different; default ``"cable 1"``, ``"cable 2"``, ...
    bounds : array_like, shape (2, 3), optional
        Box of the workspace of the platform origin, rows lower and upper corner [m]; default
        the box of the exit points.
    description : str
        Free text: where the data come from.
    pulleys : Pulleys, optional
        A swivel pulley per cable (radius 0 for a cable without one); None, the default, is
        the point model: every cable leaves from its anchor.
    """

    name: str
    anchors: FloatArray
    attachments: FloatArray
    EA: FloatArray
    w: FloatArray
    tension_min: FloatArray
    tension_max: FloatArray
    mass: float
    com: FloatArray = field(default_factory=lambda: np.zeros(3))
    inertia: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))
    gravity: float = 9.81
    dof: int = 6
    cable_names: tuple[str, ...] = ()
    bounds: FloatArray = None  # type: ignore[assignment]
    description: str = ""
    pulleys: Pulleys | None = None

    def __post_init__(self) -> None:
        put = object.__setattr__
        if not isinstance(self.name, str) or not self.name.strip():
            raise RobotFieldError("name", "must be a non-empty string", self.name)
        if not isinstance(self.description, str):
            raise RobotFieldError("description", "must be a string", self.description)

        anchors = _float_array("anchors", self.anchors, "m")
        if anchors.ndim != 2 or anchors.shape[1] != 3 or anchors.shape[0] == 0:
            raise RobotFieldError("anchors", "must have shape (m, 3) with m >= 1", anchors.shape)
        m = anchors.shape[0]
        if m > MAX_CABLES:
            raise RobotFieldError(
                "anchors",
                f"must hold at most MAX_CABLES = {MAX_CABLES} cables (the tension distribution "
                "needs m x m matrices per pose)",
                m,
            )
        names = self._check_names(m)
        put(self, "cable_names", names)

        dof = self.dof
        if isinstance(dof, bool) or not isinstance(dof, int | np.integer) or not 1 <= dof <= 6:
            raise RobotFieldError("dof", "must be an integer from 1 to 6", dof)
        put(self, "dof", int(dof))
        if m < dof:
            raise RobotFieldError(
                "anchors", f"must hold at least dof = {dof} cables (one row per cable)", m
            )

        attachments = _float_array("attachments", self.attachments, "m")
        if attachments.shape != (m, 3):
            raise RobotFieldError(
                "attachments", f"must have shape ({m}, 3), one row per cable", attachments.shape
            )
        for fname, arr in (("anchors", anchors), ("attachments", attachments)):
            self._check_finite(fname, arr, "m", names)
        put(self, "anchors", _readonly(anchors))
        put(self, "attachments", _readonly(attachments))

        per_cable = {}
        for fname, unit in (("EA", "N"), ("w", "N/m"), ("tension_min", "N"), ("tension_max", "N")):
            arr = _float_array(fname, getattr(self, fname), unit)
            if arr.ndim == 0:
                arr = np.full(m, float(arr))
            if arr.shape != (m,):
                raise RobotFieldError(
                    fname, f"must be a number or have shape ({m},), one per cable", arr.shape
                )
            self._check_finite(fname, arr, unit, names)
            per_cable[fname] = arr
        self._check_bound(per_cable["EA"], "EA", "> 0 [N]", per_cable["EA"] > 0, names)
        self._check_bound(per_cable["w"], "w", ">= 0 [N/m]", per_cable["w"] >= 0, names)
        tmin, tmax = per_cable["tension_min"], per_cable["tension_max"]
        self._check_bound(tmin, "tension_min", ">= 0 [N]", tmin >= 0, names)
        bad = ~(tmin < tmax)
        if bad.any():
            i = int(np.argmax(bad))
            raise RobotFieldError(
                "tension_min",
                f"must be < tension_max = {float(tmax[i])!r} [N]",
                tmin[i].item(),
                cable=i,
                cable_name=names[i],
            )
        for fname, arr in per_cable.items():
            put(self, fname, _readonly(arr))

        mass = _float_array("mass", self.mass, "kg")
        if mass.ndim != 0 or not np.isfinite(mass) or not mass > 0:
            raise RobotFieldError("mass", "must be a finite number > 0 [kg]", _item(mass))
        put(self, "mass", float(mass))
        gravity = _float_array("gravity", self.gravity, "m/s^2")
        if gravity.ndim != 0 or not np.isfinite(gravity) or not gravity > 0:
            raise RobotFieldError("gravity", "must be a finite number > 0 [m/s^2]", _item(gravity))
        put(self, "gravity", float(gravity))

        com = _float_array("com", self.com, "m")
        if com.shape != (3,):
            raise RobotFieldError("com", "must have shape (3,)", com.shape)
        self._check_finite("com", com, "m", None)
        put(self, "com", _readonly(com))

        inertia = _float_array("inertia", self.inertia, "kg m^2")
        if inertia.shape != (3, 3):
            raise RobotFieldError("inertia", "must have shape (3, 3)", inertia.shape)
        self._check_finite("inertia", inertia, "kg m^2", None)
        scale = max(float(np.abs(inertia).max()), 1e-300)
        asym = np.abs(inertia - inertia.T) > 1e-9 * scale
        if asym.any():
            i, j = _first(asym)
            raise RobotFieldError(
                "inertia",
                f"must be symmetric [kg m^2], but inertia[{i}, {j}] = {float(inertia[i, j])!r} and "
                f"inertia[{j}, {i}] = {float(inertia[j, i])!r}",
                inertia.tolist(),
            )
        eig = np.linalg.eigvalsh(inertia)
        if eig[0] < -1e-9 * scale:
            raise RobotFieldError(
                "inertia",
                f"must be positive semi-definite [kg m^2], but its smallest eigenvalue is "
                f"{float(eig[0])!r}",
                inertia.tolist(),
            )
        put(self, "inertia", _readonly(inertia))

        if self.bounds is None:
            bounds = np.stack([anchors.min(axis=0), anchors.max(axis=0)])
            # A box of coplanar exit points would be flat: extend it down to z = 0.
            bounds[0, 2] = min(bounds[0, 2], 0.0)
        else:
            bounds = _float_array("bounds", self.bounds, "m")
        if bounds.shape != (2, 3):
            raise RobotFieldError(
                "bounds", "must have shape (2, 3): lower and upper corner [m]", bounds.shape
            )
        self._check_finite("bounds", bounds, "m", None)
        bad = ~(bounds[0] <= bounds[1])
        if bad.any():
            j = int(np.argmax(bad))
            raise RobotFieldError(
                "bounds[0]",
                f"must be <= bounds[1, {j}] = {float(bounds[1, j])!r} [m] (lower corner along "
                f"{_AXES[j]})",
                bounds[0, j].item(),
                component=j,
            )
        put(self, "bounds", _readonly(bounds))

        if self.pulleys is not None:
            if not isinstance(self.pulleys, Pulleys):
                raise RobotFieldError(
                    "pulleys", "must be None or a Pulleys value", type(self.pulleys).__name__
                )
            if self.pulleys.m != m:
                raise RobotFieldError(
                    "pulleys.radius", f"must hold {m} values, one per cable", self.pulleys.m
                )

    def _check_names(self, m: int) -> tuple[str, ...]:
        names = self.cable_names
        if names is None or len(names) == 0:
            return tuple(f"cable {i + 1}" for i in range(m))
        if isinstance(names, str):
            raise RobotFieldError("cable_names", "must be a sequence of strings", names)
        names = tuple(names)
        if len(names) != m:
            raise RobotFieldError("cable_names", f"must hold {m} names, one per cable", names)
        seen: dict[str, int] = {}
        for i, n in enumerate(names):
            if not isinstance(n, str) or not n.strip():
                raise RobotFieldError("cable_names", "must be a non-empty string", n, cable=i)
            if n in seen:
                raise RobotFieldError(
                    "cable_names",
                    f"must be unique, but cable {seen[n]} has the same name",
                    n,
                    cable=i,
                )
            seen[n] = i
        return names

    @staticmethod
    def _check_finite(
        fname: str, arr: FloatArray, unit: str, names: tuple[str, ...] | None
    ) -> None:
        bad = ~np.isfinite(arr)
        if bad.any():
            _raise_at(fname, f"must be finite [{unit}]", arr, bad, names)

    @staticmethod
    def _check_bound(
        arr: FloatArray, fname: str, rule: str, ok: NDArray[np.bool_], names: tuple[str, ...]
    ) -> None:
        if not ok.all():
            _raise_at(fname, f"must be {rule}", arr, ~ok, names)

    @property
    def m(self) -> int:
        """Number of cables."""
        return int(self.anchors.shape[0])

    def within_limits(self, tension_A: ArrayLike, tension_B: ArrayLike) -> NDArray[np.bool_]:
        """Whether both end tensions of each cable lie within its tension limits
        (`tensions_within_limits` with the robot's limits).

        Parameters
        ----------
        tension_A, tension_B : array_like, shape (..., m)
            Tensions at the exit point A and at the attachment point B [N].

        Returns
        -------
        ndarray of bool, shape (..., m)
        """
        return tensions_within_limits(tension_A, tension_B, self.tension_min, self.tension_max)

    def replace(self, **changes: Any) -> Robot:
        """Return a copy with some fields changed, validated again.

        Examples
        --------
        >>> from cablesag import load_robot
        >>> load_robot("cogiro").replace(mass=210.0).mass
        210.0
        """
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise ValueError(
                f"Robot has no field {unknown[0]!r}; the fields are {', '.join(sorted(names))}"
            )
        default_names = tuple(f"cable {i + 1}" for i in range(self.m))
        if "cable_names" not in changes and self.cable_names == default_names:
            changes["cable_names"] = ()  # numbered names follow a new number of cables
        return dataclasses.replace(self, **changes)

    def with_pulleys(self, radius: ArrayLike, entry: ArrayLike) -> Robot:
        """Return a copy whose cables run over swivel pulleys (the anchors stay the entry points).

        Parameters
        ----------
        radius : array_like, shape (m,) or scalar
            Pulley radius of each cable [m], >= 0; 0 for a cable without a pulley.
        entry : array_like, shape (m, 3) or (3,)
            Direction in which each cable travels as it enters its pulley at its anchor, world
            frame (the swivel axis); nonzero, stored as unit vectors.

        Examples
        --------
        >>> from cablesag import load_robot
        >>> robot = load_robot("cogiro").with_pulleys(0.05, (0.0, 0.0, 2.0))
        >>> robot.pulleys.radius.tolist()[:2], robot.pulleys.entry[0].tolist()
        ([0.05, 0.05], [0.0, 0.0, 1.0])
        """
        r = _float_array("pulleys.radius", radius, "m")
        e = _float_array("pulleys.entry", entry, "-")
        m = self.m
        if r.ndim == 0:
            r = np.full(m, float(r))
        if e.shape == (3,):
            e = np.tile(e, (m, 1))
        if r.shape != (m,):
            raise RobotFieldError(
                "pulleys.radius", f"must be a number or have shape ({m},), one per cable", r.shape
            )
        if e.shape != (m, 3):
            raise RobotFieldError(
                "pulleys.entry", f"must have shape (3,) or ({m}, 3), one per cable", e.shape
            )
        try:
            pulleys = Pulleys(radius=r, entry=e)
        except RobotFieldError as exc:
            if exc.cable is None:
                raise
            raise RobotFieldError(
                exc.field,
                exc.requirement,
                exc.value,
                cable=exc.cable,
                component=exc.component,
                cable_name=self.cable_names[exc.cable],
            ) from None
        return self.replace(pulleys=pulleys)

    def without_pulleys(self) -> Robot:
        """Return a copy without pulleys: the point model, every cable leaving from its anchor."""
        return self.replace(pulleys=None)

    def require_point_model(self, what: str) -> None:
        """Refuse a robot with pulleys in a computation that models cables from their anchors.

        Parameters
        ----------
        what : str
            The computation, named in the error, e.g. ``"inverse_kinematics"``.

        Raises
        ------
        ValueError
            When some cable has a pulley of radius > 0.
        """
        if self.pulleys is None or not np.any(self.pulleys.radius > 0):
            return
        cables = np.flatnonzero(self.pulleys.radius > 0)
        raise ValueError(
            f"{what} cannot use swivel pulleys yet: robot {self.name!r} has pulleys on "
            f"cables {', '.join(str(int(i)) for i in cables)} (radius up to "
            f"{float(self.pulleys.radius.max())!r} m); pass robot.without_pulleys() to analyse "
            f"it with point exit points at its anchors"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Robot):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray):
                if not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    def __hash__(self) -> int:
        return hash(
            (
                self.name,
                self.m,
                self.anchors.tobytes(),
                self.attachments.tobytes(),
                self.EA.tobytes(),
                self.mass,
            )
        )

    def __repr__(self) -> str:
        return (
            f"Robot(name={self.name!r}, m={self.m}, dof={self.dof}, mass={self.mass!r} kg, "
            f"EA={_compact(self.EA)} N, w={_compact(self.w)} N/m, "
            f"tensions={_compact(self.tension_min)}..{_compact(self.tension_max)} N"
            + ("" if self.pulleys is None else f", pulleys r={_compact(self.pulleys.radius)} m")
            + ")"
        )


@dataclass(frozen=True, eq=False, repr=False)
class Pulleys:
    """The swivel pulleys of a robot's cables, one per cable (CASPR's ``base_rotating_pulley``).

    Cable i enters its pulley at its anchor A_i (fixed in the world), travelling along
    ``entry[i]``; the pulley swivels about the line through A_i along ``entry[i]``, so that it
    lies in the plane of that line and the attachment point B_i; the cable wraps around it and
    leaves it tangentially towards B_i. A radius of 0 means no pulley: the cable leaves from
    A_i (the point model), and its ``entry`` is not used.

    Parameters
    ----------
    radius : array_like, shape (m,)
        Pulley radius of each cable [m], finite, >= 0.
    entry : array_like, shape (m, 3)
        Direction in which each cable travels as it enters its pulley at its anchor, world
        frame [-]; finite and nonzero, stored as unit vectors.
    """

    radius: FloatArray
    entry: FloatArray

    def __post_init__(self) -> None:
        put = object.__setattr__
        radius = _float_array("pulleys.radius", self.radius, "m")
        if radius.ndim != 1 or radius.shape[0] == 0:
            raise RobotFieldError(
                "pulleys.radius", "must have shape (m,) with m >= 1", radius.shape
            )
        m = radius.shape[0]
        entry = _float_array("pulleys.entry", self.entry, "-")
        if entry.shape != (m, 3):
            raise RobotFieldError(
                "pulleys.entry", f"must have shape ({m}, 3), one direction per cable", entry.shape
            )
        for fname, arr, unit in (("pulleys.radius", radius, "m"), ("pulleys.entry", entry, "-")):
            bad = ~np.isfinite(arr)
            if bad.any():
                index = _first(bad)
                raise RobotFieldError(
                    fname,
                    f"must be finite [{unit}]",
                    arr[index].item(),
                    cable=index[0],
                    component=index[1] if len(index) > 1 else None,
                )
        bad = ~(radius >= 0)
        if bad.any():
            i = int(np.argmax(bad))
            raise RobotFieldError(
                "pulleys.radius", "must be >= 0 [m] (0: no pulley)", radius[i].item(), cable=i
            )
        norm = np.sqrt(np.sum(entry * entry, axis=1))
        bad = ~(norm > 0)
        if bad.any():
            i = int(np.argmax(bad))
            raise RobotFieldError(
                "pulleys.entry",
                "must be a nonzero vector (the direction in which the cable enters its pulley)",
                entry[i].tolist(),
                cable=i,
            )
        # Unit vectors; one already unit to rounding is kept as given, so that a file written
        # from these values reads back to the same bits.
        scale = np.where(np.abs(norm - 1.0) <= 4e-16, 1.0, norm)
        put(self, "radius", _readonly(radius))
        put(self, "entry", _readonly(entry / scale[:, None]))

    @property
    def m(self) -> int:
        """Number of cables."""
        return int(self.radius.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Pulleys):
            return NotImplemented
        return bool(
            np.array_equal(self.radius, other.radius) and np.array_equal(self.entry, other.entry)
        )

    def __hash__(self) -> int:
        return hash((self.radius.tobytes(), self.entry.tobytes()))

    def __repr__(self) -> str:
        return f"Pulleys(m={self.m}, radius={_compact(self.radius)} m)"


def _compact(arr: FloatArray) -> str:
    if np.all(arr == arr[0]):
        return repr(float(arr[0]))
    return "[" + ", ".join(f"{v:g}" for v in arr) + "]"


def _item(arr: FloatArray) -> Any:
    return arr.item() if arr.ndim == 0 else arr.tolist()


def _raise_at(
    fname: str,
    requirement: str,
    arr: FloatArray,
    bad: NDArray[np.bool_],
    names: tuple[str, ...] | None,
) -> None:
    index = _first(bad)
    value = arr[index].item()
    if names is not None:
        # Per-cable field: the first axis is the cable.
        cable = index[0]
        component = index[1] if len(index) > 1 else None
        raise RobotFieldError(
            fname, requirement, value, cable=cable, component=component, cable_name=names[cable]
        )
    if len(index) == 1:
        raise RobotFieldError(fname, requirement, value, component=index[0])
    raise RobotFieldError(f"{fname}[{index[0]}]", requirement, value, component=index[1])
