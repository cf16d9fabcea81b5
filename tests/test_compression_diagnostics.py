"""Chapter 4 diagnostics: secant modulus and Poisson's ratio against strain, bonds per
particle, bond inclination, and Table 4.7's accepted ranges."""

import numpy as np
import pytest

from dem.errors import InputError
from dem.lab.diagnostics import (
    TABLE_4_7,
    accepted_ranges,
    bond_inclination,
    bonds_per_particle,
    format_table_4_7,
    isotropic_inclination_share,
    plot_bonds_per_particle,
    plot_radial_pairs,
    plot_secant_and_poisson,
    poisson_ratio,
    secant_modulus,
)
from dem.lab.measures import BulkProperties


def test_secant_and_poisson_of_a_linear_curve():
    eps = np.linspace(0, 0.002, 11)
    E = secant_modulus(eps, 30e9 * eps)
    assert np.isnan(E[0]) and np.allclose(E[1:], 30e9, rtol=1e-12)
    nu = poisson_ratio(eps, 0.2 * eps)
    assert np.isnan(nu[0]) and np.allclose(nu[1:], 0.2, rtol=1e-12)
    # a softening curve: the secant falls monotonically
    sig = 30e9 * eps * (1 - eps / 0.004)
    assert np.all(np.diff(secant_modulus(eps, sig)[1:]) < 0)
    with pytest.raises(InputError, match="radial_strain"):
        poisson_ratio(eps, eps[:-1])


def test_bonds_per_particle_and_inclination():
    # a square of four particles in the x-z plane bonded round its edges and one diagonal
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], float)
    i, j = np.array([0, 1, 2, 3, 0]), np.array([1, 2, 3, 0, 2])
    assert bonds_per_particle(4, i, j).tolist() == [3, 2, 3, 2]
    assert bonds_per_particle(4, i, j).sum() == 2 * i.size
    assert bond_inclination(pos, i, j) == pytest.approx([90, 0, 90, 0, 45])
    with pytest.raises(InputError, match="bond ends"):
        bonds_per_particle(3, i, j)
    # isotropic directions: the share between 0 and 60 degrees is cos 0 - cos 60 = 1/2
    rng = np.random.default_rng(3)
    d = rng.normal(size=(200_000, 3))
    incl = bond_inclination(np.vstack([np.zeros((1, 3)), d]), np.zeros(len(d), int),
                            np.arange(1, len(d) + 1))
    assert np.mean(incl < 60) == pytest.approx(isotropic_inclination_share(0, 60), abs=4e-3)


def test_table_4_7_ranges_reproduce_the_thesis_verdict():
    # the thesis' run 3: everything inside except the strain at failure
    run3 = BulkProperties(f_c=30.54e6, eps_c=0.00122, E_c04=28.47e9, nu04=0.1956,
                          eps_04=0.0004)
    rows = {r["property"]: r for r in accepted_ranges(run3)}
    assert set(rows) == set(TABLE_4_7)
    assert [k for k, r in rows.items() if not r["inside"]] == ["eps_c"]
    assert rows["f_c (MPa)"]["ours"] == pytest.approx(30.54)
    text = format_table_4_7(run3)
    assert "0.002-0.003" in text and text.count(" no") == 1


def test_diagnostic_plots_are_written(tmp_path):
    eps = np.linspace(0, 0.003, 300)
    sig = np.where(eps < 0.002, 30e9 * eps * (1 - eps / 0.004), 30e6 - 1e10 * (eps - 0.002))
    p = plot_secant_and_poisson(eps, sig, 0.2 * eps, tmp_path / "s.png")
    q = plot_bonds_per_particle(np.array([8, 9, 9, 10, 12]), tmp_path / "b.png")
    assert p.stat().st_size > 10_000 and q.stat().st_size > 10_000
    with pytest.raises(InputError, match="counts"):
        plot_bonds_per_particle(np.array([-1]), tmp_path / "bad.png")


