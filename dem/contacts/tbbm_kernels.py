"""The TBBM's compiled loops (spec sections 1-4): the co-rotational SIMD fast pass and its
general path, the partitioned direct accumulation, the incremental formulation and the
stiffness assembly. The physics and the law object live in :mod:`dem.contacts.timoshenko`;
the bond geometry in :mod:`dem.contacts.bond_geometry`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..gather import gather_serial
from ..integrator import leapfrog_serial
from ..jit import serial_and_parallel
from ..loads import add_gravity
from ..quaternion import (
    norm,
    qconj,
    qexp,
    qfrom_two_vectors,
    qmul,
    qnormalize,
    qrotate,
    qrotate_inv,
    scale,
)
from .bond_geometry import (
    E1,
    SERIES_T2,
    align_to_chord,
    corot_frame,
    end_frames,
    qlog_general,
    qlog_series,
    qsqrt,
)


# --------------------------------------------------------------------------- kernels
@nb.njit(cache=True, inline="always")
def bond_stresses(nax, vy, vz, tor, may, maz, mby, mbz, A, I, J, rb, tau_factor):
    """Largest tensile and compressive normal stress over both end sections and the shear
    stress (Pa) of a bond under axial force ``nax``, shears ``vy``, ``vz``, torque ``tor``
    and end moments (N, N m). The one definition shared by the failure test and the
    co-rotational fast path, so both decide alike to the last bit."""
    iA = 1.0 / A
    rI = rb / I
    sN = nax * iA
    sMa = rI * math.sqrt(may * may + maz * maz)
    sMb = rI * math.sqrt(mby * mby + mbz * mbz)
    s_t = max(sN + sMa, sN + sMb)
    s_c = -min(sN - sMa, sN - sMb)
    tau = tau_factor * math.sqrt(vy * vy + vz * vz) * iA + abs(tor) * (rb / J)
    return s_t, s_c, tau


@nb.njit(cache=True, inline="always")
def worst_mode(s_t, s_c, tau, sc, st, ss):
    """0 if the stresses (Pa) are within the strengths, else 1 compression, 2 tension, 3
    shear: the largest ratio wins."""
    mode = 0
    worst = 0.0
    if s_c > sc:
        mode, worst = 1, s_c / sc
    if s_t > st and s_t / st > worst:
        mode, worst = 2, s_t / st
    if tau > ss and tau / ss > worst:
        mode = 3
    return mode


@nb.njit(cache=True, inline="always")
def failure_mode(f, A, I, J, rb, tau_factor, sc, st, ss):
    """0 if the bond holds, else 1 compression, 2 tension, 3 shear (largest ratio wins)."""
    s_t, s_c, tau = bond_stresses(f[6], f[1], f[2], f[3], f[4], f[5], f[10], f[11], A, I, J,
                                   rb, tau_factor)
    return worst_mode(s_t, s_c, tau, sc, st, ss)


@nb.njit(cache=True, inline="always")
def write_out(out, b, q, f):
    """Restoring forces on both particles: ``-F`` turned into the global frame."""
    fa = qrotate(q, (f[0], f[1], f[2]))
    ma = qrotate(q, (f[3], f[4], f[5]))
    fb = qrotate(q, (f[6], f[7], f[8]))
    mb = qrotate(q, (f[9], f[10], f[11]))
    for k in range(3):
        out[b, k] = -fa[k]
        out[b, 3 + k] = -ma[k]
        out[b, 6 + k] = -fb[k]
        out[b, 9 + k] = -mb[k]


@nb.njit(cache=True, inline="always")
def break_bond(b, mode, intact, modes, break_step, step, out, floc):
    intact[b] = False
    modes[b] = mode
    break_step[b] = step
    for k in range(12):
        out[b, k] = 0.0
        floc[b, k] = 0.0
    return 1


# Fast helpers of the co-rotational kernel. Each is branch-free (selects only) so that the
# bond loop vectorises; the rare cases they do not cover (an antiparallel frame map, a
# relative rotation above 0.089 rad, a bond near failure) are flagged and redone by the
# general scalar path, which uses the very same arithmetic where both apply.


@nb.njit(cache=True, inline="always")
def corot_forces(b, rr, ta, tb, l, L0, k, geom, strength, tau_factor, bowing, general):
    """Local end loads of bond ``b`` in the frame ``rr``: ``(ok, f)`` where ``f`` holds the
    eight independent components ``(N, V_y, V_z, T, M_ay, M_az, M_by, M_bz)`` (N, N m) and
    ``ok`` says the fast path was exact (small relative rotations, no strength reached);
    with ``general`` any rotation is handled and ``ok`` only reports the strengths."""
    rrc = qconj(rr)
    if general:
        tha = qlog_general(qmul(rrc, ta))
        thb = qlog_general(qmul(rrc, tb))
    else:
        tha, t2a = qlog_series(qmul(rrc, ta))
        thb, t2b = qlog_series(qmul(rrc, tb))
    return corot_loads(b, tha, thb, l, L0, k, geom, strength, tau_factor, bowing)


@nb.njit(cache=True, inline="always")
def corot_loads(b, tha, thb, l, L0, k, geom, strength, tau_factor, bowing):
    """Second half of :func:`corot_forces`: loads from the end rotations ``tha``, ``thb``
    (rad) in the bond frame and the chord length ``l`` (m)."""
    return beam_loads(tha, thb, l, L0[b], k[b, 0], k[b, 1], k[b, 4], k[b, 5], geom[b, 0],
                  geom[b, 1], geom[b, 2], geom[b, 3], strength[b, 0], strength[b, 1],
                  strength[b, 2], tau_factor, bowing)


@nb.njit(cache=True, inline="always")
def beam_loads(tha, thb, l, l0, kax, kto, k3, k4, A, I, J, rb, sc, st, ss, tau_factor, bowing):
    """``(ok, f)``: the eight load components of :func:`corot_forces` of one bond from its
    rest length ``l0`` (m), stiffness scalars, section (``A``, ``I``, ``J``, ``rb``) and
    strengths (Pa); ``ok`` is False where a strength is reached."""
    ext = l - l0
    if bowing:  # arc length of the cubic deflected shape minus the chord
        ext += l0 / 30.0 * (2.0 * tha[1] * tha[1] - tha[1] * thb[1] + 2.0 * thb[1] * thb[1]
                            + 2.0 * tha[2] * tha[2] - tha[2] * thb[2] + 2.0 * thb[2] * thb[2])
    nax = kax * ext
    tor = kto * (tha[0] - thb[0])
    may = k3 * tha[1] + k4 * thb[1]
    mby = k4 * tha[1] + k3 * thb[1]
    maz = k3 * tha[2] + k4 * thb[2]
    mbz = k4 * tha[2] + k3 * thb[2]
    if bowing:  # N d(ext)/d(theta): the axial force acting on the bowed shape
        g = nax * l0 / 30.0
        may += g * (4.0 * tha[1] - thb[1])
        mby += g * (4.0 * thb[1] - tha[1])
        maz += g * (4.0 * tha[2] - thb[2])
        mbz += g * (4.0 * thb[2] - tha[2])
    il = 1.0 / l
    vy = (maz + mbz) * il
    vz = -(may + mby) * il
    # strengths: the stresses of failure_mode; any exceeded goes to the general path
    s_t, s_c, tau = bond_stresses(nax, vy, vz, tor, may, maz, mby, mbz, A, I, J, rb,
                                   tau_factor)
    ok = (s_t <= st) & (s_c <= sc) & (tau <= ss)
    return ok, (nax, vy, vz, tor, may, maz, mby, mbz)


@nb.njit(cache=True, inline="always")
def local_loads(f):
    """The twelve local end loads ``(F_a, M_a, F_b, M_b)`` of the eight components ``f``."""
    nax, vy, vz, tor, may, maz, mby, mbz = f
    return (-nax, vy, vz, tor, may, maz, nax, -vy, -vz, -tor, mby, mbz)


@nb.njit(cache=True, inline="always")
def global_loads(rr, f):
    """Global restoring loads on both ends (``-F`` turned by ``rr``) of the eight
    components ``f``. ``-F_b`` turned global is ``+(-F_a)`` turned global: rotation is
    linear and negation exact, so one rotation serves both ends."""
    nax, vy, vz, tor, may, maz, mby, mbz = f
    fa = qrotate(rr, (-nax, vy, vz))
    ma = qrotate(rr, (tor, may, maz))
    mb = qrotate(rr, (-tor, mby, mbz))
    return (-fa[0], -fa[1], -fa[2], -ma[0], -ma[1], -ma[2],
            fa[0], fa[1], fa[2], -mb[0], -mb[1], -mb[2])


@nb.njit(cache=True, inline="always")
def store_corot(b, live, rr, f, floc, out, keep_floc):
    """Write local forces ``floc[b]`` and global restoring loads ``out[b]`` (zeros when
    not ``live``)."""
    glb = global_loads(rr, f)
    for m in range(12):
        out[b, m] = glb[m] if live else 0.0
    if keep_floc:
        loc = local_loads(f)
        for m in range(12):
            floc[b, m] = loc[m] if live else 0.0


BLOCK = 32  # bonds per block of the fast pass
CHUNK = 32 * BLOCK  # bonds per parallel work item
ROWS = 31  # rows of the block scratch (see corot_fast_chunk)


# inlined into each caller, so the scratch stays the caller's own local array (as a
# non-inlined function taking it as an argument the whole step ran about three times
# slower: benchmarks/results.md)
@nb.njit(cache=True, error_model="numpy", inline="always")
def fast_block(t, live, b0, m, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea,
                qeb, bowing):
    """The fast pass over the ``m`` bonds ``live[b0:b0 + m]`` into the scratch ``t``
    (structure of arrays: row ``r`` holds one quantity of every bond of the block), in two
    loops: a gather of each bond's particle and bond data into the rows, and the
    arithmetic on those contiguous rows alone (which the compiler turns into SIMD
    instructions, several bonds per instruction). Leaves in column ``s``: the global end
    loads (rows 0-11), the eight local components (rows 12-19) and 1 where the fast pass
    was exact (row 20)."""
    for s in range(m):  # gather
        b = live[b0 + s]
        a = bi[b]
        c = bj[b]
        for r in range(4):
            t[r, s] = quat[a, r]
            t[4 + r, s] = quat[c, r]
            t[8 + r, s] = qea[b, r]
            t[12 + r, s] = qeb[b, r]
        for r in range(3):
            t[16 + r, s] = pos[c, r] - pos[a, r]
        t[19, s] = L0[b]
        t[20, s] = k[b, 0]
        t[21, s] = k[b, 1]
        t[22, s] = k[b, 4]
        t[23, s] = k[b, 5]
        for r in range(4):
            t[24 + r, s] = geom[b, r]
        for r in range(3):
            t[28 + r, s] = strength[b, r]
    for s in range(m):  # arithmetic on the rows: the same as the general path's
        ta, tb, qm = end_frames((t[0, s], t[1, s], t[2, s], t[3, s]),
                                 (t[4, s], t[5, s], t[6, s], t[7, s]),
                                 (t[8, s], t[9, s], t[10, s], t[11, s]),
                                 (t[12, s], t[13, s], t[14, s], t[15, s]))
        ok, rr, l = align_to_chord(qm, (t[16, s], t[17, s], t[18, s]), False)
        rrc = qconj(rr)
        tha, t2a = qlog_series(qmul(rrc, ta))
        thb, t2b = qlog_series(qmul(rrc, tb))
        held, f = beam_loads(tha, thb, l, t[19, s], t[20, s], t[21, s], t[22, s], t[23, s],
                         t[24, s], t[25, s], t[26, s], t[27, s], t[28, s], t[29, s],
                         t[30, s], tau_factor, bowing)
        exact = ok & held & (max(t2a, t2b) < SERIES_T2)
        glb = global_loads(rr, f)
        for r in range(12):
            t[r, s] = glb[r]
        for r in range(8):
            t[12 + r, s] = f[r]
        t[20, s] = 1.0 if exact else 0.0


@nb.njit(cache=True, inline="always")
def store_floc(floc, b, t, s, held):
    """Local end loads of the eight components in rows 12-19 of column ``s`` into
    ``floc[b]`` (zeros unless ``held``)."""
    loc = local_loads((t[12, s], t[13, s], t[14, s], t[15, s], t[16, s], t[17, s],
                        t[18, s], t[19, s]))
    for r in range(12):
        floc[b, r] = loc[r] if held else 0.0


@nb.njit(cache=True, error_model="numpy")
def corot_fast_chunk(ch, nlive, live, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                      qea, qeb, bowing, intact, floc, out, flag, keep_floc):
    """Fast pass over work item ``ch`` (``CHUNK`` bonds of the list ``live``), block by
    block (:func:`fast_block`), then the store of the end loads: a transpose of the rows
    into the bonds' rows of ``out``. A separate compiled function, so the parallel
    driver's loop body stays opaque to numba's parfor array analysis (which fails on the
    inlined tuple code).

    The intact bonds the fast pass cannot take (see :func:`corotational_impl`) are
    listed in ``flag[ch * CHUNK:]``; returns how many."""
    t = np.empty((ROWS, BLOCK))
    nflag = 0
    for b0 in range(ch * CHUNK, min(nlive, (ch + 1) * CHUNK), BLOCK):
        m = min(BLOCK, nlive - b0)
        fast_block(t, live, b0, m, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                    qea, qeb, bowing)
        for s in range(m):
            b = live[b0 + s]
            exact = t[20, s] > 0.0
            held = intact[b] & exact
            if intact[b] and not exact:
                flag[ch * CHUNK + nflag] = b
                nflag += 1
            for r in range(12):
                out[b, r] = t[r, s] if held else 0.0
            if keep_floc:
                store_floc(floc, b, t, s, held)
    return nflag


@nb.njit(cache=True, inline="always")
def add_end(p, f0, f1, f2, m0, m1, m2, q0, q1, force, torque, dpid, dbuf, slot):
    """Add the end load ``(f0, f1, f2)`` (N), ``(m0, m1, m2)`` (N m) to particle ``p`` if
    it is one of the part's own (``q0 <= p < q1``), else defer it to ``dbuf[slot]``;
    returns the next free slot."""
    if q0 <= p < q1:
        force[p, 0] += f0
        force[p, 1] += f1
        force[p, 2] += f2
        torque[p, 0] += m0
        torque[p, 1] += m1
        torque[p, 2] += m2
        return slot
    dpid[slot] = p
    dbuf[slot, 0] = f0
    dbuf[slot, 1] = f1
    dbuf[slot, 2] = f2
    dbuf[slot, 3] = m0
    dbuf[slot, 4] = m1
    dbuf[slot, 5] = m2
    return slot + 1


@nb.njit(cache=True, error_model="numpy")
def corot_redo_add(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing,
                    intact, modes, break_step, step, floc, out, keep_floc, q0, q1, force,
                    torque, dpid, dbuf, slot):
    """General path for one flagged bond of a part (:func:`corot_part`); returns ``(1 if
    it broke, next free slot)``."""
    mode, rr, f = corot_general(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                                 qea, qeb, bowing)
    if mode:
        return break_bond(b, mode, intact, modes, break_step, step, out, floc), slot
    g = global_loads(rr, f)
    slot = add_end(bi[b], g[0], g[1], g[2], g[3], g[4], g[5], q0, q1, force, torque, dpid,
                    dbuf, slot)
    slot = add_end(bj[b], g[6], g[7], g[8], g[9], g[10], g[11], q0, q1, force, torque, dpid,
                    dbuf, slot)
    if keep_floc:
        loc = local_loads(f)
        for r in range(12):
            floc[b, r] = loc[r]
    return 0, slot


@nb.njit(cache=True, error_model="numpy")
def corot_part(p, pstart, pbound, live, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                qea, qeb, bowing, intact, modes, break_step, step, floc, out, flag, nflag,
                keep_floc, force, torque, dstart, ndef, dpid, dbuf):
    """Part ``p`` of :func:`corotational_add_impl`: its bonds ``live[pstart[p]:pstart[p +
    1]]``, block by block through the fast pass, then the general path for those it could
    not take; each end load is added straight onto the particle when the particle is the
    part's own (``pbound[p] <= i < pbound[p + 1]``) and deferred to ``dbuf`` otherwise.
    Lists the flagged bonds in ``flag[pstart[p]:]`` (``nflag[p]``) and the deferred ends in
    ``dpid``/``dbuf[dstart[p]:]`` (``ndef[p]``); returns how many bonds broke."""
    t = np.empty((ROWS, BLOCK))
    q0 = pbound[p]
    q1 = pbound[p + 1]
    s1 = pstart[p + 1]
    nf = pstart[p]
    slot = dstart[p]
    # end A's loads are summed in registers over a run of bonds with the same end A (a
    # bond list sorted by particle has runs of about five) and added once per run: fewer
    # read-modify-writes of one particle's row in a row
    cur = -1
    f0 = f1 = f2 = m0 = m1 = m2 = 0.0
    for b0 in range(pstart[p], s1, BLOCK):
        m = min(BLOCK, s1 - b0)
        fast_block(t, live, b0, m, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                    qea, qeb, bowing)
        for s in range(m):
            b = live[b0 + s]
            if not intact[b]:
                continue
            if t[20, s] <= 0.0:
                flag[nf] = b
                nf += 1
                continue
            a = bi[b]
            if a != cur:
                if cur >= 0:
                    slot = add_end(cur, f0, f1, f2, m0, m1, m2, q0, q1, force, torque, dpid,
                                    dbuf, slot)
                cur = a
                f0 = f1 = f2 = m0 = m1 = m2 = 0.0
            f0 += t[0, s]
            f1 += t[1, s]
            f2 += t[2, s]
            m0 += t[3, s]
            m1 += t[4, s]
            m2 += t[5, s]
            c = bj[b]  # (written out: through add_end this loop took 20-50 % longer)
            if q0 <= c < q1:
                for r in range(3):
                    force[c, r] += t[6 + r, s]
                    torque[c, r] += t[9 + r, s]
            else:
                dpid[slot] = c
                for r in range(6):
                    dbuf[slot, r] = t[6 + r, s]
                slot += 1
            if keep_floc:
                store_floc(floc, b, t, s, True)
    if cur >= 0:
        slot = add_end(cur, f0, f1, f2, m0, m1, m2, q0, q1, force, torque, dpid, dbuf, slot)
    nbroken = 0
    for a in range(pstart[p], nf):  # the general path, in the part's own thread
        nb_, slot = corot_redo_add(flag[a], bi, bj, pos, quat, L0, k, geom, strength,
                                    tau_factor, qea, qeb, bowing, intact, modes, break_step,
                                    step, floc, out, keep_floc, q0, q1, force, torque, dpid,
                                    dbuf, slot)
        nbroken += nb_
    nflag[p] = nf - pstart[p]
    ndef[p] = slot - dstart[p]
    return nbroken


def corotational_add_impl(pstart, pbound, live, bi, bj, pos, quat, L0, k, geom, strength,
                           tau_factor, qea, qeb, bowing, intact, modes, break_step, step, floc,
                           out, flag, nflag, keep_floc, force, torque, dstart, ndef, dpid,
                           dbuf):
    """The co-rotational bonds of ``live`` added straight onto ``force``/``torque``,
    without rows of end loads or a gather (see :meth:`TimoshenkoBond.accumulate`).

    The bonds are split into parts that own disjoint ranges of particles
    (:func:`bond_parts`); each part runs in one thread and adds the loads on its own
    particles in place, so no two threads write one particle. The ends on another part's
    particles (bonds across a part boundary, a few per cent) are kept in ``dbuf`` and
    added afterwards, part by part in a fixed order. Returns how many bonds broke."""
    nparts = pbound.shape[0] - 1
    nbroken = 0
    for p in nb.prange(nparts):
        # np.int64: the parallel loop's index is unsigned in numba's gufunc, which would
        # compile corot_part a second time, for a uint64 part (7 s: cold_start.py)
        nbroken += corot_part(np.int64(p), pstart, pbound, live, bi, bj, pos, quat, L0, k,
                               geom, strength, tau_factor, qea, qeb, bowing, intact, modes,
                               break_step, step, floc, out, flag, nflag, keep_floc, force,
                               torque, dstart, ndef, dpid, dbuf)
    for p in range(nparts):
        for s in range(dstart[p], dstart[p] + ndef[p]):
            q = dpid[s]
            for r in range(3):
                force[q, r] += dbuf[s, r]
                torque[q, r] += dbuf[s, 3 + r]
    return nbroken


# a plain call, not inlined: the general path runs for the few bonds the fast pass
# flags, and compiled once it serves every caller (inlined, it cost each caller about
# 4 s of compiling: benchmarks/cold_start.py)
@nb.njit(cache=True, error_model="numpy")
def corot_general_loads(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb,
                        bowing):
    """General path for bond ``b``: ``(ok, rr, f)``, False where a strength is reached,
    the bond frame and the eight load components."""
    _, rr, ta, tb, l = corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
    ok, f = corot_forces(b, rr, ta, tb, l, L0, k, geom, strength, tau_factor, bowing, True)
    return ok, rr, f


@nb.njit(cache=True, inline="always")
def corot_general(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing):
    """General path for bond ``b``: ``(mode, rr, f)``, the failure mode (0 if it holds),
    the bond frame and the eight load components."""
    ok, rr, f = corot_general_loads(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                                    qea, qeb, bowing)
    mode = 0
    if not ok:
        mode = failure_mode(local_loads(f), geom[b, 0], geom[b, 1], geom[b, 2], geom[b, 3],
                             tau_factor, strength[b, 0], strength[b, 1], strength[b, 2])
    return mode, rr, f


@nb.njit(cache=True, error_model="numpy")
def corot_redo(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing,
                intact, modes, break_step, step, floc, out, keep_floc):
    """General path for one flagged bond; returns 1 if it broke."""
    mode, rr, f = corot_general(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                                 qea, qeb, bowing)
    if mode:
        return break_bond(b, mode, intact, modes, break_step, step, out, floc)
    store_corot(b, True, rr, f, floc, out, keep_floc)
    return 0


def corotational_impl(bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb,
                       bowing, intact, modes, break_step, step, floc, out, flag, nflag,
                       keep_floc, live):
    """The bonds listed in ``live`` (sorted indices; every intact bond must be listed, a
    broken one may be): a fast pass over blocks of them, then the general path for the
    bonds it could not take (antiparallel frame map, relative rotation above 0.089 rad,
    strength reached), which it lists per work item ``ch`` in ``flag[ch * CHUNK:]``,
    ``nflag[ch]`` of them. Bonds not listed in ``live`` keep their rows of ``out`` (zero
    once broken). Returns how many bonds broke; :func:`broken_now` lists them.

    The fast pass works block by block through a small structure-of-arrays scratch, so
    that the arithmetic runs in SIMD lanes (see :func:`corot_fast_chunk`). Both passes
    share the arithmetic, so the results do not depend on which pass computed a bond.
    Without ``keep_floc`` the local forces are not stored (a broken bond's row is still
    zeroed).
    """
    nlive = live.shape[0]
    nchunk = (nlive + CHUNK - 1) // CHUNK
    for ch in nb.prange(nchunk):  # np.int64: one signature (see corotational_add_impl)
        nflag[ch] = corot_fast_chunk(np.int64(ch), nlive, live, bi, bj, pos, quat, L0, k,
                                      geom, strength, tau_factor, qea, qeb, bowing, intact,
                                      floc, out, flag, keep_floc)
    nbroken = 0
    for ch in nb.prange(nchunk):
        for a in range(ch * CHUNK, ch * CHUNK + nflag[ch]):
            nbroken += corot_redo(flag[a], bi, bj, pos, quat, L0, k, geom, strength,
                                   tau_factor, qea, qeb, bowing, intact, modes, break_step,
                                   step, floc, out, keep_floc)
    return nbroken


@nb.njit(cache=True)
def broken_now(flag, fstart, nflag, break_step, step, nbroken):
    """The ``nbroken`` bonds among the flagged ones of the last co-rotational pass that
    broke in ``step``: those of work item (or part) ``w`` are ``flag[fstart[w]:fstart[w] +
    nflag[w]]``."""
    idx = np.empty(nbroken, np.int64)
    m = 0
    for w in range(nflag.shape[0]):
        for a in range(fstart[w], fstart[w] + nflag[w]):
            if break_step[flag[a]] == step:
                idx[m] = flag[a]
                m += 1
    return idx[:m]


@nb.njit(cache=True, error_model="numpy", inline="always")
def incremental_bond(b, bi, bj, pos, omega, dt, L0, k, geom, strength, tau_factor, qf, fresh,
                     intact, modes, break_step, step, floc, out):
    """General path of the incremental kernel for one intact bond ``b`` (any case: a fresh
    bond, an antiparallel frame map, a chord rotation above 0.089 rad in a step, a strength
    reached): carry its frame, add this step's load increments, test its strengths; returns
    1 if it broke."""
    a = bi[b]
    c = bj[b]
    q = (qf[b, 0], qf[b, 1], qf[b, 2], qf[b, 3])
    chord = (pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2])
    l = norm(chord)
    xnew = scale(chord, 1.0 / l)
    f = floc[b]
    kax, kto, k1, k2, k3, k4 = k[b, 0], k[b, 1], k[b, 2], k[b, 3], k[b, 4], k[b, 5]
    # carry the frame: smallest rotation old axis -> new axis, then the mean axial spin
    qal = qfrom_two_vectors(qrotate(q, E1), xnew)
    qn = qmul(qal, q)
    if fresh[b]:
        fresh[b] = False
    else:
        wa = (omega[a, 0] * dt, omega[a, 1] * dt, omega[a, 2] * dt)
        wb = (omega[c, 0] * dt, omega[c, 1] * dt, omega[c, 2] * dt)
        spin = 0.5 * ((wa[0] + wb[0]) * xnew[0] + (wa[1] + wb[1]) * xnew[1]
                      + (wa[2] + wb[2]) * xnew[2])
        if spin != 0.0:
            qn = qmul(qexp(scale(xnew, spin)), qn)
        # increments are expressed in the mid-step frame (second-order objective)
        qmid = qnormalize(qmul(qsqrt(qmul(qn, qconj(q))), q))
        ta = qrotate_inv(qmid, wa)
        tb = qrotate_inv(qmid, wb)
        # the relative transverse displacement is the exact chord rotation psi times L0,
        # so a rigid rotation bends nothing, whatever the step or the stretch
        psi = qrotate_inv(qmid, qlog_general(qal))
        dy = -L0[b] * psi[2]  # d_ay - d_by
        dz = L0[b] * psi[1]  # d_az - d_bz
        f[1] += k1 * dy + k2 * (ta[2] + tb[2])
        f[5] += k2 * dy + k3 * ta[2] + k4 * tb[2]
        f[11] += k2 * dy + k4 * ta[2] + k3 * tb[2]
        f[2] += k1 * dz - k2 * (ta[1] + tb[1])
        f[4] += -k2 * dz + k3 * ta[1] + k4 * tb[1]
        f[10] += -k2 * dz + k4 * ta[1] + k3 * tb[1]
        f[3] += kto * (ta[0] - tb[0])
    f[6] = kax * (l - L0[b])
    f[0] = -f[6]
    f[7] = -f[1]
    f[8] = -f[2]
    f[9] = -f[3]
    q = qnormalize(qn)
    for m in range(4):
        qf[b, m] = q[m]
    mode = failure_mode(f, geom[b, 0], geom[b, 1], geom[b, 2], geom[b, 3], tau_factor,
                         strength[b, 0], strength[b, 1], strength[b, 2])
    if mode:
        return break_bond(b, mode, intact, modes, break_step, step, out, floc)
    write_out(out, b, q, f)
    return 0


ROWS_I = 76  # rows of the incremental block scratch (see incremental_block)


@nb.njit(cache=True, error_model="numpy", inline="always")
def incremental_block(t, live, b0, m, bi, bj, pos, omega, dt, L0, k, geom, strength,
                      tau_factor, qf, floc):
    """The incremental fast pass over the ``m`` bonds ``live[b0:b0 + m]`` into the scratch
    ``t`` (structure of arrays, one bond per column, as :func:`fast_block`): a gather of
    each bond's data into rows 0-33, the frame carry up to the axial spin (rows 34-48, a
    loop the compiler turns into SIMD instructions), the sine and cosine of the spin's
    half-angle (rows 49-50, scalar library calls), then the mid-step frame, the
    increments, the new frame and the strength test (a second SIMD loop). Each bond's
    operations are those of :func:`incremental_bond` in the same order, so both passes give
    the same bits. Leaves in column ``s``: the global restoring loads (rows 51-62), the
    local components ``(F_bx, F_ay, F_az, M_ax, M_ay, M_az, M_by, M_bz)`` (rows 63-70),
    the new frame (rows 71-74) and 1 where the fast pass was exact (row 75; a fresh
    bond's column is not, the caller checks ``fresh``)."""
    for s in range(m):  # gather
        b = live[b0 + s]
        a = bi[b]
        c = bj[b]
        for r in range(4):
            t[r, s] = qf[b, r]
        for r in range(3):
            t[4 + r, s] = pos[c, r] - pos[a, r]
            t[7 + r, s] = omega[a, r] * dt
            t[10 + r, s] = omega[c, r] * dt
        t[13, s] = L0[b]
        for r in range(6):
            t[14 + r, s] = k[b, r]
        for r in range(5):
            t[20 + r, s] = floc[b, 1 + r]
        t[25, s] = floc[b, 10]
        t[26, s] = floc[b, 11]
        for r in range(4):
            t[27 + r, s] = geom[b, r]
        for r in range(3):
            t[31 + r, s] = strength[b, r]
    for s in range(m):  # the frame carried onto the new chord, the axial spin
        q = (t[0, s], t[1, s], t[2, s], t[3, s])
        chord = (t[4, s], t[5, s], t[6, s])
        l = norm(chord)
        xnew = scale(chord, 1.0 / l)
        e = qrotate(q, E1)
        # qfrom_two_vectors without its antiparallel case (flagged)
        d = e[0] * xnew[0] + e[1] * xnew[1] + e[2] * xnew[2]
        qal = qnormalize((1.0 + d, e[1] * xnew[2] - e[2] * xnew[1],
                          e[2] * xnew[0] - e[0] * xnew[2], e[0] * xnew[1] - e[1] * xnew[0]))
        qn = qmul(qal, q)
        wa0, wa1, wa2 = t[7, s], t[8, s], t[9, s]
        wb0, wb1, wb2 = t[10, s], t[11, s], t[12, s]
        spin = 0.5 * ((wa0 + wb0) * xnew[0] + (wa1 + wb1) * xnew[1] + (wa2 + wb2) * xnew[2])
        rv = scale(xnew, spin)
        t[34, s] = l
        for r in range(4):
            t[35 + r, s] = qal[r]
            t[39 + r, s] = qn[r]
        t[43, s] = spin
        for r in range(3):
            t[44 + r, s] = rv[r]
        t[47, s] = math.sqrt(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2])
        t[48, s] = 1.0 if d >= -1.0 + 1e-14 else 0.0
    for s in range(m):  # qexp's library calls (no SIMD versions of the same bits)
        th = t[47, s]
        t[49, s] = math.cos(0.5 * th)
        t[50, s] = math.sin(0.5 * th)
    for s in range(m):  # the spin, the mid-step frame, the increments, the strengths
        q = (t[0, s], t[1, s], t[2, s], t[3, s])
        wa = (t[7, s], t[8, s], t[9, s])
        wb = (t[10, s], t[11, s], t[12, s])
        l0 = t[13, s]
        kax, kto, k1, k2, k3, k4 = t[14, s], t[15, s], t[16, s], t[17, s], t[18, s], t[19, s]
        f1, f2, f3, f4, f5, f10, f11 = (t[20, s], t[21, s], t[22, s], t[23, s], t[24, s],
                                        t[25, s], t[26, s])
        l = t[34, s]
        qal = (t[35, s], t[36, s], t[37, s], t[38, s])
        qn = (t[39, s], t[40, s], t[41, s], t[42, s])
        spin = t[43, s]
        th = t[47, s]
        # qexp(rv), its branch a select
        sh = t[50, s] / th if th > 1e-8 else 0.5 - th * th / 48.0
        qe = (t[49, s], sh * t[44, s], sh * t[45, s], sh * t[46, s])
        qs = qmul(qe, qn)
        turn = spin != 0.0
        qn = (qs[0] if turn else qn[0], qs[1] if turn else qn[1], qs[2] if turn else qn[2],
              qs[3] if turn else qn[3])
        qmid = qnormalize(qmul(qsqrt(qmul(qn, qconj(q))), q))
        ta = qrotate_inv(qmid, wa)
        tb = qrotate_inv(qmid, wb)
        lg, t2 = qlog_series(qal)  # qlog_general's value while t2 < SERIES_T2 (else flagged)
        psi = qrotate_inv(qmid, lg)
        dy = -l0 * psi[2]
        dz = l0 * psi[1]
        f1 += k1 * dy + k2 * (ta[2] + tb[2])
        f5 += k2 * dy + k3 * ta[2] + k4 * tb[2]
        f11 += k2 * dy + k4 * ta[2] + k3 * tb[2]
        f2 += k1 * dz - k2 * (ta[1] + tb[1])
        f4 += -k2 * dz + k3 * ta[1] + k4 * tb[1]
        f10 += -k2 * dz + k4 * ta[1] + k3 * tb[1]
        f3 += kto * (ta[0] - tb[0])
        f6 = kax * (l - l0)
        qq = qnormalize(qn)
        s_t, s_c, tau = bond_stresses(f6, f1, f2, f3, f4, f5, f10, f11, t[27, s], t[28, s],
                                      t[29, s], t[30, s], tau_factor)
        held = (s_t <= t[32, s]) & (s_c <= t[31, s]) & (tau <= t[33, s])
        # write_out's four rotations, so even the signs of zeros agree
        fa = qrotate(qq, (-f6, f1, f2))
        ma = qrotate(qq, (f3, f4, f5))
        fb = qrotate(qq, (f6, -f1, -f2))
        mb = qrotate(qq, (-f3, f10, f11))
        for r in range(3):
            t[51 + r, s] = -fa[r]
            t[54 + r, s] = -ma[r]
            t[57 + r, s] = -fb[r]
            t[60 + r, s] = -mb[r]
        t[63, s] = f6
        t[64, s] = f1
        t[65, s] = f2
        t[66, s] = f3
        t[67, s] = f4
        t[68, s] = f5
        t[69, s] = f10
        t[70, s] = f11
        for r in range(4):
            t[71 + r, s] = qq[r]
        exact = (t[48, s] > 0.0) & (t2 < SERIES_T2) & held
        t[75, s] = 1.0 if exact else 0.0


