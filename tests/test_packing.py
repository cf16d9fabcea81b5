"""Packers, moulds, packing statistics and specimen files."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from dem.errors import InputError
from dem.packing import (
    BoxMould,
    CollectiveRearrangement,
    CylinderMould,
    Discrete,
    LatticePacker,
    MeshMould,
    RandomSequentialPacker,
    Uniform,
    load,
)
from dem.packing.moulds import _closest_on_triangle
from dem.packing.neighbours import neighbour_list, pairs_from_csr
from dem.packing.statistics import (
    cap_volume,
    contact_normals,
    coordination,
    dispersion_factor,
    fabric_tensor,
    lens_volume,
    orientation_histograms,
    overlaps,
    porosity,
    size_distribution,
    solid_volume,
)

R_MIN, R_MAX = 1.28e-3, 3.02e-3  # the thesis' reference radii (m)


@pytest.fixture(scope="module")
def cube_packing():
    """Collective rearrangement in a 45 mm cube with the thesis' size distribution."""
    return CollectiveRearrangement(R_MIN, R_MAX).pack(BoxMould.from_size(0.045), seed=7)


def interior(packing, margin: float) -> np.ndarray:
    dw, _ = packing.mould.wall_distance(packing.positions)
    return dw > margin


# --------------------------------------------------------------------------- moulds
def test_box_mould_distance_and_normal_are_exact():
    rng = np.random.default_rng(0)
    box = BoxMould([0.0, 0.0, 0.0], [1.0, 2.0, 3.0])
    p = rng.uniform(-1.0, 4.0, (5000, 3))
    d, n = box.wall_distance(p)
    inside = np.all((p > box.lo) & (p < box.hi), axis=1)
    assert np.array_equal(d > 0, inside)
    ref_in = np.min(np.concatenate([p - box.lo, box.hi - p], axis=1), axis=1)
    ref_out = np.linalg.norm(p - np.clip(p, box.lo, box.hi), axis=1)
    assert np.allclose(d, np.where(inside, ref_in, -ref_out), atol=1e-15)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    # the nearest wall point p - d n lies on the wall
    assert np.max(np.abs(box.wall_distance(p - d[:, None] * n)[0])) < 1e-12


def test_cylinder_mould_distance_and_normal_are_exact():
    rng = np.random.default_rng(1)
    cyl = CylinderMould(0.1, 0.2, base=(0.01, -0.02, 0.03))
    p = rng.uniform(-0.1, 0.3, (5000, 3))
    d, n = cyl.wall_distance(p)
    q = p - cyl.base
    rho = np.hypot(q[:, 0], q[:, 1])
    inside = (rho < 0.05) & (q[:, 2] > 0) & (q[:, 2] < 0.2)
    assert np.array_equal(d > 0, inside)
    assert np.allclose(d[inside], np.minimum(0.05 - rho, np.minimum(q[:, 2], 0.2 - q[:, 2]))
                       [inside])
    assert np.max(np.abs(cyl.wall_distance(p - d[:, None] * n)[0])) < 1e-12
    assert cyl.volume == pytest.approx(math.pi * 0.05**2 * 0.2)
    assert cyl.contains(cyl.sample(2000, rng)).all()


def test_mesh_mould_matches_the_analytic_box():
    rng = np.random.default_rng(2)
    box = BoxMould([0.0, 0.0, 0.0], [0.02, 0.03, 0.04])
    mesh = trimesh.creation.box(extents=(0.02, 0.03, 0.04))
    mesh.apply_translation((0.01, 0.015, 0.02))
    mm = MeshMould(mesh, band=0.05)
    p = rng.uniform(-0.01, 0.05, (4000, 3))
    dm, nm = mm.wall_distance(p)
    db, nb_ = box.wall_distance(p)
    assert np.allclose(dm, db, atol=1e-14)
    assert np.allclose(nm, nb_, atol=1e-9)
    assert mm.volume == pytest.approx(box.volume)


