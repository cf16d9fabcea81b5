"""The co-rotational bonds added straight onto the particles (``accumulate``) give the
loads of ``compute`` plus the gather, for any split into parts and any bond order.

Without rows of end loads, a part adds the loads on its own particles in place and defers
those on another part's particles; a wrong ownership test would add a load twice, lose
it or race, and a wrong run of end-A sums would drop a bond.
"""

from __future__ import annotations

import numpy as np
import pytest

import dem
from dem.bonding import bond_pairs
from dem.contacts import tbbm_kernels as T
from dem.contacts.bond_partition import bond_parts
from dem.energy import EnergyBalance
from dem.gather import build_csr, gather_serial
from dem.parallel import PARALLEL_BONDS
from dem.quaternion import rotvec_to_quat

R = 0.001


def _block(n=14, seed=0, flip=False, perturb=3e-3, strength=(np.inf, np.inf, np.inf)):
    """An ``n^3`` jittered cubic block, bonded to its 6-26 neighbours (about 8,500 bonds at
    ``n = 14``: a parallel size), deformed with random end rotations and displacements
    (some bonds large enough for the general path). ``flip`` swaps the ends of every
    other bond (end A the upper particle)."""
    rng = np.random.default_rng(seed)
    g = np.arange(n) * 2 * R
    pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    pos = pos + 0.02 * R * rng.standard_normal(pos.shape)
    i, j = bond_pairs(pos, np.full(len(pos), R), eta=1.5)
    if flip:
        i, j = i.copy(), j.copy()
        i[::2], j[::2] = j[::2].copy(), i[::2].copy()
    st = dem.ParticleState(pos, radius=R, density=2500)
    law = dem.TimoshenkoBond(E=30e9, nu=0.2, radius_multiplier=0.5, strength=strength,
                             cov=(0.3, 0.3, 0.3), seed=2)
    law.bind(st, i, j)
    st.pos += perturb * R * rng.standard_normal(st.pos.shape)
    rot = perturb * rng.standard_normal((st.n, 3))
    rot[rng.random(st.n) < 0.02] *= 100.0  # a few ends turned by 0.1-1 rad: general path
    st.quat[:] = rotvec_to_quat(rot)
    return st, law


def _by_gather(st, law):
    """Forces and torques from ``compute`` and the CSR gather (the reference path)."""
    force, torque = np.zeros_like(st.force), np.zeros_like(st.torque)
    nbroken = law.compute(st, 1e-8, 0, 0.0)
    ptr, ent = build_csr(law.i, law.j, st.n)
    gather_serial(ptr, ent, law.out, force, torque)
    return force, torque, nbroken


def _direct(st, law, nparts):
    """Forces and torques from the direct kernel over ``nparts`` parts."""
    plive, pstart, pbound, dstart = bond_parts(law.i, law.j, law.live, st.n, nparts)
    force, torque = np.zeros_like(st.force), np.zeros_like(st.torque)
    nflag, ndef = np.zeros(nparts, np.int64), np.zeros(nparts, np.int64)
    dpid, dbuf = np.zeros(dstart[-1], np.int64), np.zeros((dstart[-1], 6))
    nbroken = T.corot_add(pstart, pbound, plive, law.i, law.j, st.pos, st.quat, law.L0, law.k,
                           law.geom, law.strength, law.tau_factor, law.qea, law.qeb,
                           law.bowing, law.intact, law.mode, law.break_step, 0, law.floc,
                           law.out, law._flag, nflag, False, force, torque, dstart, ndef,
                           dpid, dbuf)
    return force, torque, nbroken, nflag, ndef, dstart


def _close(a, b):
    return np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))


@pytest.mark.parametrize("nparts", [1, 2, 3, 7])
@pytest.mark.parametrize("flip", [False, True])
def test_direct_loads_equal_compute_and_gather(nparts, flip):
    st, law = _block(flip=flip)
    f_ref, m_ref, _ = _by_gather(st, law)
    f, m, _, nflag, ndef, dstart = _direct(st, law, nparts)
    assert nflag.sum() > 0  # the general path took part
    if nparts > 1:
        assert ndef.sum() > 0  # ends across a part boundary were deferred
    assert np.all(ndef <= np.diff(dstart))  # within each part's buffer
    if not flip:  # end A is the lower, own end: exactly the upper ends past the part defer
        _, pstart, pbound, _ = bond_parts(law.i, law.j, law.live, st.n, nparts)
        part = np.searchsorted(pbound, law.i, side="right") - 1
        assert np.all((pbound[part] <= law.i) & (law.i < pbound[part + 1]))
        across = np.bincount(part, weights=law.j >= pbound[part + 1], minlength=nparts)
        assert np.array_equal(ndef, across.astype(np.int64))
    assert _close(f, f_ref) and _close(m, m_ref)
    # the net load of every bond is zero: the sums over the particles balance
    assert np.abs(f.sum(axis=0)).max() <= 1e-12 * np.abs(f).max() * st.n


def test_direct_breaks_the_same_bonds():
    """Strengths near the loads: the same bonds break, in the same modes, and a broken
    bond adds nothing."""
    kw = dict(strength=(400e6, 250e6, 60e6))
    st, law = _block(**kw)
    f_ref, m_ref, nb_ref = _by_gather(st, law)
    st2, law2 = _block(**kw)
    f, m, nb2, *_ = _direct(st2, law2, 3)
    assert 0 < nb_ref < 0.5 * law.n_bonds
    assert nb2 == nb_ref
    assert np.array_equal(law.intact, law2.intact) and np.array_equal(law.mode, law2.mode)
    assert _close(f, f_ref) and _close(m, m_ref)


def test_simulation_accumulates_and_fills_end_loads_on_demand():
    st, law = _block()
    sim = dem.Simulation(st, dt=1e-8)
    sim.add_bonds(law.i, law.j, dem.TimoshenkoBond(E=30e9, nu=0.2, radius_multiplier=0.5))
    law = sim.bond_laws[0]
    assert law.adds_loads_directly
    sim.run(5)
    ref = law.out.copy()  # filled now: the loads of the configuration the run left
    assert np.abs(ref).max() > 0.0
    law.compute(st, sim.dt, sim.step_count, sim.time)
    assert np.max(np.abs(ref - law.out)) <= 1e-12 * np.abs(law.out).max()
    assert np.array_equal(sim.bond_forces(local=False), law.end_loads())
    # the balance needs every step's rows: the stage goes back to compute and gather
    EnergyBalance(sim)
    assert not law.adds_loads_directly
    sim.run(5)


def test_small_and_incremental_laws_keep_the_gather():
    st, law = _block(n=6)
    assert law.n_bonds < PARALLEL_BONDS and not law.adds_loads_directly
    st, law = _block()
    inc = dem.TimoshenkoBond(E=30e9, nu=0.2, formulation="incremental")
    inc.bind(st, law.i, law.j)
    assert not inc.adds_loads_directly
