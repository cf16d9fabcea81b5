"""The thesis' parametric studies (Chapter 5), run and cached: the study runner.

Each runnable study of :mod:`dem.lab.thesis_data` (a parameter and the values the thesis
ran) becomes one compression run per value on a specimen of the chosen size (``"small"``:
the 50 x 100 mm cylinder; ``"thesis"``: the 100 x 200 mm one), every other parameter at
the reference case's value. The reference itself is run on several packings and strength
draws, which measures the scatter a trend has to beat. Runs go to the local process pool
or a Dask cluster (:func:`dem.sweep.run_sweep`) and each run's result is written to the
cache as soon as it finishes (one JSON file, atomically), keyed by the specimen, the
material and the stop criteria, and stamped with a hash of the model's source code. A run
is never rerun for nothing: a cached run from other source is reused, counted as stale
in the log and on the page, unless ``rerun_stale`` asks for it to run again.

>>> from dem.lab.studies import run_studies
>>> results = run_studies(only=["nu_b"], size="small")      # doctest: +SKIP
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError, InstabilityError
from ..io.files import write_text_atomic
from ..validation import check_range
from .parameters import BondedMaterial
from .stopping import StopCriteria
from .thesis_data import ThesisStudy, thesis_studies

if TYPE_CHECKING:
    from ..packing.wall_profile import WallProfile

#: specimen sizes: name -> (diameter, height) in m
SIZES = {"small": (0.05, 0.10), "thesis": (0.10, 0.20)}
#: studies also run at thesis size: the bond parameters and fabric of the study plan, and
#: the two contact parameters the reference case's gap is measured against
THESIS_SIZE = ("E_b", "S_T", "S_S", "eta", "lam", "cov", "E_p", "mu_pp")
#: how far each run goes: past the peak to 0.8 f_c (enough for f_c, eps_c, E_c, nu)
STOP = StopCriteria(post_peak=0.8, max_strain=0.03)
#: reference runs (specimen seed k + 1, strength seed k) that measure the scatter
NOISE_SEEDS = 5
#: values left out unless asked for (``all_values=True``): study id -> values, and why
EXPENSIVE = {"strain_rate": ((0.01,), "0.01 /s needs 100 times the reference's steps "
                             "(about 2.8 million on the small specimen)")}
#: a change of no physical effect whose runs over the strength draws measure how far the
#: failure's path moves a one-change comparison (both steps below the critical one)
PATH_CHANGE = {"dt": 2e-7}
#: model choices beside the thesis' studies: one change of the reference each (the
#: "what moves f_c" table); run with every study, or alone as ``only=["choices"]``
CHOICES = {"dt 2e-7 s": {"dt": 2e-7}, "strain rate 0.5 /s": {"strain_rate": 0.5},
           "incremental TBBM (the thesis' scheme)": {"formulation": "incremental"},
           "clipped (\"capped\") strength draw": {"strengths": "capped"},
           "no plate friction": {"mu_pg": 0.0},
           "contacts on the full overlap after a break": {"reference_overlap": "none"},
           "plates 10 times stiffer": {"E_g": 2000e9},
           "broken pairs never touch again (not physical)": {"broken_pairs": "apart"}}
#: the start of loading at two strain rates (1/s; thesis Fig 4.18: 100 and 1 mm/s per
#: plate on its 200 mm specimen), each run only to ``INITIAL_STRAIN`` (the measured strain,
#: which lags the plate travel while the plates seat) and sampled every
#: :meth:`Run.sample_every` steps (about ``INITIAL_SAMPLES`` samples over that much plate
#: travel); small specimen only
INITIAL_RATES = (1.0, 0.01)
INITIAL_STRAIN = 3e-4
INITIAL_SAMPLES = 300
#: run options a run's changes may carry besides the material's fields (name -> allowed
#: values): ``broken_pairs = "apart"`` gives every bonded pair a reference overlap of 1 m
#: (:meth:`dem.Simulation.set_reference_overlaps`), so a pair whose bond breaks never
#: touches again; not a physical model (its particles pass through each other), but the
#: measure of what the contacts of broken pairs hold up
RUN_OPTIONS = {"broken_pairs": ("apart",)}
#: what ``only`` may name besides the studies: the model choices, Table 4.2's fabric and
#: the start of loading at two rates
PSEUDO_STUDIES = ("choices", "fabric", "initial")
#: the specimens a run can be made on: packed in its mould, or cut from the bulk of a
#: wider packing (:func:`dem.lab.specimens.cored_cylinder`: no mould wall at its side)
SPECIMENS = ("moulded", "cored")
#: material fields added after runs were first cached: left out of a run's key at their
#: default, so the runs cached before keep their keys
KEY_OMITS_AT_DEFAULT = {"reference_overlap": "creation"}
#: parameters a study may vary besides the material's own fields
DERIVED = {"cov": {"cov_C": 1.0, "cov_T": 1.0, "cov_S": 1.0},
           "S_T (S_S = S_T, S_C = 5 S_T)": {"S_T": 1.0, "S_S": 1.0, "S_C": 5.0}}
#: the fixed inputs of the thesis' calibration (Tables 6.3-6.4), as changes of the reference
CALIBRATION_BASE = {"eta": 1.1, "E_p": 70e9, "mu_pp": 0.5, "mu_pg": 1.0, "cov_C": 0.0,
                    "cov_T": 0.8, "cov_S": 0.8, "S_T": 60e6, "S_S": 60e6, "S_C": 300e6}


def calibration_studies() -> dict[str, ThesisStudy]:
    """The thesis' Chapter 6 sweeps (Figs 6.1-6.2) on the calibration inputs: E_b from 10
    to 70 GPa at S_T = S_S = 60 MPa (five runs, Section 6.2.3), then S_T at the two E_b
    of Eqs 6.4-6.5 (34.2 and 73.6 GPa)."""
    base = tuple(sorted(CALIBRATION_BASE.items()))
    out = {"cal_E_b": ThesisStudy(
        id="cal_E_b", title="Calibration: bond Young's modulus against bulk modulus",
        section="6.2.3", parameter="E_b", unit="GPa", to_si=1e9, reference_value=40.0,
        values=(10.0, 25.0, 40.0, 55.0, 70.0), figures=("6.1",), base=base)}
    for e_pa in (34.2e9, 73.6e9):
        eb = e_pa / 1e9
        out[f"cal_S_T_{eb:g}"] = ThesisStudy(
            id=f"cal_S_T_{eb:g}", title=f"Calibration: bond strength against f_c at E_b = "
            f"{eb:g} GPa", section="6.2.4", parameter="S_T (S_S = S_T, S_C = 5 S_T)",
            unit="MPa", to_si=1e6, reference_value=60.0, values=(30.0, 60.0, 90.0, 120.0),
            figures=("6.2",), base=tuple(sorted({**CALIBRATION_BASE, "E_b": e_pa}.items())))
    return out
#: the model's source that a cached result depends on (relative to the package)
_MODEL_SOURCES = ("contacts", "packing", "lab/compression.py", "lab/monitor.py",
                  "lab/measures.py", "lab/parameters.py", "lab/strengths.py",
                  "lab/specimens.py", "lab/stopping.py", "lab/result.py", "simulation.py",
                  "integrator.py", "bonding.py", "breakage.py", "state.py", "walls.py",
                  "loads.py", "timestep.py", "pipeline.py", "quaternion.py", "gather.py")


def code_hash() -> str:
    """A short hash of the model's source files (what a cached result depends on)."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha1()
    for rel in _MODEL_SOURCES:
        p = root / rel
        files = sorted(p.rglob("*.py")) if p.is_dir() else [p]
        for f in files:
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:12]


