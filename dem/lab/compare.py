"""Comparing bond models: one packing and one strength draw through each model.

:func:`compare_bond_models` crushes the same specimen with each named bond model (any
registered law with ``from_material``: ``"tbbm"``, ``"edem"``, ``"parallel_bond"`` or a
user's ``"package.module:Class"``), each at its own step (the material's ``dt`` or 0.8 of
the model's critical step, whichever is smaller), and writes one table (f_c, eps_c,
E_c(0.4), nu(0.4), broken bonds by mode, residual stress, steps, wall time) and two
overlaid plots: stress against strain, and broken bonds by mode against strain.
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from .compression import CompressionTest
from .parameters import BondedMaterial
from .result import CompressionResult
from .stopping import StopCriteria

#: columns of the comparison table, with units
COLUMNS = ("model", "f_c_MPa", "eps_c", "E_c04_GPa", "nu04", "broken_compression",
           "broken_tension", "broken_shear", "broken_other", "residual_MPa", "dt_s", "steps",
           "wall_s")


@dataclass
class BondModelComparison:
    """The results per model (:class:`CompressionResult`) and the table rows."""

    results: dict[str, CompressionResult]
    rows: list[dict] = field(default_factory=list)
    files: dict[str, Path] = field(default_factory=dict)

    def table(self) -> str:
        """The rows as aligned text."""
        head = (f"{'model':<24} {'f_c MPa':>8} {'eps_c':>8} {'E_c GPa':>8} {'nu':>6} "
                f"{'comp':>6} {'tens':>6} {'shear':>6} {'resid':>7} {'steps':>7} {'wall s':>7}")
        lines = [head]
        for r in self.rows:
            lines.append(f"{r['model']:<24} {r['f_c_MPa']:8.2f} {r['eps_c']:8.5f} "
                         f"{r['E_c04_GPa']:8.2f} {r['nu04']:6.3f} {r['broken_compression']:6d} "
                         f"{r['broken_tension']:6d} {r['broken_shear']:6d} "
                         f"{r['residual_MPa']:7.2f} {r['steps']:7d} {r['wall_s']:7.1f}")
        return "\n".join(lines)


def markdown_table(rows) -> list[str]:
    """Markdown lines of the comparison's rows (dicts with :data:`COLUMNS`, as
    ``bond_models.csv`` holds them)."""
    lines = ["| model | f_c (MPa) | eps_c | E_c(0.4) (GPa) | nu(0.4) | broken: compression / "
             "tension / shear | residual (MPa) | dt (s) | steps | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        broken = " / ".join(f"{int(r[k]):,}" for k in ("broken_compression",
                                                       "broken_tension", "broken_shear"))
        lines.append(f"| {r['model']} | {float(r['f_c_MPa']):.2f} | {float(r['eps_c']):.5f} | "
                     f"{float(r['E_c04_GPa']):.2f} | {float(r['nu04']):.3f} | {broken} | "
                     f"{float(r['residual_MPa']):.2f} | {float(r['dt_s']):.1e} | "
                     f"{int(r['steps']):,} | {float(r['wall_s']):.1f} |")
    return lines


def model_test(specimen, material: BondedMaterial, model: str) -> CompressionTest:
    """The compression test of ``specimen`` with bond model ``model``, its step the
    material's ``dt`` or 0.8 of the critical step, whichever is smaller."""
    mat = material.with_(bond_model=model)
    test = CompressionTest(specimen, mat)
    crit = test.sim.time_step_estimate().critical
    if np.isfinite(crit) and mat.dt > 0.8 * crit:
        test = CompressionTest(specimen, mat.with_(dt=0.8 * crit))
    return test


