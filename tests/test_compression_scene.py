"""A small bonded cylinder crushed end to end: a peak, tension failures, the same curve
for the same seed, and the direction of the E_b sensitivity."""

import numpy as np
import pytest

from dem import InputError
from dem.lab import BondedMaterial, CompressionTest, StopCriteria
from dem.packing import CollectiveRearrangement, CylinderMould, RandomSequentialPacker

#: small specimen: 20 x 40 mm, radii 1-2 mm (about 440 particles); faster loading
MAT = BondedMaterial.reference(dt=2e-7, strain_rate=5.0)


@pytest.fixture(scope="module")
def specimen():
    return CollectiveRearrangement(r_min=1.0e-3, r_max=2.0e-3).pack(CylinderMould(0.02, 0.04),
                                                                     seed=3)


@pytest.fixture(scope="module")
def crushed(specimen):
    test = CompressionTest(specimen, MAT, sample_every=50)
    return test, test.run(StopCriteria(post_peak=0.6, max_strain=0.006))


def test_small_specimen_has_a_stress_peak_and_fails_in_tension(crushed):
    test, res = crushed
    b = res.bulk
    assert 300 < test.sim.state.n < 600
    kp = int(np.argmax(res.stress))
    assert 0 < kp < res.stress.size - 5  # a peak with a descending branch after it
    assert res.info["stopped"].startswith("stress fell")
    assert res.stress[-1] < 0.6 * b.f_c
    assert 5e6 < b.f_c < 100e6 and 5e9 < b.E_c04 < 60e9
    assert 0.0 < b.nu04 < 0.5
    assert b.broken_04 < b.broken_peak < b.broken_end
    modes = res.info["broken_by_mode"]
    assert modes["tension"] > 0.6 * sum(modes.values())
    # both plates carry the load: their stresses agree to within the dynamic noise
    s = res.series
    k = slice(kp // 2, kp + 1)
    assert np.allclose(s["stress_top"][k], s["stress_bottom"][k], rtol=0.15, atol=0.05 * b.f_c)
    # the damage field and the broken-bond log agree
    assert len(res.breaks["step"]) == int(s["broken_tension"][-1] + s["broken_compression"][-1]
                                          + s["broken_shear"][-1] + s["broken_other"][-1])
    assert np.nanmax(res.damage) > 0


def test_height_uses_plate_overlaps(crushed):
    test, res = crushed
    s = res.series
    h = s["z_top"] - s["z_bottom"] + s["overlap_top"] + s["overlap_bottom"]
    assert np.allclose(s["height"], h)
    assert s["strain"][0] == 0.0 and s["stress"][0] == 0.0
    # the plates closed at the set speed
    closing = (s["z_top"][0] - s["z_bottom"][0]) - (s["z_top"] - s["z_bottom"])
    assert np.allclose(closing[1:], 2 * test.plate_speed * (s["time"][1:] - test.sim.dt),
                       rtol=1e-9, atol=1e-12)


def test_outputs_are_written(crushed, tmp_path):
    _, res = crushed
    paths = res.save(tmp_path)
    for key in ("curve", "summary", "stress_strain", "broken_bonds", "damage_slice",
                "normalised"):
        assert paths[key].exists() and paths[key].stat().st_size > 200
    data = np.genfromtxt(paths["curve"], delimiter=",", names=True)
    assert np.allclose(data["stress"], res.stress, rtol=1e-9)


def test_same_seed_same_curve(specimen, crushed):
    _, res = crushed
    again = CompressionTest(specimen, MAT, sample_every=50).run(
        StopCriteria(post_peak=0.6, max_strain=0.006))
    assert np.array_equal(again.stress, res.stress)
    assert np.array_equal(again.strain, res.strain)
    other = CompressionTest(specimen, MAT.with_(seed=7), sample_every=50).run(
        StopCriteria(post_peak=None, max_strain=0.5 * res.bulk.eps_c))
    n = other.stress.size
    assert not np.array_equal(other.stress, res.stress[:n])


def test_higher_bond_modulus_stiffens_the_specimen(specimen):
    def secant(E_b):
        # 50 GPa bonds need a step under the reference 2e-7 s (critical 1.9e-7 s)
        t = CompressionTest(specimen, MAT.with_(E_b=E_b, dt=1.5e-7), sample_every=50)
        r = t.run(StopCriteria(post_peak=None, max_strain=3e-4))
        return r.stress[-1] / r.strain[-1]

    soft, stiff = secant(20e9), secant(50e9)
    assert stiff > 1.5 * soft


def test_bad_input_is_named(specimen):
    with pytest.raises(InputError, match="area"):
        CompressionTest(specimen, MAT, area=-1.0)
    with pytest.raises(InputError, match="sample_every"):
        CompressionTest(specimen, MAT, sample_every=0)
    with pytest.raises(InputError, match="does not exist"):
        CompressionTest("no_such_specimen.npz", MAT)


def test_loose_packing_still_runs():
    pk = RandomSequentialPacker(r_min=1.5e-3, r_max=2.0e-3).pack(CylinderMould(0.016, 0.03),
                                                                 seed=1)
    res = CompressionTest(pk, MAT.with_(eta=1.3)).run(StopCriteria(post_peak=None,
                                                                   max_strain=2e-4))
    assert res.stress[-1] > 0 and res.strain[-1] >= 2e-4


def test_case_g_seeds_redraw_strengths_on_one_packing(specimen, tmp_path):
    from dem.lab.reference import case_g

    lines = []
    res = case_g(seeds=2, out=tmp_path, record=False, max_strain=4e-4, post_peak=None,
                 specimen=specimen, log=lines.append)
    a, b = res
    # the same particles and bonds (one packing, as the thesis), other strengths
    assert a.info["particles"] == b.info["particles"] == specimen.n
    assert a.info["bonds"] == b.info["bonds"]
    assert np.array_equal(a.radii, b.radii)
    assert a.info["material"]["seed"] == 0 and b.info["material"]["seed"] == 1
    assert not np.array_equal(a.stress, b.stress)
    # the elastic start hardly depends on the strength draw
    k = a.stress.size // 4
    assert np.isclose(a.stress[k], b.stress[k], rtol=0.05)
    assert any("strength seed(s) on one packing" in line for line in lines)
    # the table file: one row per seed, as read back, and its markdown rendering
    from dem.lab.seed_tables import read_rows, seeds_table

    rows = read_rows(tmp_path / "bulk_properties.csv")
    assert [r["seed"] for r in rows] == [0, 1]
    assert rows[1]["f_c (MPa)"] == pytest.approx(b.bulk.f_c / 1e6, rel=1e-5)
    assert rows[0]["failure plane (deg)"] == pytest.approx(a.failure_plane()[1], rel=1e-5,
                                                           nan_ok=True)
    md = (tmp_path / "bulk_properties.md").read_text().splitlines()
    assert md == seeds_table(rows) and len(md) == 2 + 2 + 2


def test_legacy_bond_model_compression(specimen):
    """``bond_model="edem"``: the legacy bond, its stiffness mapped from E_b over the mean
    bond length, its strengths the TBBM's tensile and shear draws; a dt above its (smaller)
    critical step is refused before any step, and below it the specimen loads and breaks
    bonds in tension and shear only (the legacy bond has no compressive failure)."""
    from dem.contacts.edem_bond import EdemBond
    from dem.contacts.strengths import draw_strengths

    mat = MAT.with_(bond_model="edem")
    test = CompressionTest(specimen, mat, sample_every=50)
    law = test.bonds
    assert isinstance(law, EdemBond) and law.n_bonds > 0
    s = draw_strengths(law.n_bonds, (mat.S_C, mat.S_T, mat.S_S),
                       (mat.cov_C, mat.cov_T, mat.cov_S), mat.seed, mat.strengths)
    assert np.array_equal(law.smax, np.maximum(s[:, 1], 1e-3))
    assert np.array_equal(law.tmax, np.maximum(s[:, 2], 1e-3))
    length = np.mean(np.linalg.norm(test.sim.state.pos[law.j] - test.sim.state.pos[law.i],
                                    axis=1))
    assert np.allclose(law.kn, mat.E_b / length, rtol=1e-12)
    crit = test.sim.time_step_estimate().critical
    assert crit < MAT.dt  # the legacy bond's rotational limit is below the TBBM scene's dt
    with pytest.raises(InputError, match="critical step"):
        test.sim.run(1)
    test = CompressionTest(specimen, mat.with_(dt=0.8 * crit), sample_every=50)
    res = test.run(StopCriteria(post_peak=0.6, max_strain=0.006))
    modes = res.info["broken_by_mode"]
    assert res.bulk.f_c > 5e6 and modes["tension"] + modes["shear"] > 0
    assert modes["compression"] == 0
    with pytest.raises(InputError, match="bond_model"):
        MAT.with_(bond_model="spring")
