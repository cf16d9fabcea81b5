"""The reference case against the thesis on the study pages: the gap in each bulk
property and each candidate cause of it, measured (plates seating, the strain measure,
the packing, the specimen's size and its wall layer, bonds per particle, the model
choices), and what the measured causes leave."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import wall_layer
from .report_format import pct
from .studies import PATH_CHANGE, SIZES, StudyResults
from .study_notes import Note, reading
from .thesis_data import thesis_reference, thesis_studies


def chord_modulus(strain, stress_mpa, low: float = 0.1, high: float = 0.4) -> float:
    """Chord modulus (GPa) between ``low`` and ``high`` f_c on the ascending branch: the
    secant without the strain taken up as the plates seat."""
    e = np.asarray(strain, float)
    sig = np.asarray(stress_mpa, float)
    kp = int(np.argmax(sig))
    fc = sig[kp]

    def at(level: float) -> float:
        k = int(np.argmax(sig[:kp + 1] >= level * fc))
        if k == 0:
            return float(e[0])
        return float(np.interp(level * fc, sig[k - 1:k + 1], e[k - 1:k + 1]))

    return (high - low) * fc / (at(high) - at(low)) / 1e3


def gaps_section(res: StudyResults, fig_dir: Path | None, rel: str, note: Note | None = None
                 ) -> list[str]:
    """The reference case against the thesis: each candidate cause of the gap, measured;
    ``note`` (the page's committed reading of it) closes the section."""
    ref_run = res.plan.noise[0]
    ref = res.rows.get(ref_run)
    if not ref or "f_c (MPa)" not in ref:
        return []
    th = thesis_reference()
    size = res.plan.size
    fc, ec, nu = "f_c (MPa)", "E_c(0.4) (GPa)", "nu(0.4)"
    rows = []
    packs = [res.rows[r] for r in res.plan.packings if r in res.rows and fc in res.rows[r]]
    sec = [r[ec] for r in packs]
    chord = [chord_modulus(r["curve_strain"], r["curve_stress_MPa"]) for r in packs]
    if packs:
        seat = float(np.mean(np.array(sec) / np.array(chord) - 1))
        rows.append(("plates seating (strain taken up below 0.1 f_c)", "secant E_c(0.4) "
                     "against the chord modulus from 0.1 to 0.4 f_c, mean of "
                     f"{len(packs)} packings ({', '.join(f'{c:.1f}' for c in chord)} GPa)",
                     "-", pct(seat), "-"))
        gauge = [r.get("E_c(0.4) gauge (GPa)", float("nan")) for r in packs]
        if np.all(np.isfinite(gauge)):
            # nu(0.4) is the radial strain over the axial one at 0.4 f_c: read with the
            # gauge's axial strain it is nu * E_gauge / E_c, so both move by one factor
            by = float(np.mean(np.array(sec) / np.array(gauge) - 1))
            rows.append(("the strain measure (plate travel, with the end zones)",
                         "E_c(0.4) from a gauge over the middle third against plate travel: "
                         f"{', '.join(f'{g:.1f}' for g in gauge)} GPa; nu(0.4) with the "
                         "gauge's axial strain: "
                         + ", ".join(f"{r['nu(0.4) gauge']:.3f}" for r in packs),
                         "-", pct(by), pct(by)))
        _, cov_f = res.noise(fc, packings=True)
        _, cov_e = res.noise(ec, packings=True)
        _, cov_n = res.noise(nu, packings=True)
        rows.append(("the packing (specimen to specimen)", f"CoV over {len(packs)} packings: "
                     f"E_c(0.4) {', '.join(f'{v:.1f}' for v in sec)} GPa",
                     f"+/- {100 * cov_f:.1f} %", f"+/- {100 * cov_e:.1f} %",
                     f"+/- {100 * cov_n:.1f} %"))
    rows += _path_rows(res)
    rows += _size_rows(res, packs)
    wall = wall_layer.shifts(res)
    if wall:
        rows.append(("the layer at the mould wall", wall_layer.describe(res),
                     *(pct(wall[k]) for k in (fc, ec, nu))))
    bpp_share = float("nan")  # E_c's change with the thesis' bonds per particle
    bpp = ref.get("bonds_per_particle")
    xs, ys = [], []
    if "eta" in res.plan.by_study:
        for rs in res.run_rows("eta"):
            for r in rs:
                if ec in r and 1.05 <= dict(r["changes"]).get("eta", 1.2) <= 1.3:
                    xs.append(r["bonds_per_particle"])
                    ys.append(r[ec])
    if bpp and len(xs) >= 2:
        slope = np.polyfit(xs, ys, 1)[0]
        d = th.get("bonds_per_particle", 9.58) - bpp
        bpp_share = float(slope * d / ref[ec])
        rows.append(("bonds per particle", f"ours {bpp:.2f} against the thesis' "
                     f"{th.get('bonds_per_particle', 9.58):g}; the eta study's slope "
                     f"{slope:.2f} GPa per bond per particle", "-", pct(bpp_share), "-"))
    contact = contact_changes(res)
    for label, (value, base, what, ours, theirs) in contact.items():
        draws = "one draw" if res.plan.seeds == 1 else f"mean of {res.plan.seeds} draws"
        rows.append((label, f"{what} {value:g} against {base:g}, {draws}; the thesis' "
                     "own f_c, E_c(0.4) and nu(0.4) move "
                     + ", ".join(pct(theirs[k]) for k in (fc, ec, nu)),
                     *(pct(ours[k]) for k in (fc, ec, nu))))
    moves = {}  # f_c's change under each model choice measured (mean over the draws)
    for label, choice, what, _ in GAP_CHOICES:
        runs = res.plan.choices.get(choice, [])
        ch = {k: res.paired_changes(runs, k) for k in (fc, ec, nu)}
        if ch[fc].size:
            moves[label] = float(np.mean(ch[fc]))
            n = ch[fc].size
            rows.append((label, what + (f", mean of {n} paired strength draws" if n > 1
                                        else ", same packing and draw"),
                         *(pct(float(np.mean(ch[k]))) for k in (fc, ec, nu))))
    lines = ["## The reference case against the thesis: the gap and its causes", "",
             f"Our reference run (packing 1, seed 0) gives f_c {ref[fc]:.2f} MPa, E_c(0.4) "
             f"{ref[ec]:.2f} GPa and nu(0.4) {ref[nu]:.3f} against the thesis' "
             f"{th.get('f_c'):g} MPa, {th.get('E_c'):g} GPa and {th.get('nu'):g} "
             f"({pct(ref[fc] / th['f_c'] - 1)}, {pct(ref[ec] / th['E_c'] - 1)} and "
             f"{pct(ref[nu] / th['nu'] - 1)}), on a {size} specimen. Each candidate cause, "
             "measured where it is a model input against the reference run of the same "
             "packing and strength draw (each cell: how far it moves our value):", "",
             "| cause | measured as | f_c | E_c(0.4) | nu(0.4) |", "|---|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} | {e} |" for a, b, c, d, e in rows]
    if res.walls:
        d, h = SIZES[size]
        if fig_dir is not None:
            wall_layer.plot_wall_profiles(res.walls, fig_dir / "wall_profile.png",
                                          f"Packing 1, {1e3 * d:.0f} x {1e3 * h:.0f} mm: "
                                          "the layers at the walls")
        lines += ["", f"![solid fraction against the distance from the wall]({rel}/"
                  "wall_profile.png)"]
    lines += _accounted(packs, bpp_share, res)
    lines += _strength_left(packs, moves, res, wall.get(fc), contact)
    return lines + [""] + reading(note, lines)


#: the model choices the gap table measures: (label, the run's change as named in
#: :data:`dem.lab.studies.CHOICES`, what is compared, the change in a sentence); the first
#: two depart from the thesis' stated inputs (Table 5.8's reference friction 1, its
#: strengths a normal distribution truncated between zero and twice the mean)
GAP_CHOICES = (
    ("plate friction", "no plate friction", "mu_pg 0 against 1",
     "no plate friction"),
    ("strength draw", "clipped (\"capped\") strength draw",
     "clipped instead of the truncated normal", "the clipped strength draw"),
    ("bond formulation", "incremental TBBM (the thesis' scheme)",
     "the thesis' incremental scheme against the co-rotational one",
     "the thesis' incremental formulation"),
    ("time step", "dt 2e-7 s", "dt 2e-7 s against 1e-7 s", "dt 2e-7 s"),
    ("loading rate", "strain rate 0.5 /s", "strain rate 0.5 /s against 1 /s",
     "half the loading rate"),
    ("contact reference overlap", "contacts on the full overlap after a break",
     "contacts on the full overlap after a break against the overlap at bonding",
     "contacts on the full overlap after a break"),
    ("plate stiffness", "plates 10 times stiffer",
     "E_g 2,000 against the thesis' 200 GPa",
     "plates 10 times stiffer"),
    ("contacts of broken pairs", "broken pairs never touch again (not physical)",
     "broken pairs kept apart once their bond breaks (not a physical model: what their "
     "contacts hold up) against touching", "the broken pairs kept apart"))
_NOT_THE_THESIS = ("plate friction", "strength draw")
_NOT_PHYSICAL = ("contacts of broken pairs",)
#: the thesis' studies of the non-bonded contacts set beside ours in the gap table: (study
#: id, label, the value compared, the value it is compared with; the thesis' units)
CONTACT_STUDIES = (("mu_pp", "particle friction (Table 5.7)", 0.1, 1.0),
                   ("E_p", "particle Young's modulus (Table 5.6)", 10.0, 35.0))
_METRICS = {"f_c (MPa)": "f_c", "E_c(0.4) (GPa)": "E_c", "nu(0.4)": "nu"}


def contact_changes(res: StudyResults) -> dict[str, tuple]:
    """Per :data:`CONTACT_STUDIES` entry whose runs at both values are cached: ``label ->
    (value, base, parameter, ours, the thesis')``, the last two each metric's relative
    change from ``base`` to ``value`` (the thesis' from its own table)."""
    out = {}
    studies = thesis_studies()
    for sid, label, value, base in CONTACT_STUDIES:
        if sid not in res.plan.by_study:
            continue
        st = studies[sid]
        ours, theirs = {}, {}
        for metric, col in _METRICS.items():
            xs, ys = res.series(sid, metric)
            at = {float(x): float(y) for x, y in zip(xs, ys)}
            table = dict(zip(st.values, st.table.get(col, ())))
            if value not in at or base not in at or value not in table or base not in table:
                break
            ours[metric] = at[value] / at[base] - 1.0
            theirs[metric] = table[value] / table[base] - 1.0
        else:
            if all(np.isfinite(v) for v in ours.values()):
                out[label] = (value, base, st.parameter, ours, theirs)
    return out


def _strength_left(packs: list[dict], moves: dict[str, float], res: StudyResults,
                   cored: float | None = None, contact: dict | None = None) -> list[str]:
    """What is known of the strength gap: which measured choices move f_c beyond the
    scatter between packings, the size effect, (``cored``: f_c's change from the moulded
    packings to their cores) the layer at the mould wall, and (``contact``:
    :func:`contact_changes`) how far the contacts' parameters move ours and the thesis'."""
    fc = "f_c (MPa)"
    if not packs or (not moves and cored is None):
        return []
    th = thesis_reference()["f_c"]
    mean = float(np.mean([r[fc] for r in packs]))
    _, cov = res.noise(fc, packings=True)
    band = 2.0 * cov if np.isfinite(cov) else 0.02
    name = {c[0]: c[3] for c in GAP_CHOICES}

    def item(k: str) -> str:
        off = (", not the thesis' input" if k in _NOT_THE_THESIS else
               ", not a physical model" if k in _NOT_PHYSICAL else "")
        return f"{name[k]} ({pct(moves[k])}{off})"

    big = [k for k, v in moves.items() if abs(v) > band]
    small = [k for k in moves if k not in big]
    text = (f"**The strength gap.** f_c {mean:.2f} MPa, mean of {len(packs)} packings "
            f"({pct(mean / th - 1)} against the thesis). ")
    if big:
        text += (f"Beyond twice the scatter between packings ({100 * band:.1f} %) it moves "
                 "only with " + ", ".join(item(k) for k in big) + ". ")
        toward = [name[k] for k in big if moves[k] * (mean / th - 1) < 0]
        if toward and len(toward) < len(big):
            listed = (", ".join(toward[:-1]) + " and " + toward[-1] if len(toward) > 1
                      else toward[0])
            text += ("Of these only " + listed + " move it toward the "
                     "thesis' value. ")
    if small:
        text += ("The others move it less: " + ", ".join(item(k) for k in small) + ". ")
    if any(k in _NOT_THE_THESIS for k in big):
        text += ("The thesis' stated inputs are plate friction 1 (Table 5.8's reference) "
                 "and strengths truncated between zero and twice the mean; the clipped "
                 "draw also takes E_c(0.4) down with f_c. ")
    for _other, d1, d2, f1, f2, _, core, *_ in _size_effect(res, packs):
        text += (f"Our f_c grows with the specimen: {f1:.2f} MPa at {d1:.0f} mm against "
                 f"{f2:.2f} at {d2:.0f} mm, as if a ring at the specimen's side carried no "
                 f"load around a core of {core:.1f} MPa (table above); the thesis, with one "
                 "size, does not test this. ")
    wall_ruled_out = cored is not None and abs(cored) <= band
    if cored is not None:
        n = len(wall_layer.paired_rows(res)[1])
        text += (f"Cut from the bulk of a wider packing, with no mould wall at its side, the "
                 f"same size of specimen gives f_c {pct(cored)} from the moulded ones (mean "
                 f"of {n} packings), "
                 + ("within twice the scatter between packings: the layer the mould orders "
                    "carries its share as a cut through the bulk does, so the ring is the "
                    "surface any specimen has, moulded (as the thesis') or cut, not the "
                    "mould's ordering. " if wall_ruled_out else
                    "beyond twice the scatter between packings: the layer the mould orders "
                    "moves f_c. "))
    apart = moves.get("contacts of broken pairs")
    brackets = False  # the thesis' f_c between ours with and without broken pairs' contacts
    fewer = float("nan")  # how many times fewer contacts per bond the thesis counts
    less = False  # the thesis' contact studies move its f_c less than ours
    ref = res.rows.get(res.plan.noise[0], {})
    runs = res.plan.choices.get(next(c[1] for c in GAP_CHOICES
                                     if c[0] == "contacts of broken pairs"), [])
    first = res.rows.get(runs[0], {}) if runs else {}
    if apart is not None and "contacts_at_peak" in ref and fc in first:
        f_ref, f_apart = ref[fc], first[fc]
        e_b = thesis_studies()["E_b"]
        table_5_2 = dict(zip(e_b.values, e_b.table.get("load_carrying_contacts_at_peak", ())))
        theirs = table_5_2.get(e_b.reference_value)
        text += (f"Kept apart once their bonds break, the broken pairs take our reference "
                 f"run's f_c from {f_ref:.2f} to {f_apart:.2f} MPa ({pct(apart)} over the "
                 "paired draws): the contacts of broken pairs hold up that much of our "
                 "strength. ")
        if theirs and ref.get("bonds"):
            from .fabric import table_4_2

            th_bonds = table_4_2()["n_particles"][0] * thesis_reference()[
                "bonds_per_particle"] / 2
            brackets = f_apart < th < f_ref
            fewer = (ref["contacts_at_peak"] / ref["bonds"]) / (theirs / th_bonds)
            text += (f"At its peak {ref['contacts_at_peak']:,} pairs touch "
                     f"({100 * ref['contacts_at_peak'] / ref['bonds']:.1f} % of its bonds), "
                     f"where the thesis' Table 5.2 counts {theirs:,.0f} load-carrying "
                     f"contacts at the same E_b ({100 * theirs / th_bonds:.2f} % of the "
                     f"about {th_bonds:,.0f} bonds of Table 4.1's specimen; ours counts every "
                     "touching pair, the thesis does not define its count)"
                     + (", and the thesis' f_c lies between ours with and without them. "
                        if f_apart < th < f_ref else ". "))
    if contact:
        pairs = [(v, b, par, ours[fc], theirs[fc]) for v, b, par, ours, theirs
                 in contact.values()]
        less = all(abs(t) < abs(o) for *_, o, t in pairs)
        text += ("The thesis' own studies of the non-bonded contacts move its f_c "
                 + ("less than ours" if less else "as follows") + ": "
                 + "; ".join(f"{par} {v:g} for {b:g}, {pct(t)} (its table) against our "
                             f"{pct(o)}" for v, b, par, o, t in pairs)
                 + ". ")
    if abs(mean / th - 1) <= max(band, 0.05):
        text += (f"The gap is within {100 * max(band, 0.05):.0f} % (the target, or twice the "
                 "scatter between packings), so there is nothing to trace at this size.")
    elif brackets and fewer > 2 and less:
        text += ("No model input measured here accounts for the gap, but in ours the "
                 "contacts of broken pairs hold up more than it: the thesis counts "
                 f"{fewer:.0f} times fewer load-carrying contacts per bond at the peak, and "
                 "its f_c moves less with the contacts' friction and stiffness. The gap is "
                 "most likely in how the thesis' contacts act once a bond has broken, which "
                 "its text does not describe"
                 + ("" if wall_ruled_out else ", or in the layer at the mould wall") + ".")
    else:
        text += ("No model input measured here accounts for the gap: it stays open, with "
                 + ("" if wall_ruled_out else "the layer at the mould wall and ")
                 + "the thesis' own implementation of the contact and the draw as the "
                 "candidates left.")
    return ["", text]


def _accounted(packs: list[dict], bpp_share: float, res: StudyResults) -> list[str]:
    """What the measured causes leave of the stiffness and Poisson's ratio gaps: our
    packings read with the middle-third gauge (and, for E_c, the thesis' bonds per
    particle), against the thesis and the scatter between packings."""
    ec, nu = "E_c(0.4) (GPa)", "nu(0.4)"
    gauge = np.array([r.get("E_c(0.4) gauge (GPa)", np.nan) for r in packs], float)
    if not packs or not np.all(np.isfinite(gauge)):
        return []
    th = thesis_reference()
    sec = np.array([r[ec] for r in packs], float)
    e_plate, e_gauge = float(sec.mean()), float(gauge.mean())
    e_all = e_gauge * (1.0 + (bpp_share if np.isfinite(bpp_share) else 0.0))
    nu_plate = float(np.mean([r[nu] for r in packs]))
    nu_gauge = float(np.mean([r["nu(0.4) gauge"] for r in packs]))
    _, cov_e = res.noise(ec, packings=True)
    _, cov_n = res.noise(nu, packings=True)
    with_bpp = (f", and {e_all:.2f} GPa ({pct(e_all / th['E_c'] - 1)}) with the thesis' "
                f"bonds per particle (the gauge's reading raised by the {pct(bpp_share)} the "
                "eta study's slope gives)" if np.isfinite(bpp_share) else "")
    gap_e, gap_n = e_gauge / th["E_c"] - 1, nu_gauge / th["nu"] - 1
    if not (np.isfinite(cov_e) and np.isfinite(cov_n)):
        close = ""  # one packing: no scatter to weigh the gauge's reading against
    elif abs(gap_e) <= 2 * cov_e and abs(gap_n) <= 2 * cov_n:
        close = ("That the gauge's reading agrees, within twice the scatter between "
                 "packings, says the difference lies in the layers at the plates (seating, "
                 "the looser packing there), not in the bulk of the specimen.")
    else:
        close = ("The gauge's reading is still beyond twice the scatter between packings "
                 f"(E_c(0.4) {pct(gap_e)} against {100 * 2 * cov_e:.1f} %, nu(0.4) "
                 f"{pct(gap_n)} against {100 * 2 * cov_n:.1f} %): the layers at the plates "
                 "account for part of the difference, not for all of it.")
    return ["", f"**What the measured causes leave** (mean of {len(packs)} packings). "
            f"E_c(0.4): {e_plate:.2f} GPa from plate travel ({pct(e_plate / th['E_c'] - 1)} "
            f"against the thesis), {e_gauge:.2f} GPa from the middle-third gauge "
            f"({pct(e_gauge / th['E_c'] - 1)}){with_bpp}; the packings scatter by "
            f"{100 * cov_e:.1f} % (CoV). nu(0.4): {nu_plate:.3f} from plate travel "
            f"({pct(nu_plate / th['nu'] - 1)}), {nu_gauge:.3f} with the gauge's axial "
            f"strain ({pct(nu_gauge / th['nu'] - 1)}); the packings scatter by "
            f"{100 * cov_n:.1f} %. The thesis measured its strain over the full height "
            "(its Eq. 4.3), as plate travel does here: had its specimen our end zones, its "
            "E_c and nu would read low too." + (" " + close if close else "")] + \
        _strain_at_peak(packs, th)


def _strain_at_peak(packs: list[dict], th: dict) -> list[str]:
    """eps_c's gap split into what f_c / E_c(0.4) predicts for a straight curve and
    the curve's bend before the peak (eps_c E_c(0.4) / f_c, ours against the thesis')."""
    fc, ec = "f_c (MPa)", "E_c(0.4) (GPa)"
    if not packs or not all(k in th for k in ("eps_c", "f_c", "E_c")):
        return []
    eps = float(np.mean([r["eps_c"] for r in packs]))
    f, e = (float(np.mean([r[k] for r in packs])) for k in (fc, ec))
    straight = (f / e) / (th["f_c"] / th["E_c"]) - 1.0
    bend = (eps * e / f) / (th["eps_c"] * th["E_c"] / th["f_c"]) - 1.0
    return ["", f"**The strain at the peak.** eps_c {eps:.5f} ({pct(eps / th['eps_c'] - 1)}"
            f" against the thesis): f_c / E_c(0.4) gives {pct(straight)} of it (a higher "
            "strength over a lower stiffness), the curve's bend before the peak "
            f"(eps_c E_c(0.4) / f_c, {eps * e / f * 1e3:.3f} against the thesis' "
            f"{th['eps_c'] * th['E_c'] / th['f_c'] * 1e3:.3f}) the remaining "
            f"{pct(bend)}; so eps_c follows the strength and stiffness gaps."]


def wall_ring(d1: float, f1: float, d2: float, f2: float) -> tuple[float, float]:
    """The ring at the specimen's side that carries no load, fitted to the strength ``f1`` at
    diameter ``d1`` and ``f2`` at ``d2``: ``f(D) = f_core (1 - 4 t / D)`` (the ring's
    share of the nominal area, to first order in ``t / D``). Returns ``(t, f_core)``, ``t``
    in the unit of the diameters."""
    r = f1 / f2
    c = (1.0 - r) / (1.0 / d1 - r / d2)  # c = 4 t
    return c / 4.0, f2 / (1.0 - c / d2)


def _size_effect(res: StudyResults, packs: list[dict]) -> list[tuple]:
    """``(other size, its diameter, ours (mm), its f_c, ours (MPa), wall ring t (mm),
    core f_c (MPa), the ring that gives the thesis' f_c at its size (mm), its packings,
    ours)`` for each other specimen size whose reference runs are cached."""
    fc = "f_c (MPa)"
    out = []
    for other, runs in res.plan.other_sizes.items():
        rows = [res.rows[r] for r in runs if r in res.rows and fc in res.rows[r]]
        if not rows or not packs:
            continue
        d1, d2 = 1e3 * SIZES[other][0], 1e3 * SIZES[res.plan.size][0]
        f1 = float(np.mean([r[fc] for r in rows]))
        f2 = float(np.mean([r[fc] for r in packs]))
        t, core = wall_ring(d1, f1, d2, f2)
        d_th = 1e3 * SIZES["thesis"][0]
        t_th = d_th / 4.0 * (1.0 - thesis_reference()["f_c"] / core)
        out.append((other, d1, d2, f1, f2, t, core, t_th, len(rows), len(packs)))
    return out


def path_shifts(res: StudyResults) -> dict[str, np.ndarray]:
    """Per metric, each strength draw's relative change under :data:`PATH_CHANGE` (a
    change of no physical effect), where both runs of the draw are cached."""
    sh = {k: res.paired_changes(res.plan.path, k)
          for k in ("f_c (MPa)", "E_c(0.4) (GPa)", "nu(0.4)")}
    return sh if sh["f_c (MPa)"].size else {}


def _path_rows(res: StudyResults) -> list[tuple]:
    """The failure's path as a row of the gap table: the scatter of a one-change
    comparison whose change has no physical effect."""
    sh = path_shifts(res)
    if not sh or sh["f_c (MPa)"].size < 2:
        return []
    change = ", ".join(f"{k} = {v:g}" for k, v in PATH_CHANGE.items())
    return [("the failure's path (a change of no physical effect)",
             f"{change} against the reference on each of the {sh['f_c (MPa)'].size} "
             "strength draws of packing 1 (both time steps below the critical one): f_c "
             + ", ".join(pct(v) for v in sh["f_c (MPa)"]) + "; so a one-change, one-draw "
             "comparison below about twice this scatter may be the path's, not the change's",
             *(f"+/- {100 * np.std(sh[k], ddof=1):.1f} %"
               for k in ("f_c (MPa)", "E_c(0.4) (GPa)", "nu(0.4)")))]


def _size_rows(res: StudyResults, packs: list[dict]) -> list[tuple]:
    """The size effect as rows of the gap table."""
    th = thesis_reference()["f_c"]
    d_th = 1e3 * SIZES["thesis"][0]
    return [(f"specimen size ({d1:.0f} against {d2:.0f} mm)",
             f"f_c {f1:.2f} against {f2:.2f} MPa (means of {n1} and {n2} packings): as if a "
             "ring of "
             f"{t:.2f} mm at the side carried no load around a core of {core:.1f} MPa, "
             f"f(D) = f_core (1 - 4 t / D); a ring of {t_th:.2f} mm would give the thesis' "
             f"{th:g} MPa at {d_th:.0f} mm", pct(f1 / f2 - 1), "-", "-")
            for _, d1, d2, f1, f2, t, core, t_th, n1, n2 in _size_effect(res, packs)]
