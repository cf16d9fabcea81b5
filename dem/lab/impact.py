"""A steel ball striking a bonded concrete disc (thesis Section 7.2.2, Figure 7.15).

The disc (axis along z, free) is bonded by eta/lambda with TBBM bonds; the ball is
one large particle of its own material that touches the disc's particles through
Hertz-Mindlin. It is fired along -z at the centre of the top face. The run lasts
until the ball has had time to cross the disc twice plus the time a stress wave
takes to cross its diameter four times. The result counts broken bonds by mode,
fragments (connected clusters of intact bonds) and the ball's rebound or exit speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..bonding import create_bonds
from ..contacts.hertz_mindlin import HertzMindlin
from ..materials import Interaction, Material, MaterialTable
from ..packing import CylinderMould, Packing
from ..simulation import Simulation
from ..state import ParticleState
from ..validation import check_positive, check_range
from .compression import bond_law
from .parameters import BondedMaterial


@dataclass
class ImpactResult:
    """One impact: speed (m/s), broken bonds (total and by mode), fragments, ball speed
    after (m/s, along +z: rebound positive), and the final particle state for plotting."""

    speed: float
    n_bonds: int
    broken: int
    broken_by_mode: dict
    fragments: int
    largest_fragment: float
    ball_velocity_after: float
    positions: np.ndarray
    radii: np.ndarray
    damage: np.ndarray
    steps: int

    def row(self) -> dict:
        return {"speed (m/s)": self.speed, "broken (%)": 100 * self.broken / self.n_bonds,
                "tension (%)": 100 * self.broken_by_mode["tension"] / max(self.broken, 1),
                "shear (%)": 100 * self.broken_by_mode["shear"] / max(self.broken, 1),
                "compression (%)": 100 * self.broken_by_mode["compression"]
                / max(self.broken, 1), "fragments": self.fragments,
                "largest fragment (%)": 100 * self.largest_fragment,
                "ball v_z after (m/s)": self.ball_velocity_after, "steps": self.steps}


def fragments(n: int, i: np.ndarray, j: np.ndarray, intact: np.ndarray) -> tuple[int, float]:
    """Clusters of particles joined by intact bonds: count of those with 2+ particles and
    the largest one's share of the ``n`` particles."""
    g = coo_matrix((np.ones(int(intact.sum())), (i[intact], j[intact])), shape=(n, n))
    _, lab = connected_components(g, directed=False)
    sizes = np.bincount(lab)
    return int(np.count_nonzero(sizes >= 2)), float(sizes.max() / n)


def ball_impact(packing: Packing, speed: float, material: BondedMaterial | None = None, *,
                ball_radius: float = 5e-3, ball_density: float = 7850.0,
                ball_E: float = 200e9, ball_nu: float = 0.3, friction: float = 0.5,
                restitution: float = 0.5, dt: float | None = None) -> ImpactResult:
    """Fire a steel ball (radius m, density kg/m^3, E Pa) at ``speed`` (m/s) into the disc."""
    check_range("speed", speed, 0.0, 5000.0, low_inclusive=False)
    check_positive("ball_radius", ball_radius)
    mat = material or BondedMaterial.reference()
    m = packing.mould
    if not isinstance(m, CylinderMould):
        raise TypeError("the impact target must be a CylinderMould (disc) packing")
    pos = packing.positions
    r = packing.radii
    top = float(np.max(pos[:, 2] + r))
    centre = m.base + np.array([0.0, 0.0, 0.0])
    ball = np.array([centre[0], centre[1], top + ball_radius + 0.5 * float(r.min())])
    n = r.size
    state = ParticleState(np.vstack([pos, ball]), np.append(r, ball_radius),
                          np.append(np.full(n, mat.density), ball_density),
                          material=np.append(np.zeros(n, np.int64), 1))
    state.vel[n] = (0.0, 0.0, -float(speed))
    if dt is None:
        dt = min(mat.dt, 0.01 * float(r.min()) / float(speed))
    sim = Simulation(state, dt=dt, damping=mat.damping)
    tab = MaterialTable([Material("concrete", mat.E_p, mat.nu_p, mat.density),
                         Material("steel", ball_E, ball_nu, ball_density)],
                        default=Interaction(mat.e_pp, mat.mu_pp, mat.mur_pp))
    tab.set_interaction(0, 1, restitution=restitution, friction=friction)
    sim.add_contact_law(HertzMindlin(tab))
    law = create_bonds(sim, bond_law(mat), mat.eta, select=np.arange(n))
    law.assign_material_strengths(mat)
    wave = math.sqrt(mat.E_b / mat.density)  # bar wave speed (m/s)
    duration = 2.0 * (m.height + 2 * ball_radius) / speed + 4.0 * m.diameter / wave
    steps = int(math.ceil(duration / dt))
    sim.run(steps)
    frag, largest = fragments(n, law.i, law.j, law.intact)
    return ImpactResult(float(speed), int(law.n_bonds), int(np.count_nonzero(~law.intact)),
                        law.broken_summary(), frag, largest, float(state.vel[n, 2]),
                        state.pos[:n].copy(), r.copy(), sim.particle_damage()[:n], steps)
