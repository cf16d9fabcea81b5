"""The TBBM's reported stresses are the failure test's own (one definition, compiled), in
both formulations; the count of bonds by failure mode is numpy's."""

from __future__ import annotations

import numpy as np
import pytest

import dem
from dem.contacts.bonded_law import BOND_MODES, count_modes
from dem.quaternion import rotvec_to_quat


def _chain(n, formulation, store, strength=None, seed=0):
    rng = np.random.default_rng(seed)
    pos = np.cumsum(0.01 * (np.eye(3)[rng.integers(0, 3, n)]
                            + 0.1 * rng.standard_normal((n, 3))), axis=0)
    st = dem.ParticleState(pos, radius=0.004, density=2700)
    kw = {"breakable": False} if strength is None else {"strength": strength}
    law = dem.TimoshenkoBond(E=70e9, nu=0.3, radius=0.003, formulation=formulation,
                             store_local_forces=store, **kw)
    law.bind(st, np.arange(n - 1), np.arange(1, n))
    return st, law, rng


def _numpy_stresses(f, geom, tau_factor):
    """The stresses written out with numpy, from the local end loads ``f`` (n, 12)."""
    area, inertia, polar, rb = geom.T
    sn = f[:, 6] / area
    sma = rb * np.hypot(f[:, 4], f[:, 5]) / inertia
    smb = rb * np.hypot(f[:, 10], f[:, 11]) / inertia
    return np.column_stack([np.maximum(sn + sma, sn + smb), -np.minimum(sn - sma, sn - smb),
                            tau_factor * np.hypot(f[:, 1], f[:, 2]) / area
                            + np.abs(f[:, 3]) * rb / polar])


@pytest.mark.parametrize("formulation,store", [("corotational", False),
                                               ("corotational", True),
                                               ("incremental", True)])
def test_stresses_are_the_closed_form_of_the_local_loads(formulation, store):
    st, law, rng = _chain(60, formulation, store)
    for step in range(3):  # deformed and turned: every load component non-zero
        st.quat[:] = rotvec_to_quat(0.05 * rng.standard_normal((st.n, 3)))
        st.pos += 2e-5 * rng.standard_normal(st.pos.shape)
        law.compute(st, 1e-6, step, 0.0)
    s = law.stresses()
    ref = _numpy_stresses(law.local_forces(), law.geom, law.tau_factor)
    assert s.shape == (law.n_bonds, 3) and np.all(np.abs(ref) > 0)
    np.testing.assert_allclose(s, ref, rtol=1e-11, atol=0)  # a sum that nearly cancels


def test_a_bond_breaks_where_its_reported_stress_reaches_its_strength():
    st, law, _ = _chain(6, "corotational", False, strength=(1e9, 2e6, 1e9))
    st.pos[5] += [0.0, 0.0, 2e-4]  # bends the last bond: tension on one face
    s = law.stresses()
    assert s[4, 0] > 2e6 and np.all(s[:4, 0] < 2e6)
    assert law.utilisation_of(s)[4] == pytest.approx(s[4, 0] / 2e6, rel=1e-15)
    law.compute(st, 1e-6, 3, 0.0)
    assert not law.intact[4] and law.intact[:4].all() and law.mode[4] == 2  # tension
    assert np.all(law.stresses()[4] == 0.0)  # broken: zero


def test_count_modes_is_bincount():
    rng = np.random.default_rng(2)
    mode = rng.integers(0, len(BOND_MODES), 1000).astype(np.int8)  # as the laws keep it
    np.testing.assert_array_equal(count_modes(mode), np.bincount(mode, minlength=len(BOND_MODES)))
    assert count_modes(np.zeros(0, np.int8)).tolist() == [0] * len(BOND_MODES)


def test_the_log_of_a_break_holds_the_ratio_it_reached_and_where():
    """Two spheres of unequal radii pulled apart: the bond breaks in tension; its log row
    holds the step, the mode, its stress over strength in that step (at least 1, and what
    the stresses of that configuration give) and the point between the spheres weighted by
    their radii."""
    pos = np.array([[0.0, 0.0, 0.0], [0.0099, 0.0, 0.0]])
    st = dem.ParticleState(pos, radius=np.array([0.004, 0.006]), density=2700.0)
    st.fixed[:] = True
    st.prescribed[1, 0] = 0.05  # m/s along the bond
    sim = dem.Simulation(st, dt=1e-6)
    law = sim.add_bonds([0], [1], dem.TimoshenkoBond(E=70e9, nu=0.3, radius=0.003,
                                                       strength=(1e9, 5e6, 1e9)))
    seen = []
    sim.add_operation(lambda s: seen.append((s.step_count, s.state.pos.copy())), 1)
    sim.run(400)
    log = sim.breakage.arrays()
    assert log["step"].size == 1 and not law.intact[0]
    step = int(log["step"][0])
    assert log["mode"][0] == 2 and log["i"][0] == 0 and log["j"][0] == 1
    before = dict(seen)[step]  # the positions the breaking step started from
    stretch = np.linalg.norm(before[1] - before[0]) - 0.0099
    sigma = 70e9 * stretch / 0.0099  # axial stress of the bar (Pa)
    assert 1.0 <= log["ratio"][0] == pytest.approx(sigma / 5e6, rel=1e-6)
    expected = before[0] + 0.4 * (before[1] - before[0])
    np.testing.assert_allclose(log["location"][0], expected, rtol=0, atol=1e-15)