def material_changes(study: ThesisStudy, value: float) -> dict[str, float]:
    """The :class:`BondedMaterial` changes (SI) that set ``study``'s parameter to
    ``value`` (in the thesis' unit)."""
    si = float(value) * study.to_si
    factors = DERIVED.get(study.parameter, {study.parameter: 1.0})
    known = set(BondedMaterial.__dataclass_fields__)
    for n in factors:
        if n not in known:
            raise InputError(f"study {study.id!r} varies {study.parameter!r}, which is not a "
                             f"material parameter (one of {sorted(known)} or {sorted(DERIVED)})")
    return {**dict(study.base), **{n: f * si for n, f in factors.items()}}


@dataclass(frozen=True)
class Run:
    """One compression run of a study: a size, a strength seed, the material's changes
    (SI), the packing's seed and the specimen (one of :data:`SPECIMENS`)."""

    size: str
    seed: int
    changes: tuple[tuple[str, float | str], ...] = ()
    packing: int = 1
    specimen: str = "moulded"
    #: > 0: the run stops at this strain (the start of loading, finely sampled:
    #: :meth:`sample_every`); 0: it runs past the peak (:data:`STOP`)
    until_strain: float = 0.0

    def material(self) -> BondedMaterial:
        return BondedMaterial.reference(seed=self.seed, **{
            k: v for k, v in self.changes if k not in RUN_OPTIONS})

    def option(self, name: str) -> str | None:
        """The value of the run option ``name`` (:data:`RUN_OPTIONS`), None when unset."""
        return dict(self.changes).get(name)

    def sample_every(self) -> int:
        """Steps between samples: about :data:`INITIAL_SAMPLES` over a plate travel of
        ``until_strain`` times the height, else the compression test's default (100)."""
        if not self.until_strain:
            return 100
        mat = self.material()
        return max(1, round(self.until_strain / (mat.strain_rate * mat.dt) / INITIAL_SAMPLES))

    def stop(self) -> StopCriteria:
        return (StopCriteria(post_peak=None, max_strain=self.until_strain)
                if self.until_strain else STOP)

    def key(self) -> str:
        mat = self.material().as_dict()
        for name, default in KEY_OMITS_AT_DEFAULT.items():  # keys of earlier runs hold
            if mat.get(name) == default:
                mat.pop(name)
        desc = {"size": self.size, "specimen_seed": self.packing,
                "material": mat, "stop": self.stop().__dict__}
        if self.until_strain:
            desc["sample_every"] = self.sample_every()
        opts = {k: v for k, v in self.changes if k in RUN_OPTIONS}
        if opts:
            desc["run_options"] = opts
        if self.specimen != "moulded":  # the moulded runs cached before keep their keys
            desc["specimen"] = self.specimen
        if self.specimen == "cored":
            from .specimens import CORE_MARGIN

            desc["core_margin_m"] = CORE_MARGIN
        return hashlib.sha1(json.dumps(desc, sort_keys=True, default=str).encode()
                            ).hexdigest()[:16]

    def label(self) -> str:
        what = ", ".join(f"{k} = {v}" if isinstance(v, str) else f"{k} = {v:g}"
                         for k, v in self.changes) or "reference"
        cut = "" if self.specimen == "moulded" else f" ({self.specimen})"
        until = f", to strain {self.until_strain:g}" if self.until_strain else ""
        return f"{self.size}{cut} packing {self.packing} seed {self.seed}: {what}{until}"