def test_mesh_mould_signed_distance_on_a_sphere():
    rng = np.random.default_rng(3)
    mesh = trimesh.creation.icosphere(3, radius=0.02)
    mm = MeshMould(mesh, band=0.004)
    p = rng.uniform(-0.025, 0.025, (3000, 3))
    d, n = mm.wall_distance(p)
    exact = 0.02 - np.linalg.norm(p, axis=1)
    near = np.abs(exact) < 0.003
    # against the nearest of all triangles (brute force, no binning)
    tri = mesh.triangles
    brute = np.array([min(np.linalg.norm(x - _closest_on_triangle(x, *t)[0]) for t in tri)
                      for x in p[near][:150]])
    assert np.allclose(np.abs(d[near][:150]), brute, rtol=0, atol=1e-15)
    # and the faceting error of the sphere is small
    assert np.max(np.abs(d[near] - exact[near])) < 1e-4
    assert np.array_equal(d[~near] > 0, exact[~near] > 0)
    cp = p[near] - d[near, None] * n[near]
    assert np.max(np.abs(mm.wall_distance(cp)[0])) < 1e-12


def test_closest_point_on_triangle_against_dense_sampling():
    rng = np.random.default_rng(5)
    u, v = np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301))
    keep = u + v <= 1
    u, v = u[keep], v[keep]
    for _ in range(40):
        a, b, c = rng.normal(size=(3, 3))
        x = 2 * rng.normal(size=3)
        cp, _ = _closest_on_triangle(x, a, b, c)
        samples = a + u[:, None] * (b - a) + v[:, None] * (c - a)
        dmin = np.min(np.linalg.norm(samples - x, axis=1))
        dcp = np.linalg.norm(cp - x)
        edge = max(np.linalg.norm(b - a), np.linalg.norm(c - a))
        assert dcp <= dmin + 1e-12 and dcp >= dmin - edge / 300
        # the point lies on the triangle: non-negative barycentric coordinates
        m = np.column_stack([b - a, c - a])
        lam = np.linalg.lstsq(m, cp - a, rcond=None)[0]
        assert np.all(lam >= -1e-9) and lam.sum() <= 1 + 1e-9
        assert np.allclose(m @ lam, cp - a, atol=1e-12)


def test_bad_moulds_are_rejected():
    with pytest.raises(InputError, match="empty mould"):
        BoxMould([0, 0, 0], [1, 0, 1])
    with pytest.raises(InputError, match="cylinder diameter"):
        CylinderMould(-0.1, 0.2)
    open_mesh = trimesh.creation.box()
    open_mesh.update_faces(np.arange(len(open_mesh.faces)) > 0)
    with pytest.raises(InputError, match="not closed"):
        MeshMould(open_mesh)
    with pytest.raises(InputError, match="Trimesh"):
        MeshMould("a mould")


# --------------------------------------------------------------------------- neighbours
def test_neighbour_list_equals_brute_force():
    rng = np.random.default_rng(4)
    pos = rng.random((700, 3)) * 0.03
    rad = rng.uniform(5e-4, 2e-3, 700)
    ptr, nbr = neighbour_list(pos, rad, 3e-4)
    i, j = pairs_from_csr(ptr, nbr)
    d2 = np.sum((pos[:, None] - pos[None]) ** 2, axis=2)
    cut = rad[:, None] + rad[None] + 3e-4
    bi, bj = np.nonzero(np.triu(d2 < cut**2, 1))
    assert np.array_equal(i, bi) and np.array_equal(j, bj)
    assert np.all(np.diff(ptr) == np.bincount(np.concatenate([bi, bj]), minlength=700))


# --------------------------------------------------------------------------- statistics
def test_lens_and_cap_volumes():
    r = 1.0
    assert lens_volume(r, r, 0.0) == pytest.approx(4 / 3 * math.pi)
    assert lens_volume(r, 0.5, 0.2) == pytest.approx(4 / 3 * math.pi * 0.125)
    assert lens_volume(r, r, 2.0) == 0.0
    for d in (0.3, 1.0, 1.9):  # equal spheres: pi (4r + d)(2r - d)^2 / 12
        assert lens_volume(r, r, d) == pytest.approx(math.pi * (4 + d) * (2 - d) ** 2 / 12)
    assert cap_volume(r, r) == pytest.approx(2 / 3 * math.pi)
    assert cap_volume(r, 0.0) == 0.0 and cap_volume(r, 3.0) == pytest.approx(4 / 3 * math.pi)


