"""Derived fields for output: per-particle damage, speed and displacement, per-bond stress.

Every function is vectorised over particles or bonds (no Python loop over
them), so recorders can call them on every frame.
"""

from __future__ import annotations

import numpy as np

from ..contacts.bonded_law import BOND_MODES, count_modes


def bond_arrays(sim) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(i, j, intact, mode)`` over every bond of every bonded law, concatenated."""
    laws = sim.bond_laws
    if not laws:
        z = np.zeros(0, np.int64)
        return z, z, np.zeros(0, bool), np.zeros(0, np.int8)
    return (np.concatenate([law.i for law in laws]), np.concatenate([law.j for law in laws]),
            np.concatenate([law.intact for law in laws]),
            np.concatenate([law.mode for law in laws]))


def bonds_per_particle(n: int, i: np.ndarray, j: np.ndarray,
                       keep: np.ndarray | None = None) -> np.ndarray:
    """Number of bonds (only those with ``keep`` True, if given) at each of ``n`` particles."""
    if keep is not None:
        i, j = i[keep], j[keep]
    return np.bincount(i, minlength=n) + np.bincount(j, minlength=n)


def particle_damage(n: int, i: np.ndarray, j: np.ndarray, intact: np.ndarray) -> np.ndarray:
    """Damage ``D = 1 - B / B0`` per particle (spec section 9): 0 intact, 1 all bonds broken.

    Particles that never had a bond get 0.
    """
    b0 = bonds_per_particle(n, i, j)
    b = bonds_per_particle(n, i, j, intact)
    out = np.zeros(n)
    has = b0 > 0
    out[has] = 1.0 - b[has] / b0[has]
    return out


def speed(sim) -> np.ndarray:
    """Translational speed ``|v|`` of each particle (m/s)."""
    return np.linalg.norm(sim.state.vel, axis=1)


def displacement_magnitude(sim) -> np.ndarray:
    """``|x - x0|`` of each particle (m)."""
    return np.linalg.norm(sim.state.pos - sim.state.pos0, axis=1)


def broken_by_mode(sim) -> dict[str, int]:
    """Broken bonds of all laws by failure mode name (compression, tension, shear, other)."""
    _, _, _, mode = bond_arrays(sim)
    counts = count_modes(mode)
    return {BOND_MODES[k]: int(counts[k]) for k in range(1, len(BOND_MODES))}


def bond_stresses(law) -> np.ndarray | None:
    """The law's stress measures per bond (Pa), (n_bonds, len(law.stress_measures)), or
    ``None`` when the law reports none (:meth:`dem.BondedLaw.stresses`)."""
    try:
        return np.asarray(law.stresses(), float)
    except NotImplementedError:
        return None


def bond_utilisation(law, stresses: np.ndarray | None = None) -> np.ndarray | None:
    """Largest ratio of stress to strength per bond over the law's failure modes (0 =
    unloaded, 1 = about to break); ``None`` when the law reports no stresses or has no
    finite strength (:meth:`dem.BondedLaw.utilisation_now`). ``stresses``: what
    :func:`bond_stresses` gave now, not computed again."""
    if stresses is None:
        return law.utilisation_now()
    return law.utilisation_of(stresses)


def bond_stress_magnitude(law) -> np.ndarray | None:
    """Largest of the peak tensile, compressive and shear stresses per bond (Pa)."""
    s = bond_stresses(law)
    return None if s is None else np.max(s, axis=1)


def headline(sim) -> dict[str, float]:
    """The standard scalar series of a run: kinetic energy (J), fastest particle (m/s),
    intact bonds and broken bonds by mode."""
    _, _, intact, mode = bond_arrays(sim)
    return headline_of(sim.kinetic_energy(), float(sim.max_speed), intact, mode)


def headline_of(kinetic_energy: float, max_speed: float, intact: np.ndarray,
                mode: np.ndarray) -> dict[str, float]:
    """:func:`headline` from its parts: kinetic energy (J), fastest particle (m/s), and
    every bond's intact flag and failure mode."""
    counts = count_modes(mode)
    out = {"kinetic_energy": float(kinetic_energy), "max_speed": float(max_speed),
           "bonds_intact": int(np.count_nonzero(intact))}
    for k in range(1, len(BOND_MODES)):
        out[f"broken_{BOND_MODES[k]}"] = int(counts[k])
    return out


def walls(sim) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """``(name, vertices (m, (nv, 3)), triangles ((nf, 3) int))`` of every wall or plate of
    the scene, in their current position.

    Found duck-typed: ``sim.walls`` and the ``walls``/``wall`` of each contact law; a wall
    gives ``vertices`` and ``faces`` directly or through a trimesh ``mesh``.
    """
    found: list = []
    seen: set[int] = set()

    def take(obj) -> None:
        if obj is None:
            return
        items = obj.values() if isinstance(obj, dict) else (
            obj if isinstance(obj, (list, tuple)) else [obj])
        for w in items:
            if id(w) not in seen:
                seen.add(id(w))
                found.append(w)

    take(getattr(sim, "walls", None))
    for law in getattr(sim, "contact_laws", []):
        take(getattr(law, "walls", None))
        take(getattr(law, "wall", None))
    out = []
    for k, w in enumerate(found):
        mesh = getattr(w, "mesh", None)
        verts = getattr(w, "vertices", None)
        faces = getattr(w, "faces", None)
        if verts is None and mesh is not None:
            verts = getattr(mesh, "vertices", None)
        if faces is None and mesh is not None:
            faces = getattr(mesh, "faces", None)
        if verts is None or faces is None:
            continue
        name = str(getattr(w, "name", None) or f"wall{k}")
        out.append((name, np.asarray(verts, float), np.asarray(faces, np.int64)))
    return out
