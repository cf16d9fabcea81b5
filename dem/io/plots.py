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
from .figures import pyplot, save_figure

_MODE_ORDER = ("compression", "tension", "shear", "other")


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
                       title: str = "Uniaxial compression", travel_strain=None) -> Path:
    """Stress (Pa) against strain (contraction positive) beside the EC2 curve for the
    same strength (``fc`` in Pa; default the peak of ``stress``). ``travel_strain``: the
    plates' travel over the initial height, drawn beside the measured strain, which adds
    the plate overlaps (spec section 9) and so runs back where they shrink after the
    peak. Returns the path."""
    eps = np.asarray(strain, float)
    sig = np.asarray(stress, float)
    if eps.shape != sig.shape or eps.size < 2:
        raise InputError(f"strain and stress need the same length >= 2; got {eps.shape} and "
                         f"{sig.shape}")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(1e3 * eps, sig / 1e6, color="C0", lw=1.8,
            label=label if travel_strain is None else f"{label}: measured strain "
            "(plate gap + overlaps)")
    if travel_strain is not None:
        trav = np.asarray(travel_strain, float)
        if trav.shape != sig.shape:
            raise InputError(f"travel_strain has shape {trav.shape}; stress has {sig.shape}")
        ax.plot(1e3 * trav, sig / 1e6, color="C1", lw=1.0, ls="-.",
                label="plate travel / initial height (includes the plate overlaps)")
        back = np.flatnonzero(np.diff(eps) < 0)
        if back.size:
            ax.plot(1e3 * eps[back], sig[back] / 1e6, "v", color="C0", ms=4, ls="none",
                    label="measured strain runs back here: the plate overlaps\n"
                          "shrink as the specimen unloads")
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
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=8)  # off the data
    return save_figure(fig, path)


# --------------------------------------------------------------------------- bonds
def plot_broken_bonds(x, counts: Mapping[str, np.ndarray], path: str | os.PathLike, *,
                      xlabel: str = "strain (\u2030, contraction positive)",
                      x_scale: float = 1e3,
                      total_bonds: int | None = None, title: str = "Broken bonds") -> Path:
    """Cumulative broken bonds per failure mode (``counts[mode]``) against ``x`` (strain by
    default, shown in per mille); with ``total_bonds`` a second axis gives percent."""
    xv = np.asarray(x, float) * x_scale
    plt = pyplot()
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
    ax.legend(fontsize=8, loc="upper left")
    if total_bonds:
        sec = ax.secondary_yaxis("right", functions=(lambda v: 100.0 * v / total_bonds,
                                                     lambda p: p * total_bonds / 100.0))
        sec.set_ylabel("% of bonds")
    return save_figure(fig, path)


# --------------------------------------------------------------------------- damage
def plot_damage_slice(positions, radii, damage, path: str | os.PathLike, *,
                      normal: str = "y", at: float | None = None,
                      thickness: float | None = None, title: str | None = None,
                      plane: tuple | None = None, plane_label: str = "fitted failure plane"
                      ) -> Path:
    """Particles whose centres lie within a slab ``thickness`` thick (m, default the mean
    diameter) about the plane ``normal = at`` (default the middle), drawn to scale and
    coloured by damage; the slab is given in the title. ``plane``: ``(point, unit
    normal)`` of a plane (a fitted failure plane) drawn where it cuts the slice."""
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
    plt = pyplot()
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
    slab = (f"particle centres within {normal} = {1e3 * at:.1f} mm \u00b1 {1e3 * half:.2g} mm"
            f" (a {2e3 * half:.2g} mm thick slab)")
    ax.set_title(f"{title or 'damage 1 - B/B0'}\n{slab}", fontsize=9)
    if plane is not None:
        p0, n = (np.asarray(plane[0], float), np.asarray(plane[1], float))
        xlim, ylim = ax.get_xlim(), ax.get_ylim()
        line = plane_in_slice(p0, n, a, u, v, at, xlim, ylim)
        if line is not None:
            ax.plot(*line, color="C0", lw=2.0, ls="--", label=plane_label)
            ax.set_xlim(xlim)
            ax.set_ylim(ylim)
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), fontsize=8,
                      frameon=False)
    fig.colorbar(coll, ax=ax, label="damage 1 - B/B0 (0 intact, 1 every bond broken)",
                 shrink=0.8)
    return save_figure(fig, path)


def plane_in_slice(p0: np.ndarray, n: np.ndarray, a: int, u: int, v: int, at: float,
                    xlim, ylim) -> tuple[np.ndarray, np.ndarray] | None:
    """The segment where the plane ``n . (p - p0) = 0`` cuts the slice ``p[a] = at``,
    inside the axes' limits; ``None`` when the plane is parallel to the slice."""
    if not np.all(np.isfinite(n)) or np.hypot(n[u], n[v]) < 1e-9:
        return None
    c = n[u] * p0[u] + n[v] * p0[v] - n[a] * (at - p0[a])  # n_u x + n_v y = c
    if abs(n[v]) >= abs(n[u]):
        x = np.array(xlim, float)
        y = (c - n[u] * x) / n[v]
    else:
        y = np.array(ylim, float)
        x = (c - n[v] * y) / n[u]
    return x, y


# --------------------------------------------------------------------------- series
#: unit suffixes of series names (``tip_uy_mm``, ``load_N``) -> the unit an axis shows
UNIT_SUFFIXES = {"mm_s": "mm/s", "m_s": "m/s", "mm": "mm", "um": "\u00b5m", "m": "m",
                 "kN": "kN", "N": "N", "MPa": "MPa", "kPa": "kPa", "Pa": "Pa", "J": "J",
                 "ms": "ms", "s": "s", "deg": "\u00b0", "rad": "rad", "Nm": "N m",
                 "percent": "%"}