def test_porosity_analytic_agrees_with_monte_carlo(cube_packing):
    p = cube_packing
    n_a, _ = porosity(p.positions, p.radii, p.mould)
    n_mc, se = porosity(p.positions, p.radii, p.mould, "monte_carlo", n_samples=400_000, seed=1)
    assert se < 1e-3
    assert abs(n_a - n_mc) < 4 * se + 1e-3


def test_porosity_of_overlapping_pair_counts_the_lens_once():
    box = BoxMould.from_size(0.1)
    pos = np.array([[-0.01, 0, 0], [0.01, 0, 0]])
    rad = np.array([0.015, 0.012])
    vs, _ = solid_volume(pos, rad, box)
    exact = 4 / 3 * math.pi * (0.015**3 + 0.012**3) - lens_volume(0.015, 0.012, 0.02)
    assert vs == pytest.approx(exact, rel=1e-12)
    vs_mc, se = solid_volume(pos, rad, box, "monte_carlo", n_samples=2_000_000, seed=2)
    assert abs(vs_mc - exact) < 4 * se


def test_dispersion_factor_reproduces_the_thesis_specimens():
    # Table 4.2: (r_min, r_mean, r_max) in mm -> df 0.81 for all three
    for lo, mean, hi in ((1.28, 2.14, 3.02), (1.61, 2.70, 3.80), (1.15, 1.92, 2.71)):
        r = np.array([lo, hi, mean, mean])
        assert dispersion_factor(r) == pytest.approx(0.81, abs=0.005)


def test_fabric_and_orientation_histograms_of_known_networks():
    axes = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    F, ev = fabric_tensor(np.repeat(axes, 5, axis=0))
    assert np.allclose(F, np.eye(3) / 3) and np.allclose(ev, 1 / 3)
    _, ev = fabric_tensor(np.array([[0, 0, 1.0], [0, 0, -1.0]]))
    assert np.allclose(ev, [0, 0, 1])
    h = orientation_histograms(np.array([[1.0, 0, 0], [0, 1.0, 0], [1, 1, 0] / np.sqrt(2)]),
                               bins=4)
    assert list(h["XY"][1]) == [1, 1, 1, 0]
    with pytest.raises(InputError):
        fabric_tensor(np.zeros((0, 3)))


# --------------------------------------------------------------------------- lattice / RSA
@pytest.mark.parametrize("kind, z", [("sc", 6), ("fcc", 12), ("hcp", 12)])
def test_lattice_coordination_and_bulk_density(kind, z):
    r = 1e-3
    p = LatticePacker(r, kind).pack(BoxMould.from_size(0.03), seed=None)
    _, counts = coordination(p.positions, p.radii, 1.0 + 1e-9)
    deep = interior(p, 2.5e-3)
    assert np.all(counts[deep] == z)
    pair, wall = overlaps(p.positions, p.radii, p.mould)
    assert pair.max() < 1e-9 and wall.max() < 1e-9
    phi_bulk = math.pi / 6 if kind == "sc" else math.pi / math.sqrt(18)
    inner = BoxMould.from_size(0.02)
    vs, se = solid_volume(p.positions, p.radii, inner, "monte_carlo", n_samples=300_000)
    assert vs / inner.volume == pytest.approx(phi_bulk, abs=4 * se / inner.volume + 0.02)


def test_random_sequential_is_overlap_free_and_reproducible():
    box = BoxMould.from_size(0.04)
    pk = RandomSequentialPacker(R_MIN, R_MAX, solid_fraction=0.3)
    a, b = pk.pack(box, seed=5), pk.pack(box, seed=5)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radii, b.radii)
    assert a.report.max_overlap == 0.0 and a.report.max_wall_overlap == 0.0
    assert 0.2 < 1 - a.report.porosity <= 0.31  # the last drawn sphere may overshoot
    c = pk.pack(box, seed=6)
    assert not np.array_equal(a.positions[:10], c.positions[:10])