def make_run(size: str, seed: int, changes: dict[str, float],
             packing: int | None = None, specimen: str = "moulded",
             until_strain: float = 0.0) -> Run:
    """A run; its packing's seed is ``seed + 1`` unless ``packing`` is given;
    ``until_strain`` > 0 stops it there (:attr:`Run.until_strain`)."""
    if size not in SIZES:
        raise InputError(f"size = {size!r} is not one of {tuple(SIZES)}")
    if specimen not in SPECIMENS:
        raise InputError(f"specimen = {specimen!r} is not one of {SPECIMENS}")
    for name, allowed in RUN_OPTIONS.items():
        if name in changes and changes[name] not in allowed:
            raise InputError(f"{name} = {changes[name]!r} is not one of {allowed}")
    base = BondedMaterial.reference().as_dict()
    kept = tuple(sorted((k, v if isinstance(v, str) else float(v))
                        for k, v in changes.items() if base.get(k) != v))
    if until_strain:
        check_range("until_strain", until_strain, 0.0, 1.0, low_inclusive=False)
    return Run(size, int(seed), kept, int(seed) + 1 if packing is None else int(packing),
               specimen, float(until_strain))


# ---------------------------------------------------------------------- one run
def run_specimen(run: Run, cache: str | Path, pack: bool = True):
    """The specimen of ``run`` (its size, packing seed and kind), from ``cache``'s
    ``specimens`` folder or packed into it; None where it is not there and ``pack`` is
    False."""
    from ..packing import CylinderMould
    from .specimens import cored_cylinder, packed_specimen

    d, h = SIZES[run.size]
    spec_cache = Path(cache) / "specimens"
    if not pack and not run_specimen_file(run, cache).exists():
        return None
    if run.specimen == "cored":
        return cored_cylinder(d, h, seed=run.packing, cache=spec_cache)
    return packed_specimen(CylinderMould(d, h), seed=run.packing, cache=spec_cache)


def run_specimen_file(run: Run, cache: str | Path) -> Path:
    """The file in ``cache``'s ``specimens`` folder that holds ``run``'s packing (for a
    cored specimen, the wider stock it is cut from)."""
    from ..packing import CylinderMould
    from .specimens import cored_stock, specimen_path

    d, h = SIZES[run.size]
    mould = cored_stock(d, h) if run.specimen == "cored" else CylinderMould(d, h)
    return specimen_path(mould, Path(cache) / "specimens", seed=run.packing)


