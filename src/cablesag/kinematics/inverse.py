"""Inverse kinematics: the unstrained cable lengths that hold a pose, with every cable model.

A pose (platform origin or centre of mass, orientation) and the load give cable forces by a
static analysis (``cablesag.statics.analysis``); each cable model then turns the horizontal
component ``H`` of every cable into its unstrained length ``L0`` and its vertical component
``V`` (the model's inverse, ``cablesag.cables``).  Which analysis feeds which model:

============  ===============================  ==================  ==================
model         ``analysis="simplified"``        ``"massless"``      ``"exact"``
============  ===============================  ==================  ==================
massless      massless tensions (L0 = chord)   massless tensions   exact H
elastic       massless tensions (eq. 32)       massless tensions   exact H
hefty-r1/2/3  simplified H (eq. 20, 23)        massless H          exact H
catenary      simplified H                     massless H          exact H
elastic-cat.  simplified H                     massless H          exact H
============  ===============================  ==================  ==================

This is Sec. VI of the paper: the massless and elastic models are used with the massless
tension distribution, the hefty models with the simplified one, and the elastic catenary at
the same ``H`` as the hefty models is the reference.  With the massless analysis the
horizontal component is ``H = tension x_b / L``.  With the exact analysis every model gets the
``H`` that holds the platform with elastic-catenary cables, so the elastic catenary's lengths
and forces are then an exact equilibrium.

The validity indicators: ``nu = w x_b / H`` (eq. 21, 35) and ``eta = tension / EA`` (eq. 36,
with the larger of the two end tensions); ``nu_max`` and ``eta_max`` are their maxima over the
cables.  When they pass ``nu_warn`` or ``eta_warn`` a `CableModelValidityWarning` is issued,
since that is where the simplified models lose accuracy (Sec. IV).

Over swivel pulleys (``robot.pulleys``, ``docs/pulleys.md``) each model's cable leaves its
pulley where its own tangent, at the analysis' ``H``, is the pulley's (the straight
construction for ``massless`` and ``elastic``): ``L0`` counts from the anchor, the free span
plus the arc stretched by ``tension_A`` (elastic models), and the results also give the exit
points, the wrap angles and the free spans' lengths ``L0_free``.
"""

from __future__ import annotations

import functools
import math
import threading
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cablesag import _batching, cables, pulleys
from cablesag._core import exact as exact_core
from cablesag._core import inverse as core
from cablesag._core import pulleys as core_pulleys
from cablesag._core import statics as static_core
from cablesag._validation import (
    FloatArray,
    as_float_array,
    check_choice,
    require_positive,
    total_mass,
)
from cablesag.cables import hefty
from cablesag.geometry import on_exit_point_message
from cablesag.robot.description import tensions_within_limits
from cablesag.statics import analysis as static_analysis
from cablesag.statics import distribution
from cablesag.statics.analysis import StaticsResult

__all__ = [
    "DEFAULT_ETA_WARN",
    "DEFAULT_NU_WARN",
    "CableModelValidityWarning",
    "InverseKinematicsResult",
    "InverseKinematicsSet",
    "InverseKinematicsSolver",
    "cable_profiles",
    "ik_solver",
    "inverse_kinematics",
    "lengths_by_model",
]

DEFAULT_NU_WARN = 0.1
"""nu_max above which the parabolic simplification (eq. 20) is flagged [-]."""

DEFAULT_ETA_WARN = 0.005
"""eta_max above which the strain no longer leaves the cable shape unchanged [-]."""

_FED_BY_MASSLESS = ("massless", "elastic")
_HEFTY = ("hefty-r1", "hefty-r2", "hefty-r3")


class CableModelValidityWarning(UserWarning):
    """The validity indicators nu_max (eq. 35) or eta_max (eq. 36) passed their thresholds.

    Filter it like any warning, e.g.
    ``warnings.simplefilter("ignore", CableModelValidityWarning)``.
    """


@dataclass(frozen=True, eq=False)
class InverseKinematicsResult:
    """Unstrained lengths and cable forces of one cable model at a batch of poses.

    Shapes: ``(..., m)`` per cable and ``(...)`` per pose, ``...`` the batch shape of the pose
    inputs (empty for one pose).  Entries of infeasible poses are NaN; ``feasible`` and
    ``reason`` say why.

    Attributes
    ----------
    model : str
        Cable model name (``cablesag.cables.MODEL_NAMES``).
    analysis : str
        The static analysis that gave ``H`` for this model (see the module text).
    L0 : ndarray, shape (..., m)
        Unstrained cable lengths [m], from the anchor (over a pulley: ``L0_free`` plus the arc
        on the pulley, stretched by ``tension_A`` for the elastic models).
    exit_points : ndarray, shape (..., m, 3)
        Where each cable leaves for B [m]: the anchors without pulleys (at every pose);
        over a pulley, where this model's cable, with the analysis' ``H``, leaves along the
        circle's tangent (NaN at infeasible poses).
    wrap : ndarray, shape (..., m)
        Wrap angle on the pulley from the anchor to the exit point [rad] (0 without one).
    L0_free : ndarray, shape (..., m)
        Unstrained length of the free span, from the exit point to B [m] (``L0`` without
        pulleys).
    H : ndarray, shape (..., m)
        Horizontal component of the cable tension [N] (of the free span).
    V : ndarray, shape (..., m)
        Vertical component of the tension at B, along the arc from A to B [N].
    tension_A, tension_B : ndarray, shape (..., m)
        Tension at the exit point A (the free span's A end; over a pulley, what the arc
        carries to the winch) and at the attachment point B [N].
    nu, eta : ndarray, shape (..., m)
        ``w x_b / H`` (eq. 21) and ``max(tension_A, tension_B) / EA`` [-].
    nu_max, eta_max : ndarray, shape (...)
        Maxima of ``nu`` and ``eta`` over the cables (eq. 35, 36) [-].
    feasible : ndarray of bool, shape (...)
        The static analysis found forces within the bounds, and the model's inverse converged
        inside the model's domain at every cable.
    reason : ndarray of str, shape (...)
        Empty where feasible, else why not.
    within_limits : ndarray of bool, shape (...)
        Both end tensions of every cable, ``tension_A`` and ``tension_B`` of this model, lie
        within the robot's ``[tension_min, tension_max]`` (``statics.lower``, ``.upper``;
        `Robot.within_limits`); False where infeasible.  With ``bounds="H"`` (eq. 24, the
        default) the limits bound ``H``, so a feasible pose may still have an end tension
        above ``tension_max``.  Computed when first read.
    statics : StaticsResult
        The static analysis that fed this model (its bounds, residual, pose and geometry).
    """

    model: str
    analysis: str
    L0: FloatArray
    exit_points: FloatArray
    wrap: FloatArray
    L0_free: FloatArray
    H: FloatArray
    V: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    nu: FloatArray
    eta: FloatArray
    nu_max: FloatArray
    eta_max: FloatArray
    feasible: np.ndarray
    reason: np.ndarray
    statics: StaticsResult

    @functools.cached_property
    def within_limits(self) -> np.ndarray:
        # the statics' lower and upper are the robot's tension limits, in every analysis
        inside = tensions_within_limits(
            self.tension_A, self.tension_B, self.statics.lower, self.statics.upper
        )
        return np.logical_and.reduce(inside, axis=-1)


