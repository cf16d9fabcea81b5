"""The study page: our Chapter 5 results beside the thesis', as Markdown and figures.

:func:`write_report` turns :class:`~dem.lab.studies.StudyResults` into one Markdown page
(``thesis-studies.md``) and one figure per study (``studies/<id>.png``): for each study
the thesis' figures and tables it reproduces, our values normalised by our own reference
run beside the thesis' normalised by its own, the difference, and for every statement
the thesis makes on a trend whether ours agrees in direction and shape.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..io.figures import pyplot, save_figure
from .diagnostics import THESIS_BONDS_PER_PARTICLE as THESIS_BPP
from .report_format import fmt as _fmt
from .report_format import pct as _pct
from .studies import EXPENSIVE, SIZES, StudyResults
from .study_diagnostics import diagnostics_section, initial_section
from .study_gaps import gaps_section
from .study_notes import reading, study_notes
from .study_reference import reference_section
from .study_trends import (
    LINEAR_SHARE,
    NO_INFLUENCE,
    NONE_LEVEL,
    agrees,
    band,
    change_over,
    shape,
)
from .thesis_data import ThesisStudy, thesis_reference, thesis_studies

#: metric of a run row and of a thesis table column, with label and unit
METRICS = {"f_c": ("f_c (MPa)", "f_c", "MPa"), "E_c": ("E_c(0.4) (GPa)", "E_c(0.4)", "GPa"),
           "eps_c": ("eps_c", "eps_c", ""), "nu": ("nu(0.4)", "nu(0.4)", ""),
           "tension_share": ("tension share (%)", "tension share", "%"),
           "broken": ("broken at f_c (%)", "broken at f_c", "%"),
           "broken_04": ("broken at 0.4 f_c (%)", "broken at 0.4 f_c", "%"),
           "nu_gauge": ("nu(0.4) gauge", "nu(0.4) with the gauge's axial strain", "")}
#: why a claim's quantity is not judged from the study runs
UNMEASURED = {"residual": "not measured: the study runs stop at 0.8 f_c after the peak",
              "broken_end": "not measured: the count after the peak (the study runs stop "
                            "at 0.8 f_c after the peak)",
              "failure_mode": "not judged here: see the figure's stress-strain curves and "
                              "the tension share",
              "other": "not judged automatically (see the text)"}


def _claim_metric(c) -> str:
    """The metric a claim is about: broken bonds at 0.4 f_c where its text says so, the
    eventual count (after the peak, not measured) where its ``at`` says so."""
    if c.quantity == "broken" and any(t in c.text for t in ("40%", "40 %", "0.4")):
        return "broken_04"
    if c.quantity == "broken" and any(t in c.at for t in ("eventual", "post peak")):
        return "broken_end"
    return c.quantity
#: our row keys for thesis table columns that are counts
COUNTS = {"broken_at_peak": "broken_at_peak",
          "load_carrying_contacts_at_peak": "contacts_at_peak"}
#: the normalised gap allowed at the thesis' parameter values
TOLERANCE = 0.15


def _thesis_norm(study: ThesisStudy, name: str) -> np.ndarray | None:
    """The thesis' column ``name`` over its own value at the reference parameter
    (or its reference run where the table lacks it), at our study's values."""
    col = study.thesis_column(name)
    if col is None:
        return None
    col = np.array(col, float)
    vals = np.array(study.values, float)
    ref = np.nan
    if study.reference_value is not None:
        at = np.flatnonzero(np.isclose(vals, study.reference_value))
        if at.size:
            ref = col[at[0]]
    if not np.isfinite(ref):
        ref = thesis_reference().get(name, np.nan)
    return col / ref


class StudyView:
    """One study's results as arrays (ours normalised by our reference run)."""

    def __init__(self, res: StudyResults, study: ThesisStudy):
        self.study = study
        self.res = res
        self.xs, _ = res.series(study.id, METRICS["f_c"][0])
        ref = study.reference_value
        k = np.flatnonzero(np.isclose(self.xs, ref)) if ref is not None else np.array([])
        self.k_ref = int(k[0]) if k.size else None

    def ours(self, metric: str, valid_only: bool = True) -> np.ndarray:
        return self.res.series(self.study.id, METRICS[metric][0], valid_only)[1]

    def ours_norm(self, metric: str, valid_only: bool = True) -> np.ndarray:
        y = self.ours(metric, valid_only)
        return y / y[self.k_ref] if self.k_ref is not None else y / np.nan

    def at_thesis_values(self, y: np.ndarray) -> np.ndarray:
        """``y`` (over our values) at the thesis' values (ours include the reference)."""
        idx = [int(np.flatnonzero(np.isclose(self.xs, v))[0]) for v in self.study.values]
        return y[idx]

    def trend(self, metric: str) -> dict:
        _, cov = self.res.noise(METRICS[metric][0])
        y = self.ours(metric)
        ref = y[self.k_ref] if self.k_ref is not None else np.nanmean(y)
        return shape(self.xs, y, ref, cov)


