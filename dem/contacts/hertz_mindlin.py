"""Hertz-Mindlin no-slip contact (HMCM), spec section 6.

Normal: Hertz spring ``4/3 E* sqrt(R*) delta^1.5`` plus the damping
``c_n d(delta)/dt`` with ``c_n = -2 sqrt(5/6) beta sqrt(S_n m*)``; left
unclipped (default) it returns the input restitution at any speed; with
``clip_attraction=True`` the small sticky pull at the end of a damped contact is
cut (``F_n >= 0``), as some codes do, which raises the effective restitution.

Tangential: Mindlin spring ``S_t = 8 G* sqrt(R* delta)`` on the displacement
``delta_t`` accumulated over the contact's life, rotated into the current
tangent plane each step (length kept), plus damping ``c_t v_t``; limited by
Coulomb ``|F_t| <= mu_s F_n``, and when sliding ``delta_t`` is cut back so that
``S_t |delta_t| = mu_s F_n``.

Rolling friction (optional, ``mu_r > 0``), two models:

``"constant"`` (default, spec section 6; EDEM's constant directional torque)
    ``-mu_r F_n r_i w_i/|w_i|`` on each particle. While rolling it gives the
    textbook resistance; at rest it chatters (the torque flips with the sign
    of w every step), so a sphere held by it creeps very slowly.
``"epsd"`` (elastic-plastic spring, as LIGGGHTS' ``epsd2``)
    A rolling spring ``M_r += -k_r w_rel dt``, ``k_r = 2.25 S_n mu_r^2 R*^2``,
    capped at ``mu_r F_n R*``, damped while elastic by ``c_r = -2 beta
    sqrt(k_r 7/5 m* R*^2)`` (beta from the restitution); it holds a sphere truly at rest below the
    rolling-resistance angle and gives the same limiting torque while rolling
    on a wall (``R* = r``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import InputError
from ..materials import Interaction, Material, MaterialTable
from ..timestep import rayleigh_time_step
from .nonbonded import NonBondedLaw

_SQ56 = math.sqrt(5.0 / 6.0)
#: parameter columns: E*, G*, beta, mu_s, mu_r, clip flag, rolling model (0 const, 1 epsd)
N_PARAMS = 7
ROLLING_MODELS = {"constant": 0.0, "epsd": 1.0}


def damping_ratio(e) -> np.ndarray:
    """``beta = ln e / sqrt(ln^2 e + pi^2)`` (<= 0) for restitution ``e`` in (0, 1]."""
    le = np.log(np.asarray(e, float))
    return le / np.sqrt(le**2 + np.pi**2)


@nb.njit(cache=True)
def hertz_mindlin_force(params, row, hist, c, overlap, n, vn, vt, wi, wj, ri, rj, reff,
                        meff, dt, i, j, cp):
    """HMCM pair kernel (contract in :mod:`dem.contacts.contact_engine`)."""
    es = params[row, 0]
    gs = params[row, 1]
    beta = params[row, 2]
    mu = params[row, 3]
    mur = params[row, 4]
    sq = math.sqrt(reff * overlap)
    sn = 2.0 * es * sq
    stt = 8.0 * gs * sq
    cn = -2.0 * _SQ56 * beta * math.sqrt(sn * meff)
    ct = -2.0 * _SQ56 * beta * math.sqrt(stt * meff)
    fn = 4.0 / 3.0 * es * sq * overlap + cn * vn
    if params[row, 5] != 0.0 and fn < 0.0:
        fn = 0.0
    # tangential displacement: rotate into the tangent plane, keep its length, add v_t dt
    hx, hy, hz = hist[c, 0], hist[c, 1], hist[c, 2]
    h2 = hx * hx + hy * hy + hz * hz
    if h2 > 0.0:
        hn = hx * n[0] + hy * n[1] + hz * n[2]
        px, py, pz = hx - hn * n[0], hy - hn * n[1], hz - hn * n[2]
        p2 = px * px + py * py + pz * pz
        if p2 > 0.0:
            s = math.sqrt(h2 / p2)
            hx, hy, hz = px * s, py * s, pz * s
        else:
            hx, hy, hz = 0.0, 0.0, 0.0
    hx += vt[0] * dt
    hy += vt[1] * dt
    hz += vt[2] * dt
    ftx = -stt * hx - ct * vt[0]
    fty = -stt * hy - ct * vt[1]
    ftz = -stt * hz - ct * vt[2]
    fmax = mu * max(fn, 0.0)
    ftm = math.sqrt(ftx * ftx + fty * fty + ftz * ftz)
    if ftm > fmax:  # sliding: Coulomb force, spring cut back to carry it alone
        s = fmax / ftm
        ftx *= s
        fty *= s
        ftz *= s
        if stt > 0.0:
            hx, hy, hz = -ftx / stt, -fty / stt, -ftz / stt
    hist[c, 0] = hx
    hist[c, 1] = hy
    hist[c, 2] = hz
    ti = (0.0, 0.0, 0.0)
    tj = (0.0, 0.0, 0.0)
    if mur > 0.0 and params[row, 6] != 0.0:  # elastic-plastic rolling spring
        wrx, wry, wrz = wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]
        wn = wrx * n[0] + wry * n[1] + wrz * n[2]  # drop the twist
        wrx, wry, wrz = wrx - wn * n[0], wry - wn * n[1], wrz - wn * n[2]
        mx, my, mz = hist[c, 3], hist[c, 4], hist[c, 5]
        mn = mx * n[0] + my * n[1] + mz * n[2]
        mx, my, mz = mx - mn * n[0], my - mn * n[1], mz - mn * n[2]
        kr = 2.25 * sn * mur * mur * reff * reff
        mx -= kr * wrx * dt
        my -= kr * wry * dt
        mz -= kr * wrz * dt
        mlim = mur * max(fn, 0.0) * reff
        mm = math.sqrt(mx * mx + my * my + mz * mz)
        if mm > mlim:  # rolling: the spring carries the limiting torque, no damping
            s = mlim / mm
            mx, my, mz = mx * s, my * s, mz * s
            dx, dy, dz = mx, my, mz
        else:  # elastic: damped like the normal contact, rolling inertia 7/5 m* R*^2
            cr = -2.0 * beta * math.sqrt(kr * 1.4 * meff * reff * reff)
            dx, dy, dz = mx - cr * wrx, my - cr * wry, mz - cr * wrz
        hist[c, 3] = mx
        hist[c, 4] = my
        hist[c, 5] = mz
        ti = (dx, dy, dz)
        tj = (-dx, -dy, -dz)
    elif mur > 0.0 and fn > 0.0:
        wim = math.sqrt(wi[0] * wi[0] + wi[1] * wi[1] + wi[2] * wi[2])
        if wim > 0.0:
            s = -mur * fn * ri / wim
            ti = (s * wi[0], s * wi[1], s * wi[2])
        wjm = math.sqrt(wj[0] * wj[0] + wj[1] * wj[1] + wj[2] * wj[2])
        if wjm > 0.0 and rj > 0.0:
            s = -mur * fn * rj / wjm
            tj = (s * wj[0], s * wj[1], s * wj[2])
    return fn, (ftx, fty, ftz), ti, tj


class HertzMindlin(NonBondedLaw):
    """Hertz-Mindlin no-slip contacts between particles and with walls.

    Either give a :class:`~dem.materials.MaterialTable` (particles and walls pick
    rows by material index), or the single-material shortcut ``E`` (Pa), ``nu``,
    ``restitution``, ``friction``, ``rolling_friction`` (all particles and walls
    material 0).

    Parameters
    ----------
    clip_attraction
        Cut the normal force at zero (no sticky pull). Default False: the input
        restitution is what a user gets.
    rolling_model
        ``"constant"`` (spec, default) or ``"epsd"`` (see module docstring).
    detector, skin, walls
        See :class:`~dem.contacts.nonbonded.NonBondedLaw`.
    """

    name = "hertz_mindlin"
    n_history = 6  # tangential displacement (3), rolling-spring torque (3)

    def __init__(self, materials: MaterialTable | None = None, *, E: float | None = None,
                 nu: float | None = None, restitution: float = 0.5, friction: float = 0.5,
                 rolling_friction: float = 0.0, clip_attraction: bool = False,
                 rolling_model: str = "constant", **kw):
        super().__init__(**kw)
        if materials is None:
            if E is None or nu is None:
                raise InputError("HertzMindlin needs a MaterialTable or both E and nu")
            materials = MaterialTable([Material("default", E, nu)],
                                      default=Interaction(restitution, friction,
                                                          rolling_friction))
        elif E is not None or nu is not None:
            raise InputError("give either a MaterialTable or E and nu, not both")
        if len(materials) == 0:
            raise InputError("the MaterialTable has no materials")
        self.materials = materials
        self.clip_attraction = bool(clip_attraction)
        if rolling_model not in ROLLING_MODELS:
            raise InputError(f"rolling_model = {rolling_model!r} is not one of "
                             f"{tuple(ROLLING_MODELS)}")
        self.rolling_model = rolling_model

    @property
    def n_materials(self) -> int:
        return len(self.materials)

    def parameter_table(self) -> np.ndarray:
        nm = self.n_materials
        tab = np.zeros((nm * nm, N_PARAMS))
        for a in range(nm):
            for b in range(nm):
                es, gs = self.materials.effective_moduli(a, b)
                it = self.materials.interaction(a, b)
                tab[a * nm + b] = (es, gs, damping_ratio(it.restitution), it.friction,
                                   it.rolling_friction, float(self.clip_attraction),
                                   ROLLING_MODELS[self.rolling_model])
        return tab

    def kernel(self):
        return hertz_mindlin_force

    def critical_time_step(self, state) -> float:
        """Rayleigh step of spec section 8 over the particles (s)."""
        mats = self.materials.materials
        self.check_materials(state.material, "particle material")
        G = np.array([m.G for m in mats])[state.material]
        nu = np.array([m.nu for m in mats])[state.material]
        return rayleigh_time_step(state.radius, state.density, G, nu)

    def critical_time_steps(self, state) -> dict:
        return {"Rayleigh": self.critical_time_step(state)}