class InverseKinematicsSet(Mapping[str, InverseKinematicsResult]):
    """Results of several cable models at the same poses: a read-only mapping name -> result."""

    def __init__(self, results: Mapping[str, InverseKinematicsResult]) -> None:
        self._results = dict(results)

    def __getitem__(self, name: str) -> InverseKinematicsResult:
        try:
            return self._results[name]
        except KeyError:
            raise KeyError(
                f"no result for model {name!r}; models: {', '.join(map(repr, self._results))}"
            ) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._results)

    def __len__(self) -> int:
        return len(self._results)

    def __repr__(self) -> str:
        return f"InverseKinematicsSet(models={list(self._results)})"

    def stack(self, field: str = "L0") -> FloatArray:
        """One field of every model stacked on a new first axis, in the mapping's order.

        Parameters
        ----------
        field : str
            Attribute of `InverseKinematicsResult`, e.g. ``"L0"`` or ``"nu_max"``.

        Returns
        -------
        ndarray, shape (n_models, ...)
        """
        return np.stack([np.asarray(getattr(r, field)) for r in self._results.values()])


def lengths_by_model(
    result: InverseKinematicsResult | Mapping[str, InverseKinematicsResult],
) -> dict[str, FloatArray]:
    """The unstrained lengths of every model in an inverse-kinematics result.

    Parameters
    ----------
    result : InverseKinematicsResult or mapping of them
        What `inverse_kinematics` returned (one model or ``model="all"``).

    Returns
    -------
    dict of str to ndarray, shape (..., m)
        ``L0`` [m] per model name, ready for ``cablesag.forward_statics``.
    """
    if isinstance(result, InverseKinematicsResult):
        return {result.model: result.L0}
    return {name: r.L0 for name, r in result.items()}


def cable_profiles(
    robot: Any, result: InverseKinematicsResult, *, n: int = 51, sag_scale: float = 1.0
) -> FloatArray:
    """Points along every cable's free span, from its exit point to B, in the world frame.

    Each model's own curve (``cablesag.cables`` ``profile``: straight for ``massless`` and
    ``elastic``, the parabola of eq. 20 for the hefty models, the catenaries' exact shapes) with
    the result's H, in the vertical plane through the cable's exit point and B; over a pulley it
    starts where that model's cable leaves the pulley (``result.exit_points``), as the 3D
    drawing (``cablesag.plotting.robot3d``) takes it.

    Parameters
    ----------
    robot : Robot
        The robot the result is of.
    result : InverseKinematicsResult
        One model's inverse kinematics.
    n : int
        Points per cable, >= 2.
    sag_scale : float
        Exaggeration of the distance below each free chord [-], > 0 (1: true scale).

    Returns
    -------
    ndarray, shape (..., m, n, 3)
        [m]; NaN at infeasible poses.
    """
    from cablesag import geometry

    scale = float(require_positive("sag_scale", as_float_array("sag_scale", sag_scale)))
    statics = result.statics
    R = geometry.rotation_from_euler(statics.euler)
    B = statics.position[..., None, :] + np.einsum("...ij,mj->...mi", R, robot.attachments)
    X = np.asarray(result.exit_points, dtype=np.float64)
    D = B - X
    x_b = np.hypot(D[..., 0], D[..., 1])
    out = np.full((*x_b.shape, n, 3), np.nan)
    ok = np.broadcast_to(np.asarray(result.feasible)[..., None], x_b.shape)
    if ok.any():
        x, z = cables.model(result.model).profile(
            x_b[ok],
            D[..., 2][ok],
            np.asarray(result.H)[ok],
            EA=np.broadcast_to(robot.EA, x_b.shape)[ok],
            w=np.broadcast_to(robot.w, x_b.shape)[ok],
            n=n,
        )
        chord = D[..., 2][ok][:, None] * x / x_b[ok][:, None]
        drawn = chord - scale * (chord - z)
        h = D[ok][:, :2] / x_b[ok][:, None]
        pts = np.empty((x.shape[0], n, 3))
        pts[..., :2] = X[ok][:, None, :2] + x[..., None] * h[:, None, :]
        pts[..., 2] = X[ok][:, None, 2] + drawn
        out[ok] = pts
    return out


def _feeding_analysis(model: str, analysis: str) -> str:
    if analysis == "simplified" and model in _FED_BY_MASSLESS:
        return "massless"
    return analysis


# Poses per block of the cable models' inverses: their temporaries stay this size, so that the
# memory of a large batch is its result and little more.
IK_BLOCK = 16384