# ------------------------------------------------------------ collective rearrangement
def test_collective_rearrangement_reaches_the_target_overlap(cube_packing):
    rep = cube_packing.report
    assert rep.max_overlap <= 0.02 + 1e-12
    assert rep.max_wall_overlap <= 0.02 + 1e-12
    assert np.all(cube_packing.mould.contains(cube_packing.positions))
    pk = rep.packer
    assert pk["inserted"] - pk["removed"] == rep.n_particles
    assert pk["limits"][-1] == pytest.approx(0.02)


def test_collective_rearrangement_density_and_size_distribution(cube_packing):
    p = cube_packing
    # the bulk, away from the walls' loosening, as dense as the thesis' specimen
    core = BoxMould.from_size(0.045 - 4 * R_MAX)
    vs, se = solid_volume(p.positions, p.radii, core, "monte_carlo", n_samples=400_000)
    assert vs / core.volume > 0.62
    assert p.report.porosity < 0.43  # whole cube: 45 mm is only 7.5 particles across
    # the imposed uniform distribution survives the removals
    assert R_MIN <= p.radii.min() and p.radii.max() <= R_MAX
    assert p.radii.mean() == pytest.approx(0.5 * (R_MIN + R_MAX), rel=0.04)
    assert p.report.dispersion_factor == pytest.approx(0.81, abs=0.03)
    edges, counts, cum = size_distribution(p.radii, bins=6)
    assert counts.sum() == p.n and cum[-1] == 1.0
    assert counts.min() > 0.6 * counts.mean()


def test_collective_rearrangement_keeps_the_imposed_size_distribution():
    """The removals must not shift the sizes: on a 50 x 100 mm cylinder (about 2,500
    particles) the mean radius stays within 2.5 standard errors of the imposed 2.15 mm
    and a Kolmogorov-Smirnov test does not reject the uniform distribution at 1 %.
    The schedule that started at an overlap limit of 0.3 ends at a mean of 2.18 mm
    (3.0 standard errors) with p = 0.0014 on this seed and fails both."""
    from scipy.stats import kstest

    p = CollectiveRearrangement(R_MIN, R_MAX).pack(CylinderMould(0.05, 0.1), seed=1)
    r = p.radii
    se = r.std() / math.sqrt(r.size)
    assert abs(r.mean() - 0.5 * (R_MIN + R_MAX)) < 2.5 * se
    assert kstest(r, "uniform", args=(R_MIN, R_MAX - R_MIN)).pvalue > 0.01
    # about the thesis' particle count per volume (20,561 in 100 x 200 mm, an eighth
    # of that volume here, less the looser layer at the wall)
    assert 0.93 * 20_561 / 8 < r.size < 20_561 / 8
    assert p.report.porosity < 0.40


def test_collective_rearrangement_coordination_follows_the_thesis_trend(cube_packing):
    p = cube_packing
    deep = interior(p, 2 * R_MAX)
    z = {}
    for eta in (1.0, 1.1, 1.2):
        _, counts = coordination(p.positions, p.radii, eta)
        z[eta] = counts[deep].mean()
    assert z[1.0] < z[1.1] < z[1.2]
    # thesis (whole 100 x 200 mm specimen): 8.23 at eta 1.1, 9.58 at eta 1.2
    assert z[1.1] == pytest.approx(8.23, rel=0.12)
    assert z[1.2] == pytest.approx(9.58, rel=0.12)
    assert z[1.2] - z[1.1] == pytest.approx(9.58 - 8.23, abs=0.6)


def test_collective_rearrangement_is_isotropic(cube_packing):
    p = cube_packing
    for eta in (1.0, 1.2):
        i, j = __import__("dem.bonding", fromlist=["bond_pairs"]).bond_pairs(
            p.positions, p.radii, eta)
        _, ev = fabric_tensor(contact_normals(p.positions, i, j))
        assert np.all(np.abs(ev - 1 / 3) < 0.03), ev
    hist = orientation_histograms(contact_normals(p.positions, i, j), bins=6)
    for _, (_, counts) in hist.items():
        assert counts.min() > 0.75 * counts.mean()