def test_orientation_at_peak_keeps_the_intact_bonds_at_the_highest_stress(tmp_path):
    from types import SimpleNamespace

    from dem.lab.diagnostics import OrientationAtPeak, inclination_shares, plot_bond_orientation

    pos0 = np.array([[0, 0, 0], [0, 0, 1], [1, 0, 0]], float)
    law = SimpleNamespace(i=np.array([0, 0]), j=np.array([1, 2]), intact=np.array([True, True]))
    stresses = iter([1.0, 3.0, 2.0])
    op = OrientationAtPeak(lambda sim: next(stresses), law)
    sim = SimpleNamespace(state=SimpleNamespace(pos=pos0.copy()), step_count=0)
    op(sim)  # 1.0: both bonds, one along the axis (0-10), one across it (80-90)
    sim.step_count, law.intact = 1, np.array([False, True])
    op(sim)  # 3.0, the peak: only the transverse bond is intact
    sim.step_count, law.intact = 2, np.array([True, True])
    sim.state.pos[2] = [0.0, 0.0, 2.0]  # moved in place after the peak: the bond now axial
    op(sim)  # 2.0: below the peak, ignored
    assert op.peak == 3.0 and op.step == 1
    assert op.shares[-1] == 1.0 and op.shares.sum() == 1.0
    before = inclination_shares(pos0, law.i, law.j)
    assert before[0] == before[-1] == 0.5
    assert plot_bond_orientation(before, op.shares, tmp_path / "o.png").stat().st_size > 5000
    with pytest.raises(InputError, match="shares"):
        plot_bond_orientation(before[:3], op.shares, tmp_path / "bad.png")


def test_monitor_logs_each_pair_and_the_particle_contacts(tmp_path):
    from types import SimpleNamespace

    from dem.lab.monitor import COLUMNS, CompressionMonitor

    plate = SimpleNamespace(offset=np.zeros(3), velocity_at=lambda t: np.zeros(3),
                            force=np.zeros(3), max_overlap=0.0, n_contacts=3)
    pos = np.array([[-1.0, 0, 0], [1.0, 0, 0], [0, -2.0, 0], [0, 2.0, 0],  # radial pairs
                    [0, 0, 1.0], [0.5, 0, 1.0], [0, 0, 2.0], [0.5, 0, 2.0],  # gauge layers
                    [0, 0, 3.0]])
    law = SimpleNamespace(mode=np.zeros(5, np.int64), n_bonds=5)
    contacts = SimpleNamespace(n_particle_contacts=7)
    mon = CompressionMonitor(plate, plate, 1.0, -1.0, 1.0, np.array([[0, 1], [2, 3]]), [law],
                             contacts=contacts)
    assert mon.columns == (*COLUMNS, "radial_strain_pair_0", "radial_strain_pair_1")
    sim = SimpleNamespace(state=SimpleNamespace(pos=pos.copy(), radius=np.full(9, 0.1)),
                          step_count=0, time=0.0, dt=1e-7)
    mon(sim)
    sim.state.pos[1, 0] = 1.1  # pair 0 widens by 5 %, pair 1 not at all
    sim.state.pos[6:8, 2] -= 0.01  # the middle third shortens by 1 %
    sim.step_count = 1
    mon(sim)
    a = mon.arrays()
    assert a["radial_strain_pair_0"][-1] == pytest.approx(0.05, rel=1e-12)
    assert a["radial_strain_pair_1"][-1] == 0.0
    assert a["radial_strain"][-1] == pytest.approx(0.1 / 6.0, rel=1e-12)  # mean diameter
    assert a["contacts"].tolist() == [7, 7] and a["plate_contacts"].tolist() == [6, 6]
    assert a["gauge_strain"].tolist() == [0.0, pytest.approx(0.01, rel=1e-12)]
    eps = np.array([0.0, 1e-3, 2e-3])
    path = plot_radial_pairs(eps, np.array([0.0, 2e7, 1e7]),
                             np.array([[0, 0], [1e-4, 2e-4], [5e-4, 9e-4]]), tmp_path / "p.png",
                             radial_strain=np.array([0, 1.5e-4, 7e-4]))
    assert path.stat().st_size > 10_000
    with pytest.raises(InputError, match="pair_strains"):
        plot_radial_pairs(eps, eps, np.zeros((2, 2)), tmp_path / "bad.png")