@nb.njit(cache=True, error_model="numpy")
def incremental_range(b0, b1, live, bi, bj, pos, omega, dt, L0, k, geom, strength,
                      tau_factor, qf, fresh, intact, modes, break_step, step, floc, out):
    """Bonds ``live[b0:b1]`` of the incremental kernel, block by block through the fast
    pass (:func:`incremental_block`) and a store of its columns into the bonds' rows; the
    intact bonds it could not take go through :func:`incremental_bond` (from their
    unchanged state). Returns how many broke. A separate compiled function, so the
    parallel driver's loop body stays opaque to numba's parfor array analysis (which fails
    on the inlined tuple code)."""
    t = np.empty((ROWS_I, BLOCK))
    nbroken = 0
    for c0 in range(b0, b1, BLOCK):
        m = min(BLOCK, b1 - c0)
        incremental_block(t, live, c0, m, bi, bj, pos, omega, dt, L0, k, geom, strength,
                          tau_factor, qf, floc)
        for s in range(m):
            b = live[c0 + s]
            if not intact[b]:
                continue
            if fresh[b] or t[75, s] <= 0.0:
                nbroken += incremental_bond(b, bi, bj, pos, omega, dt, L0, k, geom, strength,
                                            tau_factor, qf, fresh, intact, modes, break_step,
                                            step, floc, out)
                continue
            f6, f1, f2, f3 = t[63, s], t[64, s], t[65, s], t[66, s]
            floc[b, 0] = -f6
            floc[b, 1] = f1
            floc[b, 2] = f2
            floc[b, 3] = f3
            floc[b, 4] = t[67, s]
            floc[b, 5] = t[68, s]
            floc[b, 6] = f6
            floc[b, 7] = -f1
            floc[b, 8] = -f2
            floc[b, 9] = -f3
            floc[b, 10] = t[69, s]
            floc[b, 11] = t[70, s]
            for r in range(4):
                qf[b, r] = t[71 + r, s]
            for r in range(12):
                out[b, r] = t[51 + r, s]
    return nbroken