def run_case(size: str, seed: int, changes: dict, cache: str, code: str,
             packing: int | None = None, specimen: str = "moulded",
             diagnostics: bool = False, until_strain: float = 0.0) -> dict:
    """Run one study case (or read it from ``cache``) and return its result row.

    The row holds the bulk properties in the thesis' units, counts at the peak (broken
    bonds, load-carrying non-bonded contacts), broken bonds by mode, the critical time
    step, the run's size and timing, the stress-strain curve (strain, MPa) and the
    :data:`DIAGNOSTICS` series. ``diagnostics``: a cached row without those is run
    again (the reference run's, which the page's Chapter 4 figures are drawn from).
    ``until_strain`` > 0: a run of the start of loading only (:func:`_initial_row`)."""
    run = make_run(size, seed, changes, packing, specimen, until_strain)
    path = Path(cache) / "runs" / f"{run.key()}.json"
    if path.exists():
        row = json.loads(path.read_text())
        if row.get("code") == code and (not diagnostics or has_diagnostics(row)):
            return row
    from .compression import CompressionTest

    specimen = run_specimen(run, cache)
    t0 = time.perf_counter()
    test = CompressionTest(specimen, run.material(), sample_every=run.sample_every())
    if run.option("broken_pairs") == "apart":
        test.sim.set_reference_overlaps(test.bonds.i, test.bonds.j, 1.0)
    if run.until_strain:
        row = _initial_row(run, test, code, t0)
        _write(path, row)
        return row
    crit = test.sim.time_step_estimate().critical
    # a time-step study goes past the critical step on purpose (the thesis' did too): the
    # stability guard, not the up-front refusal, then says whether the run survives
    test.sim.allow_unstable_dt = test.sim.dt > crit
    from .diagnostics import OrientationAtPeak

    orientation = OrientationAtPeak(lambda sim, t=test: t.stress_now(sim), test.bonds)
    test.sim.add_operation(orientation, test.sample_every)
    try:
        res = test.run(STOP)
    except InstabilityError as exc:  # a result of the study (the thesis' 1e-6 s run too)
        row = {"size": size, "seed": int(seed), "packing": run.packing,
               "specimen": run.specimen, "machine": platform.machine(),
               "changes": dict(run.changes), "code": code,
               "unstable": str(exc).splitlines()[0], "dt_critical_s": float(crit),
               "dt_s": float(test.sim.dt), "steps": int(test.sim.step_count),
               "wall_s": time.perf_counter() - t0}
        _write(path, row)
        return row
    s = res.series
    kp = int(np.argmax(s["stress"]))
    n0 = res.info["bonds"]
    modes = ("compression", "tension", "shear", "other")
    _, plane = res.failure_plane()
    from .measures import crossing

    e04_gauge, _, _ = crossing(s["gauge_strain"], s["stress"], 0.4 * res.bulk.f_c) \
        if np.all(np.isfinite(s["gauge_strain"])) else (float("nan"), 0, 0.0)
    row = {"size": size, "seed": int(seed), "packing": run.packing,
           "specimen": run.specimen, "machine": platform.machine(),
           "porosity": float(specimen.report.porosity),
           "changes": dict(run.changes), "code": code, **res.bulk.table_row(),
           "E_c(0.4) gauge (GPa)": 0.4 * res.bulk.f_c / e04_gauge / 1e9
           if e04_gauge > 0 else float("nan"),
           "broken_at_peak": int(n0 - s["bonds_intact"][kp]),
           "contacts_at_peak": int(s["contacts"][kp]),
           "broken_at_peak_by_mode": {m: int(s[f"broken_{m}"][kp]) for m in modes},
           "broken_by_mode": res.info["broken_by_mode"],
           "dt_critical_s": float(crit), "dt_s": float(test.sim.dt),
           "above_critical": bool(test.sim.dt > crit), "particles": res.info["particles"],
           "bonds": n0,
           "bonds_per_particle": res.info["bonds_per_particle"],
           "failure_plane_deg": plane, "steps": res.info["steps"],
           "wall_s": time.perf_counter() - t0, "stopped": res.info["stopped"],
           **_curves(s), **_diagnostics(res, orientation)}
    _write(path, row)
    return row


#: the fields of a run record that hold the thesis' Chapter 4 diagnostics (Figs 4.16,
#: 4.17 and 4.22): records made before they were added lack them
DIAGNOSTICS = ("curve_radial_strain", "curve_radial_pairs", "curve_gauge_strain",
               "inclination_shares_before", "inclination_shares_at_peak")


def _curves(s: dict, digits: int = 8) -> dict:
    """A run's curves for its record, at its samples: the axial strain (``digits``
    decimals), the stress (MPa, ``digits - 3``), the radial strain and the middle-third
    gauge's axial strain."""
    return {"curve_strain": s["strain"].round(digits).tolist(),
            "curve_stress_MPa": (s["stress"] / 1e6).round(digits - 3).tolist(),
            "curve_radial_strain": s["radial_strain"].round(digits).tolist(),
            "curve_gauge_strain": s["gauge_strain"].round(digits).tolist()}


def _initial_row(run: Run, test, code: str, t0: float) -> dict:
    """The record of a run of the start of loading (thesis Fig 4.18): the curves only
    (strain, stress, the radial and the gauge's strains), no bulk properties."""
    res = test.run(run.stop())
    return {"size": run.size, "seed": run.seed, "packing": run.packing,
            "specimen": run.specimen, "machine": platform.machine(),
            "changes": dict(run.changes), "code": code, "until_strain": run.until_strain,
            "sample_every": run.sample_every(), "strain_rate": run.material().strain_rate,
            "steps": res.info["steps"], "wall_s": time.perf_counter() - t0,
            "stopped": res.info["stopped"], **_curves(res.series, digits=10)}


