"""Eurocode 2 (EN 1992-1-1, 3.1) beside the DEM curve (spec section 9, thesis 4.2 and 6.2).

The code relates the mean strength ``f_c`` (MPa) to the secant modulus
``E_cm = 22 (f_c/10)^0.3`` GPa and the strain at peak ``eps_c1 = 0.7 f_c^0.31 / 1000``
(capped at 0.0028), and gives the curve ``sigma/f_c = (k n - n^2)/(1 + (k - 2) n)``,
``n = eps/eps_c1``, ``k = 1.05 E_cm eps_c1 / f_c`` (:func:`dem.io.plots.eurocode2_curve`).

The thesis' targets (Tables 6.1 and 6.5: 22.0, 38.8 and 47.4 GPa; 0.0014, 0.0024
and 0.0029 for 10, 55 and 100 MPa) follow from the cube root, ``22 (f_c/10)^(1/3)``,
without the strain cap; :func:`targets` offers both conventions. The thesis draws
its curve with ``k = E_c / E_f``, ``E_f = f_c / eps_c`` the secant at failure.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.plots import _pyplot, _save, eurocode2_curve, eurocode2_parameters
from ..validation import check_positive

CONVENTIONS = ("ec2", "thesis")


def targets(fc: float, convention: str = "ec2") -> dict[str, float]:
    """``E_c`` (Pa) and ``eps_c`` a concrete of mean strength ``fc`` (Pa) should show.

    ``"ec2"``: ``22 (f_c/10)^0.3`` GPa and ``eps_c1`` capped at 0.0028 (the code);
    ``"thesis"``: ``22 (f_c/10)^(1/3)`` GPa, uncapped (reproduces Table 6.5).
    """
    check_positive("fc (Pa)", fc)
    if convention not in CONVENTIONS:
        raise InputError(f"convention = {convention!r} is not one of {CONVENTIONS}")
    f = fc / 1e6
    if convention == "ec2":
        p = eurocode2_parameters(f)
        return {"f_c": fc, "E_c": 1e6 * p["E_cm"], "eps_c": p["eps_c1"]}
    return {"f_c": fc, "E_c": 22e9 * (f / 10.0) ** (1.0 / 3.0), "eps_c": 0.7 * f**0.31 / 1e3}


def thesis_k(E_c: float, fc: float, eps_c: float) -> float:
    """The thesis' shape factor ``k = E_c / E_f``, ``E_f = f_c / eps_c`` (any consistent units)."""
    check_positive("E_c", E_c)
    check_positive("fc", fc)
    check_positive("eps_c", eps_c)
    return float(E_c * eps_c / fc)


def normalised_curve(n: np.ndarray, k: float) -> np.ndarray:
    """``sigma/f_c = (k n - n^2)/(1 + (k - 2) n)`` at ``n = eps/eps_c``; NaN where negative."""
    n = np.asarray(n, float)
    s = (k * n - n**2) / (1.0 + (k - 2.0) * n)
    return np.where(s >= 0, s, np.nan)


def ec2_comparison(strain, stress) -> dict[str, float]:
    """The DEM curve's f_c, E_c(0.4) and eps_c against EC2's for the same strength."""
    from .measures import bulk_properties

    b = bulk_properties(strain, stress)
    t = targets(b.f_c)
    return {"f_c_MPa": b.f_c / 1e6, "E_c04_GPa": b.E_c04 / 1e9, "E_cm_GPa": t["E_c"] / 1e9,
            "E_ratio": b.E_c04 / t["E_c"], "eps_c": b.eps_c, "eps_c1": t["eps_c"],
            "eps_ratio": b.eps_c / t["eps_c"], "k_dem": thesis_k(b.E_c04, b.f_c, b.eps_c),
            "k_ec2": 1.05 * t["E_c"] * t["eps_c"] / b.f_c}


def plot_normalised(results: Sequence, path: str | Path, *, labels: Sequence[str] | None = None,
                    title: str = "Normalised stress-strain against Eurocode 2") -> Path:
    """``sigma/f_c`` against ``eps/eps_c`` for each result (objects with ``strain`` and
    ``stress`` arrays), the EC2 curve with the thesis' ``k`` of the first result, and
    the three zones of thesis Figure 4.4: up to 0.4 f_c (near-elastic), 0.4 f_c to the
    peak (bond cracking), beyond the peak (crack network and softening)."""
    if not results:
        raise InputError("plot_normalised needs at least one result")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ks = []
    for m, res in enumerate(results):
        eps, sig = np.asarray(res.strain, float), np.asarray(res.stress, float)
        kp = int(np.argmax(sig))
        fc, ec = float(sig[kp]), float(eps[kp])
        if not (fc > 0 and ec > 0):
            raise InputError(f"result {m} has no positive peak to normalise by")
        from .measures import bulk_properties

        b = bulk_properties(eps, sig)
        ks.append(thesis_k(b.E_c04, fc, ec))
        lab = labels[m] if labels else ("DEM" if len(results) == 1 else f"DEM {m + 1}")
        ax.plot(eps / ec, sig / fc, lw=1.6, label=lab)
    k = ks[0]
    n = np.linspace(0.0, 2.5, 400)
    ax.plot(n, normalised_curve(n, k), "k--", lw=1.2, label=f"Eurocode 2, k = E_c/E_f = {k:.2f}")
    # three zones: eps/eps_c where the EC2 curve reaches 0.4 on its ascending branch, 1
    ups = n[(n <= 1.0) & (normalised_curve(n, k) >= 0.4)]
    n04 = float(ups[0]) if ups.size else 0.4
    for x0, x1, name, shade in ((0.0, n04, "zone 1", 0.95), (n04, 1.0, "zone 2", 0.88),
                                (1.0, 2.5, "zone 3", 0.80)):
        ax.axvspan(x0, x1, color=str(shade), zorder=0)
        ax.text(0.5 * (x0 + x1), 0.05, name, ha="center", fontsize=8)
    ax.axhline(0.4, color="0.5", lw=0.6, ls=":")
    ax.set_xlim(0.0, 2.5)
    ax.set_ylim(0.0, 1.1)
    ax.set_xlabel("eps / eps_c")
    ax.set_ylabel("sigma / f_c")
    ax.set_title(title)
    ax.legend(loc="lower center", fontsize=8)
    return _save(fig, path)


__all__ = ["CONVENTIONS", "ec2_comparison", "eurocode2_curve", "eurocode2_parameters",
           "normalised_curve", "plot_normalised", "targets", "thesis_k"]
