"""Case E2 (thesis Tables 7.3-7.4): Kirchhoff plate theory against Timoshenko and
Woinowsky-Krieger's tables, and the bonded grids against that theory."""

import numpy as np
import pytest

from dem.errors import InputError
from dem.verification import plates
from dem.verification.plate_theory import centre_deflection, clamped_centre, levy_centre


# coefficients alpha of w = alpha q a^4 / D (uniform) or alpha P a^2 / D (central load), a the
# shorter side; Timoshenko and Woinowsky-Krieger (1959), Tables 8, 23, 29, 35, printed to
# three significant figures (half a unit of the last digit: 5e-6)
@pytest.mark.parametrize("ratio, load, edges, alpha", [
    (1.0, "uniform", "ss", 0.00406),
    (1.5, "uniform", "ss", 0.00772),
    (2.0, "uniform", "ss", 0.01013),
    (1.0, "point", "ss", 0.01160),
    (1.0, "uniform", "fixed", 0.00192),  # edges x = 0, a ss; y = +-b/2 clamped
])
def test_levy_series_against_timoshenko(ratio, load, edges, alpha):
    assert levy_centre(1.0, ratio, 1.0, load, edges) == pytest.approx(alpha, abs=5e-6)


def test_long_plate_tends_to_the_strip():
    # b >> a: the strip's 5 q a^4 / (384 D), and under a point load P a^2 / (2 pi^3 D) times
    # sum over odd m of 1/m^3 = 7 zeta(3) / 8
    assert levy_centre(1.0, 20.0, 1.0, "uniform", "ss") == pytest.approx(5 / 384, rel=1e-9)
    zeta3 = 1.2020569031595943
    assert levy_centre(1.0, 20.0, 1.0, "point", "ss") == pytest.approx(
        7 * zeta3 / 8 / (2 * np.pi**3), rel=1e-6)


def test_clamped_plate_against_timoshenko():
    # Timoshenko's 0.00126; the converged value 0.0012653 (Taylor and Govindjee, 2004)
    assert clamped_centre(1.0, 1.0, 1.0, "uniform") == pytest.approx(0.0012653, abs=1e-7)
    assert clamped_centre(1.0, 1.5, 1.0, "uniform") == pytest.approx(0.00220, abs=5e-6)
    assert clamped_centre(1.5, 1.0, 1.0, "uniform") == pytest.approx(
        clamped_centre(1.0, 1.5, 1.0, "uniform"), rel=1e-9)  # the same plate turned
    # central load: Timoshenko's 0.00560 (few terms); the converged series gives 0.005612
    w = clamped_centre(1.0, 1.0, 1.0, "point")
    assert w == pytest.approx(0.005612, abs=1e-6)
    assert clamped_centre(1.0, 1.0, 1.0, "point", edge_modes=80) == pytest.approx(w, rel=1e-7)
    # the thesis' Roark coefficient for the clamped square, 0.0611 P a^2 / (E t^3)
    assert w * 12 * (1 - 0.3**2) == pytest.approx(0.0611, abs=2e-4)


def test_centre_deflection_checks_its_inputs():
    with pytest.raises(InputError, match="load"):
        centre_deflection(1, 1, 20e9, 0.3, 0.005, "line", 1.0)
    with pytest.raises(InputError, match="y_edges"):
        centre_deflection(1, 1, 20e9, 0.3, 0.005, "point", 1.0, "ss", "free")
    with pytest.raises(InputError, match="nu"):
        centre_deflection(1, 1, 20e9, 0.5, 0.005, "point", 1.0)


def test_plate_grids_against_kirchhoff():
    rows = plates.case_e2()
    assert len(rows) == 2 * len(plates.CASES)
    bad = [f"{r.quantity}: {r.error:.4f}" for r in rows if not r.passed]
    assert not bad, bad
    thesis_grid = [r for r in rows if "nu_b 0" not in r.quantity]
    # the grid lacks twisting rigidity (D/(1 + nu_b) instead of D): always the more flexible
    assert all(0.03 < r.error < plates.GRID_TOL for r in thesis_grid)
    # with nu_b = 0 the clamped grids meet Kirchhoff within 0.5 %
    clamped = [r for r in rows if "nu_b 0" in r.quantity and "all fixed" in r.quantity]
    assert len(clamped) == 4 and all(abs(r.error) < 0.005 for r in clamped)
    # a wrong theory fails: the simply supported answer for a clamped plate is 2-3x
    fixed = plates.CASES[0]
    wrong = plates.theory(plates.PlateCase(fixed.plate, "ss", "ss", fixed.load))
    row = next(r for r in thesis_grid if r.quantity.endswith(fixed.name))
    assert abs(row.ours / wrong - 1) > plates.GRID_TOL
