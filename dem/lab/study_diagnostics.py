"""The reference run's Chapter 4 diagnostics on the study pages, from its run record: the
secant modulus and Poisson's ratio against strain (Fig 4.16), each sampling pair's radial
strain (Fig 4.17) and the bonds' inclination to the loading axis before loading and at
the peak (Fig 4.22), each beside what the thesis says of its own."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .diagnostics import (
    INCLINATION_BINS,
    isotropic_inclination_share,
    plot_bond_orientation,
    plot_initial_moduli,
    plot_radial_pairs,
    plot_secant_and_poisson,
    poisson_ratio,
    secant_modulus,
)
from .report_format import fmt
from .studies import INITIAL_STRAIN, SIZES, StudyResults, has_diagnostics

#: the fractions of f_c on the rising branch at which the table reads the curves
LEVELS = (0.1, 0.2, 0.4, 0.6, 0.8, 1.0)
#: what the thesis says of its Figs 4.16, 4.17 and 4.22 (Section 4.6)
THESIS_SAYS = {
    "4.16": "the secant modulus peaks just after 0.0002 strain, then falls at an "
            "increasing rate as bonds break; Poisson's ratio stays about constant near 0.2, "
            "with a slight rise once the load passes about 40 % of f_c",
    "4.17": "the four pairs' radial strains spread apart as bonds break (the exacerbation "
            "of the radial strain that raises nu past 0.4 f_c)",
    "4.18": "at the reference loading rate the secant modulus fluctuates at small strains, "
            "less as loading goes on (dynamic effects of the high rate and the looser "
            "packing at the boundaries); with the rate cut from 100 to 1 mm/s per plate the "
            "fluctuation disappears; nu starts at zero, as the mid-height takes a while to "
            "expand",
    "4.22": "no noticeable change in the orientation of the contacts from the initial "
            "state: the particles are mostly bonded and the deformation small"}


def _rising_index(stress: np.ndarray, level: float) -> int:
    """The first sample on the rising branch at or above ``level`` times the peak."""
    kp = int(np.argmax(stress))
    return int(np.argmax(stress[:kp + 1] >= level * stress[kp]))


def diagnostics_table(ref: dict) -> tuple[list[str], dict]:
    """The table of the curves at :data:`LEVELS` of f_c, and the figures the text quotes:
    ``secant_peak_strain`` (where the secant modulus is highest, past the first 5 % of
    the strain at the peak, whose seating divides noise by a near-zero strain),
    ``nu_04``, ``nu_08``, ``nu_peak``, ``pair_spread_04`` and ``pair_spread_peak`` (the
    largest less the smallest pair's radial strain over their mean)."""
    eps = np.asarray(ref["curve_strain"], float)
    sig = 1e6 * np.asarray(ref["curve_stress_MPa"], float)
    rad = np.asarray(ref["curve_radial_strain"], float)
    gauge = np.asarray(ref["curve_gauge_strain"], float)
    pairs = np.asarray(ref["curve_radial_pairs"], float)  # (pairs, samples)
    E = secant_modulus(eps, sig)
    nu = poisson_ratio(eps, rad)
    nu_g = poisson_ratio(gauge, rad)
    kp = int(np.argmax(sig))
    window = np.flatnonzero((np.arange(eps.size) <= kp) & (eps > 0.05 * eps[kp])
                            & np.isfinite(E))
    lines = ["| load | axial strain | secant modulus (GPa) | nu, plate travel | "
             "nu, middle-third gauge | pairs' radial strains (x 1e-6) |",
             "|---|---|---|---|---|---|"]
    facts: dict[str, float] = {}
    for lv in LEVELS:
        k = _rising_index(sig, lv)
        pr = pairs[:, k]
        lines.append(f"| {lv:g} f_c | {eps[k]:.6f} | {fmt(E[k] / 1e9)} | {fmt(nu[k], 3)} | "
                     f"{fmt(nu_g[k], 3)} | "
                     + ", ".join(f"{1e6 * v:.0f}" for v in pr) + " |")
        spread = float((pr.max() - pr.min()) / pr.mean()) if pr.mean() > 0 else np.nan
        if lv == 0.4:
            facts.update(nu_04=float(nu[k]), pair_spread_04=spread)
        elif lv == 0.8:
            facts["nu_08"] = float(nu[k])
        elif lv == 1.0:
            facts.update(nu_peak=float(nu[k]), pair_spread_peak=spread)
    if window.size:
        kmax = int(window[np.argmax(E[window])])
        facts.update(secant_peak_strain=float(eps[kmax]), secant_peak_GPa=float(E[kmax]) / 1e9)
    return lines, facts


def orientation_table(ref: dict) -> tuple[list[str], dict]:
    """The inclination shares before loading and at the peak beside the isotropic ones,
    and ``largest_change`` (percentage points) and ``bin_of_largest_change``."""
    before = np.asarray(ref["inclination_shares_before"], float)
    peak = np.asarray(ref["inclination_shares_at_peak"], float)
    lines = ["| inclination to the axis (degrees) | isotropic (%) | before loading (%) | "
             "intact at the peak (%) |", "|---|---|---|---|"]
    for k, (lo, hi) in enumerate(zip(INCLINATION_BINS[:-1], INCLINATION_BINS[1:])):
        lines.append(f"| {lo:g}-{hi:g} | {100 * isotropic_inclination_share(lo, hi):.1f} | "
                     f"{100 * before[k]:.1f} | {100 * peak[k]:.1f} |")
    d = 100 * (peak - before)
    k = int(np.argmax(np.abs(d)))
    across = INCLINATION_BINS[:-1] >= 60.0
    return lines, {"largest_change": float(d[k]),
                   "bin_of_largest_change": f"{INCLINATION_BINS[k]:g}-"
                                            f"{INCLINATION_BINS[k + 1]:g}",
                   "across_before": float(100 * before[across].sum()),
                   "across_at_peak": float(100 * peak[across].sum())}


def diagnostics_section(res: StudyResults, fig_dir: Path | None, rel: str) -> list[str]:
    """The page's section on the reference run's Figs 4.16, 4.17 and 4.22 (and with
    ``fig_dir`` their figures); empty where the reference run's record lacks them."""
    ref = res.rows.get(res.plan.reference)
    if ref is None or "unstable" in ref or not has_diagnostics(ref):
        return []
    eps = np.asarray(ref["curve_strain"], float)
    sig = 1e6 * np.asarray(ref["curve_stress_MPa"], float)
    rad = np.asarray(ref["curve_radial_strain"], float)
    if fig_dir is not None:
        plot_secant_and_poisson(eps, sig, rad, fig_dir / "secant_poisson.png")
        plot_radial_pairs(eps, sig, np.asarray(ref["curve_radial_pairs"], float).T,
                          fig_dir / "radial_pairs.png", radial_strain=rad)
        plot_bond_orientation(ref["inclination_shares_before"],
                              ref["inclination_shares_at_peak"],
                              fig_dir / "bond_orientation.png")
    table, f = diagnostics_table(ref)
    otable, o = orientation_table(ref)
    lines = ["## 4.6 The reference run's secant modulus, Poisson's ratio and bond "
             "orientation (Figs 4.16, 4.17, 4.22)", "",
             "Our reference run (packing 1, strength seed 0), read along its rising branch. "
             "The axial strain is plate travel with the plates' overlaps (the thesis' Eq. "
             "4.3); the radial strain is from the mean diameter of four pairs of opposite "
             "surface particles at mid-height, as the thesis' four sampling points.", "",
             f"![Fig 4.16]({rel}/secant_poisson.png)", "",
             f"![Fig 4.17]({rel}/radial_pairs.png)", ""]
    lines += table
    sp = f.get("secant_peak_strain", np.nan)
    lines += ["", f"- **Fig 4.16.** The thesis: {THESIS_SAYS['4.16']}. Ours: the secant "
              f"modulus is highest at {fmt(sp, 3)} strain ({fmt(f.get('secant_peak_GPa'))} "
              f"GPa), then falls to {fmt(sig.max() / eps[int(np.argmax(sig))] / 1e9)} GPa "
              f"at the peak; nu is {fmt(f['nu_04'], 3)} at 0.4 f_c, {fmt(f['nu_08'], 3)} at "
              f"0.8 f_c and {fmt(f['nu_peak'], 3)} at the peak.",
              f"- **Fig 4.17.** The thesis: {THESIS_SAYS['4.17']}. Ours: the pairs' radial "
              f"strains spread by {fmt(100 * f['pair_spread_04'], 3)} % of their mean at "
              f"0.4 f_c and by {fmt(100 * f['pair_spread_peak'], 3)} % at the peak.", "",
              f"![Fig 4.22]({rel}/bond_orientation.png)", ""]
    lines += otable
    fewer = o["across_at_peak"] < o["across_before"]
    lines += ["", f"- **Fig 4.22.** The thesis: {THESIS_SAYS['4.22']}. Ours: the largest "
              f"change of a bin's share from before loading to the peak is "
              f"{o['largest_change']:+.1f} percentage points ({o['bin_of_largest_change']} "
              f"degrees; the intact bonds counted at the peak). The bonds inclined 60-90 "
              f"degrees to the axis (across it) are {o['across_before']:.1f} % before "
              f"loading and {o['across_at_peak']:.1f} % of the intact ones at the peak"
              + (": more of them than of the others broke." if fewer else "."), ""]
    return lines


#: the largest difference between the two rates' secants that the page reads as the same
#: start of loading (the E_c(0.4) band of the studies' strength draws is about 2 %)
RATE_BAND = 0.05
#: the strains at which the start-of-loading table reads the curves, as fractions of the
#: strain the runs went to (2.5e-5 to 3e-4 for the page's 3e-4)
INITIAL_AT = (1 / 12, 1 / 6, 1 / 3, 2 / 3, 1.0)


def fluctuation(strain, stress, low: float, high: float) -> float:
    """How far the secant modulus goes up and down between strains ``low`` and ``high``:
    its total variation over its net change (1 for a curve that only rises or only falls;
    NaN with fewer than three samples there)."""
    eps = np.asarray(strain, float)
    E = secant_modulus(eps, stress)
    k = np.flatnonzero((eps >= low) & (eps <= high) & np.isfinite(E))
    if k.size < 3:
        return float("nan")
    net = abs(E[k[-1]] - E[k[0]])
    tv = float(np.sum(np.abs(np.diff(E[k]))))
    return tv / net if net > 0 else float("inf")


def _at_strain(eps: np.ndarray, y: np.ndarray, e: float) -> float:
    """``y`` interpolated at strain ``e`` between the samples around its first crossing
    (NaN where the curve does not reach ``e``)."""
    ok = np.isfinite(y)
    k = np.flatnonzero(ok & (eps >= e))
    if k.size == 0:
        return float("nan")
    j = np.flatnonzero(ok[:k[0]])
    if j.size == 0 or eps[k[0]] == eps[j[-1]]:
        return float(y[k[0]])
    a, b = j[-1], k[0]
    return float(y[a] + (y[b] - y[a]) * (e - eps[a]) / (eps[b] - eps[a]))


def initial_section(res: StudyResults, fig_dir: Path | None, rel: str) -> list[str]:
    """Fig 4.18: the secant modulus and nu at the start of loading at each rate of
    :data:`dem.lab.studies.INITIAL_RATES`; empty until both runs are cached."""
    runs = res.plan.initial
    rows = {rate: res.rows.get(r) for rate, r in runs.items()}
    if not rows or any(row is None or "curve_strain" not in row for row in rows.values()):
        return []
    curves, fluct = {}, {}
    upto = min(float(row.get("until_strain", INITIAL_STRAIN)) for row in rows.values())
    at = [round(f * upto, 12) for f in INITIAL_AT]
    head = "| axial strain | " + " | ".join(
        f"secant (GPa), {rate:g} /s | nu, {rate:g} /s" for rate in rows) + " |"
    table = [head, "|---|" + "---|---|" * len(rows)]
    data = {}
    for rate, row in rows.items():
        eps = np.asarray(row["curve_strain"], float)
        sig = 1e6 * np.asarray(row["curve_stress_MPa"], float)
        rad = np.asarray(row["curve_radial_strain"], float)
        per_plate = 1e3 * rate * SIZES[res.plan.size][1] / 2  # mm/s
        curves[f"{rate:g} /s ({per_plate:.3g} mm/s per plate)"] = (eps, sig, rad)
        data[rate] = (eps, secant_modulus(eps, sig), poisson_ratio(eps, rad))
        fluct[rate] = fluctuation(eps, sig, 0.1 * at[2], at[2])
    for e in at:
        cells = []
        for rate in rows:
            eps, E, nu = data[rate]
            cells += [fmt(_at_strain(eps, E, e) / 1e9), fmt(_at_strain(eps, nu, e), 3)]
        table.append(f"| {e:g} | " + " | ".join(cells) + " |")
    if fig_dir is not None:
        plot_initial_moduli(curves, fig_dir / "initial_moduli.png", upto=upto)
    rates = list(rows)
    fast, slow = max(rates), min(rates)
    ratios = np.array([_at_strain(data[slow][0], data[slow][1], e)
                       / _at_strain(data[fast][0], data[fast][1], e) - 1 for e in at[1:]])
    apart = float(np.max(np.abs(ratios))) if np.all(np.isfinite(ratios)) else float("nan")
    lines = ["## 4.6 The start of loading at two loading rates (Fig 4.18)", "",
             f"The reference run's packing and strength draw, loaded to {upto:g} "
             "strain at " + " and ".join(
                 f"{r:g} /s ({rows[r]['steps']:,} steps, a sample every "
                 f"{rows[r]['sample_every']:,})" for r in rates)
             + "; the strain is the measured one, which lags the plate travel while the "
             "plates seat. Not part of a plain `dem studies` (the 0.01 /s run alone takes "
             "about as long as 30 of the others): `dem studies --only initial` runs them.",
             "", f"![Fig 4.18]({rel}/initial_moduli.png)", ""]
    lines += table
    same = (f"; from {at[1]:g} strain on, the secant at {slow:g} /s is within "
            f"{100 * apart:.1f} % of that at {fast:g} /s"
            + (", so the soft start of our curve (the plates seating) is not a dynamic "
               "effect of the loading rate." if apart < RATE_BAND else ".")
            if np.isfinite(apart) else ".")
    lines += ["", f"- **Fig 4.18.** The thesis: {THESIS_SAYS['4.18']}. Ours: from "
              f"{0.1 * at[2]:g} to {at[2]:g} strain the secant modulus's "
              "total variation over its net change (1 for a curve that only rises) is "
              + " and ".join(f"{fmt(fluct[r], 3)} at {r:g} /s" for r in rates) + same, ""]
    return lines
