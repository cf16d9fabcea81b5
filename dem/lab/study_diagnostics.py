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
    plot_radial_pairs,
    plot_secant_and_poisson,
    poisson_ratio,
    secant_modulus,
)
from .report_format import fmt
from .studies import StudyResults, has_diagnostics

#: the fractions of f_c on the rising branch at which the table reads the curves
LEVELS = (0.1, 0.2, 0.4, 0.6, 0.8, 1.0)
#: what the thesis says of its Figs 4.16, 4.17 and 4.22 (Section 4.6)
THESIS_SAYS = {
    "4.16": "the secant modulus peaks just after 0.0002 strain, then falls at an "
            "increasing rate as bonds break; Poisson's ratio stays about constant near 0.2, "
            "with a slight rise once the load passes about 40 % of f_c",
    "4.17": "the four pairs' radial strains spread apart as bonds break (the exacerbation "
            "of the radial strain that raises nu past 0.4 f_c)",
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
    ref = res.rows.get(res.plan.reference) if res.plan.reference is not None else None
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
