"""Damaged files and failed writes: a damaged checkpoint is skipped for the newest that
verifies, one of another scene is refused, a full disk or an I/O error stops the run
with the file and errno named, within a bounded time, keeping the last good checkpoint."""

from __future__ import annotations

import errno
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest
from _faults import SCENES, assert_same_arrays, dem_env, short_scene, snapshot_arrays

from dem.errors import DamagedFileError, InputError, OutputWriteError
from dem.io import CsvRecorder, read_csv, read_snapshot
from dem.io.runner import run_scene
from dem.io.scene import load_scene
from dem.io.snapshot import checkpoint_files

pytestmark = pytest.mark.faults

STEPS, EVERY = 1500, 300


def damage(path, how: str) -> None:
    data = bytearray(path.read_bytes())
    if how == "truncated":
        path.write_bytes(bytes(data[: len(data) // 2]))
    elif how == "zeroed":
        path.write_bytes(bytes(len(data)))
    elif how == "random":
        path.write_bytes(np.random.default_rng(7).bytes(len(data)))
    elif how == "empty":
        path.write_bytes(b"")
    else:  # one byte of an array changed: the zip stays readable, the checksum does not
        arrays, _ = read_snapshot(path)
        pos = arrays["sim/state/pos"]
        needle = pos.tobytes()[:16]
        k = bytes(data).find(needle)
        assert k > 0, "stored arrays are uncompressed"
        data[k + 3] ^= 0x10
        path.write_bytes(bytes(data))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    run_scene(load_scene(short_scene("sphere_drop", STEPS, EVERY)), out)
    return out


def stopped_run(out, at: int) -> None:
    """The sphere drop stopped at step ``at`` (checkpoints every EVERY steps)."""
    run_scene(load_scene(short_scene("sphere_drop", at, EVERY)), out)
    (out / "final.npz").unlink()


@pytest.mark.parametrize("how", ["truncated", "zeroed", "random", "empty", "flipped"])
def test_damaged_snapshot_is_named(tmp_path, reference, how):
    path = tmp_path / "s.npz"
    shutil.copy(reference / "final.npz", path)
    damage(path, how)
    with pytest.raises(DamagedFileError, match=r"s\.npz is damaged"):
        read_snapshot(path)


@pytest.mark.parametrize("how", ["truncated", "zeroed", "random", "flipped"])
def test_damaged_newest_checkpoint_is_skipped(tmp_path, reference, how):
    out = tmp_path / "run"
    stopped_run(out, 1200)
    newest = checkpoint_files(out / "checkpoints")[-1][1]
    assert newest.name == "checkpoint_0000001200.npz"
    damage(newest, how)
    said = []
    res = run_scene(load_scene(short_scene("sphere_drop", STEPS, EVERY)), out, resume=True,
                    report=said.append)
    assert res.resumed_from == 900
    assert len(said) == 1 and "skipped checkpoint checkpoint_0000001200.npz" in said[0]
    assert "damaged" in said[0] and (out / "checkpoints" / (newest.name + ".damaged")).exists()
    assert_same_arrays(snapshot_arrays(reference / "final.npz"),
                       snapshot_arrays(out / "final.npz"))
    assert (reference / "series.csv").read_bytes() == (out / "series.csv").read_bytes()


def test_no_checkpoint_verifies(tmp_path):
    out = tmp_path / "run"
    stopped_run(out, 700)
    for _, p in checkpoint_files(out / "checkpoints"):
        damage(p, "zeroed")
    with pytest.raises(DamagedFileError, match="no checkpoint in .* verifies"):
        run_scene(load_scene(short_scene("sphere_drop", STEPS, EVERY)), out, resume=True,
                  report=lambda line: None)
    with pytest.raises(DamagedFileError, match="no checkpoint in .* verifies"):  # again
        run_scene(load_scene(short_scene("sphere_drop", STEPS, EVERY)), out, resume=True)
    assert (out / "series.csv").stat().st_size > 0, "what the run recorded stays"


def test_checkpoint_of_another_scene_is_refused(tmp_path):
    beam = tmp_path / "beam"
    run_scene(load_scene(short_scene("beam_fracture", 600, 300)), beam)
    out = tmp_path / "drop"
    stopped_run(out, 700)
    for _, p in checkpoint_files(out / "checkpoints"):
        p.unlink()
    shutil.copy(checkpoint_files(beam / "checkpoints")[-1][1], out / "checkpoints")
    with pytest.raises(InputError, match="snapshot of another scene: it holds 41 particles, "
                                         "this simulation 13"):
        run_scene(load_scene(short_scene("sphere_drop", STEPS, EVERY)), out, resume=True)


def test_checkpoint_of_an_edited_scene_is_refused(tmp_path):
    out = tmp_path / "drop"
    stopped_run(out, 700)
    doc = short_scene("sphere_drop", STEPS, EVERY)
    doc["simulation"]["damping"] = 0.1  # same particles and laws, another scene
    with pytest.raises(InputError, match="checkpoint of another scene file"):
        run_scene(load_scene(doc), out, resume=True)
    longer = short_scene("sphere_drop", STEPS + 300, EVERY)  # [run] may change
    assert run_scene(load_scene(longer), out, resume=True).resumed_from == 700


def full_disk(real, after: int):
    """``real``, failing with ENOSPC from its ``after``-th call on (a method too)."""
    calls = []

    def writer(*args, **kw):
        calls.append(1)
        if len(calls) >= after:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(*args, **kw)

    return writer


def test_injected_csv_write_fault_keeps_the_last_checkpoint(tmp_path, reference, monkeypatch):
    doc = short_scene("sphere_drop", STEPS, EVERY, rerun_every=100)
    out = tmp_path / "run"
    monkeypatch.setattr(CsvRecorder, "record", full_disk(CsvRecorder.record, after=16))
    t0 = time.monotonic()
    with pytest.raises(OutputWriteError, match=r"series\.csv failed: \[Errno 28\]") as err:
        run_scene(load_scene(doc), out)
    assert time.monotonic() - t0 < 60
    assert err.value.errno == errno.ENOSPC and err.value.path.endswith("series.csv")
    assert read_csv(out / "series.csv")["step"][-1] == 700  # the row of step 750 failed
    kept = checkpoint_files(out / "checkpoints")
    assert [s for s, _ in kept] == [300, 600, 750]  # 750: the state as the write failed
    read_snapshot(kept[-1][1])  # verifies
    from rerun.chunk import RrdReader

    assert RrdReader(out / "recording.rrd").recordings(), "the rerun file was closed whole"
    monkeypatch.undo()
    res = run_scene(load_scene(doc), out, resume=True)
    assert res.resumed_from == 750
    assert_same_arrays(snapshot_arrays(reference / "final.npz"),
                       snapshot_arrays(out / "final.npz"))
    assert (reference / "series.csv").read_bytes() == (out / "series.csv").read_bytes()


def test_injected_checkpoint_write_fault_leaves_no_partial_file(tmp_path, monkeypatch):
    out = tmp_path / "run"
    monkeypatch.setattr(np, "savez", full_disk(np.savez, after=3))
    with pytest.raises(OutputWriteError, match=r"checkpoint_0000000900\.npz failed: "
                                               r"\[Errno 28\]"):
        run_scene(load_scene(short_scene("sphere_drop", STEPS, EVERY)), out)
    names = sorted(p.name for p in (out / "checkpoints").iterdir())
    assert names == ["checkpoint_0000000300.npz", "checkpoint_0000000600.npz"]
    read_snapshot(out / "checkpoints" / names[-1])


@pytest.mark.slow
def test_full_disk_stops_dem_run_within_a_bounded_time(tmp_path):
    """The cantilever scene on a 64 KiB tmpfs: before, the rerun recorder's final flush
    hung in 3 of 5 tries. Now: exit code 4, one line naming the file and errno 28."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("mounting a tmpfs is not permitted here (needs root)")
    try:
        for k in range(3):
            out = disk / f"c{k}"
            t0 = time.monotonic()
            run = subprocess.run([sys.executable, "-m", "dem.cli", "run",
                                  str(SCENES / "cantilever.toml"), "--out", str(out),
                                  "--quiet"], env=dem_env(), capture_output=True, text=True,
                                 timeout=120)
            assert time.monotonic() - t0 < 100
            assert run.returncode == 4, run.stderr
            last = [ln for ln in run.stderr.splitlines() if ln.startswith("dem run:")]
            assert len(last) == 1 and "[Errno 28] No space left on device" in last[0], last
            assert "Traceback" not in run.stderr
            shutil.rmtree(out)
    finally:
        subprocess.run(["umount", str(disk)], check=True)
