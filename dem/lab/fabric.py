"""The bond fabric of the thesis' three specimens (Table 4.2, Figures 4.8-4.10).

The thesis packs three cylinders whose size distributions share one dispersion factor
(0.81) but not their mean radius, and counts the bonds each particle gets at a range of
contact radius multipliers eta: the mean radius hardly matters (Fig 4.8), eta does
(Fig 4.9). :func:`fabric_case` packs one such specimen (cached) and counts its bonds;
:func:`plot_fabric` draws both figures with the thesis' reference point.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from ..bonding import bond_pairs
from ..io.figures import pyplot, save_figure
from ..io.files import write_text_atomic
from .diagnostics import THESIS_BONDS_PER_PARTICLE, bonds_per_particle

#: contact radius multipliers the bonds are counted at
ETAS = (1.0, 1.025, 1.05, 1.1, 1.2, 1.3, 1.4, 1.5)


def table_4_2() -> dict:
    """The thesis' Table 4.2: specimen names and their radii (mm), particles, porosity."""
    from .thesis_data import thesis_data

    for entry in thesis_data().get("chapter4", []):
        if entry.get("figure") == "Table 4.2":
            return {k: entry[k] for k in ("specimens", "n_particles", "r_av", "r_min", "r_max",
                                          "porosity") if k in entry}
    return {}


def fabric_case(diameter: float, height: float, r_min: float, r_max: float, seed: int,
                cache: str, compute: bool = True) -> dict | None:
    """Pack a ``diameter`` x ``height`` (m) cylinder with radii uniform in ``r_min``-
    ``r_max`` (m), or read it from ``cache``; return its particles, porosity, mean
    radius and the mean bonds per particle at each of :data:`ETAS` (None when it is not
    cached and ``compute`` is False)."""
    from ..packing import CollectiveRearrangement, CylinderMould
    from .specimens import packed_specimen

    desc = json.dumps([diameter, height, r_min, r_max, seed, ETAS]).encode()
    path = Path(cache) / "fabric" / f"{hashlib.sha1(desc).hexdigest()[:16]}.json"
    if path.exists():
        return json.loads(path.read_text())
    if not compute:
        return None
    packer = CollectiveRearrangement(r_min=r_min, r_max=r_max)
    pk = packed_specimen(CylinderMould(diameter, height), packer, seed=seed,
                         cache=Path(cache) / "specimens")
    per_eta = {}
    hist = []
    for eta in ETAS:
        i, j = bond_pairs(pk.positions, pk.radii, eta)
        counts = bonds_per_particle(len(pk.radii), i, j)
        per_eta[f"{eta:g}"] = float(counts.mean())
        if eta == 1.2:
            hist = np.bincount(counts).tolist()
    row = {"diameter_m": diameter, "height_m": height, "r_min_m": r_min, "r_max_m": r_max,
           "seed": seed, "particles": int(len(pk.radii)),
           "r_av_mm": 1e3 * float(np.mean(pk.radii)),
           "porosity": float(pk.report.porosity), "bonds_per_particle": per_eta,
           "histogram_eta_1.2": hist}
    write_text_atomic(path, json.dumps(row))
    return row


def distribution(row: dict) -> np.ndarray:
    """The share of a specimen's particles with 0, 1, 2, ... bonds at eta 1.2 (Fig 4.10),
    from its cached statistics."""
    hist = np.asarray(row["histogram_eta_1.2"], float)
    return hist / hist.sum()


def plot_fabric(rows: list[dict], names: list[str], path: str | Path) -> Path:
    """Fig 4.8 (bonds per particle against mean radius at eta 1.2), Fig 4.9 (against
    eta, one line per specimen), with the thesis' reference specimen's 9.58 at 1.2, and
    Fig 4.10 (the distribution of bonds per particle at eta 1.2)."""
    plt = pyplot()

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.2))
    order = np.argsort([row["r_av_mm"] for row in rows])
    r = [rows[k]["r_av_mm"] for k in order]
    n12 = [rows[k]["bonds_per_particle"]["1.2"] for k in order]
    a.plot(r, n12, "o-", label="ours, eta = 1.2")
    a.plot([2.14], [THESIS_BONDS_PER_PARTICLE], "s", mfc="none", color="C3", ms=9,
           label=f"thesis reference specimen ({THESIS_BONDS_PER_PARTICLE})")
    a.set_xlabel("mean particle radius (mm)")
    a.set_ylabel("mean bonds per particle")
    a.set_ylim(0, max(12.0, 1.15 * max(n12)))
    a.set_title("Fig 4.8: bonds per particle against particle size")
    a.grid(alpha=0.3)
    a.legend(fontsize=8, loc="lower right")
    for row, name in zip(rows, names):
        etas = [float(k) for k in row["bonds_per_particle"]]
        b.plot(etas, list(row["bonds_per_particle"].values()), "o-",
               label=f"{name} (r_av {row['r_av_mm']:.2f} mm)")
    b.plot([1.2], [THESIS_BONDS_PER_PARTICLE], "s", mfc="none", color="C3", ms=9,
           label="thesis reference specimen")
    b.set_xlabel("contact radius multiplier eta (-)")
    b.set_ylabel("mean bonds per particle")
    b.set_title("Fig 4.9: bonds per particle against eta")
    b.grid(alpha=0.3)
    b.legend(fontsize=8, loc="upper left")
    for row, name in zip(rows, names):
        share = distribution(row)
        c.plot(np.arange(share.size), 100 * share, "o-", ms=3,
               label=f"{name} (mean {row['bonds_per_particle']['1.2']:.2f})")
    c.axvline(THESIS_BONDS_PER_PARTICLE, color="C3", ls="--", lw=1,
              label=f"thesis reference specimen's mean ({THESIS_BONDS_PER_PARTICLE})")
    c.set_ylim(0, 1.55 * c.get_ylim()[1])  # room for the legend above the curves
    c.set_xlabel("bonds of a particle at eta = 1.2")
    c.set_ylabel("share of the particles (%)")
    c.set_title("Fig 4.10: distribution of bonds per particle")
    c.grid(alpha=0.3)
    c.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)
