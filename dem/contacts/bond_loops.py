"""The bond loop around a bonded law's kernel: geometry, breakage and loads, for every law.

This module is a template: its loop calls a module-level ``kernel``, the law's jitted bond
kernel (see :mod:`dem.contacts.bonded_law` for the contract), which this file does not
define. :func:`dem.kernel_templates.loops_for` compiles it once per kernel, serial and
parallel, cached on disk.

Per bond the loop computes what every bonded law shares: the co-rotated bond frame
(:mod:`dem.contacts.bond_geometry`), the chord length, the end rotations relative to that
frame, the contact point (on the line of centres at ``r_A / (r_A + r_B)`` of the chord
from A), the relative displacement and rotation increments of the two ends there this
step; calls the kernel; marks a bond the kernel reports broken (mode, step, its history
and loads zeroed) and turns the kernel's force and moment on B at the contact point into
the restoring loads on both particles, rows ``[F_A, M_A, F_B, M_B]`` of ``out``.

``fused_loop`` runs whole chunks of steps of a small structure in one call (see
:mod:`dem.fused`): reset loads, this bond loop, the gather, point loads (ramps), gravity
and the leapfrog integrator, in the order and with the arithmetic of the stage loop.
"""

import numba as nb
import numpy as np

from dem.contacts.bond_geometry import (
    axis_frame,
    mat_t_vec,
    mat_vec,
    midpoint_frame,
    qlog_general,
    rotation_matrix,
)
from dem.gather import gather_serial
from dem.integrator import leapfrog_serial
from dem.loads import add_gravity
from dem.quaternion import cross, qconj, qmul

kernel = None  # replaced by the law's bond kernel in each compiled copy
NPAR = 0  # parameters per bond (the width of params), bound in each compiled copy
NHIST = 0  # history floats per bond, bound in each compiled copy
# the serial variant of bond_chunk, bound in each compiled copy
bond_chunk_serial = None
CHUNK = 512  # bonds per parallel work item
BLOCK = 32  # bonds per block of scratch rows
ROWS_IN = 31  # scratch rows of particle and bond data (see bond_chunk)
#: numba options of every loop here: a division by zero gives inf/nan, which the
#: integrator's non-finite check catches, instead of a zero test on every division
OPTIONS = {"error_model": "numpy"}


@nb.njit(inline="always")
def _ends(t, s):
    """Both end frames and the chord of bond ``s`` of the scratch ``t``."""
    ta = qmul((t[0, s], t[1, s], t[2, s], t[3, s]), (t[8, s], t[9, s], t[10, s], t[11, s]))
    tb = qmul((t[4, s], t[5, s], t[6, s], t[7, s]), (t[12, s], t[13, s], t[14, s], t[15, s]))
    return ta, tb, (t[16, s], t[17, s], t[18, s])


@nb.njit(inline="always")
def _loads(t, s, rot, l, tha, thb, dt, rp, rh, ro):
    """Kinematics at the contact point, the kernel, and the loads on both ends of bond
    ``s`` of the scratch ``t`` in the frame ``rot`` (rows ``ro`` on)."""
    n = (rot[0], rot[3], rot[6])  # the unit chord, the frame's first axis
    ai = l * t[28, s] / (t[28, s] + t[29, s])
    aj = l - ai
    wa = (t[22, s], t[23, s], t[24, s])
    wb = (t[25, s], t[26, s], t[27, s])
    ua = cross(wa, (ai * n[0], ai * n[1], ai * n[2]))
    ub = cross(wb, (-aj * n[0], -aj * n[1], -aj * n[2]))
    dv = (t[19, s] + ub[0] - ua[0], t[20, s] + ub[1] - ua[1], t[21, s] + ub[2] - ua[2])
    du = mat_t_vec(rot, (dv[0] * dt, dv[1] * dt, dv[2] * dt))
    dth = mat_t_vec(rot, ((wb[0] - wa[0]) * dt, (wb[1] - wa[1]) * dt, (wb[2] - wa[2]) * dt))
    f, mo, mode, r = kernel(t[rp:rh, s], t[rh:ro, s], l, t[30, s], ai, aj, du, dth, tha, thb,
                            dt)
    F = mat_vec(rot, f)
    M = mat_vec(rot, mo)
    nf = cross(n, F)
    for k in range(3):
        t[ro + k, s] = -F[k]
        t[ro + 3 + k, s] = -M[k] - ai * nf[k]
        t[ro + 6 + k, s] = F[k]
        t[ro + 9 + k, s] = M[k] - aj * nf[k]
    t[ro + 12, s] = mode
    t[ro + 13, s] = r


