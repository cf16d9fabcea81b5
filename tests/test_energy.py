"""Energy accounting: bond elastic energy against closed forms, and the balance of a run."""

import numpy as np
import pytest

import dem
from dem.energy import EnergyBalance, bond_energy
from dem.verification import beams


@pytest.mark.parametrize("formulation", ["corotational", "incremental"])
def test_axial_energy_is_half_k_e_squared(formulation):
    st = dem.ParticleState(np.array([[0.0, 0, 0], [0.02, 0, 0]]), radius=0.004, density=2700)
    law = dem.TimoshenkoBond(E=70e9, nu=0.3, radius=0.005, formulation=formulation,
                             breakable=False)
    law.bind(st, [0], [1])
    law.compute(st, 1e-6, 0, 0.0)
    st.pos[1, 0] += 1e-6
    law.compute(st, 1e-6, 1, 1e-6)
    assert bond_energy(law, st) == pytest.approx(0.5 * law.k[0, 0] * 1e-12, rel=1e-6)


def test_both_formulations_store_the_same_bending_energy():
    energies = []
    for form in ("corotational", "incremental"):
        sim, tip = beams.cantilever(3, form, P=1e2)
        sim.run_until_static(1e-9)
        energies.append(bond_energy(sim.bond_laws[0], sim.state))
    assert energies[0] == pytest.approx(energies[1], rel=1e-3)


@pytest.mark.parametrize("formulation", ["corotational", "incremental"])
def test_damped_cantilever_balance_closes(formulation):
    sim, tip = beams.cantilever(5, formulation, P=1e3, ramp_time=2e-3)
    eb = EnergyBalance(sim)
    sim.run(until=6e-3)
    s = eb.summary()
    assert s["work_loads"] > 0 and s["dissipated"] > 0
    assert s["error"] < 1e-2
    # the bond forces' work is minus the change of stored energy
    assert -s["work_bonds"] == pytest.approx(s["delta_elastic"], rel=1e-2)


def test_undamped_balance_has_no_dissipation():
    sim, tip = beams.cantilever(4, "corotational", P=1e3, damping=0.0)
    eb = EnergyBalance(sim)
    sim.run(500)
    s = eb.summary()
    assert s["dissipated"] == 0.0 and s["error"] < 1e-2


def test_breaking_bond_releases_its_energy():
    st = dem.ParticleState(np.array([[0.0, 0, 0], [0.02, 0, 0]]), radius=0.004, density=2700)
    sim = dem.Simulation(st, dt=1e-7)
    sim.add_bonds([0], [1], dem.TimoshenkoBond(E=70e9, nu=0.3, radius=0.002,
                                               strength=(1e9, 2e6, 1e9)))
    sim.fix(0, "all")
    sim.prescribe(1, "all", (0.05, 0, 0, 0, 0, 0))
    eb = EnergyBalance(sim)
    sim.run(400)
    s = eb.summary()
    assert not sim.bond_intact[0]
    assert s["released_by_breakage"] > 0
    assert s["error"] < 1e-2
