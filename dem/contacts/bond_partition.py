"""The bond list split into parts that own disjoint particle ranges: race-free direct
accumulation of bond loads onto the particles, for every bonded law.

Each part runs in one thread and adds the loads on its own particles in place, so no two
threads write one particle and no atomics are needed; the ends on another part's particles
(bonds across a part boundary, a few per cent) are kept in a buffer and added afterwards,
part by part in a fixed order. The TBBM's hand-tuned loops and the engine's
``bond_add`` loop (:mod:`dem.contacts.bond_loops`) both use it.
"""

from __future__ import annotations

import numpy as np


def bond_parts(i: np.ndarray, j: np.ndarray, live: np.ndarray, n: int, nparts: int):
    """Split the bonds ``live`` into ``nparts`` parts owning disjoint particle ranges, for
    :func:`corotational_add_impl`: each bond goes to the part of its lower end; the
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


class BondParts:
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
