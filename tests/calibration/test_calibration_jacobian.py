"""The pose's derivatives by implicit differentiation against finite differences of forward
statics on robots perturbed by hand, for every kind of parameter, on CoGiRo and FAST."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from synthetic_measurements import commanded_lengths, feasible_poses

import cablesag
from cablesag.calibration import sensitivity
from cablesag.calibration.sensitivities import rotation_log_jacobian

PARAMS = ("EA_per_cable", "w", "mass", "com_offset", "length_offset", "anchors")


def _perturbed(robot, label, delta, L0, mass):
    """Robot, lengths and mass with one parameter changed by delta, built without the
    calibration code."""
    name, _, rest = label.partition("[")
    EA, w = np.array(robot.EA), np.array(robot.w)
    anchors, com = np.array(robot.anchors), np.array(robot.com)
    L, M = np.array(L0), np.array(mass, dtype=float)
    if label == "w":
        w = w + delta
    elif label == "mass":
        M = M + delta
    elif label.startswith("com_offset"):
        com["xyz".index(label[-1])] += delta
    else:
        i = int(rest.split("]")[0])
        if name == "EA_per_cable":
            EA[i] += delta
        elif name == "length_offset":
            L[:, i] += delta
        else:
            anchors[i, "xyz".index(label[-1])] += delta
    return robot.replace(EA=EA, w=w, anchors=anchors, com=com), L, M


@pytest.mark.parametrize("name", ["cogiro", "fast"])
def test_derivatives_match_finite_differences(name, rng):
    robot = cablesag.load_robot(name)
    mass = 210.0 if name == "cogiro" else 1.2 * robot.mass
    com = feasible_poses(robot, 12, rng, mass=mass)
    # an orientation away from 0, so that every rotation term is exercised
    euler = rng.uniform(-0.02, 0.02, size=(12, 3))
    ik = commanded_lengths(robot, com, mass=mass, euler=euler)
    keep = np.flatnonzero(np.asarray(ik.feasible))[:3]
    assert keep.size == 3
    com, L0 = com[keep], np.asarray(ik.L0)[keep]
    masses = np.full(3, mass)
    s = sensitivity(robot, L0=L0, mass=masses, params=PARAMS, guess_com=com)
    assert s.converged.all()
    size = float(np.max(np.ptp(robot.anchors, axis=0)))
    for k, label in enumerate(s.labels):
        if label.startswith("EA"):
            h = 1e-4 * float(robot.EA[0])
        elif label == "w":
            h = 1e-3 * float(robot.w[0])
        elif label == "mass":
            h = 1e-4 * mass
        else:
            h = 1e-6 * size
        out = []
        for sign in (1, -1):
            r, L, M = _perturbed(robot, label, sign * h, L0, masses)
            fk = cablesag.forward_statics(r, L, mass=M, guess_com=s.com, guess_euler=s.euler)
            assert fk.success
            out.append(fk)
        dcom = (out[0].com - out[1].com) / (2 * h)
        rot = Rotation.from_matrix(
            cablesag.geometry.rotation_from_euler(out[0].euler)
            @ np.swapaxes(cablesag.geometry.rotation_from_euler(out[1].euler), -1, -2)
        ).as_rotvec() / (2 * h)
        scale_com = np.abs(dcom).max() + 1e-3 * np.abs(s.dcom).max()
        np.testing.assert_allclose(s.dcom[:, :, k], dcom, atol=2e-5 * scale_com, err_msg=label)
        scale_rot = np.abs(rot).max() + 1e-3 * np.abs(s.drotation).max()
        np.testing.assert_allclose(s.drotation[:, :, k], rot, atol=2e-5 * scale_rot, err_msg=label)


def test_sensitivity_of_ea_follows_the_stretch():
    # Analytic limit: the lengths that hold a pose exactly, a stiffer cable by a factor 1 + e
    # shortens every stretch by e/(1 + e); the centre of mass rises by about e times the
    # (downward) displacement that the whole stretch causes. Check the sign and size against
    # forward statics with the cables made inextensible-ish (EA x 1e4).
    robot = cablesag.load_robot("cogiro")
    L0 = np.asarray(
        cablesag.inverse_kinematics(
            robot, com=[(0.0, 0.0, 1.0)], mass=210.0, model="elastic-catenary", analysis="exact"
        ).L0
    )
    s = sensitivity(robot, L0=L0, mass=210.0, params=("EA",))
    stiff = cablesag.forward_statics(robot.replace(EA=1e4 * robot.EA), L0, mass=210.0)
    drop = stiff.com[0, 2] - s.com[0, 2]  # how far the stretch lets the platform down
    predicted = s.dcom[0, 2, 0] * float(robot.EA[0])  # d z / d log EA
    assert drop > 0.01
    assert predicted == pytest.approx(drop, rel=0.05)


def test_rotation_log_jacobian(rng):
    # d log(exp(dphi) E)/d dphi against central differences with scipy's rotations
    v = np.vstack([rng.normal(0.0, 0.5, (4, 3)), [[0.0, 0.0, 0.0], [1e-6, -2e-6, 0.0]]])
    J = rotation_log_jacobian(v)
    h = 1e-6
    for k in range(len(v)):
        E = Rotation.from_rotvec(v[k])
        fd = np.empty((3, 3))
        for j in range(3):
            d = np.zeros(3)
            d[j] = h
            plus = (Rotation.from_rotvec(d) * E).as_rotvec()
            minus = (Rotation.from_rotvec(-d) * E).as_rotvec()
            fd[:, j] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(J[k], fd, atol=1e-8)
