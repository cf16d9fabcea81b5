"""Engine bond laws survive a snapshot: a breaking parallel-bond structure (built-in, and
the user-written one of examples/user_parallel_bond.py) resumed from a snapshot continues
bit for bit like the run that never stopped, through load_snapshot into the same build and
through load_simulation from the file alone."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.contacts import ParallelBond
from dem.io import load_simulation, load_snapshot, save_snapshot

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "user_parallel_bond.py"
KN, KS, R = 2.0e13, 8.0e12, 0.05


def _user_law_class():
    spec = importlib.util.spec_from_file_location("user_parallel_bond_snap", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.MyParallelBond


def build(make_law):
    """A 9-sphere cantilever whose root bonds break under a growing tip load."""
    from dem.structures import line

    s = line(9, length=0.8)
    sim = dem.Simulation(dem.ParticleState(s.positions, radius=0.05, density=7850.0),
                         damping=0.05, dt=2e-6)
    sim.add_bonds(*s.bonds["line"], make_law())
    sim.fix(0, "all")
    sim.add_load(8, force=(0.0, 4e4, 0.0), ramp_time=4e-3)
    return sim


def state_arrays(sim) -> dict:
    st, law = sim.state, sim.bond_laws[0]
    return {"pos": st.pos, "vel": st.vel, "omega": st.omega, "quat": st.quat,
            "force": st.force, "torque": st.torque, "hist": law.hist, "intact": law.intact,
            "mode": law.mode, "break_step": law.break_step, "out": law.out,
            "utilisation": law.utilisation}


@pytest.mark.parametrize("which", ["built-in", "user"])
def test_breaking_parallel_bond_resumes_bit_identically(which, tmp_path):
    cls = ParallelBond if which == "built-in" else _user_law_class()

    def make():
        if which == "built-in":
            return cls(KN, KS, radius=R, tensile_strength=2e6, shear_strength=2e6)
        return cls(KN, KS, R, tensile_strength=2e6, shear_strength=2e6)

    ref = build(make)
    ref.run(1500)
    snap = save_snapshot(ref, tmp_path / "mid.npz")
    ref.run(2500)
    assert 0 < np.count_nonzero(~ref.bond_laws[0].intact) < 8  # it broke after the cut
    resumed = build(make)
    load_snapshot(resumed, snap)
    assert resumed.step_count == 1500
    resumed.run(2500)
    a, b = state_arrays(ref), state_arrays(resumed)
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert np.array_equal(ref.breakage.arrays()["step"], resumed.breakage.arrays()["step"])
    if which == "built-in":
        alone = load_simulation(snap)
        alone.run(2500)
        c = state_arrays(alone)
        for k in a:
            assert np.array_equal(a[k], c[k]), k
