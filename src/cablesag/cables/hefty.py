"""The simplified hefty models: eq. 20 for the forces, eq. 31 to order 1, 2 or 3 of R for L0.

The formulas are the core's (``cablesag._core.cables``: `hefty_series`, `hefty_length`,
`hefty_inverse`, `hefty_forward`). Eq. 31 is evaluated with product identities
(sinh(k C_b) - sinh(k C1) = 2 cosh(k m) sinh(k nu/2), m = C1 + nu/2) and sinh(t)/t, so that
it keeps its digits when mu x_b is small:

    L0 = x_b [cosh(m) shc(h)
              - (H/2EA) (1 + cosh(2m) shc(2h))                          (order >= 2)
              + (H/EA)^2/4 (3 cosh(m) shc(h) + cosh(3m) shc(3h))]       (order 3)

with h = nu/2 = w x_b/(2H) and m = asinh(z_b/(x_b shc(h))).

Domain: eq. 20 is the first term of a series in nu = w x_b/H and eq. 31 a series in
R = tension/EA; results with nu > `HEFTY_NU_MAX` or (orders 2, 3) R > `HEFTY_R_MAX` are
flagged `OUT_OF_DOMAIN` (docs/cables.md).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import ClassVar

import numpy as np

from cablesag._core import cables as core
from cablesag._validation import FloatArray
from cablesag.cables._base import (
    NO_GUESS,
    CableModel,
    ForwardResult,
    InverseResult,
    flat,
    forward_result,
    inverse_result,
)


def inverse_orders(
    x_b: FloatArray,
    z_b: FloatArray,
    H: FloatArray,
    EA: FloatArray,
    w: FloatArray,
    orders: Iterable[int],
) -> dict[int, InverseResult]:
    """The inverse of each hefty order in ``orders`` (among 1, 2, 3) at once, sharing what the
    orders share (one pass of the core's `hefty_inverse_batch`).

    The inputs are those of `CableModel.inverse_unchecked`: checked float64 arrays of one
    shape, x_b > 0 and H > 0. Returns {order: InverseResult}.
    """
    wanted = sorted(set(orders))
    values, counts = core.hefty_inverse_batch(*(flat(a) for a in (x_b, z_b, H, EA, w)), wanted[-1])
    return {o: inverse_result(values[o - 1], counts[o - 1], H) for o in wanted}


class Hefty(CableModel):
    """Simplified hefty cable (Gouttefarde 2012; Nguyen 2013): V = H z_b/x_b + w L/2 (eq. 20),
    L0 from eq. 31 to order 1, 2 or 3 of R. Needs x_b > 0.

    Inverse: outside the domain (nu = w x_b/H > `HEFTY_NU_MAX`, or at orders 2 and 3 the
    largest R = tension/EA > `HEFTY_R_MAX`) the status is `OUT_OF_DOMAIN` and L0, V, the
    tensions are NaN. Forward: order 1 is the catenary's length, so its H is the catenary's;
    orders 2 and 3 solve eq. 31 for H by a safeguarded Newton-bisection over
    [w x_b/nu_max, R_max EA x_b/L], which holds the domain. A length outside that range's
    lengths, or a solution outside the domain, is `OUT_OF_DOMAIN` with H the end of the range
    reached (or the solution): finite placeholders.
    """

    needs_span: ClassVar[bool] = True

    def __init__(self, order: int) -> None:
        self.order = order

    @property
    def name(self) -> str:  # type: ignore[override]
        return f"hefty-r{self.order}"

    def _inverse(self, x_b, z_b, H, EA, w) -> InverseResult:
        return inverse_orders(x_b, z_b, H, EA, w, (self.order,))[self.order]

    def _forward(self, x_b, z_b, L0, EA, w, guess, tol, max_iter) -> ForwardResult:
        H0 = NO_GUESS if guess is None else guess[0]
        values, counts = core.hefty_forward_batch(
            *(flat(a) for a in (x_b, z_b, L0, EA, w)), self.order, H0, max_iter
        )
        return forward_result(values, counts, x_b.shape)

    def _profile(self, x_b, z_b, H, EA, w, n):
        # the parabola of eq. 20: load w L spread uniformly over the span
        t = np.linspace(0.0, 1.0, n)
        x = x_b[..., None] * t
        load = (w * np.hypot(x_b, z_b) / (2.0 * H * x_b))[..., None]
        z = z_b[..., None] * t - load * x * (x_b[..., None] - x)
        return x, z

    def _sag(self, x_b, z_b, H, EA, w):
        return w * np.hypot(x_b, z_b) * x_b / (8.0 * H)
