"""Chapter 4 diagnostics of a compression test (thesis Section 4.6): the secant modulus
and Poisson's ratio against strain (Figure 4.16), the bonds per particle (Figure 4.10),
the orientation of the bonds to the loading axis (Figure 4.22) and the bulk properties
against the accepted ranges of Table 4.7.

Plain functions of arrays (strain contraction positive, stress compression positive,
Pa) plus their plots.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.figures import pyplot, save_figure
from .measures import BulkProperties

#: Table 4.7's accepted ranges for normal-weight concrete (Section 4.2: Mindess et al.
#: 2003; Mehta and Monteiro 1993; Neville and Brooks 1987): (low, high) in the thesis'
#: units, and the key of :meth:`BulkProperties.table_row` each applies to.
TABLE_4_7 = {"f_c (MPa)": (10.0, 70.0), "eps_c": (0.002, 0.003),
             "E_c(0.4) (GPa)": (14.0, 42.0), "nu(0.4)": (0.15, 0.20)}
#: The thesis' run 3 (Table 4.7's "DEM simulated" column)
TABLE_4_7_THESIS = {"f_c (MPa)": 30.54, "eps_c": 0.00122, "E_c(0.4) (GPa)": 28.47,
                    "nu(0.4)": 0.1956}


def _series(strain, other, name: str) -> tuple[np.ndarray, np.ndarray]:
    eps = np.asarray(strain, float)
    y = np.asarray(other, float)
    if eps.ndim != 1 or eps.shape != y.shape:
        raise InputError(f"strain and {name} must be 1-D of the same length; got {eps.shape} "
                         f"and {y.shape}")
    return eps, y


def secant_modulus(strain, stress) -> np.ndarray:
    """``sigma / eps`` (Pa) at each sample; NaN where the strain is not positive."""
    eps, sig = _series(strain, stress, "stress")
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(eps > 0, sig / eps, np.nan)


def poisson_ratio(strain, radial_strain) -> np.ndarray:
    """``radial strain / eps`` at each sample (expansion positive); NaN where the strain is
    not positive."""
    eps, rad = _series(strain, radial_strain, "radial_strain")
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(eps > 0, rad / eps, np.nan)


def bonds_per_particle(n: int, i, j) -> np.ndarray:
    """Bonds of each of ``n`` particles given the bond ends ``i``, ``j``."""
    i = np.asarray(i, np.int64).ravel()
    j = np.asarray(j, np.int64).ravel()
    if i.shape != j.shape:
        raise InputError(f"i and j must have the same length; got {i.size} and {j.size}")
    if i.size and (min(i.min(), j.min()) < 0 or max(i.max(), j.max()) >= n):
        raise InputError(f"bond ends must lie in [0, {n - 1}]")
    return np.bincount(i, minlength=n) + np.bincount(j, minlength=n)


def bond_inclination(positions, i, j) -> np.ndarray:
    """Angle of each bond to the loading (z) axis, degrees in [0, 90]."""
    pos = np.asarray(positions, float)
    d = pos[np.asarray(j, np.int64)] - pos[np.asarray(i, np.int64)]
    length = np.linalg.norm(d, axis=1)
    if np.any(length <= 0):
        raise InputError("a bond joins two particles at the same position")
    return np.degrees(np.arccos(np.clip(np.abs(d[:, 2]) / length, 0.0, 1.0)))


#: Edges (degrees) of the inclination bins of :func:`inclination_shares`
INCLINATION_BINS = np.arange(0.0, 91.0, 10.0)


def inclination_shares(positions, i, j) -> np.ndarray:
    """Share of the bonds ``i``-``j`` in each 10-degree bin of inclination to the axis."""
    incl = bond_inclination(positions, i, j)
    return np.histogram(incl, bins=INCLINATION_BINS)[0] / max(incl.size, 1)


class OrientationAtPeak:
    """A simulation operation (``sim.add_operation(op, every)``) that keeps the inclination
    shares of the intact bonds at the highest stress seen so far (thesis Figure 4.22).

    ``stress`` is a function of the simulation returning the axial stress (Pa), e.g.
    ``lambda sim: test.stress_now(sim)``; ``law`` the bonded law (``i``, ``j``,
    ``intact``)."""

    def __init__(self, stress, law) -> None:
        self.stress = stress
        self.law = law
        self.peak = -np.inf
        self.step = -1
        self._at_peak: tuple[np.ndarray, np.ndarray] | None = None  # positions, intact
        self._shares: np.ndarray | None = None

    def __call__(self, sim) -> None:
        s = float(self.stress(sim))
        if s > self.peak:  # each check on a rising curve: copies, the shares when asked
            self.peak, self.step = s, int(sim.step_count)
            self._at_peak = (sim.state.pos.copy(), np.array(self.law.intact, bool))
            self._shares = None

    @property
    def shares(self) -> np.ndarray:
        """Share of the intact bonds in each 10-degree bin of inclination at the peak (NaN
        before the first call)."""
        if self._shares is None:
            if self._at_peak is None:
                return np.full(INCLINATION_BINS.size - 1, np.nan)
            pos, keep = self._at_peak
            self._shares = inclination_shares(pos, self.law.i[keep], self.law.j[keep])
        return self._shares


def plot_bond_orientation(before, at_peak, path: str | Path, *,
                          title: str = "Bond inclination to the loading axis (thesis "
                                       "Figure 4.22)") -> Path:
    """Shares of the bonds in each 10-degree bin of inclination before loading and (intact
    bonds) at the peak, beside the isotropic shares ``cos(a) - cos(b)``."""
    b = np.asarray(before, float)
    p = np.asarray(at_peak, float)
    n = INCLINATION_BINS.size - 1
    if b.shape != (n,) or p.shape != (n,):
        raise InputError(f"before and at_peak must each hold {n} shares (10-degree bins)")
    mid = 0.5 * (INCLINATION_BINS[:-1] + INCLINATION_BINS[1:])
    iso = [isotropic_inclination_share(lo, hi) for lo, hi in
           zip(INCLINATION_BINS[:-1], INCLINATION_BINS[1:])]
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.bar(mid - 2.2, 100 * b, width=4.2, color="C0", label="before loading")
    ax.bar(mid + 2.2, 100 * p, width=4.2, color="C3", label="intact at the peak")
    ax.plot(mid, 100 * np.asarray(iso), "k_", ms=14, mew=1.5, label="isotropic")
    ax.set_xticks(INCLINATION_BINS)
    ax.set_xlabel("inclination to the loading axis (degrees; 0 = along it)")
    ax.set_ylabel("bonds (%)")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="upper left")
    return save_figure(fig, path)


def isotropic_inclination_share(low: float, high: float) -> float:
    """Share of isotropically oriented bonds inclined between ``low`` and ``high`` degrees
    to the axis: ``cos(low) - cos(high)`` (uniform on the sphere)."""
    return float(np.cos(np.radians(low)) - np.cos(np.radians(high)))


def accepted_ranges(bulk: BulkProperties) -> list[dict]:
    """Table 4.7: each property, ours, the thesis' run 3, the accepted range and whether
    ours lies inside it."""
    row = bulk.table_row()
    out = []
    for key, (lo, hi) in TABLE_4_7.items():
        v = row[key]
        out.append({"property": key, "ours": v, "thesis": TABLE_4_7_THESIS[key], "low": lo,
                    "high": hi, "inside": bool(lo <= v <= hi)})
    return out


def format_table_4_7(bulk: BulkProperties) -> str:
    """Table 4.7 as text: ours, the thesis' run 3, the accepted range, inside or not."""
    head = f"{'property':<16}{'ours':>10}{'thesis':>10}{'accepted':>16}  inside"
    lines = ["Table 4.7: bulk properties against the accepted ranges", head, "-" * len(head)]
    for r in accepted_ranges(bulk):
        rng = f"{r['low']:g}-{r['high']:g}"
        lines.append(f"{r['property']:<16}{r['ours']:10.4g}{r['thesis']:10.4g}{rng:>16}  "
                     f"{'yes' if r['inside'] else 'no'}")
    return "\n".join(lines)