def incremental_impl(bi, bj, pos, omega, dt, L0, k, geom, strength, tau_factor, qf,
                      fresh, intact, modes, break_step, step, floc, out, live):
    """The incremental formulation over the bonds listed in ``live`` (sorted indices; every
    intact bond must be listed, a broken one may be and is skipped), work item by work
    item (``CHUNK`` bonds each); returns how many broke. Bonds not listed keep their rows
    of ``out`` (zero once broken). The fast pass runs in SIMD
    lanes, a bond per lane, with each bond's operations in the order of the general path
    (:func:`incremental_bond`), so the results do not depend on which pass took a bond."""
    nlive = live.shape[0]
    nchunk = (nlive + CHUNK - 1) // CHUNK
    nbroken = 0
    for ch in nb.prange(nchunk):
        nbroken += incremental_range(ch * CHUNK, min(nlive, (ch + 1) * CHUNK), live, bi, bj,
                                      pos, omega, dt, L0, k, geom, strength, tau_factor, qf,
                                      fresh, intact, modes, break_step, step, floc, out)
    return nbroken


@nb.njit(cache=True, error_model="numpy")
def corot_loads_now(bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing,
                     intact, rows, glob):
    """End loads of every intact co-rotational bond (general path) into ``rows``: the
    global restoring loads on the particles if ``glob``, else the local end forces; zero
    if broken."""
    for b in range(bi.shape[0]):
        if not intact[b]:
            rows[b, :] = 0.0
            continue
        _, rr, f = corot_general_loads(b, bi, bj, pos, quat, L0, k, geom, strength,
                                       tau_factor, qea, qeb, bowing)
        g = global_loads(rr, f) if glob else local_loads(f)
        for m in range(12):
            rows[b, m] = g[m]


