"""Result types, the model base class, input checks and numerically stable helpers."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from cablesag._validation import (
    FloatArray,
    as_float_array,
    broadcast,
    require_nonnegative,
    require_positive,
)

#: Status codes of :class:`ForwardResult` and :class:`InverseResult`.
CONVERGED = 0
MAX_ITER = 1
NO_SOLUTION = 2

STATUS_MESSAGES = {
    CONVERGED: "converged",
    MAX_ITER: "not converged within max_iter iterations",
    NO_SOLUTION: "no solution: the unstrained length cannot reach B with this model "
    "(an inextensible cable not longer than the chord, or outside the model's range)",
}


@dataclass(frozen=True)
class InverseResult:
    """Unstrained length and end forces for a given horizontal tension.

    Attributes
    ----------
    L0 : ndarray
        Unstrained length [m].
    V : ndarray
        Vertical tension at B along increasing arc length A -> B [N].
    H : ndarray
        Horizontal tension [N] (the input, broadcast).
    tension_A, tension_B : ndarray
        Tension at A and at B [N].
    converged : ndarray of bool
        False where an iterative solve did not converge.
    iterations : ndarray of int
        Newton iterations per element (0 for closed forms).
    """

    L0: FloatArray
    V: FloatArray
    H: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    converged: np.ndarray
    iterations: np.ndarray


@dataclass(frozen=True)
class ForwardResult:
    """End forces for a given unstrained length, and the cable's stiffness in its plane.

    Attributes
    ----------
    H : ndarray
        Horizontal tension [N], >= 0.
    V : ndarray
        Vertical tension at B along increasing arc length A -> B [N].
    converged : ndarray of bool
        Per element: False where no solution was found (see ``status``); H and V are then
        finite placeholders, documented by each model, never NaN.
    tension_A, tension_B : ndarray
        Tension at A and at B [N].
    iterations : ndarray of int
        Iterations per element (Newton steps, each one evaluation of the model's equations).
    dH_dx, dH_dz, dV_dx, dV_dz : ndarray
        Derivatives of (H, V) with respect to (x_b, z_b) at fixed L0 [N/m].
    status : ndarray of int
        0 converged, 1 not converged within ``max_iter``, 2 no solution (see
        :data:`STATUS_MESSAGES`).
    """

    H: FloatArray
    V: FloatArray
    converged: np.ndarray
    tension_A: FloatArray
    tension_B: FloatArray
    iterations: np.ndarray
    dH_dx: FloatArray
    dH_dz: FloatArray
    dV_dx: FloatArray
    dV_dz: FloatArray
    status: np.ndarray

    def message(self, index: int | tuple[int, ...] = ()) -> str:
        """Text of the status of one element."""
        return STATUS_MESSAGES[int(np.asarray(self.status)[index])]


def _shaped(value: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    return np.asarray(np.broadcast_to(value, shape), dtype=np.float64).reshape(shape)


class CableModel:
    """One cable model: inverse and forward problems, profile and sag, in the cable plane.

    Subclasses set ``name``, ``has_forward`` and implement ``_inverse``, ``_forward`` and
    ``_profile``.
    """

    name: ClassVar[str] = ""
    has_forward: ClassVar[bool] = True
    #: the model needs x_b > 0 for every problem (the hefty models' eq. 20 divides by x_b)
    needs_span: ClassVar[bool] = False

    def __repr__(self) -> str:
        return f"cables.model({self.name!r})"

    # ----- public API ------------------------------------------------------------------
    def inverse(
        self, x_b: ArrayLike, z_b: ArrayLike, H: ArrayLike, *, EA: ArrayLike, w: ArrayLike
    ) -> InverseResult:
        """Unstrained length and vertical force giving the horizontal tension ``H``.

        Parameters
        ----------
        x_b : array_like
            Horizontal span [m], > 0 (a vertical cable's H is 0 whatever its length).
        z_b : array_like
            Height of B above A [m].
        H : array_like
            Horizontal tension [N], > 0.
        EA : array_like
            Axial stiffness [N], > 0.
        w : array_like
            Weight per unit unstrained length [N/m], >= 0.

        Returns
        -------
        InverseResult
            Arrays of the broadcast shape.
        """
        xb, zb, h, ea, ww = check_inputs(x_b=x_b, z_b=z_b, H=H, EA=EA, w=w, span=True)
        return self._inverse(xb, zb, h, ea, ww)

    def forward(
        self,
        x_b: ArrayLike,
        z_b: ArrayLike,
        L0: ArrayLike,
        *,
        EA: ArrayLike,
        w: ArrayLike,
        H0: ArrayLike | None = None,
        V0: ArrayLike | None = None,
        tol: float = 1e-10,
        max_iter: int = 50,
    ) -> ForwardResult:
        """End forces of a cable of unstrained length ``L0`` from A to B = (x_b, z_b).

        Parameters
        ----------
        x_b : array_like
            Horizontal span [m], >= 0.
        z_b : array_like
            Height of B above A [m].
        L0 : array_like
            Unstrained length [m], > 0.
        EA : array_like
            Axial stiffness [N], > 0.
        w : array_like
            Weight per unit unstrained length [N/m], >= 0.
        H0, V0 : array_like, optional
            Initial guesses [N] (broadcastable), e.g. the previous solution; elements with
            ``H0 <= 0`` use the model's own guess.
        tol : float
            Relative size of the last Newton step at which an iterative solve stops (the
            error left is about ``tol**2``).
        max_iter : int
            Iteration limit per element.

        Returns
        -------
        ForwardResult
            Arrays of the broadcast shape.
        """
        if not self.has_forward:
            raise ValueError(
                f"model {self.name!r} has no forward problem: a rigid, massless cable's "
                "tension is not set by its length (use 'elastic' or a heavy model)"
            )
        xb, zb, l0, ea, ww = check_inputs(x_b=x_b, z_b=z_b, L0=L0, EA=EA, w=w, span=self.needs_span)
        tol_f = float(as_float_array("tol", tol))
        if not 0 < tol_f < 1:
            raise ValueError(f"tol must be in (0, 1), got {tol!r}")
        if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 1:
            raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
        shape = xb.shape
        guess = None
        if H0 is not None or V0 is not None:
            if H0 is None or V0 is None:
                raise ValueError("H0 and V0 must be given together, got only one of them")
            g_h = as_float_array("H0", H0, unit="N")
            g_v = as_float_array("V0", V0, unit="N")
            try:
                guess = (
                    _shaped(np.broadcast_to(g_h, shape), shape),
                    _shaped(np.broadcast_to(g_v, shape), shape),
                )
            except ValueError as exc:
                raise ValueError(
                    f"H0 {np.shape(g_h)} and V0 {np.shape(g_v)} must broadcast to the shape "
                    f"of the cables {shape}"
                ) from exc
        return self._forward(xb, zb, l0, ea, ww, guess, tol_f, int(max_iter))

    def profile(
        self,
        x_b: ArrayLike,
        z_b: ArrayLike,
        H: ArrayLike,
        *,
        EA: ArrayLike,
        w: ArrayLike,
        n: int = 51,
    ) -> tuple[FloatArray, FloatArray]:
        """Points along the cable for the horizontal tension ``H``, from A to B.

        Parameters
        ----------
        x_b, z_b : array_like
            End point B [m] in the cable plane, ``x_b > 0``.
        H : array_like
            Horizontal tension [N], > 0.
        EA : array_like
            Axial stiffness [N], > 0.
        w : array_like
            Weight per unit unstrained length [N/m], >= 0.
        n : int
            Number of points, >= 2.

        Returns
        -------
        x, z : ndarray, shape (..., n)
            Coordinates [m] in the cable plane (origin A).
        """
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
            raise ValueError(f"n must be an integer >= 2, got {n!r}")
        xb, zb, h, ea, ww = check_inputs(x_b=x_b, z_b=z_b, H=H, EA=EA, w=w, span=True)
        return self._profile(xb, zb, h, ea, ww, int(n))

    def sag(
        self, x_b: ArrayLike, z_b: ArrayLike, H: ArrayLike, *, EA: ArrayLike, w: ArrayLike
    ) -> FloatArray:
        """Maximum vertical distance [m] of the cable below its chord, for the tension ``H``.

        Parameters are those of :meth:`profile`.
        """
        xb, zb, h, ea, ww = check_inputs(x_b=x_b, z_b=z_b, H=H, EA=EA, w=w, span=True)
        return self._sag(xb, zb, h, ea, ww)

    # ----- implementations -------------------------------------------------------------
    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:  # pragma: no cover
        raise NotImplementedError

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        raise NotImplementedError  # pragma: no cover

    def _profile(self, x_b, z_b, H, EA, w, n) -> tuple[FloatArray, FloatArray]:
        raise NotImplementedError  # pragma: no cover

    def _sag(self, x_b, z_b, H, EA, w) -> FloatArray:
        raise NotImplementedError  # pragma: no cover


def check_inputs(*, span: bool, **values: ArrayLike) -> list[FloatArray]:
    """Validate and broadcast the cable inputs (names x_b, z_b, H, L0, EA, w)."""
    units = {"x_b": "m", "z_b": "m", "H": "N", "L0": "m", "EA": "N", "w": "N/m"}
    arrays = {k: as_float_array(k, v, unit=units[k]) for k, v in values.items()}
    for k, arr in arrays.items():
        if k in ("H", "L0", "EA"):
            require_positive(k, arr, unit=units[k])
        elif k == "w":
            require_nonnegative(k, arr, unit=units[k])
        elif k == "x_b":
            if span:
                bad = ~(arr > 0)
                if bad.any():
                    raise ValueError(
                        f"x_b must be > 0 [m] for this problem (a vertical cable has H = 0 "
                        f"and a straight-line model divides by x_b), {_first(arr, bad)}"
                    )
            else:
                require_nonnegative(k, arr, unit=units[k])
    out = broadcast(**arrays)
    return [np.array(a, dtype=np.float64) for a in out]


def _first(arr: FloatArray, bad: np.ndarray) -> str:
    if arr.ndim == 0:
        return f"got {arr.item()!r}"
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    return f"got {arr[index].item()!r} (at index {index[0] if len(index) == 1 else index})"


# ----- numerically stable helpers --------------------------------------------------------


def shc(t: FloatArray) -> FloatArray:
    """sinh(t)/t, exact to rounding for all t (1 at t = 0)."""
    t = np.asarray(t, dtype=np.float64)
    small = np.abs(t) < 1e-3
    n_small = np.count_nonzero(small)
    if n_small == 0:  # (only the branch needed: small batches pay per operation)
        with np.errstate(invalid="ignore", over="ignore"):
            return np.asarray(np.sinh(t) / t)
    t2 = t * t
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        direct = np.sinh(t) / np.where(small, 1.0, t)
    return np.where(small, 1.0 + t2 / 6.0 * (1.0 + t2 / 20.0 * (1.0 + t2 / 42.0)), direct)


def _shc_float(t: float) -> float:
    """`shc` on one float (for plain-float kernels on a few cables)."""
    if abs(t) < 1e-3:
        t2 = t * t
        return 1.0 + t2 / 6.0 * (1.0 + t2 / 20.0 * (1.0 + t2 / 42.0))
    return math.sinh(t) / t


def dshc(t: FloatArray) -> FloatArray:
    """Derivative of sinh(t)/t: (t cosh t - sinh t)/t^2, without cancellation near 0."""
    t = np.asarray(t, dtype=np.float64)
    small = np.abs(t) < 0.05
    t2 = t * t
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        ts = np.where(small, 1.0, t)
        direct = (ts * np.cosh(ts) - np.sinh(ts)) / (ts * ts)
    series = t / 3.0 * (1.0 + t2 / 10.0 * (1.0 + t2 / 28.0 * (1.0 + t2 / 54.0 * (1.0 + t2 / 88.0))))
    return np.where(small, series, direct)


def asinhc_m1(e: FloatArray) -> FloatArray:
    """asinh(e)/e - 1, exact to rounding for all e (0 at e = 0)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return _asinhc_m1(np.asarray(e, dtype=np.float64))


def _asinhc_m1(e: FloatArray) -> FloatArray:
    """`asinhc_m1` on a float array, for callers already inside ``np.errstate``."""
    small = np.abs(e) < 2e-3
    n_small = np.count_nonzero(small)
    if n_small == 0:  # (only the branch needed: small batches pay per operation)
        return np.arcsinh(e) / e - 1.0
    e2 = e * e
    series = e2 * (-1.0 / 6.0 + e2 * (3.0 / 40.0 + e2 * (-5.0 / 112.0 + e2 * 35.0 / 1152.0)))
    if n_small == small.size:
        return series
    return np.where(small, series, np.arcsinh(e) / np.where(small, 1.0, e) - 1.0)


def asinh_gap(t: FloatArray) -> FloatArray:
    """asinh(t) - t/sqrt(1 + t^2) for t >= 0, without cancellation near 0."""
    t = np.asarray(t, dtype=np.float64)
    small = t < 0.02
    t2 = t * t
    direct = np.arcsinh(t) - t / np.sqrt(1.0 + t2)
    # series: t^3/3 - 3 t^5/10 + 15 t^7/56 - 35 t^9/144
    series = t * t2 * (1.0 / 3.0 + t2 * (-3.0 / 10.0 + t2 * (15.0 / 56.0 - t2 * 35.0 / 144.0)))
    return np.where(small, series, direct)


def nu(x_b: ArrayLike, H: ArrayLike, w: ArrayLike) -> FloatArray:
    """Indicator nu = w x_b / H (eq. 21, 35): small means the parabolic (hefty) model holds.

    Parameters
    ----------
    x_b : array_like
        Horizontal span [m], >= 0.
    H : array_like
        Horizontal tension [N], > 0.
    w : array_like
        Weight per unit unstrained length [N/m], >= 0.
    """
    xb = require_nonnegative("x_b", as_float_array("x_b", x_b, unit="m"), unit="m")
    h = require_positive("H", as_float_array("H", H, unit="N"), unit="N")
    ww = require_nonnegative("w", as_float_array("w", w, unit="N/m"), unit="N/m")
    xb, h, ww = broadcast(x_b=xb, H=h, w=ww)
    return np.asarray(ww * xb / h, dtype=np.float64)


def eta(tension: ArrayLike, EA: ArrayLike) -> FloatArray:
    """Indicator eta = tension / EA (eq. 36): small means elasticity does not change the shape.

    Parameters
    ----------
    tension : array_like
        Cable tension [N], >= 0.
    EA : array_like
        Axial stiffness [N], > 0.
    """
    t = require_nonnegative("tension", as_float_array("tension", tension, unit="N"), unit="N")
    ea = require_positive("EA", as_float_array("EA", EA, unit="N"), unit="N")
    t, ea = broadcast(tension=t, EA=ea)
    return np.asarray(t / ea, dtype=np.float64)


def shc_m1(t: FloatArray) -> FloatArray:
    """sinh(t)/t - 1, exact to rounding for all t (0 at t = 0)."""
    t = np.asarray(t, dtype=np.float64)
    small = np.abs(t) < 0.1
    t2 = t * t
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        direct = np.sinh(t) / np.where(small, 1.0, t) - 1.0
    series = (
        t2 / 6.0 * (1.0 + t2 / 20.0 * (1.0 + t2 / 42.0 * (1.0 + t2 / 72.0 * (1.0 + t2 / 110.0))))
    )
    return np.where(small, series, direct)


def solve_shc(r_m1: FloatArray, *, iterations: int = 30) -> tuple[FloatArray, np.ndarray]:
    """h > 0 with sinh(h)/h = 1 + r_m1 (r_m1 > 0), and a converged flag.

    Newton on log(sinh(h)/h) = log1p(r_m1), with ``r_m1`` given accurately so that cables
    within 1e-15 of their chord keep their digits.
    """
    r_m1 = np.asarray(r_m1, dtype=np.float64)
    r = 1.0 + r_m1
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lr = np.log(2.0 * np.maximum(r, 1.0))
        h = np.where(r_m1 < 2.0, np.sqrt(6.0 * r_m1) / np.sqrt(1.0 + 0.15 * r_m1), lr + np.log(lr))
    target = np.log1p(r_m1)
    ok = np.zeros(r_m1.shape, dtype=bool)
    for _ in range(iterations):
        small = h < 0.05
        h2 = h * h
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            hs = np.where(small, 1.0, h)
            d = np.where(
                small,
                h / 3.0 * (1.0 - h2 / 15.0 * (1.0 - 2.0 * h2 / 63.0)),
                1.0 / np.tanh(hs) - 1.0 / hs,
            )
            f = np.log1p(shc_m1(h)) - target
            step = f / d
        h_new = np.clip(h - step, 0.5 * h, 2.0 * h + 1.0)
        ok = (np.abs(step) <= 1e-13 * h) | (np.abs(f) <= 4.0 * np.finfo(np.float64).eps * target)
        h = np.where(np.isfinite(h_new), h_new, h)
        if ok.all():
            break
    return h, ok
