"""The pulley study: lengths computed with point exit points drive cogiro-pulleys (forward
statics over the pulleys); each model's own lengths over the pulleys leave it the error it has
without them."""

from __future__ import annotations

import numpy as np
import pytest

import cablesag
from cablesag.studies.pulleys import pulley_robot, run_pulley_study


@pytest.fixture(scope="module")
def study():
    return run_pulley_study(cablesag.load_robot("cogiro"), quick=True,
                            models=("hefty-r2", "exact"))  # fmt: skip


def test_ignoring_the_pulleys_costs_centimetres_modelling_them_costs_nothing(study):
    assert study.robot == "cogiro-pulleys" and not study.failures
    for part in study.parts.values():
        ex = part["modelled"]["dX"]["exact"]
        # the exact analysis over the pulleys driving the robot with pulleys: the pose back
        assert np.isfinite(ex).all() and ex.max() < 1e-7
        assert part["point"]["dX"]["exact"].max() < 1e-7
        for m in ("hefty-r2", "exact"):
            # the pulleys lengthen every cable by the arc and the offset of the exit point:
            # 4 to 11 cm at CoGiRo's poses (docs/pulleys.md), so the platform lands cm away
            assert (part["dL_pulleys"][m] > 0.03).all() and (part["dL_pulleys"][m] < 0.15).all()
            assert (part["ignored"]["dX"][m] > 0.01).all()
            # modelled, a model keeps about its own error without pulleys
            own, over = part["point"]["dX"][m], part["modelled"]["dX"][m]
            assert np.abs(over - own).max() < 0.2 * own.max() + 1e-7
    assert "| `hefty-r2` |" in study.markdown


def test_a_robot_without_pulleys_other_than_cogiro_is_refused():
    fast = cablesag.load_robot("fast")
    assert pulley_robot(fast) is None
    with pytest.raises(ValueError, match="the pulley study needs a robot with pulleys"):
        run_pulley_study(fast, quick=True)