@nb.njit(cache=True, error_model="numpy")
def corot_break_ratios(idx, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb,
                       bowing, out):
    """Largest stress over strength (compression, tension, shear; NaN if one is) of each
    co-rotational bond ``idx`` in the present configuration (general path), into ``out``:
    what a bond that breaks in this step reached."""
    for a in range(idx.shape[0]):
        b = idx[a]
        _, _, f = corot_general_loads(b, bi, bj, pos, quat, L0, k, geom, strength,
                                      tau_factor, qea, qeb, bowing)
        nax, vy, vz, tor, may, maz, mby, mbz = f
        s_t, s_c, tau = bond_stresses(nax, vy, vz, tor, may, maz, mby, mbz, geom[b, 0],
                                      geom[b, 1], geom[b, 2], geom[b, 3], tau_factor)
        worst = s_c / strength[b, 0]
        for r in (s_t / strength[b, 1], tau / strength[b, 2]):
            if r > worst or r != r:  # np.max: a NaN wins
                worst = r
        out[a] = worst


@nb.njit(cache=True, error_model="numpy")
def local_stresses(floc, geom, tau_factor, out):
    """:func:`bond_stresses` of every bond from its local end loads ``floc`` (n_bonds,
    12: ``F_a, M_a, F_b, M_b``, N and N m) into ``out`` (n_bonds, 3, Pa). Serial: cheap
    beside the local forces it reads, where a parallel variant costs its compiling."""
    for b in range(floc.shape[0]):
        s = bond_stresses(floc[b, 6], floc[b, 1], floc[b, 2], floc[b, 3], floc[b, 4],
                          floc[b, 5], floc[b, 10], floc[b, 11], geom[b, 0], geom[b, 1],
                          geom[b, 2], geom[b, 3], tau_factor)
        for m in range(3):
            out[b, m] = s[m]