# ---------------------------------------------------------------------- figures
def plot_study(view: StudyView, path: Path) -> Path:
    """Stress-strain curves and the four bulk properties against the parameter."""
    plt = pyplot()

    s = view.study
    unit = f" ({s.unit})" if s.unit else ""
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.2))
    ax = axes[0, 0]
    cmap = plt.get_cmap("viridis")
    rows = view.res.run_rows(s.id)
    for k, (x, rs) in enumerate(zip(view.xs, rows)):
        if not rs or "curve_strain" not in rs[0]:
            continue  # an unstable run has no curve
        r = rs[0]
        c = cmap(k / max(1, len(view.xs) - 1))
        lw = 2.4 if k == view.k_ref else 1.2
        ax.plot(1e3 * np.array(r["curve_strain"]), r["curve_stress_MPa"], color=c, lw=lw,
                label=f"{x:g}{' (reference)' if k == view.k_ref else ''}")
    ax.set_xlabel("axial strain (10^-3, from plate travel)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title("stress-strain, ours (seed 0)")
    ax.legend(title=f"{s.parameter}{unit}", fontsize=7, title_fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    panels = [("f_c", axes[0, 1]), ("E_c", axes[0, 2]), ("eps_c", axes[1, 0]),
              ("nu", axes[1, 1])]
    for metric, ax in panels:
        key, label, _ = METRICS[metric]
        _, cov = view.res.noise(key)
        y = view.ours_norm(metric)
        if np.isfinite(cov):
            bnd = band(cov)
            ax.axhspan(1 - bnd, 1 + bnd, color="0.85",
                       label=f"no significant change (+/- {100 * bnd:.1f} %)")
        for k, rs in enumerate(view.res.run_rows(s.id)):
            if len(rs) > 1 and view.k_ref is not None:
                ref = view.ours(metric)[view.k_ref]
                ax.plot([view.xs[k]] * len(rs), [r[key] / ref for r in rs], ".", color="C0",
                        alpha=0.4)
        ax.plot(view.xs, y, "o-", color="C0", label=f"ours ({view.res.plan.size} specimen)")
        t = _thesis_norm(s, metric)
        if t is not None:
            src = s.table_source.split(" ")[:2] if s.table_source else ["table"]
            ax.plot(s.values, t, "s--", mfc="none", color="C3",
                    label=f"thesis ({' '.join(src)})")
        ax.set_xlabel(f"{s.parameter}{unit}")
        ax.set_ylabel(f"{label} / reference run's")
        ax.set_title(f"{label}, normalised")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    ax = axes[1, 2]
    ax.plot(view.xs, view.ours("tension_share"), "o-", color="C2",
            label="broken in tension (% of broken, end)")
    ax.set_ylabel("tension share of broken bonds (%), circles", color="C2")
    ax.set_xlabel(f"{s.parameter}{unit}")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(view.xs, view.ours("broken"), "^-", color="C4",
             label="bonds broken at f_c (% of all)")
    ax2.set_ylabel("bonds broken at f_c (% of all bonds), triangles", color="C4")
    ax.set_title("failure: mode and damage")
    figs = ", ".join(s.figures)
    fig.suptitle(f"Thesis {s.section}: {s.title} (thesis Figs {figs}) - "
                 f"ours on the {view.res.plan.size} specimen", fontsize=11)
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)


# ---------------------------------------------------------------------- page
def _study_section(view: StudyView, fig_rel: str) -> tuple[list[str], dict]:
    s = view.study
    unit = f" ({s.unit})" if s.unit else ""
    lines = [f"## {s.section} {s.title} (`{s.id}`)", ""]
    refs = [f"Figs {', '.join(s.figures)}" if s.figures else "",
            f"Tables {', '.join(s.tables)}" if s.tables else ""]
    planned = [float(x) for x in view.xs]
    rows = view.res.run_rows(s.id)
    run = [x for x, rs in zip(planned, rows, strict=True)
           if any("unstable" not in r for r in rs)]
    unstable = [x for x, rs in zip(planned, rows, strict=True)
                if rs and all("unstable" in r for r in rs)]
    missing = [x for x, rs in zip(planned, rows, strict=True) if not rs]
    left = [v for v in s.values if not np.any(np.isclose(planned, v))]
    costly, why = EXPENSIVE.get(s.id, ((), ""))
    note = "".join(f"; {label} {', '.join(f'{v:g}' for v in vs)}"
                   for label, vs in (("went unstable at", unstable),
                                     ("planned but not yet run", missing)) if vs)
    if left:
        note += f"; the thesis' {', '.join(f'{v:g}' for v in left)} not run"
        if all(np.any(np.isclose(costly, v)) for v in left):
            note += f" ({why}; `--all-values` runs it)"
    lines.append(f"Thesis: {'; '.join(r for r in refs if r)}. Values run: "
                 f"{', '.join(f'{v:g}' for v in run) or 'none yet'}{unit}, reference "
                 f"{_fmt(s.reference_value)}{note}."
                 + (f" {s.values_note}" if s.values_note else ""))
    lines += ["", f"![{s.title}]({fig_rel})", ""]
    if s.figure_titles:
        lines.append("The thesis' figures: " + "; ".join(
            f"Fig {n}: {t}" for n, t in zip(s.figures, s.figure_titles)) + ".")
        lines.append("")
    # results table
    head = [f"{s.parameter}{unit}"]
    for m in ("f_c", "E_c", "eps_c", "nu"):
        _, label, u = METRICS[m]
        head += [f"{label}{f' ({u})' if u else ''}", "ours / ref"]
        if s.thesis_column(m) is not None:
            head += ["thesis / ref", "gap"]
    gauge = bool(np.any(np.isfinite(view.ours("nu_gauge", False))))
    if gauge:  # nu read over the middle third, where the plates' end zones do not count
        head += ["nu(0.4), gauge", "ours / ref"]
    extra = [c for c in COUNTS if s.thesis_column(c) is not None]
    for c in extra:
        head += [f"{c} ours", f"{c} thesis"]
    head += ["tension share (%)"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    gaps: list[float] = []
    thesis_x = set(float(v) for v in s.values)
    for k, x in enumerate(view.xs):
        cells = [f"{x:g}" + ("" if float(x) in thesis_x else " (ours only)")]
        above = [r for r in view.res.run_rows(s.id)[k] if r.get("above_critical")]
        for m in ("f_c", "E_c", "eps_c", "nu"):
            y, yn = view.ours(m, False)[k], view.ours_norm(m, False)[k]
            cells += [_fmt(y), _fmt(yn, 3)]
            t = _thesis_norm(s, m)
            if t is not None:
                j = np.flatnonzero(np.isclose(s.values, x))
                tn = t[j[0]] if j.size else np.nan
                gap = yn / tn - 1 if np.isfinite(tn) and np.isfinite(yn) else np.nan
                if np.isfinite(gap) and k != view.k_ref and not above:  # 0 at the ref
                    gaps.append(gap)
                cells += [_fmt(tn, 3), _pct(gap)]
        if gauge:
            cells += [_fmt(view.ours("nu_gauge", False)[k]),
                      _fmt(view.ours_norm("nu_gauge", False)[k], 3)]
        for c in extra:
            ours = [r.get(COUNTS[c]) for r in view.res.run_rows(s.id)[k]]
            j = np.flatnonzero(np.isclose(s.values, x))
            col = s.thesis_column(c)
            cells += [_fmt(ours[0]) if ours else "-", _fmt(col[j[0]]) if j.size else "-"]
        cells.append(_fmt(view.ours("tension_share")[k], 3))
        if above:
            cells[0] += (f" (above our critical step, {above[0]['dt_critical_s']:.2e} s: "
                         "not a valid run)")
        unstable = [r["unstable"] for r in view.res.run_rows(s.id)[k] if "unstable" in r]
        if unstable:
            cells = [cells[0]] + [f"unstable: {unstable[0]}"] + [""] * (len(cells) - 2)
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    if extra:
        lines.append("Counts are whole-specimen numbers, so ours (a smaller specimen) are "
                     "compared by their trend, not their size.")
        lines.append("")
    # claims
    verdicts = []
    if s.claims:
        lines += ["| thesis | says | ours | agrees |", "|---|---|---|---|"]
        for c in s.claims:
            where = f"Fig {c.figure}" if c.figure and not c.figure.startswith("Table") \
                else (c.figure or "text")
            metric = _claim_metric(c)
            if metric in METRICS:
                tr = view.trend(metric)
                ok = agrees(c.direction, tr)
                ours = (f"{tr['direction']}, last/first {_pct(tr['change'])}, spread "
                        f"{100 * tr['spread']:.1f} % (band {100 * tr['band']:.1f} %)")
                flags = [f for f in ("saturating", "peak", "nonlinear") if tr.get(f)]
                if flags:
                    ours += "; " + ", ".join(flags)
                if c.direction == "none":
                    ours += f"; no-influence limit {100 * tr['none_limit']:.1f} %"
                if c.direction == "linear":
                    ours += f"; a straight line explains R^2 = {tr['r2']:.3f}"
                if c.change is not None:
                    over = c.over or (min(s.values), max(s.values))
                    mine = change_over(view.xs, view.ours(metric), over)
                    gap = (1 + mine) / (1 + c.change) - 1
                    ours += (f"; thesis' change {_pct(c.change)} from {over[0]:g} to "
                             f"{over[1]:g}, ours {_pct(mine)}: normalised gap {_pct(gap)}")
                    if s.thesis_column(metric) is None and np.isfinite(gap):
                        gaps.append(gap)  # a stated change is the figure's only number
            else:
                ok, ours = None, UNMEASURED.get(c.quantity, "not measured by this study")
            verdicts.append(ok)
            verdict = 'yes' if ok else ('no' if ok is False else '-')
            if metric == "nu" and ok is False:  # is it the plates' end zones?
                tg = view.trend("nu_gauge")
                if np.isfinite(tg.get("change", np.nan)):
                    ours += (f"; with the gauge's axial strain {tg['direction']}, last/first "
                             f"{_pct(tg['change'])}, spread {100 * tg['spread']:.1f} %")
                    if agrees(c.direction, tg):
                        ours += ": the plates' end zones make the change"
                        verdict = "no (yes with the gauge)"
            text = c.text.replace("|", "/")
            lines.append(f"| {where}: {c.quantity} | {c.direction}: \"{text}\" | {ours} | "
                         f"{verdict} |")
        lines.append("")
    # each page's notes read its own specimen's numbers
    lines += reading(study_notes(size=view.res.plan.size).get(s.id), lines)
    summary = {"id": s.id, "title": s.title, "section": s.section,
               "claims": sum(v is not None for v in verdicts),
               "unjudged": sum(v is None for v in verdicts),
               "agree": sum(v is True for v in verdicts),
               "disagree": sum(v is False for v in verdicts),
               "gaps": len(gaps), "within": sum(abs(g) <= TOLERANCE for g in gaps),
               "max_gap": max(gaps, key=abs, default=float("nan"))}
    return lines, summary


def _save(fig, fig_dir: Path | None, name: str) -> None:
    """Write ``fig`` as ``fig_dir/name`` (90 dpi), or only close it where ``fig_dir`` is
    None (a page written without its figures)."""
    if fig_dir is None:
        pyplot().close(fig)
    else:
        save_figure(fig, fig_dir / name, dpi=90)


def _ratio_section(res: StudyResults, fig_dir: Path | None, rel: str) -> list[str]:
    """Fig 5.33: f_c / S_T against S_T / S_S, from the S_T and S_S studies' runs."""
    have = [sid for sid in ("S_T", "S_S") if sid in res.plan.by_study]
    if len(have) < 2:
        return []
    plt = pyplot()

    pts = []
    for sid in have:
        for rs in res.run_rows(sid):
            for r in rs:
                ch = dict(r["changes"])
                st = ch.get("S_T", 60e6)
                ss = ch.get("S_S", 60e6)
                pts.append((st / ss, st / (r["f_c (MPa)"] * 1e6), sid))
    pts.sort()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for sid, mk in (("S_T", "o"), ("S_S", "s")):
        p = [(x, y) for x, y, s in pts if s == sid]
        ax.plot(*zip(*p), mk, label=f"ours, varying {sid} (the other 60 MPa)")
    ax.axhline(2.0, color="C3", ls="--", label="thesis: about 2 where S_T/S_S < 1")
    ax.axvline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("mean bond tensile / shear strength S_T / S_S (-)")
    ax.set_ylabel("S_T / f_c (-)")
    ax.set_title("Thesis Fig 5.33: bond tensile strength over ultimate strength")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, fig_dir, "ratio_ST_SS.png")
    low = [y for x, y, _ in pts if x < 1.0]
    high = [y for x, y, _ in pts if x > 1.0]
    lines = ["## 5.2 Tensile to shear strength ratio (Fig 5.33)", "",
             f"![Fig 5.33]({rel}/ratio_ST_SS.png)", "",
             "From the S_T and S_S runs. The thesis' text calls the stable value \"the "
             "ultimate strength ... approximately double the mean bond tensile strength\", "
             "but its own reference run has S_T = 60 MPa and f_c = 30.95 MPa: the ratio that "
             "is about 2 is S_T / f_c (1.94), which is what we plot. The thesis finds it "
             "stable while S_T / S_S < 1 (tension dominates) and changing above it (shear "
             "takes over)."]
    if low:
        lines.append(f"Ours: S_T / f_c = {np.mean(low):.2f} (range {min(low):.2f}-"
                     f"{max(low):.2f}) for S_T / S_S < 1"
                     + (f", {np.mean(high):.2f} ({min(high):.2f}-{max(high):.2f}) above"
                        if high else "") + ".")
    return lines + [""]


def _change_cell(v: np.ndarray) -> str:
    """A paired change: the one draw's, or the mean with the range over the draws."""
    if v.size == 0:
        return "-"
    if v.size == 1:
        return _pct(float(v[0]))
    return f"{_pct(float(np.mean(v)))} ({_pct(float(v.min()))} to {_pct(float(v.max()))})"


def _choices_section(res: StudyResults) -> list[str]:
    """What moves f_c: each model choice against the reference run of the same packing
    and strength draw, over the draws the plan pairs it with; with several draws the
    mean change, its range and a paired t-test of f_c's change."""
    from scipy import stats

    if not res.plan.choices:
        return []
    ref = res.rows.get(res.plan.noise[0])
    if ref is None or "f_c (MPa)" not in ref:
        return []
    _, cov = res.noise("f_c (MPa)")
    n = max(len(runs) for runs in res.plan.choices.values())
    draws = ("strength draw (seed 0" if n == 1 else
             f"{n} strength draws, each paired with its own reference run (seed 0")
    lines = ["## What moves f_c: model choices beside the thesis' studies", "",
             f"One change at a time from the reference run, on packing 1 and the same {draws}: "
             f"f_c {ref['f_c (MPa)']:.2f} MPa, E_c(0.4) {ref['E_c(0.4) (GPa)']:.2f} GPa, "
             f"eps_c {ref['eps_c']:.5f}, dt {ref['dt_s']:.0e} s). For scale: f_c varies by "
             f"{100 * cov:.1f} % (CoV) between strength draws on this packing."
             + (" Each change cell is the mean over the draws with its range; p is the "
                "two-sided paired t-test of f_c's change against none, over the draws "
                "whose pair finished (the draws column; from three draws on), and the "
                "broken bonds the mean over the same draws (the time step's row is the "
                "failure's path alone: a change of no physical effect)."
                if n > 1 else ""), "",
             *(["| change | draws | f_c, seed 0 (MPa) | f_c change | p | E_c(0.4) change | "
                "eps_c change | broken at f_c (%) |", "|---|---|---|---|---|---|---|---|"]
               if n > 1 else
               ["| change | f_c (MPa) | f_c change | E_c(0.4) change | eps_c change | "
                "broken at f_c (%) |", "|---|---|---|---|---|---|"])]
    for label, runs in res.plan.choices.items():
        pairs = res.paired(runs, "f_c (MPa)")
        first = res.rows.get(runs[0])
        if not pairs:
            lines.append(f"| {label} | " + ("0 | " if n > 1 else "")
                         + ("unstable" if first else "not run")
                         + (" | | | | | |" if n > 1 else " | | | | |"))
            continue
        ch = {k: res.paired_changes(runs, k) for k in ("E_c(0.4) (GPa)", "eps_c")}
        f = np.array([c for _, c in pairs])
        # two draws give the t-test one degree of freedom: too few to read a p from
        p = (f"{stats.ttest_1samp(f, 0.0).pvalue:.2g}" if f.size >= 3 and np.std(f) > 0
             else "-")
        seed0 = f"{first['f_c (MPa)']:.2f}" if first and "f_c (MPa)" in first else "-"
        broken = np.mean([res.rows[r]["broken at f_c (%)"] for r, _ in pairs])
        rest = (f"{_change_cell(ch['E_c(0.4) (GPa)'])} | {_change_cell(ch['eps_c'])} | "
                f"{broken:.1f} |")
        lines.append(f"| {label} | {f.size} | {seed0} | {_change_cell(f)} | {p} | {rest}"
                     if n > 1 else f"| {label} | {seed0} | {_change_cell(f)} | {rest}")
    return lines + [""]


def _fabric_section(res: StudyResults, fig_dir: Path | None, rel: str) -> list[str]:
    """Table 4.2 beside ours, and Figs 4.8-4.9."""
    if not res.fabric:
        return []
    from .fabric import distribution, plot_fabric, table_4_2

    t = table_4_2()
    names = list(t["specimens"])
    if fig_dir is not None:
        plot_fabric(res.fabric, names, fig_dir / "fabric.png")
    d, h = SIZES[res.plan.size]
    lines = ["## 4.3 Bond fabric of three specimens (Table 4.2, Figs 4.8-4.10)", "",
             f"Our three specimens are {1e3 * d:.0f} x {1e3 * h:.0f} mm cylinders with the "
             "thesis' radii (uniform between its r_min and r_max); the thesis' are "
             "100 x 200 mm, so their particle counts differ by the volume ratio.", "",
             f"![Figs 4.8-4.10]({rel}/fabric.png)", "",
             "| specimen | radii (mm) | particles ours | thesis | r_av (mm) ours | thesis | "
             "porosity ours | thesis | bonds per particle at eta 1.2, ours |",
             "|---|---|---|---|---|---|---|---|---|"]
    for k, (row, name) in enumerate(zip(res.fabric, names)):
        lines.append(f"| {name} | {t['r_min'][k]}-{t['r_max'][k]} | {row['particles']:,} | "
                     f"{t['n_particles'][k]:,} | {row['r_av_mm']:.2f} | {t['r_av'][k]} | "
                     f"{row['porosity']:.3f} | {t['porosity'][k]} | "
                     f"{row['bonds_per_particle']['1.2']:.2f} |")
    etas = list(res.fabric[0]["bonds_per_particle"])
    lines += ["", "Mean bonds per particle against eta (Fig 4.9); the thesis' reference "
              f"specimen has {THESIS_BPP} at eta 1.2:", "",
              "| specimen | " + " | ".join(f"eta {e}" for e in etas) + " |",
              "|---|" + "---|" * len(etas)]
    for row, name in zip(res.fabric, names):
        lines.append(f"| {name} | " + " | ".join(f"{v:.2f}" for v in
                                                 row["bonds_per_particle"].values()) + " |")
    lines += ["", "The distribution of bonds per particle at eta 1.2 (Fig 4.10; the thesis "
              "gives it only as a figure, for its reference specimen):", "",
              "| specimen | mode | standard deviation | particles with 3 bonds or fewer | "
              "with 13 or more |", "|---|---|---|---|---|"]
    for row, name in zip(res.fabric, names):
        share = distribution(row)
        k = np.arange(share.size)
        sd = float(np.sqrt(share @ (k - share @ k) ** 2))
        lines.append(f"| {name} | {int(np.argmax(share))} | {sd:.2f} | "
                     f"{100 * share[:4].sum():.1f} % | {100 * share[13:].sum():.1f} % |")
    return lines + [""]


def _calibration_section(res: StudyResults, fig_dir: Path | None, rel: str) -> list[str]:
    """Figs 6.1-6.2 refitted on our specimen: ``E_b = c E_c(0.4)`` through the origin and
    ``f_c = a S_T^2 + b S_T`` at each E_b, beside the thesis' Eqs 6.3-6.5."""
    from .calibration import THESIS_RELATIONS

    if "cal_E_b" not in res.plan.by_study:
        return []
    plt = pyplot()

    eb, ec = res.series("cal_E_b", "E_c(0.4) (GPa)")
    ok = np.isfinite(ec)
    if ok.sum() < 2:
        return []
    c = float(eb[ok] @ ec[ok] / (ec[ok] @ ec[ok]))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    a1.plot(eb[ok], ec[ok], "o", label="ours")
    line = np.linspace(0, max(eb) * 1.05, 50)
    a1.plot(line, line / c, "-", color="C0", label=f"ours fitted: E_b = {c:.2f} E_c(0.4)")
    a1.plot(line, line / THESIS_RELATIONS.eb_per_ec, "--", color="C3",
            label=f"thesis Eq 6.3: E_b = {THESIS_RELATIONS.eb_per_ec:g} E_c(0.4)")
    a1.set_xlabel("bond Young's modulus E_b (GPa)")
    a1.set_ylabel("bulk secant modulus E_c(0.4) (GPa)")
    a1.set_title("Fig 6.1, refitted")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=8)
    rows = ["| relation | thesis | ours |", "|---|---|---|",
            f"| Eq 6.3: E_b = c E_c(0.4) | c = {THESIS_RELATIONS.eb_per_ec:g} | c = {c:.3f} |"]
    for k, (e_pa, (ta, tb)) in enumerate(sorted(THESIS_RELATIONS.strength_curves.items())):
        sid = f"cal_S_T_{e_pa / 1e9:g}"
        if sid not in res.plan.by_study:
            continue
        st, fc = res.series(sid, "f_c (MPa)")
        good = np.isfinite(fc)
        colour = f"C{k}"
        a2.plot(st[good], fc[good], "o", color=colour, label=f"ours, E_b = {e_pa / 1e9:g} GPa")
        s_line = np.linspace(0, max(st) * 1.05, 50)
        a2.plot(s_line, ta * s_line**2 + tb * s_line, "--", color=colour,
                label=f"thesis: {ta:g} S^2 + {tb:g} S")
        if good.sum() >= 2:
            fa, fb = np.linalg.lstsq(np.column_stack([st[good] ** 2, st[good]]), fc[good],
                                     rcond=None)[0]
            a2.plot(s_line, fa * s_line**2 + fb * s_line, "-", color=colour, lw=0.8)
            rows.append(f"| f_c = a S_T^2 + b S_T (MPa) at E_b = {e_pa / 1e9:g} GPa | "
                        f"a = {ta:g}, b = {tb:g} | a = {fa:.3g}, b = {fb:.4g} |")
    a2.set_xlabel("mean bond tensile strength S_T = S_S = S_C / 5 (MPa)")
    a2.set_ylabel("f_c (MPa)")
    a2.set_title("Fig 6.2, refitted (solid: our fits)")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, fig_dir, "calibration.png")
    return ["## 6.2 The calibration relations refitted (Figs 6.1-6.2, Eqs 6.3-6.5)", "",
            "The thesis' calibration inputs (Tables 6.3-6.4: eta 1.1, E_p 70 GPa, mu_pp 0.5, "
            "S_C = 5 S_T, S_S = S_T, CoV_C 0), its E_b sweep at S_T = 60 MPa and its S_T "
            "sweeps at the two E_b of Eqs 6.4-6.5, on our specimen.", "",
            f"![Figs 6.1-6.2]({rel}/calibration.png)", "", *rows, ""]


