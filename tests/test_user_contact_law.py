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
