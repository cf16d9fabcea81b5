"""Per-bond strengths drawn from a truncated normal distribution (thesis Section 5.2.6).

Spec section 4 writes ``s_k = S_k (cov_k N + 1)`` with one standard-normal ``N``
per bond, "capped to [0, 2 S]". Read as clipping, a CoV of 0.8 gives 10.6 % of
the bonds exactly zero strength (and as many at 2 S): they break at the first
load, before 0.4 f_c, where the thesis counts under 4 % broken (Figure 4.13).
The thesis describes the draw as a *truncated* normal (Section 5.2.6, Figure
5.27: the histogram flattens as the CoV grows, with no spikes at the bounds).
:func:`truncated_strengths` draws ``N`` from the standard normal restricted to
``|N| <= 1 / max(cov)``, so every strength lies in ``[0, 2 S]`` with no mass
piled on the bounds. ``"capped"`` keeps the clipping of
:func:`dem.contacts.strengths.draw_strengths` for comparison.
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


def truncated_strengths(n: int, means, covs, seed: int | None = 0) -> np.ndarray:
    """Compressive, tensile and shear strengths (Pa), (n, 3), one shared ``N`` per bond
    from the normal truncated so that each ``S_k (cov_k N + 1)`` lies in ``[0, 2 S_k]``."""
    means = np.array([check_range(k, m, 0.0, None, low_inclusive=False, allow_inf=True)
                      for k, m in zip(("S_C", "S_T", "S_S"), means)], float)
    covs = np.array([check_range(k, c, 0.0, None) for k, c in
                     zip(("cov_C", "cov_T", "cov_S"), covs)], float)
    live = np.isfinite(means) & (covs > 0)
    bound = 1.0 / float(covs[live].max()) if live.any() else np.inf
    z = truncated_normal(n, bound, np.random.default_rng(seed))
    return means[None, :] * (covs[None, :] * z[:, None] + 1.0)


def assign_strengths(law, means, covs, seed: int | None, distribution: str = "truncated"
                     ) -> None:
    """Redraw the strengths of a bound TBBM ``law`` (``law.strength``, (n_bonds, 3))."""
    if distribution not in DISTRIBUTIONS:
        raise InputError(f"strength distribution = {distribution!r} is not one of "
                         f"{DISTRIBUTIONS}")
    if distribution == "capped":
        from ..contacts.strengths import draw_strengths

        s = draw_strengths(law.n_bonds, tuple(means), tuple(covs), seed)
    else:
        s = truncated_strengths(law.n_bonds, means, covs, seed)
    law.strength[:] = s