ARROW = {"increasing": "up", "decreasing": "down", "none": "none", "peak": "peak",
         "saturating": "saturating", "nonlinear": "nonlinear", "linear": "linear",
         "unknown": "?"}


def _summary_section(res: StudyResults, summary: ThesisStudy) -> list[str]:
    """A summary table of the thesis (5.4, 5.9, 5.11) as a matrix: for each parameter and
    bulk property, the thesis' direction and ours."""
    views: dict[str, StudyView] = {}
    for s in res.plan.studies:  # the Chapter 5 study of a parameter, not a later sweep
        if s.id in res.plan.by_study and not s.id.startswith("cal_"):
            views.setdefault(s.parameter, StudyView(res, s))
    cells: dict[tuple[str, str], str] = {}
    params: list[str] = []
    quantities: list[str] = []
    n_ok = n_all = 0
    for c in summary.claims:
        if c.parameter not in views:
            continue  # a study this run did not include
        if c.parameter not in params:
            params.append(c.parameter)
        if c.quantity not in quantities:
            quantities.append(c.quantity)
        view = views.get(c.parameter)
        metric = _claim_metric(c)
        if view is None or view.k_ref is None or metric not in METRICS:
            cells[(c.parameter, c.quantity)] = f"{ARROW[c.direction]} / -"
            continue
        tr = view.trend(metric)
        ok = agrees(c.direction, tr)
        n_all += ok is not None
        n_ok += ok is True
        ours = ARROW.get(tr["direction"], tr["direction"])
        verdict = "(agrees)" if ok else ("(differs)" if ok is False else "(not run)")
        cells[(c.parameter, c.quantity)] = f"{ARROW[c.direction]} / {ours} {verdict}"
    if not params:
        return []
    lines = [f"## {summary.section} {summary.title} (Table {', '.join(summary.tables)})", "",
             "Each cell: the thesis' direction as its text states it / ours, as the parameter "
             "increases (the table's own symbols are lost in the thesis text). "
             f"{n_ok} of {n_all} agree.", "",
             "| parameter | " + " | ".join(quantities) + " |",
             "|---|" + "---|" * len(quantities)]
    for p in params:
        lines.append(f"| {p} | " + " | ".join(cells.get((p, q), "-") for q in quantities)
                     + " |")
    return lines + [""]