# error_model="numpy": a float division by zero gives inf/nan (caught by the integrator's
# non-finite check) instead of a Python exception test on every division
corot_serial, corot_parallel = serial_and_parallel(corotational_impl,
                                                     error_model="numpy")
incr_serial, incr_parallel = serial_and_parallel(incremental_impl, error_model="numpy")
corot_add = nb.njit(cache=True, parallel=True, error_model="numpy")(corotational_add_impl)


@nb.njit(cache=True)
def assemble_triplets(bi, bj, k, rmat, rows, cols, vals):
    """144 global stiffness entries per bond, ``T K_local T^T`` with T = diag(R, R, R, R)."""
    kl = np.zeros((12, 12))
    kg = np.empty((12, 12))
    for b in range(bi.shape[0]):
        kax, kto, k1, k2, k3, k4 = k[b, 0], k[b, 1], k[b, 2], k[b, 3], k[b, 4], k[b, 5]
        kl[:, :] = 0.0
        # rows: F_a (0-2), M_a (3-5), F_b (6-8), M_b (9-11); cols the same dofs
        kl[0, 0] = kax
        kl[0, 6] = -kax
        kl[1, 1] = k1
        kl[1, 7] = -k1
        kl[1, 5] = k2
        kl[1, 11] = k2
        kl[2, 2] = k1
        kl[2, 8] = -k1
        kl[2, 4] = -k2
        kl[2, 10] = -k2
        kl[3, 3] = kto
        kl[3, 9] = -kto
        kl[4, 2] = -k2
        kl[4, 8] = k2
        kl[4, 4] = k3
        kl[4, 10] = k4
        kl[5, 1] = k2
        kl[5, 7] = -k2
        kl[5, 5] = k3
        kl[5, 11] = k4
        for c in range(12):
            kl[6, c] = -kl[0, c]
            kl[7, c] = -kl[1, c]
            kl[8, c] = -kl[2, c]
            kl[9, c] = -kl[3, c]
        kl[10, 2] = -k2
        kl[10, 8] = k2
        kl[10, 4] = k4
        kl[10, 10] = k3
        kl[11, 1] = k2
        kl[11, 7] = -k2
        kl[11, 5] = k4
        kl[11, 11] = k3
        r = rmat[b]
        for bi_ in range(4):
            for bj_ in range(4):
                for p in range(3):
                    for q in range(3):
                        s = 0.0
                        for m in range(3):
                            for n in range(3):
                                s += r[p, m] * kl[3 * bi_ + m, 3 * bj_ + n] * r[q, n]
                        kg[3 * bi_ + p, 3 * bj_ + q] = s
        dofs = np.empty(12, np.int64)
        for m in range(6):
            dofs[m] = 6 * bi[b] + m
            dofs[6 + m] = 6 * bj[b] + m
        base = 144 * b
        for p in range(12):
            for q in range(12):
                rows[base + 12 * p + q] = dofs[p]
                cols[base + 12 * p + q] = dofs[q]
                vals[base + 12 * p + q] = kg[p, q]




