"""Broad phases against brute force, Verlet-skin logic, and history across rebuilds."""

from __future__ import annotations

import numpy as np
import pytest

import dem
from dem.contacts import HertzMindlin
from dem.contacts.detection import (
    CellListDetector,
    KDTreeDetector,
    brute_force_pairs,
    make_detector,
)


def _random_config(rng):
    n = int(rng.integers(2, 160))
    kind = rng.integers(4)
    r = rng.uniform(0.2, 1.0, n) * (rng.uniform(1.0, 5.0, n) if rng.random() < 0.5 else 1.0)
    span = rng.uniform(2.0, 30.0)
    pos = rng.uniform(-span, span, (n, 3))
    if kind == 1:  # flat slab: one cell thick
        pos[:, 2] *= 0.01
    elif kind == 2:  # clustered
        pos *= rng.uniform(0.01, 0.2)
    elif kind == 3:  # on a lattice: exactly on cell boundaries and at touching distance
        pos = np.round(pos / 2.0) * 2.0 * rng.uniform(0.5, 1.0)
    return pos + rng.normal(0, 1e3, 3), r, float(rng.uniform(0.0, 1.0))


def test_detectors_equal_brute_force_over_thousands_of_configurations():
    rng = np.random.default_rng(1234)
    cell, kd = CellListDetector(), KDTreeDetector()
    total = 0
    for _ in range(3000):
        pos, r, skin = _random_config(rng)
        ref = brute_force_pairs(pos, r, skin)
        a = cell.build(pos, r, skin)
        b = kd.build(pos, r, skin)
        assert np.array_equal(a, ref)
        assert np.array_equal(b, ref)
        total += ref.shape[0]
    assert total > 10000  # the sets were not trivially empty


def test_parallel_cell_list_matches_serial():
    rng = np.random.default_rng(5)
    pos = rng.uniform(0, 20, (3000, 3))
    r = rng.uniform(0.3, 0.9, 3000)
    a = CellListDetector(parallel_above=10**9).build(pos, r, 0.2)
    b = CellListDetector(parallel_above=1).build(pos, r, 0.2)
    assert np.array_equal(a, b)
    assert np.array_equal(a, brute_force_pairs(pos, r, 0.2))


@pytest.mark.parametrize("kind", ["cell", "kdtree"])
def test_verlet_list_stays_complete_while_particles_cross_cells(kind):
    """Move particles across cell boundaries; every touching pair must always be listed,
    and rebuilds happen only when some particle moved more than half the skin."""
    rng = np.random.default_rng(7)
    n = 300
    pos = rng.uniform(0, 12, (n, 3))
    r = rng.uniform(0.2, 0.6, n)
    vel = rng.normal(0, 1.0, (n, 3))
    det = make_detector(kind, skin=0.3)
    det.update(pos, r)
    builds, ref = 1, pos.copy()
    for _ in range(400):
        pos += 0.02 * vel
        moved = np.max(np.linalg.norm(pos - ref, axis=1))
        rebuilt = det.update(pos, r)
        assert rebuilt == (moved > 0.15)
        if rebuilt:
            builds += 1
            ref = pos.copy()
        touching = {tuple(p) for p in brute_force_pairs(pos, r, 0.0)}
        listed = {tuple(p) for p in det.pairs}
        assert touching <= listed
    assert det.n_builds == builds
    assert 10 < builds < 400  # the skin saved rebuilds


def test_engine_contacts_equal_brute_force_during_a_run():
    """A dense gas under HM: the touching pairs the law reports equal brute force every step."""
    rng = np.random.default_rng(3)
    n = 250
    pos = rng.uniform(0, 0.06, (n, 3))
    r = rng.uniform(0.002, 0.005, n)
    st = dem.ParticleState(pos, radius=r, density=2500.0, vel=rng.normal(0, 0.5, (n, 3)))
    hm = HertzMindlin(E=1e7, nu=0.3, restitution=0.9, friction=0.3, skin=5e-4)
    sim = dem.Simulation(st, dt=2e-6)
    sim.add_contact_law(hm)
    seen = 0
    for _ in range(300):
        sim.step()
        i, j, ov, _ = hm.contacts()
        # contacts were computed on the positions before this step's integration
        got = set(zip(i.tolist(), j.tolist()))
        prev = st.pos - sim.dt * st.vel
        want = {tuple(p) for p in brute_force_pairs(prev, r, 0.0)}
        assert got == want
        seen += len(got)
    assert seen > 1000
    assert 1 < hm.engine().n_rebuilds < 300


