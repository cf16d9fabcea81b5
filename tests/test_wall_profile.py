"""The solid fraction against the distance from a cylinder's walls, and cored specimens."""

import math

import numpy as np
import pytest

from dem.errors import InputError
from dem.lab.specimens import cored_cylinder, cored_stock, specimen_path
from dem.packing import BoxMould, CylinderMould, Packing, analyse, wall_profile
from dem.packing.statistics import covered

A = 1e-3  # sphere radius of the lattice (m)


def _cubic_lattice(R: float, H: float) -> Packing:
    """Touching spheres of radius A on a simple cubic lattice of spacing 2A, the bottom
    layer's centres at z = A (on the end face), every sphere wholly inside the cylinder."""
    g = np.arange(-R, R + 1e-12, 2 * A)
    z = np.arange(A, H - A + 1e-12, 2 * A)
    x, y, zz = np.meshgrid(g, g, z, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), zz.ravel()])
    pos = pos[np.hypot(pos[:, 0], pos[:, 1]) + A <= R]
    rad = np.full(len(pos), A)
    mould = CylinderMould(2 * R, H)
    return Packing(pos, rad, mould, analyse(pos, rad, mould, etas=()))


def test_covered_is_the_inside_of_the_spheres():
    pos = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    rad = np.array([1.0, 0.5])
    pts = np.array([[0.99, 0, 0], [1.01, 0, 0], [3.0, 0.49, 0], [3.0, 0.51, 0], [2, 2, 2]])
    assert covered(pts, pos, rad).tolist() == [True, False, True, False, False]
    assert covered(np.empty((0, 3)), pos, rad).size == 0
    with pytest.raises(InputError, match="points"):
        covered(np.zeros((4, 2)), pos, rad)
    with pytest.raises(InputError, match="radius"):
        covered(pts, pos, rad[:1])


def test_profile_of_a_cubic_lattice_against_its_closed_form():
    # a simple cubic lattice of touching spheres fills pi / 6 of space; a plane at height
    # u above a layer's mid-plane cuts each cell's sphere in pi (A^2 - u^2) / (4 A^2) of
    # it, so a bin [a, b] of distance from the end face (whose first layer's centres lie
    # A above it) holds pi / 4 (1 - mean of (A - z)^2 / A^2 over the bin)
    pk = _cubic_lattice(R=0.02, H=0.02)
    w = wall_profile(pk, depth=2 * A, bins=4, samples_per_bin=200_000, seed=3)
    assert w.error < 0.0012 and w.r_mean == pytest.approx(A, rel=1e-12)
    tol = 5 * w.error
    assert w.bulk == pytest.approx(math.pi / 6, abs=tol)

    def band(a: float, b: float) -> float:
        mean_sq = ((A - a) ** 3 - (A - b) ** 3) / (3 * (b - a)) / A**2
        return math.pi / 4 * (1 - mean_sq)

    want = [band(a, b) for a, b in zip(w.edges[:-1], w.edges[1:])]
    assert np.allclose(w.ends, want, atol=tol)
    # the bins' values differ by far more than the tolerance: a profile measured from the
    # wrong face, or out of order, fails
    assert want[1] - want[0] > 10 * tol
    # the first two bins integrated are the first layer's first half
    assert w.layer(A, "ends") == pytest.approx(0.5 * (w.ends[0] + w.ends[1]), rel=1e-12)
    assert w.layer(A, "ends") == pytest.approx(band(0.0, A), abs=tol)
    assert np.allclose(w.distance, [0.25e-3, 0.75e-3, 1.25e-3, 1.75e-3])


def test_layer_means_weigh_the_rings_by_their_volume():
    from dem.packing import WallProfile

    w = WallProfile(edges=np.array([0.0, 1e-3, 2e-3]), lateral=np.array([1.0, 0.0]),
                    ends=np.array([1.0, 0.0]), bulk=0.6, error=0.0, r_mean=1e-3, radius=3e-3)
    # rings 3-2 mm and 2-1 mm from the axis: volumes in the ratio 5 : 3
    assert w.layer(2e-3) == pytest.approx(5 / 8, rel=1e-12)
    assert w.layer(1.5e-3) == pytest.approx(5 / (5 + 1.75), rel=1e-12)  # 2-1.5 mm: 1.75
    assert w.layer(2e-3, "ends") == pytest.approx(0.5, rel=1e-12)  # slabs of equal volume
    with pytest.raises(InputError, match="depth"):
        w.layer(3e-3)


