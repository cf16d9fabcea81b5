"""Linear static solver for bonded structures.

Assembles the global stiffness from the same six scalars the dynamic bond law
uses and solves ``K_ff u_f = F_f - K_fp u_p`` with a sparse LU factorisation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .errors import SingularStructureError
from .state import DOF_NAMES


@dataclass
class StaticResult:
    """Displacements (m) and rotations (rad) per particle, and the reactions (N, N m)."""

    displacement: np.ndarray  # (n, 3)
    rotation: np.ndarray  # (n, 3), small-rotation vector
    reaction: np.ndarray  # (n, 6) support reactions on fixed dofs (zero elsewhere)

    @property
    def u(self) -> np.ndarray:
        """All six dofs per particle, (n, 6)."""
        return np.concatenate([self.displacement, self.rotation], axis=1)


def assemble_stiffness(sim) -> sp.csr_matrix:
    """Global stiffness (6n x 6n, dofs ``6 p + [x, y, z, rx, ry, rz]``) of all intact bonds."""
    n = sim.state.n
    rows, cols, vals = [], [], []
    for law in sim.bond_laws:
        r, c, v = law.stiffness_triplets(sim.state)
        rows.append(r)
        cols.append(c)
        vals.append(v)
    if not rows:
        return sp.csr_matrix((6 * n, 6 * n))
    return sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(6 * n, 6 * n),
    ).tocsr()


def external_load_vector(sim) -> np.ndarray:
    """Full point loads and gravity as a (6n,) vector."""
    st = sim.state
    f = np.zeros((st.n, 6))
    for ld in sim.loads:
        fac = ld.factor(np.inf) if ld.time_function is None else ld.factor(sim.time)
        np.add.at(f[:, :3], ld.ids, fac * ld.force)
        np.add.at(f[:, 3:], ld.ids, fac * ld.moment)
    if sim.gravity is not None:
        f[:, :3] += st.mass[:, None] * np.asarray(sim.gravity)[None, :]
    return f.reshape(-1)


def solve_linear_static(sim, prescribed: np.ndarray | None = None) -> StaticResult:
    """Solve the linear problem about the current configuration.

    ``prescribed`` (n, 6) gives the displacement of fixed dofs (default zero).
    Raises :class:`SingularStructureError` naming the particles and dofs that
    form a mechanism.
    """
    st = sim.state
    n = st.n
    K = assemble_stiffness(sim)
    F = external_load_vector(sim)
    fixed = st.fixed.reshape(-1)
    free = np.flatnonzero(~fixed)
    fix = np.flatnonzero(fixed)
    u = np.zeros(6 * n)
    if prescribed is not None:
        u[fix] = np.asarray(prescribed, float).reshape(-1)[fix]
    Kff = K[free][:, free].tocsc()
    rhs = F[free] - K[free][:, fix] @ u[fix]
    diag = Kff.diagonal()
    if free.size and np.any(diag <= 0):
        bad = free[np.flatnonzero(diag <= 0)[:8]]
        names = ", ".join(f"particle {d // 6} {DOF_NAMES[d % 6]}" for d in bad)
        raise SingularStructureError(
            f"no stiffness on {names}: fix these dofs or connect the particles with bonds")
    if free.size:
        try:
            lu = spla.splu(Kff)
        except RuntimeError as exc:  # exactly singular
            raise SingularStructureError(
                f"the bonded structure is a mechanism (singular stiffness): {exc}; "
                "add supports so that no rigid-body motion is left free") from exc
        uf = lu.solve(rhs)
        resid = np.linalg.norm(Kff @ uf - rhs)
        if not np.all(np.isfinite(uf)) or resid > 1e-6 * max(np.linalg.norm(rhs), 1e-300):
            raise SingularStructureError(
                "the bonded structure is a mechanism or nearly so (static solve residual "
                f"{resid:.3e}); add supports so that no rigid-body motion is left free")
        u[free] = uf
    reaction = (K @ u - F).reshape(n, 6)
    reaction[~st.fixed] = 0.0
    u = u.reshape(n, 6)
    return StaticResult(u[:, :3].copy(), u[:, 3:].copy(), reaction)
