"""The thesis' Chapter 5 sensitivities, in direction and roughly in size, on a small
bonded cylinder (20 x 40 mm, radii 1-2 mm, about 440 particles, one packing, one
strength seed): the bond radius multiplier lambda (Section 5.4.2, Table 5.10), the
contact radius multiplier eta (Section 5.4.1) and the strength CoV (Section 5.2.6).
The bond modulus E_b is checked in test_compression_scene.py.

Measured on this specimen (466 particles, f_c MPa, E_c(0.4) GPa): lambda 0.75 / 1.0 /
1.2 gives 12.7 / 26.2 / 34.9 and 12.9 / 25.6 / 38.8 (the thesis, Table 5.10: 15.0 / 30.5
/ 49.6 and 14.9 / 28.5 / 42.4); eta 1.05 / 1.1 / 1.2 / 1.3 gives 6.1 / 6.8 / 7.9 / 8.9
bonds per particle, f_c 15.7 / 17.8 / 24.8 / 34.4, E_c 17.7 / 19.8 / 25.5 / 28.8; CoV 0 /
0.4 / 0.8 / 1.0 gives f_c 41.1 / 33.5 / 24.8 / 25.1 with E_c within 5 %. The sizes move
with the packing: the previous packer's specimen of the same seed (440 particles) gave
an f_c ratio of 1.63 for lambda 1.2 (here 1.33) and 2.5 % of bonds broken at the peak
with CoV 0 (here 6.9 %); the bands below hold for both. The packer's revision 2 (its
sums in another order) packs 466 particles too; there CoV 0 / 0.4 / 0.8 / 1.0 gives f_c
41.1 / 32.8 / 26.7 / 29.0 MPa.
"""

import functools

import pytest

from dem.lab import BondedMaterial, CompressionTest, StopCriteria
from dem.packing import CollectiveRearrangement, CylinderMould

MAT = BondedMaterial.reference(dt=2e-7, strain_rate=5.0)
STOP = StopCriteria(post_peak=0.8, max_strain=0.006)


@functools.cache
def _specimen():
    return CollectiveRearrangement(r_min=1.0e-3, r_max=2.0e-3).pack(CylinderMould(0.02, 0.04),
                                                                     seed=3)


@functools.cache
def crush(**changes):
    """(bonds per particle, bulk properties) of the small cylinder with ``changes``."""
    pk = _specimen()
    test = CompressionTest(pk, MAT.with_(**changes), sample_every=50)
    res = test.run(STOP)
    return 2 * test.n_bonds0 / pk.n, res.bulk


def test_bond_radius_multiplier_raises_strength_and_stiffness_as_table_5_10():
    # lambda = 1.2 needs a smaller step (critical 1.8e-7 s here); the whole sweep uses it
    b = {lam: crush(lam=lam, dt=1e-7)[1] for lam in (0.75, 1.0, 1.2)}
    assert b[0.75].f_c < b[1.0].f_c < b[1.2].f_c
    assert b[0.75].E_c04 < b[1.0].E_c04 < b[1.2].E_c04
    # ratios to lambda = 1 beside the thesis' (f_c 0.49 and 1.63, E_c 0.52 and 1.49)
    assert 0.35 < b[0.75].f_c / b[1.0].f_c < 0.65
    assert 1.25 < b[1.2].f_c / b[1.0].f_c < 1.90
    assert 0.38 < b[0.75].E_c04 / b[1.0].E_c04 < 0.66
    assert 1.30 < b[1.2].E_c04 / b[1.0].E_c04 < 1.75
    # the thesis: Poisson's ratio falls as lambda rises (0.214, 0.196, 0.187)
    assert b[0.75].nu04 > b[1.2].nu04
    # and the strain at failure stays about the same (0.00122-0.00133)
    assert max(x.eps_c for x in b.values()) < 1.7 * min(x.eps_c for x in b.values())


def test_contact_radius_multiplier_adds_bonds_stiffness_and_strength():
    etas = (1.05, 1.1, 1.2, 1.3)
    runs = [crush(eta=eta) for eta in etas]
    per_particle = [n for n, _ in runs]
    fc = [b.f_c for _, b in runs]
    E = [b.E_c04 for _, b in runs]
    for k in range(len(etas) - 1):
        assert per_particle[k + 1] > per_particle[k] + 0.5
        assert fc[k + 1] > 1.1 * fc[k]
        assert E[k + 1] > 1.08 * E[k]
    # over the whole range: the thesis' Figures 5.44-5.45 rise by about 2x
    assert fc[-1] > 2.0 * fc[0] and E[-1] > 1.6 * E[0]
    # Poisson's ratio has no trend (the thesis: 0.190-0.193); this specimen's four
    # radial-strain pairs scatter it by a few hundredths from run to run
    nu = [b.nu04 for _, b in runs]
    assert abs(nu[-1] - nu[0]) < 0.02
    assert max(nu) - min(nu) < 0.05


def test_higher_strength_cov_lowers_strength_not_stiffness():
    def at(c):
        return crush(cov_C=c, cov_T=c, cov_S=c)[1]

    b0, b4, b8, b10 = at(0.0), at(0.4), at(0.8), at(1.0)
    assert b0.f_c > 1.15 * b8.f_c
    # between 0.4 and 1.0 only the direction: on this specimen f_c(0.4) / f_c(1.0) is
    # 1.13, 1.04 and 1.24 for strength seeds 0, 2 and 3 (packer revision 2)
    assert b4.f_c > b10.f_c
    assert b8.f_c > 0.6 * b0.f_c  # a drop, not a collapse
    # stiffness: "a 6 % reduction from CoV 0 to 2, not significant"
    assert abs(b8.E_c04 / b0.E_c04 - 1) < 0.08
    # more weak bonds fail before the peak (thesis: 2.5 % at CoV 0 to over 20 % at 1)
    assert b0.broken_peak < 0.08 and b8.broken_peak > 0.12
    assert b0.broken_peak < b4.broken_peak < b8.broken_peak


@pytest.mark.parametrize("changes", [dict(lam=1.2, dt=1e-7), dict(eta=1.3),
                                     dict(cov_C=0.0, cov_T=0.0, cov_S=0.0)])
def test_varied_runs_still_fail_mostly_in_tension(changes):
    _, b = crush(**changes)
    assert b.tension_share > 0.6
