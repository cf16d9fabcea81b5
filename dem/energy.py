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

import numpy as np

from .gather import build_csr, gather
from .quaternion import rotvec_to_quat


def bond_energy(law, state, mask=None) -> float:
    """Elastic energy (J) stored in one bonded law's intact bonds (or in the bonds of
    ``mask`` whether intact or not: the energy a breaking bond releases), as the law
    reports it (:meth:`dem.BondedLaw.elastic_energy`; ``NotImplementedError`` where it
    cannot)."""
    return float(law.elastic_energy(state, mask))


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
