"""Bond creation by contact radius multiplier (spec section 5).

At the bond creation step every pair of the chosen particles with

    |P_A - P_B| <= eta (r_A + r_B),        eta >= 1 (contact radius multiplier)

is bonded; there is no nearest-neighbour limit. :func:`bond_pairs` finds the pairs
(a ``scipy.spatial.cKDTree`` query at ``2 eta r_max``, then the exact test per
pair); :func:`create_bonds` adds them to a :class:`~dem.Simulation` with a bond law
such as :class:`~dem.TimoshenkoBond` (whose ``radius_multiplier`` is the bond radius
multiplier lambda, ``r_b = lambda min(r_A, r_B)``).

Stress-free start: a TBBM bond takes the distance at creation as its reference
length, so a new bond carries no force whatever the gap or overlap of its pair.
Because ``eta >= 1``, every overlapping pair of the chosen particles is bonded.
With ``zero_overlap_at_creation=True`` (default, spec section 5: "set every
contact force and overlap to zero") each bonded pair that overlaps by
``delta_0 = r_A + r_B - |P_A - P_B| > 0`` gets that as its reference overlap
(:meth:`~dem.Simulation.set_reference_overlaps`): the non-bonded contact laws
see ``delta - delta_0`` on it, so when its bond breaks the pair is in contact
only once pushed closer than at creation and separates with no kick. With
``False`` the contact acts on the full overlap ``delta`` after a break (the
packing overlap pushes the pair apart). :func:`create_bonds` then zeroes the
accumulated particle forces and torques and clears the history of every
contact law that keeps one (those that expose ``reset_history()``).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .errors import InputError
from .validation import check_indices, check_positive, check_range, check_shape


def _as_selection(select, n: int) -> np.ndarray:
    """Boolean mask of length ``n`` from ``None`` (all), a mask, or particle ids."""
    if select is None:
        return np.ones(n, bool)
    arr = np.asarray(select)
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise InputError(f"select mask must have shape ({n},); got {arr.shape}")
        return arr.copy()
    mask = np.zeros(n, bool)
    mask[check_indices("select", arr, n)] = True
    return mask


def bond_pairs(positions, radii, eta: float = 1.0, *, select=None, types=None,
               between=None, rtol: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``(i, j)`` with ``|P_i - P_j| <= eta (r_i + r_j) (1 + rtol)``.

    Parameters
    ----------
    positions, radii
        Centres (m), (n, 3), and radii (m), (n,) or a scalar.
    eta
        Contact radius multiplier, >= 1.
    select
        Particles that may bond: a bool mask or ids (default all). Both ends must be in it.
    types, between
        Per-particle integer type (for instance ``state.material``) and the type pairs
        ``[(a, b), ...]`` that may bond (order-free); ``between=None`` allows all.
    rtol
        Relative slack on the criterion (default 0: the exact test).

    Returns ``i < j`` as int64 arrays, unique, sorted by ``(i, j)``.
    """
    pos = np.ascontiguousarray(check_shape("positions", positions, (-1, 3)))
    check_range("positions", pos)
    n = pos.shape[0]
    r = np.ascontiguousarray(np.broadcast_to(np.asarray(radii, float), (n,)))
    if n:
        check_positive("radius", r)
    eta = float(check_range("eta (contact radius multiplier)", eta, 1.0, None))
    rtol = float(check_range("rtol", rtol, 0.0, 1.0))
    mask = _as_selection(select, n)
    empty = (np.zeros(0, np.int64), np.zeros(0, np.int64))
    ids = np.flatnonzero(mask)
    if ids.size < 2:
        return empty
    p, rr = pos[ids], r[ids]
    reach = eta * (1.0 + rtol)
    tree = cKDTree(p)
    cand = tree.query_pairs(2.0 * reach * float(rr.max()) * (1.0 + 1e-12), output_type="ndarray")
    if cand.size == 0:
        return empty
    a, b = cand[:, 0], cand[:, 1]
    dvec = p[a] - p[b]
    d2 = np.einsum("ij,ij->i", dvec, dvec)
    keep = d2 <= (reach * (rr[a] + rr[b])) ** 2
    i, j = ids[a[keep]], ids[b[keep]]
    if types is not None:
        t = np.asarray(types)
        if t.shape != (n,) or not np.issubdtype(t.dtype, np.integer):
            raise InputError(f"types must be an integer array of shape ({n},); got "
                             f"{t.dtype} {t.shape}")
        if between is not None:
            allowed = {tuple(sorted((int(x), int(y)))) for x, y in between}
            ti, tj = np.minimum(t[i], t[j]), np.maximum(t[i], t[j])
            ok = np.zeros(i.size, bool)
            for x, y in allowed:
                ok |= (ti == x) & (tj == y)
            i, j = i[ok], j[ok]
    elif between is not None:
        raise InputError("between needs types (one integer type per particle)")
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    order = np.lexsort((hi, lo))
    return lo[order].astype(np.int64), hi[order].astype(np.int64)


def bonds_per_particle(i: np.ndarray, j: np.ndarray, n: int) -> np.ndarray:
    """Number of bonds of each of ``n`` particles; its mean is ``2 n_bonds / n``."""
    return np.bincount(np.concatenate([i, j]).astype(np.int64), minlength=n)


def create_bonds(sim, law, eta: float = 1.0, *, select=None, types=None, between=None,
                 rtol: float = 0.0, zero_overlap_at_creation: bool = True):
    """Bond every pair within ``eta (r_A + r_B)`` of ``sim.state`` with ``law``; start stress free.

    ``select``/``types``/``between`` choose the particles as in :func:`bond_pairs`
    (``types="material"`` uses ``sim.state.material``). ``zero_overlap_at_creation``
    (default True, spec section 5) makes each bonded pair's overlap now its contact
    reference overlap (see the module docstring); False keeps the plain overlap.
    Returns the law, now bound. Raises :class:`~dem.InputError` when no pair qualifies.
    """
    st = sim.state
    if isinstance(types, str):
        if types != "material":
            raise InputError(f"types = {types!r}: pass an array or 'material'")
        types = st.material
    i, j = bond_pairs(st.pos, st.radius, eta, select=select, types=types, between=between,
                      rtol=rtol)
    if i.size == 0:
        raise InputError(f"no particle pair lies within eta (r_A + r_B) for eta = {eta:g}: "
                         "nothing to bond (check the selection, the units or raise eta)")
    sim.add_bonds(i, j, law)
    if zero_overlap_at_creation:
        d = np.linalg.norm(st.pos[j] - st.pos[i], axis=1)
        ov = st.radius[i] + st.radius[j] - d
        hit = ov > 0.0
        if np.any(hit):
            sim.set_reference_overlaps(i[hit], j[hit], ov[hit])
    st.force[:] = 0.0
    st.torque[:] = 0.0
    for contact in getattr(sim, "contact_laws", []):
        reset = getattr(contact, "reset_history", None)
        if callable(reset):
            reset()
    return law
