"""Explicit central-difference (leapfrog) integration with non-viscous damping.

Velocities live at half steps: ``v(t+dt/2) = v(t-dt/2) + dt F(t)/m`` and
``x(t+dt) = x(t) + dt v(t+dt/2)``; rotations the same with the scalar inertia
of a sphere, and the orientation is advanced by the exact rotation
``exp(omega dt)`` and kept a unit quaternion (by series below a hundredth of a radian
per step, so the usual step costs no sine or cosine).

Global non-viscous damping (spec section 7) acts per degree of freedom:
``F_d = -iota |F| sign(v)``.
"""

from __future__ import annotations

import math

import numba as nb

from .jit import serial_and_parallel
from .quaternion import qexp, qmul, qnormalize

_SERIES_H2 = 1e-4  # series for exp while (angle / 2)^2 < 1e-4: error below 3e-21


@nb.njit(cache=True, inline="always")
def _qexp_step(wx, wy, wz, w2, dt):
    """``exp`` of the rotation vector ``omega dt`` (unit quaternion) given ``w2 = |omega|^2``:
    the Taylor series of ``cos(h)`` and ``sin(h) / h`` in ``h^2`` (``h`` the half angle)
    while ``h^2 < _SERIES_H2``, where the first term left out is below 3e-21; the
    trigonometric form beyond."""
    h2 = 0.25 * w2 * dt * dt
    if h2 < _SERIES_H2:
        c = 1.0 - h2 * (0.5 - h2 * (1.0 / 24.0 - h2 * (1.0 / 720.0)))
        s = 0.5 * dt * (1.0 - h2 * (1.0 / 6.0 - h2 * (1.0 / 120.0 - h2 * (1.0 / 5040.0))))
        return (c, s * wx, s * wy, s * wz)
    return qexp((wx * dt, wy * dt, wz * dt))


def _leapfrog_impl(pos, vel, omega, quat, force, torque, inv_mass, inv_inertia, radius,
                   fixed, prescribed, dt, iota):
    """Advance one step; return (max over particles of max(|v|, |w| r)^2, non-finite count)."""
    n = pos.shape[0]
    vmax2 = 0.0
    nonfinite = 0
    for p in nb.prange(n):
        for k in range(3):
            if fixed[p, k]:
                vel[p, k] = prescribed[p, k]
            else:
                f = force[p, k]
                if iota > 0.0:
                    v = vel[p, k]
                    if v > 0.0:
                        f -= iota * abs(f)
                    elif v < 0.0:
                        f += iota * abs(f)
                vel[p, k] += dt * f * inv_mass[p]
            pos[p, k] += dt * vel[p, k]
        for k in range(3):
            if fixed[p, 3 + k]:
                omega[p, k] = prescribed[p, 3 + k]
            else:
                m = torque[p, k]
                if iota > 0.0:
                    w = omega[p, k]
                    if w > 0.0:
                        m -= iota * abs(m)
                    elif w < 0.0:
                        m += iota * abs(m)
                omega[p, k] += dt * m * inv_inertia[p]
        wx = omega[p, 0]
        wy = omega[p, 1]
        wz = omega[p, 2]
        w2 = wx * wx + wy * wy + wz * wz
        if w2 > 0.0:
            q = qnormalize(qmul(_qexp_step(wx, wy, wz, w2, dt),
                                (quat[p, 0], quat[p, 1], quat[p, 2], quat[p, 3])))
            for k in range(4):
                quat[p, k] = q[k]
        v2 = vel[p, 0] ** 2 + vel[p, 1] ** 2 + vel[p, 2] ** 2
        s2 = max(v2, w2 * radius[p] * radius[p])
        if not math.isfinite(s2 + pos[p, 0] + pos[p, 1] + pos[p, 2]):
            nonfinite += 1
        else:
            vmax2 = max(vmax2, s2)
    return vmax2, nonfinite


leapfrog_serial, leapfrog_parallel = serial_and_parallel(_leapfrog_impl)


@nb.njit(cache=True)
def nonfinite_particles(pos, vel, omega, force, torque):
    """Indices of particles with a non-finite position, velocity (or squared speed) or load."""
    n = pos.shape[0]
    out = []
    for p in range(n):
        s = 0.0
        for k in range(3):
            s += pos[p, k] + vel[p, k] * vel[p, k] + omega[p, k] * omega[p, k]
            s += force[p, k] + torque[p, k]
        if not math.isfinite(s):
            out.append(p)
    return out


@nb.njit(cache=True)
def kinetic_energy_sum(mass, vel, inertia, omega):
    """Translational plus rotational kinetic energy (J) of spheres: ``sum 1/2 m |v|^2 +
    1/2 I |w|^2`` in one pass."""
    e = 0.0
    for p in range(mass.shape[0]):
        v2 = vel[p, 0] * vel[p, 0] + vel[p, 1] * vel[p, 1] + vel[p, 2] * vel[p, 2]
        w2 = omega[p, 0] * omega[p, 0] + omega[p, 1] * omega[p, 1] + omega[p, 2] * omega[p, 2]
        e += mass[p] * v2 + inertia[p] * w2
    return 0.5 * e
