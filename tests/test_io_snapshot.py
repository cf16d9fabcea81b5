"""Snapshots load back into a simulation and the run continues bit-identically."""

from __future__ import annotations

import numpy as np
import pytest
from _io_scenes import assert_identical, cantilever, state_arrays

from dem.errors import InputError
from dem.io import (
    CheckpointRecorder,
    latest_checkpoint,
    load_simulation,
    load_snapshot,
    read_snapshot,
    resume_from_checkpoint,
    save_snapshot,
)


@pytest.mark.parametrize("suffix", ["npz", "h5"])
@pytest.mark.parametrize("formulation", ["corotational", "incremental"])
def test_reload_and_continue_identically(tmp_path, suffix, formulation):
    ref = cantilever(formulation=formulation)
    ref.run(2500)
    path = save_snapshot(ref, tmp_path / f"snap.{suffix}")
    ref.run(2500)
    assert (~ref.bond_intact).any(), "the test scene should break bonds after the snapshot"

    again = cantilever(formulation=formulation)  # built the same way, state from the file
    load_snapshot(again, path)
    assert again.step_count == 2500
    again.run(2500)
    assert_identical(state_arrays(ref), state_arrays(again))

    alone = load_simulation(path)  # no script: everything from the file
    alone.run(2500)
    assert_identical(state_arrays(ref), state_arrays(alone))
    assert alone.dt == ref.dt and alone.damping == ref.damping


def test_snapshot_holds_every_array(tmp_path):
    sim = cantilever()
    sim.run(100)
    arrays, meta = read_snapshot(save_snapshot(sim, tmp_path / "s.npz"))
    assert meta["step"] == 100 and meta["time"] == sim.time
    assert meta["skipped"] == []
    for name in ("pos", "vel", "omega", "quat", "radius", "density", "mass", "inertia",
                 "material", "fixed", "prescribed", "pos0", "quat0"):
        np.testing.assert_array_equal(arrays[f"sim/state/{name}"], getattr(sim.state, name))
    law = sim.bond_laws[0]
    for name in ("i", "j", "intact", "mode", "L0", "rb", "k", "strength", "qframe", "qea",
                 "qeb", "floc", "fresh", "out", "break_step", "break_time"):
        np.testing.assert_array_equal(arrays[f"sim/bond_laws/0/{name}"], getattr(law, name))


def test_checkpoints_keep_the_newest(tmp_path):
    sim = cantilever(breakable=False)
    ck = sim.add_recorder(CheckpointRecorder(tmp_path, every=300, keep=2))
    sim.run(1000)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["checkpoint_0000000600.npz", "checkpoint_0000000900.npz"]
    assert ck.frames == 3
    fresh = cantilever(breakable=False)
    assert resume_from_checkpoint(fresh, tmp_path) == 900
    assert fresh.step_count == 900
    assert latest_checkpoint(tmp_path / "none") is None


def test_bad_snapshot_paths(tmp_path):
    sim = cantilever()
    with pytest.raises(InputError, match="must end in .npz, .h5 or .hdf5"):
        save_snapshot(sim, tmp_path / "s.txt")
    with pytest.raises(InputError, match="does not exist"):
        read_snapshot(tmp_path / "missing.npz")