@dataclass(eq=False, slots=True)  # internal, read-only by use: faster to make
class _Feed:
    """What every model fed by one static analysis shares: its results, and nu (the same H and
    span for every model)."""

    robot: Any
    flat: dict[str, Any]  # the analysis' fields, in the batch's shape
    statics: StaticsResult
    shaped: tuple[FloatArray, FloatArray, FloatArray]  # x_b, z_b, H (..., m)
    x_b: FloatArray  # (n, m)
    z_b: FloatArray  # (n, m)
    H: FloatArray  # (n, m)
    feasible: np.ndarray  # (n,)
    nu: FloatArray  # (..., m)
    nu_max: FloatArray  # (...)
    B: FloatArray | None  # (n, m, 3) over pulleys, else None

    @classmethod
    def of(cls, robot: Any, solved: static_analysis.Statics, name: str) -> _Feed:
        flat = solved.fields[name]
        statics = solved.result(name)
        if "nu" in flat:  # the linear analyses give it
            nu, nu_max = flat["nu"], flat["nu_max"]
        else:
            nu = np.multiply(robot.w, statics.x_b)
            nu /= statics.H
            nu_max = nu.max(axis=-1)
        n, m = statics.feasible.size, statics.H.shape[-1]
        return cls(
            robot=robot,
            flat=flat,
            statics=statics,
            shaped=(statics.x_b, statics.z_b, statics.H),
            x_b=statics.x_b.reshape(n, m),
            z_b=statics.z_b.reshape(n, m),
            H=statics.H.reshape(n, m),
            feasible=statics.feasible.reshape(n),
            nu=nu,
            nu_max=nu_max,
            B=None if solved.B is None else solved.B.reshape(n, m, 3),
        )

    def block(self, start: int, stop: int) -> _Block:
        """The forces of poses start:stop as the models' kernels take them, (k, m) (or (m,)
        for one feasible pose)."""
        flat = self.flat
        ok = self.feasible[start:stop]
        if start == 0 and stop == len(self.feasible) and flat.get("every_feasible", False):
            # one pose as (m,) (its results then need no reshape), a batch as (n, m)
            one = self.shaped[0].ndim == 1
            x_b, z_b, H = self.shaped if one else (self.x_b, self.z_b, self.H)
            B = self.B
            everywhere = True
        else:
            x_b, z_b, H = (a[start:stop] for a in (self.x_b, self.z_b, self.H))
            B = None if self.B is None else self.B[start:stop]
            everywhere = bool(ok.all())
            if not everywhere:
                x_b, z_b, H = x_b[ok], z_b[ok], H[ok]
                B = None if B is None else B[ok]
        # The analyses give finite spans and forces, and the robot's EA and w are checked;
        # only x_b > 0 and H > 0 are left to the models' checks (and their errors if not).
        checked = flat.get("positive_forces", False) or bool(
            H.size == 0 or (x_b.min() > 0 and H.min() > 0)
        )
        EA, w = (_per_cable(a, H.shape) for a in (self.robot.EA, self.robot.w))
        return _Block(self.robot, ok, everywhere, (x_b, z_b, H, EA, w), checked, {}, B)


