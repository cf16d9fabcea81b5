"""The non-bonded contact engine: Verlet lists, narrow phase, history, walls, gather.

Each step, for every candidate pair (particle-particle and particle-wall) the
engine computes the contact geometry (overlap, unit normal, contact point,
relative velocity there) and calls the law's jitted pair kernel, which returns
the normal force magnitude, the tangential force and any extra torques. The
engine turns those into loads on both bodies and gathers them race-free.

Kernel contract (a ``numba.njit`` function)::

    fn, ft, ti, tj = kernel(params, row, hist, c, overlap, n, vn, vt, wi, wj,
                            ri, rj, reff, meff, dt, i, j, cp)

``params[row]`` is the law's parameter row of the material pair; ``hist[c]``
the contact's history (kept across list rebuilds, zeroed when the contact
ends); ``overlap`` > 0 (m); ``n`` unit normal from body i to body j (tuple);
``vn`` the approach speed d(overlap)/dt (m/s); ``vt`` the tangential slip
velocity of i relative to j at the contact point (tuple, m/s); ``wi``, ``wj``
angular velocities (rad/s); ``ri``, ``rj`` radii (``rj = 0`` for a wall);
``reff``, ``meff`` R* and m* (m, kg); ``dt`` (s); ``i``, ``j`` the particle ids (for a
wall contact ``j = -1 - k``, ``k`` the wall primitive); ``cp`` the contact point (tuple,
m). The force on i is
``-fn n + ft`` (on j the opposite); ``ti``, ``tj`` are torques added to i and j.

Reference overlaps (spec section 5, stress-free start): a particle pair given a
reference overlap ``delta_0`` (``Simulation.set_reference_overlaps``, which
:func:`dem.bonding.create_bonds` calls for the pairs it bonds while they
overlap) is passed the effective overlap ``r_i + r_j - d - delta_0`` and touches
only while that is positive; its reported overlap is the effective one. The
lever arms to the contact point stay geometric (``r - overlap / 2`` with the
true overlap). The offsets live in a table keyed by the pair, so Verlet
rebuilds keep them; every other pair is unchanged (``delta_0 = 0``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .. import kernel_templates
from ..gather import gather
from ..parallel import PARALLEL_CONTACTS, PARALLEL_PARTICLES, PARALLEL_WALL_CONTACTS
from ..walls import MeshWall, PlaneWall, mesh_topology
from . import contact_loops
from .detection import make_detector
from .wall_detection import plane_candidates, triangle_candidates


def loops_for(kernel) -> dict:
    """The pair and wall loops around ``kernel``, serial and parallel, compiled once per
    kernel and process (cached on disk by :mod:`dem.kernel_templates`):
    ``{"pp": (serial, parallel), "pw": (serial, parallel)}``."""
    loops = kernel_templates.loops_for(contact_loops, ("pp_loop", "pw_loop"),
                                       {"kernel": kernel})
    return {"pp": loops["pp_loop"], "pw": loops["pw_loop"]}


@nb.njit(cache=True)
def wall_geometry(offset, base, verts0, vert_wall, npl, prim_wall, velocity, verts,
                  plane_pt, ref, prim_vel, offset_at_build) -> float:
    """The walls' geometry now, in one pass: each wall's reference point (``base``, a
    plane's point or a mesh's centroid at creation, plus its ``offset``, m; the point of
    the first ``npl``, planes), its mesh vertices (``verts0`` plus the offset of their
    wall ``vert_wall``) and the velocity of each primitive (its wall's); returns how far
    (m) the walls have moved at most since the lists were built (``offset_at_build``)."""
    moved = 0.0
    for k in range(offset.shape[0]):
        d2 = 0.0
        for r in range(3):
            ref[k, r] = base[k, r] + offset[k, r]
            if k < npl:
                plane_pt[k, r] = ref[k, r]
            d = offset[k, r] - offset_at_build[k, r]
            d2 += d * d
        moved = max(moved, math.sqrt(d2))
    for v in range(verts0.shape[0]):
        for r in range(3):
            verts[v, r] = verts0[v, r] + offset[vert_wall[v], r]
    for q in range(prim_wall.shape[0]):
        for r in range(3):
            prim_vel[q, r] = velocity[prim_wall[q], r]
    return moved


@nb.njit(cache=True)
def _release_pairs(bonds, bi, bj, n, keys, excluded, active):
    """The listed pairs (sorted ``keys``, ``i * n + j`` with ``i < j``) the broken
    ``bonds`` joined, still ``excluded``: no longer excluded, merged into the sorted
    ``active`` list, which is returned anew; None where none was listed and excluded."""
    new = np.empty(bonds.shape[0], np.int64)
    m = 0
    for a in range(bonds.shape[0]):
        i, j = bi[bonds[a]], bj[bonds[a]]
        key = min(i, j) * n + max(i, j)
        lo, hi = 0, keys.shape[0]  # binary search: the first listed key >= key
        while lo < hi:
            mid = (lo + hi) // 2
            if keys[mid] < key:
                lo = mid + 1
            else:
                hi = mid
        pos = min(lo, keys.shape[0] - 1)
        if keys[pos] == key and excluded[pos]:
            excluded[pos] = False  # a pair twice among the bonds: released once
            b = m  # insertion sort: a handful a step
            while b > 0 and new[b - 1] > pos:
                new[b] = new[b - 1]
                b -= 1
            new[b] = pos
            m += 1
    if m == 0:
        return None
    out = np.empty(active.shape[0] + m, np.int64)
    a = b = k = 0
    while a < active.shape[0] or b < m:  # merge the two sorted lists
        if b == m or (a < active.shape[0] and active[a] < new[b]):
            out[k] = active[a]
            a += 1
        else:
            out[k] = new[b]
            b += 1
        k += 1
    return out


@nb.njit(cache=True)
def _wall_totals(wk, prim_wall, out, row0, cpoint, overlap, ref, force, torque, maxov, count):
    """Each wall's total force (N), moment about its reference point (N m), largest
    overlap (m) and contact count, from its touching candidates."""
    force[:] = 0.0
    torque[:] = 0.0
    maxov[:] = 0.0
    count[:] = 0
    for b in range(wk.shape[0]):
        if overlap[b] <= 0.0:
            continue
        w = prim_wall[wk[b]]
        fx = -out[row0 + b, 0]
        fy = -out[row0 + b, 1]
        fz = -out[row0 + b, 2]
        rx = cpoint[b, 0] - ref[w, 0]
        ry = cpoint[b, 1] - ref[w, 1]
        rz = cpoint[b, 2] - ref[w, 2]
        force[w, 0] += fx
        force[w, 1] += fy
        force[w, 2] += fz
        torque[w, 0] += ry * fz - rz * fy
        torque[w, 1] += rz * fx - rx * fz
        torque[w, 2] += rx * fy - ry * fx
        if overlap[b] > maxov[w]:
            maxov[w] = overlap[b]
        count[w] += 1


@nb.njit(cache=True)
def _scatter_touching(active, ci, cj, overlap, wp, woverlap, out, row0, force, torque):
    """Add the loads of touching contacts only (serial, so race-free): the cheaper
    gather when few of the listed pairs touch, as in a bonded specimen whose list is
    mostly bonded neighbours."""
    for a in range(active.shape[0]):
        b = active[a]
        if overlap[b] > 0.0:
            i = ci[b]
            j = cj[b]
            for k in range(3):
                force[i, k] += out[b, k]
                torque[i, k] += out[b, 3 + k]
                force[j, k] += out[b, 6 + k]
                torque[j, k] += out[b, 9 + k]
    for b in range(wp.shape[0]):
        if woverlap[b] > 0.0:
            p = wp[b]
            for k in range(3):
                force[p, k] += out[row0 + b, k]
                torque[p, k] += out[row0 + b, 3 + k]


def _csr_rows(ends: np.ndarray, codes: np.ndarray, n: int):
    order = np.argsort(ends, kind="stable")
    ptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(ends, minlength=n), out=ptr[1:])
    return ptr, codes[order]


def _remap(old_keys, old_hist, new_keys, new_hist) -> None:
    """Copy history rows (or values) of contacts present in both sorted key lists."""
    if old_keys.size == 0 or new_keys.size == 0 or new_hist.size == 0:
        return
    pos = np.searchsorted(old_keys, new_keys)
    pos = np.minimum(pos, old_keys.size - 1)
    hit = old_keys[pos] == new_keys
    new_hist[hit] = old_hist[pos[hit]]


def _lookup(table_keys, table_vals, keys) -> np.ndarray:
    """``table_vals`` at each of ``keys`` found in the sorted ``table_keys``, else 0."""
    out = np.zeros(keys.size)
    if table_keys.size == 0 or keys.size == 0:
        return out
    pos = np.minimum(np.searchsorted(table_keys, keys), table_keys.size - 1)
    hit = table_keys[pos] == keys
    out[hit] = table_vals[pos[hit]]
    return out


class ContactEngine:
    """State of one non-bonded law inside a simulation (kept across pipeline rebuilds)."""

    def __init__(self, law):
        self.law = law
        self.detector = make_detector(law.detector, law.skin)
        nh = int(law.n_history)
        self.nh = nh
        self.ci = np.zeros(0, np.int64)
        self.cj = np.zeros(0, np.int64)
        self.hist = np.zeros((0, nh))
        self.keys = np.zeros(0, np.int64)
        self.excluded = np.zeros(0, bool)
        self.active = np.zeros(0, np.int64)  # listed pairs not joined by an intact bond
        self.ov0 = np.zeros(0)  # reference overlap of each listed pair (m)
        self.ref_keys = np.zeros(0, np.int64)
        self.ref_overlap = np.zeros(0)
        self.wp = np.zeros(0, np.int64)
        self.wk = np.zeros(0, np.int64)
        self.whist = np.zeros((0, nh))
        self.wkeys = np.zeros(0, np.int64)
        self.overlap = np.zeros(0)
        self.woverlap = np.zeros(0)
        self.wcpoint = np.zeros((0, 3))
        self.out = np.zeros((0, 12))
        self.n_rebuilds = 0
        self._travel = math.inf  # bound of the displacement since the last build (m)
        self._travel_step = -1
        self._epoch = -1
        self._exclusion_dirty = True
        self._walls_version = -1
        self._n = -1

    # ------------------------------------------------------------------ setup
    def setup(self, sim) -> None:
        st = sim.state
        law = self.law
        self.params = np.ascontiguousarray(law.parameter_table(), dtype=float)
        self.nmat = int(law.n_materials)
        if self.params.ndim != 2 or self.params.shape[0] != self.nmat ** 2:
            raise ValueError(f"{type(law).__name__}.parameter_table() must have n_materials^2 "
                             f"= {self.nmat ** 2} rows; got shape {self.params.shape}")
        law.check_materials(st.material, "particle material")
        self.loops = loops_for(law.kernel())
        self.bond_laws = [b for b in sim.bond_laws if not b.overlays_contact]
        ri = np.asarray(getattr(sim, "overlap_ref_i", np.zeros(0, np.int64)), np.int64)
        rj = np.asarray(getattr(sim, "overlap_ref_j", np.zeros(0, np.int64)), np.int64)
        rv = np.asarray(getattr(sim, "overlap_ref", np.zeros(0)), float)
        rk = np.minimum(ri, rj) * st.n + np.maximum(ri, rj)
        order = np.argsort(rk, kind="stable")
        self.ref_keys, self.ref_overlap = rk[order], rv[order]
        if self._n != st.n:
            self._n = st.n
            self.keys = np.zeros(0, np.int64)
            self.wkeys = np.zeros(0, np.int64)
        self._setup_walls()
        self._exclusion_dirty = True
        self._force_rebuild = True

    def _setup_walls(self) -> None:
        walls = self.law.walls
        for w in walls:
            self.law.check_materials(np.array([w.material]), f"material of wall {w.name!r}")
        self.planes = [w for w in walls if isinstance(w, PlaneWall)]
        self.meshes = [w for w in walls if isinstance(w, MeshWall)]
        self.wall_list = self.planes + self.meshes
        npl = len(self.planes)
        self.npl = npl
        self.plane_n = np.array([w.normal for w in self.planes], float).reshape(npl, 3)
        self.plane_pt = np.zeros((npl, 3))
        vs, fs, off = [], [], 0
        prim_wall = list(range(npl))
        prim_mat = [w.material for w in self.planes]
        self.mesh_vslices = []
        for m, w in enumerate(self.meshes):
            vs.append(w.vertices0)
            fs.append(w.faces + off)
            self.mesh_vslices.append(slice(off, off + len(w.vertices0)))
            off += len(w.vertices0)
            prim_wall += [npl + m] * w.n_faces
            prim_mat += [w.material] * w.n_faces
        self.verts = np.concatenate(vs) if vs else np.zeros((0, 3))
        self.faces = np.concatenate(fs).astype(np.int64) if fs else np.zeros((0, 3), np.int64)
        if self.faces.shape[0]:
            topo = mesh_topology(self.faces, self.verts.shape[0])
        else:
            e = np.zeros(1, np.int64)
            topo = (np.zeros((0, 3), np.int64), e, e[:0], e, e[:0])
        (self.face_edges, self.edge_ptr, self.edge_tris, self.vert_ptr,
         self.vert_tris) = topo
        self.prim_wall = np.array(prim_wall, np.int64)
        self.prim_mat = np.array(prim_mat, np.int64)
        self.nprim = self.prim_wall.size
        self.prim_vel = np.zeros((self.nprim, 3))
        nw = len(self.wall_list)
        self.wall_ref = np.zeros((nw, 3))
        self.wall_F = np.zeros((nw, 3))
        self.wall_M = np.zeros((nw, 3))
        self.wall_maxov = np.zeros(nw)
        self.wall_count = np.zeros(nw, np.int64)
        self._offset_at_build = np.zeros((nw, 3))
        self.verts0 = self.verts.copy()
        self.vert_wall = np.zeros(self.verts.shape[0], np.int64)
        for m, sl in enumerate(self.mesh_vslices):
            self.vert_wall[sl] = npl + m
        self.wall_base = np.array([w.point0 for w in self.planes]
                                  + [w.centroid0 for w in self.meshes], float).reshape(nw, 3)
        self.wall_offset = np.zeros((nw, 3))
        self.wall_velocity = np.zeros((nw, 3))
        self._walls_version = self.law._walls_version
        self._sync_walls(0.0)

    def _sync_walls(self, time: float) -> float:
        """The walls' positions and velocities at ``time`` (s) into the engine's arrays;
        returns how far (m) they have moved at most since the lists were built."""
        for k, w in enumerate(self.wall_list):
            self.wall_offset[k] = w.offset
            v = w.velocity_at(time)
            self.wall_velocity[k] = v
            w._v_now = v
        return wall_geometry(self.wall_offset, self.wall_base, self.verts0, self.vert_wall,
                             self.npl, self.prim_wall, self.wall_velocity, self.verts,
                             self.plane_pt, self.wall_ref, self.prim_vel,
                             self._offset_at_build)

    # ------------------------------------------------------------------ lists
    def _rebuild(self, st) -> None:
        det = self.detector
        det.update(st.pos, st.radius, force=True)
        skin = det.skin
        n = st.n
        pairs = det.pairs
        ci = np.ascontiguousarray(pairs[:, 0])
        cj = np.ascontiguousarray(pairs[:, 1])
        keys = ci * n + cj
        hist = np.zeros((ci.size, self.nh))
        _remap(self.keys, self.hist, keys, hist)
        # the pair loop zeroes a pair's loads and history only when it stops touching, so
        # a listed pair with zero overlap must have zero history: the overlaps move along
        overlap = np.zeros(ci.size)
        _remap(self.keys, self.overlap, keys, overlap)
        self.ci, self.cj, self.keys, self.hist = ci, cj, keys, hist
        self.ov0 = _lookup(self.ref_keys, self.ref_overlap, keys)
        # walls
        pp_, pk_ = plane_candidates(st.pos, st.radius, skin, self.plane_pt, self.plane_n)
        tp, tt = triangle_candidates(st.pos, st.radius, skin, self.verts, self.faces,
                                     parallel=self.faces.shape[0] * n > 10**7)
        wp = np.concatenate([pp_, tp]).astype(np.int64)
        wk = np.concatenate([pk_, tt + self.npl]).astype(np.int64)
        wkeys = wp * max(self.nprim, 1) + wk
        order = np.argsort(wkeys, kind="stable")
        wp, wk, wkeys = wp[order], wk[order], wkeys[order]
        whist = np.zeros((wp.size, self.nh))
        _remap(self.wkeys, self.whist, wkeys, whist)
        self.wp, self.wk, self.wkeys, self.whist = wp, wk, wkeys, whist
        m, mw = ci.size, wp.size
        self.out = np.zeros((m + mw, 12))
        self.overlap = overlap
        self.woverlap = np.zeros(mw)
        self.wcpoint = np.zeros((mw, 3))
        ends = np.concatenate([ci, cj, wp])
        rows = np.arange(m, dtype=np.int64)
        codes = np.concatenate([2 * rows, 2 * rows + 1, 2 * (m + np.arange(mw, dtype=np.int64))])
        self.ptr, self.ent = _csr_rows(ends, codes, n)
        self._offset_at_build = np.array([w.offset for w in self.wall_list]).reshape(-1, 3)
        self._exclusion_dirty = True
        self.n_rebuilds += 1

    def _needs_rebuild(self, sim, wall_moved: float) -> bool:
        """True when some particle may have moved more than ``skin / 2 - wall_moved``
        since the last build. Each step adds the integrator's top speed times ``dt`` to an
        upper bound of the displacement; the particles are measured only when that bound
        passes the limit (the bound then restarts from the measured value), or when code
        outside the time step ran (the start of a run, an operation) and may have moved
        them."""
        half = 0.5 * self.detector.skin - wall_moved
        if half <= 0.0:
            return True
        if self._epoch != sim.state_epoch:
            self._epoch = sim.state_epoch
            self._travel = math.inf
        elif sim.step_count > self._travel_step:
            self._travel += sim.max_speed * sim.dt
        self._travel_step = sim.step_count
        if self._travel <= half:
            return False
        self._travel = self.detector.displacement(sim.state.pos)
        return not self._travel <= half

    def _update_exclusion(self, n: int) -> None:
        """Exclude every listed pair an intact bond joins; the contact loop runs over the
        others (``active``) only, and excluded pairs keep zero loads and history."""
        ex = np.zeros(self.ci.size, bool)
        if self.bond_laws and ex.size:
            bk = [np.minimum(b.i, b.j)[b.intact] * n + np.maximum(b.i, b.j)[b.intact]
                  for b in self.bond_laws]
            bk = np.unique(np.concatenate(bk))
            if bk.size:
                pos = np.minimum(np.searchsorted(bk, self.keys), bk.size - 1)
                ex = bk[pos] == self.keys
        self.excluded = ex
        self.active = np.flatnonzero(~ex)
        m = self.ci.size
        self.out[:m][ex] = 0.0
        self.hist[ex] = 0.0
        self.overlap[ex] = 0.0
        self._exclusion_dirty = False

    def bonds_broken(self, law=None, bonds: np.ndarray | None = None, n: int = 0) -> None:
        """Bonds broke this step: the pairs they joined may now touch through the law.

        Given the law and the indices of its ``bonds`` that broke (``n`` particles), only
        those pairs are released (a binary search each); otherwise the exclusion is
        rebuilt from every intact bond before the next contact step."""
        single = len(self.bond_laws) == 1 and law is self.bond_laws[0]
        if bonds is None or self._exclusion_dirty or not single or self.keys.size == 0:
            if law is None or any(b is law for b in self.bond_laws):
                self._exclusion_dirty = True
            return
        active = _release_pairs(np.ascontiguousarray(bonds, dtype=np.int64), law.i, law.j, n,
                                self.keys, self.excluded, self.active)
        if active is not None:
            self.active = active

    # ------------------------------------------------------------------ step
    def step(self, sim) -> None:
        st = sim.state
        if self._walls_version != self.law._walls_version:
            self._setup_walls()
            self._force_rebuild = True
        time = sim.time
        wall_moved = self._sync_walls(time) if self.wall_list else 0.0
        if self._force_rebuild or self._needs_rebuild(sim, wall_moved):
            self._force_rebuild = False
            self._rebuild(st)
            self._travel = 0.0
            self._travel_step = sim.step_count
        if self._exclusion_dirty:
            self._update_exclusion(st.n)
        dt = sim.dt
        m = self.ci.size
        par = self.active.size >= PARALLEL_CONTACTS
        pp = self.loops["pp"][1 if par else 0]
        touching = pp(*self.pair_loop_args(st, dt, self.active))
        if self.wp.size:
            pw = self.loops["pw"][1 if self.wp.size >= PARALLEL_WALL_CONTACTS else 0]
            touching += pw(*self.wall_loop_args(st, dt, self.wp, self.wk))
        if 4 * touching < self.ent.size:  # few touch: add those alone
            _scatter_touching(self.active, self.ci, self.cj, self.overlap, self.wp,
                              self.woverlap, self.out, m, st.force, st.torque)
        else:
            gather(self.ptr, self.ent, self.out, st.force, st.torque,
                   st.n >= PARALLEL_PARTICLES)
        if self.wall_list:
            _wall_totals(self.wk, self.prim_wall, self.out, m, self.wcpoint, self.woverlap,
                         self.wall_ref, self.wall_F, self.wall_M, self.wall_maxov,
                         self.wall_count)
            # each wall's rows of arrays made afresh this step (what a wall held before
            # stays as it was); the walls move with the particles
            force, torque = self.wall_F.copy(), self.wall_M.copy()
            offset = self.wall_offset + self.wall_velocity * dt
            maxov, count = self.wall_maxov.tolist(), self.wall_count.tolist()
            for k, w in enumerate(self.wall_list):
                w.force, w.torque = force[k], torque[k]
                w.max_overlap, w.n_contacts = maxov[k], count[k]
                w._record(sim.step_count, time)
                w.offset = offset[k]

    def compile_pair_loops(self, sim, only: tuple[tuple[int, ...], tuple[int, ...]] = (
            (0, 1), (0, 1))) -> None:
        """Compile (or load from numba's cache) the variants ``only`` (serial 0, parallel
        1; default both) of the particle and of the wall contact loop for this engine's
        arrays, by a call over no contacts: a run whose contacts cross
        :data:`~dem.parallel.PARALLEL_CONTACTS` or
        :data:`~dem.parallel.PARALLEL_WALL_CONTACTS` uses both (what a warm-up of the
        kernels calls). The lists need not be built yet."""
        sim.pipeline  # noqa: B018 - the stages set up: the law's loops and the walls
        st = sim.state
        none = np.zeros(0, np.int64)
        for k in only[0]:
            self.loops["pp"][k](*self.pair_loop_args(st, sim.dt, none))
        for k in only[1]:
            self.loops["pw"][k](*self.wall_loop_args(st, sim.dt, none, none))

    def pair_loop_args(self, st, dt: float, active: np.ndarray) -> tuple:
        """The particle-pair loop's arguments, over the listed pairs ``active``."""
        return (active, self.ci, self.cj, self.ov0, st.pos, st.vel, st.omega, st.radius,
                st.mass, st.material, self.nmat, self.params, self.hist, dt, self.out,
                self.overlap)

    def wall_loop_args(self, st, dt: float, wp: np.ndarray, wk: np.ndarray) -> tuple:
        """The wall loop's arguments, over the candidates ``wp`` (particles), ``wk``
        (primitives)."""
        return (wp, wk, self.npl, self.plane_pt, self.plane_n, self.verts, self.faces,
                self.face_edges, self.edge_ptr, self.edge_tris, self.vert_ptr,
                self.vert_tris, self.prim_vel, self.prim_mat, st.pos, st.vel, st.omega,
                st.radius, st.mass, st.material, self.nmat, self.params, self.whist, dt,
                self.out, self.ci.size, self.wcpoint, self.woverlap)

    # ------------------------------------------------------------------ queries
    def active_pairs(self):
        """Touching particle pairs now: ``(i, j, overlap, force on i)``."""
        a = self.overlap > 0
        return self.ci[a], self.cj[a], self.overlap[a], self.out[:self.ci.size][a, 0:3]

    def active_wall_contacts(self):
        """Touching particle-wall pairs: ``(particle, wall index, overlap, force on particle)``."""
        a = self.woverlap > 0
        m = self.ci.size
        return (self.wp[a], self.prim_wall[self.wk[a]], self.woverlap[a],
                self.out[m:][a, 0:3])
