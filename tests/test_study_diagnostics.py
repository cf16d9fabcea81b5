"""The study page's Chapter 4 diagnostics (Figs 4.16, 4.17, 4.22) read from a run record."""

from __future__ import annotations

import numpy as np
import pytest

from dem.lab.diagnostics import INCLINATION_BINS, isotropic_inclination_share
from dem.lab.study_diagnostics import diagnostics_table, orientation_table


def _record() -> dict:
    eps = np.linspace(0.0, 2e-3, 201)
    secant = 25e9 - 5e9 * ((eps - 5e-4) / 1e-3) ** 2  # highest at 5e-4 strain
    stress = secant * eps
    rad = 0.2 * eps
    iso = [isotropic_inclination_share(lo, hi)
           for lo, hi in zip(INCLINATION_BINS[:-1], INCLINATION_BINS[1:])]
    peak = np.array(iso)
    peak[0] += 0.02
    peak[1] += 0.01
    peak[7] -= 0.03
    return {"curve_strain": eps.tolist(), "curve_stress_MPa": (stress / 1e6).tolist(),
            "curve_radial_strain": rad.tolist(), "curve_gauge_strain": (0.5 * eps).tolist(),
            "curve_radial_pairs": [(f * rad).tolist() for f in (0.9, 1.0, 1.1, 1.0)],
            "inclination_shares_before": iso, "inclination_shares_at_peak": peak.tolist()}


def test_the_table_reads_the_curves_at_fractions_of_the_peak():
    rec = _record()
    lines, f = diagnostics_table(rec)
    assert f["secant_peak_strain"] == pytest.approx(5e-4, abs=1e-12)
    assert f["secant_peak_GPa"] == pytest.approx(25.0, rel=1e-12)
    assert f["nu_04"] == pytest.approx(0.2, rel=1e-12)
    assert f["nu_peak"] == pytest.approx(0.2, rel=1e-12)
    # the pairs differ by 0.2 of their mean at every load
    assert f["pair_spread_04"] == pytest.approx(0.2, rel=1e-9)
    assert f["pair_spread_peak"] == pytest.approx(0.2, rel=1e-9)
    assert len(lines) == 2 + 6 and lines[2].startswith("| 0.1 f_c |")
    # the gauge's axial strain is half the plate travel here: its nu reads twice as high
    assert "| 0.4 |" in lines[4] and "| 0.2 | 0.4 |" in lines[4]


def test_the_orientation_table_names_the_largest_change():
    lines, o = orientation_table(_record())
    assert o["largest_change"] == pytest.approx(-3.0, abs=1e-9)
    assert o["bin_of_largest_change"] == "70-80"
    assert o["across_at_peak"] == pytest.approx(o["across_before"] - 3.0, abs=1e-9)
    assert len(lines) == 2 + 9 and lines[2].startswith("| 0-10 | 1.5 | 1.5 | 3.5 |")