def has_diagnostics(row: dict) -> bool:
    """Whether a run record holds the :data:`DIAGNOSTICS` fields (an unstable run has
    nothing to hold)."""
    return "unstable" in row or all(k in row for k in DIAGNOSTICS)


def _diagnostics(res, orientation) -> dict:
    """The :data:`DIAGNOSTICS` fields of a run besides :func:`_curves`' two: each radial
    pair's strain (at the curve's samples) and the intact bonds' shares in each 10-degree
    bin of inclination to the loading axis before loading and at the peak."""
    s = res.series
    pairs = sorted((c for c in s if c.startswith("radial_strain_pair_")),
                   key=lambda c: int(c.rsplit("_", 1)[1]))
    return {"curve_radial_pairs": [s[c].round(8).tolist() for c in pairs],
            "inclination_shares_before": [round(float(v), 6) for v in
                                          res.info["bond_inclination_share_10deg"]],
            "inclination_shares_at_peak": [round(float(v), 6) for v in orientation.shares]}


def _write(path: Path, row: dict) -> None:
    # atomic: an interrupted study keeps every finished run
    write_text_atomic(path, json.dumps(row, default=float))


# ---------------------------------------------------------------------- planning
@dataclass
class StudyPlan:
    """The studies chosen, and the runs (deduplicated) that they need."""

    size: str
    studies: list[ThesisStudy]
    seeds: int
    all_values: bool = False
    runs: list[Run] = field(default_factory=list)
    by_study: dict[str, list[list[Run]]] = field(default_factory=dict)
    noise: list[Run] = field(default_factory=list)
    packings: list[Run] = field(default_factory=list)
    #: each model choice of :data:`CHOICES` on packing 1 with the first strength draws
    #: of ``noise`` (``choice_draws`` of them), each paired with its own reference run
    choices: dict[str, list[Run]] = field(default_factory=dict)
    fabric: bool = False  # Table 4.2's three specimens' bond counts (Figs 4.8-4.9)
    #: the start of loading at each of :data:`INITIAL_RATES` (thesis Fig 4.18)
    initial: dict[float, Run] = field(default_factory=dict)
    #: the reference runs of the other sizes' packings (the size effect of the gap page)
    other_sizes: dict[str, list[Run]] = field(default_factory=dict)
    #: the reference runs of the packings again, each on a core cut from a wider packing
    cored: list[Run] = field(default_factory=list)
    #: the strength draws of ``noise`` again with a change of no physical effect (a time
    #: step twice as long, both below the critical one): how far the failure's path alone
    #: moves a one-change comparison (small specimen)
    path: list[Run] = field(default_factory=list)

    @property
    def reference(self) -> Run | None:
        """The reference run (packing 1, strength seed 0; the first of ``noise``), whose
        record must hold the :data:`DIAGNOSTICS` (the page's Chapter 4 figures)."""
        return self.noise[0] if self.noise else None


def _values(study: ThesisStudy, all_values: bool = True) -> list[float]:
    skip = () if all_values else EXPENSIVE.get(study.id, ((), ""))[0]
    vals = [v for v in study.values if v not in skip]
    if study.reference_value is not None and study.reference_value not in vals:
        vals.append(study.reference_value)
    return sorted(vals)


