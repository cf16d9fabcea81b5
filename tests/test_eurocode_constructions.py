"""The thesis' Eurocode 2 construction (Figure 4.15), EN 1992-1-1's and the DEM's own, and
Figure 5.47's relations, against the thesis' printed numbers and closed forms."""

import numpy as np
import pytest

from dem.errors import InputError
from dem.lab.eurocode import (
    constructions,
    ec2_comparison,
    modulus_aci,
    modulus_en1992,
    modulus_thesis,
    normalised_curve,
    plot_eurocode_comparison,
    plot_normalised,
    plot_stiffness_strength,
    secant_at_04,
    secant_report,
)


def test_thesis_figure_4_15_numbers():
    # run 3 of the reference case: 30.54 MPa at 0.00122, E_c(0.4) = 28.47 GPa; the thesis:
    # EC2 modulus 31.92 GPa, the DEM secant "just over 10 % lower"
    c = constructions(30.54e6, 0.00122, 28.47e9)
    assert c["thesis"]["E"] / 1e9 == pytest.approx(31.92, abs=0.005)
    assert c["thesis"]["k"] == pytest.approx(31.92e9 * 0.00122 / 30.54e6, rel=2e-4)
    assert c["thesis"]["secant_difference"] == pytest.approx(28.47 / 31.92 - 1, abs=2e-4)
    assert -0.11 < c["thesis"]["secant_difference"] < -0.10
    # the code's exponent 0.3 does not give the thesis' 31.92 GPa
    assert c["en1992"]["E"] / 1e9 == pytest.approx(30.75, abs=0.01)
    assert c["en1992"]["k"] == pytest.approx(1.05 * c["en1992"]["E"] * 0.00122 / 30.54e6)
    assert c["dem"]["k"] == pytest.approx(28.47e9 * 0.00122 / 30.54e6)
    assert c["dem"]["secant_difference"] == 0.0


def test_moduli_closed_forms():
    assert modulus_thesis(10e6) == pytest.approx(22e9)
    assert modulus_thesis(80e6) == pytest.approx(44e9)  # 8^(1/3) = 2
    assert modulus_en1992(38e6) / 1e9 == pytest.approx(32.84, abs=0.01)  # C30/37: 33 GPa
    assert modulus_aci(25e6) == pytest.approx(23.5e9)  # 4.7 sqrt(25)
    with pytest.raises(InputError, match="fc"):
        modulus_aci(-1.0)


@pytest.mark.parametrize("k", [1.05, 1.3, 1.6, 2.2])
def test_secant_at_04_is_on_the_curve(k):
    fc, ec = 30e6, 0.0015
    E = secant_at_04(k, fc, ec)
    n = 0.4 * fc / (E * ec)
    assert normalised_curve(np.array([n]), k)[0] == pytest.approx(0.4, rel=1e-12)
    assert 0 < n < 1  # the ascending branch
    # a wrong root (the descending branch) would be above the peak
    fine = np.linspace(0, n, 2001)
    assert np.all(normalised_curve(fine[:-1], k) < 0.4)


def test_curve_ends_where_its_descending_branch_reaches_zero():
    n = np.array([0.5, 1.0, 1.04, 1.06, 2.0, 3.0])
    s = normalised_curve(n, 1.05)  # zero at n = 1.05, pole at n = 1/0.95
    assert s[1] == pytest.approx(1.0)
    assert np.isfinite(s[:3]).all() and np.isnan(s[3:]).all()
    assert np.isnan(secant_at_04(0.9, 30e6, 0.002))


def _curve():
    eps = np.linspace(0, 0.0025, 500)
    sig = np.nan_to_num(1e6 * 32.0 * normalised_curve(eps / 0.0016, 1.6))
    return eps, sig


def test_comparison_and_report_of_a_made_up_curve():
    eps, sig = _curve()
    c = ec2_comparison(eps, sig)
    assert c["E_cm_thesis_GPa"] == pytest.approx(modulus_thesis(32e6) / 1e9, rel=1e-3)
    assert c["k_thesis"] == pytest.approx(modulus_thesis(32e6) * 0.0016 / 32e6, rel=2e-3)
    assert c["secant_difference_thesis"] == pytest.approx(
        c["E_c04_GPa"] / c["E_cm_thesis_GPa"] - 1)
    text = secant_report(eps, sig)
    assert "thesis" in text and "en1992" in text
    assert f"{100 * c['secant_difference_thesis']:+.1f} %" in text


def test_plots_are_written(tmp_path):
    eps, sig = _curve()
    res = type("R", (), {"strain": eps, "stress": sig})
    for p in (plot_normalised([res], tmp_path / "n.png"),
              plot_eurocode_comparison(eps, sig, tmp_path / "e.png"),
              plot_stiffness_strength([(32e6, 21e9)], tmp_path / "s.png")):
        assert p.stat().st_size > 10_000
    with pytest.raises(InputError, match="points"):
        plot_stiffness_strength([(32e6, -1.0)], tmp_path / "bad.png")


def test_the_figure_uses_the_bulk_values_given(tmp_path, monkeypatch):
    """A run record's curve is decimated: the figure is built from the record's own bulk
    values when they are given, and measures them on the curve otherwise."""
    import dem.lab.eurocode as ec

    eps, sig = _curve()
    seen = []
    real = ec.constructions
    monkeypatch.setattr(ec, "constructions", lambda *a: seen.append(a) or real(*a))
    ec.plot_eurocode_comparison(eps, sig, tmp_path / "a.png")
    ec.plot_eurocode_comparison(eps, sig, tmp_path / "b.png", bulk=(33e6, 0.0017, 22e9))
    from dem.lab.measures import bulk_properties

    b = bulk_properties(eps, sig)
    assert seen[0] == (b.f_c, b.eps_c, b.E_c04) and seen[0][:2] == pytest.approx(
        (32e6, 0.0016), rel=2e-3)
    assert seen[1] == (33e6, 0.0017, 22e9)
    with pytest.raises(InputError, match="bulk eps_c"):
        ec.plot_eurocode_comparison(eps, sig, tmp_path / "c.png", bulk=(33e6, 0.0, 22e9))