def test_profile_refuses_what_it_cannot_measure():
    pk = _cubic_lattice(R=0.01, H=0.01)
    with pytest.raises(InputError, match="depth"):
        wall_profile(pk, depth=0.0)
    with pytest.raises(InputError, match="depth"):
        wall_profile(pk, depth=0.006)  # the core would vanish
    box = Packing(pk.positions, pk.radii, BoxMould(np.full(3, -0.01), np.full(3, 0.02)),
                  pk.report)
    with pytest.raises(InputError, match="CylinderMould"):
        wall_profile(box)
    with pytest.raises(InputError, match="which"):
        wall_profile(pk, samples_per_bin=1000).layer(1e-3, "top")


def test_a_core_is_the_middle_of_a_wider_packing(tmp_path):
    from dem.lab.specimens import packed_specimen
    from dem.packing.statistics import solid_volume

    core = cored_cylinder(0.02, 0.02, margin=0.01, seed=2, cache=tmp_path)
    stock_mould = cored_stock(0.02, 0.02, margin=0.01)
    assert stock_mould.diameter == pytest.approx(0.04)
    assert specimen_path(stock_mould, tmp_path, seed=2).exists()  # the stock is cached
    # the core is exactly the stock's spheres whose centres lie within its radius
    stock = packed_specimen(stock_mould, seed=2, cache=tmp_path)
    inside = np.hypot(stock.positions[:, 0], stock.positions[:, 1]) <= 0.01
    assert 0 < inside.sum() < stock.n and core.n == int(inside.sum())
    assert np.array_equal(core.positions, stock.positions[inside])
    assert np.array_equal(core.radii, stock.radii[inside])
    rho = np.hypot(core.positions[:, 0], core.positions[:, 1])
    assert np.any(rho + core.radii > 0.01)  # cut spheres stand out of the core
    assert isinstance(core.mould, CylinderMould) and core.mould.diameter == 0.02
    assert core.report.packer["cored_particles_of_stock"] == [core.n, stock.n]
    # its report is the core's: the porosity inside the core's cylinder (analytic), as
    # uniform points in that cylinder count it (a wrong mould would be far off)
    vs, se = solid_volume(core.positions, core.radii, core.mould, "monte_carlo",
                          n_samples=400_000)
    assert core.report.porosity == pytest.approx(1 - vs / core.mould.volume, abs=0.01)
    # the same core again, from the cached stock, bit for bit
    again = cored_cylinder(0.02, 0.02, margin=0.01, seed=2, cache=tmp_path)
    assert np.array_equal(again.positions, core.positions)
    with pytest.raises(InputError, match="margin"):
        cored_stock(0.02, 0.02, margin=-1.0)


def test_profile_from_the_side_wall_against_a_grid_count():
    # the shells from the curved wall, counted independently: a regular grid of points
    # (uniform in volume by construction) in each shell, covered where the nearest centre
    # lies within A (the spheres are all of radius A)
    from scipy.spatial import cKDTree

    pk = _cubic_lattice(R=0.012, H=0.012)
    w = wall_profile(pk, depth=2 * A, bins=4, samples_per_bin=200_000, seed=5)
    g = np.arange(-0.012, 0.012, 0.037e-3) + 0.011e-3
    zs = 2 * A + (np.arange(80) + 0.5) * 0.1e-3  # four whole periods of the lattice
    x, y = np.meshgrid(g, g, indexing="ij")
    rho = np.hypot(x, y).ravel()
    tree = cKDTree(pk.positions)
    for k, (a, b) in enumerate(zip(w.edges[:-1], w.edges[1:])):
        sel = (rho > 0.012 - b) & (rho <= 0.012 - a)
        xy = np.column_stack([x.ravel()[sel], y.ravel()[sel]])
        pts = np.concatenate([np.column_stack([xy, np.full(len(xy), z)]) for z in zs])
        d, _ = tree.query(pts)
        assert w.lateral[k] == pytest.approx(float(np.mean(d <= A)), abs=5 * w.error), k
    # next to the wall the lattice leaves room: the first shell is far below the bulk
    assert w.lateral[0] < 0.5 * w.bulk
