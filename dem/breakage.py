"""Record of broken bonds and per-particle damage.

Every bond that breaks is logged once, in the step it breaks: step, time (s),
failure mode (see :data:`dem.contacts.bonded_law.BOND_MODES`), which law and bond,
its two particles, its stress over strength as it broke (:meth:`BondedLaw.break_ratios`)
and where it broke (m). The location is the point between
the two spheres on the line of centres, ``x_i + r_i / (r_i + r_j) (x_j - x_i)``,
at the breaking step. Damage per particle is ``D_m = 1 - B / B0`` (spec
section 9): intact bonds now over bonds at creation, NaN for a particle that
never had a bond.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .contacts.bonded_law import BOND_MODES

_FIELDS = ("step", "time", "mode", "law", "bond", "i", "j", "ratio", "x", "y", "z")


@nb.njit(cache=True)
def _break_rows(step, time, law_id, idx, bi, bj, mode, radius, pos, ratio, rows):
    """The log's rows (:data:`_FIELDS`) of the bonds ``idx`` of one law, broken now: the
    location ``x_i + r_i / (r_i + r_j) (x_j - x_i)`` in numpy's order of operations."""
    for a in range(idx.shape[0]):
        b = idx[a]
        i, j = bi[b], bj[b]
        w = radius[i] / (radius[i] + radius[j])
        rows[a, 0] = step
        rows[a, 1] = time
        rows[a, 2] = mode[b]
        rows[a, 3] = law_id
        rows[a, 4] = b
        rows[a, 5] = i
        rows[a, 6] = j
        rows[a, 7] = ratio[a]
        for r in range(3):
            rows[a, 8 + r] = pos[i, r] + w * (pos[j, r] - pos[i, r])


class BreakageLog:
    """Append-only log of broken bonds; :meth:`arrays` returns it as columns."""

    def __init__(self):
        self._chunks: list[np.ndarray] = []
        self.n = 0

    def record(self, sim, law, idx: np.ndarray | None = None) -> int:
        """Log the bonds of ``law`` that broke in the current step (their indices ``idx``,
        found from ``law.break_step`` when not given); return how many."""
        if idx is None:
            idx = np.flatnonzero(law.break_step == sim.step_count)
        if idx.size == 0:
            return 0
        st = sim.state
        idx = np.ascontiguousarray(idx, dtype=np.int64)
        law_id = next((k for k, b in enumerate(sim.bond_laws) if b is law), -1)
        rows = np.empty((idx.size, len(_FIELDS)))
        _break_rows(sim.step_count, sim.time, law_id, idx, law.i, law.j, law.mode,
                    st.radius, st.pos, np.asarray(law.break_ratios(st, idx), float), rows)
        self._chunks.append(rows)
        self.n += idx.size
        return int(idx.size)

    def arrays(self) -> dict[str, np.ndarray]:
        """Columns ``step, time, mode, law, bond, i, j, ratio`` (the bond's stress over
        strength as it broke; NaN where the law cannot say) and ``location`` (n, 3)."""
        rows = np.concatenate(self._chunks) if self._chunks else np.zeros((0, len(_FIELDS)))
        out = {k: rows[:, c] for c, k in enumerate(_FIELDS[:8])}
        for k in ("step", "mode", "law", "bond", "i", "j"):
            out[k] = out[k].astype(np.int64)
        out["location"] = rows[:, 8:11]
        return out

    def counts_by_mode(self) -> dict[str, int]:
        """Number of broken bonds per failure mode name."""
        modes = self.arrays()["mode"]
        return {BOND_MODES[m]: int(np.count_nonzero(modes == m)) for m in range(1, 5)}

    def __len__(self) -> int:
        return self.n


def bonds_per_particle(sim, intact_only: bool = True) -> np.ndarray:
    """Bonds each particle has, counted over every bond law (int array of n)."""
    n = sim.state.n
    count = np.zeros(n, np.int64)
    for law in sim.bond_laws:
        keep = law.intact if intact_only else np.ones(law.n_bonds, bool)
        count += np.bincount(law.i[keep], minlength=n) + np.bincount(law.j[keep], minlength=n)
    return count


def particle_damage(sim) -> np.ndarray:
    """``D_m = 1 - B / B0`` per particle (NaN where ``B0 = 0``)."""
    b0 = bonds_per_particle(sim, intact_only=False)
    b = bonds_per_particle(sim, intact_only=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(b0 > 0, 1.0 - b / np.maximum(b0, 1), np.nan)
