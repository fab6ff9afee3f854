"""Calibration: identify cable stiffness, mass and geometry from measured platform poses.

>>> from cablesag.calibration import PARAMETER_NAMES
>>> PARAMETER_NAMES
('EA', 'EA_per_cable', 'w', 'mass', 'com_offset', 'length_offset', 'anchors')

- :func:`calibrate` (also ``cablesag.calibrate``): nonlinear least squares on forward statics
  with implicit-differentiation Jacobians, robust loss, standard errors, correlations, what the
  data cannot separate, outliers and leave-one-group-out cross-validation;
- :func:`read_measurements`: the measurement CSV files (docs/calibration.md);
- :mod:`cablesag.calibration.sensitivities`: d(x_b, z_b)/dEA, d(x_b, z_b)/dw of the elastic
  catenary and the pose's derivatives with respect to every parameter.
"""

from __future__ import annotations

from cablesag.calibration.measurements import Measurements, read_measurements
from cablesag.calibration.parameters import PARAMETER_NAMES, split_parameter_list
from cablesag.calibration.sensitivities import (
    cable_force_sensitivities,
    irvine_parameter_derivatives,
)
from cablesag.calibration.solver import (
    LOSSES,
    CalibrationResult,
    CalibrationWarning,
    Sensitivity,
    calibrate,
    sensitivity,
)

__all__ = [
    "LOSSES",
    "PARAMETER_NAMES",
    "CalibrationResult",
    "CalibrationWarning",
    "Measurements",
    "Sensitivity",
    "cable_force_sensitivities",
    "calibrate",
    "irvine_parameter_derivatives",
    "read_measurements",
    "sensitivity",
    "split_parameter_list",
]
