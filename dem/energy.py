"""Energy accounting of a run: work of the loads against energy stored and dissipated.

:class:`EnergyBalance` is attached to a :class:`~dem.Simulation` as an operation run after
every step. With leapfrog velocities at half steps, ``v+ = v- + dt (F + F_d)/m`` gives, per
free degree of freedom, ``m (v+^2 - v-^2)/2 = dt (F + F_d) (v- + v+)/2`` exactly, so each
force's work is accumulated with the mean velocity ``(v- + v+)/2``:

- ``work_loads``: point loads, gravity and any non-bond stage (contacts) on free dofs, plus
  what the supports do on fixed or prescribed dofs (the reaction ``-F`` times the
  prescribed velocity);
- ``dissipated``: the non-viscous damping force ``-iota |F| sign(v-)`` (spec section 7);
- ``work_bonds``: the bond forces (minus the change of the bond elastic energy, if the
  bonds were exactly conservative).

- ``released``: the elastic energy a bond held when it broke (co-rotational bonds).

The balance ``work_loads = delta kinetic + delta bond elastic + dissipated + released`` then
holds up to the time quadrature of the bond energy; :meth:`EnergyBalance.error` reports what
is left, relative to the work of the loads. Contacts and walls are loads here: their work
is measured at the particles, so what a platen's contact springs store or its contact
damping dissipates is already outside ``work_loads`` (:func:`contact_energy` estimates the
contact springs' share, for information). Units are joules throughout.
"""

from __future__ import annotations

from types import SimpleNamespace

import numba as nb
import numpy as np

from .contacts.timoshenko import TimoshenkoBond, _corot_frame, _qlog_general
from .gather import build_csr, gather
from .quaternion import qconj, qmul, rotvec_to_quat


@nb.njit(cache=True)
def _corot_energy(bi, bj, pos, quat, L0, k, qea, qeb, bowing, mask):
    """Elastic energy (J) of co-rotational TBBM bonds from their deformations: axial
    ``k_ax e^2/2``, torsion ``k_to (th_ax - th_bx)^2/2`` and, per bending plane,
    ``(k3 (th_a^2 + th_b^2) + 2 k4 th_a th_b)/2`` (the forces are its gradient), summed
    over the bonds where ``mask`` is True."""
    u = 0.0
    for b in range(bi.shape[0]):
        if not mask[b]:
            continue
        _, rr, ta, tb, l = _corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
        rrc = qconj(rr)
        tha = _qlog_general(qmul(rrc, ta))
        thb = _qlog_general(qmul(rrc, tb))
        ext = l - L0[b]
        if bowing:
            ext += L0[b] / 30.0 * (2.0 * tha[1] * tha[1] - tha[1] * thb[1]
                                   + 2.0 * thb[1] * thb[1] + 2.0 * tha[2] * tha[2]
                                   - tha[2] * thb[2] + 2.0 * thb[2] * thb[2])
        dt = tha[0] - thb[0]
        u += 0.5 * (k[b, 0] * ext * ext + k[b, 1] * dt * dt
                    + k[b, 4] * (tha[1] ** 2 + thb[1] ** 2 + tha[2] ** 2 + thb[2] ** 2)
                    + 2.0 * k[b, 5] * (tha[1] * thb[1] + tha[2] * thb[2]))
    return u


def _complementary_energy(law: TimoshenkoBond) -> float:
    """Elastic energy (J) of TBBM bonds from their local end forces (any formulation): with
    end A clamped, the end-B loads of each plane against the 2x2 stiffness of end B."""
    f = law.local_forces()[law.intact]
    k = law.k[law.intact]
    kax, kto, k1, k2, k3 = k[:, 0], k[:, 1], k[:, 2], k[:, 3], k[:, 4]
    det = k1 * k3 - k2 * k2
    # plane x-y: (F_by, M_bz) against [[k1, -k2], [-k2, k3]]; x-z: (F_bz, M_by), [[k1, k2],
    # [k2, k3]]; quadratic forms of the inverses
    fy, mz, fz, my = f[:, 7], f[:, 11], f[:, 8], f[:, 10]
    bend = (k3 * fy * fy + 2 * k2 * fy * mz + k1 * mz * mz
            + k3 * fz * fz - 2 * k2 * fz * my + k1 * my * my) / det
    return float(0.5 * np.sum(f[:, 6] ** 2 / kax + f[:, 9] ** 2 / kto + bend))


def bond_energy(law, state, mask=None) -> float:
    """Elastic energy (J) stored in one bonded law's intact bonds (or, co-rotational only,
    in the bonds of ``mask`` whether intact or not: the energy a breaking bond releases).

    TBBM co-rotational: from the deformations (exact for its forces); TBBM incremental:
    from the local end forces. Other laws: their own ``elastic_energy(state)`` if they have
    one, else ``NotImplementedError``.
    """
    if isinstance(law, TimoshenkoBond):
        if law.formulation == "corotational":
            return float(_corot_energy(law.i, law.j, state.pos, state.quat, law.L0, law.k,
                                       law.qea, law.qeb, law.bowing,
                                       law.intact if mask is None else mask))
        if mask is not None:
            raise NotImplementedError("released energy needs the co-rotational formulation")
        return _complementary_energy(law)
    fn = getattr(law, "elastic_energy", None)
    if fn is None:
        raise NotImplementedError(f"no elastic energy for bond law {type(law).__name__}")
    return float(fn(state))


