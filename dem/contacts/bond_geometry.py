"""Bond geometry shared by every bonded law: end frames, the co-rotated bond frame and
rotation vectors, compiled for use inside bond kernels (inlined).

A bond keeps the offsets ``qea``, ``qeb`` of its initial frame from each particle's
orientation (:func:`initial_frames`). Its *co-rotated frame* at any time is the mean of
both end frames (the particles' rotations times those offsets) turned by the smallest
rotation that takes its first axis onto the current chord: a total, frame-invariant
measure, valid for large rotations. The end rotations relative to that frame
(:func:`qlog_general` of ``conj(rr) t_a``) are the bending and twisting deformations.

The fast helpers are branch-free (selects only) so that a bond loop vectorises; the rare
cases they do not cover (an antiparallel frame map, a relative rotation above 0.089 rad)
are flagged to the callers, whose general path uses the very same arithmetic where both
apply.
"""

from __future__ import annotations

import math

import numba as nb

from ..quaternion import norm, qconj, qfrom_two_vectors, qmul, qrotate, scale

E1 = (1.0, 0.0, 0.0)
E2 = (0.0, 1.0, 0.0)
SERIES_T2 = 2.0e-3  # series qlog while tan^2(angle/2) < 2e-3 (angle < 0.089 rad): error < 1e-17


@nb.njit(cache=True, inline="always")
def qunit(q):
    """``q`` scaled to unit length (one square root, one division)."""
    r = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] * r, q[1] * r, q[2] * r, q[3] * r)


@nb.njit(cache=True, inline="always")
def qsqrt(q):
    """Square root of a unit quaternion, shortest path, trig-free: ``unit(1 + q)`` with
    ``q`` first flipped to ``w >= 0`` (the same rotation as ``qexp(qlog(q) / 2)``)."""
    s = -1.0 if q[0] < 0.0 else 1.0
    return qunit((1.0 + s * q[0], s * q[1], s * q[2], s * q[3]))


@nb.njit(cache=True, inline="always")
def qalign(a, b):
    """Smallest rotation taking unit ``a`` onto unit ``b`` (not antiparallel: see
    :func:`qalign_ok`)."""
    d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return qunit((1.0 + d, a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]))


@nb.njit(cache=True, inline="always")
def qalign_ok(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] >= -1.0 + 1e-14


@nb.njit(cache=True, inline="always")
def qlog_series(q):
    """Rotation vector (rad) of a unit quaternion by the series of ``atan(t)/t`` (valid
    while the second return, ``tan^2`` of half the angle, is below ``SERIES_T2``)."""
    s = -1.0 if q[0] < 0.0 else 1.0
    w, x, y, z = s * q[0], s * q[1], s * q[2], s * q[3]
    iw = 1.0 / w
    t2 = (x * x + y * y + z * z) * (iw * iw)
    # atan(t)/t = 1 - t^2/3 + t^4/5 - ... - t^10/11; the first term left out, t^12/13 < 1e-17
    f = 2.0 * iw * (1.0 - t2 * (1.0 / 3.0 - t2 * (0.2 - t2 * (1.0 / 7.0 - t2 * (
        1.0 / 9.0 - t2 * (1.0 / 11.0))))))
    return (f * x, f * y, f * z), t2


@nb.njit(cache=True, inline="always")
def qlog_general(q):
    """Rotation vector (rad) of a unit quaternion, any angle in [0, pi]."""
    v, t2 = qlog_series(q)
    if t2 < SERIES_T2:
        return v
    s = -1.0 if q[0] < 0.0 else 1.0
    w, x, y, z = s * q[0], s * q[1], s * q[2], s * q[3]
    n = math.sqrt(x * x + y * y + z * z)
    f = 2.0 * math.atan2(n, w) / n
    return (f * x, f * y, f * z)


@nb.njit(cache=True, inline="always")
def corot_frame(b, bi, bj, pos, quat, qea, qeb, general):
    """Co-rotated frame of bond ``b``: ``(ok, rr, ta, tb, l)``, the frame quaternion, both
    end frames and the chord length (m); ``ok`` is False where the frame map is
    antiparallel (handled only when ``general``)."""
    a = bi[b]
    c = bj[b]
    ta, tb, qm = end_frames((quat[a, 0], quat[a, 1], quat[a, 2], quat[a, 3]),
                             (quat[c, 0], quat[c, 1], quat[c, 2], quat[c, 3]),
                             (qea[b, 0], qea[b, 1], qea[b, 2], qea[b, 3]),
                             (qeb[b, 0], qeb[b, 1], qeb[b, 2], qeb[b, 3]))
    return corot_align(b, bi, bj, pos, qm, ta, tb, general)


@nb.njit(cache=True, inline="always")
def end_frames(qa, qb, ea, eb):
    """``(ta, tb, qm)``: both end frames (particle rotations ``qa``, ``qb`` times the bond's
    end offsets ``ea``, ``eb``) and their mean rotation."""
    ta = qmul(qa, ea)
    tb = qmul(qb, eb)
    return ta, tb, qmul(ta, qsqrt(qmul(qconj(ta), tb)))


