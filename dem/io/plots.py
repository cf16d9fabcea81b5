"""Plots a user would rather look at than read, written as PNG (matplotlib, Agg).

All functions take plain arrays, so they serve the examples, the CLI and a notebook:

- :func:`plot_stress_strain`: a stress-strain curve against Eurocode 2 (EN 1992-1-1, 3.1);
- :func:`plot_broken_bonds`: broken bonds by failure mode against strain (or time);
- :func:`plot_damage_slice`: damage ``1 - B/B0`` in a slab through a specimen;
- :func:`plot_series`: the time series of a recorder CSV.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..validation import check_positive
from .colours import MODE_COLOURS

_MODE_ORDER = ("compression", "tension", "shear", "other")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: str | os.PathLike) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


# --------------------------------------------------------------------------- Eurocode 2
def eurocode2_parameters(fc: float) -> dict[str, float]:
    """EC2 Table 3.1 values for a mean strength ``fc`` (MPa): ``E_cm`` (MPa), ``eps_c1``
    (strain at peak, capped at 0.0028), ``eps_cu1`` (ultimate strain)."""
    check_positive("fc (MPa)", fc)
    ecm = 22e3 * (fc / 10.0) ** 0.3
    eps_c1 = min(0.7 * fc**0.31 / 1000.0, 0.0028)
    fck = fc - 8.0
    eps_cu1 = 0.0035 if fck < 50 else (2.8 + 27.0 * ((98.0 - fc) / 100.0) ** 4) / 1000.0
    return {"E_cm": ecm, "eps_c1": eps_c1, "eps_cu1": eps_cu1}


def eurocode2_curve(strain: np.ndarray, fc: float, *, k: float | None = None) -> np.ndarray:
    """EC2 (3.14) stress (MPa) at compressive ``strain`` (positive) for strength ``fc`` (MPa):
    ``sigma/fc = (k n - n^2) / (1 + (k - 2) n)``, ``n = eps/eps_c1``,
    ``k = 1.05 E_cm eps_c1 / fc`` unless given (the thesis uses ``E_c / E_f``).
    NaN beyond ``eps_cu1``, where the code's curve ends."""
    p = eurocode2_parameters(fc)
    kk = 1.05 * p["E_cm"] * p["eps_c1"] / fc if k is None else float(k)
    eps = np.asarray(strain, float)
    n = eps / p["eps_c1"]
    s = fc * (kk * n - n**2) / (1.0 + (kk - 2.0) * n)
    return np.where((eps >= 0) & (eps <= p["eps_cu1"]), s, np.nan)


