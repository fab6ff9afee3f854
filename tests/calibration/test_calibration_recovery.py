"""Synthetic measurements with known parameters and noise: the calibration recovers them
within the standard errors it reports, and those agree with the spread over repeated draws."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from synthetic_measurements import Truth, make

import cablesag
from cablesag.calibration import CalibrationWarning

# robot -> (total mass [kg], noise per coordinate [m], poses, draws for a single parameter);
# 40 draws otherwise: the spread over the draws is then known to about 11 % (80: 8 %)
SETUPS = {
    "cogiro": (210.0, 5e-4, 40, 80),
    "fast": (1.2 * 30091.8, 5e-3, 25, 40),
}


def _truth(kind, robot, rng, mass):
    m = robot.m
    size = float(np.max(np.ptp(robot.anchors, axis=0)))
    if kind == "geometry":
        anchors = np.array(robot.anchors)
        anchors[[0, m - 1], 2] += np.array([0.7, -1.0]) * 1e-3 * size
        truth = Truth(
            EA=0.55 * float(robot.EA[0]),
            length_offset=rng.normal(0.0, 7e-4 * size, m),
            anchors=anchors,
        )
        params = ("EA", "length_offset", f"anchors[0,{m - 1}].z")
        vector = np.r_[truth.EA, truth.length_offset, anchors[0, 2], anchors[m - 1, 2]]
    elif kind == "load":
        truth = Truth(mass=1.03 * mass, com_offset=np.array([0.01, -0.02, 0.03]))
        params = ("mass", "com_offset")
        vector = np.r_[truth.mass, truth.com_offset]
    elif kind == "per-cable":
        truth = Truth(EA=np.asarray(robot.EA) * rng.uniform(0.5, 0.7, m))
        params = ("EA_per_cable",)
        vector = np.asarray(truth.EA)
    else:
        truth = Truth(w=1.1 * float(robot.w[0]))
        params = ("w",)
        vector = np.r_[truth.w]
    return truth, params, vector


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["geometry", "load", "per-cable", "weight"])
@pytest.mark.parametrize("name", ["cogiro", "fast"])
def test_recovered_within_reported_uncertainty(name, kind, rng):
    robot = cablesag.load_robot(name)
    mass, noise, n_poses, single = SETUPS[name]
    truth, params, true = _truth(kind, robot, rng, mass)
    draws = single if true.size == 1 else 40
    syn = make(robot, truth, n_poses, rng, mass=mass)
    estimates, stds = [], []
    for _ in range(draws):
        measured = syn.exact + rng.normal(0.0, noise, syn.exact.shape)
        with warnings.catch_warnings():
            # correlated pairs are reported as such; here only the numbers are checked
            warnings.simplefilter("ignore", CalibrationWarning)
            res = cablesag.calibrate(
                robot,
                L0=syn.L0,
                measured_com=measured,
                mass=syn.mass,
                params=params,
                guess_com=syn.com,
                cross_validate=False,
            )
        assert res.success, res.message
        assert not res.outliers.any()
        estimates.append(res.estimate)
        stds.append(res.std_vector)
    est, std = np.array(estimates), np.array(stds)
    z = (est - true) / std
    # within 3 reported standard errors (a normal error is, 99.7 % of the time)
    assert np.mean(np.abs(z) < 3.0) >= 0.97, np.abs(z).max(axis=0)
    # the reported standard errors agree with the spread over the draws within 30 %
    ratio = std.mean(axis=0) / est.std(axis=0, ddof=1)
    assert np.all((ratio > 0.7) & (ratio < 1.3)), dict(zip(res.labels, ratio.round(2), strict=True))


def test_noise_free_measurements_give_the_true_parameters(rng):
    robot = cablesag.load_robot("cogiro")
    anchors = np.array(robot.anchors)
    anchors[3] += [0.004, -0.003, 0.006]
    truth = Truth(
        EA=0.6 * float(robot.EA[0]),
        length_offset=rng.normal(0.0, 0.01, robot.m),
        anchors=anchors,
        com_offset=np.array([0.0, 0.0, 0.02]),
    )
    syn = make(robot, truth, 30, rng, mass=210.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)
        res = cablesag.calibrate(
            robot,
            L0=syn.L0,
            measured_com=syn.exact,
            measured_euler=syn.euler,
            mass=syn.mass,
            params=("EA", "length_offset", "anchors[3]", "com_offset.z"),
            loss="linear",
            cross_validate=False,
        )
    assert res.values["EA"] == pytest.approx(truth.EA, rel=1e-7)
    np.testing.assert_allclose(res.values["length_offset"], truth.length_offset, atol=1e-8)
    np.testing.assert_allclose(res.values["anchors"], anchors, atol=1e-8)
    assert res.values["com_offset"][2] == pytest.approx(0.02, abs=1e-8)
    assert np.abs(res.residuals).max() < 1e-9
    assert np.nanmax(np.abs(res.orientation_residuals)) < 1e-9
    # the calibrated robot reproduces the measurements through forward statics
    fk = cablesag.forward_statics(
        res.robot, syn.L0 + res.values["length_offset"], mass=210.0, guess_com=syn.com
    )
    np.testing.assert_allclose(fk.com, syn.exact, atol=1e-8)
    # the other anchors were not touched
    assert res.identified["anchors"][3].all() and not res.identified["anchors"][:3].any()
    np.testing.assert_array_equal(np.asarray(res.robot.anchors)[:3], np.asarray(robot.anchors)[:3])
    assert (res.std["anchors"][:3] == 0).all()


def test_gross_errors_are_flagged_and_do_not_move_the_estimate(rng):
    robot = cablesag.load_robot("cogiro")
    truth = Truth(EA=0.5 * float(robot.EA[0]))
    syn = make(robot, truth, 12, rng, mass=210.0)
    measured = syn.exact + rng.normal(0.0, 1e-3, syn.exact.shape)
    clean = cablesag.calibrate(
        robot, L0=syn.L0, measured_com=measured, mass=syn.mass, cross_validate=False
    )
    measured[2, 1] *= -1.0  # a sign flipped in a coordinate
    measured[7, 2] -= 0.25  # a misread height
    # soft_l1 bounds the pull of each outlier to that of a residual of about `scale` (here 3
    # times the noise): the estimate moves by less than two clean standard errors
    res = cablesag.calibrate(robot, L0=syn.L0, measured_com=measured, mass=syn.mass, scale=3e-3)
    assert np.flatnonzero(res.outliers).tolist() == [2, 7]
    assert abs(res.values["EA"] - truth.EA) < 3 * res.std["EA"]
    assert abs(res.values["EA"] - clean.values["EA"]) < 2 * clean.std["EA"]
    assert res.outlier_limit < 0.02
    # a redescending loss (cauchy) ignores them altogether
    cauchy = cablesag.calibrate(
        robot, L0=syn.L0, measured_com=measured, mass=syn.mass, loss="cauchy", scale=3e-3
    )
    assert np.flatnonzero(cauchy.outliers).tolist() == [2, 7]
    others = np.setdiff1d(np.arange(12), [2, 7])
    without = cablesag.calibrate(
        robot,
        L0=syn.L0[others],
        measured_com=measured[others],
        mass=210.0,
        loss="cauchy",
        scale=3e-3,
        cross_validate=False,
    )
    assert abs(cauchy.values["EA"] - without.values["EA"]) < 0.2 * without.std["EA"]
    assert "#2" in res.summary() and "#7" in res.summary()
    # plain least squares is pulled away by the same two entries
    plain = cablesag.calibrate(
        robot, L0=syn.L0, measured_com=measured, mass=syn.mass, loss="linear"
    )
    assert abs(plain.values["EA"] - truth.EA) > abs(res.values["EA"] - truth.EA)


def test_ea_and_mass_are_reported_as_inseparable(rng):
    robot = cablesag.load_robot("cogiro")
    syn = make(robot, Truth(EA=0.5 * float(robot.EA[0])), 10, rng, mass=210.0)
    measured = syn.exact + rng.normal(0.0, 1e-3, syn.exact.shape)
    with pytest.warns(CalibrationWarning, match=r"EA.*mass|mass.*EA"):
        res = cablesag.calibrate(
            robot,
            L0=syn.L0,
            measured_com=measured,
            mass=syn.mass,
            params=("EA", "mass"),
            cross_validate=False,
        )
    assert any("EA" in t and "mass" in t for t in res.inseparable)
    assert abs(res.correlation[0, 1]) > 0.95
    assert res.singular_values.shape == (2,)
