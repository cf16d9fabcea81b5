"""The reference run's Chapter 4 checks on the study pages, from the run records: Table
4.7 (the bulk properties against the accepted ranges for normal-weight concrete),
Eurocode 2 through the DEM peak as the thesis built it (Fig 4.15) beside the code's own
construction and the one from the DEM's E_c(0.4), and Fig 5.47 (E_c(0.4) against f_c
over the eta study, beside EC2 and ACI 318)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .diagnostics import TABLE_4_7, TABLE_4_7_THESIS
from .eurocode import (
    constructions,
    modulus_aci,
    modulus_thesis,
    plot_eurocode_comparison,
    plot_stiffness_strength,
)
from .report_format import fmt, pct
from .studies import StudyResults, make_run

#: the thesis' run 3 (Table 4.7's "DEM simulated" column), as constructions() reads it
THESIS_RUN_3 = (TABLE_4_7_THESIS["f_c (MPa)"] * 1e6, TABLE_4_7_THESIS["eps_c"],
                TABLE_4_7_THESIS["E_c(0.4) (GPa)"] * 1e9)
#: the constructions, in the order and with the names the page gives them
CONSTRUCTIONS = (("thesis", "the thesis' (Fig 4.15): k = E_cm / E_f, E_cm = 22 (f_c/10)^(1/3)"),
                 ("en1992", "EN 1992-1-1 (3.14): k = 1.05 E_cm eps_c / f_c, "
                            "E_cm = 22 (f_c/10)^0.3"),
                 ("dem", "from the DEM's own E_c(0.4): k = E_c(0.4) / E_f"))


def _table_4_7(ref: dict, draws: list[dict]) -> list[str]:
    lines = ["| property | ours (reference run) | ours, mean of "
             f"{len(draws)} strength draws | thesis (run 3) | accepted range | ours inside | "
             "thesis inside |", "|---|---|---|---|---|---|---|"]
    for key, (lo, hi) in TABLE_4_7.items():
        v, th = ref[key], TABLE_4_7_THESIS[key]
        mean = float(np.mean([r[key] for r in draws]))
        lines.append(f"| {key} | {fmt(v)} | {fmt(mean)} | {fmt(th)} | {lo:g}-{hi:g} | "
                     f"{'yes' if lo <= v <= hi else 'no'} | "
                     f"{'yes' if lo <= th <= hi else 'no'} |")
    return lines


def _eurocode_rows(ref: dict) -> list[str]:
    ours = constructions(ref["f_c (MPa)"] * 1e6, ref["eps_c"], ref["E_c(0.4) (GPa)"] * 1e9)
    theirs = constructions(*THESIS_RUN_3)
    lines = ["| construction | E_cm ours (GPa) | k ours | DEM E_c(0.4) against E_cm, ours | "
             "E_cm thesis (GPa) | k thesis | against E_cm, thesis |",
             "|---|---|---|---|---|---|---|"]
    for name, label in CONSTRUCTIONS:
        a, b = ours[name], theirs[name]
        lines.append(f"| {label} | {a['E'] / 1e9:.2f} | {a['k']:.2f} | "
                     f"{pct(a['secant_difference'])} | {b['E'] / 1e9:.2f} | {b['k']:.2f} | "
                     f"{pct(b['secant_difference'])} |")
    return lines


def _fig_5_47(res: StudyResults, fig_dir: Path | None, rel: str) -> list[str]:
    if "eta" not in res.plan.by_study:
        return []
    study = next(s for s in res.plan.studies if s.id == "eta")
    pts, etas = [], []
    for rs, runs in zip(res.run_rows("eta"), res.plan.by_study["eta"], strict=True):
        fc, ec = (rs[0].get(k, np.nan) if rs else np.nan
                  for k in ("f_c (MPa)", "E_c(0.4) (GPa)"))
        if np.isfinite(fc) and np.isfinite(ec) and fc > 0 and ec > 0:
            pts.append((fc * 1e6, ec * 1e9))
            etas.append(dict(runs[0].changes).get("eta", study.reference_value))
    if not pts:
        return []
    name = "stiffness_strength.png"
    if fig_dir is not None:
        plot_stiffness_strength(pts, fig_dir / name,
                                labels=[f"ours, eta {min(etas):g}-{max(etas):g}"]
                                + ["_nolegend_"] * (len(etas) - 1),
                                notes=[f"eta {e:g}" for e in etas],
                                title="Thesis Fig 5.47: E_c(0.4) against f_c over eta")
    lines = ["", "**Fig 5.47**, E_c(0.4) against f_c over the eta study, beside the design "
             "relations the thesis draws (its equations 5.2 and 5.3 as "
             "`dem.lab.eurocode` reads their garbled text):", "",
             f"![Fig 5.47]({rel}/{name})", "",
             "| eta | f_c (MPa) | E_c(0.4) (GPa) | EC2 as the thesis, 22 (f_c/10)^(1/3) (GPa) | "
             "ours against it | ACI 318, 4.7 sqrt(f_c) (GPa) | ours against it |",
             "|---|---|---|---|---|---|---|"]
    for e, (fc, ec) in zip(etas, pts):
        a, b = modulus_thesis(fc), modulus_aci(fc)
        lines.append(f"| {e:g} | {fc / 1e6:.2f} | {ec / 1e9:.2f} | {a / 1e9:.2f} | "
                     f"{pct(ec / a - 1)} | {b / 1e9:.2f} | {pct(ec / b - 1)} |")
    return lines


def reference_section(res: StudyResults, fig_dir: Path | None, rel: str) -> list[str]:
    """The page's section on the reference run: Table 4.7, Fig 4.15's constructions (and
    with ``fig_dir`` their figure) and Fig 5.47; empty where the reference run is not
    cached."""
    size = res.plan.size
    ref = res.rows.get(make_run(size, 0, {}))
    draws = [res.rows[r] for r in res.plan.noise if r in res.rows]
    if ref is None or "curve_strain" not in ref:
        return []
    name = "eurocode.png"
    if fig_dir is not None:
        plot_eurocode_comparison(np.asarray(ref["curve_strain"], float),
                                 1e6 * np.asarray(ref["curve_stress_MPa"], float),
                                 fig_dir / name, label="ours, reference run",
                                 title="Thesis Fig 4.15: the reference run against "
                                       "Eurocode 2",
                                 bulk=(1e6 * ref["f_c (MPa)"], ref["eps_c"],
                                       1e9 * ref["E_c(0.4) (GPa)"]))
    lines = ["## 4.2 The reference run against Table 4.7 and Eurocode 2 (Fig 4.15, Fig 5.47)",
             "",
             "Our reference run (packing 1, strength seed 0) and the thesis' run 3 against "
             "the ranges Table 4.7 accepts for normal-weight concrete:", ""]
    lines += _table_4_7(ref, draws)
    lines += ["", "Eurocode 2's curve through the DEM's own peak, three ways (the modulus "
              "each is built from; the DEM's secant at 0.4 f_c against it is the thesis' "
              "comparison, -10.8 % for its run 3). Only the thesis' and the code's "
              "constructions test the curve's shape before the peak: the third passes "
              "through the DEM curve at 0.4 f_c by construction.", "",
              f"![Fig 4.15]({rel}/{name})", ""]
    lines += _eurocode_rows(ref)
    lines += _fig_5_47(res, fig_dir, rel)
    return lines + [""]