def write_report(res: StudyResults, out: str | Path, *, command: str = "dem studies",
                 figures: bool = True) -> Path:
    """Write ``out/thesis-studies.md`` and, with ``figures``, ``out/studies/*.png`` (at
    thesis size ``thesis-studies-thesis-size.md`` and ``studies-thesis-size/``); return
    the page."""
    out = Path(out)
    suffix = "" if res.plan.size == "small" else f"-{res.plan.size}-size"
    rel = f"studies{suffix}"  # the small specimen's page is the default one
    fig_dir = out / rel if figures else None
    out.mkdir(parents=True, exist_ok=True)
    if fig_dir is not None:
        fig_dir.mkdir(parents=True, exist_ok=True)
    size = res.plan.size
    d, h = SIZES[size]
    ref = thesis_reference()
    body: list[str] = []
    summaries = []
    for s in res.plan.studies:
        if s.id not in res.plan.by_study:
            continue
        view = StudyView(res, s)
        if view.k_ref is None:
            continue
        if fig_dir is not None:
            plot_study(view, fig_dir / f"{s.id}.png")
        lines, summ = _study_section(view, f"{rel}/{s.id}.png")
        body += lines
        summaries.append(summ)
    body += _ratio_section(res, fig_dir, rel)
    body += _choices_section(res)
    body += gaps_section(res, fig_dir, rel, study_notes(size=size).get("gaps"))
    body += _calibration_section(res, fig_dir, rel)
    body = (_fabric_section(res, fig_dir, rel) + reference_section(res, fig_dir, rel)
            + diagnostics_section(res, fig_dir, rel) + initial_section(res, fig_dir, rel)
            + body)
    for s in thesis_studies().values():
        if not s.runnable and s.claims and any(c.parameter for c in s.claims):
            body += _summary_section(res, s)
    noise = {m: res.noise(METRICS[m][0]) for m in ("f_c", "E_c", "eps_c", "nu")}
    spread = {m: res.noise(METRICS[m][0], packings=True) for m in ("f_c", "E_c", "eps_c", "nu")}
    walls = [r.get("wall_s", 0.0) for r in res.rows.values()]
    head = [f"# The thesis' parametric studies beside ours ({size} specimen)", "",
            f"Regenerate with `{command}`; each run is cached, so only runs whose inputs or "
            "model source changed run again. Runs: "
            f"{len(res.rows)} compression tests of a {1e3 * d:.0f} x {1e3 * h:.0f} mm "
            f"cylinder, {sum(walls) / 60:.1f} min of single-thread run time in all "
            f"({_machines(res)}, numba on one thread per run); page written "
            f"{time.strftime('%Y-%m-%d')}. {_sources(res)}", "",
            "Every value is normalised by the run at the thesis' reference parameter value "
            "(ours by ours, the thesis' by its own), so a smaller specimen and a different "
            "packing compare by their trends. Every run of a study uses one packing and one "
            "strength draw (seed 0), so a study compares runs that differ in one input only; "
            "its trend is significant when it moves the result by more than twice the "
            f"coefficient of variation of {len(res.plan.noise)} reference runs with different "
            "strength draws on that packing (or 2 %, whichever is larger). The scatter "
            "between packings is larger and is given for scale. A trend the thesis calls "
            "no significant influence agrees only where our whole series spreads no more "
            f"than pure scatter of that CoV would one time in {1 / NONE_LEVEL:.0f} (the 95th "
            "percentile of the range of as many normal draws) or than "
            f"{100 * NO_INFLUENCE:.0f} % (the thesis' own measure: its Table 5.3's E_c moves "
            "5 % and it calls that not significant), whether or not it has a direction. A "
            "curve is nonlinear where it strays from a straight line by more than the band "
            f"and {100 * LINEAR_SHARE:.0f} % of its spread, linear otherwise. A change the "
            "thesis states in per cent is set beside ours over the same values and counts "
            "with the table values.", "",
            "| reference | f_c (MPa) | E_c(0.4) (GPa) | eps_c | nu(0.4) |", "|---|---|---|---|---|",
            "| thesis (" + thesis_reference_source().split(" (")[0] + ") | "
            + " | ".join(_fmt(ref.get(m)) for m in ("f_c", "E_c", "eps_c", "nu")) + " |",
            f"| ours, mean of {len(res.plan.noise)} strength draws on packing 1 | "
            + " | ".join(_fmt(noise[m][0]) for m in ("f_c", "E_c", "eps_c", "nu")) + " |",
            "| ours, their CoV (sets the significance band) | "
            + " | ".join(f"{100 * noise[m][1]:.1f} %" for m in ("f_c", "E_c", "eps_c", "nu"))
            + " |",
            f"| ours, mean of {len(res.plan.packings)} packings (each its own draw) | "
            + " | ".join(_fmt(spread[m][0]) for m in ("f_c", "E_c", "eps_c", "nu")) + " |",
            "| ours, CoV between packings | "
            + " | ".join(f"{100 * spread[m][1]:.1f} %" for m in ("f_c", "E_c", "eps_c", "nu"))
            + " |", "",
            "## Summary", "",
            "| study | thesis section | trend statements agreeing (of those judged) | "
            "values within "
            f"{100 * TOLERANCE:.0f} % (normalised: table values and stated changes) | "
            "largest gap |", "|---|---|---|---|---|"]
    for s in summaries:
        head.append(f"| [{s['title']}](#{_anchor(s)}) | {s['section']} | "
                    f"{s['agree']} of {s['claims']}"
                    + (f" ({s['unjudged']} not judged)" if s["unjudged"] else "") + " | "
                    + (f"{s['within']} of {s['gaps']}" if s["gaps"] else "no thesis values")
                    + f" | {_pct(s['max_gap']) if s['gaps'] else '-'} |")
    if res.missing:
        only = ",".join(res.missing)
        flag = f" --size {size}" if size != "small" else ""
        head.append(f"Not run yet at this size: {', '.join(res.missing)} "
                    f"(`dem studies --only {only}{flag}`).")
    head.append("")
    page = out / f"thesis-studies{suffix}.md"
    page.write_text("\n".join(head + body) + "\n")
    return page


