"""Per-bond strengths: one shared standard-normal draw per bond (spec section 4).

``s_k = S_k (cov_k N + 1)`` for compression, tension and shear, every strength in
``[0, 2 S_k]``. Two readings of "capped":

``"truncated"`` (default)
    ``N`` is drawn from the standard normal restricted to ``|N| <= 1 / max(cov)``,
    the truncated normal of thesis Section 5.2.6 (Figure 5.27 shows no spikes at
    the bounds).
``"capped"``
    ``N`` unrestricted and each strength clipped to ``[0, 2 S_k]``: at a CoV of
    0.8 that puts 10.6 % of the bonds at exactly zero strength, which break at
    the first load.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..validation import check_range

DISTRIBUTIONS = ("truncated", "capped")


def truncated_normal(n: int, bound: float, rng: np.random.Generator) -> np.ndarray:
    """``n`` standard-normal draws restricted to ``[-bound, bound]`` (rejection, seeded)."""
    check_range("bound", bound, 0.0, None, low_inclusive=False, allow_inf=True)
    out = rng.standard_normal(int(n))
    bad = np.flatnonzero(np.abs(out) > bound)
    while bad.size:
        out[bad] = rng.standard_normal(bad.size)
        bad = bad[np.abs(out[bad]) > bound]
    return out


def draw_strengths(
    n: int,
    means: tuple[float, float, float],
    covs: tuple[float, float, float],
    seed: int | None = 0,
    distribution: str = "truncated",
) -> np.ndarray:
    """Compressive, tensile and shear strengths (Pa), shape (n, 3).

    Infinite means give unbreakable bonds in that mode.
    """
    if distribution not in DISTRIBUTIONS:
        raise InputError(f"strength distribution = {distribution!r} is not one of "
                         f"{DISTRIBUTIONS}")
    means_a = np.array([check_range(nm, m, 0.0, None, low_inclusive=False, allow_inf=True)
                        for nm, m in zip(("S_C", "S_T", "S_S"), means)], float)
    covs_a = np.array([check_range(nm, c, 0.0, None)
                       for nm, c in zip(("cov_C", "cov_T", "cov_S"), covs)], float)
    rng = np.random.default_rng(seed)
    if distribution == "truncated":
        live = np.isfinite(means_a) & (covs_a > 0)
        bound = 1.0 / float(covs_a[live].max()) if live.any() else np.inf
        z = truncated_normal(n, bound, rng)
    else:
        z = rng.standard_normal(n)
    out = np.empty((n, 3))
    for k in range(3):
        if np.isinf(means_a[k]):
            out[:, k] = np.inf
        else:
            out[:, k] = np.clip(means_a[k] * (covs_a[k] * z + 1.0), 0.0, 2.0 * means_a[k])
    return out
