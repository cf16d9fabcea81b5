"""FRP-to-concrete near-end supported single-shear test (thesis Section 7.2.3, Fig 7.16).

    python examples/frp_single_shear.py [--quick] [--speed M_PER_S] [--max-slip M] [--out DIR]
    python examples/frp_single_shear.py --quick --sensitivity   # what sets the peak

A concrete block of bonded spheres (the thesis' radii, 1.28-3.02 mm, case G bonds) with
an FRP strip of bonded spheres (one layer of 1 mm spheres on a square lattice) lying
on its top face. Three bond types: inside the concrete (case G), inside the FRP (stiff
and strong) and across the interface (the adhesive: its strengths ten times the
concrete bond's, as an epoxy's tensile strength is about ten times concrete's). The
block bears on a rigid plate over the lower 60 % of its loaded end face (near-end
supported, as in Yao et al.'s 2005 tests); its bottom layer is held vertically (a
roller). The strip's free end is gripped and pulled along the strip at 100 mm/s.

The default block is 100 x 50 x 50 mm with a 24 mm strip bonded over 90 mm (a scaled
slice of the laboratory test); ``--quick`` a 60 x 40 x 30 mm block with a 20 mm strip
bonded over 50 mm. The strip's E_b is chosen so that its axial rigidity E_p t_p (39.3
kN/mm over its 2 mm thickness) is that of a 0.17 mm CFRP sheet of 230 GPa.

Prints the peak (debonding) load beside Chen and Teng's (2001) model
(:func:`dem.lab.single_shear.chen_teng`) for f_c' = 30.0 MPa, the mean of five strength
seeds of the same concrete on the 50 x 100 mm cylinder (docs/lab.md), and where the
bonds broke in the failure (after the load first reached half its peak: before that
only the weakest bonds of the strength draw break, all over the block). Writes
``load_slip.csv`` and ``load_slip.png`` (pull force in kN against the slip of the
loaded end in mm, the strip's last bonded column against the block's face at the
support), ``damage.png`` (broken bonds, side view), ``broken_bonds.npz`` and
``summary.json``.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dem import Simulation
from dem.bonding import create_bonds
from dem.contacts.hertz_mindlin import HertzMindlin
from dem.contacts.timoshenko import TimoshenkoBond
from dem.lab import BondedMaterial
from dem.lab.compression import material_table
from dem.lab.reference import default_cache
from dem.lab.single_shear import ChenTeng, chen_teng, lattice_rigidity, strip_lattice
from dem.lab.specimens import R_MAX, R_MIN, thin_box
from dem.materials import Material
from dem.state import ParticleState
from dem.walls import MeshWall

CONCRETE, PLATE, FRP = 0, 1, 2  # material indices
F_C = 30.0e6  # f_c' of the case G concrete, 50 x 100 mm cylinder, five seeds (Pa)
TOP_LAYER = 0.01  # depth (m) counted as the top concrete layer: about two mean diameters


@dataclass
class Geometry:
    """Block ``length x width x height`` (m), strip ``strip_width`` (m), bonded over
    ``bonded`` (m) up to the loaded end, ``free`` (m) beyond it, gripped over ``grip``."""

    length: float = 0.10
    width: float = 0.05
    height: float = 0.05
    strip_width: float = 0.024
    bonded: float = 0.09
    free: float = 0.016
    grip: float = 0.004
    strip_radius: float = 1.0e-3
    layers: int = 1
    support_gap: float = 0.4  # share of the height the plate leaves clear at the top

    @classmethod
    def quick(cls) -> Geometry:
        return cls(length=0.06, width=0.04, height=0.03, strip_width=0.02, bonded=0.05)


@dataclass
class Bonds:
    """TBBM parameters of the FRP and adhesive bonds (Pa); the concrete is case G."""

    E_frp: float = 25e9  # with 1 mm spheres, one layer: E_p t_p = 39.3 kN/mm
    S_frp: float = 2.0e9
    E_adh: float = 35e9
    S_adh: tuple[float, float, float] = (5e9, 600e6, 600e6)  # (S_C, S_T, S_S)
    cov_adh: float = 0.2
    eta_adh: float = 1.3  # contact radius multiplier across the rough interface


@dataclass
class ShearResult:
    """The curve (columns of ``rows``), the peak, Chen and Teng's load, the broken bonds."""

    rows: dict[str, np.ndarray]
    peak: float
    peak_index: int
    chen_teng: ChenTeng
    rigidity: float
    rigidity_measured: float
    shares: dict[str, float]
    broken: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    info: dict = field(default_factory=dict)


