"""Result types, the model base class, input checks, and the wrapping of the core's batch
kernels (``cablesag._core.cables``) into results of the inputs' shape."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from cablesag._core import cables as core
from cablesag._validation import (
    FloatArray,
    as_float_array,
    broadcast,
    require_nonnegative,
    require_positive,
)

#: Status codes of :class:`ForwardResult` and :class:`InverseResult` (those of the core).
CONVERGED = core.CONVERGED
MAX_ITER = core.MAX_ITER
NO_SOLUTION = core.NO_SOLUTION
OUT_OF_DOMAIN = core.OUT_OF_DOMAIN

#: The hefty models' domain (docs/cables.md): nu = w x_b / H at most ``HEFTY_NU_MAX``, and for
#: orders 2 and 3 the largest R = tension/EA of eq. 30 at most ``HEFTY_R_MAX``.
HEFTY_NU_MAX = core.HEFTY_NU_MAX
HEFTY_R_MAX = core.HEFTY_R_MAX

STATUS_MESSAGES = {
    CONVERGED: "converged",
    MAX_ITER: "not converged within max_iter iterations",
    NO_SOLUTION: "no solution: the unstrained length cannot reach B with this model "
    "(an inextensible cable not longer than its chord)",
    OUT_OF_DOMAIN: "outside the model's domain (hefty models: eq. 20 and eq. 31 are series in "
    f"nu = w x_b/H and R = tension/EA, used for nu <= {HEFTY_NU_MAX:g} and, at orders 2 and 3, "
    f"R <= {HEFTY_R_MAX:g}; any model: a length or force beyond the floating-point range)",
}

#: an empty (H0, V0) start for the batch kernels: the model's own start everywhere
NO_GUESS = np.empty(0)


@dataclass(frozen=True)
class InverseResult:
    """Unstrained length and end forces for a given horizontal tension.

    Attributes
    ----------
    L0 : ndarray
        Unstrained length [m]; > 0 and finite where ``converged``.
    V : ndarray
        Vertical tension at B along increasing arc length A -> B [N].
    H : ndarray
        Horizontal tension [N] (the input, broadcast).
    tension_A, tension_B : ndarray
        Tension at A and at B [N].
    converged : ndarray of bool
        False where an iterative solve did not converge or the result is outside the
        model's domain (see ``status``).
    iterations : ndarray of int
        Newton iterations per element (0 for closed forms).
    status : ndarray of int
        0 converged, 1 not converged within the iteration limit, 3 outside the model's
        domain, where L0, V and the tensions are NaN (see :data:`STATUS_MESSAGES`). When not
        given, 0 where ``converged`` and 1 elsewhere.
    """

    L0: FloatArray
    V: FloatArray
    H: FloatArray
    tension_A: FloatArray
    tension_B: FloatArray
    converged: np.ndarray
    iterations: np.ndarray
    status: np.ndarray = field(default=None)  # type: ignore[arg-type]

    def __post_init__(self) -> None:
        if self.status is None:
            status = np.where(self.converged, CONVERGED, MAX_ITER).astype(np.int64)
            object.__setattr__(self, "status", status)

    def message(self, index: int | tuple[int, ...] = ()) -> str:
        """Text of the status of one element."""
        return STATUS_MESSAGES[int(np.asarray(self.status)[index])]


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
        0 converged, 1 not converged within ``max_iter``, 2 no solution, 3 outside the
        model's domain (see :data:`STATUS_MESSAGES`).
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


def flat(a: ArrayLike) -> FloatArray:
    """A C-contiguous float64 copy-if-needed of ``a``, flattened: what the batch kernels take."""
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1)


def forward_result(values: FloatArray, counts: np.ndarray, shape: tuple[int, ...]) -> ForwardResult:
    """A batch kernel's forward results (values (8, n), counts (2, n)) as arrays of ``shape``."""
    H, V, tA, tB, kx, kxz, kvx, kz = values.reshape(8, *shape)
    iterations, status = counts.reshape(2, *shape)
    return ForwardResult(
        H=H,
        V=V,
        converged=status == CONVERGED,
        tension_A=tA,
        tension_B=tB,
        iterations=iterations,
        dH_dx=kx,
        dH_dz=kxz,
        dV_dx=kvx,
        dV_dz=kz,
        status=status,
    )


def inverse_result(values: FloatArray, counts: np.ndarray, H: FloatArray) -> InverseResult:
    """A batch kernel's inverse results (values (4, n), counts (2, n)) as arrays of H's shape."""
    shape = H.shape
    L0, V, tA, tB = values.reshape(4, *shape)
    iterations, status = counts.reshape(2, *shape)
    return InverseResult(
        L0=L0,
        V=V,
        H=H,
        tension_A=tA,
        tension_B=tB,
        converged=status == CONVERGED,
        iterations=iterations,
        status=status,
    )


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
        # (H is returned in the result: a copy, not the caller's array)
        return self._inverse(xb, zb, h.copy() if h is H else h, ea, ww)

    def inverse_unchecked(
        self, x_b: FloatArray, z_b: FloatArray, H: FloatArray, EA: FloatArray, w: FloatArray
    ) -> InverseResult:
        """`inverse` on inputs that a caller has already checked and broadcast: float64
        arrays of one shape, x_b > 0, H > 0, EA > 0, w >= 0, all finite (no checks here)."""
        return self._inverse(x_b, z_b, H, EA, w)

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
                    np.array(np.broadcast_to(g_h, shape), dtype=np.float64).reshape(-1),
                    np.array(np.broadcast_to(g_v, shape), dtype=np.float64).reshape(-1),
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
        """The forward problem on checked inputs of one shape; ``guess`` is None or the flat
        (H0, V0) arrays."""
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
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays.values()))
    except ValueError:
        broadcast(**arrays)  # raises the error that names every shape
        raise
    # writable C-contiguous arrays of one shape, what the core's batch kernels take flattened
    # (and only read): the callers' own where they are (a read-only array would make numba
    # compile the kernel again for its type)
    return [
        a
        if a.shape == shape and a.flags.c_contiguous and a.flags.writeable
        else np.full(shape, a, dtype=np.float64)  # (broadcasts a, into a fresh array)
        for a in arrays.values()
    ]


def _first(arr: FloatArray, bad: np.ndarray) -> str:
    if arr.ndim == 0:
        return f"got {arr.item()!r}"
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    return f"got {arr[index].item()!r} (at index {index[0] if len(index) == 1 else index})"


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
