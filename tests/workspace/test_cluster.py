"""The same sweep on a real Dask cluster: two worker processes on this machine."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from cablesag.workspace import cluster, compute_workspace, make_grid, wrench_feasible

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0"
        ) as lc,
        distributed.Client(lc) as c,
    ):
        yield c


def test_dask_grid_sweep_equals_the_in_process_one(cogiro, client):
    grid = make_grid(cogiro.bounds, 0.4)
    kwargs = dict(mass=300.0, nu_min=0.02, euler=[[0, 0, 0], [0.05, 0, 0]])
    local = compute_workspace(cogiro, grid, **kwargs)
    remote = compute_workspace(cogiro, grid, scheduler=client, **kwargs)
    assert grid.size > 2 * 4096  # several tasks
    for region in local.masks:
        np.testing.assert_array_equal(remote.masks[region], local.masks[region])
        np.testing.assert_array_equal(remote.margins[region], local.margins[region])
    assert 0 < local.count("valid") < local.count("simplified") < grid.size


def test_dask_points_sweep_equals_the_in_process_one(cogiro, client, rng):
    com = rng.uniform([-7, -5, 0], [7, 5, 5], (30_000, 3))
    for analysis in ("massless", "simplified"):
        local = wrench_feasible(cogiro, com, mass=500.0, analysis=analysis)
        remote = wrench_feasible(cogiro, com, mass=500.0, analysis=analysis, scheduler=client)
        np.testing.assert_array_equal(remote, local)
        assert local.any() and not local.all()


def test_scheduler_address_is_used_and_a_bad_one_is_reported(cogiro, client):
    com = np.array([[0.0, 0.0, 1.0], [6.5, 0.0, 4.8]])
    got = wrench_feasible(cogiro, com, mass=200.0, scheduler=client.scheduler.address)
    np.testing.assert_array_equal(got, [True, False])
    with pytest.raises(ValueError, match="scheduler must be a Dask scheduler address"):
        wrench_feasible(cogiro, com, scheduler="")


def test_missing_dask_gives_an_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ImportError, match=r"pip install 'cablesag\[dask\]'"):
        with cluster.client_for("local"):
            pass