class SingleShear:
    """The scene: block, strip, three bond laws, the bearing plate, the roller and the grip."""

    def __init__(self, geo: Geometry, bonds: Bonds, mat: BondedMaterial, *, speed: float,
                 seed: int = 1, cache: str | Path | None = None):
        self.geo, self.bp, self.mat, self.speed = geo, bonds, mat, speed
        g = geo
        block = thin_box((g.length, g.width, g.height), r_min=R_MIN, r_max=R_MAX, seed=seed,
                         cache=cache)
        rf = g.strip_radius
        yc = 0.5 * g.width
        strip = strip_lattice(g.length - g.bonded, g.length + g.free, yc - 0.5 * g.strip_width,
                              g.strip_width, g.height, rf, g.layers)
        nc = block.positions.shape[0]
        pos = np.vstack([block.positions, strip])
        rad = np.concatenate([block.radii, np.full(strip.shape[0], rf)])
        kind = np.concatenate([np.full(nc, CONCRETE), np.full(strip.shape[0], FRP)])
        st = ParticleState(pos, rad, mat.density, material=kind)
        sim = Simulation(st, dt=mat.dt, damping=mat.damping)
        tab = material_table(mat)
        tab.add(Material("frp", mat.E_p, mat.nu_p, mat.density))
        h_sup = (1.0 - g.support_gap) * g.height
        thick = 0.01
        self.support = MeshWall.box((thick, 1.5 * g.width, h_sup),
                                    center=(g.length + 0.5 * thick, yc, 0.5 * h_sup),
                                    material=PLATE, name="support")
        sim.add_contact_law(HertzMindlin(tab, walls=[self.support]))
        self.concrete = create_bonds(sim, TimoshenkoBond.from_material(mat), mat.eta,
                                     types="material", between=[(CONCRETE, CONCRETE)])
        self.concrete.assign_material_strengths(mat)
        s = bonds.S_frp
        self.frp = create_bonds(sim, TimoshenkoBond(bonds.E_frp, 0.3, strength=(s, s, s),
                                                    seed=mat.seed + 1), mat.eta,
                                types="material", between=[(FRP, FRP)])
        c = bonds.cov_adh
        self.adhesive = create_bonds(sim, TimoshenkoBond(bonds.E_adh, mat.nu_b,
                                                         strength=bonds.S_adh, cov=(c, c, c),
                                                         seed=mat.seed + 2),
                                     bonds.eta_adh, types="material", between=[(CONCRETE, FRP)])
        z = st.pos[:, 2]
        x = st.pos[:, 0]
        conc = kind == CONCRETE
        self.base = np.flatnonzero(conc & (z - rad < 0.5 * R_MIN))
        sim.fix(self.base, "z")
        self.grip = np.flatnonzero((kind == FRP) & (x > g.length + g.free - g.grip))
        sim.prescribe(self.grip, "all", (speed, 0.0, 0.0, 0.0, 0.0, 0.0))
        # the slip of the loaded end: the strip's last bonded column against the block's
        # face at the support (the concrete near the top may break away with the strip)
        self.end_frp = np.flatnonzero((kind == FRP) & (x > g.length - 2 * rf) & (x < g.length))
        self.end_conc = np.flatnonzero(conc & (x + rad > g.length - 0.5 * R_MIN)
                                       & (z < h_sup))  # the face bearing on the support
        # the free length, for the strip's measured rigidity
        self.free_a = np.flatnonzero((kind == FRP) & (x > g.length + 2 * rf)
                                     & (x < g.length + 4 * rf))
        self.free_b = np.flatnonzero((kind == FRP) & (x > g.length + g.free - g.grip - 2 * rf)
                                     & (x < g.length + g.free - g.grip))
        self.b_p = float(np.ptp(strip[:, 1]) + 2 * rf)
        self.sim, self.state = sim, st
        self.rows: list[list[float]] = []

    def sample(self, sim: Simulation) -> None:
        """One row of the curve: pull and support force (N), slip (m), grip displacement
        (m), strain of the free length and the broken bonds of each law."""
        st = self.state
        u = st.pos[:, 0] - st.pos0[:, 0]
        pull = -float(st.force[self.grip, 0].sum())
        slip = float(u[self.end_frp].mean() - u[self.end_conc].mean())
        xa = float(st.pos[self.free_a, 0].mean() - st.pos[self.end_frp, 0].mean())
        xb = float(st.pos[self.free_b, 0].mean() - st.pos[self.end_frp, 0].mean())
        xa0 = float(st.pos0[self.free_a, 0].mean() - st.pos0[self.end_frp, 0].mean())
        xb0 = float(st.pos0[self.free_b, 0].mean() - st.pos0[self.end_frp, 0].mean())
        strain = ((xb - xa) - (xb0 - xa0)) / (xb0 - xa0)
        self.rows.append([sim.step_count, sim.time, pull, float(self.support.force[0]), slip,
                          float(u[self.grip].mean()), strain,
                          *(int(np.count_nonzero(~law.intact))
                            for law in (self.concrete, self.adhesive, self.frp))])

    COLUMNS = ("step", "time_s", "pull_N", "support_N", "slip_m", "grip_m", "free_strain",
               "broken_concrete", "broken_adhesive", "broken_frp")

    def run(self, *, sample_every: int = 100, drop: float = 0.25, max_slip: float = 1.5e-3,
            max_steps: int = 2_000_000, progress=None) -> dict[str, np.ndarray]:
        """Pull until the load falls to ``drop`` of its peak, the slip passes ``max_slip``
        (m) or ``max_steps``; return the curve's columns."""
        sim = self.sim
        sim.add_operation(self.sample, sample_every)
        self.sample(sim)
        t0, last = time.perf_counter(), time.perf_counter()
        while True:
            sim.run(20 * sample_every)
            a = np.array(self.rows)
            peak_i = int(np.argmax(a[:, 2]))
            peak = float(a[peak_i, 2])
            now = a[-1]
            done = ((peak > 0 and peak_i < len(a) - 1 and now[2] < drop * peak
                     and now[4] > 1.2 * a[peak_i, 4])
                    or now[4] > max_slip or sim.step_count >= max_steps)
            if progress is not None and (time.perf_counter() - last > 10 or done):
                last = time.perf_counter()
                progress(f"  step {sim.step_count:7d}  slip {1e3 * now[4]:.3f} mm  pull "
                         f"{now[2] / 1e3:6.2f} kN (peak {peak / 1e3:.2f})  support "
                         f"{now[3] / 1e3:6.2f} kN  broken c/a/f {int(now[7])}/{int(now[8])}/"
                         f"{int(now[9])}  ({sim.step_count / (last - t0):,.0f} steps/s)")
            if done:
                break
        self.wall = time.perf_counter() - t0
        return {c: a[:, k] for k, c in enumerate(self.COLUMNS)}

    def broken_bonds(self, since: int = 0) -> dict[str, np.ndarray]:
        """Midpoints (m, at their initial positions) of the bonds of each law broken at
        step ``since`` or later."""
        p0 = self.state.pos0
        out = {}
        for name, law in (("concrete", self.concrete), ("adhesive", self.adhesive),
                          ("frp", self.frp)):
            k = ~law.intact & (law.break_step >= since)
            out[name] = 0.5 * (p0[law.i[k]] + p0[law.j[k]])
        return out


