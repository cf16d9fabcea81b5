"""The legacy-versus-TBBM comparison (examples/legacy_vs_tbbm.py) shows each fault."""

from __future__ import annotations

import math

import pytest
from _examples import load_example


@pytest.fixture(scope="module")
def ex():
    return load_example("legacy_vs_tbbm")


def test_case_a_edem_agrees_where_calibrated_and_departs_in_bending(ex):
    th = ex.case_a_theory()
    t, e = ex.case_a("tbbm"), ex.case_a("edem")
    for k in th:
        assert t[k] == pytest.approx(th[k], rel=1e-6)
    assert e["axial (mm)"] == pytest.approx(th["axial (mm)"], rel=1e-4)
    assert e["twist (rad)"] == pytest.approx(th["twist (rad)"], rel=1e-4)
    # legacy bending stiffness: k_n J/2 plus the shear spring on its lever arm
    A, J = math.pi * ex.A_RB**2, math.pi * ex.A_RB**4 / 2
    kn = ex.A_E / ex.A_L
    kt = kn / (2 * (1 + ex.A_NU))
    k_rot = kn * J / 2 + kt * A * (ex.A_L / 2) ** 2
    assert e["bending (rad)"] == pytest.approx(1e3 / k_rot, rel=2e-2)  # large-ish rotation
    # guided: pure shear spring, P / (k_t A)
    assert e["guided (mm)"] == pytest.approx(1e3 / (kt * A) * 1e3, rel=1e-3)


def test_fault_table(ex):
    rows = {r[0].split()[0] + ("c" if "cont" in r[0] else ""): r for r in ex.faults()}
    assert "end moment 0 N m" in rows["1"][3] and "end moment 0 N m" not in rows["1"][2]
    assert rows["2"][3].endswith("moment 0 N m") and not rows["2"][2].endswith("moment 0 N m")
    assert "ratio 2.000" in rows["3"][2] and "ratio 1.000" in rows["3"][3]
    assert "no equilibrium" in rows["4"][3] and "0.7835" in rows["4"][2]
    assert "0.1988" in rows["4c"][2] and "0.09794" in rows["4c"][3]
