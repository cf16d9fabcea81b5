"""Trends of a parametric study: the shape a series of results has, against the scatter.

A study's result (``f_c`` against the bond tensile strength, say) is judged as the thesis
states its own: increasing, decreasing, none (no significant influence), a peak, saturating
or nonlinear. What is significant is set by the scatter of the reference runs: a change
smaller than ``2 CoV`` of the reference (or 2 %, whichever is larger) is none. A thesis'
"no significant influence" agrees where our whole series spreads no more than pure
scatter would one time in twenty (the 95th percentile of the range of as many normal
draws, in units of the CoV), or than the 5 % the thesis itself calls no influence.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import stats

#: the smallest relative change called significant, whatever the measured scatter
MIN_BAND = 0.02
#: the change the thesis itself still calls "no significant influence": E_c(0.4) moves
#: 5 % over its bond Poisson's ratio study (Table 5.3), which it calls not significant
NO_INFLUENCE = 0.05
#: how far from a straight line a curve may stray, as a share of its spread, and still be
#: called linear (beyond the scatter band as well: nonlinear)
LINEAR_SHARE = 0.05
#: the chance that pure scatter spreads beyond the "no influence" limit
NONE_LEVEL = 0.05


@lru_cache(maxsize=64)
def range_quantile(n: int, level: float = NONE_LEVEL) -> float:
    """The range (max - min) of ``n`` normal draws, in standard deviations, that pure
    scatter exceeds with probability ``level``."""
    return float(stats.studentized_range.ppf(1.0 - level, int(n), np.inf))


def none_limit(cov: float, n: int) -> float:
    """The largest spread (fraction of the reference) of ``n`` values that still agrees
    with "no significant influence": what ``n`` draws of scatter of CoV ``cov`` exceed one
    time in twenty, or :data:`NO_INFLUENCE`, whichever is larger."""
    c = max(cov, MIN_BAND / 2.0) if np.isfinite(cov) else 1.25 * MIN_BAND
    return max(NO_INFLUENCE, range_quantile(max(int(n), 2)) * c)


def band(cov: float) -> float:
    """Relative change (fraction of the reference) below which a trend is none."""
    return max(2.0 * cov, MIN_BAND) if np.isfinite(cov) else 2.5 * MIN_BAND


def shape(xs, ys, ref: float, cov: float) -> dict:
    """What the series ``ys(xs)`` does, relative to ``ref`` (the reference run's value).

    Returns ``direction`` (increasing, decreasing or none), ``change`` (last over first,
    minus one), ``spread`` ((max - min) / ref), ``rho`` (Spearman's rank correlation),
    ``r2`` (the share of the variance a straight line explains), ``none_limit``
    (:func:`none_limit`) and the shape flags ``saturating``, ``peak`` and ``nonlinear``
    (the largest distance from a straight line beyond both the band and
    :data:`LINEAR_SHARE` of the spread)."""
    x = np.asarray(xs, float)
    y = np.asarray(ys, float) / float(ref)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    out = {"direction": "none", "change": float("nan"), "spread": float("nan"),
           "rho": float("nan"), "r2": float("nan"), "saturating": False, "peak": False,
           "nonlinear": False, "band": band(cov), "n": int(x.size),
           "none_limit": none_limit(cov, x.size)}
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
    out["nonlinear"] = bool(np.max(np.abs(y - fit)) > max(b, LINEAR_SHARE * spread))
    ss = float(np.sum((y - y.mean()) ** 2))
    out["r2"] = 1.0 - float(np.sum((y - fit) ** 2)) / ss if ss > 0 else float("nan")
    return out


def agrees(claim_direction: str, ours: dict) -> bool | None:
    """Whether our series shows the direction or shape the thesis states (None: cannot say).

    ``increasing``/``decreasing`` need our direction to match; ``none`` needs the whole
    spread within ``none_limit`` (a large spread with no direction, a scatter or a peak,
    is an influence); ``linear`` needs a direction and no ``nonlinear`` flag; ``peak``,
    ``saturating`` and ``nonlinear`` need that flag."""
    d = ours["direction"]
    if d == "unknown":
        return None
    if claim_direction == "none":
        return bool(ours["spread"] <= ours["none_limit"])
    if claim_direction == "linear":
        return d in ("increasing", "decreasing") and not ours["nonlinear"]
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
    first, last = float(y[at[0][0]]), float(y[at[1][0]])
    if first == 0.0 or not np.isfinite(first) or not np.isfinite(last):
        return float("nan")
    return last / first - 1.0