#: name endings of dimensionless counts (``floor_contacts``)
_COUNTS = ("contacts", "count", "bonds", "particles")
#: the standard columns of a recorder CSV: axis label
_STANDARD_LABELS = {"kinetic_energy": "kinetic energy (J)", "max_speed": "fastest particle (m/s)"}


def series_label(name: str) -> str:
    """Axis label of a series: ``tip_uy_mm`` -> ``tip uy (mm)``, ``load_N`` -> ``load (N)``,
    ``floor_contacts`` -> ``floor contacts (count)``; a name without a unit suffix (see
    :data:`UNIT_SUFFIXES`) is marked ``(no unit)``."""
    if name in _STANDARD_LABELS:
        return _STANDARD_LABELS[name]
    for word in _COUNTS:
        if name.endswith(word):
            return f"{name.replace('_', ' ')} (count)"
    for suffix in sorted(UNIT_SUFFIXES, key=len, reverse=True):
        if name.endswith("_" + suffix) and len(name) > len(suffix) + 1:
            stem = name[: -len(suffix) - 1]
            return f"{stem.replace('_', ' ')} ({UNIT_SUFFIXES[suffix]})"
    return f"{name.replace('_', ' ')} (no unit)"


def settled_range(v: np.ndarray) -> tuple[float, float] | None:
    """``(low, high)`` of the settled second half of ``v`` when an earlier spike would
    flatten it (the full range is over 20 times the settled range and its level)."""
    v = v[np.isfinite(v)]
    if v.size < 8:
        return None
    late = v[v.size // 2:]
    lo, hi = float(late.min()), float(late.max())
    scale = max(hi - lo, abs(float(np.median(late))), 1e-300)
    if float(v.max() - v.min()) <= 20.0 * scale:
        return None
    pad = 0.25 * max(hi - lo, 0.05 * abs(hi), 1e-12)
    return lo - pad, hi + pad


def plot_series(data: Mapping[str, np.ndarray], path: str | os.PathLike, *,
                title: str = "") -> Path:
    """Panels of a recorder CSV (``dem.io.read_csv``) against simulated time: kinetic
    energy, broken bonds by mode, and every other column, labelled with the unit its
    name ends in (:func:`series_label`). A displacement-driven run (a column whose name
    contains ``travel``) gets a first panel of every force column (``force`` or ``load``
    in the name) against that travel. A column whose end would be flattened by an
    earlier spike (an impact) gets a second panel zoomed on its settled end. Broken bonds
    by mode are drawn when any broke."""
    if "time" not in data:
        raise InputError("series data needs a 'time' column")
    t = np.asarray(data["time"], float)
    standard = {"step", "time", "kinetic_energy", "max_speed", "bonds_intact"} | {
        f"broken_{m}" for m in _MODE_ORDER}
    extra = [k for k in data if k not in standard]
    travel = next((k for k in extra if "travel" in k), None)
    forces = [k for k in extra if ("force" in k or "load" in k) and k != travel]
    panels: list[tuple[str, str]] = []
    if travel is not None and forces:
        panels.append(("against_travel", travel))
    panels += [("series", "kinetic_energy")] if "kinetic_energy" in data else []
    broke = any(np.any(data[f"broken_{m}"]) for m in _MODE_ORDER if f"broken_{m}" in data)
    panels += [("broken", "")] if broke else []
    for k in extra:
        panels.append(("series", k))
        if settled_range(np.asarray(data[k], float)) is not None:
            panels.append(("zoom", k))
    if not panels:
        raise InputError("series data has no column to plot besides step and time")
    plt = pyplot()
    fig = plt.figure(figsize=(6.4, 2.3 * len(panels)), layout="constrained")
    axs = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    time_axes = []
    for ax, (kind, name) in zip(axs, panels):
        if kind == "against_travel":
            x = np.asarray(data[name], float)
            for k, f in enumerate(forces):
                ax.plot(x, data[f], color=f"C{k}", label=series_label(f))
            ax.set_xlabel(series_label(name))
            ax.set_ylabel("force (N)" if all(f.endswith("_N") for f in forces)
                          else "force")
            ax.set_title("force against travel (the run is displacement-driven)",
                         fontsize=9)
            ax.legend(fontsize=7, loc="best")
            ax.grid(alpha=0.3)
            continue
        time_axes.append(ax)
        if kind == "broken":
            for k, mode in enumerate(_MODE_ORDER, start=1):
                c = data.get(f"broken_{mode}")
                if c is not None and (mode != "other" or np.any(c)):
                    ax.plot(t, c, color=MODE_COLOURS[k] / 255.0, label=mode)
            ax.set_ylabel("broken bonds")
            ax.legend(fontsize=7, loc="upper left")
        else:
            v = np.asarray(data[name], float)
            ax.plot(t, v, color="C0")
            ax.set_ylabel(series_label(name))
            if kind == "zoom":
                lo, hi = settled_range(v)
                ax.set_ylim(lo, hi)
                ax.set_title(f"{series_label(name)}: zoom on the settled end (the peak of "
                             f"{np.nanmax(v):.3g} is off this scale)", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in time_axes:
        ax.set_xlabel("time (s)")
        if ax is not time_axes[0]:
            ax.sharex(time_axes[0])
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)
