"""Legacy EDEM bond (spec section 10): increments, re-projection, breakage, the switch."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.contacts import HertzMindlin, TimoshenkoBond
from dem.contacts.edem_bond import EdemBond

R, RB, KN, KT, DT = 0.001, 0.0008, 1e13, 4e12, 1e-7
A, J = math.pi * RB**2, math.pi * RB**4 / 2


def _pair(axis=(1.0, 0, 0), L=2 * R, **kw):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    st = dem.ParticleState(np.array([np.zeros(3), L * axis]), radius=R, density=2700.0)
    sim = dem.Simulation(st, dt=DT, allow_unstable_dt=True)
    law = sim.add_bonds([0], [1], EdemBond(KN, KT, radius=RB, **kw))
    st.fix(0, "all")
    return sim, st, law, axis


def _drive(sim, st, v=(0, 0, 0), w=(0, 0, 0), steps=100, w0=(0, 0, 0)):
    st.fix(1, "all", velocity=(*v, *w))
    st.fix(0, "all", velocity=(0, 0, 0, *w0))
    sim.run(steps)
    return steps * DT


def test_axial_increment_is_kn_A():
    sim, st, law, ax = _pair()
    t = _drive(sim, st, v=1e-3 * np.array([1.0, 0, 0]))
    stretch = 1e-3 * t
    # stored force: -k_n A stretch along the axis (tension negative), loads equal and opposite
    assert law.fn[0] == pytest.approx(-KN * A * stretch, rel=1e-9)
    np.testing.assert_allclose(st.force[1], [-KN * A * stretch, 0, 0], rtol=1e-6)
    np.testing.assert_allclose(st.force[0], -st.force[1], rtol=1e-12)
    assert law.stresses()[0, 0] == pytest.approx(KN * stretch, rel=1e-6)  # tension positive


def test_stiffness_ignores_bond_length():
    """Fault: k_n is per unit area whatever the length, so a bond twice as long is as stiff."""
    f = []
    for L in (2 * R, 4 * R):
        sim, st, law, _ = _pair(L=L)
        _drive(sim, st, v=(1e-3, 0, 0))
        f.append(law.fn[0])
    assert f[0] == pytest.approx(f[1], rel=1e-12)


def test_transverse_displacement_gives_shear_and_no_moment():
    """Fault: a relative transverse offset shears the bond and bends nothing."""
    sim, st, law, _ = _pair()
    t = _drive(sim, st, v=(0, 1e-3, 0))
    d = 1e-3 * t
    assert np.linalg.norm(law.ft[0]) == pytest.approx(KT * A * d, rel=1e-3)
    assert np.linalg.norm(law.mt[0]) == 0.0 and law.mn[0] == 0.0
    # a Timoshenko beam of the same section under the same offset carries a bending moment
    st2 = dem.ParticleState(np.array([[0.0, 0, 0], [2 * R, 0, 0]]), radius=R, density=2700.0)
    sim2 = dem.Simulation(st2, dt=DT, allow_unstable_dt=True)
    tb = sim2.add_bonds([0], [1], TimoshenkoBond(E=70e9, nu=0.3, radius=RB))
    st2.fix(0, "all")
    st2.fix(1, "all", velocity=(0, 1e-3, 0, 0, 0, 0))
    sim2.run(100)
    assert abs(tb.local_forces()[0, 5]) > 0


def test_equal_end_rotations_bend_nothing():
    """Fault: both ends turned alike (a double-curvature bend) give no bond moment."""
    w = (0, 0, 2.0)
    sim, st, law, _ = _pair()
    _drive(sim, st, w=w, w0=w)
    assert np.linalg.norm(law.mt[0]) == 0.0


def test_relative_rotation_bending_and_twist():
    sim, st, law, _ = _pair()
    t = _drive(sim, st, w=(0, 0, 2.0))  # bend about z
    th = 2.0 * t
    np.testing.assert_allclose(law.mt[0], [0, 0, -KN * J / 2 * th], rtol=1e-3)
    sim, st, law, _ = _pair()
    t = _drive(sim, st, w=(3.0, 0, 0))  # twist about the axis
    assert law.mn[0] == pytest.approx(-KT * J * 3.0 * t, rel=1e-9)


def test_moment_switch_only_removes_the_bond_moment():
    torques = {}
    for flag in (True, False):
        sim, st, law, _ = _pair(apply_moment=flag)
        _drive(sim, st, w=(0, 0, 2.0))
        torques[flag] = (st.torque.copy(), law.mt[0].copy(), law.ft[0].copy())
    (ta, ma, fa), (tb, mb, fb) = torques[True], torques[False]
    np.testing.assert_allclose(ma, mb, rtol=1e-12)  # the bond still stores it
    np.testing.assert_allclose(fa, fb, rtol=1e-12)
    np.testing.assert_allclose(ta[1] - tb[1], ma, rtol=1e-9)
    np.testing.assert_allclose(ta[0] - tb[0], -ma, rtol=1e-9)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, -2, 0.5)])
def test_frame_invariance_and_reprojection(axis):
    sim, st, law, ax = _pair(axis=axis)
    perp = np.cross(ax, [0.3, 0.5, 0.7])
    perp /= np.linalg.norm(perp)
    _drive(sim, st, v=1e-3 * ax + 2e-3 * perp, steps=50)
    assert law.fn[0] == pytest.approx(-KN * A * 1e-3 * 50 * DT, rel=1e-3)
    assert np.linalg.norm(law.ft[0]) == pytest.approx(KT * A * 2e-3 * 50 * DT, rel=2e-3)
    # the stored shear force lies in the tangent plane of the axis it was computed on
    prev = st.pos - DT * st.vel
    n = (prev[1] - prev[0]) / np.linalg.norm(prev[1] - prev[0])
    assert abs(np.dot(law.ft[0], n)) < 1e-12 * np.linalg.norm(law.ft[0])


def test_breaks_in_tension_at_its_strength_and_sign_choice():
    smax = 5e6
    v = 1e-2
    sim, st, law, _ = _pair(normal_strength=smax)
    st.fix(1, "all", velocity=(v, 0, 0, 0, 0, 0))
    k_expected = math.floor(smax / (KN * v * DT))  # sigma = k_n v dt (k+1) first exceeds
    sim.run(k_expected + 3)
    assert not law.intact[0] and law.mode[0] == 2
    assert law.break_step[0] in (k_expected - 1, k_expected, k_expected + 1)
    # compression never breaks a tension-positive bond, but does an "absolute" one
    for sign, broken in (("tension-positive", False), ("absolute", True)):
        sim, st, law, _ = _pair(normal_strength=smax, tensile_sign=sign)
        st.fix(1, "all", velocity=(-v, 0, 0, 0, 0, 0))
        sim.run(k_expected + 3)
        assert (not law.intact[0]) == broken


def test_breaks_in_shear():
    sim, st, law, _ = _pair(shear_strength=2e6)
    st.fix(1, "all", velocity=(0, 1e-2, 0, 0, 0, 0))
    sim.run(2000)
    assert not law.intact[0] and law.mode[0] == 3
    assert sim.breakage.counts_by_mode()["shear"] == 1


def test_contact_adds_to_the_bond_where_particles_overlap():
    st = dem.ParticleState(np.array([[0.0, 0, 0], [1.9 * R, 0, 0]]), radius=R, density=2700.0)
    sim = dem.Simulation(st, dt=DT, allow_unstable_dt=True)
    sim.add_bonds([0], [1], EdemBond(KN, KT, radius=RB))
    sim.add_contact_law(HertzMindlin(E=40e9, nu=0.25))
    st.fix([0, 1], "all")
    sim.step()
    es = 40e9 / (2 * (1 - 0.25**2))
    f_hm = 4 / 3 * es * math.sqrt(R / 2) * (0.1 * R) ** 1.5
    assert st.force[1, 0] == pytest.approx(f_hm, rel=1e-9)  # bond unstressed, contact pushes


def test_time_step_limits_and_errors():
    sim, st, law, _ = _pair()
    lim = law.critical_time_steps(st)
    m, inertia = st.mass[0], st.inertia[0]
    # a free pair oscillates at omega^2 = 2 k / m: the axial bound is exact for it
    assert lim["axial"] == pytest.approx(2 * math.sqrt(m / (2 * KN * A)))
    krot = KT * A * R**2 + KN * J / 2 + KT * J
    assert lim["rotational"] == pytest.approx(2 * math.sqrt(inertia / (4 * krot)))
    # a middle particle with two bonds halves the stiffness allowance
    st3 = dem.ParticleState(np.array([[0.0, 0, 0], [2 * R, 0, 0], [4 * R, 0, 0]]), radius=R,
                            density=2700.0)
    law3 = dem.Simulation(st3, dt=DT).add_bonds([0, 1], [1, 2], EdemBond(KN, KT, radius=RB))
    assert law3.critical_time_steps(st3)["axial"] == pytest.approx(lim["axial"] / math.sqrt(2))
    # and the bound is safe: a chain run at 0.95 of it, kicked, stays finite and bounded
    st3.vel[1] = (1e-3, 1e-3, 0)
    st3.omega[0] = (0, 0, 1.0)
    sim3 = dem.Simulation(st3, dt=0.95 * law3.critical_time_step(st3))
    sim3.add_bonds([0, 1], [1, 2], EdemBond(KN, KT, radius=RB))
    sim3.run(20000)
    assert np.all(np.abs(st3.vel) < 1.0)
    with pytest.raises(dem.InputError, match="radius"):
        EdemBond(KN, KT)
    with pytest.raises(dem.InputError, match="normal_stiffness"):
        EdemBond(-1.0, KT, radius=RB)
    with pytest.raises(dem.InputError, match="tensile_sign"):
        EdemBond(KN, KT, radius=RB, tensile_sign="compression")