def plot_secant_and_poisson(strain, stress, radial_strain, path: str | Path, *,
                            title: str = "Secant modulus and Poisson's ratio against strain "
                                         "(thesis Figure 4.16)") -> Path:
    """Secant modulus (GPa, left axis) and Poisson's ratio (right axis) against strain, up
    to the peak and past it, with the peak marked."""
    eps, sig = _series(strain, stress, "stress")
    E = secant_modulus(eps, sig)
    nu = poisson_ratio(eps, radial_strain)
    kp = int(np.argmax(sig))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    keep = eps > 0.02 * eps[kp]  # the first samples divide noise by a near-zero strain
    ax.plot(1e3 * eps[keep], E[keep] / 1e9, color="C0", lw=1.6, label="secant modulus")
    ax.set_xlabel("axial strain (x 1e-3)")
    ax.set_ylabel("secant modulus sigma/eps (GPa)", color="C0")
    ax2 = ax.twinx()
    ax2.plot(1e3 * eps[keep], nu[keep], color="C1", lw=1.4, label="Poisson's ratio")
    ax2.set_ylabel("Poisson's ratio (radial / axial strain)", color="C1")
    before = keep & (np.arange(eps.size) <= kp) & np.isfinite(nu)
    top = 1.2 * float(np.max(nu[before])) if np.any(before) else 0.5
    ax2.set_ylim(0.0, max(0.5, top))  # the pre-peak range; dilation past the peak runs off
    ax.axvline(1e3 * eps[kp], color="0.5", ls=":", lw=0.8)
    ax.text(1e3 * eps[kp], 0.02, " peak", transform=ax.get_xaxis_transform(), fontsize=8)
    ax.set_ylim(0.0, None)
    ax.set_title(title)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower left", fontsize=8)
    return save_figure(fig, path)


