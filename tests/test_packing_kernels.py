"""Kernels of collective rearrangement: rows, relaxation, removal, list validity, threads."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from scipy.spatial import cKDTree

from dem.packing import BoxMould, CollectiveRearrangement, CylinderMould
from dem.packing import rearrangement_kernels as rk
from dem.packing.collective_rearrangement import REVISION

R_MIN, R_MAX = 1.28e-3, 3.02e-3
#: no particle near a wall: the wall query's distances and normals, empty
NO_WALL = (np.zeros(0), np.zeros((0, 3)))


def random_spheres(n: int, seed: int = 0, fill: float = 0.75):
    """``n`` spheres of radii 1.28-3.02 mm at random in a cube, overlapping (solid
    fraction ``fill`` counted with overlaps)."""
    rng = np.random.default_rng(seed)
    radius = rng.uniform(R_MIN, R_MAX, n)
    side = (np.sum(4 / 3 * np.pi * radius**3) / fill) ** (1 / 3)
    return np.ascontiguousarray(rng.uniform(0.0, side, (n, 3))), radius


def brute_relax(pos, radius, relaxation):
    """The module's definitions, pair by pair with numpy: displacement, largest relative
    overlap, crowding."""
    i, j = cKDTree(pos).query_pairs(2 * R_MAX, output_type="ndarray").T
    e = pos[i] - pos[j]
    d = np.linalg.norm(e, axis=1)
    delta = radius[i] + radius[j] - d
    on = delta > 0
    i, j, e, d, delta = i[on], j[on], e[on], d[on], delta[on]
    vi, vj = radius[i] ** 3, radius[j] ** 3
    f = (relaxation * delta / ((vi + vj) * d))[:, None] * e
    disp = np.zeros_like(pos)
    np.add.at(disp, i, f * vj[:, None])
    np.add.at(disp, j, -f * vi[:, None])
    rel = np.zeros(len(pos))
    r = delta / np.minimum(radius[i], radius[j])
    np.maximum.at(rel, i, r)
    np.maximum.at(rel, j, r)
    crowd = np.zeros(len(pos))
    c = delta / (radius[i] + radius[j])
    np.add.at(crowd, i, c)
    np.add.at(crowd, j, c)
    return disp, rel, crowd


def relax(pos, radius, kern, skin=0.6e-3, relaxation=0.8, max_step=10.0):
    """One iteration with no wall: the rows, each particle's displacement (moved less
    current position), its relative overlap and crowding."""
    rows = rk.NeighbourRows(skin)
    rows.build(pos, radius, kern)
    n = len(pos)
    moved, rel, crowd, travel = np.empty_like(pos), np.empty(n), np.empty(n), np.empty(n)
    worst, energy, reach = kern.relax(pos, radius, rows.nbr, rows.count, relaxation,
                                      np.full(n, -1, np.int64), *NO_WALL, rows.reference,
                                      max_step, moved, rel, crowd, travel)
    assert worst == rel.max() and energy == pytest.approx(np.sum(rel**2), rel=1e-12)
    assert np.array_equal(rows.reference, pos)  # built at these positions: travel is the step
    assert travel == pytest.approx(np.sum((moved - pos) ** 2, axis=1), rel=1e-9, abs=1e-30)
    assert reach == rk.largest_two_sum(travel)
    return rows, moved - pos, rel, crowd


def test_two_spheres_move_apart_by_their_volume_shares():
    """Closed form: a pair overlapping by delta separates along its axis, the sphere of
    radius r_a moving relaxation * delta * r_b^3 / (r_a^3 + r_b^3)."""
    ra, rb, delta = 2e-3, 1.5e-3, 0.3e-3
    pos = np.array([[0.0, 0.0, 0.0], [ra + rb - delta, 0.0, 0.0]])
    radius = np.array([ra, rb])
    _, disp, rel, crowd = relax(pos, radius, rk.kernels(2, 1), relaxation=0.5)
    share = 0.5 * delta / (ra**3 + rb**3)
    assert disp[0] == pytest.approx([-share * rb**3, 0.0, 0.0], rel=1e-12, abs=1e-18)
    assert disp[1] == pytest.approx([share * ra**3, 0.0, 0.0], rel=1e-12, abs=1e-18)
    assert rel == pytest.approx([delta / rb, delta / rb], rel=1e-12)
    assert crowd == pytest.approx([delta / (ra + rb)] * 2, rel=1e-12)


def test_rows_hold_every_pair_in_reach_ascending_and_relax_matches_numpy():
    pos, radius = random_spheres(3000)
    skin = 0.6e-3
    rows, disp, rel, crowd = relax(pos, radius, rk.kernels(len(pos), 1), skin)
    tree = cKDTree(pos)
    want = [set() for _ in range(len(pos))]
    for a, b in tree.query_pairs(2 * R_MAX + skin, output_type="ndarray"):
        if np.linalg.norm(pos[a] - pos[b]) < radius[a] + radius[b] + skin:
            want[a].add(b)
            want[b].add(a)
    assert rows.count.sum() == sum(len(w) for w in want)
    for a in range(len(pos)):
        row = rows.nbr[a, :rows.count[a]]
        assert set(row.tolist()) == want[a]
        assert np.all(np.diff(row) > 0)
    bd, br, bc = brute_relax(pos, radius, 0.8)
    assert np.abs(disp - bd).max() <= 1e-12 * np.abs(bd).max()
    assert np.abs(rel - br).max() <= 1e-12 * br.max()
    assert np.abs(crowd - bc).max() <= 1e-12 * bc.max()


def test_serial_and_parallel_kernels_agree_bit_for_bit():
    """The parallel kernels sum each particle's row in the order the serial ones do."""
    pos, radius = random_spheres(rk.PARALLEL_FROM + 500, seed=3)
    n = len(pos)
    ser, par = rk.kernels(n, 1), rk.kernels(n, 2)
    assert ser.rows is not par.rows and ser.relax is not par.relax
    a, b = relax(pos, radius, ser), relax(pos, radius, par)
    assert np.array_equal(a[0].count, b[0].count)
    for x, y in zip(a[1:], b[1:]):
        assert np.array_equal(x, y)
    rows, _, rel, crowd = a
    out = [np.empty(n, np.bool_), np.empty(n, np.bool_)]
    for k, o in zip((ser, par), out):
        k.removal(pos, radius, rows.nbr, rows.count, rel, crowd, 0.1, o)
    assert np.array_equal(out[0], out[1]) and 0 < out[0].sum() < (rel > 0.1).sum()


