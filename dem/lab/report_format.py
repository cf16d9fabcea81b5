"""How the study pages write a number in a table cell."""

from __future__ import annotations

import math

import numpy as np


def fmt(v, digits: int = 4) -> str:
    """``v`` for a table cell: ``-`` where missing or not finite, counts with thousands
    separators, else ``digits`` significant figures."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, int | np.integer):
        return f"{int(v):,}"
    return f"{v:.{digits}g}"


def pct(v) -> str:
    """A fraction as a signed percentage (``+1.0 %``), ``-`` where missing."""
    return "-" if v is None or not np.isfinite(v) else f"{100 * v:+.1f} %"
