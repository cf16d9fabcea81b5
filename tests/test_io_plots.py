"""Plots: Eurocode 2 curve values and PNGs written from plain arrays."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pytest
from _io_scenes import cantilever

from dem.errors import InputError
from dem.io.fields import bond_arrays, particle_damage
from dem.io.plots import (
    eurocode2_curve,
    eurocode2_parameters,
    plane_in_slice,
    plot_broken_bonds,
    plot_damage_slice,
    plot_series,
    plot_stress_strain,
    series_label,
    settled_range,
)


def test_eurocode2_curve_peaks_at_fc_and_eps_c1():
    for fc in (20.0, 38.0, 60.0):
        p = eurocode2_parameters(fc)
        assert p["E_cm"] == pytest.approx(22e3 * (fc / 10) ** 0.3)
        assert p["eps_c1"] == pytest.approx(min(0.7 * fc**0.31 / 1000, 0.0028))
        eps = np.linspace(0, p["eps_cu1"], 2001)
        s = eurocode2_curve(eps, fc)
        assert eurocode2_curve(p["eps_c1"], fc) == pytest.approx(fc)
        assert np.nanmax(s) == pytest.approx(fc, rel=1e-6)
        assert eps[np.nanargmax(s)] == pytest.approx(p["eps_c1"], abs=2e-6)
        # initial slope 1.05 E_cm: k fc / eps_c1
        assert s[1] / eps[1] == pytest.approx(1.05 * p["E_cm"], rel=2e-3)
    assert np.isnan(eurocode2_curve(0.004, 30.0))  # past eps_cu1 = 3.5 per mille
    with pytest.raises(InputError, match=r"fc \(MPa\) = -5"):
        eurocode2_parameters(-5.0)


def _is_png(path, min_px=300):
    img = mpimg.imread(path)
    assert img.shape[0] > min_px and img.shape[1] > min_px
    assert img[..., :3].std() > 0.05  # not a blank canvas


def test_stress_strain_and_broken_bonds_pngs(tmp_path):
    eps = np.linspace(0, 0.003, 80)
    sig = 1e6 * eurocode2_curve(eps, 40.0)
    sig = np.nan_to_num(sig) * 0.95
    _is_png(plot_stress_strain(eps, sig, tmp_path / "ss.png"))
    counts = {"compression": np.cumsum(eps > 0.001), "tension": np.cumsum(eps > 0.0005),
              "shear": np.cumsum(eps > 0.002)}
    _is_png(plot_broken_bonds(eps, counts, tmp_path / "bb.png", total_bonds=500))
    with pytest.raises(InputError, match="same length"):
        plot_stress_strain(eps, sig[:-1], tmp_path / "x.png")


def test_damage_slice_and_series_from_a_run(tmp_path):
    sim = cantilever()
    sim.run(5000)
    i, j, intact, _ = bond_arrays(sim)
    d = particle_damage(sim.state.n, i, j, intact)
    assert d.max() > 0
    _is_png(plot_damage_slice(sim.state.pos, sim.state.radius, d, tmp_path / "d.png",
                              normal="z", at=0.0))
    with pytest.raises(InputError, match="no particle centre within"):
        plot_damage_slice(sim.state.pos, sim.state.radius, d, tmp_path / "e.png",
                          normal="z", at=5.0)
    t = np.linspace(0, 1, 50)
    _is_png(plot_series({"time": t, "step": np.arange(50), "kinetic_energy": t**2,
                         "broken_tension": np.floor(10 * t), "tip": np.sin(t)},
                        tmp_path / "s.png"))


def test_particle_damage_counts_bonds():
    i = np.array([0, 1, 2, 0])
    j = np.array([1, 2, 3, 2])
    intact = np.array([True, False, True, True])
    d = particle_damage(5, i, j, intact)
    np.testing.assert_allclose(d, [0.0, 0.5, 1 / 3, 0.0, 0.0])


def test_series_labels_carry_the_unit_of_the_name():
    assert series_label("tip_uy_mm") == "tip uy (mm)"
    assert series_label("reaction_fy_N") == "reaction fy (N)"
    assert series_label("speed_m_s") == "speed (m/s)"
    assert series_label("stress_MPa") == "stress (MPa)"
    assert series_label("floor_contacts") == "floor contacts (count)"
    assert series_label("kinetic_energy") == "kinetic energy (J)"
    assert series_label("pinch") == "pinch (no unit)"


def test_settled_range_zooms_past_an_impact_spike():
    t = np.linspace(0.0, 0.4, 400)
    force = np.where(t > 0.2, 0.167, 0.0)
    force[95] = 65.0  # the impact
    lo, hi = settled_range(force)
    assert lo < 0.167 < hi and hi - lo < 0.2  # the resting force fills the zoom
    assert settled_range(np.sin(t)) is None  # nothing to zoom past


def test_plane_cuts_the_slice_along_its_trace():
    angle = np.radians(80.0)  # a plane 80 degrees to the horizontal, normal in x-z
    n = np.array([np.sin(angle), 0.0, np.cos(angle)])
    p0 = np.array([0.001, 0.0, 0.05])
    x, z = plane_in_slice(p0, n, 1, 0, 2, 0.0, (-0.025, 0.025), (0.0, 0.1))
    assert np.allclose(n[0] * (x - p0[0]) + n[2] * (z - p0[2]), 0.0, atol=1e-15)
    assert np.allclose(z, (0.0, 0.1))  # steep: spans the height
    assert plane_in_slice(p0, np.array([0.0, 1.0, 0.0]), 1, 0, 2, 0.0,
                          (-1, 1), (0, 1)) is None  # parallel to the slice
