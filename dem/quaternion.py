"""Unit-quaternion and small 3-vector helpers compiled with numba.

Quaternions are stored as ``(w, x, y, z)``; a quaternion ``q`` maps body
coordinates to global ones: ``v_global = rotate(q, v_body)``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Helpers that divide are inlined by numba (``inline="always"``), so a division follows
# the caller's error model (a kernel with error_model="numpy" gets inf, not a raise).
# Division-free ones are plain calls (``_CALL``): LLVM inlines them all the same, at equal
# speed and to the same bits, while each compiles once rather than being re-typed at
# every call site (which made the bond kernels' first compile seconds longer:
# benchmarks/cold_start.py).
_JIT = dict(cache=True, inline="always")
_CALL = dict(cache=True)

# Kernels pass quaternions and vectors as tuples: no heap allocation per call.


@nb.njit(**_CALL)
def qmul(a, b):
    """Hamilton product ``a * b`` of two quaternions."""
    return (
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    )


@nb.njit(**_CALL)
def qconj(a):
    """Conjugate (inverse of a unit quaternion)."""
    return (a[0], -a[1], -a[2], -a[3])


@nb.njit(**_CALL)
def qrotate(q, v):
    """Rotate the 3-vector ``v`` by the unit quaternion ``q``."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return (
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    )


@nb.njit(**_CALL)
def qrotate_inv(q, v):
    """Rotate ``v`` by the inverse of the unit quaternion ``q``."""
    return qrotate((q[0], -q[1], -q[2], -q[3]), v)


@nb.njit(**_JIT)
def qexp(rv):
    """Unit quaternion of the rotation vector ``rv`` (axis times angle, rad)."""
    th = math.sqrt(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2])
    if th > 1e-8:
        s = math.sin(0.5 * th) / th
    else:
        s = 0.5 - th * th / 48.0
    return (math.cos(0.5 * th), s * rv[0], s * rv[1], s * rv[2])


@nb.njit(**_JIT)
def qlog(q):
    """Rotation vector (rad) of the unit quaternion ``q``, angle in [0, pi]."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    if w < 0.0:  # same rotation, shortest angle
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    if s > 1e-8:
        f = 2.0 * math.atan2(s, w) / s
    else:
        f = 2.0 / w * (1.0 + s * s / (3.0 * w * w))
    return (f * x, f * y, f * z)


@nb.njit(**_JIT)
def qnormalize(q):
    """Return ``q`` scaled to unit length."""
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


@nb.njit(**_JIT)
def perpendicular(a):
    """A unit vector perpendicular to the unit vector ``a``."""
    ax, ay, az = abs(a[0]), abs(a[1]), abs(a[2])
    if ax <= ay and ax <= az:
        p = (0.0, a[2], -a[1])
    elif ay <= az:
        p = (-a[2], 0.0, a[0])
    else:
        p = (a[1], -a[0], 0.0)
    n = math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
    return (p[0] / n, p[1] / n, p[2] / n)


@nb.njit(**_JIT)
def qfrom_two_vectors(a, b):
    """Smallest rotation taking unit vector ``a`` onto unit vector ``b``."""
    d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    if d < -1.0 + 1e-14:  # antiparallel: half turn about a perpendicular axis
        p = perpendicular(a)
        return (0.0, p[0], p[1], p[2])
    return qnormalize(
        (
            1.0 + d,
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        )
    )


@nb.njit(**_JIT)
def qpow_half(q):
    """Square root of a unit quaternion (half the rotation, shortest path)."""
    return qexp(scale(qlog(q), 0.5))


@nb.njit(**_CALL)
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@nb.njit(**_CALL)
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@nb.njit(**_CALL)
def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@nb.njit(**_CALL)
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@nb.njit(**_JIT)
def norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) (numpy, vectorised)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r = np.empty(q.shape[:-1] + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - w * z)
    r[..., 0, 2] = 2 * (x * z + w * y)
    r[..., 1, 0] = 2 * (x * y + w * z)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - w * x)
    r[..., 2, 0] = 2 * (x * z - w * y)
    r[..., 2, 1] = 2 * (y * z + w * x)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def quat_to_rotvec(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) of unit quaternions (..., 4) (numpy, vectorised)."""
    q = np.array(q, dtype=float)
    sign = np.where(q[..., :1] < 0, -1.0, 1.0)
    q = q * sign
    s = np.linalg.norm(q[..., 1:], axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(s > 1e-12, 2.0 * np.arctan2(s, q[..., 0]) / np.maximum(s, 1e-300),
                     2.0 / q[..., 0])
    return q[..., 1:] * f[..., None]


def rotvec_to_quat(rv: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) of rotation vectors (..., 3) (numpy, vectorised)."""
    rv = np.asarray(rv, dtype=float)
    th = np.linalg.norm(rv, axis=-1)
    out = np.empty(rv.shape[:-1] + (4,))
    out[..., 0] = np.cos(0.5 * th)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(th > 1e-12, np.sin(0.5 * th) / np.maximum(th, 1e-300), 0.5 - th**2 / 48)
    out[..., 1:] = rv * s[..., None]
    return out
