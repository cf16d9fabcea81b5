"""A contact law defined outside ``dem`` (examples/user_contact_law.py) plugs in and works."""

from __future__ import annotations

import pytest
from _examples import load_example


@pytest.fixture(scope="module")
def mod():
    return load_example("user_contact_law")


@pytest.mark.parametrize("e", [0.2, 0.9])
def test_user_law_matches_linear_theory(mod, e):
    eo, tc, meff = mod.head_on(e)
    et, tt = mod.theory(e, 1e5, meff)
    assert eo == pytest.approx(et, rel=2e-3)
    assert tc == pytest.approx(tt, rel=5e-3)
    # it ran compiled: the contact loops around the user's kernel hold a native
    # specialisation (compiled now or loaded from the disk cache)
    from dem.contacts.contact_engine import loops_for

    assert loops_for(mod.linear_spring_dashpot)["pp"][0].signatures


def test_user_law_is_not_part_of_dem(mod):
    import dem

    assert not hasattr(dem.contacts, "LinearSpringDashpot")
    assert issubclass(mod.LinearSpringDashpot, dem.contacts.NonBondedLaw)


def test_user_law_serial_and_parallel_loops_give_the_same_bits(mod, monkeypatch):
    """The user's kernel inside the particle and the wall contact loops, always serial
    and always parallel: spheres poured into a box come to the same positions and spins
    to the last bit (the parallel variants compile for a kernel dem has never seen)."""
    import numpy as np

    import dem
    from dem.contacts import contact_engine
    from dem.walls import MeshWall

    runs = []
    for threshold in (10**9, 1):
        monkeypatch.setattr(contact_engine, "PARALLEL_CONTACTS", threshold)
        monkeypatch.setattr(contact_engine, "PARALLEL_WALL_CONTACTS", threshold)
        rng = np.random.default_rng(5)
        g = np.stack(np.meshgrid(*[np.arange(5)] * 3, indexing="ij"), -1).reshape(-1, 3)
        pos = (g - 2.0) * 0.0205 + rng.normal(0, 1e-4, g.shape)
        pos[:, 2] += 0.05
        st = dem.ParticleState(pos, radius=0.01, density=2500.0,
                               vel=0.3 * rng.standard_normal(pos.shape))
        box = MeshWall.box((0.16, 0.16, 0.2), center=(0, 0, 0.095))  # floor at -0.005
        law = mod.LinearSpringDashpot(1e5, 0.5, mu=0.5, walls=[box])
        sim = dem.Simulation(st, dt=5e-5, gravity=(0, 0, -9.81))
        sim.add_contact_law(law)
        sim.run(400)
        assert law.engine().ci.size > 0 and box.n_contacts > 0
        runs.append((st.pos.copy(), st.omega.copy(), box.force.copy()))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
