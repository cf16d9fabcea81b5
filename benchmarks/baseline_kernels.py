"""The co-rotational TBBM kernel as it was before the performance work (one bond at a
time, trigonometric half-rotation and logarithm), kept so that the benchmark can time the
old and the new kernel side by side in one process. Not used by the package."""

from __future__ import annotations

import numba as nb

from dem.contacts.bond_geometry import E1
from dem.contacts.tbbm_kernels import break_bond, failure_mode, write_out
from dem.jit import serial_and_parallel
from dem.quaternion import (
    norm,
    qconj,
    qfrom_two_vectors,
    qlog,
    qmul,
    qnormalize,
    qpow_half,
    qrotate,
    scale,
)


def corotational_impl(bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb,
                       bowing, intact, modes, break_step, step, floc, out):
    nbond = bi.shape[0]
    nbroken = 0
    for b in nb.prange(nbond):
        if not intact[b]:
            continue
        a = bi[b]
        c = bj[b]
        ta = qmul((quat[a, 0], quat[a, 1], quat[a, 2], quat[a, 3]),
                  (qea[b, 0], qea[b, 1], qea[b, 2], qea[b, 3]))
        tb = qmul((quat[c, 0], quat[c, 1], quat[c, 2], quat[c, 3]),
                  (qeb[b, 0], qeb[b, 1], qeb[b, 2], qeb[b, 3]))
        qm = qmul(ta, qpow_half(qmul(qconj(ta), tb)))
        chord = (pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2])
        l = norm(chord)
        x = scale(chord, 1.0 / l)
        rr = qnormalize(qmul(qfrom_two_vectors(qrotate(qm, E1), x), qm))
        rrc = qconj(rr)
        tha = qlog(qmul(rrc, ta))
        thb = qlog(qmul(rrc, tb))
        kax, kto, k3, k4 = k[b, 0], k[b, 1], k[b, 4], k[b, 5]
        f = floc[b]
        ext = l - L0[b]
        if bowing:  # arc length of the cubic deflected shape minus the chord
            ext += L0[b] / 30.0 * (2.0 * tha[1] * tha[1] - tha[1] * thb[1] + 2.0 * thb[1] * thb[1]
                                   + 2.0 * tha[2] * tha[2] - tha[2] * thb[2]
                                   + 2.0 * thb[2] * thb[2])
        nax = kax * ext
        f[6] = nax
        f[0] = -nax
        f[3] = kto * (tha[0] - thb[0])
        f[9] = -f[3]
        f[4] = k3 * tha[1] + k4 * thb[1]
        f[10] = k4 * tha[1] + k3 * thb[1]
        f[5] = k3 * tha[2] + k4 * thb[2]
        f[11] = k4 * tha[2] + k3 * thb[2]
        if bowing:  # N d(ext)/d(theta): the axial force acting on the bowed shape
            g = nax * L0[b] / 30.0
            f[4] += g * (4.0 * tha[1] - thb[1])
            f[10] += g * (4.0 * thb[1] - tha[1])
            f[5] += g * (4.0 * tha[2] - thb[2])
            f[11] += g * (4.0 * thb[2] - tha[2])
        f[1] = (f[5] + f[11]) / l
        f[7] = -f[1]
        f[2] = -(f[4] + f[10]) / l
        f[8] = -f[2]
        mode = failure_mode(f, geom[b, 0], geom[b, 1], geom[b, 2], geom[b, 3], tau_factor,
                             strength[b, 0], strength[b, 1], strength[b, 2])
        if mode:
            nbroken += break_bond(b, mode, intact, modes, break_step, step, out, floc)
            continue
        write_out(out, b, rr, f)
    return nbroken


corot_serial_v0, corot_parallel_v0 = serial_and_parallel(corotational_impl)
