"""Sizes checked before work (``cablesag._sizes``; issue 13, item 3).

The estimates are held against the peak memory that the requests really take (tracemalloc
sees numpy's allocations): never below it, so that what is refused could not have fit, and
within three times it, so that what fits is not refused. Refusals are tested with
``$CABLESAG_MEMORY_LIMIT`` and broadcast views, which cost no memory of their own.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import cablesag
from cablesag import _sizes
from cablesag._validation import MEMORY_LIMIT_VARIABLE
from cablesag.cli.main import main
from cablesag.kinematics.forward import platform_stiffness
from cablesag.robot import Robot
from cablesag.statics.distribution import distribute
from cablesag.workspace import compute_workspace, make_grid, validity_sweep, wrench_feasible

COGIRO = cablesag.load_robot("cogiro")
QUIET = {"nu_warn": np.inf, "eta_warn": np.inf}


def ring(m: int) -> Robot:
    """A suspended robot of m cables on a ring, for the QP and its m x m matrices."""
    t = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    return Robot(
        name=f"ring{m}",
        anchors=np.column_stack([7 * np.cos(t), 5 * np.sin(t), np.full(m, 5.0)]),
        attachments=np.column_stack([0.5 * np.cos(t), 0.5 * np.sin(t), np.full(m, 0.5)]),
        EA=287178.5,
        w=0.62784,
        tension_min=10.0,
        tension_max=5000.0,
        mass=91.0,
    )


def peak(call):
    call()  # the first call of a process loads the compiled kernels: code, not the request's
    tracemalloc.start()
    try:
        call()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def poses(rng, n):
    return np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(0.5, 2, n)])


@pytest.mark.parametrize(("robot", "method"), [(COGIRO, "polygon"), (ring(30), "qp")])
def test_pose_estimate_bounds_the_inverse_kinematics(rng, robot, method):
    com = poses(rng, 1000)
    measured = max(
        peak(
            lambda: cablesag.inverse_kinematics(
                robot, com=com, mass=300.0, method=method, model="all", **QUIET
            )
        ),
        peak(
            lambda: cablesag.inverse_kinematics(
                robot, com=com, mass=300.0, method=method, analysis="exact", **QUIET
            )
        ),
    )
    estimate = _sizes.pose_bytes(1000, robot.m)
    assert measured <= estimate <= 3 * measured, (measured, estimate)


def test_distribution_estimate_bounds_a_distribution_of_many_cables(rng):
    m, n = 60, 1000
    W = rng.normal(size=(n, 6, m))
    f = rng.normal(size=(n, 6))
    measured = peak(lambda: distribute(W, f, 0.0, 10.0, method="qp"))
    estimate = _sizes.distribution_bytes(n, m)
    assert measured <= estimate <= 3 * measured, (measured, estimate)


def test_forward_estimate_bounds_the_forward_statics(rng):
    com = poses(rng, 500)
    ik = cablesag.inverse_kinematics(
        COGIRO, com=com, mass=300.0, model="elastic-catenary", analysis="exact", **QUIET
    )
    measured = max(
        peak(lambda: cablesag.forward_statics(COGIRO, ik.L0, mass=300.0)),
        peak(lambda: cablesag.forward_statics(COGIRO, ik.L0, mass=300.0, warm_start=True)),
    )
    estimate = _sizes.forward_bytes(500, 8)
    assert measured <= estimate <= 3 * measured, (measured, estimate)


def test_sweep_estimate_bounds_a_workspace(rng):
    grid = make_grid(COGIRO.bounds, 0.25)
    measured = peak(lambda: compute_workspace(COGIRO, grid, mass=300.0, nu_min=0.02))
    assert measured <= _sizes.sweep_bytes(grid.size, 3, True) <= 3 * measured


def test_a_sweep_that_only_counts_holds_no_array_per_point(monkeypatch):
    grid = make_grid(COGIRO.bounds, 0.5)
    counts = compute_workspace(COGIRO, grid, mass=300.0, nu_min=0.02, margins=False)
    # a limit below the per-point results of the grid: the workspace is refused, the
    # validity sweep, which only counts, runs and counts the same points (this small sweep is
    # checked although it stays below the size that is never checked)
    from cablesag import _validation

    monkeypatch.setattr(_validation, "SMALL_REQUEST", 0)
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, str(_sizes.sweep_bytes(grid.size, 3, False) - 1))
    with pytest.raises(ValueError, match=r"a workspace sweep of 6,699 points"):
        compute_workspace(COGIRO, grid, mass=300.0, nu_min=0.02, margins=False)
    sweep = validity_sweep(COGIRO, grid, nu_min=[0.02], mass=[300.0])
    assert sweep.count_massless[0] == counts.count("massless")
    assert sweep.count_simplified[0] == counts.count("simplified")
    assert sweep.count_valid[0, 0] == counts.count("valid")


@pytest.fixture
def limit(monkeypatch):
    monkeypatch.setenv(MEMORY_LIMIT_VARIABLE, "200M")


HUGE = 10**6  # poses or points, given as broadcast views
REFUSED = {
    "tension distribution": lambda: cablesag.tension_distribution(
        COGIRO, com=np.broadcast_to([0.0, 0.0, 1.0], (HUGE, 3))
    ),
    "inverse kinematics": lambda: cablesag.inverse_kinematics(
        COGIRO, com=(0.0, 0.0, 1.0), euler=np.broadcast_to([0.0, 0.0, 0.0], (HUGE, 3))
    ),
    "forward statics": lambda: cablesag.forward_statics(
        COGIRO, np.broadcast_to(np.full(8, 10.0), (HUGE, 8))
    ),
    "platform stiffness": lambda: platform_stiffness(
        COGIRO, np.broadcast_to([0.0, 0.0, 1.0], (HUGE, 3)), (0, 0, 0), np.full(8, 10.0)
    ),
    "distribute": lambda: distribute(
        np.broadcast_to(np.eye(6, 8), (HUGE, 6, 8)), np.zeros(6), 0.0, 1.0, method="qp"
    ),
    "wrench feasible": lambda: wrench_feasible(
        COGIRO, np.broadcast_to([0.0, 0.0, 1.0], (10 * HUGE, 3))
    ),
    "workspace": lambda: compute_workspace(COGIRO, make_grid(COGIRO.bounds, 0.02)),
    "grid axes": lambda: make_grid(COGIRO.bounds, 1e-9),
    "grid points": lambda: make_grid(COGIRO.bounds, 0.01).points,
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_requests_that_cannot_fit_are_refused_before_any_work(limit, case):
    tracemalloc.start()
    try:
        with pytest.raises(
            ValueError, match=r"would need about .* of memory, more than the CABLESAG_MEMORY_LIMIT"
        ) as info:
            REFUSED[case]()
        assert tracemalloc.get_traced_memory()[1] < 64 * 1024**2  # refused, not attempted
    finally:
        tracemalloc.stop()
    assert "(200 MiB)" in str(info.value)


def test_the_advice_of_a_refusal_fits(limit):
    with pytest.raises(
        ValueError, match=r"split it into batches of at most ([\d,]+) poses"
    ) as info:
        cablesag.inverse_kinematics(COGIRO, com=np.broadcast_to([0.0, 0.0, 1.0], (HUGE, 3)))
    most = int(str(info.value).rsplit("at most ", 1)[1].split()[0].replace(",", ""))
    assert 1000 < most < HUGE / 10
    assert _sizes.pose_bytes(most, 8) <= 200 * 1024**2 < _sizes.pose_bytes(most + 1, 8)


def test_workspace_command_refuses_a_grid_too_fine_in_one_line(capsys, tmp_path):
    out = tmp_path / "ws"
    code = main(["workspace", "--step", "1e-5", "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("cablesag: error: a workspace sweep of 700,002,600,002,900,001 points")
    assert "use a coarser step" in err
    assert not out.exists()


def test_a_robot_file_with_too_many_cables_is_refused_by_the_commands(capsys, tmp_path):
    from cablesag.robot import builtin_robots
    from cablesag.robot.description import MAX_CABLES

    head, _, rest = builtin_robots()["cogiro"].read_text().partition("[[cables]]")
    cable = "[[cables]]" + rest.split("[[cables]]")[0].replace('name = "cable 1"\n', "")
    path = tmp_path / "many.toml"
    path.write_text(head + cable * (10 * MAX_CABLES))
    assert main(["ik", "--robot", str(path), "--com", "0", "0", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"more than MAX_CABLES = {MAX_CABLES}" in err