def test_contacts_equal_brute_force_within_one_run():
    """The same inside one long run, where the list is kept by the displacement bound
    (top speed times dt per step) and the particles are measured only when it passes
    half the skin: checked by a stage that runs after the contacts, every step."""
    rng = np.random.default_rng(4)
    n = 250
    r = rng.uniform(0.002, 0.005, n)
    st = dem.ParticleState(rng.uniform(0, 0.06, (n, 3)), radius=r, density=2500.0,
                           vel=rng.normal(0, 0.5, (n, 3)))
    hm = HertzMindlin(E=1e7, nu=0.3, restitution=0.9, friction=0.3, skin=5e-4)
    sim = dem.Simulation(st, dt=2e-6)
    sim.add_contact_law(hm)
    checks = []

    class Check(dem.pipeline.Stage):
        name = "check"

        def apply(self, sim):
            i, j, _, _ = hm.contacts()
            want = {tuple(p) for p in brute_force_pairs(st.pos, r, 0.0)}
            checks.append((set(zip(i.tolist(), j.tolist())) == want, len(want)))

    sim.add_stage(Check())
    sim.run(1)
    det = hm.engine().detector
    measured = []
    measure = det.displacement
    det.displacement = lambda pos: measured.append(1) or measure(pos)
    sim.run(400)
    assert len(checks) == 401 and all(ok for ok, _ in checks)
    assert sum(m for _, m in checks) > 1000
    rebuilds = hm.engine().n_rebuilds
    assert 1 < rebuilds < 400
    assert len(measured) < 400 - rebuilds  # most steps needed no measurement


def test_particle_moved_between_runs_is_found():
    """Moving a particle by hand between runs (no speed to bound it) still updates the list."""
    st = dem.ParticleState(np.array([[0.0, 0, 0], [0.1, 0.0, 0]]), radius=0.01,
                           density=2500.0)
    hm = HertzMindlin(E=1e7, nu=0.3, restitution=0.5, friction=0.5, skin=1e-3)
    sim = dem.Simulation(st, dt=1e-5)
    sim.add_contact_law(hm)
    sim.run(10)
    assert hm.contacts()[0].size == 0
    st.pos[1] = (0.0199, 0.0, 0.0)
    sim.run(1)
    i, j, ov, _ = hm.contacts()
    assert (i.tolist(), j.tolist()) == ([0], [1]) and ov[0] == pytest.approx(1e-4)


def _sliding_pair(skin, detector="cell"):
    st = dem.ParticleState(np.array([[0.0, 0, 0], [0.0199, 0.0, 0]]), radius=0.01,
                           density=2500.0, vel=np.array([[0.0, 0.05, 0], [0.0, -0.05, 0]]))
    st.fix(0, "all", velocity=(0, 0.05, 0, 0, 0, 0))
    st.fix(1, "x")
    hm = HertzMindlin(E=1e7, nu=0.3, restitution=0.5, friction=0.5, skin=skin,
                      detector=detector)
    sim = dem.Simulation(st, dt=1e-5)
    sim.add_contact_law(hm)
    sim.run(300)
    return st, hm


def test_history_survives_list_rebuilds():
    """Tiny skin (a rebuild nearly every step) and a large one (none) give the same run."""
    a, hma = _sliding_pair(1e-9)
    b, hmb = _sliding_pair(0.02)
    c, _ = _sliding_pair(1e-9, detector="kdtree")
    assert hma.engine().n_rebuilds > 100
    assert hmb.engine().n_rebuilds == 1
    assert np.abs(hma.engine().hist).max() > 0  # a tangential spring was loaded
    np.testing.assert_allclose(a.pos, b.pos, rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.omega, b.omega, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(c.pos, b.pos, rtol=0, atol=1e-15)


def test_bad_detector_and_skin():
    with pytest.raises(dem.InputError, match="detector"):
        make_detector("octree")
    with pytest.raises(dem.InputError, match="skin"):
        CellListDetector(skin=-1.0)
