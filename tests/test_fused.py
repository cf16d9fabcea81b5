"""The fused loop for small structures gives the stage loop's results bit for bit."""

import numpy as np
import pytest

import dem
from dem.verification import beams, portal


def _pair(make, fuse):
    sim = make()
    sim.fuse_small_structures = fuse
    return sim


def _same(a, b):
    for x, y in ((a.state.pos, b.state.pos), (a.state.vel, b.state.vel),
                 (a.state.omega, b.state.omega), (a.state.quat, b.state.quat),
                 (a.state.force, b.state.force), (a.bond_forces(), b.bond_forces())):
        assert x.tobytes() == y.tobytes()
    assert (a.step_count, a.time, a.max_speed) == (b.step_count, b.time, b.max_speed)


@pytest.mark.parametrize("formulation", ["corotational", "incremental"])
def test_static_run_is_identical(formulation):
    def make():
        return beams.cantilever(4, formulation, P=1e5, ramp_time=5e-4)[0]
    sims = [_pair(make, f) for f in (False, True)]
    taken = [s.run_until_static(1e-9) for s in sims]
    assert taken[0] == taken[1]
    _same(*sims)


def test_operations_run_on_schedule_and_gravity():
    seen = {False: [], True: []}

    def make():
        sim = portal.frame(1.0)[0]
        sim.gravity = np.array([0.0, 0.0, -9.81])
        sim._invalidate()
        return sim
    sims = []
    for fuse in (False, True):
        sim = _pair(make, fuse)
        sim.add_operation(lambda s, f=fuse: seen[f].append((s.step_count, s.state.pos.sum())),
                          every=7)
        sim.run(100)
        sim.run(33)
        sims.append(sim)
    assert seen[False] == seen[True] and len(seen[True]) == 133 // 7
    _same(*sims)
    assert "gravity" in sims[1].describe()


def test_instability_is_reported_at_the_same_step():
    steps = []
    for fuse in (False, True):
        sim = beams.cantilever(3, "corotational", P=1e5)[0]
        sim.fuse_small_structures = fuse
        sim.allow_unstable_dt = True
        sim.dt = 3.0 * sim.time_step_estimate().critical
        with pytest.raises(dem.InstabilityError):
            sim.run(100000)
        steps.append(sim.step_count)
    assert steps[0] == steps[1]