def plan(only: Iterable[str] | None = None, size: str = "small", seeds: int = 1,
         noise_seeds: int = NOISE_SEEDS, all_values: bool = False,
         choice_draws: int = 1, initial: bool = False) -> StudyPlan:
    """The runs of the studies ``only`` (ids; default all runnable ones at ``size``);
    the values of :data:`EXPENSIVE` only with ``all_values``; each model choice on the
    first ``choice_draws`` strength draws of the scatter (1 to ``noise_seeds``), each
    paired with its own reference run; the start of loading at two rates (Fig 4.18, small
    specimen only) when ``only`` names ``"initial"`` or with ``initial``."""
    if size not in SIZES:
        raise InputError(f"size = {size!r} is not one of {tuple(SIZES)}")
    if int(seeds) < 1 or int(noise_seeds) < 1:
        raise InputError("seeds and noise_seeds must be >= 1")
    if not 1 <= int(choice_draws) <= int(noise_seeds):
        raise InputError(f"choice_draws = {choice_draws}: must be 1 to noise_seeds "
                         f"({noise_seeds}), the strength draws it is paired with")
    all_studies = {**thesis_studies(), **calibration_studies()}
    runnable = {k: s for k, s in thesis_studies().items() if s.runnable}
    explicit = list(only) if only else []
    with_choices = not explicit or "choices" in explicit
    with_fabric = not explicit or "fabric" in explicit
    # the start of loading (its 0.01 /s run alone takes about 20 minutes on one core) only
    # when named, or with ``initial`` (the page, which runs nothing, plans it so)
    with_initial = initial or "initial" in explicit
    if "initial" in explicit and size == "thesis":
        raise InputError("initial: the start of loading runs on the small specimen only (at "
                         "thesis size its 0.01 /s run takes about 0.9 million steps)")
    only = [n for n in explicit if n not in PSEUDO_STUDIES]
    if explicit:
        chosen = []
        for name in only:
            if name not in all_studies:
                raise InputError(f"unknown study {name!r}; the studies are: "
                                 + ", ".join([*all_studies, *PSEUDO_STUDIES]))
            chosen.append(all_studies[name])
    else:
        chosen = [s for k, s in runnable.items() if size == "small" or k in THESIS_SIZE]
        chosen += [s for k, s in calibration_studies().items() if size == "small"]
    p = StudyPlan(size, chosen, int(seeds), all_values=bool(all_values), fabric=with_fabric)
    seen: set[Run] = set()

    def add(r: Run) -> Run:
        if r not in seen:
            seen.add(r)
            p.runs.append(r)
        return r

    # the scatter a paired comparison (same packing, same draw, one change) has to beat:
    # strength draws on the one packing; and, for scale, packings and draws together
    p.noise = [add(make_run(size, k, {}, packing=1)) for k in range(int(noise_seeds))]
    if with_initial and size != "thesis":  # the start of loading at two rates, packing
        # 1, strength draw 0 (at thesis size 0.01 /s takes about 0.9 million steps of
        # the 20,000-particle specimen: left out)
        p.initial = {rate: add(make_run(size, 0, {"strain_rate": rate}, packing=1,
                                        until_strain=INITIAL_STRAIN))
                     for rate in INITIAL_RATES}
    p.packings = [add(make_run(size, k, {})) for k in range(int(noise_seeds))]
    if with_choices:  # each choice paired with the first choice_draws noise draws
        p.choices = {label: [add(make_run(size, k, ch, packing=1))
                             for k in range(int(choice_draws))]
                     for label, ch in CHOICES.items()}
        p.cored = [add(make_run(size, k, {}, specimen="cored"))
                   for k in range(int(noise_seeds))]
        if size != "thesis":  # cheap at this size only
            p.path = [add(make_run(size, k, PATH_CHANGE, packing=1))
                      for k in range(int(noise_seeds))]
        if size == "thesis":  # the small specimen's packings: the size effect (cheap,
            # so as many as the small page has)
            p.other_sizes = {"small": [add(make_run("small", k, {}))
                                       for k in range(max(int(noise_seeds), NOISE_SEEDS))]}
    for s in chosen:
        if not s.runnable:
            continue
        p.by_study[s.id] = [[add(make_run(size, k, material_changes(s, v)))
                             for k in range(p.seeds)] for v in _values(s, all_values)]
    return p


# ---------------------------------------------------------------------- running
def default_cache() -> Path:
    """``$DEM_STUDIES_CACHE``, else ``runs/studies/cache`` in the current folder."""
    return Path(os.environ.get("DEM_STUDIES_CACHE", "runs/studies/cache"))


