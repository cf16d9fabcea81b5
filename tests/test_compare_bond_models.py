"""Comparing bond models: the same small packing and strength draws through the TBBM, the
legacy EDEM bond and the parallel bond, each at its own step, one table and two plots;
names are checked before anything runs."""

import numpy as np
import pytest

import dem
from dem.lab import BondedMaterial, StopCriteria, compare_bond_models
from dem.packing import CollectiveRearrangement, CylinderMould

MAT = BondedMaterial.reference(dt=2e-7, strain_rate=5.0)


@pytest.fixture(scope="module")
def specimen():
    return CollectiveRearrangement(r_min=1.0e-3, r_max=2.0e-3).pack(CylinderMould(0.02, 0.04),
                                                                     seed=3)


@pytest.mark.slow
def test_three_models_one_table(specimen, tmp_path):
    cmp = compare_bond_models(specimen, "tbbm,edem,parallel_bond", material=MAT,
                              stop=StopCriteria(post_peak=0.6, max_strain=0.006),
                              out=tmp_path)
    rows = {r["model"]: r for r in cmp.rows}
    assert list(rows) == ["tbbm", "edem", "parallel_bond"]
    bonds = {m: r.info["bonds"] for m, r in cmp.results.items()}
    assert len(set(bonds.values())) == 1  # the same packing and bonding rule
    for m, r in rows.items():
        assert 1e6 < r["f_c_MPa"] * 1e6 < 300e6, m
        assert r["E_c04_GPa"] > 1.0 and r["steps"] > 0
        assert r["broken_tension"] + r["broken_shear"] + r["broken_compression"] > 0
    assert type(cmp.results["parallel_bond"]) is type(cmp.results["tbbm"])
    # the models differ: the comparison is not of one model three times
    assert len({round(r["f_c_MPa"], 3) for r in rows.values()}) == 3
    text = (tmp_path / "bond_models.csv").read_text().splitlines()
    assert text[0].startswith("model,f_c_MPa,eps_c") and len(text) == 4
    for f in ("bond_models_stress_strain.png", "bond_models_broken.png"):
        assert (tmp_path / f).stat().st_size > 10_000


def test_unknown_model_is_refused_before_any_run(specimen):
    with pytest.raises(dem.InputError, match="not a registered bond .*parallel_bond"):
        compare_bond_models(specimen, ["tbbm", "paralel_bond"], material=MAT)
    with pytest.raises(dem.InputError, match="named twice"):
        compare_bond_models(specimen, ["tbbm", "tbbm"], material=MAT)


def test_material_accepts_a_user_law_by_module_path():
    mat = MAT.with_(bond_model="dem.contacts.parallel_bond:ParallelBond")
    law = dem.lab.compression.bond_law(mat, 0.004)
    assert isinstance(law, dem.contacts.ParallelBond)
    assert law.kn_in == pytest.approx(MAT.E_b / 0.004)
    np.testing.assert_equal(law.strength_mean, (MAT.S_T, MAT.S_S))
