"""Bond breakage hands over to Hertz-Mindlin in the same step; break log and damage."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.contacts import HertzMindlin, TimoshenkoBond

R, RHO, E_P, NU_P = 0.002, 2700.0, 40e9, 0.25


def _pair(v_close, strength, gap=0.0):
    """Particle 0 fixed, particle 1 driven along +x... toward 0 at ``v_close`` (m/s)."""
    pos = np.array([[0.0, 0, 0], [2 * R + gap, 0, 0]])
    st = dem.ParticleState(pos, radius=R, density=RHO)
    st.fix(0, "all")
    st.fix(1, "all", velocity=(-v_close, 0, 0, 0, 0, 0))
    sim = dem.Simulation(st, dt=1e-8, allow_unstable_dt=True)
    bond = sim.add_bonds([0], [1], TimoshenkoBond(E=35e9, nu=0.2, strength=strength))
    hm = sim.add_contact_law(HertzMindlin(E=E_P, nu=NU_P, restitution=0.5, friction=1.0))
    return sim, st, bond, hm


def _hm_normal(overlap, vn, m_eff):
    es = E_P / (2 * (1 - NU_P**2))
    reff = R / 2
    beta = math.log(0.5) / math.hypot(math.log(0.5), math.pi)
    sn = 2 * es * math.sqrt(reff * overlap)
    return 4 / 3 * es * math.sqrt(reff) * overlap**1.5 - 2 * math.sqrt(5 / 6) * beta * math.sqrt(
        sn * m_eff) * vn


def test_compression_break_hands_over_to_hertz_mindlin_in_the_same_step():
    v = 0.5
    sim, st, bond, hm = _pair(v, strength=(20e6, 1e12, 1e12))
    log = []

    def watch(s):
        # loads of the step just taken, on the particle positions it started from
        x1 = s.state.pos[1, 0] - s.dt * s.state.vel[1, 0]
        log.append((s.step_count - 1, 2 * R - x1, s.state.force[0, 0], bond.intact[0]))

    sim.add_operation(watch)
    for _ in range(20000):
        sim.step()
        if not bond.intact[0]:
            break
    assert not bond.intact[0] and bond.mode[0] == 1  # compression
    k = bond.break_step[0]
    step, overlap, f0, _ = log[-1]
    assert step == k and overlap > 0
    m = st.mass[0]
    # particle 0 feels exactly the HM contact push (-x) of that overlap in the break step
    assert -f0 == pytest.approx(_hm_normal(overlap, v, m / 2), rel=1e-9)
    # one step earlier the bond alone carried the load: the contact was excluded
    prev = log[-2]
    assert prev[3] and prev[1] > 0
    assert -prev[2] == pytest.approx(bond.k[0, 0] * prev[1], rel=1e-6)
    assert -prev[2] != pytest.approx(_hm_normal(prev[1], v, m / 2), rel=1e-2)
    # the break record
    rec = sim.breakage.arrays()
    assert len(sim.breakage) == 1 and rec["step"][0] == k and rec["mode"][0] == 1
    assert rec["time"][0] == pytest.approx(k * sim.dt)
    assert sim.breakage.counts_by_mode() == {"compression": 1, "tension": 0, "shear": 0,
                                             "other": 0}
    # broke where the spheres meet, midway between centres (equal radii)
    np.testing.assert_allclose(rec["location"][0], [0.5 * (2 * R - overlap), 0, 0],
                               rtol=1e-9, atol=1e-15)


def test_tension_break_without_overlap_leaves_no_contact():
    sim, st, bond, hm = _pair(-0.5, strength=(1e12, 5e6, 1e12), gap=1e-5)  # pulled apart
    sim.run(20000)
    assert not bond.intact[0] and bond.mode[0] == 2
    assert hm.n_contacts == 0
    assert np.all(st.force[0] == 0.0)  # nothing acts between them any more
    assert sim.breakage.counts_by_mode()["tension"] == 1


def test_particle_damage_counts_bonds_lost():
    # a chain 0-1-2-3 plus a free particle 4; break bond 0-1 by pulling particle 0 away
    pos = np.column_stack([np.arange(5) * 2 * R, np.zeros(5), np.zeros(5)])
    pos[4] = (0, 1.0, 0)
    st = dem.ParticleState(pos, radius=R, density=RHO)
    st.fix([1, 2, 3], "all")
    st.fix(0, "all", velocity=(-1.0, 0, 0, 0, 0, 0))
    sim = dem.Simulation(st, dt=1e-8, allow_unstable_dt=True)
    b = sim.add_bonds([0, 1, 2], [1, 2, 3], TimoshenkoBond(E=35e9, nu=0.2,
                                                           strength=(1e12, 1e6, 1e12)))
    np.testing.assert_array_equal(sim.particle_damage()[:4], 0.0)
    sim.run(2000)
    assert list(b.intact) == [False, True, True]
    d = sim.particle_damage()
    np.testing.assert_allclose(d[:4], [1.0, 0.5, 0.0, 0.0])
    assert np.isnan(d[4])  # never bonded