@nb.njit(inline="always")
def _rows(t, s0, s1, live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb, params, hist,
          dt, rotations, breakable, intact, modes, break_step, ratio, step, out, direct, own,
          acc, slot):
    """Bonds ``live[s0:s1]``: their loads into ``out`` and, where ``direct``, onto
    ``force`` and ``torque`` of the particles ``q0 <= p < q1`` (the ends on other particles
    deferred to ``dpid``/``dbuf`` from ``slot``); returns ``(broken, next free slot)``.

    Block by block of ``BLOCK`` bonds, in three loops: a gather of each bond's particle and
    bond data into the rows of a scratch (structure of arrays: row ``r`` holds one quantity
    of every bond of the block), the arithmetic on those rows alone (frame, kinematics, the
    kernel, the loads: no indirect access, so the compiler keeps several bonds in flight),
    and the scatter of loads, history and breakage. The ``prange`` loop hands out chunks to
    this function, where the kernel is inlined (numba's parallel array analysis rejects the
    frame arithmetic inside a ``prange`` body)."""
    q0, q1 = own
    force, torque, dpid, dbuf = acc
    npar = NPAR  # compile-time constants: the compiler sizes and unrolls with them
    nh = NHIST
    rp = ROWS_IN  # parameter rows, then history rows, then the results
    rh = rp + npar
    ro = rh + nh
    nbroken = 0
    for b0 in range(s0, s1, BLOCK):
        m = min(BLOCK, s1 - b0)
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
                t[19 + r, s] = vel[c, r] - vel[a, r]
                t[22 + r, s] = omega[a, r]
                t[25 + r, s] = omega[c, r]
            t[28, s] = radius[a]
            t[29, s] = radius[c]
            t[30, s] = L0[b]
            for r in range(npar):
                t[rp + r, s] = params[b, r]
            for r in range(nh):
                t[rh + r, s] = hist[b, r]
        if rotations:  # arithmetic on the rows: one loop per frame, no branch inside
            for s in range(m):
                ta, tb, chord = _ends(t, s)
                rr, l = midpoint_frame(ta, tb, chord)
                rrc = qconj(rr)
                _loads(t, s, rotation_matrix(rr), l, qlog_general(qmul(rrc, ta)),
                       qlog_general(qmul(rrc, tb)), dt, rp, rh, ro)
        else:  # a cheaper frame of the same objectivity
            zero = (0.0, 0.0, 0.0)
            for s in range(m):
                ta, tb, chord = _ends(t, s)
                rot, l = axis_frame(ta, tb, chord)
                _loads(t, s, rot, l, zero, zero, dt, rp, rh, ro)
        for s in range(m):  # scatter, breakage
            b = live[b0 + s]
            if not intact[b]:
                continue
            ratio[b] = t[ro + 13, s]
            mode = int(t[ro + 12, s])
            if breakable and mode != 0:
                intact[b] = False
                modes[b] = mode
                break_step[b] = step
                for k in range(nh):
                    hist[b, k] = 0.0
                for k in range(12):
                    out[b, k] = 0.0
                nbroken += 1
                continue
            for k in range(nh):
                hist[b, k] = t[rh + k, s]
            for k in range(12):
                out[b, k] = t[ro + k, s]
            if direct:
                for end in range(2):
                    q = bi[b] if end == 0 else bj[b]
                    r0 = ro + 6 * end
                    if q0 <= q < q1:
                        for k in range(3):
                            force[q, k] += t[r0 + k, s]
                            torque[q, k] += t[r0 + 3 + k, s]
                    else:
                        dpid[slot] = q
                        for k in range(6):
                            dbuf[slot, k] = t[r0 + k, s]
                        slot += 1
    return nbroken, slot