@nb.njit(cache=True, inline="always")
def tbbm_kernel(p, h, l, l0, ai, aj, du, dth, tha, thb, dt):
    """The co-rotational TBBM in the bond engine's kernel contract (see
    :mod:`dem.contacts.bonded_law`), with ``p = (k_ax, k_to, k3, k4, A, I, J, r_b, S_C, S_T,
    S_S, tau_factor, bowing)``: the same loads and failure test as the hand-written loops,
    through the interface every law uses (the numerical tangent and the engine's own loop
    are checked against it)."""
    sc, st, ss = p[8], p[9], p[10]
    _, f = beam_loads(tha, thb, l, l0, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], sc, st,
                      ss, p[11], p[12] != 0.0)
    nax, vy, vz, tor, may, maz, mby, mbz = f
    s_t, s_c, tau = bond_stresses(nax, vy, vz, tor, may, maz, mby, mbz, p[4], p[5], p[6], p[7],
                                  p[11])
    mode = worst_mode(s_t, s_c, tau, sc, st, ss)
    ratio = max(s_c / sc, max(s_t / st, tau / ss))
    # on B: force (-N, V_y, V_z) and, at its centre, moment (T, -M_by, -M_bz); about the
    # contact point (aj behind B's centre along the chord) that moment gains aj e1 x F
    return ((-nax, vy, vz), (tor, -mby - aj * vz, -mbz + aj * vy), mode, ratio)


