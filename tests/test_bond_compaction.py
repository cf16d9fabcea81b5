"""The bond stage stops computing and gathering broken bonds, without changing a bit."""

from __future__ import annotations

import numpy as np
import pytest

import dem
from dem.bonding import create_bonds
from dem.contacts import HertzMindlin, TimoshenkoBond
from dem.pipeline import BondForces

R = 0.002


def _bursting_block(formulation: str, n: int = 11):
    """An ``n^3`` simple-cubic block given a uniform expansion (2 m/s at the faces):
    bonds of scattered strength (CoV 0.3) break throughout it, progressively, and the
    freed pairs may touch again through Hertz-Mindlin."""
    g = np.arange(n) * 2 * R
    pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    rng = np.random.default_rng(3)
    pos = pos + rng.normal(scale=2e-6, size=pos.shape)  # no symmetric ties
    centre = pos.mean(axis=0)
    vel = 2.0 * (pos - centre) / ((n - 1) * R)
    st = dem.ParticleState(pos, radius=R, density=2500, vel=vel)
    sim = dem.Simulation(st, dt=2e-8)
    law = TimoshenkoBond(E=20e9, nu=0.2, radius_multiplier=0.8,
                         strength=(40e6, 3e6, 8e6), cov=(0.3, 0.3, 0.3), seed=5,
                         formulation=formulation)
    create_bonds(sim, law, eta=1.05)
    sim.add_contact_law(HertzMindlin(E=40e9, nu=0.25, restitution=0.5, friction=0.5))
    return sim, law


@pytest.mark.parametrize(("formulation", "n"), [("corotational", 11), ("incremental", 11),
                                                 ("corotational", 13)])
def test_compaction_changes_no_bit(formulation, n, monkeypatch):
    """11^3: 3,630 bonds, computed serially and gathered; 13^3: 6,084 bonds, above
    ``PARALLEL_THRESHOLD``, added onto the particles straight (``accumulate``)."""
    runs = []
    for minimum, fraction in ((10**12, 1.0), (8, 0.002)):
        monkeypatch.setattr(BondForces, "COMPACT_MIN", minimum)
        monkeypatch.setattr(BondForces, "COMPACT_FRACTION", fraction)
        sim, law = _bursting_block(formulation, n)
        assert law.adds_loads_directly == (n == 13)
        sim.run(4000)
        stage = sim.pipeline.stages[1]
        runs.append((sim, law, stage))
    (s0, l0, g0), (s1, l1, g1) = runs
    broken = int((~l0.intact).sum())
    assert broken > 0.05 * l0.n_bonds  # the scene breaks enough bonds to compact
    assert g0.n_compactions == 0 and g1.n_compactions >= 3
    assert np.array_equal(s0.state.pos, s1.state.pos)
    assert np.array_equal(s0.state.quat, s1.state.quat)
    assert np.array_equal(l0.intact, l1.intact)
    assert np.array_equal(l0.end_loads(), l1.end_loads())
    a0, a1 = s0.breakage.arrays(), s1.breakage.arrays()
    for key in a0:
        assert np.array_equal(a0[key], a1[key], equal_nan=True), key
    assert np.array_equal(l0.break_time, l1.break_time, equal_nan=True)
    # the log (bonds found among those computed, not by a scan) holds every broken bond
    # once, at the step and time the bond itself records
    bonds = a1["bond"]
    assert np.array_equal(np.sort(bonds), np.flatnonzero(~l1.intact))
    assert np.array_equal(a1["step"], l1.break_step[bonds])
    assert np.array_equal(a1["time"], l1.break_time[bonds])
    assert np.all(np.isnan(l1.break_time[l1.intact]))
    # after the last compaction the gather index lists intact bonds only, and the
    # co-rotational kernel computes only those (plus the ones broken since)
    listed = np.unique(g1.ent >> 1)
    assert listed.size == g1.listed and np.all(l1.intact[listed] | (l1.break_step[listed] > 0))
    assert listed.size < l1.n_bonds
    if formulation == "corotational":
        assert np.array_equal(l1.live, listed)
