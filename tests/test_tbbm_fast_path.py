"""The co-rotational kernel's fast pass and its general path give the same loads.

The fast pass (series logarithm, no antiparallel case, no failure test) covers bonds with
small relative rotations; the rest are redone by the general path. Both must agree where
both apply, and the kernel must be exact either side of the switch.
"""

import numba as nb
import numpy as np
import pytest

import dem
from dem.contacts import bond_geometry as G
from dem.contacts import tbbm_kernels as T
from dem.quaternion import rotvec_to_quat


@nb.njit
def _general_loads(bi, bj, pos, quat, L0, k, geom, strength, tau_factor, qea, qeb, bowing):
    out = np.empty((bi.shape[0], 8))
    for b in range(bi.shape[0]):
        _, rr, ta, tb, l = G.corot_frame(b, bi, bj, pos, quat, qea, qeb, True)
        _, f = T.corot_forces(b, rr, ta, tb, l, L0, k, geom, strength, tau_factor, bowing,
                               True)
        for m in range(8):
            out[b, m] = f[m]
    return out


def _chain(n=40, seed=0):
    rng = np.random.default_rng(seed)
    pos = np.cumsum(0.01 * (np.eye(3)[rng.integers(0, 3, n)] + 0.1 * rng.standard_normal((n, 3))),
                    axis=0)
    st = dem.ParticleState(pos, radius=0.004, density=2700)
    law = dem.TimoshenkoBond(E=70e9, nu=0.3, radius=0.003, breakable=False,
                             store_local_forces=True)  # the fast pass's own output
    law.bind(st, np.arange(n - 1), np.arange(1, n))
    return st, law


@pytest.mark.parametrize("angle", [1e-6, 1e-3, 0.05, 0.3, 2.0])
def test_fast_and_general_paths_agree(angle):
    st, law = _chain()
    rng = np.random.default_rng(1)
    st.quat[:] = rotvec_to_quat(angle * rng.standard_normal((st.n, 3)))
    st.pos += 1e-4 * rng.standard_normal(st.pos.shape)
    law.compute(st, 1e-6, 0, 0.0)
    ref = _general_loads(law.i, law.j, st.pos, st.quat, law.L0, law.k, law.geom, law.strength,
                         law.tau_factor, law.qea, law.qeb, law.bowing)
    f = law.floc
    got = np.column_stack([f[:, 6], f[:, 1], f[:, 2], f[:, 3], f[:, 4], f[:, 5], f[:, 10],
                           f[:, 11]])
    scale = np.max(np.abs(ref), axis=0)
    assert np.all(np.abs(got - ref) <= 1e-14 * scale + 1e-300)
    # both ends are in equilibrium whichever pass computed the bond
    out = law.out
    assert np.allclose(out[:, 0:3] + out[:, 6:9], 0.0, atol=1e-12 * np.abs(out).max())


def test_breaking_bond_goes_through_the_general_path():
    st, law0 = _chain(5)
    law = dem.TimoshenkoBond(E=70e9, nu=0.3, radius=0.003, strength=(1e6, 1e6, 1e6),
                             store_local_forces=True)
    law.bind(st, np.arange(4), np.arange(1, 5))
    st.pos[4] += [0.0, 0.0, 1e-3]  # bends the last bond well past its strength
    n = law.compute(st, 1e-6, 7, 0.0)
    assert n >= 1 and not law.intact[3] and law.break_step[3] == 7
    assert np.all(law.out[3] == 0.0) and np.all(law.floc[3] == 0.0)


def test_local_forces_on_demand_match_stored():
    outs = []
    for store in (True, False):
        st, _ = _chain()
        law = dem.TimoshenkoBond(E=70e9, nu=0.3, radius=0.003, breakable=False,
                                 store_local_forces=store)
        law.bind(st, np.arange(st.n - 1), np.arange(1, st.n))
        rng = np.random.default_rng(5)
        st.quat[:] = rotvec_to_quat(0.2 * rng.standard_normal((st.n, 3)))
        law.compute(st, 1e-6, 0, 0.0)
        outs.append((law.out.copy(), law.local_forces().copy(), law.stresses()))
    np.testing.assert_array_equal(outs[0][0], outs[1][0])
    scale = np.abs(outs[0][1]).max()
    np.testing.assert_allclose(outs[0][1], outs[1][1], rtol=0, atol=1e-14 * scale)
    np.testing.assert_allclose(outs[0][2], outs[1][2], rtol=1e-12)
