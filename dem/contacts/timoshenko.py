"""Timoshenko Beam Bonded-contact Model (TBBM), spec sections 1-4.

A 12-dof Timoshenko beam between particle centres, defined by six stiffness
scalars per bond computed once at creation. Two formulations:

``"corotational"`` (default)
    Total formulation: the deformation is measured from the current against
    the initial configuration through a co-rotated frame (chord axis, mean
    end rotation). Valid for large rotations, no drift, frame-invariant.
``"incremental"``
    The thesis' scheme: each step the end displacement and rotation
    increments are turned into the bond's local frame and ``dF = K du`` is
    added to the stored local forces. The local frame is carried from step to
    step by the smallest rotation mapping the old axis onto the new one plus
    the mean axial spin, so it never jumps (the thesis' "cross with global Z"
    rule does, near vertical bonds). The axial force is taken from the total
    length change, which is exact and does not drift.
"""

from __future__ import annotations

import math
import weakref

import numba as nb
import numpy as np

from ..jit import serial_and_parallel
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
from ..validation import check_positive, check_range
from .base import BondedLaw
from .strengths import draw_strengths

FORMULATIONS = ("corotational", "incremental")
SHEAR_STRESS = {"uniform": 1.0, "peak": 4.0 / 3.0}
_E1 = (1.0, 0.0, 0.0)


# --------------------------------------------------------------------------- geometry
def section_properties(rb: np.ndarray):
    """Area, second moment (both axes) and polar moment of circular sections."""
    area = np.pi * rb**2
    inertia = np.pi * rb**4 / 4.0
    polar = np.pi * rb**4 / 2.0
    return area, inertia, polar


def stiffness_scalars(E, nu, rb, L, shear_factor):
    """The six TBBM stiffness scalars ``[k_ax, k_to, k1, k2, k3, k4]`` per bond, (n, 6).

    Units: N/m for ``k_ax``, ``k1``; N for ``k2``; N m/rad for ``k_to``, ``k3``, ``k4``.
    """
    area, inertia, polar = section_properties(rb)
    G = E / (2.0 * (1.0 + nu))
    phi = 12.0 * E * inertia * shear_factor / (G * area * L**2)
    k = np.empty((np.size(L), 6))
    k[:, 0] = E * area / L
    k[:, 1] = G * polar / L
    k[:, 2] = 12.0 * E * inertia / ((1.0 + phi) * L**3)
    k[:, 3] = 6.0 * E * inertia / ((1.0 + phi) * L**2)
    k[:, 4] = (4.0 + phi) * E * inertia / ((1.0 + phi) * L)
    k[:, 5] = (2.0 - phi) * E * inertia / ((1.0 + phi) * L)
    return k, phi


# --------------------------------------------------------------------------- kernels
@nb.njit(cache=True, inline="always")
def _bond_stresses(nax, vy, vz, tor, may, maz, mby, mbz, A, I, J, rb, tau_factor):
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
def _failure_mode(f, A, I, J, rb, tau_factor, sc, st, ss):
    """0 if the bond holds, else 1 compression, 2 tension, 3 shear (largest ratio wins)."""
    s_t, s_c, tau = _bond_stresses(f[6], f[1], f[2], f[3], f[4], f[5], f[10], f[11], A, I, J,
                                   rb, tau_factor)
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
def _write_out(out, b, q, f):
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
def _break(b, mode, intact, modes, break_step, step, out, floc):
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
_SERIES_T2 = 2.0e-3  # series qlog while tan^2(angle/2) < 2e-3 (angle < 0.089 rad): error < 1e-17


@nb.njit(cache=True, inline="always")
def _qunit(q):
    """``q`` scaled to unit length (one square root, one division)."""
    r = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] * r, q[1] * r, q[2] * r, q[3] * r)


@nb.njit(cache=True, inline="always")
def _qsqrt(q):
    """Square root of a unit quaternion, shortest path, trig-free: ``unit(1 + q)`` with
    ``q`` first flipped to ``w >= 0`` (the same rotation as ``qexp(qlog(q) / 2)``)."""
    s = -1.0 if q[0] < 0.0 else 1.0
    return _qunit((1.0 + s * q[0], s * q[1], s * q[2], s * q[3]))


@nb.njit(cache=True, inline="always")
def _qalign(a, b):
    """Smallest rotation taking unit ``a`` onto unit ``b`` (not antiparallel: see
    :func:`_qalign_ok`)."""
    d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return _qunit((1.0 + d, a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]))


@nb.njit(cache=True, inline="always")
def _qalign_ok(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] >= -1.0 + 1e-14


@nb.njit(cache=True, inline="always")
def _qlog_series(q):
    """Rotation vector (rad) of a unit quaternion by the series of ``atan(t)/t`` (valid
    while the second return, ``tan^2`` of half the angle, is below ``_SERIES_T2``)."""
    s = -1.0 if q[0] < 0.0 else 1.0
    w, x, y, z = s * q[0], s * q[1], s * q[2], s * q[3]
    iw = 1.0 / w
    t2 = (x * x + y * y + z * z) * (iw * iw)
    # atan(t)/t = 1 - t^2/3 + t^4/5 - ... - t^10/11; the first term left out, t^12/13 < 1e-17
    f = 2.0 * iw * (1.0 - t2 * (1.0 / 3.0 - t2 * (0.2 - t2 * (1.0 / 7.0 - t2 * (
        1.0 / 9.0 - t2 * (1.0 / 11.0))))))
    return (f * x, f * y, f * z), t2


@nb.njit(cache=True, inline="always")
def _qlog_general(q):
    """Rotation vector (rad) of a unit quaternion, any angle in [0, pi]."""
    v, t2 = _qlog_series(q)
    if t2 < _SERIES_T2:
        return v
    s = -1.0 if q[0] < 0.0 else 1.0
    w, x, y, z = s * q[0], s * q[1], s * q[2], s * q[3]
    n = math.sqrt(x * x + y * y + z * z)
    f = 2.0 * math.atan2(n, w) / n
    return (f * x, f * y, f * z)


