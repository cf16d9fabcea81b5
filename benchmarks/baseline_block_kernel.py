"""The co-rotational TBBM fast pass as it was before its block scratch became a structure of
arrays (rows of 13 values per bond, scalar code), kept so that the benchmark can time it
beside the current SIMD pass in one process. The flagged bonds go through the package's
general path, as in the current kernel. Not used by the package."""

from __future__ import annotations

import numba as nb
import numpy as np

from dem.contacts.bond_geometry import SERIES_T2, corot_align, qlog_series, qsqrt
from dem.contacts.tbbm_kernels import BLOCK, CHUNK, corot_loads, corot_redo, store_corot
from dem.jit import serial_and_parallel
from dem.quaternion import qconj, qmul


@nb.njit(cache=True, error_model="numpy")
def _fast_chunk_v1(ch, nbond, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea,
                      qeb, bowing, intact, floc, out, redo, keep_floc):
    """The block pass before the structure-of-arrays scratch: one row of 13 values per
    bond, each stage a short loop over the block (scalar code)."""
    tmp = np.empty((BLOCK, 13))
    for b0 in range(ch * CHUNK, min(nbond, (ch + 1) * CHUNK), BLOCK):
        m = min(BLOCK, nbond - b0)
        for s in range(m):
            b = b0 + s
            a = bi[b]
            c = bj[b]
            ta = qmul((quat[a, 0], quat[a, 1], quat[a, 2], quat[a, 3]),
                      (qea[b, 0], qea[b, 1], qea[b, 2], qea[b, 3]))
            tb = qmul((quat[c, 0], quat[c, 1], quat[c, 2], quat[c, 3]),
                      (qeb[b, 0], qeb[b, 1], qeb[b, 2], qeb[b, 3]))
            qm = qmul(ta, qsqrt(qmul(qconj(ta), tb)))
            t = tmp[s]
            for r in range(4):
                t[r] = qm[r]
                t[4 + r] = ta[r]
                t[8 + r] = tb[r]
        for s in range(m):
            t = tmp[s]
            ok, rr, ta, tb, l = corot_align(b0 + s, bi, bj, pos, (t[0], t[1], t[2], t[3]),
                                             (t[4], t[5], t[6], t[7]),
                                             (t[8], t[9], t[10], t[11]), False)
            for r in range(4):
                t[r] = rr[r]
                t[4 + r] = ta[r]
                t[8 + r] = tb[r]
            t[12] = l if ok else -1.0
        for s in range(m):
            t = tmp[s]
            rrc = (t[0], -t[1], -t[2], -t[3])
            tha, t2a = qlog_series(qmul(rrc, (t[4], t[5], t[6], t[7])))
            thb, t2b = qlog_series(qmul(rrc, (t[8], t[9], t[10], t[11])))
            for r in range(3):
                t[4 + r] = tha[r]
                t[8 + r] = thb[r]
            t[7] = max(t2a, t2b)
        for s in range(m):
            b = b0 + s
            t = tmp[s]
            rr = (t[0], t[1], t[2], t[3])
            ok, f = corot_loads(b, (t[4], t[5], t[6]), (t[8], t[9], t[10]), abs(t[12]),
                                 L0, k, geom, strength, tau_factor, bowing)
            ok = ok & (t[12] > 0.0) & (t[7] < SERIES_T2)
            live = intact[b] & ok
            redo[b] = intact[b] & (not ok)
            store_corot(b, live, rr, f, floc, out, keep_floc)


def corotational_impl(bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb,
                       bowing, intact, modes, break_step, step, floc, out, redo, keep_floc):
    nbond = bi.shape[0]
    nchunk = (nbond + CHUNK - 1) // CHUNK
    for ch in nb.prange(nchunk):
        _fast_chunk_v1(ch, nbond, bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea,
                       qeb, bowing, intact, floc, out, redo, keep_floc)
    nbroken = 0
    for b in nb.prange(nbond):
        if redo[b]:
            nbroken += corot_redo(b, bi, bj, pos, quat, L0, k, geom, strength, tau_factor,
                                   qea, qeb, bowing, intact, modes, break_step, step, floc,
                                   out, keep_floc)
    return nbroken


corot_serial_v1, corot_parallel_v1 = serial_and_parallel(corotational_impl)
