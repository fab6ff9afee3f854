"""The poses study's copy of the paper's Table I equals the paper's."""

from __future__ import annotations

import numpy as np

from cablesag.studies import poses
from references.paper import TABLE_I_COM, TABLE_I_MASS


def test_table_i_poses_and_mass_are_the_papers():
    assert poses.PAPER_POSES.shape == (12, 3)
    np.testing.assert_array_equal(poses.PAPER_POSES, TABLE_I_COM)
    assert poses.MASS == TABLE_I_MASS