@nb.njit(cache=True)
def corot_energy(bi, bj, pos, quat, L0, k, qea, qeb, bowing, mask):
    """Elastic energy (J) of co-rotational TBBM bonds from their deformations: axial
    ``k_ax e^2/2``, torsion ``k_to (th_ax - th_bx)^2/2`` and, per bending plane,
    ``(k3 (th_a^2 + th_b^2) + 2 k4 th_a th_b)/2`` (the forces are its gradient), summed
    over the bonds where ``mask`` is True."""
    u = 0.0
    for b in range(bi.shape[0]):
        if not mask[b]:
            continue
        _, rr, ta, tb, l = corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
        rrc = qconj(rr)
        tha = qlog_general(qmul(rrc, ta))
        thb = qlog_general(qmul(rrc, tb))
        ext = l - L0[b]
        if bowing:
            ext += L0[b] / 30.0 * (2.0 * tha[1] * tha[1] - tha[1] * thb[1]
                                   + 2.0 * thb[1] * thb[1] + 2.0 * tha[2] * tha[2]
                                   - tha[2] * thb[2] + 2.0 * thb[2] * thb[2])
        dt = tha[0] - thb[0]
        u += 0.5 * (k[b, 0] * ext * ext + k[b, 1] * dt * dt
                    + k[b, 4] * (tha[1] ** 2 + thb[1] ** 2 + tha[2] ** 2 + thb[2] ** 2)
                    + 2.0 * k[b, 5] * (tha[1] * thb[1] + tha[2] * thb[2]))
    return u