@nb.njit(cache=True, inline="always")
def _corot_frame(b, bi, bj, pos, quat, qea, qeb, general):
    """Co-rotated frame of bond ``b``: ``(ok, rr, ta, tb, l)``, the frame quaternion, both
    end frames and the chord length (m); ``ok`` is False where the frame map is
    antiparallel (handled only when ``general``)."""
    a = bi[b]
    c = bj[b]
    ta, tb, qm = _end_frames((quat[a, 0], quat[a, 1], quat[a, 2], quat[a, 3]),
                             (quat[c, 0], quat[c, 1], quat[c, 2], quat[c, 3]),
                             (qea[b, 0], qea[b, 1], qea[b, 2], qea[b, 3]),
                             (qeb[b, 0], qeb[b, 1], qeb[b, 2], qeb[b, 3]))
    return _corot_align(b, bi, bj, pos, qm, ta, tb, general)


@nb.njit(cache=True, inline="always")
def _end_frames(qa, qb, ea, eb):
    """``(ta, tb, qm)``: both end frames (particle rotations ``qa``, ``qb`` times the bond's
    end offsets ``ea``, ``eb``) and their mean rotation."""
    ta = qmul(qa, ea)
    tb = qmul(qb, eb)
    return ta, tb, qmul(ta, _qsqrt(qmul(qconj(ta), tb)))


@nb.njit(cache=True, inline="always")
def _corot_align(b, bi, bj, pos, qm, ta, tb, general):
    """Second half of :func:`_corot_frame`: turn the mean frame ``qm`` onto the chord."""
    a = bi[b]
    c = bj[b]
    chord = (pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2])
    ok, rr, l = _align(qm, chord, general)
    return ok, rr, ta, tb, l


@nb.njit(cache=True, inline="always")
def _align(qm, chord, general):
    """``(ok, rr, l)``: the frame ``qm`` turned by the smallest rotation that takes its
    first axis onto the ``chord`` (m), and the chord length ``l`` (m)."""
    l = norm(chord)
    x = scale(chord, 1.0 / l)
    e = qrotate(qm, _E1)
    ok = _qalign_ok(e, x)
    if general and not ok:
        qal = qfrom_two_vectors(e, x)
    else:
        qal = _qalign(e, x)
    return ok, _qunit(qmul(qal, qm)), l


@nb.njit(cache=True, inline="always")
def _corot_forces(b, rr, ta, tb, l, L0, k, geom, strength, tau_factor, bowing, general):
    """Local end loads of bond ``b`` in the frame ``rr``: ``(ok, f)`` where ``f`` holds the
    eight independent components ``(N, V_y, V_z, T, M_ay, M_az, M_by, M_bz)`` (N, N m) and
    ``ok`` says the fast path was exact (small relative rotations, no strength reached);
    with ``general`` any rotation is handled and ``ok`` only reports the strengths."""
    rrc = qconj(rr)
    if general:
        tha = _qlog_general(qmul(rrc, ta))
        thb = _qlog_general(qmul(rrc, tb))
    else:
        tha, t2a = _qlog_series(qmul(rrc, ta))
        thb, t2b = _qlog_series(qmul(rrc, tb))
    return _corot_loads(b, tha, thb, l, L0, k, geom, strength, tau_factor, bowing)


@nb.njit(cache=True, inline="always")
def _corot_loads(b, tha, thb, l, L0, k, geom, strength, tau_factor, bowing):
    """Second half of :func:`_corot_forces`: loads from the end rotations ``tha``, ``thb``
    (rad) in the bond frame and the chord length ``l`` (m)."""
    return _loads(tha, thb, l, L0[b], k[b, 0], k[b, 1], k[b, 4], k[b, 5], geom[b, 0],
                  geom[b, 1], geom[b, 2], geom[b, 3], strength[b, 0], strength[b, 1],
                  strength[b, 2], tau_factor, bowing)


