"""Kirchhoff theory of rectangular plates: centre deflection under a central point load or a
uniform load, for edges simply supported or clamped (thesis Section 7.1.3.3, Table 7.4).

The plate is ``a x b`` (m), flexural rigidity ``D = E t^3 / (12 (1 - nu^2))``. The pair of
edges ``x = 0, a`` and the pair ``y = -b/2, b/2`` are each ``"ss"`` or ``"fixed"``.

- At least one pair simply supported: Levy's single series (Timoshenko and
  Woinowsky-Krieger, 1959, Sections 30 and 45): ``w = sum_m Y_m(y) sin(m pi x / a)``,
  each ``Y_m`` solved exactly from the mode's ordinary differential equation.
- All four edges clamped: Timoshenko's superposition (Section 44): the simply supported
  plate plus edge moments on all four edges, each edge's moment a sine series whose
  amplitudes are solved from zero slope along both edges.

The homogeneous solutions are written with decaying exponentials
(``exp(-k y)``, ``k y exp(-k y)``, ``exp(-k (c - y))``, ``k (c - y) exp(-k (c - y))``),
so a mode of any order is well conditioned.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..validation import check_positive, check_range

EDGES = ("ss", "fixed")
LOADS = ("point", "uniform")


def rigidity(E: float, nu: float, t: float) -> float:
    """Flexural rigidity ``E t^3 / (12 (1 - nu^2))`` (N m)."""
    return E * t**3 / (12.0 * (1.0 - nu**2))


def _basis(k: float, c: float, y: float) -> np.ndarray:
    """Values and first three y-derivatives (rows) of the four homogeneous solutions (columns)
    of ``Y'''' - 2 k^2 Y'' + k^4 Y = 0`` on ``[0, c]``; derivative ``n`` is scaled by
    ``k^-n``."""
    out = np.empty((4, 4))
    for col, (s, yy) in enumerate(((1.0, y), (-1.0, c - y))):
        e = np.exp(-k * yy)
        z = k * yy
        # f = e^{-z}, g = z e^{-z}; d/dy of f(c - y) flips the sign of odd derivatives
        f = np.array([e, -e, e, -e])
        g = np.array([z * e, (1 - z) * e, (z - 2) * e, (3 - z) * e])
        sign = np.array([1.0, s, 1.0, s])
        out[:, 2 * col] = f * sign
        out[:, 2 * col + 1] = g * sign
    return out


def _mode(k: float, c: float, edge: str, centre_shear: float = 0.0, particular: float = 0.0,
          edge_moment: float = 0.0, D: float = 1.0) -> np.ndarray:
    """Coefficients of one even Levy mode on ``0 <= y <= c``: ``Y'(0) = 0``,
    ``Y'''(0) = centre_shear / D`` (half a line load's jump), and at ``y = c`` either
    ``Y = 0, Y' = 0`` (fixed) or ``Y = 0, -D Y'' = edge_moment`` (ss); ``particular`` is a
    constant added to ``Y`` (a uniform load's ``q_m / (D k^4)``)."""
    b0, bc = _basis(k, c, 0.0), _basis(k, c, c)
    A = np.vstack([b0[1], b0[3], bc[0], bc[1] if edge == "fixed" else bc[2]])
    rhs = np.array([0.0, centre_shear / (D * k**3), -particular,
                    0.0 if edge == "fixed" else -edge_moment / (D * k**2)])
    return np.linalg.solve(A, rhs)


def _values(k: float, c: float, coef: np.ndarray, y) -> np.ndarray:
    """``Y`` at ``|y|`` (``|y| <= c``) for the homogeneous part with coefficients ``coef``."""
    y = np.abs(np.asarray(y, float))
    e0, e1 = np.exp(-k * y), np.exp(-k * (c - y))
    return (coef[0] * e0 + coef[1] * k * y * e0 + coef[2] * e1
            + coef[3] * k * (c - y) * e1)


def _load_mode(m: int, a: float, c: float, edge: str, load: str, D: float):
    """Mode ``m`` of a unit load (point at the centre or uniform, N or N/m^2) on a plate
    simply supported at ``x = 0, a``: (coefficients, particular constant)."""
    k = m * np.pi / a
    if load == "point":  # P delta(x - a/2) as a line load along y = 0: amplitude 2/a
        return _mode(k, c, edge, centre_shear=np.sin(m * np.pi / 2) / a, D=D), 0.0
    qm = 4.0 / (m * np.pi)
    part = qm / (D * k**4)
    return _mode(k, c, edge, particular=part, D=D), part


def levy_centre(a: float, b: float, D: float, load: str, y_edges: str, modes: int = 2000
                ) -> float:
    """Centre deflection (m) per unit load of a plate simply supported at ``x = 0, a`` with
    the edges ``y = +-b/2`` ``y_edges``: Levy's series over odd ``m`` up to ``2 modes - 1``."""
    c = b / 2.0
    w = 0.0
    for m in range(1, 2 * modes, 2):
        coef, part = _load_mode(m, a, c, y_edges, load, D)
        w += (_basis(m * np.pi / a, c, 0.0)[0] @ coef + part) * np.sin(m * np.pi / 2)
    return float(w)


def clamped_centre(a: float, b: float, D: float, load: str, edge_modes: int = 40,
                   load_modes: int = 400, quad: int = 600) -> float:
    """Centre deflection (m) per unit load of the plate clamped on all four edges.

    The simply supported plate under the load, plus moments ``sum F_m sin(m pi x / a)`` on
    ``y = +-b/2`` and ``sum G_n sin(n pi (y + b/2) / b)`` on ``x = 0, a`` (odd ``m, n`` up to
    ``2 edge_modes - 1``); ``F`` and ``G`` make the slope vanish along ``y = b/2`` and
    ``x = a`` (the other two edges follow by symmetry), projected on the same sines."""
    c, h = b / 2.0, a / 2.0
    ms = np.arange(1, 2 * edge_modes, 2)
    xg, wg = np.polynomial.legendre.leggauss(quad)

    xq, yq = h * (1 + xg), c * xg  # Gauss points on 0 <= x <= a and -c <= y <= c
    # (2/a) int_0^a f sin(m pi x / a) dx and (2/b) int_{-c}^{c} f sin(n pi (y + c) / b) dy
    proj_x = (2 / a) * h * np.sin(np.outer(ms, xq) * np.pi / a) * wg
    proj_y = (2 / b) * c * np.sin(np.outer(ms, yq + c) * np.pi / b) * wg

    n_e = ms.size
    # slope of each unit-moment mode along its own edge, and its trace on the other edge
    Fmode = [_mode(m * np.pi / a, c, "ss", edge_moment=1.0, D=D) for m in ms]
    Gmode = [_mode(n * np.pi / b, h, "ss", edge_moment=1.0, D=D) for n in ms]
    M = np.zeros((2 * n_e, 2 * n_e))
    for i, m in enumerate(ms):
        k = m * np.pi / a
        M[i, i] = _basis(k, c, c)[1] @ Fmode[i] * k  # w_y on y = c from F_m
        # w_x on x = a from F_m: (m pi / a) cos(m pi) Y_m(y)
        M[n_e:, i] = proj_y @ (-k * _values(k, c, Fmode[i], yq))
    for j, n in enumerate(ms):
        k = n * np.pi / b
        M[n_e + j, n_e + j] = _basis(k, h, h)[1] @ Gmode[j] * k
        # w_y on y = c from G_n: (n pi / b) cos(n pi) X_n(x - a/2)
        M[:n_e, n_e + j] = proj_x @ (-k * _values(k, h, Gmode[j], xq - h))
    rhs = np.zeros(2 * n_e)
    w0 = 0.0
    for m in range(1, 2 * load_modes, 2):
        k = m * np.pi / a
        coef, part = _load_mode(m, a, c, "ss", load, D)
        w0 += (_basis(k, c, 0.0)[0] @ coef + part) * np.sin(m * np.pi / 2)
        if m <= ms[-1]:
            rhs[(m - 1) // 2] -= _basis(k, c, c)[1] @ coef * k
        rhs[n_e:] -= proj_y @ (-k * (_values(k, c, coef, yq) + part))
    sol = np.linalg.solve(M, rhs)
    F, G = sol[:n_e], sol[n_e:]
    w = w0
    for i, m in enumerate(ms):
        w += F[i] * (_basis(m * np.pi / a, c, 0.0)[0] @ Fmode[i]) * np.sin(m * np.pi / 2)
        w += G[i] * (_basis(m * np.pi / b, h, 0.0)[0] @ Gmode[i]) * np.sin(m * np.pi / 2)
    return float(w)


def centre_deflection(a: float, b: float, E: float, nu: float, t: float, load: str,
                      magnitude: float, x_edges: str = "fixed", y_edges: str = "fixed",
                      ) -> float:
    """Centre deflection (m, along the load) of a Kirchhoff plate ``a x b`` (m) of modulus
    ``E`` (Pa), Poisson's ratio ``nu`` and thickness ``t`` (m) under a central point load of
    ``magnitude`` N (``load="point"``) or a uniform ``magnitude`` N/m^2 (``"uniform"``);
    ``x_edges`` are the edges ``x = 0, a``, ``y_edges`` the edges ``y = +-b/2``."""
    for name, v in (("a", a), ("b", b), ("E", E), ("t", t)):
        check_positive(name, v)
    check_range("nu", nu, -1.0, 0.5, low_inclusive=False, high_inclusive=False)
    if load not in LOADS:
        raise InputError(f"load = {load!r} is not one of {LOADS}")
    for name, v in (("x_edges", x_edges), ("y_edges", y_edges)):
        if v not in EDGES:
            raise InputError(f"{name} = {v!r} is not one of {EDGES}")
    D = rigidity(E, nu, t)
    if x_edges == "ss":
        unit = levy_centre(a, b, D, load, y_edges)
    elif y_edges == "ss":
        unit = levy_centre(b, a, D, load, x_edges)
    else:
        unit = clamped_centre(a, b, D, load)
    return unit * magnitude
