"""Colour maps as uint8 lookup tables, applied to whole arrays at once."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: failure mode -> RGB (intact grey, compression blue, tension red, shear orange, other purple)
MODE_COLOURS = np.array([[160, 160, 160], [40, 110, 220], [220, 40, 40], [240, 150, 20],
                         [150, 60, 190]], np.uint8)
INTACT_COLOUR = np.array([90, 90, 90], np.uint8)


@lru_cache(maxsize=8)
def lut(name: str = "viridis", n: int = 256) -> np.ndarray:
    """``n`` RGB colours (uint8, (n, 3)) of a matplotlib colour map."""
    from matplotlib import colormaps

    cmap = colormaps[name].resampled(n)
    return (cmap(np.linspace(0.0, 1.0, n))[:, :3] * 255.0 + 0.5).astype(np.uint8)


def colourise(values: np.ndarray, low: float, high: float, cmap: str = "viridis") -> np.ndarray:
    """RGB (uint8, (n, 3)) for ``values`` mapped linearly from ``[low, high]`` onto ``cmap``;
    values outside are clipped, non-finite values get the lowest colour."""
    table = lut(cmap)
    span = high - low
    v = np.asarray(values, float)
    if not np.isfinite(span) or span <= 0.0:
        return np.broadcast_to(table[0], (v.size, 3)).copy()
    idx = (v - low) * ((table.shape[0] - 1) / span)
    idx = np.nan_to_num(idx, nan=0.0, posinf=table.shape[0] - 1, neginf=0.0)
    return table[np.clip(idx, 0, table.shape[0] - 1).astype(np.intp)]


class RunningRange:
    """Colour range that only widens: colours stay comparable across frames.

    ``fixed`` gives a constant ``(low, high)``; otherwise the range is
    ``[min(0, min seen), max seen]`` (or symmetric about 0 when ``symmetric``).
    """

    def __init__(self, fixed: tuple[float, float] | None = None, symmetric: bool = False):
        self.fixed = None if fixed is None else (float(fixed[0]), float(fixed[1]))
        self.symmetric = symmetric
        self.low = 0.0
        self.high = 0.0

    def update(self, values: np.ndarray) -> tuple[float, float]:
        if self.fixed is not None:
            return self.fixed
        v = np.asarray(values, float)
        v = v[np.isfinite(v)]
        if v.size:
            if self.symmetric:
                m = max(self.high, float(np.max(np.abs(v))))
                self.low, self.high = -m, m
            else:
                self.low = min(self.low, float(v.min()))
                self.high = max(self.high, float(v.max()))
        return self.low, self.high
