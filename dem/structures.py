"""Builders for bonded structures: beams and columns, portal frames, rings, plate grids.

Each returns a :class:`Structure`: particle positions, bond end lists per
named group (so groups can get different bond properties) and named particle
sets (supports, load points). Explicit bond lists go straight to
:meth:`dem.Simulation.add_bonds` for anything else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .validation import check_positive, check_range


@dataclass
class Structure:
    """Positions (m), bond groups ``name -> (i, j)`` and particle sets ``name -> ids``."""

    positions: np.ndarray
    bonds: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    nodes: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.positions.shape[0]

    def all_bonds(self) -> tuple[np.ndarray, np.ndarray]:
        i = np.concatenate([b[0] for b in self.bonds.values()])
        j = np.concatenate([b[1] for b in self.bonds.values()])
        return i, j


def _unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    n = np.linalg.norm(v)
    if n == 0:
        raise ValueError("direction must be a non-zero vector")
    return v / n


def line(n: int, length: float, direction=(1.0, 0.0, 0.0), start=(0.0, 0.0, 0.0)) -> Structure:
    """``n`` particles evenly spaced over ``length`` (m), bonded in sequence.

    Nodes: ``start``, ``end``, ``middle`` (the central particle, odd ``n``).
    """
    if int(n) < 2:
        raise ValueError(f"n = {n} is outside the allowed range [2, inf) for a line")
    check_positive("length", length)
    d = _unit(direction)
    s = np.linspace(0.0, length, int(n))
    pos = np.asarray(start, float)[None, :] + s[:, None] * d[None, :]
    i = np.arange(n - 1)
    st = Structure(pos, {"line": (i, i + 1)},
                   {"start": np.array([0]), "end": np.array([n - 1])})
    if n % 2 == 1:
        st.nodes["middle"] = np.array([n // 2])
    return st


def portal_frame(height: float, span: float, n_column: int = 2, n_beam: int = 2) -> Structure:
    """Two columns of ``height`` (m) on fixed bases at ``x = 0`` and ``x = span``, joined at
    their tops by a beam; in the x-z plane. ``n_column``/``n_beam`` particles per member
    (joints shared). Bond groups ``columns`` and ``beam``; nodes ``bases``, ``B`` (top of the
    first column), ``C`` (top of the second).
    """
    check_positive("height", height)
    check_positive("span", span)
    nc, nbm = int(n_column), int(n_beam)
    if nc < 2 or nbm < 2:
        raise ValueError("n_column and n_beam must be at least 2")
    zc = np.linspace(0.0, height, nc)
    col1 = np.column_stack([np.zeros(nc), np.zeros(nc), zc])
    col2 = np.column_stack([np.full(nc, span), np.zeros(nc), zc])
    xb = np.linspace(0.0, span, nbm)[1:-1]
    beam = np.column_stack([xb, np.zeros(xb.size), np.full(xb.size, height)])
    pos = np.vstack([col1, col2, beam])
    c1 = np.arange(nc)
    c2 = nc + np.arange(nc)
    bm = np.concatenate([[c1[-1]], 2 * nc + np.arange(xb.size), [c2[-1]]])
    ci = np.concatenate([c1[:-1], c2[:-1]])
    cj = np.concatenate([c1[1:], c2[1:]])
    return Structure(pos, {"columns": (ci, cj), "beam": (bm[:-1], bm[1:])},
                     {"bases": np.array([c1[0], c2[0]]), "B": np.array([c1[-1]]),
                      "C": np.array([c2[-1]])})


def ring(n: int, radius: float, center=(0.0, 0.0, 0.0)) -> Structure:
    """``n`` particles on a circle of ``radius`` (m) in the x-y plane, bonded in a closed loop.

    Nodes ``A`` (+y), ``B`` (+x), ``C`` (-y), ``D`` (-x) exist when ``n`` is a multiple of 4.
    """
    if int(n) < 3:
        raise ValueError(f"n = {n} is outside the allowed range [3, inf) for a ring")
    check_positive("radius", radius)
    th = np.pi / 2 - 2 * np.pi * np.arange(n) / n
    pos = np.asarray(center, float)[None, :] + radius * np.column_stack(
        [np.cos(th), np.sin(th), np.zeros(n)])
    i = np.arange(n)
    st = Structure(pos, {"ring": (i, (i + 1) % n)}, {})
    if n % 4 == 0:
        st.nodes.update({"A": np.array([0]), "B": np.array([n // 4]),
                         "C": np.array([n // 2]), "D": np.array([3 * n // 4])})
    return st


def plate_grid(a: float, b: float, ea: int, eb: int) -> Structure:
    """A rectangular grid of ``(ea+1) x (eb+1)`` particles over ``a x b`` (m) in the x-y
    plane, bonded along x and y (thesis Section 7.1.3). Bond groups ``x`` and ``y``;
    nodes ``edges`` (all boundary particles), ``corners``, ``interior``, ``centre``
    (even ``ea`` and ``eb``).
    """
    check_positive("a", a)
    check_positive("b", b)
    ea, eb = int(ea), int(eb)
    if ea < 1 or eb < 1:
        raise ValueError("ea and eb must be at least 1")
    xs = np.linspace(-a / 2, a / 2, ea + 1)
    ys = np.linspace(-b / 2, b / 2, eb + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pos = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    idx = np.arange(X.size).reshape(ea + 1, eb + 1)
    bx = (idx[:-1, :].ravel(), idx[1:, :].ravel())
    by = (idx[:, :-1].ravel(), idx[:, 1:].ravel())
    edge = np.zeros_like(idx, bool)
    edge[0, :] = edge[-1, :] = edge[:, 0] = edge[:, -1] = True
    nodes = {
        "edges": idx[edge],
        "edges_x": np.concatenate([idx[0, :], idx[-1, :]]),  # edges at x = -a/2, +a/2
        "edges_y": np.concatenate([idx[:, 0], idx[:, -1]]),
        "corners": np.array([idx[0, 0], idx[0, -1], idx[-1, 0], idx[-1, -1]]),
        "interior": idx[~edge],
    }
    if ea % 2 == 0 and eb % 2 == 0:
        nodes["centre"] = np.array([idx[ea // 2, eb // 2]])
    return Structure(pos, {"x": bx, "y": by}, nodes)


def plate_bond_properties(E_plate: float, nu_plate: float, thickness: float,
                          spacing: float) -> tuple[float, float]:
    """Bond radius (m) and modulus (Pa) that give a grid of spacing ``spacing`` (m) the
    flexural rigidity and axial stiffness of the plate strip it replaces (thesis 7.9-7.10):
    ``r_b = t / sqrt(3 (1 - nu^2))``, ``E_b = E t spacing / (pi r_b^2)``.
    """
    check_positive("E_plate", E_plate)
    check_range("nu_plate", nu_plate, -1.0, 0.5, low_inclusive=False, high_inclusive=False)
    check_positive("thickness", thickness)
    check_positive("spacing", spacing)
    rb = thickness / np.sqrt(3.0 * (1.0 - nu_plate**2))
    Eb = E_plate * thickness * spacing / (np.pi * rb**2)
    return float(rb), float(Eb)
