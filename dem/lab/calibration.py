"""The thesis' calibration procedure (Chapter 6, verification case H).

Everything but the bond Young's modulus ``E_b`` and the mean tensile strength
``S_T`` is fixed (:meth:`BondedMaterial.calibration`: eta 1.1, S_C = 5 S_T,
S_S = S_T...). Two relations, found by sweeps on the specimen, then pick both:

1. ``E_b = c E_c(0.4)`` (thesis: c = 1.55, Eq. 6.3), from an E_b sweep at S_T = 60 MPa;
2. ``f_c = a S_T^2 + b S_T`` (MPa) at two values of E_b (thesis Eqs. 6.4-6.5: 0.0003,
   0.3627 at 34.2 GPa; 0.0002, 0.3273 at 73.6 GPa), from S_T sweeps.

For a target f_c, the Eurocode gives the target E_c, relation 1 gives E_b, each
curve of relation 2 is solved for S_T and the two are interpolated linearly in E_b
(the thesis' "goal seek"). :func:`fit_relations` redoes the sweeps on any specimen,
since the relations belong to a packing; :func:`calibrate` runs the chosen
parameters, reruns the targets a run misses by more than a tolerance with E_b and
S_T scaled by the stiffness and strength ratios, and prints target against
predicted as Table 6.6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..validation import check_positive
from .eurocode import targets
from .parameters import BondedMaterial
from .parametric import parametric_study, run_materials
from .stopping import StopCriteria

#: thesis Table 6.6 (target f_c MPa -> predicted f_c MPa, E_c GPa, eps_c, nu)
TABLE_6_6 = {10: (9.5, 21.8, 0.0005, 0.196), 55: (53.0, 39.3, 0.0015, 0.195),
             100: (100.0, 48.8, 0.0024, 0.201)}


@dataclass(frozen=True)
class Relations:
    """``E_b = eb_per_ec E_c`` and ``f_c = a S_T^2 + b S_T`` (MPa) per E_b (Pa)."""

    eb_per_ec: float
    strength_curves: dict = field(default_factory=dict)  # E_b (Pa) -> (a, b)

    def __post_init__(self):
        check_positive("eb_per_ec", self.eb_per_ec)
        if len(self.strength_curves) < 1:
            raise InputError("Relations need at least one strength curve {E_b: (a, b)}")


THESIS_RELATIONS = Relations(1.55, {34.2e9: (0.0003, 0.3627), 73.6e9: (0.0002, 0.3273)})


def solve_strength(fc_mpa: float, a: float, b: float) -> float:
    """Positive root ``S_T`` (MPa) of ``a S^2 + b S = f_c``."""
    check_positive("target f_c (MPa)", fc_mpa)
    if a == 0:
        return fc_mpa / b
    disc = b * b + 4 * a * fc_mpa
    if disc < 0:
        raise InputError(f"f_c = {fc_mpa:g} MPa is out of reach of f_c = {a:g} S^2 + {b:g} S")
    return (-b + math.sqrt(disc)) / (2 * a)


def choose_parameters(fc: float, relations: Relations = THESIS_RELATIONS,
                      convention: str = "thesis") -> dict[str, float]:
    """Target properties and the chosen ``E_b`` (Pa) and ``S_T`` (Pa) for ``fc`` (Pa)."""
    t = targets(fc, convention)
    E_b = relations.eb_per_ec * t["E_c"]
    ebs = sorted(relations.strength_curves)
    sts = [solve_strength(fc / 1e6, *relations.strength_curves[e]) for e in ebs]
    if len(ebs) == 1:
        S_T = sts[0]
    else:
        # linear in E_b between (and, beyond them, along) the two nearest curves
        k = int(np.clip(np.searchsorted(ebs, E_b) - 1, 0, len(ebs) - 2))
        w = (E_b - ebs[k]) / (ebs[k + 1] - ebs[k])
        S_T = sts[k] + w * (sts[k + 1] - sts[k])
    return {**t, "E_b": E_b, "S_T": 1e6 * S_T}


def fit_relations(specimen, *, eb_values=(20e9, 40e9, 70e9), st_values=(30e6, 90e6, 180e6),
                  eb_curves=(34.2e9, 73.6e9), stop: StopCriteria | None = None,
                  base: BondedMaterial | None = None, processes: int | None = None,
                  log=print) -> tuple[Relations, list[dict]]:
    """Redo the thesis' sweeps on ``specimen``: E_b at S_T = 60 MPa, then S_T at each of
    ``eb_curves``; least-squares fits through the origin. Returns the relations and rows."""
    base = base or BondedMaterial.calibration(E_b=35e9, S_T=60e6)
    stop = stop or StopCriteria(post_peak=0.7, max_strain=0.006)
    log("calibration sweep 1: E_b at S_T = 60 MPa")
    rows1 = parametric_study(specimen, base.with_(S_T=60e6, S_C=300e6, S_S=60e6),
                             {"E_b": list(eb_values)}, stop=stop, processes=processes, log=log)
    ok = [r for r in rows1 if r["status"] == "ok"]
    if not ok:
        raise InputError("every run of the E_b sweep failed: " + rows1[0]["status"])
    eb = np.array([r["E_b"] for r in ok]) / 1e9
    ec = np.array([r["E_c(0.4) (GPa)"] for r in ok])
    c = float(eb @ ec / (ec @ ec))  # E_b = c E_c through the origin
    curves = {}
    rows2 = []
    path = _as_path(specimen)
    for E_b in eb_curves:
        log(f"calibration sweep 2: S_T at E_b = {E_b / 1e9:g} GPa")
        mats = [base.with_(E_b=E_b, S_T=s, S_C=5 * s, S_S=s) for s in st_values]
        rows = run_materials(path, mats, stop, processes=processes)
        for r, s in zip(rows, st_values):
            r.update({"E_b": E_b, "S_T": s})
            log(f"  S_T = {s / 1e6:g} MPa: " + (f"f_c {r['f_c (MPa)']:.2f} MPa"
                                                if r["status"] == "ok" else r["status"]))
        rows2 += rows
        good = [(r["S_T"] / 1e6, r["f_c (MPa)"]) for r in rows if r["status"] == "ok"]
        if len(good) < 2:
            raise InputError(f"the S_T sweep at E_b = {E_b:g} Pa has fewer than 2 good runs")
        s, f = np.array(good).T
        a, b = np.linalg.lstsq(np.column_stack([s**2, s]), f, rcond=None)[0]
        curves[E_b] = (float(a), float(b))
    return Relations(c, curves), rows1 + rows2


def _as_path(specimen) -> str:
    from ..packing import Packing

    if isinstance(specimen, Packing):
        import tempfile

        d = Path(tempfile.mkdtemp())
        specimen.save(d / "specimen.npz")
        return str(d / "specimen.npz")
    return str(specimen)


def misfit(target: dict, predicted: dict) -> float:
    """Largest relative error of f_c and E_c(0.4) (inf for a failed run)."""
    if predicted.get("status") != "ok":
        return math.inf
    return max(abs(predicted["f_c (MPa)"] / (target["f_c"] / 1e6) - 1),
               abs(predicted["E_c(0.4) (GPa)"] / (target["E_c"] / 1e9) - 1))


def refine_parameters(target: dict, predicted: dict) -> dict:
    """Next ``E_b`` and ``S_T`` (Pa) from one run: each scaled by its property's ratio
    target / predicted (the bulk stiffness is proportional to E_b, thesis Section 5.2,
    and f_c close to proportional to S_T; the weak cross terms are left to the next
    round)."""
    ec = target["E_c"] / 1e9 / predicted["E_c(0.4) (GPa)"]
    fc = target["f_c"] / 1e6 / predicted["f_c (MPa)"]
    return {**target, "E_b": target["E_b"] * ec, "S_T": target["S_T"] * fc}


def calibrate(specimen, targets_fc=(10e6, 55e6, 100e6), *, relations: Relations =
              THESIS_RELATIONS, convention: str = "thesis", stop: StopCriteria | None = None,
              base: BondedMaterial | None = None, processes: int | None = None,
              refine: int = 3, tolerance: float = 0.03, log=print) -> list[dict]:
    """Choose E_b and S_T for each target f_c (Pa), run them, return Table 6.6's rows.

    The relations give the first choice; then, up to ``refine`` times, every target
    whose f_c or E_c(0.4) misses by more than ``tolerance`` (relative) is rerun with
    :func:`refine_parameters` (the thesis' goal seek, checked by a run each time). Each
    row keeps the best run (``target`` holds the E_b and S_T used, ``rounds`` the runs
    made for it); ``refine=0`` reports the relations' choice alone."""
    check_positive("tolerance", tolerance)
    if int(refine) < 0:
        raise InputError(f"refine = {refine} must be >= 0 (rounds of reruns)")
    stop = stop or StopCriteria(post_peak=0.7, max_strain=0.006)
    chosen = [choose_parameters(fc, relations, convention) for fc in targets_fc]
    base = base or BondedMaterial.calibration(E_b=35e9, S_T=60e6)
    path = _as_path(specimen)
    best: list[dict | None] = [None] * len(chosen)
    todo = list(range(len(chosen)))
    for rnd in range(int(refine) + 1):
        for k in todo:
            c = chosen[k]
            log(f"{'first choice' if rnd == 0 else f'round {rnd}'}: target f_c "
                f"{c['f_c'] / 1e6:g} MPa: E_b = {c['E_b'] / 1e9:.2f} GPa, S_T = S_S = "
                f"{c['S_T'] / 1e6:.2f} MPa, S_C = {5 * c['S_T'] / 1e6:.1f} MPa")
        mats = [base.with_(E_b=chosen[k]["E_b"], S_T=chosen[k]["S_T"],
                           S_C=5 * chosen[k]["S_T"], S_S=chosen[k]["S_T"]) for k in todo]
        results = run_materials(path, mats, stop, processes=processes)
        nxt = []
        for k, r in zip(todo, results):
            err = misfit(chosen[k], r)
            if best[k] is None or err < best[k]["misfit"]:
                best[k] = {"target": chosen[k], "predicted": r, "misfit": err}
            best[k]["rounds"] = rnd + 1
            if err > tolerance and math.isfinite(err):
                chosen[k] = refine_parameters(chosen[k], r)
                nxt.append(k)
        todo = nxt
        if not todo:
            break
    return best


def flat_rows(rows: list[dict]) -> list[dict]:
    """:func:`calibrate`'s rows as flat records (thesis units): the target, the inputs
    chosen, the runs made for it and the run's results (``calibration.csv``)."""
    return [{"target f_c (MPa)": r["target"]["f_c"] / 1e6,
             "target E_c (GPa)": r["target"]["E_c"] / 1e9,
             "target eps_c": r["target"]["eps_c"], "E_b (GPa)": r["target"]["E_b"] / 1e9,
             "S_T (MPa)": r["target"]["S_T"] / 1e6, "runs": r.get("rounds", 1),
             **r["predicted"]} for r in rows]


def markdown_table(flat: list[dict]) -> list[str]:
    """Markdown lines of the calibrated targets (:func:`flat_rows`' records, or
    ``calibration.csv`` read back): the inputs chosen and the results, each against its
    target."""
    lines = ["| target f_c (MPa) | E_b (GPa) | S_T (MPa) | f_c (MPa) | E_c(0.4) (GPa), target "
             "| eps_c, target | nu(0.4) |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in flat:
        t, ec = float(r["target f_c (MPa)"]), float(r["target E_c (GPa)"])
        if r.get("status", "ok") != "ok":
            lines.append(f"| {t:g} | {float(r['E_b (GPa)']):.2f} | {float(r['S_T (MPa)']):.2f} "
                         f"| failed: {r['status']} | | | |")
            continue
        fc, e = float(r["f_c (MPa)"]), float(r["E_c(0.4) (GPa)"])
        lines.append(f"| {t:g} | {float(r['E_b (GPa)']):.2f} | {float(r['S_T (MPa)']):.2f} | "
                     f"{fc:.2f} ({100 * (fc / t - 1):+.1f} %) | {e:.2f} "
                     f"({100 * (e / ec - 1):+.1f} %), {ec:.2f} | {float(r['eps_c']):.5f}, "
                     f"{float(r['target eps_c']):.5f} | {float(r['nu(0.4)']):.3f} |")
    return lines


def format_table_6_6(rows: list[dict]) -> str:
    """Target against predicted, as thesis Table 6.6 (with the thesis' predictions)."""
    lines = [f"{'case':<5}{'parameter':<22}{'target':>9}{'predicted':>11}{'% error':>9}"
             f"{'thesis':>9}"]
    for n, row in enumerate(rows, 1):
        t, p = row["target"], row["predicted"]
        th = TABLE_6_6.get(round(t["f_c"] / 1e6))
        if p.get("status") != "ok":
            lines.append(f"{n:<5}FAILED: {p.get('status')}")
            continue
        items = [("f_c (MPa)", t["f_c"] / 1e6, p["f_c (MPa)"], th and th[0]),
                 ("E_c(0.4) (GPa)", t["E_c"] / 1e9, p["E_c(0.4) (GPa)"], th and th[1]),
                 ("eps_c", t["eps_c"], p["eps_c"], th and th[2]),
                 ("nu(0.4)", float("nan"), p["nu(0.4)"], th and th[3])]
        for name, tv, pv, thv in items:
            err = 100 * (pv / tv - 1) if tv == tv else float("nan")
            lines.append(f"{n:<5}{name:<22}{tv:9.4g}{pv:11.4g}"
                         f"{err:9.1f}{(thv if thv is not None else float('nan')):9.4g}")
    return "\n".join(lines)
