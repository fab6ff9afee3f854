"""Cable models of one heavy, elastic cable in its vertical plane.

>>> from cablesag import cables
>>> m = cables.model("elastic-catenary")
>>> r = m.forward(10.0, -5.0, 11.5, EA=1e6, w=10.0)
>>> bool(r.converged), round(float(r.H), 6)
(True, 108.478227)

Conventions (docs/glossary.md): origin at A, B = (x_b, z_b) with x_b >= 0; H >= 0; V is the
vertical tension at B along increasing arc length A -> B; tension_A = sqrt(H^2 + (V - w L0)^2).
Every function broadcasts its arguments; scalars in give 0-d arrays out.
"""

from __future__ import annotations

from cablesag._validation import check_choice
from cablesag.cables._base import (
    CONVERGED,
    HEFTY_NU_MAX,
    HEFTY_R_MAX,
    MAX_ITER,
    NO_SOLUTION,
    OUT_OF_DOMAIN,
    STATUS_MESSAGES,
    CableModel,
    ForwardResult,
    InverseResult,
    eta,
    nu,
)
from cablesag.cables.catenary import Catenary
from cablesag.cables.elastic_catenary import ElasticCatenary, IrvineEvaluation, irvine
from cablesag.cables.hefty import Hefty
from cablesag.cables.straight import Elastic, Massless

MODEL_NAMES = (
    "massless",
    "elastic",
    "hefty-r1",
    "hefty-r2",
    "hefty-r3",
    "catenary",
    "elastic-catenary",
)

_MODELS: dict[str, CableModel] = {
    "massless": Massless(),
    "elastic": Elastic(),
    "hefty-r1": Hefty(1),
    "hefty-r2": Hefty(2),
    "hefty-r3": Hefty(3),
    "catenary": Catenary(),
    "elastic-catenary": ElasticCatenary(),
}


def model(name: str) -> CableModel:
    """The cable model called ``name`` (one of :data:`MODEL_NAMES`)."""
    check_choice("cable model name", name, MODEL_NAMES)
    return _MODELS[name]


__all__ = [
    "CONVERGED",
    "HEFTY_NU_MAX",
    "HEFTY_R_MAX",
    "MAX_ITER",
    "MODEL_NAMES",
    "NO_SOLUTION",
    "OUT_OF_DOMAIN",
    "STATUS_MESSAGES",
    "CableModel",
    "ForwardResult",
    "InverseResult",
    "IrvineEvaluation",
    "eta",
    "irvine",
    "model",
    "nu",
]
