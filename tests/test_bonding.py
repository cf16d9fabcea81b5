"""Bond creation by contact radius multiplier (spec section 5)."""

from __future__ import annotations

import numpy as np
import pytest

from dem import ParticleState, Simulation, TimoshenkoBond
from dem.bonding import bond_pairs, bonds_per_particle, create_bonds
from dem.errors import InputError
from dem.packing import BoxMould, CollectiveRearrangement, LatticePacker


def brute_force(pos, rad, eta, allowed=None):
    d2 = np.sum((pos[:, None, :] - pos[None, :, :]) ** 2, axis=2)
    ok = d2 <= (eta * (rad[:, None] + rad[None, :])) ** 2
    if allowed is not None:
        ok &= allowed
    return np.nonzero(np.triu(ok, 1))


@pytest.fixture(scope="module")
def cloud():
    rng = np.random.default_rng(0)
    n = 900
    return rng.random((n, 3)) * 0.04, rng.uniform(1.28e-3, 3.02e-3, n)


@pytest.fixture(scope="module")
def packed():
    pk = CollectiveRearrangement(1.28e-3, 3.02e-3, stall_window=20, stall_tolerance=0.02)
    return pk.pack(BoxMould.from_size(0.03), seed=2)


@pytest.mark.parametrize("eta", [1.0, 1.1, 1.2, 1.5])
def test_bond_pairs_equal_brute_force_exactly(cloud, eta):
    pos, rad = cloud
    i, j = bond_pairs(pos, rad, eta)
    bi, bj = brute_force(pos, rad, eta)
    assert np.array_equal(i, bi) and np.array_equal(j, bj)
    assert i.dtype == np.int64 and np.all(i < j)
    keys = i * len(rad) + j
    assert np.all(np.diff(keys) > 0)  # sorted and unique


def test_selection_and_types(cloud):
    pos, rad = cloud
    n = len(rad)
    types = np.arange(n) % 3
    i, j = bond_pairs(pos, rad, 1.2, types=types, between=[(0, 1), (2, 2)])
    ta, tb = types[:, None], types[None, :]
    allowed = ((ta == 0) & (tb == 1)) | ((ta == 1) & (tb == 0)) | ((ta == 2) & (tb == 2))
    bi, bj = brute_force(pos, rad, 1.2, allowed)
    assert np.array_equal(i, bi) and np.array_equal(j, bj)
    sel = np.arange(0, n, 2)
    i, j = bond_pairs(pos, rad, 1.2, select=sel)
    mask = np.zeros(n, bool)
    mask[sel] = True
    bi, bj = brute_force(pos, rad, 1.2, mask[:, None] & mask[None, :])
    assert np.array_equal(i, bi) and np.array_equal(j, bj)
    i2, j2 = bond_pairs(pos, rad, 1.2, select=mask)
    assert np.array_equal(i, i2) and np.array_equal(j, j2)


def test_touching_lattice_bonds_every_contact():
    p = LatticePacker(1e-3, "fcc").pack(BoxMould.from_size(0.02))
    i, j = bond_pairs(p.positions, p.radii, 1.0, rtol=1e-9)
    counts = bonds_per_particle(i, j, p.n)
    dw, _ = p.mould.wall_distance(p.positions)
    assert np.all(counts[dw > 2.5e-3] == 12)
    assert counts.mean() == pytest.approx(2 * i.size / p.n)
    # no slack: the next shell (sqrt 2 x 2r) stays out up to eta = sqrt(2)
    i2, _ = bond_pairs(p.positions, p.radii, 1.4, rtol=1e-9)
    assert i2.size == i.size


def test_larger_eta_gives_more_bonds_per_particle(packed):
    z = {}
    for eta in (1.0, 1.1, 1.2):
        i, j = bond_pairs(packed.positions, packed.radii, eta)
        z[eta] = bonds_per_particle(i, j, packed.n).mean()
    assert z[1.0] < z[1.1] < z[1.2]
    assert z[1.2] - z[1.1] > 0.8  # thesis: 9.58 - 8.23 = 1.35 on the reference specimen
    assert packed.report.coordination_eta[1.2] == pytest.approx(z[1.2])


def test_create_bonds_starts_stress_free(packed):
    st = packed.to_state(density=2700.0)
    sim = Simulation(st, dt=1e-8)
    st.force[:] = 1.0  # stale loads from a previous stage
    law = create_bonds(sim, TimoshenkoBond(E=35e9, nu=0.2, radius_multiplier=1.0), eta=1.2)
    i, j = bond_pairs(packed.positions, packed.radii, 1.2)
    assert np.array_equal(law.i, i) and np.array_equal(law.j, j)
    assert np.all(st.force == 0.0) and np.all(st.torque == 0.0)
    # the reference length is the creation length: no force on the first steps
    assert np.allclose(law.L0, np.linalg.norm(st.pos[j] - st.pos[i], axis=1), rtol=0, atol=0)
    sim.run(3)
    assert np.max(np.abs(sim.bond_forces())) < 1e-6  # N, on bonds of stiffness ~1e8 N/m
    assert np.max(np.abs(st.pos - packed.positions)) < 1e-15
    # lambda sets the bond radius r_b = lambda min(r_A, r_B)
    assert np.allclose(law.rb, np.minimum(st.radius[i], st.radius[j]))


def test_create_bonds_by_material_types():
    pos = np.array([[0.0, 0, 0], [2e-3, 0, 0], [4e-3, 0, 0], [6e-3, 0, 0]])
    st = ParticleState(pos, 1e-3, 2700.0, material=[0, 0, 1, 1])
    sim = Simulation(st, dt=1e-8)
    law = create_bonds(sim, TimoshenkoBond(E=1e9, nu=0.2), eta=1.01, types="material",
                       between=[(0, 0), (1, 1)])
    assert law.i.tolist() == [0, 2] and law.j.tolist() == [1, 3]


def test_bad_input_is_rejected(cloud):
    pos, rad = cloud
    with pytest.raises(InputError, match=r"eta \(contact radius multiplier\) = 0.9"):
        bond_pairs(pos, rad, 0.9)
    with pytest.raises(InputError, match="radius"):
        bond_pairs(pos, -rad, 1.1)
    with pytest.raises(InputError, match="shape"):
        bond_pairs(pos[:, :2], rad, 1.1)
    with pytest.raises(InputError, match="between needs types"):
        bond_pairs(pos, rad, 1.1, between=[(0, 0)])
    with pytest.raises(InputError, match="select"):
        bond_pairs(pos, rad, 1.1, select=[len(rad)])
    far = ParticleState(np.array([[0.0, 0, 0], [1.0, 0, 0]]), 1e-3, 2700.0)
    with pytest.raises(InputError, match="nothing to bond"):
        create_bonds(Simulation(far, dt=1e-8), TimoshenkoBond(E=1e9, nu=0.2), eta=1.2)
    i, j = bond_pairs(pos[:1], rad[:1], 1.2)
    assert i.size == 0 and j.size == 0
