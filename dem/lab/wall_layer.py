"""The layer at the mould wall, measured: moulded specimens against cores cut from the bulk.

A mould orders the spheres next to it (:mod:`dem.packing.wall_profile`); a core cut from
the bulk of a wider packing (:func:`dem.lab.specimens.cored_cylinder`) has no such layer
at its side. Crushing both, one specimen of each per packing seed, says what the wall
layer does to the bulk properties; the profiles say what the layer is.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.figures import pyplot, save_figure
from ..packing.wall_profile import WallProfile
from .specimens import CORE_MARGIN

METRICS = ("f_c (MPa)", "E_c(0.4) (GPa)", "nu(0.4)")


def paired_rows(res) -> tuple[list[dict], list[dict]]:
    """The moulded and the cored reference rows, by packing seed where both have run: the
    cored run of seed k crushes a core cut from the wider mould's packing of seed k, with
    the moulded run's strength seed (another packing, so no pair is matched)."""
    fc = METRICS[0]
    moulded, cored = [], []
    for a, b in zip(res.plan.packings, res.plan.cored):
        ra, rb = res.rows.get(a), res.rows.get(b)
        if ra and rb and fc in ra and fc in rb:
            moulded.append(ra)
            cored.append(rb)
    return moulded, cored


def shifts(res) -> dict[str, float]:
    """Each metric's change from the moulded specimens' mean to the cores' (fraction)."""
    moulded, cored = paired_rows(res)
    if not cored:
        return {}
    return {m: float(np.mean([r[m] for r in cored]) / np.mean([r[m] for r in moulded]) - 1)
            for m in METRICS}


def describe(res) -> str:
    """What the comparison is, with its numbers, for the gap table's row."""
    moulded, cored = paired_rows(res)
    fc = METRICS[0]
    text = (f"a core of the same size cut from the bulk of a cylinder {2e3 * CORE_MARGIN:.0f}"
            " mm wider (the spheres whose centres lie inside, the mould's end faces kept), "
            f"packed with each of the {len(cored)} moulded specimens' seeds (so other "
            "packings, and only the scatter between packings to compare with): f_c "
            + ", ".join(f"{r[fc]:.2f}" for r in cored) + " against "
            + ", ".join(f"{r[fc]:.2f}" for r in moulded) + " MPa")
    if len({r.get("code") for r in moulded + cored}) > 1:
        text += " (the moulded runs and the cores were cached from different model source)"
    gauge = "nu(0.4) gauge"
    if all(gauge in r for r in moulded + cored):
        a = float(np.mean([r[gauge] for r in cored]))
        b = float(np.mean([r[gauge] for r in moulded]))
        text += (f"; nu(0.4) with the middle-third gauge's axial strain {a:.3f} against "
                 f"{b:.3f} ({100 * (a / b - 1):+.1f} %; the row's cells read plate "
                 "travel)")
    walls = res.walls
    if "moulded" in walls:
        w = walls["moulded"]
        d = min(2.0 * w.r_mean, float(w.edges[-1]))  # one mean diameter: the first layer
        text += (f"; solid fraction within one mean diameter ({1e3 * d:.1f} mm) of the "
                 f"moulded side wall {w.layer(d):.3f}, of its end faces "
                 f"{w.layer(d, 'ends'):.3f}, the bulk {w.bulk:.3f}")
        if "cored" in walls:
            text += f", inside the core's cut {walls['cored'].layer(d):.3f}"
    return text


def plot_wall_profiles(walls: dict[str, WallProfile], path: str | Path,
                       title: str = "") -> Path:
    """Solid fraction against the distance from the wall: the moulded specimen's side
    wall and end faces, and the cored one's cut, with the bulk's level."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    style = {"moulded": ("C0", "moulded, side wall"), "cored": ("C2", "cored, the cut")}
    for kind, w in walls.items():
        colour, label = style.get(kind, ("C7", kind))
        ax.plot(1e3 * w.distance, w.lateral, "-o", ms=3, color=colour, label=label)
        if kind == "moulded":
            ax.plot(1e3 * w.distance, w.ends, "--s", ms=3, color="C1",
                    label="moulded, end faces (plates)")
            ax.axhline(w.bulk, color="k", lw=0.8, ls=":", label=f"bulk {w.bulk:.3f}")
    ax.set_xlabel("distance from the wall (mm)")
    ax.set_ylabel("solid fraction")
    ax.set_ylim(0.0, 0.85)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    if title:
        ax.set_title(title, fontsize=10)
    return save_figure(fig, path, dpi=100)
