"""Calibration of EA on the shared laser-tracker measurements of Table I (six poses, each
with the massless and hefty-r1 lengths), and the checks of calibrate's inputs."""

from __future__ import annotations

import numpy as np
import pytest

import cablesag
from cablesag.calibration import CalibrationWarning, read_measurements

A0 = 8.2051e-6  # [m^2] the cable's metallic area (CoGiRo's data sheet)


@pytest.fixture(scope="module")
def table1(cogiro_measurements):
    robot = cablesag.load_robot("cogiro")
    meas = read_measurements(cogiro_measurements, robot)
    return robot, meas, cablesag.calibrate(robot, **meas.arguments(), params=("EA",))


def test_the_impossible_entries_are_the_outliers(table1):
    _, meas, res = table1
    flagged = {meas.describe(i) for i in np.flatnonzero(res.outliers)}
    # P7 measured at y = -2.99 when commanded at +3.0 (both rows), P11 hefty-r1 at z = -0.706
    # (under the floor) when commanded at +0.8: a sign flipped in each
    assert flagged == {"P7 (line 8)", "P7 (line 9)", "P11 (line 13)"}
    assert np.all(np.abs(res.residuals[res.outliers]).max(axis=-1) > 1.0)
    assert np.all(np.abs(res.residuals[~res.outliers]) < 0.05)


def test_identified_stiffness_and_its_effect(table1):
    robot, _, res = table1
    assert res.success and res.converged.all()
    E = res.values["EA"] / A0
    # the real cables stretch about twice as much as the nominal 35 GPa says
    assert 10e9 < E < 25e9
    assert 0 < res.std["EA"] < 0.1 * res.values["EA"]
    assert res.robot.EA == pytest.approx(np.full(robot.m, res.values["EA"]))
    # the fit halves the error, and so does its prediction of poses left out (by pose)
    assert res.rms < 0.5 * res.rms_before
    assert res.cv_rms is not None and res.cv_rms < 0.5 * res.rms_before
    assert res.cv_residuals is not None and res.cv_residuals.shape == (12, 3)


def test_ea_with_the_moving_mass_cannot_be_separated(table1):
    robot, meas, _ = table1
    with pytest.warns(CalibrationWarning, match="EA and mass"):
        res = cablesag.calibrate(
            robot, **meas.arguments(), params=("EA", "mass"), cross_validate=False
        )
    assert abs(res.correlation[0, 1]) > 0.95


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"L0": np.ones((2, 7))}, ValueError, r"L0 must have shape \(N, 8\)"),
        ({"L0": -np.ones((2, 8))}, ValueError, r"L0 must be > 0 \[m\]"),
        ({"measured_com": np.zeros((3, 3))}, ValueError, r"measured_com must have shape \(2, 3\)"),
        ({"mass": [210.0, 210.0, 210.0]}, ValueError, r"mass must be a number or have shape"),
        ({"mass": -1.0}, ValueError, r"mass must be > 0 \[kg\]"),
        ({"params": ("EB",)}, ValueError, r"unknown parameter 'EB'"),
        ({"params": ("anchors[9]",)}, ValueError, r"cable 9 does not exist"),
        ({"params": ("EA.z",)}, ValueError, r"'EA' has none"),
        ({"params": ("mass[1]",)}, ValueError, r"'mass' is not per cable"),
        ({"params": ("EA", "EA_per_cable")}, ValueError, "not both"),
        ({"params": ("anchors[1]", "anchors[1].z")}, ValueError, "given twice"),
        ({"params": ()}, ValueError, "at least one parameter"),
        ({"params": (3,)}, TypeError, "parameter names"),
        ({"loss": "l2"}, ValueError, r"loss must be one of .*got 'l2'"),
        ({"scale": 0.0}, ValueError, r"scale must be a finite number > 0 \[m\], got 0.0"),
        ({"outlier_threshold": -1}, ValueError, "outlier_threshold must be"),
        ({"measured_euler": [[0, 0, np.nan]] * 2}, ValueError, "three finite angles"),
        ({"groups": ["a"]}, ValueError, "one label per measurement"),
        ({"max_nfev": 0}, ValueError, "max_nfev must be an integer >= 1"),
    ],
)
def test_bad_input_is_refused(kwargs, error, match):
    robot = cablesag.load_robot("cogiro")
    args = {"L0": np.full((2, 8), 10.0), "measured_com": np.zeros((2, 3)), "mass": 210.0}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        cablesag.calibrate(robot, **args)


def test_robot_must_be_a_robot():
    with pytest.raises(TypeError, match=r"robot must be a cablesag\.Robot"):
        cablesag.calibrate("cogiro", L0=np.ones((1, 8)), measured_com=np.zeros((1, 3)), mass=1.0)


def test_too_few_measurements_are_flagged(table1):
    robot, meas, _ = table1
    with pytest.warns(CalibrationWarning, match="no degree of freedom"):
        res = cablesag.calibrate(
            robot,
            L0=meas.L0[:1],
            measured_com=meas.measured_com[:1],
            mass=210.0,
            params=("EA", "com_offset"),
        )
    assert not res.success
    assert np.isinf(res.std["EA"])
