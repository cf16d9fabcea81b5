"""The compression monitor: an operation run every N steps that samples the test.

Each sample is a handful of vectorised numpy reads (plate forces and overlaps,
eight particle positions, a ``bincount`` of bond modes), so sampling every 100
steps costs nothing next to the step itself. The spec section 9 measures:

- ``sigma = (F_top + F_bottom) / (2 A)`` from the plate reactions (compression +);
- ``h = Z_top - Z_bottom + max overlap(top) + max overlap(bottom)``, ``eps = (h0 - h)/h0``;
- radial strain ``(D - D0)/D0``, ``D`` the mean horizontal distance of the pairs
  of opposite surface particles at mid-height chosen by :func:`radial_pairs`; each
  pair's own strain is a column too (``radial_strain_pair_k``, thesis Fig 4.17);
- ``gauge_strain``: the shortening of the middle third, ``(L0 - L) / L0`` with ``L`` the
  distance between the mean heights of the particles in two layers at 1/3 and 2/3 of
  the height (a gauge glued to the specimen: no plate seating, no end zones);
- ``contacts``: touching particle-particle pairs (the load-carrying non-bonded
  contacts of thesis Table 5.2), ``plate_contacts`` the particles touching a plate.
"""

from __future__ import annotations

import numpy as np

from ..contacts.bonded_law import BOND_MODES, count_modes

#: columns of every sample, in order (then one ``radial_strain_pair_k`` per pair)
COLUMNS = ("step", "time", "z_top", "z_bottom", "force_top", "force_bottom", "overlap_top",
           "overlap_bottom", "height", "strain", "stress", "stress_top", "stress_bottom",
           "diameter", "radial_strain", "broken_compression", "broken_tension",
           "broken_shear", "broken_other", "bonds_intact", "plate_contacts", "contacts",
           "gauge_strain")


def radial_pairs(pos: np.ndarray, radius: np.ndarray, n_pairs: int = 4, *, axis: int = 2,
                 band: float | None = None) -> np.ndarray:
    """Pairs of opposite surface particles at mid-height, (n_pairs, 2) ids.

    For directions ``theta_k = k pi / n_pairs`` in the plane normal to ``axis``, the
    pair is the particle furthest along ``+u_k`` and the one furthest along ``-u_k``
    among those within ``band`` (default the largest radius) of mid-height. As in
    the thesis, the line of a pair need not pass exactly through the centre.
    """
    z = pos[:, axis]
    mid = 0.5 * (float(z.min()) + float(z.max()))
    half = float(radius.max()) if band is None else float(band)
    cand = np.flatnonzero(np.abs(z - mid) <= half)
    u, v = [k for k in range(3) if k != axis]
    c = pos[:, [u, v]].mean(axis=0)
    xy = pos[cand][:, [u, v]] - c
    out = np.empty((n_pairs, 2), np.int64)
    for k in range(n_pairs):
        th = np.pi * k / n_pairs
        proj = xy @ np.array([np.cos(th), np.sin(th)])
        out[k] = cand[int(np.argmax(proj))], cand[int(np.argmin(proj))]
    return out


