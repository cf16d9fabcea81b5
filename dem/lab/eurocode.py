"""Eurocode 2 (EN 1992-1-1, 3.1) beside the DEM curve (spec section 9, thesis 4.2 and 6.2).

The code relates the mean strength ``f_c`` (MPa) to the secant modulus
``E_cm = 22 (f_c/10)^0.3`` GPa and the strain at peak ``eps_c1 = 0.7 f_c^0.31 / 1000``
(capped at 0.0028), and gives the curve ``sigma/f_c = (k n - n^2)/(1 + (k - 2) n)``,
``n = eps/eps_c1``, ``k = 1.05 E_cm eps_c1 / f_c`` (:func:`dem.io.plots.eurocode2_curve`).

The thesis' targets (Tables 6.1 and 6.5: 22.0, 38.8 and 47.4 GPa; 0.0014, 0.0024
and 0.0029 for 10, 55 and 100 MPa) follow from the cube root, ``22 (f_c/10)^(1/3)``
(its equations 4.6, 5.2 and 6.1), without the strain cap; :func:`targets` offers both
conventions.

Three ways to draw the curve through the DEM's own peak (``f_c``, ``eps_c``), each
labelled in the plots (:func:`constructions`):

- ``"thesis"``, the thesis' Figure 4.15: ``k = E_cm / E_f``, ``E_f = f_c / eps_c`` the
  secant at failure, ``E_cm = 22 (f_c/10)^(1/3)`` GPa (31.92 GPa and k = 1.28 for its
  run 3: 30.54 MPa at 0.00122); the thesis compares the DEM's E_c(0.4) with that E_cm;
- ``"en1992"``, EN 1992-1-1 equation 3.14 through the same peak: ``k = 1.05 E_cm eps_c /
  f_c`` with the code's ``E_cm = 22 (f_c/10)^0.3`` GPa;
- ``"dem"``, built from the DEM's own ``E_c(0.4)``: ``k = E_c(0.4) eps_c / f_c``. It sits
  on the DEM curve at 0.4 f_c by construction, so it hides the pre-peak curvature
  deficit that the other two show.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.figures import pyplot, save_figure
from ..io.plots import eurocode2_curve, eurocode2_parameters
from ..validation import check_positive
from .thesis_data import thesis_reference

CONVENTIONS = ("ec2", "thesis")
CONSTRUCTIONS = ("thesis", "en1992", "dem")
#: ACI 318 (thesis equation 5.3): E_c = 4700 sqrt(f_c) MPa
ACI_COEFFICIENT = 4.7e9  # Pa per sqrt(MPa)
#: The thesis' own points: its reference (Table 4.6, mean of five seeds) and its lambda
#: study (Table 5.10: lambda 0.25, 0.5, 0.75, 1.0, 1.2), as (f_c MPa, E_c(0.4) GPa).
THESIS_REFERENCE = (thesis_reference()["f_c"], thesis_reference()["E_c"])
THESIS_LAMBDA_STUDY = ((1.3, 1.2), (5.6, 5.9), (15.0, 14.9), (30.5, 28.5), (49.6, 42.4))


def modulus_thesis(fc: float) -> float:
    """The thesis' EC2 modulus ``22 (f_c/10)^(1/3)`` GPa (equations 4.6, 5.2, 6.1), in Pa, for
    ``fc`` in Pa."""
    check_positive("fc (Pa)", fc)
    return 22e9 * (fc / 10e6) ** (1.0 / 3.0)


def modulus_en1992(fc: float) -> float:
    """EN 1992-1-1 Table 3.1: ``E_cm = 22 (f_cm/10)^0.3`` GPa, in Pa, for ``fc`` in Pa."""
    check_positive("fc (Pa)", fc)
    return 22e9 * (fc / 10e6) ** 0.3


def modulus_aci(fc: float) -> float:
    """ACI 318 (thesis equation 5.3): ``E_c = 4.7 sqrt(f_c)`` GPa, in Pa, for ``fc`` in Pa."""
    check_positive("fc (Pa)", fc)
    return ACI_COEFFICIENT * np.sqrt(fc / 1e6)


def secant_at_04(k: float, fc: float, eps_c: float) -> float:
    """Secant modulus at 0.4 f_c of the curve ``(k n - n^2)/(1 + (k - 2) n)`` through
    (``eps_c``, ``fc``): the smaller root of ``n^2 - (0.6 k + 0.8) n + 0.4 = 0``. NaN for
    ``k < 1``, where the curve falls to zero before its peak (no concrete curve)."""
    check_positive("k", k)
    check_positive("fc", fc)
    check_positive("eps_c", eps_c)
    if k < 1.0:
        return float("nan")
    b = 0.6 * k + 0.8
    n = 0.5 * (b - np.sqrt(b * b - 1.6))
    return float(0.4 * fc / (n * eps_c))


def constructions(fc: float, eps_c: float, E_c04: float) -> dict[str, dict]:
    """The three EC2 curves through the peak (``fc`` Pa, ``eps_c``) of a DEM curve whose
    secant at 0.4 f_c is ``E_c04`` (Pa): for each, the modulus it is built from
    (``E``, Pa), ``k``, the curve's own secant at 0.4 f_c (``E_curve04``, Pa), the DEM's
    secant difference from the modulus (``E_c04 / E - 1``) and a plot label."""
    check_positive("E_c04", E_c04)
    Ef = fc / eps_c
    built = {"thesis": (modulus_thesis(fc), 1.0, "22 (f_c/10)^(1/3)"),
             "en1992": (modulus_en1992(fc), 1.05, "22 (f_c/10)^0.3"),
             "dem": (E_c04, 1.0, "the DEM's E_c(0.4)")}
    out = {}
    for name, (E, factor, rule) in built.items():
        k = factor * E / Ef
        lead = {"thesis": "EC2 as thesis Fig 4.15: k = E_cm/E_f",
                "en1992": "EN 1992-1-1 (3.14): k = 1.05 E_cm eps_c/f_c",
                "dem": "EC2 from the DEM's E_c(0.4): k = E_c/E_f"}[name]
        label = (f"{lead}, E_cm = {rule} = {E / 1e9:.2f} GPa, k = {k:.2f}" if name != "dem"
                 else f"{lead} = {k:.2f}")
        out[name] = {"E": E, "k": k, "E_curve04": secant_at_04(k, fc, eps_c),
                     "secant_difference": E_c04 / E - 1.0, "label": label}
    return out


def secant_report(strain, stress) -> str:
    """One line per construction: the DEM's E_c(0.4) against the modulus the EC2 curve is
    built from, as the thesis compared them (its run: 28.47 against 31.92 GPa, -10.8 %)."""
    from .measures import bulk_properties

    b = bulk_properties(strain, stress)
    lines = [f"Eurocode 2 through the DEM peak ({b.f_c / 1e6:.2f} MPa at {b.eps_c:.5f}): "
             f"DEM E_c(0.4) = {b.E_c04 / 1e9:.2f} GPa"]
    for name, c in constructions(b.f_c, b.eps_c, b.E_c04).items():
        if name == "dem":
            continue
        lines.append(f"  {name:<7} E_cm {c['E'] / 1e9:6.2f} GPa, k {c['k']:.3f}: DEM secant "
                     f"{100 * c['secant_difference']:+.1f} % (curve's own secant at 0.4 f_c "
                     f"{c['E_curve04'] / 1e9:.2f} GPa)")
    return "\n".join(lines)


def targets(fc: float, convention: str = "ec2") -> dict[str, float]:
    """``E_c`` (Pa) and ``eps_c`` a concrete of mean strength ``fc`` (Pa) should show.

    ``"ec2"``: ``22 (f_c/10)^0.3`` GPa and ``eps_c1`` capped at 0.0028 (the code);
    ``"thesis"``: ``22 (f_c/10)^(1/3)`` GPa, uncapped (reproduces Table 6.5).
    """
    check_positive("fc (Pa)", fc)
    if convention not in CONVENTIONS:
        raise InputError(f"convention = {convention!r} is not one of {CONVENTIONS}")
    f = fc / 1e6
    if convention == "ec2":
        p = eurocode2_parameters(f)
        return {"f_c": fc, "E_c": 1e6 * p["E_cm"], "eps_c": p["eps_c1"]}
    return {"f_c": fc, "E_c": 22e9 * (f / 10.0) ** (1.0 / 3.0), "eps_c": 0.7 * f**0.31 / 1e3}


def thesis_k(E_c: float, fc: float, eps_c: float) -> float:
    """The thesis' shape factor ``k = E_c / E_f``, ``E_f = f_c / eps_c`` (any consistent units)."""
    check_positive("E_c", E_c)
    check_positive("fc", fc)
    check_positive("eps_c", eps_c)
    return float(E_c * eps_c / fc)


