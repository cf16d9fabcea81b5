"""A textbook plane-frame stiffness solver (3 dofs per node), the independent reference
for the portal frame: exact linear answers for frames of Timoshenko members under
nodal loads, including axial shortening of every member."""

from __future__ import annotations

import numpy as np


def member_stiffness(E, G, A, I, L, fs):
    """Local 6x6 stiffness, dofs (u1, w1, phi1, u2, w2, phi2), Timoshenko bending."""
    phi = 12 * E * I * fs / (G * A * L**2)
    a = E * A / L
    b = E * I / ((1 + phi) * L**3)
    k = np.zeros((6, 6))
    k[0, 0] = k[3, 3] = a
    k[0, 3] = k[3, 0] = -a
    k[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = b * np.array([
        [12, 6 * L, -12, 6 * L],
        [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
        [-12, -6 * L, 12, -6 * L],
        [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
    ])
    return k


def solve_frame(nodes, members, fixed, loads):
    """Nodal displacements (n, 3): (u, w, phi) in the plane.

    ``nodes`` (n, 2) coordinates; ``members`` list of (i, j, E, G, A, I, fs);
    ``fixed`` list of (node, dof); ``loads`` dict (node, dof) -> value.
    """
    nodes = np.asarray(nodes, float)
    n = len(nodes)
    K = np.zeros((3 * n, 3 * n))
    for i, j, E, G, A, I, fs in members:
        d = nodes[j] - nodes[i]
        L = np.hypot(*d)
        c, s = d / L
        T = np.zeros((6, 6))
        r = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
        T[:3, :3] = T[3:, 3:] = r
        ke = T.T @ member_stiffness(E, G, A, I, L, fs) @ T
        dofs = [3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2]
        K[np.ix_(dofs, dofs)] += ke
    F = np.zeros(3 * n)
    for (node, dof), v in loads.items():
        F[3 * node + dof] += v
    fixed_dofs = {3 * node + dof for node, dof in fixed}
    free = np.array([k for k in range(3 * n) if k not in fixed_dofs])
    u = np.zeros(3 * n)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], F[free])
    return u.reshape(n, 3)
