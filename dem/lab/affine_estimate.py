"""The affine (Voigt) estimate of a bond fabric's elastic constants: every particle follows
the mean strain, with no rotation of its own, so each bond's stretch and shear follow from
its branch vector alone. An upper bound on the stiffness; the measured response falls
below it by what the particles' own (non-affine) relaxation gives.

Under an affine strain ``eps`` a bond of length ``L`` along ``n`` stretches by ``L n.eps.n``
and shears by ``L (eps n - n (n.eps.n))`` with both ends held against rotation, so it
stores ``L^2 [k_ax (n.eps.n)^2 + k_1 |eps n - n (n.eps.n)|^2] / 2``. For isotropic
directions and one ``k_ax``, ``k_1`` this gives ``nu = (k_ax - k_1) / (4 k_ax + k_1)``.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def affine_stiffness(positions: np.ndarray, i: np.ndarray, j: np.ndarray, k_ax, k_1,
                     volume: float) -> np.ndarray:
    """The 6 x 6 Voigt stiffness (Pa) of bonds ``(i, j)`` under an affine strain of the
    whole ``volume`` (m^3).

    ``positions`` (n, 3) m; ``i``, ``j`` the bonds' particle ids; ``k_ax``, ``k_1`` each
    bond's axial and transverse (both ends clamped) stiffness, N/m, per bond or one for
    all. Voigt order xx, yy, zz, yz, xz, xy, with engineering shear strains."""
    pos = np.asarray(positions, float)
    i, j = np.asarray(i, np.int64), np.asarray(j, np.int64)
    d = pos[j] - pos[i]
    L = np.linalg.norm(d, axis=1)
    if np.any(L <= 0.0) or not np.all(np.isfinite(L)):
        raise InputError("every bond must join two particles at distinct, finite positions")
    if not volume > 0.0:
        raise InputError(f"volume must be > 0 m^3 (got {volume})")
    k_ax = np.broadcast_to(np.asarray(k_ax, float), L.shape)
    k_1 = np.broadcast_to(np.asarray(k_1, float), L.shape)
    n = d / L[:, None]
    # the bond's end-to-end displacement per unit strain, one column per Voigt component:
    # u = L eps n; for engineering shears gamma = 2 eps_ab
    pairs = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))
    u = np.zeros((n.shape[0], 3, 6))
    for c, (a, b) in enumerate(pairs):  # six strain components, not a loop over bonds
        if a == b:
            u[:, a, c] = n[:, a]
        else:
            u[:, a, c] = 0.5 * n[:, b]
            u[:, b, c] = 0.5 * n[:, a]
    u *= L[:, None, None]
    un = np.einsum("bk,bkc->bc", n, u)  # the stretch per unit strain
    ut = u - n[:, :, None] * un[:, None, :]  # the transverse part
    C = (np.einsum("b,bc,bd->cd", k_ax, un, un)
         + np.einsum("b,bkc,bkd->cd", k_1, ut, ut))
    return C / volume


def axial_moduli(C: np.ndarray) -> tuple[float, float]:
    """Young's modulus along z (Pa) and Poisson's ratio (z loading, the mean of x and y)
    of the Voigt stiffness ``C`` (6 x 6, Pa)."""
    S = np.linalg.inv(np.asarray(C, float))
    return float(1.0 / S[2, 2]), float(-0.5 * (S[0, 2] + S[1, 2]) / S[2, 2])


__all__ = ["affine_stiffness", "axial_moduli"]
