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
# the serial variants of bond_chunk and bond_loop, bound in each compiled copy
bond_chunk_serial = None
bond_loop_serial = None
CHUNK = 512  # bonds per parallel work item
#: numba options of every loop here: a division by zero gives inf/nan, which the
#: integrator's non-finite check catches, instead of a zero test on every division
OPTIONS = {"error_model": "numpy"}


def bond_chunk(s0, s1, live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb, params,
               hist, dt, rotations, breakable, intact, modes, break_step, ratio, step, out):
    """Bonds ``live[s0:s1]``: their loads into ``out``; returns how many broke. The
    ``prange`` loop hands out chunks of bonds to this function, where the kernel and the
    frame arithmetic are inlined (numba's parallel array analysis rejects that arithmetic
    inside a ``prange`` body; one call per chunk costs nothing per bond)."""
    nbroken = 0
    for s in range(s0, s1):
        b = live[s]
        if not intact[b]:
            continue
        a = bi[b]
        c = bj[b]
        if rotations:  # the co-rotated frame, and the end rotations relative to it
            rr, ta, tb, l = midpoint_frame(b, bi, bj, pos, quat, qea, qeb)
            rot = rotation_matrix(rr)
            rrc = qconj(rr)
            tha = qlog_general(qmul(rrc, ta))
            thb = qlog_general(qmul(rrc, tb))
        else:  # a cheaper frame of the same objectivity
            rot, l = axis_frame(b, bi, bj, pos, quat, qea, qeb)
            tha = (0.0, 0.0, 0.0)
            thb = (0.0, 0.0, 0.0)
        n = (rot[0], rot[3], rot[6])  # the unit chord, the frame's first axis
        ai = l * radius[a] / (radius[a] + radius[c])
        aj = l - ai
        wa = (omega[a, 0], omega[a, 1], omega[a, 2])
        wb = (omega[c, 0], omega[c, 1], omega[c, 2])
        ua = cross(wa, (ai * n[0], ai * n[1], ai * n[2]))
        ub = cross(wb, (-aj * n[0], -aj * n[1], -aj * n[2]))
        dv = (vel[c, 0] + ub[0] - vel[a, 0] - ua[0], vel[c, 1] + ub[1] - vel[a, 1] - ua[1],
              vel[c, 2] + ub[2] - vel[a, 2] - ua[2])
        du = mat_t_vec(rot, (dv[0] * dt, dv[1] * dt, dv[2] * dt))
        dth = mat_t_vec(rot, ((wb[0] - wa[0]) * dt, (wb[1] - wa[1]) * dt,
                              (wb[2] - wa[2]) * dt))
        f, m, mode, r = kernel(params[b], hist[b], l, L0[b], ai, aj, du, dth, tha, thb, dt)
        ratio[b] = r
        if breakable and mode != 0:
            intact[b] = False
            modes[b] = mode
            break_step[b] = step
            for k in range(hist.shape[1]):
                hist[b, k] = 0.0
            for k in range(12):
                out[b, k] = 0.0
            nbroken += 1
            continue
        F = mat_vec(rot, f)
        M = mat_vec(rot, m)
        nf = cross(n, F)
        for k in range(3):
            out[b, k] = -F[k]
            out[b, 3 + k] = -M[k] - ai * nf[k]
            out[b, 6 + k] = F[k]
            out[b, 9 + k] = M[k] - aj * nf[k]
    return nbroken


def bond_loop(live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb, params, hist, dt,
              rotations, breakable, intact, modes, break_step, ratio, step, out):
    nb_ = live.shape[0]
    nchunk = (nb_ + CHUNK - 1) // CHUNK
    nbroken = 0
    for ch in nb.prange(nchunk):
        nbroken += bond_chunk_serial(ch * CHUNK, min(nb_, (ch + 1) * CHUNK), live, bi, bj,
                                     pos, vel, omega, quat, radius, L0, qea, qeb, params,
                                     hist, dt, rotations, breakable, intact, modes,
                                     break_step, ratio, step, out)
    return nbroken


def fused_loop(nsteps, step0, k0, dt, iota, pos, vel, omega, quat, force, torque, inv_m, inv_i,
               radius, fixed, prescribed, mass, bond, out, ptr, ent, lid, lf, lm, lramp, g,
               has_g, static, tol2, confirm, min_steps, settle, below):
    live, bi, bj, L0, qea, qeb, params, hist, rotations, intact, modes, break_step, ratio = bond
    vmax2 = 0.0
    for s in range(nsteps):
        step = step0 + s
        t = step * dt
        force[:, :] = 0.0
        torque[:, :] = 0.0
        bond_loop_serial(live, bi, bj, pos, vel, omega, quat, radius, L0, qea, qeb, params,
                         hist, dt, rotations, False, intact, modes, break_step, ratio, step, out)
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
