"""Case G's five-seed tables from ``bulk_properties.csv`` (what ``dem compress --seeds N``
writes): one row per strength seed, their mean (CoV) and Table 4.6 beside them, as
markdown. The tables the documentation quotes are these, rendered from the committed
records of the benchmarks' ``case_g`` section, so a quoted figure cannot drift from the
run it came from.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..errors import InputError
from .thesis_data import thesis_reference

_REF = thesis_reference()
#: Table 4.6 (the thesis' five runs): mean and CoV (%), from the thesis' data file
TABLE_4_6 = {label: (_REF[key], _REF[f"{key}_cov_pct"]) for label, key in (
    ("f_c (MPa)", "f_c"), ("eps_c", "eps_c"), ("E_c(0.4) (GPa)", "E_c"), ("nu(0.4)", "nu"))}
#: the thesis' broken shares, residual and failure mode (Section 4.6)
THESIS_REST = ("3.7 / 16-18 / 35", "10", "almost all")

COLUMNS = ("f_c (MPa)", "eps_c", "E_c(0.4) (GPa)", "nu(0.4)", "broken at 0.4 f_c (%)",
           "broken at f_c (%)", "broken at end (%)", "residual (MPa)", "tension share (%)",
           "failure plane (deg)")


def read_rows(path: str | Path) -> list[dict[str, float]]:
    """The seeds' rows of a ``bulk_properties.csv``, each column as a float."""
    with open(path, newline="") as fh:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    if not rows:
        raise InputError(f"{path}: no seed rows")
    missing = [c for c in COLUMNS if c not in rows[0]]
    if missing:
        raise InputError(f"{path}: no column {', '.join(map(repr, missing))}")
    return rows


def _mean_cov(rows: Sequence[Mapping[str, float]], key: str) -> tuple[float, float]:
    # as dem.lab.measures.summarise computes it, over rows read back from a table file
    v = np.array([r[key] for r in rows], float)
    m = float(np.mean(v))
    cov = float(100 * np.std(v, ddof=1) / abs(m)) if v.size > 1 and m != 0 else math.nan
    return m, cov


def _broken(rows: Sequence[Mapping[str, float]]) -> str:
    """The mean shares of bonds broken at 0.4 f_c, at f_c and at the end (%)."""
    return " / ".join(f"{_mean_cov(rows, k)[0]:{f}}" for k, f in (
        ("broken at 0.4 f_c (%)", ".2f"), ("broken at f_c (%)", ".1f"),
        ("broken at end (%)", ".1f")))


def _cov(c: float) -> str:
    return f"{c:.2f}" if math.isfinite(c) else "-"


def _plane(v: float) -> str:
    return "-" if not math.isfinite(v) else f"{v:.0f}"


def seeds_table(rows: Sequence[Mapping[str, float]]) -> list[str]:
    """Markdown lines: each seed, the mean (CoV %) and Table 4.6."""
    lines = ["| seed | f_c (MPa) | eps_c | E_c(0.4) (GPa) | nu(0.4) | broken at 0.4 f_c / "
             "f_c / end (%) | residual (MPa) | tension (%) | failure plane (deg) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['seed']:.0f} | {r['f_c (MPa)']:.2f} | {r['eps_c']:.6f} | "
                     f"{r['E_c(0.4) (GPa)']:.2f} | {r['nu(0.4)']:.3f} | "
                     f"{r['broken at 0.4 f_c (%)']:.2f} / {r['broken at f_c (%)']:.1f} / "
                     f"{r['broken at end (%)']:.1f} | {r['residual (MPa)']:.1f} | "
                     f"{r['tension share (%)']:.1f} | {_plane(r['failure plane (deg)'])} |")
    mc = {k: _mean_cov(rows, k) for k in COLUMNS}
    lines.append(f"| mean (CoV %) | {mc['f_c (MPa)'][0]:.2f} ({_cov(mc['f_c (MPa)'][1])}) | "
                 f"{mc['eps_c'][0]:.6f} ({_cov(mc['eps_c'][1])}) | "
                 f"{mc['E_c(0.4) (GPa)'][0]:.2f} ({_cov(mc['E_c(0.4) (GPa)'][1])}) | "
                 f"{mc['nu(0.4)'][0]:.3f} ({_cov(mc['nu(0.4)'][1])}) | "
                 f"{_broken(rows)} | {mc['residual (MPa)'][0]:.1f} | "
                 f"{mc['tension share (%)'][0]:.1f} | |")
    t = TABLE_4_6
    lines.append(f"| thesis, Table 4.6 | {t['f_c (MPa)'][0]:.2f} ({t['f_c (MPa)'][1]:.2f}) | "
                 f"{t['eps_c'][0]:.6f} ({t['eps_c'][1]:.2f}) | "
                 f"{t['E_c(0.4) (GPa)'][0]:.2f} ({t['E_c(0.4) (GPa)'][1]:.2f}) | "
                 f"{t['nu(0.4)'][0]:.3f} ({t['nu(0.4)'][1]:.2f}) | {THESIS_REST[0]} | "
                 f"{THESIS_REST[1]} | {THESIS_REST[2]} | |")
    return lines


def _diff(m: float, key: str) -> str:
    return f"{100 * (m / TABLE_4_6[key][0] - 1):+.1f} %"


def summary_table(small: Sequence[Mapping[str, float]],
                  thesis_size: Sequence[Mapping[str, float]]) -> list[str]:
    """Markdown lines: both specimens' five-seed means (CoV) beside Table 4.6, the
    thesis-size one with its difference from the thesis."""
    lines = ["| | 50 x 100 mm, 5 seeds: mean (CoV) | 100 x 200 mm, 5 seeds: mean (CoV) | "
             "thesis Table 4.6 |", "| --- | --- | --- | --- |"]
    for key, label, fmt in (("f_c (MPa)", "f_c (MPa)", ".2f"), ("eps_c", "eps_c", ".5f"),
                            ("E_c(0.4) (GPa)", "E_c(0.4) (GPa)", ".2f"),
                            ("nu(0.4)", "nu(0.4)", ".3f")):
        (ms, cs), (mt, ct) = _mean_cov(small, key), _mean_cov(thesis_size, key)
        tm, tc = TABLE_4_6[key]
        lines.append(f"| {label} | {ms:{fmt}} ({_cov(cs)} %) | {mt:{fmt}} ({_cov(ct)} %), "
                     f"{_diff(mt, key)} | {tm:{fmt}} ({tc:.2f} %) |")
    lines.append(f"| broken at 0.4 f_c / f_c / end | {_broken(small)} % | "
                 f"{_broken(thesis_size)} % | {THESIS_REST[0]} % |")
    lines.append(f"| failed in tension | {_mean_cov(small, 'tension share (%)')[0]:.1f} % | "
                 f"{_mean_cov(thesis_size, 'tension share (%)')[0]:.1f} % | {THESIS_REST[2]} |")
    lines.append(f"| residual stress (MPa) | {_mean_cov(small, 'residual (MPa)')[0]:.1f} | "
                 f"{_mean_cov(thesis_size, 'residual (MPa)')[0]:.1f} | about {THESIS_REST[1]} |")
    return lines


__all__ = ["COLUMNS", "TABLE_4_6", "read_rows", "seeds_table", "summary_table"]
