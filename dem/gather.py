"""Race-free accumulation of per-bond (or per-contact) end forces onto particles.

Each interaction writes its two end loads into its own row; a CSR index
``particle -> (interaction, end)`` built once per topology change lets every
particle sum its own entries in parallel, with no atomics.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .jit import serial_and_parallel


def build_csr(i: np.ndarray, j: np.ndarray, n: int,
              rows: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """CSR index: for particle ``p`` the entries ``ent[ptr[p]:ptr[p+1]]`` are ``2 b + end``,
    ``b`` the row of ``out`` (``rows[k]`` for the interaction ``i[k]``-``j[k]`` when
    ``rows`` is given, else ``k``)."""
    ends = np.concatenate([i, j]).astype(np.int64)
    b = np.arange(i.size, dtype=np.int64) if rows is None else np.asarray(rows, np.int64)
    codes = np.concatenate([2 * b, 2 * b + 1])
    order = np.argsort(ends, kind="stable")
    ent = codes[order]
    counts = np.bincount(ends, minlength=n)
    ptr = np.zeros(n + 1, np.int64)
    np.cumsum(counts, out=ptr[1:])
    return ptr, ent


def _gather_impl(ptr, ent, out, force, torque):
    n = ptr.shape[0] - 1
    for p in nb.prange(n):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        mx = 0.0
        my = 0.0
        mz = 0.0
        for e in range(ptr[p], ptr[p + 1]):
            code = ent[e]
            b = code >> 1
            off = 6 * (code & 1)
            fx += out[b, off]
            fy += out[b, off + 1]
            fz += out[b, off + 2]
            mx += out[b, off + 3]
            my += out[b, off + 4]
            mz += out[b, off + 5]
        force[p, 0] += fx
        force[p, 1] += fy
        force[p, 2] += fz
        torque[p, 0] += mx
        torque[p, 1] += my
        torque[p, 2] += mz


gather_serial, gather_parallel = serial_and_parallel(_gather_impl)


def gather(ptr, ent, out, force, torque, parallel: bool) -> None:
    """Add each particle's interaction end loads (``out`` rows) to ``force``/``torque``."""
    (gather_parallel if parallel else gather_serial)(ptr, ent, out, force, torque)
