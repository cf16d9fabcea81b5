"""A batch of figures drawn over forked workers (:mod:`dem.io.figure_batch`): the same
files as drawn one by one, and nothing lost when a worker fails, dies or hangs."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from dem.errors import InputError
from dem.io import figure_batch
from dem.io.figure_batch import draw_figures
from dem.io.figures import pyplot, save_figure

pytestmark = pytest.mark.skipif(not figure_batch.can_fork(),
                                reason="figures draw in forked workers on Linux with Agg")


def _curve(path, k):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(3, 2))
    x = np.linspace(0, 1, 50)
    ax.plot(x, np.sin((k + 1) * x), label=f"curve {k}")
    ax.set_xlabel("x (m)")
    ax.legend()
    return save_figure(fig, path)


def _jobs(folder, n=5):
    return {f"c{k}": (folder / f"c{k}.png", lambda k=k: _curve(folder / f"c{k}.png", k))
            for k in range(n)}


def test_forked_batch_writes_the_files_drawn_one_by_one(tmp_path):
    (tmp_path / "one").mkdir()
    (tmp_path / "batch").mkdir()
    serial = draw_figures(_jobs(tmp_path / "one"), workers=1)
    batch = draw_figures(_jobs(tmp_path / "batch"), workers=3)
    assert list(batch) == [f"c{k}" for k in range(5)]  # in the order of the jobs
    for name, path in serial.items():
        assert path.read_bytes() == batch[name].read_bytes()  # same bytes, whoever drew


def test_workers_draw_in_other_processes(tmp_path):
    me = os.getpid()
    drawn_by = tmp_path / "pids"
    drawn_by.mkdir()

    def note(k):
        (drawn_by / f"{k}_{os.getpid()}").touch()

    jobs = {f"j{k}": (tmp_path / f"j{k}", lambda k=k: note(k)) for k in range(4)}
    draw_figures(jobs, workers=2)
    pids = {int(p.name.split("_")[1]) for p in drawn_by.iterdir()}
    assert len(list(drawn_by.iterdir())) == 4
    assert me in pids and len(pids) == 2  # the parent drew its share, one worker the rest


@pytest.mark.parametrize("how", ["raises", "killed"])
def test_a_failing_worker_has_its_figures_drawn_by_the_parent(tmp_path, how):
    import signal

    me = os.getpid()

    def only_in_parent(path):
        if os.getpid() != me:  # the worker fails: an error, or killed by a signal
            if how == "raises":
                raise RuntimeError("worker failure")
            os.kill(os.getpid(), signal.SIGKILL)
        path.write_text("drawn")

    jobs = {f"j{k}": (tmp_path / f"j{k}", lambda k=k: only_in_parent(tmp_path / f"j{k}"))
            for k in range(4)}
    paths = draw_figures(jobs, workers=2)
    assert all(p.read_text() == "drawn" for p in paths.values())


def test_an_error_everywhere_is_raised_in_the_parent(tmp_path):
    def broken():
        raise ValueError("no such column")

    jobs = {"a": (tmp_path / "a", lambda: None), "b": (tmp_path / "b", broken)}
    with pytest.raises(ValueError, match="no such column"):
        draw_figures(jobs, workers=2)


def test_a_hanging_worker_is_killed_and_its_figures_drawn_here(tmp_path):
    me = os.getpid()

    def hangs_in_worker(path):
        if os.getpid() != me:
            time.sleep(60)
        path.write_text("drawn")

    jobs = {f"j{k}": (tmp_path / f"j{k}", lambda k=k: hangs_in_worker(tmp_path / f"j{k}"))
            for k in range(2)}
    t0 = time.perf_counter()
    paths = draw_figures(jobs, workers=2, timeout=1.0)
    assert time.perf_counter() - t0 < 10
    assert all(p.read_text() == "drawn" for p in paths.values())


def test_one_worker_forks_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(figure_batch.os, "fork", lambda: pytest.fail("forked"))
    paths = draw_figures(_jobs(tmp_path, 2), workers=1)
    assert all(p.exists() for p in paths.values())


def test_bad_arguments_name_the_parameter(tmp_path):
    with pytest.raises(InputError, match="workers"):
        draw_figures(_jobs(tmp_path, 1), workers=0)
    with pytest.raises(InputError, match="timeout"):
        draw_figures(_jobs(tmp_path, 1), timeout=-1.0)


def test_no_jobs_draw_nothing():
    assert draw_figures({}) == {}


def test_an_error_in_this_process_leaves_no_worker_behind(tmp_path):
    me = os.getpid()
    pids = tmp_path / "pids"
    pids.mkdir()

    def slow_worker_failing_parent(k):
        if os.getpid() != me:
            (pids / str(os.getpid())).touch()
            time.sleep(60)
        t0 = time.monotonic()  # the worker is drawing (asleep) when this share fails
        while not any(pids.iterdir()) and time.monotonic() - t0 < 10:
            time.sleep(0.01)
        raise ValueError("parent's share failed")

    jobs = {f"j{k}": (tmp_path / f"j{k}", lambda k=k: slow_worker_failing_parent(k))
            for k in range(2)}
    with pytest.raises(ValueError, match="parent's share"):
        draw_figures(jobs, workers=2, timeout=60.0)
    workers = list(pids.iterdir())
    assert len(workers) == 1
    with pytest.raises(ProcessLookupError):  # the worker was killed and reaped
        os.kill(int(workers[0].name), 0)
