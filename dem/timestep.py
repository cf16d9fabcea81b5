"""Critical time step estimates (spec section 8) and which limit governs."""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field

import numpy as np


@dataclass
class TimeStepEstimate:
    """Critical step (s) with every limit considered and the one that governs."""

    critical: float
    limits: dict = field(default_factory=dict)

    @property
    def governing(self) -> str:
        return min(self.limits, key=self.limits.get) if self.limits else "none"

    def __str__(self) -> str:
        parts = ", ".join(f"{k} {v:.3e} s" for k, v in sorted(self.limits.items(),
                                                               key=lambda kv: kv[1]))
        return f"critical dt {self.critical:.3e} s, governed by {self.governing} ({parts})"


def rayleigh_time_step(radius, density, shear_modulus, poisson) -> float:
    """``pi r_min sqrt(rho/G) / (0.1631 nu + 0.8766)`` (s), minimised over particles."""
    r = np.asarray(radius, float)
    rho = np.broadcast_to(density, r.shape)
    G = np.broadcast_to(shear_modulus, r.shape)
    nu = np.broadcast_to(poisson, r.shape)
    return float(np.min(np.pi * r * np.sqrt(rho / G) / (0.1631 * nu + 0.8766)))


def gershgorin_time_step(sim, chunk: int = 5000) -> float:
    """Guaranteed leapfrog limit ``2 / omega_max`` of the linearised bonded structure.

    ``omega_max^2`` is bounded by the largest Gershgorin row sum of
    ``M^-1/2 K M^-1/2`` over free dofs (translations scaled by mass, rotations by
    inertia). This covers a particle with many bonds and the rotational
    modes, which the single-spring estimate misses. Assembled ``chunk`` bonds at a
    time, so its memory stays bounded (tens of MB) at any size; a law whose
    ``stiffness_triplets`` takes no ``bonds`` argument is assembled whole.
    """
    st = sim.state
    n = st.n
    scale = np.empty(6 * n)
    scale.reshape(n, 6)[:, :3] = 1.0 / np.sqrt(st.mass)[:, None]
    scale.reshape(n, 6)[:, 3:] = 1.0 / np.sqrt(st.inertia)[:, None]
    free = ~st.fixed.reshape(-1)
    rowsum = np.zeros(6 * n)
    any_bond = False
    for law in sim.bond_laws:
        sliced = "bonds" in inspect.signature(law.stiffness_triplets).parameters
        starts = range(0, law.n_bonds, chunk) if sliced else [None]
        for s in starts:
            try:
                rows, cols, vals = (law.stiffness_triplets(st) if s is None else
                                    law.stiffness_triplets(
                                        st, bonds=np.arange(s, min(s + chunk, law.n_bonds))))
            except NotImplementedError:
                break
            any_bond = True
            _add_row_sums(rowsum, rows, cols, vals, scale, free, 144 * chunk)
    if not any_bond:
        return np.inf
    lam = float(np.max(rowsum[free])) if free.any() else 0.0
    return 2.0 / np.sqrt(lam) if lam > 0 else np.inf


def _add_row_sums(rowsum, rows, cols, vals, scale, free, size: int) -> None:
    """Add the scaled ``|K|`` entries of free columns to ``rowsum``, ``size`` at a time."""
    for s in range(0, rows.size, size):
        r, c = rows[s:s + size], cols[s:s + size]
        w = np.abs(vals[s:s + size]) * scale[r] * scale[c] * free[c]
        rowsum += np.bincount(r, weights=w, minlength=rowsum.size)


def estimate_time_step(sim) -> TimeStepEstimate:
    """Every limit the scene's laws know, plus the structural Gershgorin bound."""
    limits: dict[str, float] = {}

    def add(kind, law):
        # a law may name its limits (axial, rotational, Rayleigh...) or give one number
        named = getattr(law, "critical_time_steps", None)
        parts = named(sim.state) if named else {"": law.critical_time_step(sim.state)}
        for what, dt in parts.items():
            if np.isfinite(dt):
                key = f"{kind} {what} ({law.name})" if what else f"{kind} ({law.name})"
                limits[key] = min(limits.get(key, np.inf), float(dt))

    for law in sim.bond_laws:
        add("bond", law)
    for law in sim.contact_laws:
        add("contact", law)
    g = gershgorin_time_step(sim)
    if np.isfinite(g):
        limits["structure (Gershgorin)"] = g
    crit = min(limits.values()) if limits else np.inf
    return TimeStepEstimate(crit, limits)