def failure_shares(broken: dict[str, np.ndarray], height: float, top: float
                   ) -> dict[str, float]:
    """Shares of the broken bonds: concrete within ``top`` (m) of the top face, deeper
    concrete, adhesive (interface) and FRP."""
    c = broken["concrete"]
    near = int(np.count_nonzero(c[:, 2] > height - top)) if c.size else 0
    counts = {"concrete, top layer": near, "concrete, deeper": len(c) - near,
              "interface (adhesive)": len(broken["adhesive"]), "FRP": len(broken["frp"])}
    tot = max(sum(counts.values()), 1)
    return {k: v / tot for k, v in counts.items()}


def depth_profile(broken: dict[str, np.ndarray], height: float, step: float = 5e-3
                  ) -> list[tuple[float, float, int]]:
    """Broken concrete bonds per ``step`` (m) of depth below the top face:
    ``(from, to, count)`` rows, depths in m."""
    depth = height - broken["concrete"][:, 2]
    edges = np.arange(0.0, height + step, step)
    n, _ = np.histogram(depth, edges)
    return [(float(a), float(b), int(k)) for a, b, k in zip(edges[:-1], edges[1:], n)]


def run(quick: bool = False, out: str | Path = "runs/frp_single_shear", *,
        speed: float | None = None, max_slip: float = 1.5e-3, progress=print,
        plots: bool = True, material: dict | None = None,
        bonds: Bonds | None = None) -> ShearResult:
    """Build and run the test; write the CSV and the figures into ``out``. ``material``
    changes the concrete's parameters (:class:`~dem.lab.BondedMaterial` fields),
    ``bonds`` replaces the FRP and adhesive bonds' (:class:`Bonds`)."""
    geo = Geometry.quick() if quick else Geometry()
    bonds = bonds or Bonds()
    mat = BondedMaterial.reference(dt=2e-7, **(material or {}))
    speed = speed or 0.1
    test = SingleShear(geo, bonds, mat, speed=speed, cache=default_cache())
    sim = test.sim
    n_b = {k: int(law.n_bonds) for k, law in (("concrete", test.concrete),
                                                ("adhesive", test.adhesive), ("frp", test.frp))}
    if progress is not None:
        progress(f"block {1e3 * geo.length:.0f} x {1e3 * geo.width:.0f} x "
                 f"{1e3 * geo.height:.0f} mm, strip {1e3 * test.b_p:.0f} mm wide bonded over "
                 f"{1e3 * geo.bonded:.0f} mm; {sim.state.n} particles; bonds: "
                 + ", ".join(f"{k} {v}" for k, v in n_b.items())
                 + f"; dt {sim.dt:.1e} s ({sim.time_step_estimate()}); pull "
                 f"{1e3 * speed:.0f} mm/s")
    rows = test.run(max_slip=max_slip, progress=progress)
    peak_i = int(np.argmax(rows["pull_N"]))
    peak = float(rows["pull_N"][peak_i])
    rigidity = lattice_rigidity(bonds.E_frp, geo.strip_radius, geo.layers)
    # measured E_p t_p: pull over strain of the free length, up to half the peak
    pre = (np.arange(rows["pull_N"].size) <= peak_i) & (rows["pull_N"] < 0.5 * peak) & (
        rows["pull_N"] > 0.05 * peak)
    measured = float(np.sum(rows["pull_N"][pre] * rows["free_strain"][pre])
                     / np.sum(rows["free_strain"][pre] ** 2) / test.b_p) if pre.any() else np.nan
    ct = chen_teng(F_C, rigidity, test.b_p, geo.width, geo.bonded)
    # the failure: bonds broken once the load has passed half its peak (before that, the
    # weakest bonds of the strength draw break all over the block, as in compression)
    onset = int(rows["step"][int(np.argmax(rows["pull_N"] >= 0.5 * peak))])
    broken = test.broken_bonds(onset)
    every = test.broken_bonds(0)
    shares = failure_shares(broken, geo.height, TOP_LAYER)
    res = ShearResult(rows, peak, peak_i, ct, rigidity, measured, shares, broken,
                      {"wall_s": test.wall, "steps": int(sim.step_count), "bonds": n_b,
                       "particles": int(sim.state.n), "b_p": test.b_p, "geometry": geo,
                       "onset_step": onset,
                       "broken_before_onset": {k: len(every[k]) - len(v)
                                               for k, v in broken.items()},
                       "shares_all": failure_shares(every, geo.height, TOP_LAYER),
                       "depth_profile": depth_profile(broken, geo.height)})
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "load_slip.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["slip_mm", "pull_kN", "support_kN", *SingleShear.COLUMNS])
        for k in range(rows["step"].size):
            w.writerow([f"{1e3 * rows['slip_m'][k]:.6g}", f"{rows['pull_N'][k] / 1e3:.6g}",
                        f"{rows['support_N'][k] / 1e3:.6g}",
                        *(f"{rows[c][k]:.8g}" for c in SingleShear.COLUMNS)])
    summary = {"peak_kN": peak / 1e3, "chen_teng_kN": ct.P_u / 1e3, "ratio": peak / ct.P_u,
               "L_e_mm": 1e3 * ct.L_e, "beta_p": ct.beta_p, "beta_L": ct.beta_L,
               "rigidity_N_per_mm": rigidity / 1e3,
               "rigidity_measured_N_per_mm": measured / 1e3,
               "slip_at_peak_mm": 1e3 * float(rows["slip_m"][peak_i]),
               "support_over_pull_at_peak": float(rows["support_N"][peak_i] / peak),
               "shares": shares, "shares_all": res.info["shares_all"],
               "onset_step": onset, "depth_profile": res.info["depth_profile"],
               "wall_s": test.wall, "steps": int(sim.step_count),
               "particles": res.info["particles"], "bonds": res.info["bonds"],
               "geometry_mm": {k: 1e3 * getattr(geo, k) for k in
                               ("length", "width", "height", "strip_width", "bonded")}}
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    np.savez(out / "broken_bonds.npz", **{f"{k}_failure": v for k, v in broken.items()},
             **{f"{k}_all": v for k, v in every.items()})
    if plots:
        plot_curve(rows, peak_i, ct, out / "load_slip.png")
        plot_damage(test, broken, every, out / "damage.png")
    return res


