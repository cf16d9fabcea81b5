"""Geometrically non-linear reference solutions, computed by solving the beam BVPs.

- :func:`cantilever_tip_load`: a planar cantilever with a tip force of fixed
  direction, perpendicular to its initial axis, as a geometrically exact
  (Reissner) beam: bending ``M = EI kappa``, and optionally axial
  ``N = EA eps`` and shear ``V = GA gamma / f_s`` compliance. With both off
  it is Euler's elastica (Bisshopp and Drucker, 1945).
- :func:`pinched_ring`: a thin circular ring pinched by two opposite forces,
  as an inextensible, unshearable elastica over a quarter ring with the
  symmetry conditions at the load point and the side point.

Both use :func:`scipy.integrate.solve_bvp` to a relative tolerance of 1e-10.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp


@dataclass
class CantileverSolution:
    tip_deflection: float  # transverse, along the load (m)
    axial_shortening: float  # along the initial axis (m)
    tip_rotation: float  # rad


def cantilever_tip_load(P: float, L: float, EI: float, EA: float = np.inf,
                        GA_over_fs: float = np.inf, n: int = 400) -> CantileverSolution:
    """Tip deflection, shortening and rotation of a cantilever under a transverse tip force.

    State along the arc length ``s`` of the undeformed axis: ``x, y`` (position),
    ``theta`` (section rotation) and ``m`` (bending moment). The section force is
    the tip force ``P`` (along global y) everywhere; in the section frame it gives
    ``N = P sin(theta)`` and ``V = P cos(theta)``.
    """
    inv_ea = 0.0 if not np.isfinite(EA) else 1.0 / EA
    inv_gas = 0.0 if not np.isfinite(GA_over_fs) else 1.0 / GA_over_fs

    def rhs(s, y):
        x, yy, th, m = y
        eps = P * np.sin(th) * inv_ea
        gam = P * np.cos(th) * inv_gas
        dx = (1 + eps) * np.cos(th) - gam * np.sin(th)
        dy = (1 + eps) * np.sin(th) + gam * np.cos(th)
        return np.vstack([dx, dy, m / EI, -P * dx])

    def bc(ya, yb):
        return np.array([ya[0], ya[1], ya[2], yb[3]])

    s = np.linspace(0.0, L, n)
    # linear solution as the initial guess
    guess = np.zeros((4, n))
    guess[0] = s
    guess[1] = P * s**2 * (3 * L - s) / (6 * EI)
    guess[2] = P * (2 * L * s - s**2) / (2 * EI)
    guess[3] = P * (L - s)
    sol = solve_bvp(rhs, bc, s, guess, tol=1e-10, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(f"cantilever BVP did not converge: {sol.message}")
    end = sol.sol(L)
    return CantileverSolution(float(end[1]), float(L - end[0]), float(end[2]))


@dataclass
class RingSolution:
    horizontal_change: float  # change of the diameter across the unloaded points (m)
    vertical_change: float  # change of the loaded diameter (m), negative when pinched


def pinched_ring(W: float, R: float, EI: float, n: int = 400) -> RingSolution:
    """Diameter changes of a thin ring (radius R) pinched by forces W at its top and bottom.

    Quarter ring from the loaded point A (top) clockwise to the side point B,
    arc length ``s`` in ``[0, pi R / 2]``; ``theta`` is the tangent angle
    (0 at A, ``-pi/2`` at B by symmetry). Each half carries ``W/2`` vertically;
    the moment ``m(s) = m_A - (W/2) x(s)`` with ``m_A`` unknown, found from the
    symmetry condition at B. Curvature ``theta' = -1/R + m / EI``.
    """
    Ls = 0.5 * np.pi * R

    def rhs(s, y, p):
        x, yy, th = y
        m = p[0] - 0.5 * W * x
        return np.vstack([np.cos(th), np.sin(th), -1.0 / R + m / EI])

    def bc(ya, yb, p):
        return np.array([ya[0], ya[1], ya[2], yb[2] + 0.5 * np.pi])

    s = np.linspace(0.0, Ls, n)
    phi = s / R
    guess = np.vstack([R * np.sin(phi), R * (np.cos(phi) - 1.0), -phi])
    mA0 = W * R * (0.5 - 1.0 / np.pi)  # linear thin-ring moment at the load point
    sol = solve_bvp(rhs, bc, s, guess, p=[mA0], tol=1e-10, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(f"ring BVP did not converge: {sol.message}")
    xb, yb, _ = sol.sol(Ls)
    return RingSolution(2.0 * (xb - R), 2.0 * (-yb - R))
