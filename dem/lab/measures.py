"""Bulk measures of a uniaxial compression curve (spec section 9, thesis Section 4.2).

Plain functions of arrays, so they serve a live run, a CSV read back and a test
with a made-up curve alike. Strain is contraction positive, stress compression
positive (Pa), radial strain ``(D - D0) / D0`` expansion positive.

- ``f_c = max sigma``; ``eps_c`` the strain there;
- ``E_c(0.4) = 0.4 f_c / eps(0.4 f_c)`` on the ascending branch, the strain found
  by linear interpolation between the two samples around the first crossing;
- ``nu(0.4) = radial strain / eps`` at that same instant.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InputError
from ..validation import check_range


@dataclass(frozen=True)
class BulkProperties:
    """Bulk response of one test (SI units; fractions of the initial bond count).

    ``f_c`` (Pa), ``eps_c``, ``E_c04`` (Pa), ``nu04``, ``eps_04`` (strain at 0.4 f_c),
    ``broken_04``, ``broken_peak``, ``broken_end`` (fractions of bonds broken at
    0.4 f_c, at f_c and at the end), ``residual`` (stress at the end, Pa),
    ``tension_share`` (fraction of broken bonds that failed in tension).
    """

    f_c: float
    eps_c: float
    E_c04: float
    nu04: float
    eps_04: float
    broken_04: float = float("nan")
    broken_peak: float = float("nan")
    broken_end: float = float("nan")
    residual: float = float("nan")
    tension_share: float = float("nan")

    def as_dict(self) -> dict:
        return asdict(self)

    def table_row(self) -> dict[str, float]:
        """The thesis' units: MPa, GPa, percent."""
        return {"f_c (MPa)": self.f_c / 1e6, "eps_c": self.eps_c, "E_c(0.4) (GPa)":
                self.E_c04 / 1e9, "nu(0.4)": self.nu04, "broken at 0.4 f_c (%)":
                100 * self.broken_04, "broken at f_c (%)": 100 * self.broken_peak,
                "broken at end (%)": 100 * self.broken_end, "residual (MPa)":
                self.residual / 1e6, "tension share (%)": 100 * self.tension_share}


def _curve(strain, stress) -> tuple[np.ndarray, np.ndarray]:
    eps = np.asarray(strain, float)
    sig = np.asarray(stress, float)
    if eps.ndim != 1 or eps.shape != sig.shape or eps.size < 2:
        raise InputError(f"strain and stress must be 1-D of the same length >= 2; got "
                         f"{eps.shape} and {sig.shape}")
    if not np.all(np.isfinite(eps)) or not np.all(np.isfinite(sig)):
        raise InputError("strain and stress must be finite")
    return eps, sig


def peak(strain, stress) -> tuple[int, float, float]:
    """Index, ``f_c`` (Pa) and ``eps_c`` of the highest stress (first one if repeated)."""
    eps, sig = _curve(strain, stress)
    k = int(np.argmax(sig))
    return k, float(sig[k]), float(eps[k])


def crossing(strain, stress, level: float) -> tuple[float, int, float]:
    """First crossing of ``stress = level`` on the ascending branch (up to the peak).

    Returns ``(strain there, index of the sample at or above the level, weight)``
    where the crossing lies between samples ``k - 1`` and ``k`` at
    ``(1 - w) x[k-1] + w x[k]``; interpolate any other series the same way.
    """
    eps, sig = _curve(strain, stress)
    kp = int(np.argmax(sig))
    if not level <= sig[kp]:
        raise InputError(f"level = {level:g} is above the peak stress {sig[kp]:g}")
    above = np.flatnonzero(sig[:kp + 1] >= level)
    k = int(above[0])
    if k == 0:
        return float(eps[0]), 0, 1.0
    s0, s1 = sig[k - 1], sig[k]
    w = 1.0 if s1 == s0 else float((level - s0) / (s1 - s0))
    return float(eps[k - 1] + w * (eps[k] - eps[k - 1])), k, w


def _at(series, k: int, w: float) -> float:
    x = np.asarray(series, float)
    return float(x[k]) if k == 0 else float(x[k - 1] + w * (x[k] - x[k - 1]))


def bulk_properties(strain, stress, radial_strain=None, *, broken=None, n_bonds: int | None = None,
                    tension=None, fraction: float = 0.4) -> BulkProperties:
    """:class:`BulkProperties` of a curve.

    ``radial_strain`` (same length) gives ``nu``; ``broken`` (cumulative broken bonds
    per sample) with ``n_bonds`` gives the broken fractions, and ``tension`` (cumulative
    broken in tension) the tension share at the end. ``fraction`` of f_c (0.4 in the
    thesis) sets where the secant modulus and Poisson's ratio are read.
    """
    check_range("fraction", fraction, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    eps, sig = _curve(strain, stress)
    kp, fc, eps_c = peak(eps, sig)
    if not fc > 0:
        raise InputError(f"the stress never rises above zero (peak {fc:g} Pa): the plates "
                         "did not load the specimen")
    e04, k, w = crossing(eps, sig, fraction * fc)
    E = fraction * fc / e04 if e04 > 0 else float("nan")
    nu = float("nan")
    if radial_strain is not None:
        rad = np.asarray(radial_strain, float)
        if rad.shape != eps.shape:
            raise InputError(f"radial_strain has shape {rad.shape}; strain has {eps.shape}")
        nu = _at(rad, k, w) / e04 if e04 > 0 else float("nan")
    b04 = bp = be = ts = float("nan")
    if broken is not None:
        br = np.asarray(broken, float)
        if br.shape != eps.shape:
            raise InputError(f"broken has shape {br.shape}; strain has {eps.shape}")
        if n_bonds:
            b04, bp, be = _at(br, k, w) / n_bonds, br[kp] / n_bonds, br[-1] / n_bonds
        if tension is not None and br[-1] > 0:
            ts = float(np.asarray(tension, float)[-1] / br[-1])
    return BulkProperties(fc, eps_c, float(E), float(nu), e04, float(b04), float(bp),
                          float(be), float(sig[-1]), ts)


def summarise(rows: list[BulkProperties]) -> dict[str, tuple[float, float]]:
    """Mean and coefficient of variation (%) of each property over several runs."""
    out = {}
    for key in rows[0].table_row():
        v = np.array([r.table_row()[key] for r in rows], float)
        m = float(np.mean(v))
        cov = float(100 * np.std(v, ddof=1) / abs(m)) if v.size > 1 and m != 0 else float("nan")
        out[key] = (m, cov)
    return out