@nb.njit(cache=True, inline="always")
def midpoint_frame(ta, tb, chord):
    """``(rr, l)``: the co-rotated frame of a bond with end frames ``ta``, ``tb`` (as
    :func:`corot_frame`, any rotation) and the chord length (m), with the mean rotation
    taken as the normalised sum ``unit(t_a + t_b)`` (the geodesic midpoint, the same
    rotation as ``t_a sqrt(t_a^-1 t_b)`` in fewer operations; the last bits may differ)."""
    s = -1.0 if ta[0] * tb[0] + ta[1] * tb[1] + ta[2] * tb[2] + ta[3] * tb[3] < 0.0 else 1.0
    qm = qunit((ta[0] + s * tb[0], ta[1] + s * tb[1], ta[2] + s * tb[2], ta[3] + s * tb[3]))
    _, rr, l = align_to_chord(qm, chord, True)
    return rr, l


@nb.njit(cache=True, inline="always")
def axis_frame(ta, tb, chord):
    """``(R, l)``: a bond frame that needs no end rotations, as a row-major 9-tuple whose
    columns are the unit ``chord`` ``x`` and two axes ``y``, ``z`` across it, and the chord
    length (m). ``y`` is the mean of the end frames' (``ta``, ``tb``: each particle's
    rotation times the bond's end offset) second axes made normal to the chord: it turns
    with a rigid rotation of the pair and with their mean spin about the chord, so loads
    kept in this frame stay objective; it costs two square roots where
    :func:`corot_frame` costs four."""
    ya = qrotate(ta, E2)
    yb = qrotate(tb, E2)
    l = math.sqrt(chord[0] * chord[0] + chord[1] * chord[1] + chord[2] * chord[2])
    il = 1.0 / l
    x = (chord[0] * il, chord[1] * il, chord[2] * il)
    y0, y1, y2 = ya[0] + yb[0], ya[1] + yb[1], ya[2] + yb[2]
    d = y0 * x[0] + y1 * x[1] + y2 * x[2]
    y0, y1, y2 = y0 - d * x[0], y1 - d * x[1], y2 - d * x[2]
    iy = 1.0 / math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
    y = (y0 * iy, y1 * iy, y2 * iy)
    z = (x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0])
    return (x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]), l


@nb.njit(cache=True, inline="always")
def rotation_matrix(q):
    """The 3x3 rotation of unit quaternion ``q`` as a 9-tuple, row major."""
    w, x, y, z = q
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


@nb.njit(cache=True, inline="always")
def mat_vec(r, v):
    """``R v`` for a row-major 9-tuple ``R``."""
    return (r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
            r[6] * v[0] + r[7] * v[1] + r[8] * v[2])


@nb.njit(cache=True, inline="always")
def mat_t_vec(r, v):
    """``R^T v`` for a row-major 9-tuple ``R``."""
    return (r[0] * v[0] + r[3] * v[1] + r[6] * v[2], r[1] * v[0] + r[4] * v[1] + r[7] * v[2],
            r[2] * v[0] + r[5] * v[1] + r[8] * v[2])


@nb.njit(cache=True, inline="always")
def corot_align(b, bi, bj, pos, qm, ta, tb, general):
    """Second half of :func:`corot_frame`: turn the mean frame ``qm`` onto the chord."""
    a = bi[b]
    c = bj[b]
    chord = (pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2])
    ok, rr, l = align_to_chord(qm, chord, general)
    return ok, rr, ta, tb, l


@nb.njit(cache=True, inline="always")
def align_to_chord(qm, chord, general):
    """``(ok, rr, l)``: the frame ``qm`` turned by the smallest rotation that takes its
    first axis onto the ``chord`` (m), and the chord length ``l`` (m)."""
    l = norm(chord)
    x = scale(chord, 1.0 / l)
    e = qrotate(qm, E1)
    ok = qalign_ok(e, x)
    if general and not ok:
        qal = qfrom_two_vectors(e, x)
    else:
        qal = qalign(e, x)
    return ok, qunit(qmul(qal, qm)), l




@nb.njit(cache=True)
def initial_frames(bi, bj, pos, quat, qframe, qea, qeb):
    e1 = (1.0, 0.0, 0.0)
    for b in range(bi.shape[0]):
        a = bi[b]
        c = bj[b]
        chord = (pos[c, 0] - pos[a, 0], pos[c, 1] - pos[a, 1], pos[c, 2] - pos[a, 2])
        x = scale(chord, 1.0 / norm(chord))
        q = qfrom_two_vectors(e1, x)
        qa = qmul(qconj((quat[a, 0], quat[a, 1], quat[a, 2], quat[a, 3])), q)
        qb = qmul(qconj((quat[c, 0], quat[c, 1], quat[c, 2], quat[c, 3])), q)
        for m in range(4):
            qframe[b, m] = q[m]
            qea[b, m] = qa[m]
            qeb[b, m] = qb[m]




@nb.njit(cache=True)
def mean_frames(bi, bj, pos, quat, qea, qeb, out):
    """The co-rotated frame of every bond (the kernel's general path), into ``out``."""
    for b in range(bi.shape[0]):
        _, rr, _, _, _ = corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
        for m in range(4):
            out[b, m] = rr[m]
