"""A contact kernel receives the particle ids and the contact point, so a law that needs
them (a per-particle property, a position-dependent coefficient) needs no edit of the
contact loops."""

import numba as nb
import numpy as np

import dem
from dem.contacts import NonBondedLaw
from dem.walls import PlaneWall


@nb.njit(cache=True)
def recording_kernel(params, row, hist, c, overlap, n, vn, vt, wi, wj, ri, rj, reff, meff,
                     dt, i, j, cp):
    """A linear spring that writes what it was given into its history."""
    hist[c, 0] = i
    hist[c, 1] = j
    hist[c, 2] = cp[0]
    hist[c, 3] = cp[1]
    hist[c, 4] = cp[2]
    zero = (0.0, 0.0, 0.0)
    return params[row, 0] * overlap, zero, zero, zero


class Recording(NonBondedLaw):
    name = "recording"
    n_history = 5

    @property
    def n_materials(self) -> int:
        return 1

    def parameter_table(self) -> np.ndarray:
        return np.array([[1e3]])

    def kernel(self):
        return recording_kernel

    def critical_time_step(self, state) -> float:
        return 1e-4


def test_pair_and_wall_kernels_get_ids_and_contact_point():
    r = 0.01
    pos = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.05], [0.5, 0.0, 0.005]])
    pos[1, 0] = 2 * r - 0.002  # overlaps particle 0 by 2 mm
    st = dem.ParticleState(pos.copy(), radius=r, density=2500.0)
    sim = dem.Simulation(st, dt=1e-7)
    law = Recording(walls=[PlaneWall((0, 0, 0), (0, 0, 1))])
    sim.add_contact_law(law)
    sim.step()
    eng = law._engine
    pp = np.flatnonzero(eng.overlap > 0)
    assert pp.size == 1
    h = eng.hist[pp[0]]
    assert {int(h[0]), int(h[1])} == {0, 1}
    # on the line of centres, r - overlap/2 from particle i
    i = int(h[0])
    d = pos[1 - i] - pos[i]
    expect = pos[i] + (r - 0.001) * d / np.linalg.norm(d)
    np.testing.assert_allclose(h[2:5], expect, rtol=0, atol=1e-15)
    wall = np.flatnonzero(eng.woverlap > 0)
    assert wall.size == 1
    hw = eng.whist[wall[0]]
    assert int(hw[0]) == 2 and int(hw[1]) == -1  # particle 2 on the first wall primitive
    np.testing.assert_allclose(hw[2:5], [0.5, 0.0, 0.0], rtol=0, atol=1e-15)