def run_studies(only: Iterable[str] | None = None, size: str = "small", *, seeds: int = 1,
                noise_seeds: int = NOISE_SEEDS, all_values: bool = False,
                choice_draws: int = 1, initial: bool = False, rerun_stale: bool = False,
                report_only: bool = False,
                cache: str | Path | None = None,
                processes: int | None = None, scheduler=None,
                log: Callable[[str], None] | None = print) -> StudyResults:
    """Run (or read from the cache) every run the chosen studies need; return them.

    ``processes`` sizes the local pool (default: the CPU count), ``scheduler`` a Dask
    scheduler address or client instead. A failed run is reported and left out;
    ``report_only`` runs nothing and returns what the cache holds."""
    from ..sweep import run_sweep

    p = plan(only, size, seeds, noise_seeds, all_values, choice_draws, initial)
    cache = Path(cache or default_cache())
    code = code_hash()
    rows, todo, stale = _cached(p, cache, code, rerun_stale)
    if log:
        log(_status(p, todo, stale))
    if todo and not report_only:
        t0 = time.perf_counter()
        cases = [{"size": r.size, "seed": r.seed, "changes": dict(r.changes),
                  "packing": r.packing, "specimen": r.specimen,
                  "cache": str(cache), "code": code, "diagnostics": r == p.reference,
                  "until_strain": r.until_strain} for r in todo]
        done = [0]

        def report(k: int, row: dict) -> None:
            done[0] += 1
            if log:
                if row.get("status") != "ok":
                    what = f"FAILED {row.get('status')}"
                elif "unstable" in row:
                    what = "unstable"
                elif "f_c (MPa)" not in row:  # the start of loading only
                    what = f"{row['steps']:,} steps, {row['stopped']}"
                else:
                    what = f"f_c {row['f_c (MPa)']:.2f} MPa, E_c {row['E_c(0.4) (GPa)']:.2f} GPa"
                log(f"  [{done[0]}/{len(todo)}, {time.perf_counter() - t0:.0f} s] "
                    f"{todo[k].label()}: {what} ({row.get('wall_s', 0):.0f} s)")

        out = run_sweep(run_case, cases, scheduler=scheduler, processes=processes,
                        on_done=report)
        for r, row in zip(todo, out):
            if row.get("status") == "ok":
                rows[r] = with_derived({k: v for k, v in row.items()
                                        if k not in ("status", "cache")})
            elif log:
                log(f"  FAILED {r.label()}: {row.get('status')}")
    fabric = []
    if p.fabric:
        from .fabric import fabric_case, table_4_2

        t = table_4_2()
        d, h = SIZES[size]
        for name, lo, hi in zip(t["specimens"], t["r_min"], t["r_max"]):
            if log and not report_only:
                log(f"  fabric: {name}, radii {lo}-{hi} mm")
            row = fabric_case(d, h, 1e-3 * lo, 1e-3 * hi, 1, str(cache),
                              compute=not report_only)
            if row is not None:
                fabric.append(row)
        if len(fabric) < len(t["specimens"]):
            fabric = []  # a partial set is not Table 4.2
    walls = {}
    if p.cored:  # the layers at the walls of the first packing, moulded and cored
        for kind, run in (("moulded", p.packings[0]), ("cored", p.cored[0])):
            profile = specimen_wall_profile(run, cache)
            if profile is not None:
                walls[kind] = profile
    return StudyResults(p, rows, code, fabric, walls=walls)


def specimen_wall_profile(run: Run, cache: str | Path) -> WallProfile | None:
    """The solid fraction against the distance from the walls
    (:func:`dem.packing.wall_profile.wall_profile`) of ``run``'s specimen: from ``cache``'s
    ``walls`` folder, else measured on the cached specimen and kept there (so a page can
    be written from the run records alone); None where neither is cached."""
    from ..packing.wall_profile import WallProfile, wall_profile

    path = Path(cache) / "walls" / f"{run_specimen_file(run, cache).stem}-{run.specimen}.json"
    if path.exists():
        return WallProfile.from_dict(json.loads(path.read_text()))
    spec = run_specimen(run, cache, pack=False)
    if spec is None:
        return None
    prof = wall_profile(spec)
    try:
        _write(path, prof.to_dict())
    except OSError:  # a cache that cannot be written (read-only, full): measured each time
        pass
    return prof


def cached_results(size: str = "small", *, seeds: int = 1, noise_seeds: int = NOISE_SEEDS,
                   all_values: bool = False, choice_draws: int = 1,
                   cache: str | Path | None = None) -> StudyResults:
    """Every study at ``size`` as far as the cache holds it, for the page: a study with
    no cached run is left out of the plan and named in ``missing``, so a page written
    after ``--only X`` still carries every study run before."""
    res = run_studies(None, size, seeds=seeds, noise_seeds=noise_seeds,
                      all_values=all_values, choice_draws=choice_draws, initial=True,
                      report_only=True, cache=cache, log=None)
    p = res.plan
    have = {sid for sid, runs in p.by_study.items()
            if any(r in res.rows for value in runs for r in value)}
    res.missing = [s.id for s in p.studies if s.runnable and s.id not in have]
    p.studies = [s for s in p.studies if not s.runnable or s.id in have]
    p.by_study = {sid: runs for sid, runs in p.by_study.items() if sid in have}
    return res


def with_derived(row: dict) -> dict:
    """``row`` with the values derived from its own: ``nu(0.4) gauge``, Poisson's ratio
    with the middle-third gauge's axial strain (``nu(0.4) * E_gauge / E_c(0.4)``: the same
    radial strain over the gauge's axial strain at 0.4 f_c)."""
    g, e, nu = (row.get(k) for k in ("E_c(0.4) gauge (GPa)", "E_c(0.4) (GPa)", "nu(0.4)"))
    if g is not None and e and nu is not None and math.isfinite(g) and g > 0:
        row["nu(0.4) gauge"] = nu * g / e
    return row