@nb.njit(cache=True)
def tbbm_fused_loop(nsteps, step0, k0, dt, iota, pos, vel, omega, quat, force, torque, inv_m,
                    inv_i, radius, fixed, prescribed, mass, bond, out, ptr, ent, lid, lf, lm,
                    lramp, g, has_g, static, tol2, confirm, min_steps, settle, below):
    """The TBBM's fused loop (see :mod:`dem.fused`; the same stages as the engine's
    ``fused_loop`` of :mod:`dem.contacts.bond_loops` around the hand-tuned TBBM loops). Run up
    to ``nsteps`` steps; returns ``(taken, vmax2, bad, below, done)``: steps
    taken, the last squared top speed, 1 if a value went non-finite, the static
    counter, and 1 if the static criterion was met."""
    (corot, bi, bj, L0, kb, geom, strength, tau_factor, qea, qeb, bowing, qframe, fresh, intact,
     modes, break_step, floc, flag, nflag, keep_floc, live) = bond
    vmax2 = 0.0
    for s in range(nsteps):
        step = step0 + s
        t = step * dt
        force[:, :] = 0.0
        torque[:, :] = 0.0
        if corot:
            corot_serial(bi, bj, pos, quat, L0, kb, geom, strength, tau_factor, qea, qeb,
                          bowing, intact, modes, break_step, step, floc, out, flag, nflag,
                          keep_floc, live)
        else:
            incr_serial(bi, bj, pos, omega, dt, L0, kb, geom, strength, tau_factor, qframe,
                         fresh, intact, modes, break_step, step, floc, out, live)
        gather_serial(ptr, ent, out, force, torque)
        for r in range(lid.shape[0]):
            fac = min(1.0, t / lramp[r]) if lramp[r] > 0.0 else 1.0
            p = lid[r]
            for c in range(3):
                force[p, c] += fac * lf[r, c]
                torque[p, c] += fac * lm[r, c]
        if has_g:
            add_gravity(mass, g, force)
        vmax2, bad = leapfrog_serial(pos, vel, omega, quat, force, torque, inv_m, inv_i,
                                     radius, fixed, prescribed, dt, iota)
        if bad:
            return s + 1, vmax2, 1, below, 0
        if static:
            if vmax2 < tol2 and k0 + s + 1 >= min_steps and (step + 1) * dt >= settle:
                below += 1
                if below >= confirm:
                    return s + 1, vmax2, 0, below, 1
            else:
                below = 0
    return nsteps, vmax2, 0, below, 0