def test_collective_rearrangement_is_reproducible_for_a_seed():
    mould = CylinderMould(0.025, 0.025)
    pk = CollectiveRearrangement(1.5e-3, 2.5e-3, stall_window=20, stall_tolerance=0.02)
    a, b = pk.pack(mould, seed=11), pk.pack(mould, seed=11)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radii, b.radii)
    assert a.report.packer["iterations"] == b.report.packer["iterations"]
    c = pk.pack(mould, seed=12)
    assert a.n != c.n or not np.array_equal(a.positions, c.positions)


@pytest.mark.slow
def test_collective_rearrangement_in_a_mesh_mould_with_a_custom_distribution():
    mesh = trimesh.creation.icosphere(2, radius=0.012)
    mould = MeshMould(mesh)
    dist = Discrete([1.2e-3, 2.0e-3], [2.0, 1.0])
    p = CollectiveRearrangement(distribution=dist, target_overlap=0.03, stall_window=20,
                                stall_tolerance=0.02).pack(mould, seed=3)
    assert set(np.unique(p.radii)) <= {1.2e-3, 2.0e-3}
    assert p.report.max_overlap <= 0.03 + 1e-12 and p.report.max_wall_overlap <= 0.03 + 1e-12
    assert mesh.contains(p.positions).all()
    assert p.report.porosity < 0.5


def test_callable_distribution_and_bad_input():
    with pytest.raises(InputError, match="r_min"):
        Uniform(-1e-3, 2e-3)
    with pytest.raises(InputError, match="must not exceed r_max"):
        CollectiveRearrangement(3e-3, 1e-3)
    with pytest.raises(InputError, match="target_overlap"):
        CollectiveRearrangement(1e-3, 2e-3, target_overlap=0.0)
    with pytest.raises(InputError, match="initial_porosity"):
        CollectiveRearrangement(1e-3, 2e-3, initial_porosity=1.2)
    with pytest.raises(InputError, match="give r_min and r_max"):
        CollectiveRearrangement()

    def bad(rng, n):
        return -np.ones(n)

    with pytest.raises(InputError, match="radius"):
        CollectiveRearrangement(distribution=bad).pack(BoxMould.from_size(0.01))
    # a mould too small for any particle of the distribution
    with pytest.raises(InputError, match="empty specimen"):
        LatticePacker(1e-3).pack(BoxMould.from_size(1e-3))
    with pytest.raises(InputError, match="Mould"):
        LatticePacker(1e-3).pack("cylinder")


# --------------------------------------------------------------------------- specimen files
def test_specimen_round_trip_is_exact(cube_packing, tmp_path):
    path = tmp_path / "cube"
    cube_packing.save(path)
    q = load(tmp_path / "cube.npz")
    assert np.array_equal(q.positions, cube_packing.positions)
    assert np.array_equal(q.radii, cube_packing.radii)
    assert q.seed == 7 and q.packer == "collective_rearrangement"
    assert q.report == cube_packing.report
    assert q.parameters == cube_packing.parameters
    assert q.mould.to_dict() == cube_packing.mould.to_dict()
    st = q.to_state(density=2700.0)
    assert st.n == q.n and np.allclose(st.mass, 2700 * 4 / 3 * np.pi * q.radii**3)


def test_specimen_round_trip_with_a_mesh_mould(tmp_path):
    mould = MeshMould(trimesh.creation.icosphere(2, radius=0.01))
    p = LatticePacker(1e-3, "hcp").pack(mould)
    p.save(tmp_path / "ball.npz")
    q = load(tmp_path / "ball.npz")
    assert np.array_equal(q.mould.mesh.vertices, mould.mesh.vertices)
    assert np.array_equal(q.mould.mesh.faces, mould.mesh.faces)
    pts = np.random.default_rng(0).uniform(-0.012, 0.012, (500, 3))
    assert np.array_equal(q.mould.wall_distance(pts)[0], mould.wall_distance(pts)[0])
    with pytest.raises(InputError, match="does not exist"):
        load(tmp_path / "missing.npz")
