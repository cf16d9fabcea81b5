"""Trends of a parametric study: the shape a series of results has, against the scatter.

A study's result (``f_c`` against the bond tensile strength, say) is judged as the thesis
states its own: increasing, decreasing, none (no significant influence), a peak, saturating
or nonlinear. What is significant is set by the scatter of the reference runs: a change
smaller than ``2 CoV`` of the reference (or 2 %, whichever is larger) is none.
"""

from __future__ import annotations

import numpy as np
from scipy import stats

#: the smallest relative change called significant, whatever the measured scatter
MIN_BAND = 0.02
#: the change the thesis itself still calls "no significant influence": E_c(0.4) moves
#: 5 % over its bond Poisson's ratio study (Table 5.3), which it calls not significant
NO_INFLUENCE = 0.05
#: the share of the variance a straight line must explain for a "linear" relation (R^2)
LINEAR_R2 = 0.99


def band(cov: float) -> float:
    """Relative change (fraction of the reference) below which a trend is none."""
    return max(2.0 * cov, MIN_BAND) if np.isfinite(cov) else 2.5 * MIN_BAND


def shape(xs, ys, ref: float, cov: float) -> dict:
    """What the series ``ys(xs)`` does, relative to ``ref`` (the reference run's value).

    Returns ``direction`` (increasing, decreasing or none), ``change`` (last over first,
    minus one), ``spread`` ((max - min) / ref), ``rho`` (Spearman's rank correlation),
    ``r2`` (the share of the variance a straight line explains) and the shape flags
    ``saturating``, ``peak`` and ``nonlinear``."""
    x = np.asarray(xs, float)
    y = np.asarray(ys, float) / float(ref)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    out = {"direction": "none", "change": float("nan"), "spread": float("nan"),
           "rho": float("nan"), "r2": float("nan"), "saturating": False, "peak": False,
           "nonlinear": False, "band": band(cov), "n": int(x.size)}
    if x.size < 3:
        out["direction"] = "unknown"
        return out
    b = out["band"]
    spread = float(y.max() - y.min())
    rho = float(stats.spearmanr(x, y).statistic)
    out.update(change=float(y[-1] / y[0] - 1.0), spread=spread, rho=rho)
    if spread > b and abs(rho) >= 0.6 and abs(y[-1] - y[0]) > b:
        out["direction"] = "increasing" if rho > 0 else "decreasing"
    k = int(np.argmax(y))
    out["peak"] = bool(0 < k < y.size - 1 and y[k] - max(y[0], y[-1]) > b)
    half = (x.size + 1) // 2  # the first and the last half of the values (by count:
    if out["direction"] != "none":  # the thesis' grids are often geometric)
        first = np.polyfit(x[:half], y[:half], 1)[0]
        last = np.polyfit(x[-half:], y[-half:], 1)[0]
        out["saturating"] = bool(abs(last) < 0.5 * abs(first)
                                 or np.sign(last) != np.sign(first))
    fit = np.polyval(np.polyfit(x, y, 1), x)
    out["nonlinear"] = bool(np.max(np.abs(y - fit)) > b)
    ss = float(np.sum((y - y.mean()) ** 2))
    out["r2"] = 1.0 - float(np.sum((y - fit) ** 2)) / ss if ss > 0 else float("nan")
    return out


def agrees(claim_direction: str, ours: dict) -> bool | None:
    """Whether our series shows the direction or shape the thesis states (None: cannot say).

    ``increasing``/``decreasing`` need our direction to match; ``none`` needs the whole
    spread within the scatter band or within :data:`NO_INFLUENCE`, the thesis' own
    measure of no influence (a large spread with no direction, a scatter or a peak, is an
    influence); ``linear`` needs a direction and a straight line explaining
    :data:`LINEAR_R2` of the variance; ``peak``, ``saturating`` and ``nonlinear`` need
    that flag."""
    d = ours["direction"]
    if d == "unknown":
        return None
    if claim_direction == "none":
        return bool(ours["spread"] <= max(NO_INFLUENCE, ours["band"]))
    if claim_direction == "linear":
        return d in ("increasing", "decreasing") and bool(ours["r2"] >= LINEAR_R2)
    if claim_direction in ("increasing", "decreasing"):
        return d == claim_direction
    if claim_direction == "saturating":
        return d in ("increasing", "decreasing") and bool(ours["saturating"])
    if claim_direction == "peak":
        return bool(ours["peak"])
    if claim_direction == "nonlinear":
        return bool(ours["nonlinear"])
    return None


def change_over(xs, ys, over: tuple[float, float]) -> float:
    """Our relative change of ``ys`` from ``x = over[0]`` to ``x = over[1]`` (NaN where
    either value was not run)."""
    x = np.asarray(xs, float)
    y = np.asarray(ys, float)
    at = [np.flatnonzero(np.isclose(x, v)) for v in over]
    if any(a.size == 0 for a in at):
        return float("nan")
    return float(y[at[1][0]] / y[at[0][0]] - 1.0)
