"""Measures of spec section 9 on made-up curves with known answers, and Eurocode 2."""

import numpy as np
import pytest

from dem import InputError
from dem.lab import BondedMaterial, StopCriteria, bulk_properties, summarise
from dem.lab.eurocode import ec2_comparison, normalised_curve, targets, thesis_k
from dem.lab.measures import crossing, peak
from dem.lab.monitor import radial_pairs
from dem.lab.strengths import truncated_strengths


def made_up_curve(E=30e9, fc=32e6, eps_c=0.0015, nu=0.19, n=151):
    """Linear (slope E) to 0.6 f_c, then a parabola through (eps_c, f_c) with zero slope,
    then a linear drop to 0.3 f_c; radial strain = nu * eps throughout."""
    e1 = 0.6 * fc / E
    eps = np.linspace(0.0, 2.5 * eps_c, n)
    sig = np.where(eps <= e1, E * eps, 0.0)
    mid = (eps > e1) & (eps <= eps_c)
    a = (fc - 0.6 * fc) / (eps_c - e1) ** 2
    sig[mid] = fc - a * (eps[mid] - eps_c) ** 2
    post = eps > eps_c
    sig[post] = fc - 0.7 * fc * (eps[post] - eps_c) / (1.5 * eps_c)
    return eps, sig, nu * eps


def test_bulk_properties_of_a_made_up_curve():
    eps, sig, rad = made_up_curve()
    b = bulk_properties(eps, sig, rad)
    k = int(np.argmax(sig))
    assert b.f_c == pytest.approx(sig[k]) and b.eps_c == eps[k]
    assert b.f_c == pytest.approx(32e6, rel=2e-3)
    assert b.eps_c == pytest.approx(0.0015, abs=2.5 * 0.0015 / 150)
    assert b.E_c04 == pytest.approx(30e9, rel=1e-12)  # linear branch: interpolation exact
    assert b.eps_04 == pytest.approx(0.4 * b.f_c / 30e9, rel=1e-12)
    assert b.nu04 == pytest.approx(0.19, rel=1e-12)
    assert b.residual == pytest.approx(sig[-1])


def test_crossing_interpolates_between_samples():
    eps = np.array([0.0, 1e-4, 2e-4, 3e-4, 4e-4])
    sig = np.array([0.0, 2e6, 6e6, 10e6, 8e6])
    x, k, w = crossing(eps, sig, 4e6)
    assert (k, w) == (2, 0.5) and x == pytest.approx(1.5e-4)
    b = bulk_properties(eps, sig)
    assert b.f_c == 10e6 and b.eps_c == 3e-4
    assert b.E_c04 == pytest.approx(4e6 / 1.5e-4)
    assert peak(eps, sig)[0] == 3


def test_broken_fractions_and_tension_share():
    eps, sig, rad = made_up_curve(n=101)
    broken = np.linspace(0, 400, eps.size)
    tension = 0.9 * broken
    b = bulk_properties(eps, sig, rad, broken=broken, n_bonds=1000, tension=tension)
    kp = int(np.argmax(sig))
    assert b.broken_peak == pytest.approx(broken[kp] / 1000)
    assert b.broken_end == pytest.approx(0.4)
    assert b.tension_share == pytest.approx(0.9)
    assert 0 < b.broken_04 < b.broken_peak


def test_measures_reject_bad_curves():
    with pytest.raises(InputError, match="same length"):
        bulk_properties([0.0, 1e-3], [0.0])
    with pytest.raises(InputError, match="never rises"):
        bulk_properties([0.0, 1e-3, 2e-3], [0.0, -1.0, -2.0])
    with pytest.raises(InputError, match="fraction"):
        bulk_properties([0.0, 1e-3], [0.0, 1.0], fraction=1.5)


def test_summary_mean_and_cov():
    eps, sig, rad = made_up_curve()
    rows = [bulk_properties(eps, s * sig, rad) for s in (0.98, 1.0, 1.02)]
    m, cov = summarise(rows)["f_c (MPa)"]
    assert m == pytest.approx(rows[1].f_c / 1e6)
    assert cov == pytest.approx(2.0, rel=1e-9)