def _machines(res: StudyResults) -> str:
    """The machines the runs were made on, as their records name them."""
    from collections import Counter

    counts = Counter(r.get("machine", "not recorded") for r in res.rows.values())
    if list(counts) == ["not recorded"]:
        return "machine not recorded in the runs' records"
    return "machine: " + ", ".join(f"{m} ({n} runs)" if len(counts) > 1 else m
                                   for m, n in counts.most_common())


def _sources(res: StudyResults) -> str:
    """Which model source made the runs (a hash of the model's files)."""
    from collections import Counter

    counts = Counter(r.get("code", "?") for r in res.rows.values())
    now = counts.pop(res.code, 0)
    if not counts:
        return f"Every run was made by the present model source (`{res.code}`)."
    parts = ", ".join(f"{n} by `{c}`" for c, n in counts.most_common())
    return (f"{now} runs were made by the present model source (`{res.code}`), "
            f"{sum(counts.values())} by earlier ones ({parts}); `--rerun-stale` runs "
            "those again.")


def _anchor(s: dict) -> str:
    import re

    text = f"{s['section']} {s['title']} ({s['id']})".lower()
    return re.sub(r"[^a-z0-9 _-]", "", text).replace(" ", "-")


def thesis_reference_source() -> str:
    from .thesis_data import thesis_data

    return str(thesis_data().get("reference", {}).get("source", "reference run"))