def test_removal_takes_the_most_crowded_of_each_overlapping_pair():
    pos, radius = random_spheres(2000, seed=5)
    rows, _, rel, crowd = relax(pos, radius, rk.kernels(len(pos), 1))
    limit = 0.1
    gone = np.empty(len(pos), np.bool_)
    rk.kernels(len(pos), 1).removal(pos, radius, rows.nbr, rows.count, rel, crowd, limit, gone)
    assert np.all(rel[gone] > limit)
    i, j = cKDTree(pos).query_pairs(2 * R_MAX, output_type="ndarray").T
    touch = np.linalg.norm(pos[i] - pos[j], axis=1) < radius[i] + radius[j]
    both = touch & (rel[i] > limit) & (rel[j] > limit)
    i, j = i[both], j[both]
    assert not np.any(gone[i] & gone[j])  # never both partners of one overlap
    wins_j = (crowd[j] > crowd[i]) | ((crowd[j] == crowd[i]) & (j > i))
    assert not np.any(gone[i] & wins_j) and not np.any(gone[j] & ~wins_j)


def test_rows_stay_valid_until_the_two_largest_travels_reach_the_skin():
    """The rebuild test: no pair can have come closer than the sum of the two largest
    distances travelled, so every overlapping pair is in the rows until that reaches the
    skin."""
    rng = np.random.default_rng(2)
    pos, radius = random_spheres(2000, seed=2)
    skin = 0.6e-3
    kern = rk.kernels(len(pos), 1)
    rows = rk.NeighbourRows(skin)
    rows.build(pos, radius, kern)
    step = 0.02 * skin
    for _ in range(200):
        pos += step * rng.standard_normal(pos.shape)
        travel = np.sum((pos - rows.reference) ** 2, axis=1)
        if rk.largest_two_sum(travel) > skin:
            break
        i, j = cKDTree(pos).query_pairs(2 * R_MAX, output_type="ndarray").T
        touch = np.linalg.norm(pos[i] - pos[j], axis=1) < radius[i] + radius[j]
        for a, b in zip(i[touch], j[touch]):
            assert b in rows.nbr[a, :rows.count[a]]
    else:
        pytest.fail("the particles never travelled a skin")
    t = np.sort(np.sqrt(travel))
    assert rk.largest_two_sum(travel) == pytest.approx(t[-1] + t[-2], rel=1e-12)


