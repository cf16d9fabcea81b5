"""Frame invariance: a deformed bond carried rigidly through the vertical keeps its forces.

The deformed bond (stretch, bending in both planes, twist) is rotated as a
rigid body about the global y axis, from 60 degrees one side of vertical to 60
degrees the other, in small steps with consistent velocities, calling the bond
law each step. Its local end forces must not change, and its global forces must
turn with the bond: no jump as it passes through the vertical, where the
thesis' "cross with global Z" frame rule is singular.
"""

from __future__ import annotations

import numpy as np

from ..contacts.timoshenko import TimoshenkoBond
from ..quaternion import quat_to_matrix, rotvec_to_quat
from ..state import ParticleState


def _qmul(a, b):
    w1, v1 = a[..., :1], a[..., 1:]
    w2, v2 = b[..., :1], b[..., 1:]
    return np.concatenate([w1 * w2 - np.sum(v1 * v2, -1, keepdims=True),
                           w1 * v2 + w2 * v1 + np.cross(v1, v2)], -1)


def sweep_through_vertical(formulation: str, steps: int = 480, half_angle: float = 60.0,
                           dt: float = 1e-6) -> dict:
    """Return the largest relative change of the local forces over the sweep, the largest
    relative misfit of the global forces against the rigidly turned initial ones, and the
    largest step-to-step change of the local forces."""
    L = 0.02
    th0 = np.radians(half_angle)
    x0 = np.array([np.sin(th0), 0.0, np.cos(th0)])
    st = ParticleState(np.array([[0.0, 0, 0], L * x0]), radius=0.004, density=2700.0)
    law = TimoshenkoBond(E=70e9, nu=0.3, radius=0.005, formulation=formulation,
                         breakable=False)
    law.bind(st, [0], [1])
    law.compute(st, dt, 0, 0.0)
    # deform B: stretch, transverse offsets, rotations about all three axes
    du = np.array([2e-7, 3e-7, -1e-7])
    rv = np.array([1e-4, -2e-4, 3e-4])
    st.pos[1] += du
    st.quat[1] = rotvec_to_quat(rv)
    st.vel[1] = du / dt
    st.omega[1] = rv / dt
    law.compute(st, dt, 1, dt)
    st.vel[:] = 0.0
    st.omega[:] = 0.0
    f0 = law.local_forces()[0].copy()
    g0 = law.out[0].copy()
    p0 = st.pos.copy()
    q0 = st.quat.copy()
    dphi = -2 * th0 / steps  # about +y: from +60 deg (x > 0) through vertical to -60 deg
    w = np.array([0.0, dphi / dt, 0.0])
    worst_local = worst_global = worst_jump = 0.0
    prev = f0
    for k in range(1, steps + 1):
        q = rotvec_to_quat(np.array([0.0, k * dphi, 0.0]))
        Rm = quat_to_matrix(q)
        new = p0 @ Rm.T
        st.vel[:] = (new - st.pos) / dt
        st.omega[:] = w
        st.pos[:] = new
        st.quat[:] = _qmul(np.broadcast_to(q, q0.shape), q0)
        law.compute(st, dt, k + 1, (k + 1) * dt)
        f = law.local_forces()[0]
        g = law.out[0]
        g_exp = np.concatenate([Rm @ g0[3 * m:3 * m + 3] for m in range(4)])
        worst_local = max(worst_local, np.max(np.abs(f - f0)) / np.max(np.abs(f0)))
        worst_global = max(worst_global, np.max(np.abs(g - g_exp)) / np.max(np.abs(g0)))
        worst_jump = max(worst_jump, np.max(np.abs(f - prev)) / np.max(np.abs(f0)))
        prev = f.copy()
    return {"local_change": worst_local, "global_misfit": worst_global,
            "largest_step_change": worst_jump, "final_angle_deg": np.degrees(th0 + steps * dphi)}