def plot_curve(rows: dict[str, np.ndarray], peak_i: int, ct: ChenTeng, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    s = 1e3 * rows["slip_m"]
    ax.plot(s, rows["pull_N"] / 1e3, "-", color="C0", label="pull on the strip")
    ax.plot(s, rows["support_N"] / 1e3, "--", color="C2", lw=1, label="support reaction")
    ax.plot(s[peak_i], rows["pull_N"][peak_i] / 1e3, "o", color="C3",
            label=f"peak {rows['pull_N'][peak_i] / 1e3:.2f} kN")
    ax.axhline(ct.P_u / 1e3, color="k", lw=0.8, ls=":",
               label=f"Chen and Teng (2001): {ct.P_u / 1e3:.2f} kN")
    ax.set_xlabel("slip of the loaded end (mm)")
    ax.set_ylabel("pull force (kN)")
    ax.set_title("FRP-to-concrete single-shear test: load against slip")
    ax.set_xlim(left=min(0.0, float(s.min())))
    ax.set_ylim(bottom=min(0.0, float(rows["pull_N"].min() / 1e3)))
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_damage(test: SingleShear, broken: dict[str, np.ndarray],
                every: dict[str, np.ndarray], path: Path) -> None:
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    st, g = test.state, test.geo
    fig, ax = plt.subplots(figsize=(8.0, 4.4))
    p0 = st.pos0
    d = 2e3 * st.radius
    ax.add_collection(EllipseCollection(d, d, 0.0, units="xy", offsets=1e3 * p0[:, [0, 2]],
                                        offset_transform=ax.transData, facecolors="none",
                                        edgecolors=np.where(st.material[:, None] == FRP,
                                                            [[0.55, 0.35, 0.75, 0.5]],
                                                            [[0.6, 0.6, 0.6, 0.35]]),
                                        linewidths=0.4))
    style = {"concrete": ("C1", "concrete bonds"), "adhesive": ("C0", "interface bonds"),
             "frp": ("C3", "FRP bonds")}
    allc = np.vstack(list(every.values()))
    ax.plot(1e3 * allc[:, 0], 1e3 * allc[:, 2], "x", ms=2.5, color="0.45",
            label=f"broken before half the peak load: {len(allc) - sum(map(len, broken.values()))}")
    for name, pts in broken.items():
        colour, label = style[name]
        ax.plot(1e3 * pts[:, 0], 1e3 * pts[:, 2], "o", ms=3, color=colour,
                label=f"{label} broken in the failure: {len(pts)}")
    h_sup = (1.0 - g.support_gap) * g.height
    ax.add_patch(plt.Rectangle((1e3 * g.length, 0.0), 4.0, 1e3 * h_sup, color="0.3"))
    ax.axhline(1e3 * (g.height - TOP_LAYER), color="C1", lw=0.6, ls=":")
    ax.set_xlim(-2, 1e3 * (g.length + g.free) + 2)
    ax.set_ylim(-2, 1e3 * g.height + 8)
    ax.set_aspect("equal")
    ax.set_xlabel("x along the strip (mm); pull to the right")
    ax.set_ylabel("z (mm)")
    ax.set_title("Broken bonds (side view through all y); dotted: the top layer")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def sensitivity(quick: bool = True, out: str | Path = "runs/frp_single_shear") -> list[dict]:
    """What sets the peak: the test with one input changed at a time (particle friction
    off; the strip's rigidity halved; the concrete bonds' tensile and shear strengths
    halved; the adhesive given the concrete bond's strengths), each beside Chen and
    Teng's load and the interfacial fracture energy a peak implies,
    ``G_f = (P / b_p)^2 / (2 E_p t_p)``. Writes ``sensitivity.csv`` into ``out``."""
    ref = BondedMaterial.reference()
    variants = {"as above": ({}, Bonds()),
                "particle friction 0": ({"mu_pp": 0.0}, Bonds()),
                "strip rigidity E_p t_p halved": ({}, Bonds(E_frp=0.5 * Bonds().E_frp)),
                "concrete S_T and S_S halved": ({"S_T": 0.5 * ref.S_T, "S_S": 0.5 * ref.S_S},
                                                Bonds()),
                "adhesive with the concrete bond's strengths": (
                    {}, Bonds(S_adh=(ref.S_C, ref.S_T, ref.S_S), cov_adh=ref.cov_T))}
    rows = []
    for name, (material, bonds) in variants.items():
        res = run(quick, Path(out) / "sensitivity", progress=None, plots=False,
                  material=material, bonds=bonds)
        rows.append({"variant": name, "peak_kN": res.peak / 1e3,
                     "chen_teng_kN": res.chen_teng.P_u / 1e3,
                     "ratio": res.peak / res.chen_teng.P_u,
                     "G_f_N_per_mm": (res.peak / res.info["b_p"]) ** 2 / (2 * res.rigidity)
                     / 1e3,
                     "slip_at_peak_mm": 1e3 * float(res.rows["slip_m"][res.peak_index]),
                     **{f"share {k}": v for k, v in res.shares.items()}})
        print(f"{name:<46} peak {rows[-1]['peak_kN']:6.2f} kN  Chen-Teng "
              f"{rows[-1]['chen_teng_kN']:5.2f} kN  ratio {rows[-1]['ratio']:5.2f}  G_f "
              f"{rows[-1]['G_f_N_per_mm']:5.2f} N/mm", flush=True)
    with open(Path(out) / "sensitivity.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return rows


def markdown_runs(runs: dict[str, dict]) -> list[str]:
    """Markdown lines: one column per run (label -> its ``summary.json``), the block, the
    peak, Chen and Teng's load and where the failure broke bonds."""
    def shares(s):
        v = [100 * s["shares"][k] for k in ("concrete, top layer", "concrete, deeper",
                                            "interface (adhesive)", "FRP")]
        return f"{v[0]:.1f} / {v[1]:.1f} / {v[2]:.1f} / {v[3]:.0f} %"

    def geometry(s):
        g = s["geometry_mm"]
        return (f"{g['length']:.0f} x {g['width']:.0f} x {g['height']:.0f}, "
                f"{g['strip_width']:.0f}, {g['bonded']:.0f}")

    def counts(s):
        b = s["bonds"]
        return f"{s['particles']:,}; {b['concrete']:,} / {b['adhesive']:,} / {b['frp']:,}"

    items = [("block, strip width, bonded length (mm)", geometry),
             ("particles; bonds concrete / adhesive / FRP", counts),
             ("peak load (kN), slip there (mm)",
              lambda s: f"{s['peak_kN']:.2f}, {s['slip_at_peak_mm']:.2f}"),
             ("support reaction / pull at the peak",
              lambda s: f"{s['support_over_pull_at_peak']:.3f}"),
             ("Chen-Teng L_e (mm), beta_p, beta_L",
              lambda s: f"{s['L_e_mm']:.1f}, {s['beta_p']:.3f}, {s['beta_L']:.3f}"),
             ("Chen-Teng P_u (kN); ours / theirs",
              lambda s: f"{s['chen_teng_kN']:.2f}; {s['ratio']:.2f}"),
             ("broken in the failure: concrete within 10 mm of the top / deeper / "
              "interface / FRP", shares),
             ("steps", lambda s: f"{s['steps']:,}")]
    lines = ["| | " + " | ".join(runs) + " |", "| --- |" + " --- |" * len(runs)]
    for label, cell in items:
        lines.append(f"| {label} | " + " | ".join(cell(s) for s in runs.values()) + " |")
    return lines


def markdown_sensitivity(rows: list[dict]) -> list[str]:
    """Markdown lines of :func:`sensitivity`'s rows (or ``sensitivity.csv`` read back)."""
    lines = ["| quick block, one change | peak (kN) | Chen-Teng (kN) | ours / theirs | G_f (N/mm) "
             "| broken: top layer / deeper / interface |", "| --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        sh = [100 * float(r[f"share {k}"]) for k in ("concrete, top layer",
                                                     "concrete, deeper",
                                                     "interface (adhesive)")]
        lines.append(f"| {r['variant']} | {float(r['peak_kN']):.2f} | "
                     f"{float(r['chen_teng_kN']):.2f} | {float(r['ratio']):.2f} | "
                     f"{float(r['G_f_N_per_mm']):.2f} | {sh[0]:.0f} / {sh[1]:.0f} / "
                     f"{sh[2]:.1f} % |")
    return lines


def report(res: ShearResult) -> str:
    ct = res.chen_teng
    r = res.rows
    i = res.peak_index
    lines = [
        f"{'peak (debonding) load (kN)':<44}{res.peak / 1e3:10.3f}",
        f"{'slip of the loaded end at the peak (mm)':<44}{1e3 * r['slip_m'][i]:10.4f}",
        f"{'support reaction / pull at the peak':<44}{r['support_N'][i] / res.peak:10.3f}",
        f"{'E_p t_p, lattice (kN/mm)':<44}{res.rigidity / 1e6:10.2f}",
        f"{'E_p t_p, measured on the free length':<44}{res.rigidity_measured / 1e6:10.2f}",
        f"{'Chen-Teng L_e (mm)':<44}{1e3 * ct.L_e:10.1f}",
        f"{'Chen-Teng beta_p, beta_L':<44}{ct.beta_p:10.3f}{ct.beta_L:8.3f}",
        f"{'Chen-Teng P_u, f_c = 30.0 MPa (kN)':<44}{ct.P_u / 1e3:10.3f}",
        f"{'ours / Chen-Teng':<44}{res.peak / ct.P_u:10.3f}",
        "bonds broken in the failure, after half the peak load (share):"]
    for k, v in res.shares.items():
        lines.append(f"  {k:<42}{100 * v:9.1f} %")
    lines.append("broken concrete bonds in the failure by depth below the top face:")
    for a, b, k in res.info["depth_profile"]:
        lines.append(f"  {1e3 * a:4.0f}-{1e3 * b:<4.0f} mm{k:40d}")
    lines.append(f"{'run':<44}{res.info['steps']:10d} steps, {res.info['wall_s']:.0f} s")
    return "\n".join(lines)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the small block (for tests)")
    ap.add_argument("--out", default="runs/frp_single_shear")
    ap.add_argument("--speed", type=float, default=None, help="pull speed (m/s)")
    ap.add_argument("--max-slip", type=float, default=1.5e-3, help="stop at this slip (m)")
    ap.add_argument("--sensitivity", action="store_true",
                    help="one input changed at a time: what sets the peak")
    a = ap.parse_args()
    if a.sensitivity:
        sensitivity(a.quick, a.out)
        raise SystemExit(0)
    res = run(a.quick, a.out, speed=a.speed, max_slip=a.max_slip)
    print(report(res))
    print(f"outputs: {a.out}/load_slip.csv, load_slip.png, damage.png")
