"""Sweep engine: case builders, failures kept as rows, process pool and Dask cluster."""

import csv
import sys
from pathlib import Path

import pytest

from dem.sweep import grid, one_at_a_time, run_sweep

sys.path.insert(0, str(Path(__file__).parent))
from _sweep_funcs import numba_threads, square  # noqa: E402


def test_case_builders():
    assert grid(a=[1, 2], b=[3]) == [{"a": 1, "b": 3}, {"a": 2, "b": 3}]
    assert one_at_a_time({"a": 1, "b": 2}, a=[1, 5], b=[7]) == [
        {"a": 1, "b": 2}, {"a": 5, "b": 2}, {"a": 1, "b": 7}]


def test_in_process_failure_is_a_row(tmp_path):
    rows = run_sweep(square, grid(x=[1.0, 2.0, 3.0], fail_at=[2.0]), processes=1,
                     out=tmp_path / "t.csv")
    assert [r["status"] for r in rows][::2] == ["ok", "ok"]
    assert rows[1]["status"].startswith("ValueError") and "y" not in rows[1]
    assert rows[2]["y"] == 9.0
    with open(tmp_path / "t.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 3


def test_process_pool_keeps_order_and_survivors():
    rows = run_sweep(square, grid(x=[1.0, 2.0, 3.0, 4.0], fail_at=[3.0]), processes=2)
    assert [r["x"] for r in rows] == [1.0, 2.0, 3.0, 4.0]
    assert [r.get("y") for r in rows] == [1.0, 4.0, None, 16.0]


def test_dask_local_cluster():
    distributed = pytest.importorskip("distributed", reason="optional group dem[dist]")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        rows = run_sweep(square, grid(x=[1.0, 2.0, 3.0], fail_at=[2.0]),
                         scheduler=cluster.scheduler_address)
    assert [r.get("y") for r in rows] == [1.0, None, 9.0]
    assert rows[1]["status"].startswith("ValueError")


@pytest.mark.parametrize("engine", ["pool", "dask"])
def test_each_case_runs_on_threads_per_run(engine):
    """numba's thread count belongs to the thread that runs a case (a Dask worker runs
    its tasks in threads of its own): both engines set it there."""
    want = 1  # the default is every core: on two or more, a case that missed it shows
    cases = grid(x=[1.0, 2.0])
    if engine == "pool":
        rows = run_sweep(numba_threads, cases, processes=2, threads_per_run=want)
    else:
        distributed = pytest.importorskip("distributed", reason="optional group dem[dist]")
        with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                      dashboard_address=None) as cluster:
            rows = run_sweep(numba_threads, cases, scheduler=cluster.scheduler_address,
                             threads_per_run=want)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert [r["threads"] for r in rows] == [want, want]
