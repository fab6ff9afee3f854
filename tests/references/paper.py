"""Values typed from the paper (Nguyen et al., IROS 2013), for tests to check the package against.

Typed here from the paper, not imported from :mod:`cablesag`: the package's copies are what the
tests check.
"""

from __future__ import annotations

import numpy as np

#: Table I: centre of mass (x_c, y_c, z_c) [m] of CoGiRo's platform at the poses P1..P12,
#: orientation zero.
TABLE_I_COM = np.array(
    [
        [0.0, 0.0, 1.0],  # P1
        [0.0, -2.0, 1.3],  # P2
        [-3.0, 2.0, 0.2],  # P3
        [5.0, 3.5, 0.5],  # P4
        [4.0, 0.0, 0.7],  # P5
        [4.0, -3.6, 1.0],  # P6
        [-4.0, 3.0, 0.8],  # P7
        [-5.0, 3.0, 1.1],  # P8
        [0.0, 3.5, 0.9],  # P9
        [2.0, 1.0, 1.0],  # P10
        [-1.5, -0.5, 0.8],  # P11
        [-2.0, 1.0, 0.6],  # P12
    ]
)
#: Table I: total mass of the platform and its load [kg].
TABLE_I_MASS = 210.0