def contact_energy(sim) -> float:
    """Elastic energy (J) in the touching non-bonded contacts, estimated for Hertz normal
    contacts as ``2/5 F_n delta`` (exact for the elastic Hertz force; the damping part of
    ``F_n`` and the tangential spring are not separated, so this is an estimate)."""
    u = 0.0
    st = sim.state
    for law in sim.contact_laws:
        if getattr(law, "_engine", None) is None:
            continue
        i, j, ov, f = law.contacts()
        if len(ov):
            d = st.pos[j] - st.pos[i]
            n = d / np.linalg.norm(d, axis=1)[:, None]
            u += 0.4 * float(np.sum(np.abs(np.sum(f * n, axis=1)) * ov))
        p, _, ov, f = law.wall_contacts()
        if len(ov):
            u += 0.4 * float(np.sum(np.linalg.norm(f, axis=1) * ov))
    return u


class EnergyBalance:
    """Running energy balance of ``sim`` (J), updated after every step.

    Create it just before the run to be accounted (it registers itself as an operation);
    :meth:`summary` gives every term and :meth:`error` the closure error.
    """

    def __init__(self, sim):
        self.sim = sim
        st = sim.state
        self.work_loads = 0.0
        self.work_bonds = 0.0
        self.dissipated = 0.0
        self.released = 0.0  # elastic energy of bonds when they broke
        self.steps = 0
        self._csr = [build_csr(law.i, law.j, st.n) for law in sim.bond_laws]
        for law in sim.bond_laws:
            law.keep_end_loads = True  # the balance reads every step's rows of ``out``
        self._v = st.vel.copy()
        self._w = st.omega.copy()
        self.kinetic0 = sim.kinetic_energy()
        self.elastic0 = self.elastic_energy()
        self.contact0 = contact_energy(sim) if sim.contact_laws else 0.0
        self.history: list[tuple[float, float, float, float, float, float]] = []
        sim.add_operation(self.update, every=1)

    def elastic_energy(self) -> float:
        """Elastic energy in all bonds now (J); NaN if a law cannot say."""
        try:
            return sum(bond_energy(law, self.sim.state) for law in self.sim.bond_laws)
        except NotImplementedError:
            return float("nan")

    def update(self, sim) -> None:
        st = sim.state
        dt = sim.dt
        iota = sim.damping
        fb = np.zeros_like(st.force)
        mb = np.zeros_like(st.torque)
        for law, (ptr, ent) in zip(sim.bond_laws, self._csr):
            gather(ptr, ent, law.out, fb, mb, False)
        free_t = ~st.fixed[:, :3]
        free_r = ~st.fixed[:, 3:]
        wl = wb = dis = 0.0
        for f, fbond, vm, vp, free in ((st.force, fb, self._v, st.vel, free_t),
                                       (st.torque, mb, self._w, st.omega, free_r)):
            vbar = 0.5 * (vm + vp)
            wb += dt * float(np.sum(fbond * vbar))
            other = (f - fbond) * vbar
            wl += dt * float(np.sum(other[free]))
            wl -= dt * float(np.sum((fbond * vbar)[~free]))  # supports hold what bonds pull
            if iota > 0.0:
                fd = -iota * np.abs(f) * np.sign(vm)
                dis -= dt * float(np.sum((fd * vbar)[free]))
        half = None
        for law in sim.bond_laws:
            just = law.break_step == sim.step_count - 1  # broke in the step just taken
            if just.any():
                if half is None:
                    half = self._half_step_back(sim)
                try:
                    self.released += bond_energy(law, half, just)
                except NotImplementedError:
                    self.released = float("nan")
        self.work_loads += wl
        self.work_bonds += wb
        self.dissipated += dis
        self._v[:] = st.vel
        self._w[:] = st.omega
        self.steps += 1

    def _half_step_back(self, sim):
        """The configuration half a step before the force evaluation of the step just
        taken, ``x_n - dt v-/2`` (where the bond's last applied force ends its work)."""
        st = sim.state
        dt = sim.dt
        back_t = dt * st.vel + 0.5 * dt * self._v
        back_r = -(dt * st.omega + 0.5 * dt * self._w)
        dq = rotvec_to_quat(back_r)
        w1, v1 = dq[:, :1], dq[:, 1:]
        w2, v2 = st.quat[:, :1], st.quat[:, 1:]
        quat = np.column_stack([w1 * w2 - np.sum(v1 * v2, 1, keepdims=True),
                                w1 * v2 + w2 * v1 + np.cross(v1, v2)])
        return SimpleNamespace(pos=st.pos - back_t, quat=np.ascontiguousarray(quat))

    def summary(self) -> dict:
        """Every term (J): work of loads, changes of kinetic and elastic energy, damping
        dissipation, work done by the bond forces, and the closure error."""
        dk = self.sim.kinetic_energy() - self.kinetic0
        du = self.elastic_energy() - self.elastic0
        dc = (contact_energy(self.sim) - self.contact0) if self.sim.contact_laws else 0.0
        res = self.work_loads - dk - du - self.dissipated - self.released
        return {"work_loads": self.work_loads, "delta_kinetic": dk, "delta_elastic": du,
                "dissipated": self.dissipated, "released_by_breakage": self.released,
                "work_bonds": self.work_bonds, "residual": res, "error": self.error(res),
                "delta_contact_estimate": dc}

    def error(self, residual: float | None = None) -> float:
        """``|work of loads - (delta K + delta U + dissipated + released)| / |work|``."""
        if residual is None:
            return self.summary()["error"]
        scale = max(abs(self.work_loads), 1e-300)
        return abs(residual) / scale