def _cached(p: StudyPlan, cache: Path, code: str, rerun_stale: bool = False
            ) -> tuple[dict[Run, dict], list[Run], int]:
    """The plan's runs found in the cache, those still to run, and how many of the
    cached ones came from other model source (rerun with ``rerun_stale``)."""
    rows: dict[Run, dict] = {}
    todo = []
    stale = 0
    for r in p.runs:
        path = cache / "runs" / f"{r.key()}.json"
        row = json.loads(path.read_text()) if path.exists() else None
        if row is not None and (row.get("code") == code or not rerun_stale):
            rows[r] = with_derived(row)
            stale += row.get("code") != code
            if r == p.reference and not has_diagnostics(row):
                todo.append(r)  # the page's Chapter 4 figures need them: run it again
        else:
            todo.append(r)
    return rows, todo, stale


def _status(p: StudyPlan, todo: list[Run], stale: int) -> str:
    return (f"studies: {len(p.studies)} at {p.size} size, {len(p.runs)} runs "
            f"({len(p.runs) - len(todo)} cached, {len(todo)} to run)"
            + (f"; {stale} cached runs are from other model source (--rerun-stale "
               "runs them again)" if stale else ""))


def plan_status(only: Iterable[str] | None = None, size: str = "small", seeds: int = 1,
                noise_seeds: int = NOISE_SEEDS, cache: str | Path | None = None,
                all_values: bool = False, rerun_stale: bool = False,
                choice_draws: int = 1) -> str:
    """One line: how many runs the studies need and how many are cached already."""
    p = plan(only, size, seeds, noise_seeds, all_values, choice_draws)
    _, todo, stale = _cached(p, Path(cache or default_cache()), code_hash(), rerun_stale)
    return _status(p, todo, stale)


@dataclass
class StudyResults:
    """The plan and each run's row; :meth:`series` gives a study's curve of results."""

    plan: StudyPlan
    rows: dict[Run, dict]
    code: str
    fabric: list[dict] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)  # studies with no cached run
    #: solid fraction against the distance from the walls (dem.packing.wall_profile) of
    #: the first packing, "moulded" and "cored", where cached (specimen_wall_profile)
    walls: dict = field(default_factory=dict)

    def stale(self) -> int:
        """Runs whose result came from other model source than this one's."""
        return sum(r.get("code") != self.code for r in self.rows.values())

    def noise(self, metric: str, packings: bool = False) -> tuple[float, float]:
        """Mean and coefficient of variation of ``metric`` over the reference runs: the
        strength draws on one packing, or (``packings``) packings and draws together."""
        runs = self.plan.packings if packings else self.plan.noise
        v = np.array([self.rows[r][metric] for r in runs
                      if r in self.rows and metric in self.rows[r]], float)
        if v.size == 0:
            return float("nan"), float("nan")
        m = float(np.mean(v))
        return m, float(np.std(v, ddof=1) / abs(m)) if v.size > 1 and m else float("nan")

    def paired(self, runs: Iterable[Run], metric: str) -> list[tuple[Run, float]]:
        """Each run with its relative change of ``metric`` against the reference run of
        its own packing and strength draw (the run with no change), where both are cached
        and give a finite change; in the order of ``runs``."""
        out = []
        for r in runs:
            ref = Run(r.size, r.seed, (), r.packing, r.specimen)
            a, b = self.rows.get(ref), self.rows.get(r)
            if a and b and metric in a and metric in b:
                with np.errstate(divide="ignore", invalid="ignore"):
                    change = np.float64(b[metric]) / np.float64(a[metric]) - 1.0
                if np.isfinite(change):
                    out.append((r, float(change)))
        return out

    def paired_changes(self, runs: Iterable[Run], metric: str) -> np.ndarray:
        """The changes of :meth:`paired` alone."""
        return np.array([c for _, c in self.paired(runs, metric)], float)

    def series(self, study_id: str, metric: str, valid_only: bool = True
               ) -> tuple[np.ndarray, np.ndarray]:
        """The study's values (thesis unit) and the mean of ``metric`` over seeds at each
        (NaN where a run failed, or with ``valid_only`` ran above the critical step)."""
        study = next(s for s in self.plan.studies if s.id == study_id)
        xs = np.array(_values(study, self.plan.all_values), float)
        ys = []
        for runs in self.plan.by_study[study_id]:
            v = [self.rows[r][metric] for r in runs
                 if r in self.rows and metric in self.rows[r]
                 and not (valid_only and self.rows[r].get("above_critical"))]
            ys.append(float(np.mean(v)) if v else float("nan"))
        return xs, np.array(ys, float)

    def run_rows(self, study_id: str) -> list[list[dict]]:
        """Each value's rows (one per seed that finished)."""
        return [[self.rows[r] for r in runs if r in self.rows]
                for runs in self.plan.by_study[study_id]]

    def total_wall(self) -> float:
        return float(sum(r.get("wall_s", 0.0) for r in self.rows.values()))
