"""The study page's Chapter 4 diagnostics (Figs 4.16, 4.17, 4.22) read from a run record."""

from __future__ import annotations

import numpy as np
import pytest

from dem.errors import InputError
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
    assert f["nu_08"] == pytest.approx(0.2, rel=1e-12)
    assert f["nu_peak"] == pytest.approx(0.2, rel=1e-12)
    # the pairs differ by 0.2 of their mean at every load
    assert f["pair_spread_04"] == pytest.approx(0.2, rel=1e-9)
    assert f["pair_spread_peak"] == pytest.approx(0.2, rel=1e-9)
    assert len(lines) == 2 + 6 and lines[2].startswith("| 0.1 f_c |")
    # the gauge's axial strain is half the plate travel here: its nu reads twice as high
    assert "| 0.2 | 0.4 |" in lines[4]


def test_the_orientation_table_names_the_largest_change():
    lines, o = orientation_table(_record())
    assert o["largest_change"] == pytest.approx(-3.0, abs=1e-9)
    assert o["bin_of_largest_change"] == "70-80"
    assert o["across_at_peak"] == pytest.approx(o["across_before"] - 3.0, abs=1e-9)
    assert len(lines) == 2 + 9 and lines[2].startswith("| 0-10 | 1.5 | 1.5 | 3.5 |")


def test_fluctuation_is_one_for_a_rising_secant_and_more_for_a_wavy_one():
    from dem.lab.study_diagnostics import fluctuation

    eps = np.linspace(0.0, 1e-4, 101)
    rising = 20e9 * (1 - np.exp(-eps / 2e-5)) * eps
    assert fluctuation(eps, rising, 1e-5, 1e-4) == pytest.approx(1.0, rel=1e-12)
    wavy = rising * (1 + 0.05 * np.sin(eps / 2e-6))
    assert fluctuation(eps, wavy, 1e-5, 1e-4) > 2.0
    assert np.isnan(fluctuation(eps[:2], rising[:2], 1e-5, 1e-4))


def test_the_start_of_loading_section_reads_both_rates(tmp_path):
    from dem.lab import studies
    from dem.lab.study_diagnostics import initial_section

    assert not studies.plan(None, "small", noise_seeds=2).initial  # only when asked
    p = studies.plan(None, "small", noise_seeds=2, initial=True)
    assert set(p.initial) == set(studies.INITIAL_RATES)
    slow, fast = p.initial[0.01], p.initial[1.0]
    assert fast.until_strain == slow.until_strain == studies.INITIAL_STRAIN
    # its own key: not the reference run's, which goes past the peak
    assert fast.key() != studies.make_run("small", 0, {}).key() and fast.changes == ()
    assert (fast.sample_every(), slow.sample_every()) == (10, 1000)
    assert not studies.plan(["nu_b"]).initial and studies.plan(["initial"]).initial
    assert not studies.plan(None, "thesis", noise_seeds=2, initial=True).initial  # 0.9 M
    with pytest.raises(InputError, match="small specimen only"):
        studies.plan(["initial"], "thesis")
    with pytest.raises(InputError, match="until_strain"):
        studies.make_run("small", 0, {}, until_strain=2.0)
    eps = np.linspace(0.0, 3e-4, 301)
    rows = {}
    for run, E in ((fast, 20e9), (slow, 25e9)):
        rows[run] = {"steps": 3000, "sample_every": 10, "curve_strain": eps.tolist(),
                     "curve_stress_MPa": (E * (1 - np.exp(-eps / 5e-5)) * eps / 1e6
                                          ).tolist(),
                     "curve_radial_strain": (0.2 * eps).tolist()}
    res = studies.StudyResults(p, rows, "x", [])
    text = "\n".join(initial_section(res, tmp_path, "figs"))
    assert "| 0.0001 | 17.29 | 0.2 | 21.62 | 0.2 |" in text
    assert "1 at 1 /s and 1 at 0.01 /s" in text
    # the two secants differ by 25 % at every strain
    assert "the secant at 0.01 /s is within 25.0 % of that at 1 /s" in text
    assert (tmp_path / "initial_moduli.png").stat().st_size
    del rows[slow]
    assert initial_section(res, tmp_path, "figs") == []