def compare_bond_models(specimen, models=("tbbm", "edem", "parallel_bond"), *,
                        material: BondedMaterial | None = None,
                        stop: StopCriteria | None = None, out: str | Path | None = None,
                        log: Callable[[str], None] | None = None) -> BondModelComparison:
    """Crush ``specimen`` (a packing or its ``.npz``) once per bond model of ``models``
    with ``material`` (default: the reference case G) and the same strength draws; write
    ``bond_models.csv``, ``bond_models_stress_strain.png`` and ``bond_models_broken.png``
    into ``out`` when given."""
    models = [m.strip() for m in (models.split(",") if isinstance(models, str) else models)]
    if not models or any(not m for m in models):
        raise InputError("models must name at least one bond model (e.g. 'tbbm,edem')")
    if len(set(models)) != len(models):
        raise InputError(f"models = {models}: a model is named twice")
    material = material or BondedMaterial.reference()
    for m in models:  # every name checked before any run
        material.with_(bond_model=m)
    stop = stop or StopCriteria(post_peak=0.6, max_strain=0.004)
    results: dict[str, CompressionResult] = {}
    rows = []
    for m in models:
        test = model_test(specimen, material, m)
        if log:
            log(f"{m}: {test.bonds.n_bonds} bonds ({type(test.bonds).__name__}), "
                f"dt = {test.sim.dt:.3e} s; crushing ...")
        t0 = time.perf_counter()
        res = test.run(stop, progress=log)
        wall = time.perf_counter() - t0
        results[m] = res
        b, bm = res.bulk, res.info["broken_by_mode"]
        rows.append({"model": m, "f_c_MPa": b.f_c / 1e6, "eps_c": b.eps_c,
                     "E_c04_GPa": b.E_c04 / 1e9, "nu04": b.nu04,
                     "broken_compression": bm.get("compression", 0),
                     "broken_tension": bm.get("tension", 0), "broken_shear": bm.get("shear", 0),
                     "broken_other": bm.get("other", 0), "residual_MPa": b.residual / 1e6,
                     "dt_s": test.sim.dt, "steps": int(res.info["steps"]), "wall_s": wall})
        if log:
            log(f"{m}: f_c {b.f_c / 1e6:.2f} MPa, E_c(0.4) {b.E_c04 / 1e9:.2f} GPa, "
                f"{wall:.1f} s")
    cmp = BondModelComparison(results, rows)
    if out is not None:
        cmp.files = write_comparison(cmp, Path(out))
    return cmp


def plate_travel(res: CompressionResult) -> np.ndarray:
    """The plates' approach over the initial gap: the axial strain by plate travel, which
    grows monotonically (the measured strain includes the plate overlaps and can run
    back near the peak)."""
    gap = res.series["z_top"] - res.series["z_bottom"]
    return 1.0 - gap / gap[0]


def write_comparison(cmp: BondModelComparison, out: Path) -> dict[str, Path]:
    """The table (CSV) and the two overlaid plots of ``cmp`` in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    files = {"table": out / "bond_models.csv"}
    with open(files["table"], "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in cmp.rows:
            w.writerow(r)
    travel_label = ("plate travel / initial height (10$^{-3}$; monotonic, unlike the "
                    "measured strain)")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for m, res in cmp.results.items():
        ax.plot(1e3 * plate_travel(res), res.stress / 1e6, label=m)
    ax.set_xlabel(travel_label)
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title("Uniaxial compression: one packing and strength draw, each bond model")
    ax.legend(loc="best", frameon=True)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files["stress_strain"] = out / "bond_models_stress_strain.png"
    fig.savefig(files["stress_strain"], dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    styles = {"tension": "-", "shear": "--", "compression": ":"}
    for k, (m, res) in enumerate(cmp.results.items()):
        colour = f"C{k}"
        n0 = max(int(res.info["bonds"]), 1)
        for mode, ls in styles.items():
            y = 100.0 * res.series[f"broken_{mode}"] / n0
            if np.any(y > 0):
                ax.plot(1e3 * plate_travel(res), y, ls, color=colour, label=f"{m}: {mode}")
    ax.set_xlabel(travel_label)
    ax.set_ylabel("broken bonds (% of bonds at the start)")
    ax.set_title("Broken bonds by failure mode")
    ax.legend(loc="upper left", frameon=True, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files["broken"] = out / "bond_models_broken.png"
    fig.savefig(files["broken"], dpi=120)
    plt.close(fig)
    return files