def test_each_step_is_capped_at_a_fraction_of_the_radius():
    """A deep overlap moves each sphere by at most ``max_step`` of its radius, along the
    pair's axis; a shallow one by its share, uncapped."""
    ra, rb = 1e-3, 2e-3
    deep = np.array([[0.0, 0.0, 0.0], [0.5e-3, 0.0, 0.0]])  # overlap 2.5 mm
    _, disp, _, _ = relax(deep, np.array([ra, rb]), rk.kernels(2, 1), max_step=0.5)
    assert disp[0] == pytest.approx([-0.5 * ra, 0.0, 0.0], rel=1e-12)  # capped at 0.5 r_a
    assert disp[1] == pytest.approx([0.8 * 2.5e-3 * ra**3 / (ra**3 + rb**3), 0.0, 0.0],
                                    rel=1e-9)  # under its cap (1 mm): its share


def test_the_wall_pushes_a_particle_by_its_full_overlap():
    """A particle near the wall moves by its whole wall overlap along the inward normal;
    that overlap over its radius is its relative overlap, half of it its crowding."""
    r = 2e-3
    pos = np.array([[0.0, 0.0, 0.5e-3]])  # 1.5 mm into the floor z = 0
    rows = rk.NeighbourRows(0.6e-3)
    kern = rk.kernels(1, 1)
    rows.build(pos, np.array([r]), kern)
    moved, rel, crowd, travel = np.empty_like(pos), np.empty(1), np.empty(1), np.empty(1)
    worst, _, _ = kern.relax(pos, np.array([r]), rows.nbr, rows.count, 0.8,
                             np.zeros(1, np.int64), np.array([0.5e-3]),
                             np.array([[0.0, 0.0, 1.0]]), rows.reference, 10.0, moved, rel,
                             crowd, travel)
    assert moved[0] == pytest.approx([0.0, 0.0, 2e-3], rel=1e-12)
    assert worst == rel[0] == pytest.approx(0.75, rel=1e-12)
    assert crowd[0] == pytest.approx(0.375, rel=1e-12)


def test_packing_is_the_same_on_one_and_two_threads(monkeypatch):
    """The parallel kernels give the serial packing bit for bit (forced on from the
    first particle here)."""
    monkeypatch.setattr(rk, "PARALLEL_FROM", 1)
    mould = CylinderMould(0.03, 0.03)
    pk = CollectiveRearrangement(R_MIN, R_MAX, stall_window=20, stall_tolerance=0.02)
    before = numba.get_num_threads()
    try:
        got = []
        for threads in (1, 2):
            numba.set_num_threads(threads)
            got.append(pk.pack(mould, seed=4))
    finally:
        numba.set_num_threads(before)
    a, b = got
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radii, b.radii)
    assert a.report.packer["iterations"] == b.report.packer["iterations"]


def test_the_packer_revision_is_part_of_its_parameters():
    """Cached specimens are keyed on the parameters: a revision that packs differently
    must not reuse the packings of the one before."""
    p = CollectiveRearrangement(R_MIN, R_MAX).parameters()
    assert p["revision"] == REVISION >= 2
    small = CollectiveRearrangement(R_MIN, R_MAX, stall_window=20, stall_tolerance=0.02)
    info = small.pack(BoxMould.from_size(0.02), seed=1).report.packer
    assert 1 <= info["list_builds"] <= info["iterations"] + info["removal_rounds"] + 1