def normalised_curve(n: np.ndarray, k: float) -> np.ndarray:
    """``sigma/f_c = (k n - n^2)/(1 + (k - 2) n)`` at ``n = eps/eps_c``; NaN where negative
    and past ``n = k``, where the descending branch reaches zero (beyond it, for ``k < 2``,
    lies the pole at ``n = 1/(2 - k)`` and a second, meaningless positive branch)."""
    n = np.asarray(n, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (k * n - n**2) / (1.0 + (k - 2.0) * n)
    return np.where((s >= 0) & (n >= 0) & (n <= k), s, np.nan)


def ec2_comparison(strain, stress) -> dict[str, float]:
    """The DEM curve's f_c, E_c(0.4) and eps_c against EC2's for the same strength, and the
    shape factors and secant differences of :func:`constructions`."""
    from .measures import bulk_properties

    b = bulk_properties(strain, stress)
    t = targets(b.f_c)
    c = constructions(b.f_c, b.eps_c, b.E_c04)
    return {"f_c_MPa": b.f_c / 1e6, "E_c04_GPa": b.E_c04 / 1e9, "E_cm_GPa": t["E_c"] / 1e9,
            "E_ratio": b.E_c04 / t["E_c"], "eps_c": b.eps_c, "eps_c1": t["eps_c"],
            "eps_ratio": b.eps_c / t["eps_c"], "k_dem": c["dem"]["k"],
            "k_ec2": 1.05 * t["E_c"] * t["eps_c"] / b.f_c,
            "E_cm_thesis_GPa": c["thesis"]["E"] / 1e9, "k_thesis": c["thesis"]["k"],
            "secant_difference_thesis": c["thesis"]["secant_difference"],
            "k_en1992_at_dem_peak": c["en1992"]["k"],
            "secant_difference_en1992": c["en1992"]["secant_difference"]}


def _dem_curve(strain, stress, m: int = 0):
    from .measures import bulk_properties

    eps, sig = np.asarray(strain, float), np.asarray(stress, float)
    b = bulk_properties(eps, sig)
    if not (b.f_c > 0 and b.eps_c > 0):
        raise InputError(f"result {m} has no positive peak to normalise by")
    return eps, sig, b


def _through_zero(n: np.ndarray, k: float) -> np.ndarray:
    """``n`` with ``n = k`` added inside its range, so a drawn curve reaches its zero."""
    return np.sort(np.append(n, k)) if n[0] <= k <= n[-1] else n


def plot_normalised(results: Sequence, path: str | Path, *, labels: Sequence[str] | None = None,
                    title: str = "Normalised stress-strain against Eurocode 2") -> Path:
    """``sigma/f_c`` against ``eps/eps_c`` for each result (objects with ``strain`` and
    ``stress`` arrays), two EC2 curves for the first result (the thesis' construction of
    Figure 4.15, ``k = E_cm/E_f`` with ``E_cm = 22 (f_c/10)^(1/3)``, and the one built from
    the DEM's own E_c(0.4)), and the three zones of thesis Figure 4.4 on the thesis'
    curve: up to 0.4 f_c (near-elastic), 0.4 f_c to the peak (bond cracking), beyond the
    peak (crack network and softening)."""
    if not results:
        raise InputError("plot_normalised needs at least one result")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    first = None
    for m, res in enumerate(results):
        eps, sig, b = _dem_curve(res.strain, res.stress, m)
        first = first or b
        lab = labels[m] if labels else ("DEM" if len(results) == 1 else f"DEM {m + 1}")
        ax.plot(eps / b.eps_c, sig / b.f_c, lw=1.6, label=lab)
    c = constructions(first.f_c, first.eps_c, first.E_c04)
    n = np.linspace(0.0, 2.5, 400)
    for name, style in (("thesis", dict(color="k", ls="--", lw=1.2)),
                        ("dem", dict(color="0.45", ls=":", lw=1.4))):
        nk = _through_zero(n, c[name]["k"])
        ax.plot(nk, normalised_curve(nk, c[name]["k"]), label=c[name]["label"], **style)
    # three zones: eps/eps_c where the thesis' curve reaches 0.4 on its ascending branch, 1
    n04 = 0.4 * first.f_c / (c["thesis"]["E_curve04"] * first.eps_c)
    zones = ((0.0, n04, "zone 1", 0.95, "near elastic, to 0.4 f_c: few bond cracks"),
             (n04, 1.0, "zone 2", 0.88, "bond cracks grow in number and size, to the peak"),
             (1.0, 2.5, "zone 3", 0.80, "after the peak: cracks join (thesis Fig 4.4)"))
    for x0, x1, name, shade, meaning in zones:
        ax.axvspan(x0, x1, color=str(shade), zorder=0, label=f"{name}: {meaning}")
        ax.text(0.5 * (x0 + x1), 1.03, name, ha="center", fontsize=8)
    ax.axhline(0.4, color="0.5", lw=0.6, ls=":", label="0.4 f_c (where E_c(0.4) is taken)")
    ax.set_xlim(0.0, 2.5)
    ax.set_ylim(0.0, 1.1)
    ax.set_xlabel("eps / eps_c")
    ax.set_ylabel("sigma / f_c")
    ax.set_title(title)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7)
    return save_figure(fig, path)