def plot_stress_strain(strain, stress, path: str | os.PathLike, *, fc: float | None = None,
                       k: float | None = None, label: str = "DEM",
                       title: str = "Uniaxial compression") -> Path:
    """Stress (Pa) against strain (contraction positive) beside the EC2 curve for the
    same strength (``fc`` in Pa; default the peak of ``stress``). Returns the path."""
    eps = np.asarray(strain, float)
    sig = np.asarray(stress, float)
    if eps.shape != sig.shape or eps.size < 2:
        raise InputError(f"strain and stress need the same length >= 2; got {eps.shape} and "
                         f"{sig.shape}")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(1e3 * eps, sig / 1e6, color="C0", lw=1.8, label=label)
    peak = int(np.nanargmax(sig))
    fc_pa = float(sig[peak]) if fc is None else float(fc)
    if fc_pa > 0:
        fc_mpa = fc_pa / 1e6
        p = eurocode2_parameters(fc_mpa)
        e = np.linspace(0.0, p["eps_cu1"], 200)
        ax.plot(1e3 * e, eurocode2_curve(e, fc_mpa, k=k), "--", color="0.3",
                label=f"Eurocode 2, f_cm = {fc_mpa:.1f} MPa")
        ax.plot(1e3 * eps[peak], sig[peak] / 1e6, "o", color="C3",
                label=f"f_c = {sig[peak] / 1e6:.1f} MPa at {1e3 * eps[peak]:.2f} \u2030")
    ax.set_xlabel("strain (\u2030, contraction positive)")
    ax.set_ylabel("stress (MPa)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(loc="lower right", fontsize=8)
    return _save(fig, path)


# --------------------------------------------------------------------------- bonds
def plot_broken_bonds(x, counts: Mapping[str, np.ndarray], path: str | os.PathLike, *,
                      xlabel: str = "strain (\u2030)", x_scale: float = 1e3,
                      total_bonds: int | None = None, title: str = "Broken bonds") -> Path:
    """Cumulative broken bonds per failure mode (``counts[mode]``) against ``x`` (strain by
    default, shown in per mille); with ``total_bonds`` a second axis gives percent."""
    xv = np.asarray(x, float) * x_scale
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    total = np.zeros_like(xv)
    for k, mode in enumerate(_MODE_ORDER, start=1):
        if mode not in counts:
            continue
        c = np.asarray(counts[mode], float)
        if c.shape != xv.shape:
            raise InputError(f"counts[{mode!r}] has shape {c.shape}; x has {xv.shape}")
        total = total + c
        if mode == "other" and not c.any():
            continue
        ax.plot(xv, c, color=MODE_COLOURS[k] / 255.0, lw=1.6, label=mode)
    ax.plot(xv, total, color="k", lw=1.2, ls=":", label="all")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("broken bonds")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if total_bonds:
        sec = ax.secondary_yaxis("right", functions=(lambda v: 100.0 * v / total_bonds,
                                                     lambda p: p * total_bonds / 100.0))
        sec.set_ylabel("% of bonds")
    return _save(fig, path)


# --------------------------------------------------------------------------- damage
def plot_damage_slice(positions, radii, damage, path: str | os.PathLike, *,
                      normal: str = "y", at: float | None = None,
                      thickness: float | None = None, title: str | None = None) -> Path:
    """Particles whose centres lie within ``thickness`` (default the mean diameter) of the
    plane ``normal = at`` (default the middle), drawn to scale and coloured by damage."""
    axes = {"x": 0, "y": 1, "z": 2}
    if normal not in axes:
        raise InputError(f"normal = {normal!r} is not one of ('x', 'y', 'z')")
    pos = np.asarray(positions, float)
    r = np.broadcast_to(np.asarray(radii, float), (pos.shape[0],))
    d = np.asarray(damage, float)
    if pos.ndim != 2 or pos.shape[1] != 3 or d.shape != (pos.shape[0],):
        raise InputError("positions must be (n, 3) and damage (n,)")
    a = axes[normal]
    u, v = [k for k in range(3) if k != a]
    at = float(np.median(pos[:, a])) if at is None else float(at)
    half = (float(np.mean(r)) * 2.0 if thickness is None else float(thickness)) / 2.0
    sel = np.abs(pos[:, a] - at) <= half
    if not sel.any():
        raise InputError(f"no particle centre within {half:g} m of {normal} = {at:g}")
    plt = _pyplot()
    from matplotlib.collections import EllipseCollection

    fig, ax = plt.subplots(figsize=(5.2, 6.0))
    xy = np.column_stack([pos[sel, u], pos[sel, v]])
    dia = 2.0 * r[sel]
    coll = EllipseCollection(dia, dia, np.zeros(sel.sum()), units="xy", offsets=xy,
                             offset_transform=ax.transData, cmap="magma_r",
                             edgecolors="0.4", linewidths=0.2)
    coll.set_array(d[sel])
    coll.set_clim(0.0, 1.0)
    ax.add_collection(coll)
    pad = float(r.max())
    ax.set_xlim(xy[:, 0].min() - pad, xy[:, 0].max() + pad)
    ax.set_ylim(xy[:, 1].min() - pad, xy[:, 1].max() + pad)
    ax.set_aspect("equal")
    names = "xyz"
    ax.set_xlabel(f"{names[u]} (m)")
    ax.set_ylabel(f"{names[v]} (m)")
    ax.set_title(title or f"damage 1 - B/B0, slice {normal} = {at:.3g} m")
    fig.colorbar(coll, ax=ax, label="damage", shrink=0.8)
    return _save(fig, path)


# --------------------------------------------------------------------------- series
def plot_series(data: Mapping[str, np.ndarray], path: str | os.PathLike, *,
                title: str = "") -> Path:
    """Panels of a recorder CSV (``dem.io.read_csv``) against simulated time: kinetic
    energy, broken bonds by mode, and every other column."""
    if "time" not in data:
        raise InputError("series data needs a 'time' column")
    t = np.asarray(data["time"], float)
    standard = {"step", "time", "kinetic_energy", "max_speed", "bonds_intact"} | {
        f"broken_{m}" for m in _MODE_ORDER}
    extra = [k for k in data if k not in standard]
    panels = (["kinetic_energy"] if "kinetic_energy" in data else []) + (
        ["broken"] if "broken_tension" in data else []) + extra
    if not panels:
        raise InputError("series data has no column to plot besides step and time")
    plt = _pyplot()
    fig, axs = plt.subplots(len(panels), 1, figsize=(6.4, 2.2 * len(panels)), sharex=True,
                            squeeze=False)
    for ax, name in zip(axs[:, 0], panels):
        if name == "broken":
            for k, mode in enumerate(_MODE_ORDER, start=1):
                c = data.get(f"broken_{mode}")
                if c is not None and (mode != "other" or np.any(c)):
                    ax.plot(t, c, color=MODE_COLOURS[k] / 255.0, label=mode)
            ax.set_ylabel("broken bonds")
            ax.legend(fontsize=7)
        else:
            ax.plot(t, data[name], color="C0")
            ax.set_ylabel(name.replace("_", " ") + (" (J)" if name == "kinetic_energy" else ""))
        ax.grid(alpha=0.3)
    axs[-1, 0].set_xlabel("time (s)")
    if title:
        axs[0, 0].set_title(title)
    return _save(fig, path)
