"""Redrawing the strengths of a bound TBBM law (the draw itself is
:func:`dem.contacts.strengths.draw_strengths`: truncated normal by default)."""

from __future__ import annotations

from ..contacts.strengths import DISTRIBUTIONS, draw_strengths

__all__ = ["DISTRIBUTIONS", "assign_strengths", "truncated_strengths"]


def truncated_strengths(n: int, means, covs, seed: int | None = 0):
    """Strengths (Pa), (n, 3), from the truncated normal of thesis Section 5.2.6."""
    return draw_strengths(n, tuple(means), tuple(covs), seed, "truncated")


def assign_strengths(law, means, covs, seed: int | None, distribution: str = "truncated"
                     ) -> None:
    """Redraw the strengths of a bound TBBM ``law`` (``law.strength``, (n_bonds, 3))."""
    law.strength[:] = draw_strengths(law.n_bonds, tuple(means), tuple(covs), seed,
                                     distribution)