def gauge_layers(pos: np.ndarray, radius: np.ndarray, axis: int = 2
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Ids of the particles within the largest radius of 1/3 and of 2/3 of the height."""
    z = pos[:, axis]
    lo, hi = float(z.min()), float(z.max())
    band = float(radius.max())
    at = [np.flatnonzero(np.abs(z - (lo + f * (hi - lo))) <= band) for f in (1 / 3, 2 / 3)]
    return at[0], at[1]


class CompressionMonitor:
    """Samples a two-plate test; call it as a simulation operation (``func(sim)``).

    ``top`` and ``bottom`` are the plate walls; ``z_top0``/``z_bottom0`` the heights
    (m) of their loading faces at the start, ``area`` the loaded area (m^2),
    ``pairs`` the radial-strain pairs, ``laws`` the bond laws counted, ``contacts``
    the non-bonded law whose particle-particle contacts are counted (None: 0).
    """

    def __init__(self, top, bottom, z_top0: float, z_bottom0: float, area: float,
                 pairs: np.ndarray, laws, axis: int = 2, contacts=None):
        self.top, self.bottom = top, bottom
        self.z_top0, self.z_bottom0 = float(z_top0), float(z_bottom0)
        self.area = float(area)
        self.pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
        self.laws = list(laws)
        self.axis = int(axis)
        self.h0 = self.z_top0 - self.z_bottom0
        self.d0: float | None = None
        self.n_bonds0 = sum(int(b.n_bonds) for b in self.laws)
        self.contacts = contacts
        self.d0_pairs: np.ndarray | None = None
        self.gauge: tuple[np.ndarray, np.ndarray] | None = None
        self.gauge0 = float("nan")
        self.columns = (*COLUMNS, *(f"radial_strain_pair_{k}" for k in range(len(self.pairs))))
        self.rows: list[np.ndarray] = []

    def pair_distances(self, pos: np.ndarray) -> np.ndarray:
        """Distance (m) of each pair, in the plane normal to the load axis."""
        d = pos[self.pairs[:, 0]] - pos[self.pairs[:, 1]]
        d[:, self.axis] = 0.0
        return np.sqrt(np.einsum("ij,ij->i", d, d))

    def diameter(self, pos: np.ndarray) -> float:
        """Mean distance (m) between the pairs, in the plane normal to the load axis."""
        if self.pairs.size == 0:
            return float("nan")
        return float(np.mean(self.pair_distances(pos)))

    def __call__(self, sim) -> None:
        self.rows.append(self.sample(sim))

    def plate_forces(self) -> tuple[float, float]:
        """The compressive forces (N) on the top and the bottom plate, along the axis."""
        return float(self.top.force[self.axis]), float(-self.bottom.force[self.axis])

    def stress_of(self, ft: float, fb: float) -> float:
        """The stress (Pa): the mean of the plate forces ``ft``, ``fb`` (N) over the
        area."""
        return (ft + fb) / (2 * self.area)

    def stress(self) -> float:
        """The stress (Pa) now, as :meth:`sample` gives it, without the rest of a row."""
        return self.stress_of(*self.plate_forces())

    def heights(self, sim) -> tuple[float, float, float, float, float]:
        """``(z_top, z_bottom, o_top, o_bottom, h)`` (m): the plates' loading faces as the
        contact stage saw them, before this step moved them, their largest overlaps and
        the specimen height they give."""
        a = self.axis
        dt = sim.dt if sim.step_count > 0 else 0.0
        zt = self.z_top0 + self.top.offset[a] - self.top.velocity_at(sim.time)[a] * dt
        zb = self.z_bottom0 + self.bottom.offset[a] - self.bottom.velocity_at(sim.time)[a] * dt
        ot, ob = float(self.top.max_overlap), float(self.bottom.max_overlap)
        return zt, zb, ot, ob, zt - zb + ot + ob

    def strain(self, sim) -> float:
        """The axial strain now, as :meth:`sample` gives it."""
        return (self.h0 - self.heights(sim)[4]) / self.h0

    def radial_strain(self, sim) -> float:
        """The radial strain of the pairs now, as :meth:`sample` gives it (the first call
        of either takes the reference diameter)."""
        if self.d0 is None:
            return float(self.sample(sim)[self.columns.index("radial_strain")])
        dist = self.pair_distances(sim.state.pos)
        dia = float(np.mean(dist)) if dist.size else float("nan")
        return (dia - self.d0) / self.d0

    def sample(self, sim) -> np.ndarray:
        """The measures of the current step, in the order of ``self.columns`` (not kept)."""
        a = self.axis
        zt, zb, ot, ob, h = self.heights(sim)
        ft, fb = self.plate_forces()
        if self.gauge is None:
            self.gauge = gauge_layers(sim.state.pos, sim.state.radius, self.axis)
        lo, hi = self.gauge
        gauge = float(np.mean(sim.state.pos[hi, a]) - np.mean(sim.state.pos[lo, a])) \
            if lo.size and hi.size else float("nan")
        if not np.isfinite(self.gauge0):
            self.gauge0 = gauge
        dist = self.pair_distances(sim.state.pos)
        dia = float(np.mean(dist)) if dist.size else float("nan")
        if self.d0 is None:
            self.d0, self.d0_pairs = dia, dist
        counts = np.zeros(len(BOND_MODES), np.int64)
        for law in self.laws:
            counts += count_modes(law.mode)
        row = np.array([sim.step_count, sim.time, zt, zb, ft, fb, ot, ob, h,
                        (self.h0 - h) / self.h0, self.stress_of(ft, fb), ft / self.area,
                        fb / self.area, dia, (dia - self.d0) / self.d0, counts[1], counts[2],
                        counts[3], counts[4], counts[0],
                        self.top.n_contacts + self.bottom.n_contacts,
                        0 if self.contacts is None else self.contacts.n_particle_contacts,
                        (self.gauge0 - gauge) / self.gauge0 if self.gauge0 > 0
                        else float("nan")], float)
        return np.concatenate([row, (dist - self.d0_pairs) / self.d0_pairs])

    def arrays(self) -> dict[str, np.ndarray]:
        """The samples as named columns."""
        data = np.array(self.rows, float).reshape(-1, len(self.columns))
        return {c: data[:, k] for k, c in enumerate(self.columns)}

    @property
    def last(self) -> dict[str, float]:
        return dict(zip(self.columns, self.rows[-1].tolist()))
