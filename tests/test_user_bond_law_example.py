"""The parallel bond written outside the package (examples/user_parallel_bond.py) runs
through the same engine as the built-in one and gives its answer to 1e-12, fused loop,
static solve, energy-free capabilities and registry included."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.registry import lookup

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "user_parallel_bond.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("user_parallel_bond", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_user_law_equals_the_built_in_parallel_bond(example):
    kn, ks, R = 2.0e13, 8.0e12, 0.05
    sims = [example.cantilever(example.MyParallelBond(kn, ks, R)),
            example.cantilever(dem.contacts.ParallelBond(kn, ks, radius=R))]
    for sim in sims:
        sim.run(3000)
    a, b = (s.state for s in sims)
    scale = np.abs(b.pos - b.pos0).max()
    assert scale > 0
    assert np.abs(a.pos - b.pos).max() <= 1e-12 * scale
    s_user = sims[0].bond_laws[0].stresses()
    s_ref = sims[1].bond_laws[0].stresses()
    assert np.allclose(s_user, s_ref, rtol=1e-12, atol=1e-12 * np.abs(s_ref).max())
    static = [s.solve_static().displacement for s in sims]
    assert np.allclose(static[0], static[1], rtol=1e-9, atol=0)


def test_user_law_is_registered_and_runs_fused(example):
    assert lookup("bond", "my_parallel_bond") is example.MyParallelBond
    sim = example.cantilever(example.MyParallelBond(2.0e13, 8.0e12, 0.05))
    loop, args = sim.bond_laws[0].fused()
    assert loop.py_func.__name__.startswith("fused_loop")
    breakable = example.cantilever(example.MyParallelBond(2.0e13, 8.0e12, 0.05,
                                                          tensile_strength=1e6))
    assert breakable.bond_laws[0].can_break and breakable.bond_laws[0].fused() is None
