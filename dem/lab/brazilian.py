"""Brazilian (splitting tensile) test of a disc between two plates (thesis Section 7.2.1).

The disc is packed with its axis along z and turned so that the axis lies along y;
the plates load it along z across a diameter. With the loaded "area" set to
``pi D t / 2`` the compression scene's stress *is* the splitting tensile stress of
EN 12390-6, ``f_ct = 2 P / (pi D t)``, so the whole of
:class:`~dem.lab.CompressionTest` (plates, monitor, stop criteria, outputs) serves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..packing import CylinderMould, Packing
from ..validation import check_positive
from .compression import CompressionTest
from .parameters import BondedMaterial
from .result import CompressionResult
from .stopping import StopCriteria


def disc_on_edge(packing: Packing) -> Packing:
    """The disc of a z-axis cylinder packing turned so that its axis lies along y
    (a right-handed quarter turn about x), centred at its middle."""
    m = packing.mould
    if not isinstance(m, CylinderMould):
        raise TypeError("a Brazilian disc needs a CylinderMould packing")
    c = m.base + np.array([0.0, 0.0, 0.5 * m.height])
    p = packing.positions - c
    turned = np.column_stack([p[:, 0], -p[:, 2], p[:, 1]])  # (x, y, z) -> (x, -z, y)
    return Packing(np.ascontiguousarray(turned), packing.radii.copy(), m, packing.report,
                   packing.seed, packing.packer, packing.parameters)


@dataclass
class BrazilianResult:
    """Peak load ``P`` (N), splitting strength ``f_ct`` (Pa) and the full test result."""

    diameter: float
    thickness: float
    P_max: float
    f_ct: float
    result: CompressionResult

    def summary(self) -> str:
        bm = self.result.info["broken_by_mode"]
        tot = max(sum(bm.values()), 1)
        return (f"disc {1e3 * self.diameter:.0f} x {1e3 * self.thickness:.0f} mm: P_max "
                f"{self.P_max / 1e3:.2f} kN, f_ct = 2P/(pi D t) = {self.f_ct / 1e6:.2f} MPa; "
                f"broken bonds {100 * self.result.bulk.broken_end:.1f} % ("
                + ", ".join(f"{m} {100 * n / tot:.0f} %" for m, n in bm.items() if n) + ")")


def brazilian_test(packing: Packing, material: BondedMaterial | None = None, *,
                   stop: StopCriteria | None = None, progress=None,
                   sample_every: int = 50) -> BrazilianResult:
    """Split the disc of ``packing`` (a z-axis :class:`CylinderMould` packing)."""
    m = packing.mould
    disc = disc_on_edge(packing)
    D, t = check_positive("disc diameter", m.diameter), check_positive("disc thickness",
                                                                        m.height)
    area = math.pi * float(D) * float(t) / 2.0
    test = CompressionTest(disc, material or BondedMaterial.reference(), area=area,
                           sample_every=sample_every)
    res = test.run(stop or StopCriteria(post_peak=0.5, max_strain=0.01), progress=progress)
    return BrazilianResult(float(D), float(t), res.bulk.f_c * area, res.bulk.f_c, res)