def _per_cable(values: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    """Per-cable robot data (m,) in the shape (m,) or (k, m) of a block's forces (a view)."""
    return values if len(shape) == 1 else np.broadcast_to(values, shape)


@dataclass(eq=False, slots=True)  # internal, read-only by use: faster to make
class _Block:
    """The forces of a block of poses as the cable models' kernels take them."""

    robot: Any
    ok: np.ndarray  # (k,) the poses the models solve
    everywhere: bool  # ok at every pose
    args: tuple[FloatArray, ...]  # x_b, z_b, H, EA, w of the poses solved, one shape
    checked: bool  # every x_b > 0 and H > 0 there: the kernels need no checks
    hefty: dict[int, cables.InverseResult]  # the hefty orders' inverses once computed
    B: FloatArray | None  # over pulleys, the attachment points (k, m, 3) (or (m, 3))

    def inverse(
        self, name: str, wanted: tuple[str, ...] = ()
    ) -> cables.InverseResult | _OverPulleys:
        """The model's inverse at the poses solved (the hefty orders among ``wanted`` at once:
        they share their intermediates); over pulleys, with each cable's own exit point."""
        if self.B is not None:
            return self._over_pulleys(name)
        model = cables.model(name)
        if self.checked:
            if isinstance(model, hefty.Hefty):
                cache = self.hefty
                if model.order not in cache:
                    orders = {int(n.removeprefix("hefty-r")) for n in wanted if n in _HEFTY}
                    orders.add(model.order)
                    x_b, z_b, H, EA, w = self.args
                    cache.update(hefty.inverse_orders(x_b, z_b, H, EA, w, orders))
                return cache[model.order]
            return model.inverse_unchecked(*self.args)
        x_b, z_b, H, _, _ = self.args
        return model.inverse(x_b, z_b, H, EA=self.robot.EA, w=self.robot.w)

    def _over_pulleys(self, name: str) -> _OverPulleys:
        """The model's cables over the pulleys (`cablesag._core.pulleys.sagging_exits`)."""
        assert self.B is not None
        robot = self.robot
        H = self.args[2]
        if not self.checked:
            # the models' own check (a free span's x_b = 0 is the kernel's VERTICAL_SPAN)
            require_positive("H", H, unit="N")
        shape, m = H.shape, robot.m
        pulley = robot.pulleys
        exit_points, _, values, counts = core_pulleys.sagging_exits(
            cables.MODEL_NAMES.index(name),
            np.ascontiguousarray(robot.anchors),
            np.ascontiguousarray(pulley.entry),
            np.ascontiguousarray(pulley.radius),
            np.ascontiguousarray(robot.EA),
            np.ascontiguousarray(robot.w),
            np.ascontiguousarray(self.B.reshape(-1, m, 3)),
            np.ascontiguousarray(H.reshape(-1, m)),
        )
        status = counts[1]
        wrap, L0_free, V, tension_A, tension_B, L0 = (v.reshape(shape) for v in values)
        if (status == core_pulleys.OK).all():
            code = np.zeros(shape, dtype=np.int64)
        else:
            code = np.where(
                status == core_pulleys.MODEL_FAILED, counts[2], _PULLEY_STATUS + status
            ).reshape(shape)
            code[status.reshape(shape) == core_pulleys.OK] = cables.CONVERGED
        return _OverPulleys(
            L0=L0,
            V=V,
            tension_A=tension_A,
            tension_B=tension_B,
            converged=code == cables.CONVERGED,
            status=code,
            exit_points=exit_points.reshape(*shape, 3),
            wrap=wrap,
            L0_free=L0_free,
        )


# A model's status over a pulley that failed before its inverse: this plus the pulley kernel's
# status (`cablesag.pulleys.STATUS_MESSAGES`); below it, the model's own status.
_PULLEY_STATUS = 100


@dataclass(eq=False, slots=True)  # internal, read-only by use: faster to make
class _OverPulleys:
    """A model's inverse over the pulleys: what `_Lengths` reads of an ``InverseResult``, and
    the exit points, wrap angles and free lengths (arrays of the block's forces' shape)."""

    L0: FloatArray
    V: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    converged: np.ndarray
    status: np.ndarray  # the model's status, or _PULLEY_STATUS + the pulley kernel's
    exit_points: FloatArray
    wrap: FloatArray
    L0_free: FloatArray


@dataclass(eq=False, slots=True)  # internal, read-only by use: faster to make
class _Lengths:
    """One model's lengths and forces at every pose, filled block by block (flat)."""

    L0: FloatArray  # (n, m)
    V: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    converged: np.ndarray | None  # (n,); None: every pose converged
    status: np.ndarray | None  # (n, m) the model's status per cable, where some cable failed
    exit_points: FloatArray | None = None  # (n, m, 3), over pulleys
    wrap: FloatArray | None = None  # (n, m), over pulleys
    L0_free: FloatArray | None = None  # (n, m), over pulleys

    @classmethod
    def empty(cls, n: int, m: int, pulleys: bool = False) -> _Lengths:
        """NaN everywhere (the poses no model solves keep it), converged everywhere."""
        L0, V, tension_A, tension_B = np.full((4, n, m), np.nan)
        out = cls(L0, V, tension_A, tension_B, np.ones(n, dtype=bool), None)
        if pulleys:
            out.exit_points = np.full((n, m, 3), np.nan)
            out.wrap, out.L0_free = np.full((2, n, m), np.nan)
        return out

    @classmethod
    def of(cls, r: cables.InverseResult | _OverPulleys) -> _Lengths:
        """The inverse of a block that solved every pose of the batch, as it is (no copy: the
        models' arrays, which they may share, e.g. the hefty orders' V)."""
        conv = np.asarray(r.converged, dtype=bool)
        f64 = np.float64
        fine = bool(conv.all())
        out = cls(
            np.asarray(r.L0, dtype=f64),
            np.asarray(r.V, dtype=f64),
            np.asarray(r.tension_A, dtype=f64),
            np.asarray(r.tension_B, dtype=f64),
            None if fine else np.asarray(conv.all(axis=-1)),
            None if fine else np.asarray(r.status),
        )
        if isinstance(r, _OverPulleys):
            out.exit_points, out.wrap, out.L0_free = r.exit_points, r.wrap, r.L0_free
        return out

    def fill(
        self, start: int, stop: int, block: _Block, r: cables.InverseResult | _OverPulleys
    ) -> None:
        """Store a block's inverse (NaN at the poses it did not solve)."""
        conv = np.asarray(r.converged, dtype=bool).all(axis=-1)
        assert self.converged is not None  # (made by `empty`)
        fields = [self.L0, self.V, self.tension_A, self.tension_B]
        values = [r.L0, r.V, r.tension_A, r.tension_B]
        if isinstance(r, _OverPulleys):
            assert self.exit_points is not None and self.wrap is not None
            assert self.L0_free is not None
            fields += [self.exit_points, self.wrap, self.L0_free]
            values += [r.exit_points, r.wrap, r.L0_free]
        rows = slice(start, stop) if block.everywhere else start + np.flatnonzero(block.ok)
        for arr, value in zip(fields, values, strict=True):
            arr[rows] = value
        self.converged[rows] = conv
        if not conv.all():
            if self.status is None:
                self.status = np.full(self.L0.shape, cables.CONVERGED)
            self.status[rows] = r.status


def _model_result(name: str, feed: _Feed, lengths: _Lengths) -> InverseKinematicsResult:
    """One cable model's result from its lengths and the statics that fed it."""
    statics = feed.statics
    shape = statics.feasible.shape
    per_cable = statics.H.shape

    def cabled(a: FloatArray) -> FloatArray:
        return a if a.shape == per_cable else a.reshape(per_cable)

    L0, V, tA, tB = (
        cabled(a) for a in (lengths.L0, lengths.V, lengths.tension_A, lengths.tension_B)
    )
    if lengths.exit_points is None:
        exit_points, wrap, L0_free = statics.exit_points, statics.wrap, L0
    else:
        assert lengths.wrap is not None and lengths.L0_free is not None
        exit_points = lengths.exit_points.reshape(*per_cable, 3)
        wrap, L0_free = cabled(lengths.wrap), cabled(lengths.L0_free)
    feasible = statics.feasible
    reason = statics.reason
    converged, status = lengths.converged, lengths.status
    if converged is not None and status is not None and not converged.all():
        # The model's own solve failed at an otherwise feasible pose: say so, never a NaN alone.
        bad = ~converged.reshape(shape)
        L0, V, tA, tB = (np.where(bad[..., None], np.nan, a) for a in (L0, V, tA, tB))
        if lengths.exit_points is not None:
            wrap, L0_free = (np.where(bad[..., None], np.nan, a) for a in (wrap, L0_free))
            exit_points = np.where(bad[..., None, None], np.nan, exit_points)
        else:
            L0_free = L0
        feasible = feasible & ~bad
        text = reason.astype(object).reshape(-1)  # a copy, wide enough for any text
        codes = status.reshape(-1, status.shape[-1])
        for i in np.flatnonzero(bad.reshape(-1)):
            j = int(np.flatnonzero(codes[i] != cables.CONVERGED)[0])
            text[i] = _failure(name, robot_cable(feed, j), j, int(codes[i, j]))
        reason = text.astype(str).reshape(shape)
    eta = np.maximum(tA, tB)
    eta /= feed.robot.EA
    fields = dict(
        model=name,
        analysis=feed.flat["analysis"],
        L0=L0,
        exit_points=exit_points,
        wrap=wrap,
        L0_free=L0_free,
        H=statics.H,
        V=V,
        tension_A=tA,
        tension_B=tB,
        nu=feed.nu,
        eta=eta,
        nu_max=feed.nu_max,
        eta_max=eta.max(axis=-1),
        feasible=feasible,
        reason=reason,
        statics=statics,
    )
    return _batching.frozen_result(InverseKinematicsResult, fields)


def robot_cable(feed: _Feed, cable: int) -> str:
    """The name of a cable of the feed's robot."""
    return str(feed.robot.cable_names[cable])


def _failure(name: str, cable_name: str, cable: int, code: int) -> str:
    """Why a model has no answer at a cable: its inverse's status, or its pulley's."""
    if code == cables.MAX_ITER:
        return f"the {name} inverse did not converge"
    if code >= _PULLEY_STATUS:
        return (
            f"the {name} cable has no valid answer over its pulley at cable {cable} "
            f"({cable_name!r}): {pulleys.STATUS_MESSAGES[code - _PULLEY_STATUS]}"
        )
    why = cables.STATUS_MESSAGES[code]
    return f"the {name} inverse has no valid answer at cable {cable}: {why}"


def _warn(results: Mapping[str, InverseKinematicsResult], nu_warn: float, eta_warn: float) -> None:
    """One CableModelValidityWarning naming the models and how far they went."""
    # One comparison over every model's maxima (NaN, at infeasible poses, compares False).
    if len(results) == 1:
        (r,) = results.values()
        nu_all, eta_all = r.nu_max, r.eta_max
        if nu_all.ndim == 0 and not (float(nu_all) > nu_warn or float(eta_all) > eta_warn):
            return  # one pose: plain floats (NaN, at an infeasible pose, compares False)
    else:
        maxima = [(r.nu_max.reshape(-1), r.eta_max.reshape(-1)) for r in results.values()]
        nu_all, eta_all = (np.concatenate(a) for a in zip(*maxima, strict=True))
    if not (np.any(nu_all > nu_warn) or np.any(eta_all > eta_warn)):
        return
    parts = []
    for label, field, limit in (("nu_max", "nu_max", nu_warn), ("eta_max", "eta_max", eta_warn)):
        # Models that share the analysis share the value: list them together.
        groups: dict[str, list[str]] = {}
        for name, r in results.items():
            values = np.asarray(getattr(r, field))
            over = values > limit
            if over.any():
                key = f"{np.nanmax(values):.4g} at {int(np.count_nonzero(over))} pose(s)"
                groups.setdefault(key, []).append(name)
        if groups:
            listed = "; ".join(f"{key} ({', '.join(names)})" for key, names in groups.items())
            parts.append(f"{label} > {limit:g}: {listed}")
    warnings.warn(
        "cable model validity thresholds passed: " + "; ".join(parts),
        CableModelValidityWarning,
        stacklevel=3,
    )


def _threshold(name: str, value: float) -> float:
    if type(value) is float and value >= 0:  # a plain float needs no array checks
        return value
    arr = as_float_array(name, value, finite=False)
    if arr.ndim != 0:
        raise ValueError(f"{name} must be a number >= 0 (inf: never warn), got {value!r}")
    out = float(arr)
    if not out >= 0:
        raise ValueError(f"{name} must be a number >= 0 (inf: never warn), got {value!r}")
    return out


# --------------------------------------------------------------------------------------------
# One pose in one kernel: a prepared `ik_solver`, and `inverse_kinematics` of a single pose

_MODEL_CODES = {name: code for code, name in enumerate(cables.MODEL_NAMES)}
_ANALYSIS_INDEX = {"massless": core.MASSLESS, "simplified": core.SIMPLIFIED, "exact": core.EXACT}


def _constant(value: Any) -> np.ndarray:
    """A read-only 0-d array, shared by the results of one-pose solves."""
    a = np.asarray(value)
    a.setflags(write=False)
    return a


_TRUE, _FALSE, _NO_REASON, _NO_ITERATIONS = (_constant(v) for v in (True, False, "", 0))
_PLAIN = (float, int)  # the types of a point's or angles' plain numbers
_NO_ANGLES = (0.0, 0.0, 0.0)
_NO_WRENCH = (0.0,) * 6


class _OnePose:
    """A robot and the options of an inverse kinematics, checked and laid out once for the
    core's one-pose kernel (`cablesag._core.inverse.ik_pose`), with its work space.

    Not for the QP method (DAQP runs in Python, per pose: `inverse_kinematics` serves it).
    One solve at a time (``lock``: the work space is shared).
    """

    def __init__(self, robot: Any, model: str, analysis: str, method: str, bounds: str) -> None:
        names = tuple(cables.MODEL_NAMES) if model == "all" else (model,)
        feeds = [_feeding_analysis(name, analysis) for name in names]
        self.robot = robot
        self.names = names
        self.method, self.bounds = method, bounds
        self.lower, self.upper = robot.tension_min, robot.tension_max
        # without pulleys the cables leave from the anchors, unwrapped (shared, read-only)
        self.exit_points = robot.anchors
        self.wrap = _constant(np.zeros(robot.m))
        m, k = int(robot.m), len(names)
        self.m, self.k = m, k
        # per model: its name, its analysis, its first lengths row, the analysis' nu row and
        # the scalars' index of nu_max and of the model's eta_max
        self.models = [
            (
                name, a, core.LENGTHS_ROW + 5 * j,
                core.FORCES_ROW + 5 * _ANALYSIS_INDEX[a] + static_core.NU_ROW,
                core.REALS + 4 * _ANALYSIS_INDEX[a] + exact_core.NU_MAX_ROW, core.ETA_MAX + j,
            )
            for j, (name, a) in enumerate(zip(names, feeds, strict=True))
        ]  # fmt: skip
        self.analyses = [(a, _ANALYSIS_INDEX[a]) for a in dict.fromkeys(feeds)]
        # each analysis' StaticsResult fields that do not change with the pose
        self.templates = {
            a: {
                "analysis": a, "method": method, "bounds": "tension" if a == "massless" else bounds,
                "lower": self.lower, "upper": self.upper, "exit_points": self.exit_points,
                "wrap": self.wrap,
            }
            for a, _ in self.analyses
        }  # fmt: skip
        config = np.zeros(core.CONFIG_HEAD + 2 * k, dtype=np.int64)
        config[core.METHOD] = distribution.METHOD_CODES[method]
        config[core.BOUNDS] = static_analysis.BOUNDS_CODES[bounds]
        config[core.MODELS] = k
        for _, i in self.analyses:
            config[core.MODELS + 1 + i] = 1
        config[core.CONFIG_HEAD : core.CONFIG_HEAD + k] = [_MODEL_CODES[n] for n in names]
        config[core.CONFIG_HEAD + k :] = [_ANALYSIS_INDEX[a] for a in feeds]
        self.configs = (config, config.copy())  # (from the origin, from the centre of mass)
        self.configs[1][core.FROM_COM] = 1
        self.max_iter = -1
        self.robot_array = np.concatenate(
            [
                np.asarray(a, dtype=np.float64).reshape(-1)
                for a in (
                    robot.anchors, robot.attachments, robot.w, robot.EA, robot.tension_min,
                    robot.tension_max, robot.com,
                )
            ]
        )  # fmt: skip
        self.rows = (int(core.out_rows(k)), m)
        self.scalars = int(core.scalars_size(k))
        self.ints = int(core.ints_size(m, k))
        self.buf = np.empty(core.work_size(m))
        self.flags = np.zeros(3 * m, dtype=bool)
        self.lock = threading.Lock()

    def solve(self, pose: FloatArray, from_com: bool) -> dict[str, InverseKinematicsResult] | None:
        """Every model's result at one pose (``pose``: the kernel's `POSE_SIZE` floats, point
        [m], Euler angles [rad], weight -M g [N], applied wrench [N, N m]: the results keep
        its angles), or None where a feasible analysis has a cable with x_b <= 0 or H <= 0
        (the caller then takes the batch path, whose checks say what is wrong)."""
        rows = np.empty(self.rows)
        scalars = np.empty(self.scalars)
        ints = np.empty(self.ints, dtype=np.int64)
        max_iter = static_analysis.exact_max_iter()
        config = self.configs[from_com]
        with self.lock:
            if max_iter != self.max_iter:
                for c in self.configs:
                    c[core.MAX_ITER] = max_iter
                self.max_iter = max_iter
            first, nonpositive, every = core.ik_pose(
                config, self.robot_array, pose, rows, scalars, ints, self.buf, self.flags
            )
        if first >= 0:
            raise ValueError(on_exit_point_message(self.robot, int(first), ()))
        if nonpositive:
            return None
        outcomes = {a: self._outcome(a, i, rows, scalars, ints, max_iter) for a, i in self.analyses}
        statics = _DeferredStatics(self, rows, scalars, ints, pose, max_iter)
        results = {}
        for j, (name, a, r, nu, nu_max, eta_max) in enumerate(self.models):
            H, feasible, reason = outcomes[a]
            if not every and feasible:
                status = ints[core.STATUS :].reshape(self.k, self.m)[j]
                failed = np.flatnonzero(status != cables.CONVERGED)
                if failed.size:
                    cable = int(failed[0])
                    why = _failure(
                        name, str(self.robot.cable_names[cable]), cable, int(status[cable])
                    )
                    feasible, reason = _FALSE, _constant(why)
            L0 = rows[r]
            results[name] = _one_pose_result(
                {
                    "model": name,
                    "analysis": a,
                    "L0": L0,
                    "exit_points": self.exit_points,
                    "wrap": self.wrap,
                    "L0_free": L0,
                    "H": H,
                    "V": rows[r + 1],
                    "tension_A": rows[r + 2],
                    "tension_B": rows[r + 3],
                    "nu": rows[nu],
                    "eta": rows[r + 4],
                    "nu_max": scalars[nu_max, ...],
                    "eta_max": scalars[eta_max, ...],
                    "feasible": feasible,
                    "reason": reason,
                },
                functools.partial(statics.of, a),
            )
        return results

    def _outcome(
        self, analysis: str, i: int, rows: FloatArray, scalars: FloatArray, ints: np.ndarray,
        max_iter: int,
    ) -> tuple[FloatArray, np.ndarray, np.ndarray]:  # fmt: skip
        """What a model's result needs of analysis ``analysis`` (its index i) at the pose: H,
        feasible and the reason (the rest of its `StaticsResult` is built when first read)."""
        f = core.FORCES_ROW + 5 * i
        H = rows[f + static_core.H_ROW]
        code = ints.item(exact_core.CODE_ROWS * i + exact_core.STATUS_ROW)
        if code == static_core.OK:
            return H, _TRUE, _NO_REASON
        tension_B = rows[f + static_core.TENSION_B_ROW]
        bounded = tension_B if self.templates[analysis]["bounds"] != "H" else H
        reason = self._reason(analysis, code, i, scalars, ints, bounded, max_iter)
        return H, _FALSE, _constant(reason)

    def _statics(
        self,
        analysis: str,
        i: int,
        rows: FloatArray,
        scalars: FloatArray,
        ints: np.ndarray,
        geometry: dict[str, FloatArray],
        max_iter: int,
    ) -> StaticsResult:
        """The `StaticsResult` of analysis ``analysis`` (its index i) at the pose."""
        f = core.FORCES_ROW + 5 * i
        c = exact_core.CODE_ROWS * i
        r = core.REALS + 4 * i
        H, tension_B = rows[f + static_core.H_ROW], rows[f + static_core.TENSION_B_ROW]
        template = self.templates[analysis]
        bounded = tension_B if template["bounds"] != "H" else H
        code = ints.item(c + exact_core.STATUS_ROW)
        exact = analysis == "exact"
        if code == static_core.OK:
            reason, success, feasible = _NO_REASON, _TRUE, _TRUE
        else:
            reason = _constant(self._reason(analysis, code, i, scalars, ints, bounded, max_iter))
            success = _TRUE if exact and code == exact_core.BOUND_VIOLATED else _FALSE
            feasible = _FALSE
        return _batching.frozen_result(
            StaticsResult,
            {
                **template,
                **geometry,
                "H": H,
                "V": rows[f + static_core.V_ROW],
                "tension_B": tension_B,
                "tension_A": rows[f + static_core.TENSION_A_ROW],
                "bounded": bounded,
                "success": success,
                "feasible": feasible,
                "status": ints[c + exact_core.STATUS_ROW, ...],
                "reason": reason,
                "iterations": ints[c + exact_core.ITERATIONS_ROW, ...] if exact else _NO_ITERATIONS,
                "residual": scalars[r + exact_core.RESIDUAL_ROW, ...],
            },
        )

    def _reason(
        self, analysis: str, code: int, i: int, scalars: FloatArray, ints: np.ndarray,
        bounded: FloatArray, max_iter: int,
    ) -> str:  # fmt: skip
        """Why analysis ``analysis`` (its index i) failed at the pose (its core's ``code``)."""
        c = exact_core.CODE_ROWS * i
        r = core.REALS + 4 * i
        if analysis == "exact":
            return static_analysis.exact_reason(
                self.robot, self.method, self.bounds, ints[c : c + exact_core.CODE_ROWS],
                scalars[r : r + 4], bounded, max_iter,
            )  # fmt: skip
        return static_analysis.linear_reason(
            analysis, self.method, code, int(ints[c + exact_core.DIST_STATUS_ROW]),
            int(ints[c + exact_core.CABLE_ROW]), float(scalars[r + exact_core.VALUE_ROW]),
            float(scalars[r + exact_core.BOUND_ROW]), int(ints[c + exact_core.FLAG_ROW]),
        )  # fmt: skip


class _DeferredStatics:
    """The `StaticsResult` of each analysis of one solved pose, built when a result's
    ``statics`` is first read (from the pose's own output arrays, which nothing writes again;
    two threads reading at once may build it twice, with the same numbers)."""

    def __init__(
        self, one: _OnePose, rows: FloatArray, scalars: FloatArray, ints: np.ndarray,
        pose: FloatArray, max_iter: int,
    ) -> None:  # fmt: skip
        self._args = (one, rows, scalars, ints, pose, max_iter)
        self._made: dict[str, StaticsResult] = {}
        self._geometry: dict[str, FloatArray] | None = None

    def of(self, analysis: str) -> StaticsResult:
        made = self._made.get(analysis)
        if made is None:
            one, rows, scalars, ints, pose, max_iter = self._args
            if self._geometry is None:
                self._geometry = {
                    "position": scalars[:3], "euler": pose[core.EULER : core.EULER + 3],
                    "x_b": rows[0], "z_b": rows[1], "L": rows[2],
                }  # fmt: skip
            made = one._statics(
                analysis, _ANALYSIS_INDEX[analysis], rows, scalars, ints, self._geometry, max_iter
            )
            self._made[analysis] = made
        return made


class _OnePoseResult(InverseKinematicsResult):
    """An `InverseKinematicsResult` of the one-pose kernel: the same fields, with ``statics``
    built when first read (a control loop seldom reads it, and building it costs a few
    microseconds a call)."""

    _statics_of: Callable[[], StaticsResult]

    @functools.cached_property
    def statics(self) -> StaticsResult:
        return self._statics_of()

    def __reduce__(self) -> tuple[Any, ...]:
        # pickled and copied as the plain result, statics built (the builder holds a lock)
        names = InverseKinematicsResult.__dataclass_fields__
        fields = {name: getattr(self, name) for name in names}
        return _batching.frozen_result, (InverseKinematicsResult, fields)


# printed as what it is to a user (the dataclass repr names the class by its qualname)
_OnePoseResult.__qualname__ = InverseKinematicsResult.__qualname__


def _one_pose_result(
    fields: dict[str, Any], statics_of: Callable[[], StaticsResult]
) -> InverseKinematicsResult:
    """A `_OnePoseResult` of every field but ``statics``, which ``statics_of()`` builds."""
    result = object.__new__(_OnePoseResult)
    result.__dict__.update(fields, _statics_of=statics_of)
    return result


#: how many robots and options `inverse_kinematics` keeps laid out for its one-pose path
ONE_POSE_CACHE = 8
_one_poses: dict[tuple[int, str, str, str, str], _OnePose] = {}


def _one_pose(robot: Any, model: str, analysis: str, method: str, bounds: str) -> _OnePose:
    """The laid-out robot and options of a one-pose `inverse_kinematics`, kept for the next
    call with the same robot object (robots are immutable; a kept entry holds its robot, so
    that its id is not reused while kept)."""
    key = (id(robot), model, analysis, method, bounds)
    one = _one_poses.get(key)
    if one is None or one.robot is not robot:
        one = _OnePose(robot, model, analysis, method, bounds)
        if len(_one_poses) >= ONE_POSE_CACHE:
            _one_poses.pop(next(iter(_one_poses), key), None)  # the oldest
        _one_poses[key] = one
    return one


class InverseKinematicsSolver:
    """Inverse kinematics of one pose at a time, with the robot and options checked once.

    Made by `ik_solver`. ``solve(com=None, position=None, euler=(0, 0, 0), mass=None)``
    returns what `inverse_kinematics` returns for that one pose (an
    `InverseKinematicsResult`, or with ``model="all"`` an `InverseKinematicsSet`), with the
    same numbers; only the pose and the mass are checked per call. It issues no
    `CableModelValidityWarning` (a control loop reads ``nu_max`` and ``eta_max``).

    Safe to call from several threads: a lock serialises the calls of one solver (its work
    space is its own); for parallel solves, use one solver per thread. A call allocates its
    result and nothing else. Two cases run `inverse_kinematics`' own path per call instead of
    the one-pose kernel (the same results, at its cost): the QP method (DAQP runs in Python)
    and a robot with swivel pulleys (every analysis).
    """

    def __init__(
        self, robot: Any, *, model: str = "hefty-r2", analysis: str = "simplified",
        method: str = "polygon",
    ) -> None:  # fmt: skip
        check_choice("model", model, (*cables.MODEL_NAMES, "all"))
        static_analysis.check_options(analysis, method, "H")
        over_pulleys = pulleys.has_pulleys(robot)
        self.robot = robot
        self.model, self.analysis, self.method = model, analysis, method
        # over pulleys (and for the QP method) each call is inverse_kinematics' own path
        one = method != "qp" and not over_pulleys
        self._one = _OnePose(robot, model, analysis, method, "H") if one else None
        self._weight = -robot.gravity * robot.mass
        self._all = model == "all"

    def __call__(
        self,
        com: ArrayLike | None = None,
        position: ArrayLike | None = None,
        euler: ArrayLike = _NO_ANGLES,
        mass: ArrayLike | None = None,
    ) -> InverseKinematicsResult | InverseKinematicsSet:
        """Inverse kinematics of one pose: ``com`` (centre of mass) or ``position`` (platform
        origin) (3,) [m], ``euler`` (3,) [rad], ``mass`` the total moving mass [kg] (default
        the platform's own)."""
        if (com is None) == (position is None) or self._one is None:
            return self._general(com, position, euler, mass)
        from_com = com is not None
        point = _three(com if from_com else position)
        angles = _NO_ANGLES if euler is _NO_ANGLES else _three(euler)
        if point is None or angles is None:
            return self._general(com, position, euler, mass)
        robot = self.robot
        if mass is None:
            weight = self._weight
        elif type(mass) is float and robot.mass <= mass < math.inf:
            weight = -robot.gravity * mass
        else:
            total = total_mass(robot, mass)
            if total.ndim != 0:
                return self._general(com, position, euler, mass)
            weight = -robot.gravity * float(total)
        results = self._one.solve(np.array((*point, *angles, weight, *_NO_WRENCH)), from_com)
        if results is None:
            return self._general(com, position, euler, mass)
        if self._all:
            return InverseKinematicsSet(results)
        return results[self.model]

    solve = __call__

    def _general(
        self, com: Any, position: Any, euler: Any, mass: Any
    ) -> InverseKinematicsResult | InverseKinematicsSet:
        """The checked path of `inverse_kinematics`, for one pose (its errors for bad input;
        the QP method)."""
        for name, value in (("com", com), ("position", position), ("euler", euler)):
            if value is not None and np.ndim(value) > 1:
                raise ValueError(
                    f"{name} must be one pose (shape (3,)) for the prepared solver, got shape "
                    f"{np.shape(value)}: use inverse_kinematics for batches"
                )
        if mass is not None and np.ndim(mass) != 0:
            raise ValueError(
                f"mass must be one total moving mass [kg] for the prepared solver, got shape "
                f"{np.shape(mass)}: use inverse_kinematics for batches"
            )
        return inverse_kinematics(
            self.robot, com=com, position=position, euler=euler, mass=mass, model=self.model,
            analysis=self.analysis, method=self.method, nu_warn=math.inf, eta_warn=math.inf,
        )  # fmt: skip


def _three(value: Any) -> tuple[float, float, float] | None:
    """A point or angles (3,) as three floats, without checks where it is plainly one (a
    tuple or list of three finite floats or ints, or a finite float64 array (3,)); None
    otherwise (the checked path then says what is wrong)."""
    if type(value) is np.ndarray:
        if value.dtype != np.float64 or value.shape != (3,):
            return None
        value = value.tolist()
    elif type(value) not in (tuple, list) or len(value) != 3:
        return None
    x, y, z = value
    if type(x) in _PLAIN and type(y) in _PLAIN and type(z) in _PLAIN:
        if math.isfinite(x + y + z):
            return x, y, z
    return None


def ik_solver(
    robot: Any,
    *,
    model: str = "hefty-r2",
    analysis: str = "simplified",
    method: str = "polygon",
) -> InverseKinematicsSolver:
    """A prepared inverse-kinematics solver for a control loop: the robot and the options are
    checked once, and ``solve(com=..., euler=..., mass=...)`` solves one pose in one compiled
    kernel (see `InverseKinematicsSolver`).

    Parameters
    ----------
    robot : Robot
        The robot (``cablesag.load_robot``).
    model : str
        Cable model (``cablesag.cables.MODEL_NAMES``), or ``"all"``.
    analysis : {"simplified", "massless", "exact"}
        Static analysis giving the forces (as in `inverse_kinematics`).
    method : {"polygon", "closed-form", "improved-closed-form", "qp"}
        Tension distribution method.

    Returns
    -------
    InverseKinematicsSolver
        ``solve(com=None, position=None, euler=(0, 0, 0), mass=None)`` returns an
        `InverseKinematicsResult` (or an `InverseKinematicsSet` for ``model="all"``) of one
        pose, equal to `inverse_kinematics`'s.

    Examples
    --------
    >>> import cablesag
    >>> robot = cablesag.load_robot("cogiro")
    >>> solve = cablesag.ik_solver(robot, model="hefty-r2")
    >>> r = solve(com=(0.0, 0.0, 1.0), mass=210.0)
    >>> r.L0.shape, bool(r.feasible)
    ((8,), True)
    """
    return InverseKinematicsSolver(robot, model=model, analysis=analysis, method=method)


def inverse_kinematics(
    robot: Any,
    *,
    com: ArrayLike | None = None,
    position: ArrayLike | None = None,
    euler: ArrayLike = (0.0, 0.0, 0.0),
    mass: ArrayLike | None = None,
    model: str = "hefty-r2",
    analysis: str = "simplified",
    method: str = "polygon",
    applied: ArrayLike | None = None,
    bounds: str = "H",
    nu_warn: float = DEFAULT_NU_WARN,
    eta_warn: float = DEFAULT_ETA_WARN,
) -> InverseKinematicsResult | InverseKinematicsSet:
    """Unstrained cable lengths and cable forces that hold the platform at a batch of poses.

    Parameters
    ----------
    robot : Robot
        The robot (``cablesag.load_robot``).
    com : array_like, shape (..., 3), optional
        Centre of mass of the platform in the world frame [m].  Give ``com`` or ``position``.
    position : array_like, shape (..., 3), optional
        Platform frame's origin in the world frame [m].
    euler : array_like, shape (..., 3)
        Intrinsic X-Y-Z Euler angles of the platform [rad].
    mass : array_like, shape (...), optional
        Total moving mass at the platform's centre of mass [kg]; None: the robot's own.
    model : str
        Cable model (``cablesag.cables.MODEL_NAMES``), or ``"all"`` for every one.
    analysis : {"simplified", "massless", "exact"}
        Static analysis giving the forces (which feeds which model: see the module text).
    method : {"polygon", "closed-form", "improved-closed-form", "qp"}
        Tension distribution method.
    applied : array_like, shape (..., 6), optional
        Wrench applied to the platform besides gravity: force [N] and moment about the
        platform origin [N m], world frame.
    bounds : {"H", "tension_B"}
        Quantity bounded by the tension limits in the simplified and exact analyses: ``"H"``
        (eq. 24, the paper's choice, kept for its studies) bounds the horizontal component,
        so an end tension ``sqrt(H^2 + V^2)`` may pass ``tension_max`` at a feasible pose;
        ``"tension_B"`` bounds the tension at B.  Either way ``within_limits`` says whether
        both end tensions are within the limits.
    nu_warn : float
        Warn when nu_max passes this [-] (``math.inf``: never).
    eta_warn : float
        Warn when eta_max passes this [-] (``math.inf``: never).

    Returns
    -------
    InverseKinematicsResult or InverseKinematicsSet
        One model's result, or with ``model="all"`` a mapping from model name to results.

    Warns
    -----
    CableModelValidityWarning
        When nu_max or eta_max pass ``nu_warn`` or ``eta_warn`` at some feasible pose.

    Examples
    --------
    >>> import cablesag
    >>> robot = cablesag.load_robot("cogiro")
    >>> ik = cablesag.inverse_kinematics(robot, com=(0.0, 0.0, 1.0), mass=210.0)
    >>> ik.L0.shape, bool(ik.feasible)
    ((8,), True)
    """
    names = tuple(cables.MODEL_NAMES)
    check_choice("model", model, (*names, "all"))
    nu_warn = _threshold("nu_warn", nu_warn)
    eta_warn = _threshold("eta_warn", eta_warn)
    wanted = names if model == "all" else (model,)
    static_analysis.check_options(analysis, method, bounds)
    poses = static_analysis.prepare_poses(robot, com, position, euler, mass, applied)
    if poses.shape == () and method != "qp" and not pulleys.has_pulleys(robot):
        # one pose: the core's one-pose kernel (the prepared solver's), the same numbers
        pose = np.concatenate((poses.point[0], poses.euler[0], poses.weight[:1], poses.applied[0]))
        one = _one_pose(robot, model, analysis, method, bounds).solve(pose, poses.from_com)
        if one is not None:
            _warn(one, nu_warn, eta_warn)
            return InverseKinematicsSet(one) if model == "all" else one[model]
    feeds = {name: _feeding_analysis(name, analysis) for name in wanted}
    needed = tuple(a for a in static_analysis.ANALYSES if a in feeds.values())
    solved = static_analysis.solve(robot, poses, needed, method, bounds)
    fed = {a: _Feed.of(robot, solved, a) for a in needed}
    n, m = poses.n, robot.m
    lengths: dict[str, _Lengths] = {}
    for start in range(0, n, IK_BLOCK):
        stop = min(start + IK_BLOCK, n)
        for a, feed in fed.items():
            block = feed.block(start, stop)
            if not block.everywhere and not block.ok.any():
                continue
            for name in wanted:
                if feeds[name] != a:
                    continue
                r = block.inverse(name, wanted)
                if block.everywhere and stop - start == n:
                    lengths[name] = _Lengths.of(r)  # one block solved every pose
                    continue
                if name not in lengths:
                    lengths[name] = _Lengths.empty(n, m, solved.B is not None)
                lengths[name].fill(start, stop, block, r)
    results = {
        name: _model_result(
            name, fed[feeds[name]], lengths.get(name) or _Lengths.empty(n, m, solved.B is not None)
        )
        for name in wanted
    }
    _warn(results, nu_warn, eta_warn)
    if model == "all":
        return InverseKinematicsSet(results)
    return results[model]
