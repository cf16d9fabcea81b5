"""Other specimens: the Brazilian disc, a cube, the ball impact (tiny, qualitative)."""

import math

import numpy as np
import pytest

from dem.errors import InputError
from dem.lab import BondedMaterial, CompressionTest, StopCriteria, specimen_area
from dem.lab.brazilian import brazilian_test, disc_on_edge
from dem.lab.impact import ball_impact, fragments
from dem.packing import BoxMould, CollectiveRearrangement, CylinderMould, Monodisperse


@pytest.fixture(scope="module")
def disc():
    return CollectiveRearrangement(distribution=Monodisperse(1.5e-3)).pack(
        CylinderMould(0.024, 0.009), seed=2)


def test_disc_is_turned_onto_its_edge(disc):
    d = disc_on_edge(disc)
    ext = np.ptp(d.positions, axis=0)
    assert ext[1] < 0.5 * ext[0] and ext[1] < 0.5 * ext[2]  # thin along y
    # distance from the disc axis is kept: hypot(x, y) before, hypot(x, z) after
    assert np.allclose(np.hypot(d.positions[:, 0], d.positions[:, 2]),
                       np.hypot(disc.positions[:, 0], disc.positions[:, 1]))


def test_brazilian_split_gives_a_tensile_strength(disc):
    b = brazilian_test(disc, BondedMaterial.reference(dt=2e-7, strain_rate=5.0),
                       stop=StopCriteria(post_peak=0.5, max_strain=0.02), sample_every=25)
    res = b.result
    assert b.P_max == pytest.approx(b.f_ct * math.pi * 0.024 * 0.009 / 2)
    assert 0.5e6 < b.f_ct < 20e6
    modes = res.info["broken_by_mode"]
    assert modes["tension"] > 0.6 * sum(modes.values())


def test_cube_area_and_run():
    cube = CollectiveRearrangement(r_min=1.2e-3, r_max=1.8e-3).pack(
        BoxMould((0, 0, 0), (0.015, 0.015, 0.015)), seed=1)
    assert specimen_area(cube) == pytest.approx(0.015**2)
    res = CompressionTest(cube, BondedMaterial.reference(dt=2e-7, strain_rate=5.0)).run(
        StopCriteria(post_peak=None, max_strain=3e-4))
    assert res.stress[-1] > 0


def test_fragments_of_a_chain():
    i, j = np.array([0, 1, 2, 4]), np.array([1, 2, 3, 5])
    intact = np.array([True, False, True, True])
    n, largest = fragments(6, i, j, intact)
    assert n == 3 and largest == pytest.approx(2 / 6)


def test_faster_ball_breaks_more_bonds(disc):
    mat = BondedMaterial.reference()
    slow = ball_impact(disc, 30.0, mat, ball_radius=3e-3)
    fast = ball_impact(disc, 300.0, mat, ball_radius=3e-3)
    assert 0 < slow.broken < fast.broken
    assert fast.row()["broken (%)"] > slow.row()["broken (%)"]


def test_reference_overlap_choice_sets_the_contacts_reference():
    cube = CollectiveRearrangement(r_min=1.2e-3, r_max=1.8e-3).pack(
        BoxMould((0, 0, 0), (0.012, 0.012, 0.012)), seed=2)
    kept = CompressionTest(cube, BondedMaterial.reference()).sim
    full = CompressionTest(cube, BondedMaterial.reference(reference_overlap="none")).sim
    st = kept.state
    d = st.radius[kept.overlap_ref_i] + st.radius[kept.overlap_ref_j] - np.linalg.norm(
        st.pos[kept.overlap_ref_i] - st.pos[kept.overlap_ref_j], axis=1)
    assert kept.overlap_ref.size > 0 and np.allclose(kept.overlap_ref, d, rtol=0, atol=1e-15)
    assert full.overlap_ref.size == 0
    with pytest.raises(InputError, match="reference_overlap = 'zero' is not one of"):
        BondedMaterial.reference(reference_overlap="zero")
