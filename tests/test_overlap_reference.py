"""Stress-free bond creation (spec section 5): reference overlaps of pairs bonded overlapping."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.bonding import create_bonds
from dem.contacts import HertzMindlin, TimoshenkoBond

R, RHO, E_P, NU_P = 0.002, 2700.0, 40e9, 0.25
ES = E_P / (2 * (1 - NU_P**2))
D0 = 0.02 * R  # overlap at creation
LOAD = 1e-4  # N, pulls particle 1 along +x


def _pair(zero=True):
    pos = np.array([[0.0, 0, 0], [2 * R - D0, 0, 0]])
    st = dem.ParticleState(pos, radius=R, density=RHO)
    st.fix(0, "all")
    sim = dem.Simulation(st, dt=1e-8, allow_unstable_dt=True)
    hm = sim.add_contact_law(HertzMindlin(E=E_P, nu=NU_P, restitution=0.5, friction=0.5))
    bond = create_bonds(sim, TimoshenkoBond(E=35e9, nu=0.2, strength=(1e12, 1.0, 1e12)),
                        1.0, zero_overlap_at_creation=zero)
    sim.add_load([1], (LOAD, 0.0, 0.0))
    return sim, st, bond, hm


def _break(sim, bond):
    for _ in range(100):
        sim.step()
        if not bond.intact[0]:
            return
    raise AssertionError("the bond did not break")


def test_create_bonds_records_the_overlap_at_creation():
    sim, st, bond, hm = _pair()
    assert bond.n_bonds == 1
    np.testing.assert_array_equal(sim.overlap_ref_i, [0])
    np.testing.assert_array_equal(sim.overlap_ref_j, [1])
    assert sim.overlap_ref[0] == pytest.approx(D0, rel=1e-9)
    sim_off, *_ = _pair(zero=False)
    assert sim_off.overlap_ref.size == 0


def test_after_the_break_hertz_acts_on_delta_minus_delta0():
    sim, st, bond, hm = _pair()
    _break(sim, bond)
    assert bond.mode[0] == 2  # tension, from the tiny load
    # pinned at the creation distance, at rest: no contact force at all
    st.fix(1, "all")
    st.pos[1] = (2 * R - D0, 0, 0)
    st.vel[:] = 0.0
    st.omega[:] = 0.0
    sim.step()
    assert hm.n_contacts == 0
    assert np.all(st.force[0] == 0.0)
    # pushed closer: Hertz in delta - delta0, with the effective overlap reported
    for extra in (1e-4 * R, 1e-3 * R, 5e-3 * R):
        st.pos[1] = (2 * R - D0 - extra, 0, 0)
        sim.step()
        delta = 2 * R - (st.pos[1, 0] - st.pos[0, 0])  # positions of the step just taken
        ex = delta - sim.overlap_ref[0]
        expected = 4 / 3 * ES * math.sqrt(R / 2) * ex**1.5
        assert -st.force[0, 0] == pytest.approx(expected, rel=1e-9)
        i, j, ov, f = hm.contacts()
        assert list(i) == [0] and list(j) == [1]
        assert ov[0] == pytest.approx(ex, rel=1e-9)


def test_the_pair_separates_with_no_kick():
    sim, st, bond, hm = _pair()
    _break(sim, bond)
    k = sim.step_count
    sim.run(2000)
    assert hm.n_contacts == 0
    # only the load acted: v = F t / m after the bond let go (no contact push)
    m = st.mass[1]
    v = st.vel[1, 0]
    assert 0.0 < v <= LOAD / m * sim.step_count * sim.dt * (1 + 1e-9)
    assert v >= LOAD / m * (sim.step_count - k) * sim.dt * (1 - 1e-9)


def test_option_off_gives_the_full_overlap_push():
    sim, st, bond, hm = _pair(zero=False)
    _break(sim, bond)
    sim.run(50)
    m = st.mass[1]
    v_load = LOAD / m * sim.step_count * sim.dt
    assert st.vel[1, 0] > 1e3 * v_load  # the packing overlap kicks the pair apart
    # and the force in the first contact step is Hertz of the whole overlap
    sim2, st2, bond2, hm2 = _pair(zero=False)
    _break(sim2, bond2)
    st2.fix(1, "all")
    st2.pos[1] = (2 * R - D0, 0, 0)
    st2.vel[:] = 0.0
    sim2.step()
    expected = 4 / 3 * ES * math.sqrt(R / 2) * D0**1.5
    assert -st2.force[0, 0] == pytest.approx(expected, rel=1e-9)


def _cluster(force_rebuild: bool):
    rng = np.random.default_rng(3)
    g = np.arange(3) * (2 * R - D0)
    pos = np.array([(x, y, z) for x in g for y in g for z in g], float)
    st = dem.ParticleState(pos, radius=R, density=RHO)
    st.vel[:] = rng.normal(0.0, 0.05, (st.n, 3))
    sim = dem.Simulation(st, dt=2e-8, allow_unstable_dt=True)
    hm = sim.add_contact_law(HertzMindlin(E=E_P, nu=NU_P, restitution=0.5, friction=0.5,
                                          skin=0.3 * R))
    bond = create_bonds(sim, TimoshenkoBond(E=35e9, nu=0.2, strength=(1e12, 1e12, 1e12)),
                        1.0)
    bond.intact[:] = False  # every bond gone: the contacts take over at once
    bond.mode[:] = 2  # booked as a law books its breaks (BondedLaw.compute's contract)
    bond.break_step[:] = sim.step_count
    sim.on_bonds_broken(bond, bond.n_bonds)
    if force_rebuild:
        def rebuild(s):
            hm.engine()._force_rebuild = True
        sim.add_operation(rebuild)
    return sim, st, hm, bond


def test_verlet_rebuilds_keep_the_offsets():
    a, sta, hma, bond = _cluster(False)
    b, stb, hmb, _ = _cluster(True)
    assert bond.n_bonds == 54 and a.overlap_ref.size == 54
    for _ in range(300):
        a.step()
        b.step()
    assert hmb.engine().n_rebuilds >= 300 > hma.engine().n_rebuilds
    np.testing.assert_allclose(stb.pos, sta.pos, rtol=0, atol=1e-15)
    np.testing.assert_allclose(stb.vel, sta.vel, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(stb.force, sta.force, rtol=1e-9, atol=1e-9)
    # every lattice neighbour is listed with its creation overlap as offset
    e = hmb.engine()
    n = stb.n
    listed = e.ov0[np.isin(e.keys, a.overlap_ref_i * n + a.overlap_ref_j)]
    assert listed.size == 54
    np.testing.assert_allclose(listed, D0, rtol=1e-9)
    # moved a little from the lattice: some pairs touch, some have separated
    assert 0 < hmb.n_contacts < 54 + 1


def test_set_reference_overlaps_validates_and_overwrites():
    sim, st, bond, hm = _pair()
    sim.set_reference_overlaps([1], [0], [2 * D0])
    assert sim.overlap_ref.tolist() == [2 * D0]
    sim.set_reference_overlaps([0], [1], [0.0])
    assert sim.overlap_ref.size == 0
    with pytest.raises(dem.InputError):
        sim.set_reference_overlaps([0], [5], [D0])
    with pytest.raises(dem.InputError):
        sim.set_reference_overlaps([0], [1], [-D0])
