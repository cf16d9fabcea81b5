"""Cases A-F of the thesis, the large-rotation cantilever and frame invariance.

Each row compares our answer with a closed form or a geometrically exact
reference at the tolerance stated in the row (see dem/verification/*).
"""

import numpy as np
import pytest

from dem.verification import beams, case_a, plate, portal, ring
from dem.verification.invariance import sweep_through_vertical
from dem.verification.nonlinear_reference import cantilever_tip_load, pinched_ring


def _check(rows):
    bad = [f"{r.case} {r.quantity} [{r.solver}]: error {r.error:.3e} > {r.tolerance:.1e}"
           for r in rows if not r.passed]
    assert not bad, "\n".join(bad)
    assert rows


def test_references_reproduce_published_values():
    el = cantilever_tip_load(1.0, 1.0, 1.0)  # P L^2 / EI = 1 (Bisshopp & Drucker)
    assert el.tip_deflection == pytest.approx(0.3017, abs=5e-5)
    assert el.axial_shortening == pytest.approx(0.0564, abs=5e-5)
    I = np.pi * 0.1**4 / 4  # case C: 100 kN on a 4 m steel beam, r = 0.1 m
    c = cantilever_tip_load(1e5, 4.0, 2e11 * I)
    assert c.tip_deflection / (1e5 * 64 / (3 * 2e11 * I)) == pytest.approx(0.99882, abs=1e-5)
    assert c.tip_rotation / (1e5 * 16 / (2 * 2e11 * I)) == pytest.approx(0.99905, abs=1e-5)
    Ir = np.pi * 0.0005**4 / 4  # ring: small load gives Roark's thin-ring coefficients
    r = pinched_ring(1e-5, 0.051, 2e11 * Ir)
    f = 1e-5 * 0.051**3 / (2e11 * Ir)
    assert r.horizontal_change / f == pytest.approx(0.1366, abs=1e-4)
    assert r.vertical_change / f == pytest.approx(-0.1488, abs=1e-4)


def test_case_a_static_and_dynamic_all_directions():
    rows = case_a.run(n_random=20)
    assert all(abs(r.error) < 1e-6 for r in rows)
    assert max(abs(r.error) for r in rows if r.solver.startswith("static")) < 1e-12
    _check(rows)


@pytest.mark.parametrize("formulation", ["corotational", "incremental"])
@pytest.mark.parametrize("mode", case_a.BREAK_MODES)
def test_case_a_breaks_exactly_at_strength(mode, formulation):
    held, broke, recorded = case_a.breakage_check(mode, formulation)
    assert held, f"{mode}: broke with strength 1e-9 above the stress"
    assert broke, f"{mode}: did not break (or wrong mode {recorded}) 1e-9 below the stress"


def test_case_a_peak_shear_option():
    held, broke, _ = case_a.breakage_check("direct shear", "corotational", shear_stress="peak")
    assert held and broke


def test_case_b_simply_supported_beam():
    _check(beams.case_b())


def test_case_c_cantilever():
    rows = beams.case_c()
    _check(rows)
    static = [r for r in rows if r.solver.startswith("static")]
    assert max(abs(r.error) for r in static) < 1e-9
    corot = [r for r in rows if r.solver == "dynamic corotational"]
    assert max(abs(r.error) for r in corot) < 1e-4


def test_large_rotation_elastica():
    rows = beams.large_rotation()
    _check(rows)
    corot = [r for r in rows if r.solver == "dynamic corotational"]
    assert len(corot) == 2 and max(abs(r.error) for r in corot) < 0.01


def test_case_d_portal_frame():
    rows = portal.case_d()
    _check(rows)
    ratios, sway = portal.sway_curve([0.01, 1.0, 100.0, 1e4])
    assert np.all(np.diff(sway) < 0)  # sway falls as the beam stiffens
    fixed_free = 1e5 / 2 * 4.0**3 / (3 * 2e11 * np.pi * 0.1**4 / 4)  # each column P/2
    assert sway[0] < fixed_free * 1.01 and sway[0] > 0.9 * fixed_free


def test_case_e_plate():
    rows = plate.case_e(grids=(4, 8, 16), dynamic_grids=(4, 8), linear_check_grids=(4,),
                        nu_zero_grid=32)
    _check(rows)
    static = {r.quantity.split()[2]: r.error for r in rows
              if r.solver.startswith("static") and "nu_b" not in r.quantity}
    # the floor: more elements, less error, but it stays above 6 % at nu_b = 0.3
    assert static["4x4"] > static["8x8"] > static["16x16"] > 0.06


@pytest.mark.slow
def test_case_e_plate_large_grids_dynamic():
    _check(plate.case_e(grids=(16, 20), dynamic_grids=(16, 20), linear_check_grids=(8,),
                        nu_zero_grid=0))


def test_case_f_ring():
    rows = ring.case_f(loads=(0.2, 1.0))
    _check(rows)


@pytest.mark.slow
def test_case_f_ring_all_loads():
    _check(ring.case_f())


@pytest.mark.parametrize("formulation", ["corotational", "incremental"])
def test_bond_rotating_through_vertical_shows_no_jump(formulation):
    for steps in (24, 480):
        res = sweep_through_vertical(formulation, steps=steps)
        assert res["local_change"] < 1e-7
        assert res["global_misfit"] < 1e-6
        assert res["largest_step_change"] < 1e-7
