"""Per-bond strengths drawn from a normal distribution (spec section 4)."""

from __future__ import annotations

import numpy as np

from ..validation import check_range


def draw_strengths(
    n: int,
    means: tuple[float, float, float],
    covs: tuple[float, float, float],
    seed: int | None = 0,
) -> np.ndarray:
    """Compressive, tensile and shear strengths (Pa), shape (n, 3).

    One standard-normal draw ``N`` per bond is shared by the three modes:
    ``s_k = S_k (cov_k N + 1)``, capped to ``[0, 2 S_k]``. Infinite means
    give unbreakable bonds.
    """
    means_a = np.array([check_range(nm, m, 0.0, None, low_inclusive=False, allow_inf=True)
                        for nm, m in zip(("S_C", "S_T", "S_S"), means)], float)
    covs_a = np.array([check_range(nm, c, 0.0, None)
                       for nm, c in zip(("cov_C", "cov_T", "cov_S"), covs)], float)
    rng = np.random.default_rng(seed)
    z = rng.standard_normal(n)
    out = np.empty((n, 3))
    for k in range(3):
        if np.isinf(means_a[k]):
            out[:, k] = np.inf
        else:
            out[:, k] = np.clip(means_a[k] * (covs_a[k] * z + 1.0), 0.0, 2.0 * means_a[k])
    return out
