"""Verification case G: the reference compression test, one or several seeds, printed
beside thesis Table 4.6; the default is a 50 x 100 mm specimen that runs in about a
minute, ``full=True`` the thesis-size 100 x 200 mm cylinder."""

from __future__ import annotations

import csv
import os
import time
from collections.abc import Callable
from pathlib import Path

from ..io.files import write_text_atomic
from .compression import CompressionTest
from .diagnostics import OrientationAtPeak, format_table_4_7
from .eurocode import (
    plot_eurocode_comparison,
    plot_normalised,
    plot_stiffness_strength,
    secant_report,
)
from .measures import summarise
from .parameters import BondedMaterial
from .result import CompressionResult
from .seed_tables import TABLE_4_6, read_rows, seeds_table
from .specimens import reference_cylinder, small_cylinder
from .stopping import StopCriteria
from .warmup import crush_kernels_meanwhile


def default_cache() -> Path:
    """Where packed specimens are kept between runs (``$DEM_CACHE`` or ~/.cache/dem)."""
    root = os.environ.get("DEM_CACHE") or Path.home() / ".cache" / "dem"
    return Path(root) / "specimens"


def case_g(*, full: bool = False, seeds: int = 1, out: str | Path = "runs/compress",
           cache: str | Path | None = None, record: bool = True, max_strain: float = 0.004,
           post_peak: float = 0.6, dt: float | None = None, max_wall: float | None = None,
           specimen=None, log: Callable[[str], None] = print,
           warm_up: bool = False) -> list[CompressionResult]:
    """Run case G for ``seeds`` strength seeds (0, 1, ...); write each seed's outputs in
    ``out`` and ``bulk_properties.csv``; print the table beside Table 4.6.

    As in the thesis (Section 4.6: "the only difference between them being the random
    number used in the determination of the bond strengths"), every seed crushes the
    same packed specimen (packing seed 1, or ``specimen`` when given) and redraws only
    the bond strengths.

    ``warm_up``: where the specimen has to be packed, compile the crush's kernels in a
    second process meanwhile (:mod:`dem.lab.warmup`; what ``dem compress`` does)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cache = default_cache() if cache is None else Path(cache)
    t0 = time.perf_counter()
    mat = BondedMaterial.reference(dt=dt or (1e-7 if full else 2e-7))
    if specimen is None:
        size = (0.1, 0.2) if full else (0.05, 0.1)  # the moulds of the two cylinders
        meanwhile = (lambda: crush_kernels_meanwhile(*size, mat.dt)) if warm_up else None
        specimen = (reference_cylinder if full else small_cylinder)(
            seed=1, cache=cache, verbose=True, meanwhile=meanwhile)
    log(f"specimen ready in {time.perf_counter() - t0:.1f} s: {specimen.n} particles, "
        f"porosity {specimen.report.porosity:.3f}")
    stop = StopCriteria(post_peak=post_peak, max_strain=max_strain, max_wall=max_wall)
    results = []
    for seed in range(seeds):
        test = CompressionTest(specimen, mat.with_(seed=seed),
                               record=out / f"seed{seed}.rrd" if record and seed == 0 else None)
        if seed == 0:
            for line in test.describe():
                log(line)
        log(f"seed {seed}: crushing ...")
        orientation = OrientationAtPeak(lambda s, t=test: t.stress_now(s), test.bonds)
        test.sim.add_operation(orientation, test.sample_every)
        res = test.run(stop, progress=log)
        res.info["bond_inclination_share_10deg_at_peak"] = orientation.shares.tolist()
        results.append(res)
        eurocode = out / f"seed{seed}_eurocode.png"
        figures = {"eurocode": (eurocode, lambda r=res, p=eurocode: plot_eurocode_comparison(
            r.strain, r.stress, p))}
        if seed == seeds - 1:  # the figures of all the seeds, in the last seed's batch
            figures.update(summary_figures(results, out))
        res.save(out, prefix=f"seed{seed}", figures=figures,
                 title=f"Case G{' (thesis size)' if full else ' (50 x 100 mm)'}, seed {seed}")
        log(res.summary())
        log(secant_report(res.strain, res.stress))
        log(format_table_4_7(res.bulk))
    rows = [r.bulk for r in results]
    with open(out / "bulk_properties.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        keys = list(rows[0].table_row())
        w.writerow(["seed", *keys, "failure plane (deg)", "particles", "bonds", "steps",
                    "wall_s"])
        for k, (r, res) in enumerate(zip(rows, results)):
            i = res.info
            w.writerow([k, *(f"{v:.6g}" for v in r.table_row().values()),
                        f"{res.failure_plane()[1]:.6g}", i["particles"], i["bonds"],
                        i["steps"], f"{i['wall_s']:.1f}"])
    table = seeds_table(read_rows(out / "bulk_properties.csv"))
    write_text_atomic(out / "bulk_properties.md", "\n".join(table) + "\n")
    log(table_beside_thesis(rows, full, specimen.n))
    log(f"outputs in {out}/ ({time.perf_counter() - t0:.0f} s in all)")
    return results


def summary_figures(results: list[CompressionResult], out: Path) -> dict:
    """The figures over every seed's result, ``name -> (path, draw)``: the normalised
    curves of all the seeds (when there are several) and stiffness against strength."""
    figures = {}
    if len(results) > 1:
        path = out / "normalised_all.png"
        figures["normalised_all"] = (path, lambda: plot_normalised(
            results, path, labels=[f"seed {k}" for k in range(len(results))]))
    path_ss = out / "stiffness_strength.png"
    figures["stiffness_strength"] = (path_ss, lambda: plot_stiffness_strength(
        [(r.bulk.f_c, r.bulk.E_c04) for r in results], path_ss))
    return figures


def table_beside_thesis(rows, full: bool, particles: int | None = None) -> str:
    """Our mean (CoV) of each Table 4.6 property beside the thesis' and the difference."""
    s = summarise(rows)
    head = (f"{'property':<16}{'this run':>12}{'CoV %':>8}{'thesis':>12}{'CoV %':>8}"
            f"{'diff %':>9}")
    size = "thesis-size specimen" if full else "50 x 100 mm specimen (thesis: 100 x 200)"
    if particles is not None:
        size += f", {particles} particles"
    lines = [f"Case G, {len(rows)} strength seed(s) on one packing (as the thesis), {size}",
             head, "-" * len(head)]
    for key, (tm, tc) in TABLE_4_6.items():
        m, c = s[key]
        cov = f"{c:8.2f}" if c == c else f"{'-':>8}"
        lines.append(f"{key:<16}{m:12.4g}{cov}{tm:12.4g}{tc:8.2f}{100 * (m / tm - 1):9.1f}")
    for key in ("broken at 0.4 f_c (%)", "broken at f_c (%)", "tension share (%)"):
        lines.append(f"{key:<22}{s[key][0]:6.2f}")
    return "\n".join(lines)