def bond_chunk(s0, s1, live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb, params,
               hist, dt, rotations, breakable, intact, modes, break_step, ratio, step, out,
               direct, q0, q1, force, torque, dpid, dbuf, slot):
    """:func:`_rows` on a scratch of its own (whose shape the compiler then knows)."""
    t = np.empty((ROWS_IN + NPAR + NHIST + 14, BLOCK))
    return _rows(t, s0, s1, live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb, params,
                 hist, dt, rotations, breakable, intact, modes, break_step, ratio, step, out,
                 direct, (q0, q1), (force, torque, dpid, dbuf), slot)


def bond_loop(live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb, params, hist, dt,
              rotations, breakable, intact, modes, break_step, ratio, step, out):
    nb_ = live.shape[0]
    nchunk = (nb_ + CHUNK - 1) // CHUNK
    nbroken = 0
    none = np.zeros((0, 3))
    for ch in nb.prange(nchunk):
        nbroken += bond_chunk_serial(ch * CHUNK, min(nb_, (ch + 1) * CHUNK),
                                     live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb,
                                     params, hist, dt, rotations, breakable, intact, modes,
                                     break_step, ratio, step, out, False, 0, 0, none, none,
                                     np.zeros(0, np.int64), np.zeros((0, 6)), 0)[0]
    return nbroken


def bond_add(pstart, pbound, plive, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb,
             params, hist, dt, rotations, breakable, intact, modes, break_step, ratio, step,
             out, force, torque, dstart, ndef, dpid, dbuf):
    """The loads added straight onto ``force``/``torque`` as well as written to ``out``:
    part ``p`` of the split (:mod:`dem.contacts.bond_partition`) in one thread, on its own
    particles; the deferred ends added afterwards, part by part in a fixed order. Returns
    how many bonds broke."""
    nparts = pbound.shape[0] - 1
    nbroken = 0
    for p in nb.prange(nparts):
        n, slot = bond_chunk_serial(pstart[p], pstart[p + 1], plive, bi, bj,
                                    pos, vel, omega, quat, radius, L0, qea, qeb, params, hist,
                                    dt, rotations, breakable, intact, modes, break_step, ratio,
                                    step, out, True, pbound[p], pbound[p + 1], force, torque,
                                    dpid, dbuf, dstart[p])
        ndef[p] = slot - dstart[p]
        nbroken += n
    for p in range(nparts):
        for s in range(dstart[p], dstart[p] + ndef[p]):
            q = dpid[s]
            for r in range(3):
                force[q, r] += dbuf[s, r]
                torque[q, r] += dbuf[s, 3 + r]
    return nbroken


def fused_loop(nsteps, step0, k0, dt, iota, pos, vel, omega, quat, force, torque, inv_m, inv_i,
               radius, fixed, prescribed, mass, bond, out, ptr, ent, lid, lf, lm, lramp, g,
               has_g, static, tol2, confirm, min_steps, settle, below):
    live, bi, bj, L0, qea, qeb, params, hist, rotations, intact, modes, break_step, ratio = bond
    rows = np.empty((ROWS_IN + NPAR + NHIST + 14, BLOCK))  # once for the chunk of steps
    none = np.zeros((0, 3))
    nopid = np.zeros(0, np.int64)
    nobuf = np.zeros((0, 6))
    vmax2 = 0.0
    for s in range(nsteps):
        step = step0 + s
        t = step * dt
        force[:, :] = 0.0
        torque[:, :] = 0.0
        _rows(rows, 0, live.shape[0], live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb,
              params, hist, dt, rotations, False, intact, modes, break_step, ratio, step, out,
              False, (0, 0), (none, none, nopid, nobuf), 0)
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
