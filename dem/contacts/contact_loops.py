"""The particle-particle and particle-wall contact loops, around a law's pair kernel.

This module is a template: its loops call a module-level ``kernel``, the law's jitted
pair kernel (see :mod:`dem.contacts.contact_engine` for the contract), which this file
does not define. :func:`dem.contacts.contact_engine.loops_for` compiles it once per
kernel: as a generated module file that imports the kernel by name, so numba caches the
compiled loops on disk like the rest of the package, or, for a kernel that cannot be
imported by name (defined in ``__main__`` or inside a function), from this source with
the kernel bound in, compiled afresh in each process.
"""

import math

import numba as nb

from dem.contacts.geometry import closest_on_tri, owns_contact
from dem.contacts.wall_normal import inward_normal
from dem.quaternion import cross

kernel = None  # replaced by the law's pair kernel in each compiled copy


def pp_loop(active, ci, cj, ov0, pos, vel, omega, radius, mass, material, nmat, params,
            hist, dt, out, overlap_out):
    touching = 0
    for a in nb.prange(active.shape[0]):
        b = active[a]
        i = ci[b]
        j = cj[b]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        dz = pos[j, 2] - pos[i, 2]
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        ri = radius[i]
        rj = radius[j]
        ov = ri + rj - dist
        oe = ov - ov0[b]  # effective overlap: the law's delta - delta_0
        if not oe > 0.0 or dist == 0.0:
            if overlap_out[b] != 0.0:  # it touched last step: its loads and history end
                for k in range(hist.shape[1]):
                    hist[b, k] = 0.0
                for k in range(12):
                    out[b, k] = 0.0
                overlap_out[b] = 0.0
            continue  # else they are zero already (see ContactEngine._rebuild)
        n = (dx / dist, dy / dist, dz / dist)
        ai = ri - 0.5 * ov
        aj = rj - 0.5 * ov
        wi = (omega[i, 0], omega[i, 1], omega[i, 2])
        wj = (omega[j, 0], omega[j, 1], omega[j, 2])
        ui = cross(wi, (ai * n[0], ai * n[1], ai * n[2]))
        uj = cross(wj, (-aj * n[0], -aj * n[1], -aj * n[2]))
        vr = (vel[i, 0] + ui[0] - vel[j, 0] - uj[0], vel[i, 1] + ui[1] - vel[j, 1] - uj[1],
              vel[i, 2] + ui[2] - vel[j, 2] - uj[2])
        vn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2]
        vt = (vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2])
        reff = ri * rj / (ri + rj)
        meff = mass[i] * mass[j] / (mass[i] + mass[j])
        row = material[i] * nmat + material[j]
        cp = (pos[i, 0] + ai * n[0], pos[i, 1] + ai * n[1], pos[i, 2] + ai * n[2])
        fn, ft, ti, tj = kernel(params, row, hist, b, oe, n, vn, vt, wi, wj, ri, rj,
                                reff, meff, dt, i, j, cp)
        fi = (-fn * n[0] + ft[0], -fn * n[1] + ft[1], -fn * n[2] + ft[2])
        mi = cross((ai * n[0], ai * n[1], ai * n[2]), fi)
        mj = cross((aj * n[0], aj * n[1], aj * n[2]), fi)  # (-aj n) x (-fi)
        for k in range(3):
            out[b, k] = fi[k]
            out[b, 3 + k] = mi[k] + ti[k]
            out[b, 6 + k] = -fi[k]
            out[b, 9 + k] = mj[k] + tj[k]
        overlap_out[b] = oe
        touching += 1
    return touching


def pw_loop(wp, wk, npl, plane_pt, plane_n, verts, faces, face_edges, edge_ptr,
            edge_tris, vert_ptr, vert_tris, prim_vel, prim_mat, pos, vel, omega, radius,
            mass, material, nmat, params, hist, dt, out, row0, cpoint, overlap_out):
    zero = (0.0, 0.0, 0.0)
    touching = 0
    for b in nb.prange(wp.shape[0]):
        p = wp[b]
        k = wk[b]
        x = (pos[p, 0], pos[p, 1], pos[p, 2])
        r = radius[p]
        ov = 0.0
        if k < npl:
            d = ((x[0] - plane_pt[k, 0]) * plane_n[k, 0] + (x[1] - plane_pt[k, 1])
                 * plane_n[k, 1] + (x[2] - plane_pt[k, 2]) * plane_n[k, 2])
            ov = r - d
            n = (-plane_n[k, 0], -plane_n[k, 1], -plane_n[k, 2])
            arm = d
        else:
            t = k - npl
            q, region = closest_on_tri(x, verts, faces, t)
            dvec = (q[0] - x[0], q[1] - x[1], q[2] - x[2])
            dist = math.sqrt(dvec[0] ** 2 + dvec[1] ** 2 + dvec[2] ** 2)
            if r - dist > 0.0 and owns_contact(
                    x, verts, faces, face_edges, edge_ptr, edge_tris, vert_ptr, vert_tris,
                    t, region):
                ov = r - dist
                if dist > 1e-12 * r:
                    n = (dvec[0] / dist, dvec[1] / dist, dvec[2] / dist)
                else:  # centre on the surface: push out along the face normal
                    n = inward_normal(verts, faces, t)
                arm = dist
            else:
                n = zero
                arm = 0.0
        if not ov > 0.0:
            for m in range(hist.shape[1]):
                hist[b, m] = 0.0
            for m in range(12):
                out[row0 + b, m] = 0.0
            overlap_out[b] = 0.0
            continue
        wi = (omega[p, 0], omega[p, 1], omega[p, 2])
        ui = cross(wi, (arm * n[0], arm * n[1], arm * n[2]))
        vr = (vel[p, 0] + ui[0] - prim_vel[k, 0], vel[p, 1] + ui[1] - prim_vel[k, 1],
              vel[p, 2] + ui[2] - prim_vel[k, 2])
        vn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2]
        vt = (vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2])
        row = material[p] * nmat + prim_mat[k]
        cp = (x[0] + arm * n[0], x[1] + arm * n[1], x[2] + arm * n[2])
        fn, ft, ti, _ = kernel(params, row, hist, b, ov, n, vn, vt, wi, zero, r, 0.0, r,
                               mass[p], dt, p, -1 - k, cp)
        fi = (-fn * n[0] + ft[0], -fn * n[1] + ft[1], -fn * n[2] + ft[2])
        mi = cross((arm * n[0], arm * n[1], arm * n[2]), fi)
        for m in range(3):
            out[row0 + b, m] = fi[m]
            out[row0 + b, 3 + m] = mi[m] + ti[m]
            out[row0 + b, 6 + m] = 0.0
            out[row0 + b, 9 + m] = 0.0
            cpoint[b, m] = cp[m]
        overlap_out[b] = ov
        touching += 1
    return touching