def plot_eurocode_comparison(strain, stress, path: str | Path, *, label: str = "DEM",
                             title: str = "DEM against Eurocode 2 (thesis Figure 4.15)",
                             bulk: tuple[float, float, float] | None = None) -> Path:
    """Thesis Figure 4.15: the DEM stress-strain curve (Pa, contraction positive) with the
    three EC2 curves of :func:`constructions` through its peak, each labelled with its
    ``k`` and modulus, and the DEM's secant at 0.4 f_c against the thesis' ``E_cm``.

    ``bulk``, ``(f_c Pa, eps_c, E_c(0.4) Pa)``, gives the curve's bulk properties where
    they were measured on a finer curve than the one drawn (a run record's decimated
    curve); without it they are measured on ``strain`` and ``stress``."""
    eps, sig, b = _dem_curve(strain, stress)
    if bulk is not None:
        fc, ec, E = (float(v) for v in bulk)
        b = replace(b, f_c=check_positive("bulk f_c", fc),
                    eps_c=check_positive("bulk eps_c", ec), E_c04=check_positive("bulk E_c04", E))
    c = constructions(b.f_c, b.eps_c, b.E_c04)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    ax.plot(1e3 * eps, sig / 1e6, color="C0", lw=1.8, label=label)
    e = np.linspace(0.0, min(2.5 * b.eps_c, float(eps.max())), 300)
    for name, style in (("thesis", dict(color="k", ls="--")),
                        ("en1992", dict(color="C3", ls="-.")),
                        ("dem", dict(color="0.45", ls=":"))):
        nk = _through_zero(e / b.eps_c, c[name]["k"])
        ax.plot(1e3 * b.eps_c * nk, b.f_c / 1e6 * normalised_curve(nk, c[name]["k"]), lw=1.2,
                label=c[name]["label"], **style)
    d = c["thesis"]
    x04 = 1e3 * 0.4 * b.f_c / b.E_c04
    ax.plot([0, x04], [0, 0.4 * b.f_c / 1e6], color="C0", lw=0.8)
    ax.plot([0, 1e3 * 0.4 * b.f_c / d["E"]], [0, 0.4 * b.f_c / 1e6], color="k", lw=0.8)
    ax.annotate(f"secants at 0.4 f_c: DEM {b.E_c04 / 1e9:.2f} GPa, thesis E_cm "
                f"{d['E'] / 1e9:.2f} GPa ({100 * d['secant_difference']:+.1f} %)",
                (0.02, 0.96), xycoords="axes fraction", va="top", fontsize=8)
    ax.set_xlim(0.0, 1e3 * e[-1])
    ax.set_ylim(0.0, 1.15 * b.f_c / 1e6)
    ax.set_xlabel("axial strain (x 1e-3)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title(title)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7)
    return save_figure(fig, path)


def plot_stiffness_strength(points: Sequence[tuple[float, float]], path: str | Path, *,
                            labels: Sequence[str] | None = None,
                            notes: Sequence[str] | None = None, thesis: bool = True,
                            title: str = "Bulk stiffness against strength (thesis Figure "
                                         "5.47)") -> Path:
    """E_c(0.4) against f_c: DEM ``points`` (``(f_c, E_c)`` in Pa) beside EC2 as the thesis
    wrote it (equation 5.2, cube root), EN 1992-1-1's ``22 (f_c/10)^0.3`` and ACI 318's
    ``4.7 sqrt(f_c)`` GPa; with ``thesis`` also the thesis' own reference and lambda-study
    points (Tables 4.6 and 5.10); ``notes``, a short text beside each point."""
    pts = np.asarray(points, float).reshape(-1, 2)
    if pts.shape[0] == 0 or not np.all(np.isfinite(pts)) or np.any(pts <= 0):
        raise InputError("points must be one or more positive, finite (f_c, E_c) pairs (Pa)")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    top = max(60.0, 1.15 * pts[:, 0].max() / 1e6)
    f = np.linspace(1.0, top, 300)
    ax.plot(f, [modulus_thesis(x * 1e6) / 1e9 for x in f], "k--",
            label="EC2 as the thesis (eq 5.2): 22 (f_c/10)^(1/3)")
    ax.plot(f, [modulus_en1992(x * 1e6) / 1e9 for x in f], color="C3", ls="-.",
            label="EN 1992-1-1 Table 3.1: 22 (f_cm/10)^0.3")
    ax.plot(f, [modulus_aci(x * 1e6) / 1e9 for x in f], color="C2", ls=":",
            label="ACI 318 (eq 5.3): 4.7 sqrt(f_c)")
    if thesis:
        lam = np.asarray(THESIS_LAMBDA_STUDY)
        ax.plot(lam[:, 0], lam[:, 1], "s", mfc="none", color="0.4",
                label="thesis DEM, lambda 0.25-1.2 (Table 5.10)")
        ax.plot(*THESIS_REFERENCE, "D", color="0.2", label="thesis DEM reference (Table 4.6)")
    for m, (fc, E) in enumerate(pts):
        lab = labels[m] if labels else (f"DEM, ours ({len(pts)} run{'s' * (len(pts) > 1)})"
                                        if m == 0 else None)
        ax.plot(fc / 1e6, E / 1e9, "o", color="C0", label=lab)
        if notes:
            ax.annotate(notes[m], (fc / 1e6, E / 1e9), xytext=(5, -11),
                        textcoords="offset points", fontsize=7, color="C0")
    ax.set_xlim(0.0, top)
    ax.set_ylim(0.0, None)
    ax.set_xlabel("f_c (MPa)")
    ax.set_ylabel("E_c(0.4) (GPa)")
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=7)
    return save_figure(fig, path)


__all__ = ["ACI_COEFFICIENT", "CONSTRUCTIONS", "CONVENTIONS", "THESIS_LAMBDA_STUDY",
           "THESIS_REFERENCE", "constructions", "ec2_comparison", "eurocode2_curve",
           "eurocode2_parameters", "modulus_aci", "modulus_en1992", "modulus_thesis",
           "normalised_curve", "plot_eurocode_comparison", "plot_normalised",
           "plot_stiffness_strength", "secant_at_04", "secant_report", "targets", "thesis_k"]
