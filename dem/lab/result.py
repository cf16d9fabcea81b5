"""What a compression test leaves: the sampled curve, the bulk properties, the
broken-bond log and the damage per particle, written as CSV, JSON and PNGs."""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.figure_batch import FigureJob, draw_figures
from ..io.plots import plot_broken_bonds, plot_damage_slice, plot_stress_strain
from .diagnostics import (
    accepted_ranges,
    bonds_per_particle,
    inclination_shares,
    plot_bond_orientation,
    plot_bonds_per_particle,
    plot_radial_pairs,
    plot_secant_and_poisson,
    poisson_ratio,
    secant_modulus,
)
from .measures import BulkProperties, bulk_properties

_MODES = ("compression", "tension", "shear", "other")


@dataclass
class CompressionResult:
    """Outcome of a :class:`~dem.lab.CompressionTest`.

    ``series``: the monitor columns (:data:`dem.lab.monitor.COLUMNS`, then each
    radial-strain pair's strain), SI units.
    ``bulk``: :class:`~dem.lab.measures.BulkProperties`. ``positions``/``radii``
    (m) and ``damage`` (``1 - B/B0``) at the end; ``breaks``: the broken-bond log
    (``step, mode, location``...); ``info``: counts, timing and parameters.
    """

    series: dict[str, np.ndarray]
    bulk: BulkProperties
    positions: np.ndarray
    radii: np.ndarray
    damage: np.ndarray
    breaks: dict[str, np.ndarray]
    info: dict = field(default_factory=dict)

    @classmethod
    def from_test(cls, test, reason: str, wall: float, steps: int) -> CompressionResult:
        s = test.monitor.arrays()
        broken = s["broken_compression"] + s["broken_tension"] + s["broken_shear"] + \
            s["broken_other"]
        bulk = bulk_properties(s["strain"], s["stress"], s["radial_strain"], broken=broken,
                               n_bonds=test.n_bonds0, tension=s["broken_tension"])
        sim = test.sim
        info = {"particles": int(sim.state.n), "bonds": test.n_bonds0,
                "bonds_per_particle": 2 * test.n_bonds0 / sim.state.n,
                "height_m": test.h0, "area_m2": test.area, "dt_s": sim.dt,
                "plate_speed_m_s": test.plate_speed, "steps": int(steps),
                "wall_s": float(wall), "us_per_step": 1e6 * wall / max(steps, 1),
                "stopped": reason, "porosity": float(test.packing.report.porosity)
                if hasattr(test.packing.report, "porosity") else float("nan"),
                "material": test.material.as_dict(),
                "broken_by_mode": {m: int(s[f"broken_{m}"][-1]) for m in _MODES}}
        i, j = test.bonds.i, test.bonds.j  # every bond made, broken or not
        counts = bonds_per_particle(sim.state.n, i, j)
        info["bonds_per_particle_histogram"] = np.bincount(counts).tolist()
        info["bond_inclination_share_10deg"] = inclination_shares(
            test.packing.positions, i, j).tolist()
        return cls(s, bulk, sim.state.pos.copy(), sim.state.radius.copy(),
                   sim.particle_damage(), sim.breakage.arrays(), info)

    # ------------------------------------------------------------------ views
    @property
    def strain(self) -> np.ndarray:
        return self.series["strain"]

    @property
    def stress(self) -> np.ndarray:
        return self.series["stress"]

    def summary(self) -> str:
        """The bulk properties and the run, as lines of text."""
        b, i = self.bulk, self.info
        bm = i["broken_by_mode"]
        tot = max(sum(bm.values()), 1)
        return "\n".join([
            f"f_c       {b.f_c / 1e6:8.2f} MPa     eps_c   {b.eps_c:.6f}",
            f"E_c(0.4)  {b.E_c04 / 1e9:8.2f} GPa     nu(0.4) {b.nu04:.4f}",
            f"broken bonds: {100 * b.broken_04:.2f} % at 0.4 f_c, {100 * b.broken_peak:.2f} %"
            f" at f_c, {100 * b.broken_end:.2f} % at the end; by mode "
            + ", ".join(f"{m} {100 * n / tot:.1f} %" for m, n in bm.items() if n or m != "other"),
            f"residual stress {b.residual / 1e6:.2f} MPa; stopped: {i['stopped']}",
            f"{i['particles']} particles, {i['bonds']} bonds; {i['steps']} steps in "
            f"{i['wall_s']:.1f} s ({i['us_per_step']:.0f} us/step)"])

    def failure_plane(self) -> tuple[np.ndarray, float]:
        """Unit normal of the plane best fitting the bonds broken after the peak, and its
        inclination to the horizontal (degrees; 90 = a vertical split). A rough indicator:
        the least-squares plane of all post-peak breaks, which a diffuse or conical
        pattern does not fit well. NaN when fewer than 10 bonds broke after the peak."""
        kp = int(np.argmax(self.stress))
        after = self.breaks["step"] > self.series["step"][kp]
        loc = self.breaks["location"][after]
        if loc.shape[0] < 10:
            return np.full(3, np.nan), float("nan")
        c = loc - loc.mean(axis=0)
        _, vecs = np.linalg.eigh(c.T @ c)
        n = vecs[:, 0]
        angle = float(np.degrees(np.arccos(min(1.0, abs(n[2])))))
        return n, angle

    # ------------------------------------------------------------------ output
    def save(self, out: str | Path, *, prefix: str = "compression",
             title: str = "Uniaxial compression",
             figures: Mapping[str, FigureJob] | None = None) -> dict[str, Path]:
        """Write ``<prefix>_curve.csv``, ``_summary.json`` and the figures of
        :meth:`figure_jobs` in ``out``, with the further ``figures`` (``name -> (path,
        draw)``) drawn in the same batch (:func:`~dem.io.figure_batch.draw_figures`)."""
        paths = self.save_data(out, prefix=prefix)
        jobs = {**self.figure_jobs(out, prefix=prefix, title=title), **(figures or {})}
        paths.update(draw_figures(jobs))
        return paths

    def save_data(self, out: str | Path, *, prefix: str = "compression") -> dict[str, Path]:
        """Write ``<prefix>_curve.csv`` (the monitor's columns, the secant modulus and
        Poisson's ratio) and ``<prefix>_summary.json`` in ``out``."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        paths: dict[str, Path] = {}
        derived = {"secant_modulus": secant_modulus(self.strain, self.stress),
                   "poisson_ratio": poisson_ratio(self.strain, self.series["radial_strain"])}
        names = list(self.series)
        data = np.column_stack([self.series[c] for c in names] + list(derived.values()))
        paths["curve"] = out / f"{prefix}_curve.csv"
        np.savetxt(paths["curve"], data, delimiter=",",
                   header=",".join([*names, *derived]), comments="", fmt="%.10g")
        normal, angle = self.failure_plane()
        summary = {"bulk": self.bulk.as_dict(), "thesis_units": self.bulk.table_row(),
                   "failure_plane_normal": normal.tolist(),
                   "failure_plane_inclination_deg": angle,
                   "table_4_7": accepted_ranges(self.bulk), **self.info}
        paths["summary"] = out / f"{prefix}_summary.json"
        paths["summary"].write_text(json.dumps(summary, indent=2, default=float))
        return paths

    def figure_jobs(self, out: str | Path, *, prefix: str = "compression",
                    title: str = "Uniaxial compression") -> dict[str, FigureJob]:
        """The figures of the test, ``name -> (path, draw)``, not yet drawn: the
        stress-strain curve, the broken bonds, the damage slice, the normalised curve,
        the secant modulus and Poisson's ratio, and where the run has them the radial
        pairs, the bond orientation at the peak and the bonds per particle."""
        from .eurocode import plot_normalised

        gap = self.series["z_top"] - self.series["z_bottom"]
        travel = 1.0 - gap / gap[0]  # plate travel over the initial height
        counts = {m: self.series[f"broken_{m}"] for m in _MODES}
        # name -> draw(path); each figure goes to <out>/<prefix>_<name>.png
        draws: dict[str, Callable[[Path], object]] = {
            "stress_strain": lambda p: plot_stress_strain(
                self.strain, self.stress, p, title=title, travel_strain=travel),
            "broken_bonds": lambda p: plot_broken_bonds(
                travel, counts, p, total_bonds=self.info["bonds"],
                xlabel="plate travel / initial height (\u2030; monotonic, unlike the "
                       "measured strain)"),
            "damage_slice": self.plot_damage,
            "normalised": lambda p: plot_normalised([self], p),
            "secant_poisson": lambda p: plot_secant_and_poisson(
                self.strain, self.stress, self.series["radial_strain"], p)}
        pairs = [c for c in self.series if c.startswith("radial_strain_pair_")]
        if pairs:
            draws["radial_pairs"] = lambda p: plot_radial_pairs(
                self.strain, self.stress, np.column_stack([self.series[c] for c in pairs]),
                p, radial_strain=self.series["radial_strain"])
        at_peak = self.info.get("bond_inclination_share_10deg_at_peak")
        if at_peak:
            draws["bond_orientation"] = lambda p: plot_bond_orientation(
                self.info["bond_inclination_share_10deg"], at_peak, p)
        hist = self.info.get("bonds_per_particle_histogram")
        if hist:
            draws["bonds_per_particle"] = lambda p: plot_bonds_per_particle(
                np.repeat(np.arange(len(hist)), hist), p)
        paths = {name: Path(out) / f"{prefix}_{name}.png" for name in draws}
        return {name: (paths[name], functools.partial(draw, paths[name]))
                for name, draw in draws.items()}

    def plot_damage(self, path: str | Path) -> Path:
        """Damage in a vertical slab through the axis, turned so that the slab contains the
        normal of :meth:`failure_plane` (an inclined plane then shows edge-on)."""
        pos = self.positions
        c = pos.mean(axis=0)
        normal, angle = self.failure_plane()
        phi = 0.0 if not np.isfinite(angle) or abs(normal[2]) > 0.999 else \
            float(np.arctan2(normal[1], normal[0]))
        cs, sn = np.cos(phi), np.sin(phi)
        rel = pos - c
        turned = np.column_stack([cs * rel[:, 0] + sn * rel[:, 1],
                                  -sn * rel[:, 0] + cs * rel[:, 1], rel[:, 2]]) + c
        title = "damage 1 - B/B0, vertical slice through the axis"
        plane = None
        if np.isfinite(angle):  # through the centroid of the post-peak breaks, turned
            after = self.breaks["step"] > self.series["step"][int(np.argmax(self.stress))]
            p0 = self.breaks["location"][after].mean(axis=0) - c
            p0 = np.array([cs * p0[0] + sn * p0[1], -sn * p0[0] + cs * p0[1], p0[2]]) + c
            n = np.array([cs * normal[0] + sn * normal[1], -sn * normal[0] + cs * normal[1],
                          normal[2]])
            plane = (p0, n)
        return plot_damage_slice(turned, self.radii, np.nan_to_num(self.damage), path,
                                 normal="y", at=float(c[1]), title=title, plane=plane,
                                 plane_label=f"plane fitted to the post-peak breaks, "
                                             f"{angle:.0f}\u00b0 to the horizontal")
