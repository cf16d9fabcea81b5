"""Bonded pairs are left out of the contact loop and released one by one as they break.

The engine keeps the list of candidate pairs no intact bond joins; a breaking bond
releases its pair by a binary search. Both must give exactly what the full rebuild of
the exclusion from every intact bond gives, and the scatter of the few touching
contacts must equal the CSR gather.
"""

from __future__ import annotations

import numpy as np

import dem
from dem.bonding import create_bonds
from dem.contacts import HertzMindlin, TimoshenkoBond
from dem.contacts.contact_engine import _scatter_touching
from dem.gather import gather

R = 0.002


def _shaken_block(seed=3):
    """A 7 x 7 x 7 block of touching spheres, bonded at eta 1.2 with weak, scattered
    tensile strengths, given random velocities so that bonds break over many steps."""
    g = np.arange(7) * 2 * R * 0.999
    pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    pos = pos + 0.02 * R * rng.standard_normal(pos.shape)
    st = dem.ParticleState(pos, radius=R * (1 + 0.05 * rng.random(len(pos))), density=2700)
    st.vel[:] = 0.3 * rng.standard_normal(st.vel.shape)
    sim = dem.Simulation(st, dt=2e-8)
    sim.add_contact_law(HertzMindlin(E=40e9, nu=0.25, restitution=0.5, friction=0.5))
    law = create_bonds(sim, TimoshenkoBond(E=35e9, nu=0.2, strength=(1e9, 3e6, 1e9),
                                           cov=(0, 0.5, 0), seed=seed), 1.2)
    return sim, law


def _full_exclusion(eng, n):
    eng._update_exclusion(n)
    return eng.active.copy()


def test_release_by_search_equals_full_rebuild():
    a_sim, a_law = _shaken_block()
    b_sim, b_law = _shaken_block()
    b_eng = b_sim.contact_laws[0].engine()
    b_eng.bonds_broken = lambda law=None, bonds=None, n=0: setattr(
        b_eng, "_exclusion_dirty", True)  # always the full rebuild
    steps_with_breaks = 0
    for _ in range(60):
        before = int(a_law.intact.sum())
        a_sim.run(25)
        b_sim.run(25)
        steps_with_breaks += int(a_law.intact.sum()) < before
    broken = a_law.n_bonds - int(a_law.intact.sum())
    assert broken >= 20 and steps_with_breaks >= 10  # released over many steps
    np.testing.assert_array_equal(a_law.intact, b_law.intact)
    np.testing.assert_array_equal(a_sim.state.pos, b_sim.state.pos)  # bit for bit
    np.testing.assert_array_equal(a_sim.state.force, b_sim.state.force)
    eng = a_sim.contact_laws[0].engine()
    kept = eng.active.copy()
    assert 0 < kept.size < eng.ci.size
    np.testing.assert_array_equal(kept, _full_exclusion(eng, a_sim.state.n))


def test_scatter_of_touching_contacts_equals_csr_gather():
    sim, law = _shaken_block()
    sim.run(800)
    eng = sim.contact_laws[0].engine()
    touching = int(np.count_nonzero(eng.overlap > 0))
    assert touching > 0
    n = sim.state.n
    f1, m1 = np.zeros((n, 3)), np.zeros((n, 3))
    f2, m2 = np.zeros((n, 3)), np.zeros((n, 3))
    _scatter_touching(eng.active, eng.ci, eng.cj, eng.overlap, eng.wp, eng.woverlap, eng.out,
                      eng.ci.size, f1, m1)
    gather(eng.ptr, eng.ent, eng.out, f2, m2, False)
    scale = np.abs(f2).max()
    assert scale > 0
    np.testing.assert_allclose(f1, f2, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(m1, m2, rtol=0, atol=1e-12 * np.abs(m2).max())


def test_two_bond_laws_fall_back_to_the_full_rebuild():
    sim, law = _shaken_block()
    extra = sim.add_bonds([0], [1], TimoshenkoBond(E=35e9, nu=0.2))
    sim.run(50)
    eng = sim.contact_laws[0].engine()
    assert len(eng.bond_laws) == 2
    eng.bonds_broken(law, np.array([0]), sim.state.n)
    assert eng._exclusion_dirty  # not a binary search: the pair may be held by the other law
    assert extra.intact[0]
