"""The speed study and its finding: times measured in the run, the finding built from them."""

from __future__ import annotations

import numpy as np

import cablesag
from cablesag.studies.report import speed_finding
from cablesag.studies.speed import SpeedStudy, run_speed_study


def test_speed_study_times_both_solvers_on_feasible_poses():
    robot = cablesag.load_robot("cogiro")
    speed = run_speed_study(robot, quick=True)
    assert speed is not None and speed.poses == 300
    assert speed.simplified.shape == speed.exact.shape == (300,)
    assert (speed.simplified > 0).all() and (speed.exact > 0).all()
    assert speed.feasible > 0.9  # the middle of the box at twice the platform's mass
    assert speed.ratio == np.median(speed.exact) / np.median(speed.simplified)


def test_no_speed_study_over_pulleys():
    assert run_speed_study(cablesag.load_robot("cogiro-pulleys"), quick=True) is None
    assert speed_finding(None) is None


def test_the_finding_states_the_measured_numbers():
    fast = SpeedStudy(1000, 210.0, np.full(1000, 12e-6), np.full(1000, 30e-6), 1.0)
    f = speed_finding(fast)
    assert f is not None
    assert "median 12 us" in f.ours and "median 30 us" in f.ours and "2.5 times" in f.ours
    assert "no longer needed for speed" in f.why
    slow = SpeedStudy(1000, 210.0, np.full(1000, 50e-6), np.full(1000, 300e-6), 1.0)
    assert "more than 100 us" in speed_finding(slow).why
