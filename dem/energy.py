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

The balance ``work_loads = delta kinetic + delta bond elastic + dissipated`` then holds up to
the time quadrature of the bond energy; :meth:`EnergyBalance.error` reports what is left,
relative to the work of the loads. Elastic energy in contacts is not accounted (scenes with
active Hertz-Mindlin contacts report it as part of the error); units are joules throughout.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .contacts.timoshenko import TimoshenkoBond, _corot_frame, _qlog_general
from .gather import build_csr, gather
from .quaternion import qconj, qmul


@nb.njit(cache=True)
def _corot_energy(bi, bj, pos, quat, L0, k, qea, qeb, bowing, intact):
    """Elastic energy (J) of co-rotational TBBM bonds from their deformations: axial
    ``k_ax e^2/2``, torsion ``k_to (th_ax - th_bx)^2/2`` and, per bending plane,
    ``(k3 (th_a^2 + th_b^2) + 2 k4 th_a th_b)/2`` (the forces are its gradient)."""
    u = 0.0
    for b in range(bi.shape[0]):
        if not intact[b]:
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
    f = law.floc[law.intact]
    k = law.k[law.intact]
    kax, kto, k1, k2, k3 = k[:, 0], k[:, 1], k[:, 2], k[:, 3], k[:, 4]
    det = k1 * k3 - k2 * k2
    # plane x-y: (F_by, M_bz) against [[k1, -k2], [-k2, k3]]; x-z: (F_bz, M_by), [[k1, k2],
    # [k2, k3]]; quadratic forms of the inverses
    fy, mz, fz, my = f[:, 7], f[:, 11], f[:, 8], f[:, 10]
    bend = (k3 * fy * fy + 2 * k2 * fy * mz + k1 * mz * mz
            + k3 * fz * fz - 2 * k2 * fz * my + k1 * my * my) / det
    return float(0.5 * np.sum(f[:, 6] ** 2 / kax + f[:, 9] ** 2 / kto + bend))


def bond_energy(law, state) -> float:
    """Elastic energy (J) stored in one bonded law's intact bonds.

    TBBM co-rotational: from the deformations (exact for its forces); TBBM incremental:
    from the local end forces. Other laws: their own ``elastic_energy(state)`` if they have
    one, else ``NotImplementedError``.
    """
    if isinstance(law, TimoshenkoBond):
        if law.formulation == "corotational":
            return float(_corot_energy(law.i, law.j, state.pos, state.quat, law.L0, law.k,
                                       law.qea, law.qeb, law.bowing, law.intact))
        return _complementary_energy(law)
    fn = getattr(law, "elastic_energy", None)
    if fn is None:
        raise NotImplementedError(f"no elastic energy for bond law {type(law).__name__}")
    return float(fn(state))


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
        self.steps = 0
        self._csr = [build_csr(law.i, law.j, st.n) for law in sim.bond_laws]
        self._v = st.vel.copy()
        self._w = st.omega.copy()
        self.kinetic0 = sim.kinetic_energy()
        self.elastic0 = self.elastic_energy()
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
        self.work_loads += wl
        self.work_bonds += wb
        self.dissipated += dis
        self._v[:] = st.vel
        self._w[:] = st.omega
        self.steps += 1

    def summary(self) -> dict:
        """Every term (J): work of loads, changes of kinetic and elastic energy, damping
        dissipation, work done by the bond forces, and the closure error."""
        dk = self.sim.kinetic_energy() - self.kinetic0
        du = self.elastic_energy() - self.elastic0
        res = self.work_loads - dk - du - self.dissipated
        return {"work_loads": self.work_loads, "delta_kinetic": dk, "delta_elastic": du,
                "dissipated": self.dissipated, "work_bonds": self.work_bonds,
                "residual": res, "error": self.error(res)}

    def error(self, residual: float | None = None) -> float:
        """``|work of loads - (delta K + delta U + dissipated)| / |work of loads|``."""
        if residual is None:
            return self.summary()["error"]
        scale = max(abs(self.work_loads), 1e-300)
        return abs(residual) / scale
