"""Critical time step (spec section 8): Rayleigh, bond axial and rotational limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.contacts import EdemBond, HertzMindlin, TimoshenkoBond

R, RHO = 0.001, 2700.0


def _scene(E_p, bond=None, dt=None, **kw):
    st = dem.ParticleState(np.array([[0.0, 0, 0], [2 * R, 0, 0]]), radius=R, density=RHO)
    sim = dem.Simulation(st, dt=dt, **kw)
    sim.add_bonds([0], [1], bond or TimoshenkoBond(E=35e9, nu=0.2))
    sim.add_contact_law(HertzMindlin(E=E_p, nu=0.25))
    return sim, st


def _rayleigh(E_p, nu=0.25):
    G = E_p / (2 * (1 + nu))
    return math.pi * R * math.sqrt(RHO / G) / (0.1631 * nu + 0.8766)


def test_every_limit_is_reported_and_the_smallest_governs():
    sim, st = _scene(40e9)
    est = sim.time_step_estimate()
    lim = est.limits
    m, inertia = st.mass[0], st.inertia[0]
    kax = 35e9 * math.pi * R**2 / (2 * R)
    assert lim["contact Rayleigh (hertz_mindlin)"] == pytest.approx(_rayleigh(40e9), rel=1e-12)
    assert lim["bond axial (timoshenko)"] == pytest.approx(2 * math.sqrt(m / kax), rel=1e-12)
    k = sim.bond_laws[0].k[0]
    k_rot = max(k[1], k[4])  # torsion or the bending diagonal term
    assert lim["bond rotational (timoshenko)"] == pytest.approx(2 * math.sqrt(inertia / k_rot))
    assert "structure (Gershgorin)" in lim
    assert est.critical == min(lim.values())
    assert est.governing == min(lim, key=lim.get)
    assert not est.governing.startswith("contact")  # the bonds are stiffer than contacts


def test_rayleigh_governs_for_very_stiff_particles():
    est = _scene(1e13)[0].time_step_estimate()
    assert est.governing == "contact Rayleigh (hertz_mindlin)"
    assert est.critical == pytest.approx(_rayleigh(1e13), rel=1e-12)


def test_rotational_limit_can_govern():
    # EDEM bond with k_t = k_n: the shear force about the contact point is the stiffest mode
    bond = EdemBond(1e16, 1e16, radius=R)
    sim, st = _scene(1e9, bond=bond)
    est = sim.time_step_estimate()
    assert est.governing == "bond rotational (edem_bond)"
    assert est.limits["bond rotational (edem_bond)"] < est.limits["bond axial (edem_bond)"]


def test_a_step_above_critical_is_refused_with_the_governing_limit_named():
    sim, _ = _scene(40e9)
    crit = sim.time_step_estimate()
    sim.dt = 1.5 * crit.critical
    with pytest.raises(dem.InputError) as err:
        sim.run(1)
    msg = str(err.value)
    assert "above the critical step" in msg and crit.governing in msg
    assert "allow_unstable_dt" in msg
    sim2, _ = _scene(40e9, dt=1.5 * crit.critical, allow_unstable_dt=True)
    sim2.run(1)  # the user insisted


def test_automatic_step_is_safety_times_critical():
    sim, _ = _scene(40e9, dt_safety=0.05)  # the thesis' xi
    assert sim.dt == pytest.approx(0.05 * sim.time_step_estimate().critical, rel=1e-12)
    sim.run(5)


@pytest.mark.parametrize("make", [lambda: TimoshenkoBond(E=35e9, nu=0.2),
                                  lambda: dem.ParallelBond(1.75e13, 0.7e13, radius=R)],
                         ids=["tbbm (analytic tangent)", "parallel bond (numerical)"])
def test_gershgorin_bound_assembled_a_slice_at_a_time_is_the_whole_one(make):
    """The structural bound is assembled a few bonds at a time (bounded memory at any
    size): slices of 1, 7 and 5,000 bonds give the bound of the whole, and a slice of the
    triplets is the whole's entries of those bonds; a broken bond drops out of a slice."""
    from dem.structures import plate_grid
    from dem.timestep import gershgorin_time_step

    s = plate_grid(8 * R, 6 * R, 4, 3)
    st = dem.ParticleState(s.positions, radius=R, density=RHO)
    sim = dem.Simulation(st)
    b = sim.add_bonds(np.concatenate([s.bonds["x"][0], s.bonds["y"][0]]),
                      np.concatenate([s.bonds["x"][1], s.bonds["y"][1]]), make())
    st.pos += 1e-6 * R * np.random.default_rng(0).standard_normal(st.pos.shape)
    whole = gershgorin_time_step(sim, chunk=10**6)
    assert 0 < whole < np.inf
    for chunk in (1, 7, 5000):
        assert gershgorin_time_step(sim, chunk=chunk) == pytest.approx(whole, rel=1e-12)
    rows, cols, vals = b.stiffness_triplets(st)
    some = np.array([2, 5, 11])
    r, c, v = b.stiffness_triplets(st, bonds=some)
    assert np.array_equal(r, rows.reshape(-1, 144)[some].ravel())
    assert np.array_equal(c, cols.reshape(-1, 144)[some].ravel())
    assert np.allclose(v, vals.reshape(-1, 144)[some].ravel(), rtol=1e-9, atol=0)
    b.intact[5] = False
    r, _, _ = b.stiffness_triplets(st, bonds=some)
    assert r.size == 2 * 144