@nb.njit(cache=True, inline="always")
def _loads(tha, thb, l, l0, kax, kto, k3, k4, A, I, J, rb, sc, st, ss, tau_factor, bowing):
    """``(ok, f)``: the eight load components of :func:`_corot_forces` of one bond from its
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
    # strengths: the stresses of _failure_mode; any exceeded goes to the general path
    s_t, s_c, tau = _bond_stresses(nax, vy, vz, tor, may, maz, mby, mbz, A, I, J, rb,
                                   tau_factor)
    ok = (s_t <= st) & (s_c <= sc) & (tau <= ss)
    return ok, (nax, vy, vz, tor, may, maz, mby, mbz)


@nb.njit(cache=True, inline="always")
def _local_loads(f):
    """The twelve local end loads ``(F_a, M_a, F_b, M_b)`` of the eight components ``f``."""
    nax, vy, vz, tor, may, maz, mby, mbz = f
    return (-nax, vy, vz, tor, may, maz, nax, -vy, -vz, -tor, mby, mbz)


@nb.njit(cache=True, inline="always")
def _global_loads(rr, f):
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
def _store_corot(b, live, rr, f, floc, out, keep_floc):
    """Write local forces ``floc[b]`` and global restoring loads ``out[b]`` (zeros when
    not ``live``)."""
    glb = _global_loads(rr, f)
    for m in range(12):
        out[b, m] = glb[m] if live else 0.0
    if keep_floc:
        loc = _local_loads(f)
        for m in range(12):
            floc[b, m] = loc[m] if live else 0.0


_BLOCK = 32  # bonds per block of the fast pass
_CHUNK = 32 * _BLOCK  # bonds per parallel work item
_ROWS = 31  # rows of the block scratch (see _corot_fast_chunk)


# inlined into each caller, so the scratch stays the caller's own local array (as a
# non-inlined function taking it as an argument the whole step took 81 against 28 ns per
# bond-step)
@nb.njit(cache=True, error_model="numpy", inline="always")
def _fast_block(t, live, b0, m, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea,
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
        ta, tb, qm = _end_frames((t[0, s], t[1, s], t[2, s], t[3, s]),
                                 (t[4, s], t[5, s], t[6, s], t[7, s]),
                                 (t[8, s], t[9, s], t[10, s], t[11, s]),
                                 (t[12, s], t[13, s], t[14, s], t[15, s]))
        ok, rr, l = _align(qm, (t[16, s], t[17, s], t[18, s]), False)
        rrc = qconj(rr)
        tha, t2a = _qlog_series(qmul(rrc, ta))
        thb, t2b = _qlog_series(qmul(rrc, tb))
        held, f = _loads(tha, thb, l, t[19, s], t[20, s], t[21, s], t[22, s], t[23, s],
                         t[24, s], t[25, s], t[26, s], t[27, s], t[28, s], t[29, s],
                         t[30, s], tau_factor, bowing)
        exact = ok & held & (max(t2a, t2b) < _SERIES_T2)
        glb = _global_loads(rr, f)
        for r in range(12):
            t[r, s] = glb[r]
        for r in range(8):
            t[12 + r, s] = f[r]
        t[20, s] = 1.0 if exact else 0.0


@nb.njit(cache=True, inline="always")
def _store_floc(floc, b, t, s, held):
    """Local end loads of the eight components in rows 12-19 of column ``s`` into
    ``floc[b]`` (zeros unless ``held``)."""
    loc = _local_loads((t[12, s], t[13, s], t[14, s], t[15, s], t[16, s], t[17, s],
                        t[18, s], t[19, s]))
    for r in range(12):
        floc[b, r] = loc[r] if held else 0.0


@nb.njit(cache=True, error_model="numpy")
def _corot_fast_chunk(ch, nlive, live, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                      qea, qeb, bowing, intact, floc, out, flag, keep_floc):
    """Fast pass over work item ``ch`` (``_CHUNK`` bonds of the list ``live``), block by
    block (:func:`_fast_block`), then the store of the end loads: a transpose of the rows
    into the bonds' rows of ``out``. A separate compiled function, so the parallel
    driver's loop body stays opaque to numba's parfor array analysis (which fails on the
    inlined tuple code).

    The intact bonds the fast pass cannot take (see :func:`_corotational_impl`) are
    listed in ``flag[ch * _CHUNK:]``; returns how many."""
    t = np.empty((_ROWS, _BLOCK))
    nflag = 0
    for b0 in range(ch * _CHUNK, min(nlive, (ch + 1) * _CHUNK), _BLOCK):
        m = min(_BLOCK, nlive - b0)
        _fast_block(t, live, b0, m, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                    qea, qeb, bowing)
        for s in range(m):
            b = live[b0 + s]
            exact = t[20, s] > 0.0
            held = intact[b] & exact
            if intact[b] and not exact:
                flag[ch * _CHUNK + nflag] = b
                nflag += 1
            for r in range(12):
                out[b, r] = t[r, s] if held else 0.0
            if keep_floc:
                _store_floc(floc, b, t, s, held)
    return nflag


@nb.njit(cache=True, inline="always")
def _add_end(p, f0, f1, f2, m0, m1, m2, q0, q1, force, torque, dpid, dbuf, slot):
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
def _corot_redo_add(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing,
                    intact, modes, break_step, step, floc, out, keep_floc, q0, q1, force,
                    torque, dpid, dbuf, slot):
    """General path for one flagged bond of a part (:func:`_corot_part`); returns ``(1 if
    it broke, next free slot)``."""
    mode, rr, f = _corot_general(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                                 qea, qeb, bowing)
    if mode:
        return _break(b, mode, intact, modes, break_step, step, out, floc), slot
    g = _global_loads(rr, f)
    slot = _add_end(bi[b], g[0], g[1], g[2], g[3], g[4], g[5], q0, q1, force, torque, dpid,
                    dbuf, slot)
    slot = _add_end(bj[b], g[6], g[7], g[8], g[9], g[10], g[11], q0, q1, force, torque, dpid,
                    dbuf, slot)
    if keep_floc:
        loc = _local_loads(f)
        for r in range(12):
            floc[b, r] = loc[r]
    return 0, slot


@nb.njit(cache=True, error_model="numpy")
def _corot_part(p, pstart, pbound, live, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                qea, qeb, bowing, intact, modes, break_step, step, floc, out, flag, nflag,
                keep_floc, force, torque, dstart, ndef, dpid, dbuf):
    """Part ``p`` of :func:`_corotational_add_impl`: its bonds ``live[pstart[p]:pstart[p +
    1]]``, block by block through the fast pass, then the general path for those it could
    not take; each end load is added straight onto the particle when the particle is the
    part's own (``pbound[p] <= i < pbound[p + 1]``) and deferred to ``dbuf`` otherwise.
    Lists the flagged bonds in ``flag[pstart[p]:]`` (``nflag[p]``) and the deferred ends in
    ``dpid``/``dbuf[dstart[p]:]`` (``ndef[p]``); returns how many bonds broke."""
    t = np.empty((_ROWS, _BLOCK))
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
    for b0 in range(pstart[p], s1, _BLOCK):
        m = min(_BLOCK, s1 - b0)
        _fast_block(t, live, b0, m, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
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
                    slot = _add_end(cur, f0, f1, f2, m0, m1, m2, q0, q1, force, torque, dpid,
                                    dbuf, slot)
                cur = a
                f0 = f1 = f2 = m0 = m1 = m2 = 0.0
            f0 += t[0, s]
            f1 += t[1, s]
            f2 += t[2, s]
            m0 += t[3, s]
            m1 += t[4, s]
            m2 += t[5, s]
            c = bj[b]  # (written out: through _add_end this loop took 20-50 % longer)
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
                _store_floc(floc, b, t, s, True)
    if cur >= 0:
        slot = _add_end(cur, f0, f1, f2, m0, m1, m2, q0, q1, force, torque, dpid, dbuf, slot)
    nbroken = 0
    for a in range(pstart[p], nf):  # the general path, in the part's own thread
        nb_, slot = _corot_redo_add(flag[a], bi, bj, pos, quat, L0, k, geom, strength,
                                    tau_factor, qea, qeb, bowing, intact, modes, break_step,
                                    step, floc, out, keep_floc, q0, q1, force, torque, dpid,
                                    dbuf, slot)
        nbroken += nb_
    nflag[p] = nf - pstart[p]
    ndef[p] = slot - dstart[p]
    return nbroken


def _corotational_add_impl(pstart, pbound, live, bi, bj, pos, quat, L0, k, geom, strength,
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
        nbroken += _corot_part(p, pstart, pbound, live, bi, bj, pos, quat, L0, k, geom,
                               strength, tau_factor, qea, qeb, bowing, intact, modes,
                               break_step, step, floc, out, flag, nflag, keep_floc, force,
                               torque, dstart, ndef, dpid, dbuf)
    for p in range(nparts):
        for s in range(dstart[p], dstart[p] + ndef[p]):
            q = dpid[s]
            for r in range(3):
                force[q, r] += dbuf[s, r]
                torque[q, r] += dbuf[s, 3 + r]
    return nbroken


def bond_parts(i: np.ndarray, j: np.ndarray, live: np.ndarray, n: int, nparts: int):
    """Split the bonds ``live`` into ``nparts`` parts owning disjoint particle ranges, for
    :func:`_corotational_add_impl`: each bond goes to the part of its lower end; the
    ranges are cut so that the parts would hold about equal numbers of all the bonds
    ``i``-``j`` (not only of ``live``), so a bond's part, and so the order of every sum,
    does not change when broken bonds leave the list.

    Returns ``(plive, pstart, pbound, dstart)``: the bonds part by part (in their order
    within a part), where each part starts in ``plive``, the particle ranges, and where
    each part's deferred ends (upper ends on a later part's particles) start."""
    cum = np.cumsum(np.bincount(np.minimum(i, j), minlength=n))
    cuts = np.searchsorted(cum, np.arange(1, nparts) * (i.size / nparts)) + 1
    pbound = np.concatenate([[0], np.minimum(cuts, n), [n]]).astype(np.int64)
    live = np.asarray(live, np.int64)
    lo = np.minimum(i[live], j[live])
    hi = np.maximum(i[live], j[live])
    part = np.searchsorted(pbound, lo, side="right") - 1
    order = np.argsort(part, kind="stable")
    pstart = np.zeros(nparts + 1, np.int64)
    np.cumsum(np.bincount(part, minlength=nparts), out=pstart[1:])
    deferred = np.bincount(part, weights=hi >= pbound[part + 1], minlength=nparts)
    dstart = np.zeros(nparts + 1, np.int64)
    np.cumsum(deferred.astype(np.int64), out=dstart[1:])
    return np.ascontiguousarray(live[order]), pstart, pbound, dstart


@nb.njit(cache=True, inline="always")
def _corot_general(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing):
    """General path for bond ``b``: ``(mode, rr, f)``, the failure mode (0 if it holds),
    the bond frame and the eight load components."""
    ok, rr, ta, tb, l = _corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
    ok, f = _corot_forces(b, rr, ta, tb, l, L0, k, geom, strength, tau_factor, bowing, True)
    mode = 0
    if not ok:
        mode = _failure_mode(_local_loads(f), geom[b, 0], geom[b, 1], geom[b, 2], geom[b, 3],
                             tau_factor, strength[b, 0], strength[b, 1], strength[b, 2])
    return mode, rr, f


@nb.njit(cache=True, error_model="numpy")
def _corot_redo(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing,
                intact, modes, break_step, step, floc, out, keep_floc):
    """General path for one flagged bond; returns 1 if it broke."""
    mode, rr, f = _corot_general(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                                 qea, qeb, bowing)
    if mode:
        return _break(b, mode, intact, modes, break_step, step, out, floc)
    _store_corot(b, True, rr, f, floc, out, keep_floc)
    return 0


def _corotational_impl(bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb,
                       bowing, intact, modes, break_step, step, floc, out, flag, nflag,
                       keep_floc, live):
    """The bonds listed in ``live`` (sorted indices; every intact bond must be listed, a
    broken one may be): a fast pass over blocks of them, then the general path for the
    bonds it could not take (antiparallel frame map, relative rotation above 0.089 rad,
    strength reached), which it lists per work item ``ch`` in ``flag[ch * _CHUNK:]``,
    ``nflag[ch]`` of them. Bonds not listed in ``live`` keep their rows of ``out`` (zero
    once broken). Returns how many bonds broke; :func:`_broken_now` lists them.

    The fast pass works block by block through a small structure-of-arrays scratch, so
    that the arithmetic runs in SIMD lanes (see :func:`_corot_fast_chunk`). Both passes
    share the arithmetic, so the results do not depend on which pass computed a bond.
    Without ``keep_floc`` the local forces are not stored (a broken bond's row is still
    zeroed).
    """
    nlive = live.shape[0]
    nchunk = (nlive + _CHUNK - 1) // _CHUNK
    for ch in nb.prange(nchunk):
        nflag[ch] = _corot_fast_chunk(ch, nlive, live, bi, bj, pos, quat, L0, k, geom,
                                      strength, tau_factor, qea, qeb, bowing, intact, floc,
                                      out, flag, keep_floc)
    nbroken = 0
    for ch in nb.prange(nchunk):
        for a in range(ch * _CHUNK, ch * _CHUNK + nflag[ch]):
            nbroken += _corot_redo(flag[a], bi, bj, pos, quat, L0, k, geom, strength,
                                   tau_factor, qea, qeb, bowing, intact, modes, break_step,
                                   step, floc, out, keep_floc)
    return nbroken


@nb.njit(cache=True)
def _broken_now(flag, fstart, nflag, break_step, step, nbroken):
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


@nb.njit(cache=True)
def _incremental_range(b0, b1, bi, bj, pos, omega, dt, L0, k, geom, strength, tau_factor, qf,
                       fresh, intact, modes, break_step, step, floc, out):
    """Bonds ``b0 <= b < b1`` of the incremental kernel; returns how many broke. A separate
    compiled function, so the parallel driver's loop body stays opaque to numba's parfor
    array analysis (which fails on the inlined tuple code)."""
    nbroken = 0
    for b in range(b0, b1):
        if not intact[b]:
            continue
        a = bi[b]
        c = bj[b]
        q = (qf[b, 0], qf[b, 1], qf[b, 2], qf[b, 3])
        chord = (pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2])
        l = norm(chord)
        xnew = scale(chord, 1.0 / l)
        f = floc[b]
        kax, kto, k1, k2, k3, k4 = k[b, 0], k[b, 1], k[b, 2], k[b, 3], k[b, 4], k[b, 5]
        # carry the frame: smallest rotation old axis -> new axis, then the mean axial spin
        qal = qfrom_two_vectors(qrotate(q, _E1), xnew)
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
            qmid = qnormalize(qmul(_qsqrt(qmul(qn, qconj(q))), q))
            ta = qrotate_inv(qmid, wa)
            tb = qrotate_inv(qmid, wb)
            # the relative transverse displacement is the exact chord rotation psi times L0,
            # so a rigid rotation bends nothing, whatever the step or the stretch
            psi = qrotate_inv(qmid, _qlog_general(qal))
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
        mode = _failure_mode(f, geom[b, 0], geom[b, 1], geom[b, 2], geom[b, 3], tau_factor,
                             strength[b, 0], strength[b, 1], strength[b, 2])
        if mode:
            nbroken += _break(b, mode, intact, modes, break_step, step, out, floc)
            continue
        _write_out(out, b, q, f)
    return nbroken


def _incremental_impl(bi, bj, pos, omega, dt, L0, k, geom, strength, tau_factor, qf,
                      fresh, intact, modes, break_step, step, floc, out):
    nbond = bi.shape[0]
    nchunk = (nbond + _CHUNK - 1) // _CHUNK
    nbroken = 0
    for ch in nb.prange(nchunk):
        nbroken += _incremental_range(ch * _CHUNK, min(nbond, (ch + 1) * _CHUNK), bi, bj, pos,
                                      omega, dt, L0, k, geom, strength, tau_factor, qf, fresh,
                                      intact, modes, break_step, step, floc, out)
    return nbroken


@nb.njit(cache=True, error_model="numpy")
def _corot_loads_now(bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing,
                     intact, rows, glob):
    """End loads of every intact co-rotational bond (general path) into ``rows``: the
    global restoring loads on the particles if ``glob``, else the local end forces; zero
    if broken."""
    for b in range(bi.shape[0]):
        if not intact[b]:
            rows[b, :] = 0.0
            continue
        _, rr, ta, tb, l = _corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
        _, f = _corot_forces(b, rr, ta, tb, l, L0, k, geom, strength, tau_factor, bowing, True)
        g = _global_loads(rr, f) if glob else _local_loads(f)
        for m in range(12):
            rows[b, m] = g[m]


# error_model="numpy": a float division by zero gives inf/nan (caught by the integrator's
# non-finite check) instead of a Python exception test on every division
_corot_serial, _corot_parallel = serial_and_parallel(_corotational_impl,
                                                     error_model="numpy")
_incr_serial, _incr_parallel = serial_and_parallel(_incremental_impl)
_corot_add = nb.njit(cache=True, parallel=True, error_model="numpy")(_corotational_add_impl)

#: the state each law without stored local forces last computed on (kept outside the law so
#: that snapshots, which walk a law's attributes, see only its arrays)
_LAST_STATE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

#: each accumulating law's split of its bonds into parts (derived from ``live``, so kept
#: outside the law and out of snapshots, like ``_LAST_STATE``)
_PARTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class _BondParts:
    """The split of the bond list ``live`` into ``nparts`` parts for :meth:`accumulate`
    (:func:`bond_parts`), with the buffers of its deferred ends."""

    def __init__(self, i, j, live, n, nparts):
        self.live = live
        self.nparts = nparts
        self.plive, self.pstart, self.pbound, self.dstart = bond_parts(i, j, live, n, nparts)
        self.nflag = np.zeros(nparts, np.int64)
        self.ndef = np.zeros(nparts, np.int64)
        self.dpid = np.zeros(self.dstart[-1], np.int64)
        self.dbuf = np.zeros((self.dstart[-1], 6))

#: bonds above which the parallel kernels are used (thread start-up dominates below)
PARALLEL_THRESHOLD = 4096


@nb.njit(cache=True)
def _initial_frames(bi, bj, pos, quat, qframe, qea, qeb):
    e1 = (1.0, 0.0, 0.0)
    for b in range(bi.shape[0]):
        a = bi[b]
        c = bj[b]
        chord = (pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2])
        x = scale(chord, 1.0 / norm(chord))
        q = qfrom_two_vectors(e1, x)
        qa = qmul(qconj((quat[a, 0], quat[a, 1], quat[a, 2], quat[a, 3])), q)
        qb = qmul(qconj((quat[c, 0], quat[c, 1], quat[c, 2], quat[c, 3])), q)
        for m in range(4):
            qframe[b, m] = q[m]
            qea[b, m] = qa[m]
            qeb[b, m] = qb[m]


@nb.njit(cache=True)
def _stiffness_triplets(bi, bj, k, rmat, rows, cols, vals):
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


# --------------------------------------------------------------------------- the law
class TimoshenkoBond(BondedLaw):
    """TBBM bond law (spec sections 1-4).

    Parameters (SI units; scalars or one value per bond):

    E, nu
        Bond Young's modulus (Pa, > 0) and Poisson's ratio (-1 < nu < 0.5).
    radius_multiplier
        ``lambda`` in ``r_b = lambda min(r_A, r_B)`` (> 0), used unless
        ``radius`` (m) gives the bond radius explicitly.
    shear_factor
        Shear form factor ``f_s`` (> 0), 10/9 in the thesis.
    strength
        Mean compressive, tensile and shear strengths ``(S_C, S_T, S_S)`` (Pa);
        ``inf`` (default) makes the bond unbreakable in that mode.
    cov
        Coefficients of variation ``(cov_C, cov_T, cov_S)`` (>= 0).
    strength_distribution
        ``"truncated"`` (default, thesis Section 5.2.6) or ``"capped"`` (clipped);
        see :mod:`dem.contacts.strengths`.
    seed
        Seed of the strength draw.
    formulation
        ``"corotational"`` or ``"incremental"`` (see module docstring).
    shear_stress
        ``"uniform"`` (V/A, the thesis) or ``"peak"`` (4/3 V/A).
    breakable
        False makes every bond unbreakable whatever the strengths.
    bowing
        Co-rotational only: measure the axial strain along the deflected (cubic)
        shape rather than the chord, so the axial force acts on the bowed beam
        (the beam-column effect). It changes nothing to first order, and makes
        even a single bond follow the elastica to second order in the rotations.
    store_local_forces
        Co-rotational only: True writes the local end forces ``floc`` every step; the
        default (None, False for the co-rotational formulation) skips that write (96 bytes
        per bond and step, 8 % of the kernel's time in cache and more where the bonds come
        from memory), and :meth:`local_forces` and :meth:`stresses` compute them from the
        current configuration when asked (a total formulation has no force history). Read
        them through :meth:`local_forces`, not ``floc``. The incremental formulation always
        stores them (its history).

    At ``PARALLEL_THRESHOLD`` bonds or more the co-rotational law adds its loads onto the
    particles itself (:meth:`accumulate`) and ``out`` is filled when read
    (:meth:`end_loads`); see ``docs/performance.md``.
    """

    name = "timoshenko"

    def __init__(self, E, nu, *, radius_multiplier=1.0, radius=None, shear_factor=10.0 / 9.0,
                 strength=(np.inf, np.inf, np.inf), cov=(0.0, 0.0, 0.0), seed: int | None = 0,
                 formulation: str = "corotational", shear_stress: str = "uniform",
                 breakable: bool = True, bowing: bool = True,
                 store_local_forces: bool | None = None,
                 strength_distribution: str = "truncated"):
        self.E = check_positive("E (bond Young's modulus)", E)
        self.nu = check_range("nu (bond Poisson's ratio)", nu, -1.0, 0.5,
                              low_inclusive=False, high_inclusive=False)
        self.radius_multiplier = check_positive("radius_multiplier (lambda)", radius_multiplier)
        self.radius = None if radius is None else check_positive("bond radius", radius)
        self.shear_factor = float(check_positive("shear_factor", shear_factor))
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation = {formulation!r} is not one of {FORMULATIONS}")
        if shear_stress not in SHEAR_STRESS:
            raise ValueError(f"shear_stress = {shear_stress!r} is not one of {tuple(SHEAR_STRESS)}")
        self.formulation = formulation
        self.tau_factor = SHEAR_STRESS[shear_stress]
        self.strength_mean = tuple(float(s) for s in strength)
        self.cov = tuple(float(c) for c in cov)
        self.seed = seed
        self.breakable = breakable
        self.bowing = bool(bowing)
        self.store_local_forces = bool(store_local_forces) or formulation == "incremental"
        # (None and False alike: only the incremental formulation needs them stored)
        self.strength_distribution = strength_distribution
        draw_strengths(1, self.strength_mean, self.cov, seed, strength_distribution)  # validate

    # ------------------------------------------------------------------ setup
    def setup(self, state) -> None:
        nb_ = self.n_bonds
        i, j = self.i, self.j
        chord = state.pos[j] - state.pos[i]
        self.L0 = np.linalg.norm(chord, axis=1)
        if np.any(self.L0 <= 0.0):
            k = int(np.flatnonzero(self.L0 <= 0)[0])
            raise ValueError(f"bond {k} has zero length: particles {i[k]} and {j[k]} coincide")
        if self.radius is not None:
            rb = np.broadcast_to(self.radius, (nb_,)).astype(float)
        else:
            rmin = np.minimum(state.radius[i], state.radius[j])
            rb = np.broadcast_to(self.radius_multiplier, (nb_,)) * rmin
        self.rb = np.ascontiguousarray(rb, dtype=float)
        E = np.broadcast_to(self.E, (nb_,)).astype(float)
        nu = np.broadcast_to(self.nu, (nb_,)).astype(float)
        self.k, self.phi = stiffness_scalars(E, nu, self.rb, self.L0, self.shear_factor)
        area, inertia, polar = section_properties(self.rb)
        self.geom = np.ascontiguousarray(np.column_stack([area, inertia, polar, self.rb]))
        if self.breakable:
            self.strength = draw_strengths(nb_, self.strength_mean, self.cov, self.seed,
                                           self.strength_distribution)
        else:
            self.strength = np.full((nb_, 3), np.inf)
        self.qframe = np.zeros((nb_, 4))
        self.qea = np.zeros((nb_, 4))
        self.qeb = np.zeros((nb_, 4))
        _initial_frames(i, j, state.pos, state.quat, self.qframe, self.qea, self.qeb)
        self.floc = np.zeros((nb_, 12))
        self.fresh = np.ones(nb_, bool)
        # co-rotational: the bonds the fast pass left to the general one, per work item
        self._flag = np.zeros(nb_, np.int64)
        self._nflag = np.zeros((nb_ + _CHUNK - 1) // _CHUNK, np.int64)
        self.live = np.arange(nb_, dtype=np.int64)  # co-rotational: the bonds computed
        _LAST_STATE[self] = state  # local_forces() on demand, also after a fused run
        self._broken = (-1, np.zeros(0, np.int64))  # (step, bonds broken) of the last compute
        self._out_stale = False  # True while ``out`` waits to be filled on demand

    def compact(self, keep: np.ndarray) -> None:
        """Compute only the bonds ``keep`` from now on (the intact ones; see
        :meth:`BondedLaw.compact`). The co-rotational kernel skips the others; the
        incremental one already skips broken bonds at the cost of a flag test."""
        self.live = np.ascontiguousarray(keep, dtype=np.int64)

    # ------------------------------------------------------------------ step
    def compute(self, state, dt: float, step: int, time: float) -> int:
        if not self.store_local_forces and _LAST_STATE.get(self) is not state:
            _LAST_STATE[self] = state  # for local_forces() on demand
        self._out_stale = False
        par = self.n_bonds >= PARALLEL_THRESHOLD
        if self.formulation == "corotational":
            kern = _corot_parallel if par else _corot_serial
            nbroken = kern(self.i, self.j, state.pos, state.quat, self.L0, self.k, self.geom,
                           self.strength, self.tau_factor, self.qea, self.qeb, self.bowing,
                           self.intact,
                           self.mode, self.break_step, step, self.floc, self._rows,
                           self._flag, self._nflag, self.store_local_forces, self.live)
        else:
            kern = _incr_parallel if par else _incr_serial
            nbroken = kern(self.i, self.j, state.pos, state.omega, dt, self.L0,
                           self.k, self.geom, self.strength, self.tau_factor, self.qframe,
                           self.fresh, self.intact, self.mode, self.break_step, step,
                           self.floc, self._rows)
        if nbroken:  # co-rotational: among the flagged bonds, not a scan of them all
            if self.formulation == "corotational":
                nchunk = (self.live.size + _CHUNK - 1) // _CHUNK
                idx = _broken_now(self._flag, _CHUNK * np.arange(nchunk), self._nflag[:nchunk],
                                  self.break_step, step, nbroken)
            else:
                idx = super().broken_at(step)
            self.break_time[idx] = time
            self._broken = (step, idx)
        return nbroken

    @property
    def adds_loads_directly(self) -> bool:
        """True where :meth:`accumulate` serves the step: the co-rotational formulation, a
        parallel size (``PARALLEL_THRESHOLD`` bonds or more) and no one asking for the rows
        of ``out`` every step (``keep_end_loads``)."""
        return (self.formulation == "corotational" and self.n_bonds >= PARALLEL_THRESHOLD
                and not self.keep_end_loads)

    def accumulate(self, state, dt: float, step: int, time: float) -> int:
        """Add this step's end loads straight onto ``state.force`` and ``state.torque``
        (co-rotational formulation): the same loads as :meth:`compute` plus a gather, the
        sum taken in another order, without the rows of ``out`` (96 bytes per bond and
        step written, read back and gathered). ``out`` is then filled on demand
        (:meth:`end_loads`). Returns the bonds broken this step."""
        if _LAST_STATE.get(self) is not state:
            _LAST_STATE[self] = state  # for local_forces() and end_loads() on demand
        self._out_stale = True
        parts = _PARTS.get(self)
        if parts is None or parts.live is not self.live or parts.nparts != nb.get_num_threads():
            parts = _BondParts(self.i, self.j, self.live, state.n, nb.get_num_threads())
            _PARTS[self] = parts
        nbroken = _corot_add(parts.pstart, parts.pbound, parts.plive, self.i, self.j, state.pos,
                             state.quat, self.L0, self.k, self.geom, self.strength,
                             self.tau_factor, self.qea, self.qeb, self.bowing, self.intact,
                             self.mode, self.break_step, step, self.floc, self._rows,
                             self._flag, parts.nflag, self.store_local_forces, state.force,
                             state.torque, parts.dstart, parts.ndef, parts.dpid, parts.dbuf)
        if nbroken:
            idx = _broken_now(self._flag, parts.pstart, parts.nflag, self.break_step, step,
                              nbroken)
            self.break_time[idx] = time
            self._broken = (step, idx)
        return nbroken

    def broken_at(self, step: int) -> np.ndarray:
        if self._broken[0] == step:
            return self._broken[1]
        return super().broken_at(step)

    # ------------------------------------------------------------------ queries
    def local_forces(self) -> np.ndarray:
        """End forces in the local frames, (n_bonds, 12): F_a, M_a, F_b, M_b (N, N m).

        With ``store_local_forces=False`` (co-rotational) they are computed now, from the
        current configuration, into ``floc``."""
        st = _LAST_STATE.get(self)
        if not self.store_local_forces and st is not None:
            _corot_loads_now(self.i, self.j, st.pos, st.quat, self.L0, self.k, self.geom,
                             self.strength, self.tau_factor, self.qea, self.qeb, self.bowing,
                             self.intact, self.floc, False)
        return self.floc

    def end_loads(self) -> np.ndarray:
        """Global restoring loads on both ends, (n_bonds, 12): F_A, M_A, F_B, M_B (N, N m).

        The rows the last :meth:`compute` wrote (the configuration at the start of its
        step). Where the last step added its loads straight onto the particles
        (:meth:`accumulate`) there are no such rows: they are computed on the first call
        after the step, from the configuration the step left. ``out`` is the same."""
        st = _LAST_STATE.get(self)
        if self._out_stale and st is not None:
            _corot_loads_now(self.i, self.j, st.pos, st.quat, self.L0, self.k, self.geom,
                             self.strength, self.tau_factor, self.qea, self.qeb, self.bowing,
                             self.intact, self._rows, True)
            self._out_stale = False
        return self._rows

    @property
    def out(self) -> np.ndarray:
        """The rows of end loads, ``[F_A, M_A, F_B, M_B]`` per bond (see :meth:`end_loads`,
        which fills them where the step did not)."""
        return self.end_loads()

    @out.setter
    def out(self, rows: np.ndarray) -> None:
        self.__dict__["out"] = rows  # under its own name: snapshots keep ``out``

    @property
    def _rows(self) -> np.ndarray:
        """``out`` as it stands, for the kernels (no filling on demand)."""
        return self.__dict__["out"]

    def stresses(self) -> np.ndarray:
        """Peak tensile, peak compressive and shear stress per bond (Pa), (n_bonds, 3)."""
        f = self.local_forces()
        area, inertia, polar, rb = self.geom.T
        sN = f[:, 6] / area
        sMa = rb * np.hypot(f[:, 4], f[:, 5]) / inertia
        sMb = rb * np.hypot(f[:, 10], f[:, 11]) / inertia
        st = np.maximum(sN + sMa, sN + sMb)
        sc = -np.minimum(sN - sMa, sN - sMb)
        tau = self.tau_factor * np.hypot(f[:, 1], f[:, 2]) / area + np.abs(f[:, 3]) * rb / polar
        return np.column_stack([st, sc, tau])

    def stiffness_triplets(self, state):
        from ..quaternion import quat_to_matrix

        keep = np.flatnonzero(self.intact)
        rmat = quat_to_matrix(self.qframe[keep] if self.formulation == "incremental"
                              else _frames_now(self, state)[keep])
        rows = np.empty(144 * keep.size, np.int64)
        cols = np.empty_like(rows)
        vals = np.empty(144 * keep.size)
        _stiffness_triplets(self.i[keep], self.j[keep], np.ascontiguousarray(self.k[keep]),
                            np.ascontiguousarray(rmat), rows, cols, vals)
        return rows, cols, vals

    def set_from_static(self, state, u: np.ndarray) -> None:
        """Store the end forces of the linear solution ``u`` (n, 6) in the local frames."""
        from ..quaternion import quat_to_matrix

        r = quat_to_matrix(self.qframe)  # local -> global
        ue = np.concatenate([u[self.i], u[self.j]], axis=1).reshape(-1, 4, 3)
        ul = np.einsum("bji,bkj->bki", r, ue).reshape(-1, 12)  # R^T u per block
        k = self.k
        d = ul[:, 0:3] - ul[:, 6:9]
        ta, tb = ul[:, 3:6], ul[:, 9:12]
        f = np.zeros_like(ul)
        f[:, 0] = k[:, 0] * d[:, 0]
        f[:, 1] = k[:, 2] * d[:, 1] + k[:, 3] * (ta[:, 2] + tb[:, 2])
        f[:, 2] = k[:, 2] * d[:, 2] - k[:, 3] * (ta[:, 1] + tb[:, 1])
        f[:, 3] = k[:, 1] * (ta[:, 0] - tb[:, 0])
        f[:, 4] = -k[:, 3] * d[:, 2] + k[:, 4] * ta[:, 1] + k[:, 5] * tb[:, 1]
        f[:, 5] = k[:, 3] * d[:, 1] + k[:, 4] * ta[:, 2] + k[:, 5] * tb[:, 2]
        f[:, 6:9] = -f[:, 0:3]
        f[:, 9] = -f[:, 3]
        f[:, 10] = -k[:, 3] * d[:, 2] + k[:, 5] * ta[:, 1] + k[:, 4] * tb[:, 1]
        f[:, 11] = k[:, 3] * d[:, 1] + k[:, 5] * ta[:, 2] + k[:, 4] * tb[:, 2]
        f[~self.intact] = 0.0
        self.floc[:] = f

    def critical_time_steps(self, state) -> dict:
        """The two limits of :meth:`critical_time_step` by name: ``axial`` (the largest
        translational stiffness against the smaller mass) and ``rotational``."""
        live = self.intact
        if not live.any():
            return {}
        m = np.minimum(state.mass[self.i], state.mass[self.j])[live]
        inertia = np.minimum(state.inertia[self.i], state.inertia[self.j])[live]
        kt = np.maximum(self.k[:, 0], self.k[:, 2])[live]
        kr = np.maximum(self.k[:, 1], self.k[:, 4])[live]
        return {"axial": float(np.min(2 * np.sqrt(m / kt))),
                "rotational": float(np.min(2 * np.sqrt(inertia / kr)))}

    def critical_time_step(self, state) -> float:
        """Spec section 8 per bond: ``2 sqrt(m_min / K_max)``, and the rotational analogue."""
        m = np.minimum(state.mass[self.i], state.mass[self.j])
        inertia = np.minimum(state.inertia[self.i], state.inertia[self.j])
        kt = np.maximum(self.k[:, 0], self.k[:, 2])
        kr = np.maximum(self.k[:, 1], self.k[:, 4])
        live = self.intact
        if not live.any():
            return np.inf
        return float(min(np.min(2 * np.sqrt(m[live] / kt[live])),
                         np.min(2 * np.sqrt(inertia[live] / kr[live]))))


def _frames_now(law: TimoshenkoBond, state) -> np.ndarray:
    """Current bond frames of a co-rotational law for linearisation (initial frame, rotated
    with the mean end rotation); at the reference configuration this is the initial frame."""
    q = np.empty((law.n_bonds, 4))
    _mean_frames(law.i, law.j, state.pos, state.quat, law.qea, law.qeb, q)
    return q


@nb.njit(cache=True)
def _mean_frames(bi, bj, pos, quat, qea, qeb, out):
    """The co-rotated frame of every bond (the kernel's general path), into ``out``."""
    for b in range(bi.shape[0]):
        _, rr, _, _, _ = _corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
        for m in range(4):
            out[b, m] = rr[m]
