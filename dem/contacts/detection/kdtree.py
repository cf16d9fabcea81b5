"""Broad phase through scipy's cKDTree (an alternative to the numba cell list)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .base import Detector


class KDTreeDetector(Detector):
    """``cKDTree.query_pairs`` at the largest cut-off, then the exact per-pair filter."""

    name = "kd-tree"

    def build(self, pos, radius, skin):
        if pos.shape[0] < 2:
            return np.zeros((0, 2), np.int64)
        tree = cKDTree(pos)
        cand = tree.query_pairs(2.0 * float(radius.max()) + skin, output_type="ndarray")
        if cand.size == 0:
            return np.zeros((0, 2), np.int64)
        i, j = cand[:, 0].astype(np.int64), cand[:, 1].astype(np.int64)
        lo, hi = np.minimum(i, j), np.maximum(i, j)
        d2 = np.sum((pos[hi] - pos[lo]) ** 2, axis=1)
        cut = radius[lo] + radius[hi] + skin
        keep = d2 < cut * cut
        lo, hi = lo[keep], hi[keep]
        order = np.lexsort((hi, lo))
        return np.column_stack([lo[order], hi[order]])