def test_eurocode2_closed_form():
    # EN 1992-1-1 Table 3.1, C30/37: f_cm = 38 MPa, E_cm = 33 GPa, eps_c1 = 2.2 per mille
    t = targets(38e6)
    assert t["E_c"] / 1e9 == pytest.approx(33.0, abs=0.5)
    assert 1e3 * t["eps_c"] == pytest.approx(2.2, abs=0.05)
    assert targets(120e6)["eps_c"] == 0.0028  # the code's cap
    n = np.linspace(0, 1.5, 301)
    k = 2.1
    s = normalised_curve(n, k)
    assert s[200] == pytest.approx(1.0)  # n = 1: the peak
    assert np.nanargmax(s) == 200
    assert (s[1] - s[0]) / (n[1] - n[0]) == pytest.approx(k, rel=1e-2)  # initial slope k
    assert thesis_k(30e9, 30e6, 0.002) == pytest.approx(2.0)


def test_thesis_targets_reproduce_table_6_5():
    rows = {10: (22.0, 0.0014), 55: (38.8, 0.0024), 100: (47.4, 0.0029)}
    for fc, (E, eps) in rows.items():
        t = targets(fc * 1e6, "thesis")
        assert t["E_c"] / 1e9 == pytest.approx(E, abs=0.05)
        assert t["eps_c"] == pytest.approx(eps, abs=5e-5)
    with pytest.raises(InputError, match="convention"):
        targets(30e6, "aci")


def test_ec2_comparison_of_a_made_up_curve():
    eps, sig, _ = made_up_curve()
    c = ec2_comparison(eps, sig)
    assert c["f_c_MPa"] == pytest.approx(32, rel=2e-3)
    assert c["E_ratio"] == pytest.approx(30e9 / targets(c["f_c_MPa"] * 1e6)["E_c"])


def test_radial_pairs_are_opposite_at_mid_height():
    rng = np.random.default_rng(0)
    th = rng.uniform(0, 2 * np.pi, 40_000)
    z = rng.uniform(0, 0.1, 40_000)
    rr = 0.025 * np.sqrt(rng.uniform(0, 1, 40_000))
    pos = np.column_stack([rr * np.cos(th), rr * np.sin(th), z])
    pairs = radial_pairs(pos, np.full(40_000, 1e-3), 4)
    assert pairs.shape == (4, 2)
    assert np.all(np.abs(pos[pairs.ravel(), 2] - 0.05) <= 1e-3 + 1e-12)
    for k, (a, b) in enumerate(pairs):
        u = np.array([np.cos(np.pi * k / 4), np.sin(np.pi * k / 4)])
        assert pos[a, :2] @ u > 0.023 and pos[b, :2] @ u < -0.023


def test_truncated_strengths_stay_inside_without_spikes():
    s = truncated_strengths(200_000, (500e6, 60e6, 60e6), (0.8, 0.8, 0.8), seed=4)
    assert s.min() > 0 and np.all(s <= 2 * np.array([500e6, 60e6, 60e6]))
    # truncation: 0.29 % of the bonds below 1 % of S_T (the density at the bound);
    # clipping would pile 10.6 % exactly on zero
    assert np.count_nonzero(s[:, 1] < 0.01 * 60e6) < 0.004 * s.shape[0]
    assert np.mean(s[:, 1]) == pytest.approx(60e6, rel=0.01)  # symmetric truncation
    again = truncated_strengths(200_000, (500e6, 60e6, 60e6), (0.8, 0.8, 0.8), seed=4)
    assert np.array_equal(s, again)


def test_parameters_are_validated():
    with pytest.raises(InputError, match=r"eta = 0\.9 is outside the allowed range \[1, 3\]"):
        BondedMaterial(eta=0.9)
    with pytest.raises(InputError, match="did you mean 'E_b'"):
        BondedMaterial.reference().with_(E_bb=1e9)
    h = BondedMaterial.calibration(E_b=60e9, S_T=145e6)
    assert (h.S_C, h.S_S, h.cov_C, h.eta, h.E_p, h.mu_pp) == (725e6, 145e6, 0.0, 1.1, 70e9, 0.5)
    with pytest.raises(InputError, match="post_peak"):
        StopCriteria(post_peak=1.2)