def plot_radial_pairs(strain, stress, pair_strains, path: str | Path, *,
                      radial_strain=None,
                      title: str = "Radial strain of each sampling pair (thesis Figure 4.17)"
                      ) -> Path:
    """Each pair's radial strain against axial strain, the peak marked, with the bulk
    radial strain (from the pairs' mean diameter, what ``nu`` uses) when given;
    ``pair_strains`` is ``(samples, pairs)``."""
    eps, sig = _series(strain, stress, "stress")
    pr = np.asarray(pair_strains, float)
    if pr.ndim != 2 or pr.shape[0] != eps.size or pr.shape[1] == 0:
        raise InputError(f"pair_strains must be (samples = {eps.size}, pairs >= 1); got "
                         f"{pr.shape}")
    kp = int(np.argmax(sig))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for k in range(pr.shape[1]):
        ax.plot(1e3 * eps, 1e3 * pr[:, k], lw=1.0, label=f"pair {k + 1}")
    if radial_strain is not None:
        _, rad = _series(strain, radial_strain, "radial_strain")
        ax.plot(1e3 * eps, 1e3 * rad, color="k", lw=2.0, ls="--",
                label="from the mean diameter (used for nu)")
    ax.axvline(1e3 * eps[kp], color="0.5", ls=":", lw=0.8)
    ax.text(1e3 * eps[kp], 0.95, " peak", transform=ax.get_xaxis_transform(), fontsize=8)
    before = np.arange(eps.size) <= kp
    top = float(np.max(pr[before])) if np.any(before) else 0.0
    ax.set_ylim(min(0.0, float(np.min(pr[before]))) * 1e3 * 1.2, max(top * 1e3 * 3, 0.5))
    ax.set_xlabel("axial strain (x 1e-3, from plate travel)")
    ax.set_ylabel("radial strain (D - D0) / D0 (x 1e-3)")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


#: Mean bonds per particle of the thesis' reference specimen (Section 4.5, eta = 1.2)
THESIS_BONDS_PER_PARTICLE = 9.58


def plot_bonds_per_particle(counts, path: str | Path, *,
                            thesis_mean: float | None = THESIS_BONDS_PER_PARTICLE,
                            title: str = "Bonds per particle (thesis Figure 4.10)") -> Path:
    """Histogram of the bonds per particle, with its mean and the thesis' (``None``: not
    drawn)."""
    c = np.asarray(counts, np.int64)
    if c.ndim != 1 or c.size == 0 or np.any(c < 0):
        raise InputError("counts must be a non-empty 1-D array of non-negative integers")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    edges = np.arange(c.max() + 2) - 0.5
    ax.hist(c, bins=edges, weights=np.full(c.size, 100.0 / c.size), color="C0",
            edgecolor="white")
    ax.axvline(c.mean(), color="k", ls="--", lw=1.0, label=f"mean {c.mean():.2f}")
    if thesis_mean is not None:
        ax.axvline(thesis_mean, color="C3", ls=":", lw=1.2,
                   label=f"thesis reference mean {thesis_mean:g}")
    ax.set_xlabel("bonds per particle")
    ax.set_ylabel("particles (%)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


__all__ = ["INCLINATION_BINS", "TABLE_4_7", "TABLE_4_7_THESIS", "THESIS_BONDS_PER_PARTICLE",
           "OrientationAtPeak", "accepted_ranges", "bond_inclination", "bonds_per_particle",
           "format_table_4_7", "inclination_shares", "isotropic_inclination_share",
           "plot_bond_orientation", "plot_bonds_per_particle", "plot_radial_pairs",
           "plot_secant_and_poisson",
           "poisson_ratio", "secant_modulus"]


def plot_initial_moduli(curves: dict[str, tuple], path: str | Path, *, upto: float,
                        title: str = "The start of loading at two loading rates (thesis "
                                     "Figure 4.18)") -> Path:
    """Secant modulus (GPa, top) and Poisson's ratio (bottom) against strain up to
    ``upto``, one line per curve; ``curves``: label -> ``(strain, stress, radial_strain)``
    (Pa)."""
    plt = pyplot()
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    for k, (label, (strain, stress, radial)) in enumerate(curves.items()):
        eps, sig = _series(strain, stress, "stress")
        keep = (eps > 0.02 * upto) & (eps <= upto)
        ax.plot(1e3 * eps[keep], secant_modulus(eps, sig)[keep] / 1e9, color=f"C{k}",
                lw=1.3, label=label)
        ax2.plot(1e3 * eps[keep], poisson_ratio(eps, radial)[keep], color=f"C{k}", lw=1.3,
                 label=label)
    ax.set_ylabel("secant modulus sigma/eps (GPa)")
    ax.set_ylim(0.0, None)
    ax.set_title(title)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    ax2.set_ylabel("Poisson's ratio (radial / axial strain)")
    ax2.set_xlabel("axial strain (x 1e-3: plate travel less the plates' largest overlaps)")
    ax2.set_ylim(0.0, None)
    ax2.grid(alpha=0.3)
    return save_figure(fig, path)
