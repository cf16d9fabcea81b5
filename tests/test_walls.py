"""Walls: mesh and plane contacts against analytic distances, moving walls, wall forces."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

import dem
from dem.contacts import HertzMindlin
from dem.walls import MeshWall, PlaneWall, mesh_topology

E, NU = 1e8, 0.3


def _sim_with(walls, pos, r):
    st = dem.ParticleState(pos, radius=r, density=2500.0)
    hm = HertzMindlin(E=E, nu=NU, restitution=0.5, friction=0.3, walls=walls, skin=1e-3)
    sim = dem.Simulation(st, dt=1e-9, allow_unstable_dt=True)
    sim.add_contact_law(hm)
    return sim, st, hm


def _box_overlaps(p, r, lo, hi):
    """Analytic contacts of a sphere with the surface of an axis-aligned box."""
    inside = np.all((p > lo) & (p < hi))
    if inside:
        d = np.concatenate([p - lo, hi - p])
        return sorted(r - d[d < r])
    dist = np.linalg.norm(p - np.clip(p, lo, hi))
    return [r - dist] if dist < r else []


def test_box_mesh_contacts_equal_analytic_over_random_configurations():
    rng = np.random.default_rng(11)
    lo, hi = np.array([-0.05, -0.04, -0.03]), np.array([0.05, 0.04, 0.03])
    box = MeshWall.box(hi - lo)
    n = 400
    checked = multi = 0
    sim, st, hm = _sim_with([box], rng.uniform(-0.07, 0.07, (n, 3)), rng.uniform(0.003, 0.02, n))
    for _trial in range(40):
        st.pos[:] = rng.uniform(-0.07, 0.07, (n, 3))
        # put centres just inside or outside edges and corners, and over the face diagonals
        k = rng.choice(n, n // 4, replace=False)
        st.pos[k] = np.clip(st.pos[k], lo, hi) * rng.choice([0.999, 1.02], (k.size, 3))
        d = rng.choice(n, n // 8, replace=False)
        t = rng.uniform(-1, 1, d.size)
        st.pos[d] = np.column_stack([0.05 * t, 0.04 * t, np.full(d.size, 0.03 + 0.002)])
        st.vel[:] = 0.0
        prev = st.pos.copy()  # contacts are computed before the step moves particles
        sim.step()
        p_idx, _, ov, _ = hm.wall_contacts()
        for p in range(n):
            want = _box_overlaps(prev[p], st.radius[p], lo, hi)
            got = sorted(ov[p_idx == p])
            assert len(got) == len(want), (p, prev[p], got, want)
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
            checked += len(want)
            multi += len(want) > 1
    assert checked > 2000 and multi > 50


def test_planes_equal_analytic():
    rng = np.random.default_rng(2)
    normals = rng.normal(size=(4, 3))
    points = rng.uniform(-0.01, 0.01, (4, 3))
    walls = [PlaneWall(p, nrm) for p, nrm in zip(points, normals)]
    n = 500
    pos = rng.uniform(-0.05, 0.05, (n, 3))
    r = rng.uniform(0.002, 0.02, n)
    sim, st, hm = _sim_with(walls, pos.copy(), r)
    sim.step()
    p_idx, w_idx, ov, _ = hm.wall_contacts()
    got = {(int(a), int(b)): o for a, b, o in zip(p_idx, w_idx, ov)}
    want = {}
    for w, (pt, nrm) in enumerate(zip(points, normals)):
        d = (pos - pt) @ (nrm / np.linalg.norm(nrm))
        for p in np.flatnonzero(d < r):
            want[(int(p), w)] = r[p] - d[p]
    assert got.keys() == want.keys() and len(want) > 100
    np.testing.assert_allclose([got[k] for k in want], list(want.values()), rtol=1e-12)


def test_cylinder_mould_facet_contact():
    R_c, n_sec = 0.05, 64
    mould = MeshWall.cylinder(R_c, 0.2, sections=n_sec, capped=False)
    r = 0.01
    apothem = R_c * math.cos(math.pi / n_sec)
    # centre opposite the middle of a facet (trimesh starts facets at angle 0)
    ang = math.pi / n_sec
    rho = apothem - 0.8 * r
    pos = np.array([[rho * math.cos(ang), rho * math.sin(ang), 0.0]])
    sim, st, hm = _sim_with([mould], pos, r)
    sim.step()
    _, _, ov, f = hm.wall_contacts()
    assert len(ov) == 1
    assert ov[0] == pytest.approx(r - (apothem - rho), rel=1e-9)
    radial = np.array([math.cos(ang), math.sin(ang), 0.0])
    assert np.dot(f[0], radial) < 0  # pushed back toward the axis


def test_squeezed_sphere_wall_forces_balance_and_follow_hertz():
    """A sphere between a fixed plane and a descending mesh plate: both walls feel
    equal and opposite forces; the force follows Hertz with two contacts in series."""
    r = 0.01
    plate = MeshWall.box((0.05, 0.05, 0.01), center=(0.0, 0.0, 2 * r + 0.005),
                         velocity=(0, 0, -0.01), record=True, name="top")
    floor = PlaneWall((0, 0, 0), (0, 0, 1), name="bottom")
    st = dem.ParticleState(np.array([[0.0, 0, r]]), radius=r, density=2500.0)
    st.fix(0, "x y rx ry rz")
    hm = HertzMindlin(E=E, nu=NU, restitution=0.9, friction=0.3, walls=[floor, plate])
    sim = dem.Simulation(st, dt=2e-6, damping=0.3)
    sim.add_contact_law(hm)
    sim.run(until=0.05)  # the plate moved 0.5 mm (a 0.5 mm squeeze)
    assert plate.offset[2] == pytest.approx(-0.01 * sim.time, rel=1e-9)
    assert sim.time == pytest.approx(0.05, rel=1e-9)
    assert plate.force[2] > 0 and floor.force[2] < 0
    assert plate.force[2] == pytest.approx(-floor.force[2], rel=1e-3)
    squeeze = 2 * r - (plate.vertices[:, 2].min() - 0.0)
    e_star = E / (2 * (1 - NU**2))
    f_th = 4 / 3 * e_star * math.sqrt(r) * (squeeze / 2) ** 1.5
    assert plate.force[2] == pytest.approx(f_th, rel=1e-2)
    assert plate.max_overlap == pytest.approx(squeeze / 2, rel=1e-2)
    h = plate.history_array()
    assert h.shape[0] == sim.step_count and h[-1, 7] == pytest.approx(plate.force[2])


def test_wall_torque_about_reference_point():
    r = 0.01
    plate = PlaneWall((0.0, 0, 0), (0, 0, 1))
    pos = np.array([[0.03, 0.0, r - 1e-4]])
    sim, st, hm = _sim_with([plate], pos, r)
    sim.step()
    f = plate.force
    assert f[2] < 0
    # contact point (0.03, 0, 0) relative to the plane point (0, 0, 0)
    np.testing.assert_allclose(plate.torque, np.cross([0.03, 0, 0], f), rtol=1e-12)


def test_velocity_function_moves_wall():
    w = PlaneWall((0, 0, 0), (0, 0, 1), velocity_function=lambda t: (0.0, 0.0, 2.0 * t))
    st = dem.ParticleState(np.array([[0.0, 0, 1.0]]), radius=0.01, density=1000.0)
    sim = dem.Simulation(st, dt=1e-3, allow_unstable_dt=True)
    sim.add_contact_law(HertzMindlin(E=1e6, nu=0.3, walls=[w]))
    sim.run(100)
    t = sim.time
    assert w.offset[2] == pytest.approx(t * t, rel=2e-2)  # integral of 2 t


def test_mesh_topology_of_a_box():
    m = trimesh.creation.box((1, 1, 1))
    fe, eptr, etris, vptr, vtris = mesh_topology(np.asarray(m.faces), len(m.vertices))
    assert fe.max() + 1 == 18  # 12 box edges + 6 face diagonals
    assert np.all(np.diff(eptr) == 2)  # closed manifold: two triangles per edge
    assert vptr[-1] == 36


def test_wall_input_errors():
    with pytest.raises(dem.InputError, match="plane normal"):
        PlaneWall((0, 0, 0), (0, 0, 0))
    with pytest.raises(dem.InputError, match="degenerate"):
        MeshWall((np.zeros((3, 3)), np.array([[0, 1, 2]])))
    with pytest.raises(dem.InputError, match="wall material"):
        PlaneWall((0, 0, 0), (0, 0, 1), material=-1)
    with pytest.raises(dem.InputError, match="wall must be"):
        HertzMindlin(E=1e6, nu=0.3).add_wall("floor")
    st = dem.ParticleState(np.zeros((1, 3)), radius=0.01, density=1000.0)
    sim = dem.Simulation(st, dt=1e-6)
    sim.add_contact_law(HertzMindlin(E=1e6, nu=0.3,
                                     walls=[PlaneWall((0, 0, 0), (0, 0, 1), material=2)]))
    with pytest.raises(dem.InputError, match="material of wall"):
        sim.run(1)


def test_box_is_trimesh_box_to_the_bit_without_importing_it():
    for ext, centre in (((0.0625, 0.0625, 0.00625), (0.0, 0.0, -0.003125)),
                        ((0.1, 0.07, 0.013), (0.012, -0.3, 1.7)),
                        ((2.0, 3.0, 4.0), (0.0, 0.0, 0.0))):
        ours = MeshWall.box(ext, center=centre)
        ref = trimesh.creation.box(extents=ext)
        ref.apply_translation(np.asarray(centre, float))
        assert np.array_equal(ours.vertices0, ref.vertices)
        assert np.array_equal(ours.faces, ref.faces)
        # every face wound outwards: its normal points away from the centre
        a, b, c = (ours.vertices0[ours.faces[:, k]] for k in range(3))
        normal = np.cross(b - a, c - a)
        assert np.all(np.einsum("ij,ij->i", normal, a + b + c - 3 * np.asarray(centre)) > 0)
    with pytest.raises(dem.InputError, match="box extents"):
        MeshWall.box((0.1, 0.0, 0.1))
    with pytest.raises(dem.InputError, match="box extents"):
        MeshWall.box((0.1, 0.1))
    with pytest.raises(dem.InputError, match="box center"):
        MeshWall.box((0.1, 0.1, 0.1), center=(0.0, np.nan, 0.0))


def test_engine_wall_geometry_follows_the_moving_walls():
    """The engine's compiled copy of the walls (points, vertices, reference points,
    primitive velocities, the distance moved since the lists were built) is the walls'
    own geometry after they moved, with a velocity function among them."""
    floor = PlaneWall((0, 0, -0.01), (0, 0, 1), velocity=(0.0, 0.0, 0.3))
    box = MeshWall.box((0.1, 0.1, 0.01), center=(0, 0, 0.03),
                       velocity_function=lambda t: (0.1, 0.0, -40.0 * t))
    pos = np.array([[0.0, 0, 0], [0.005, 0.001, 0.012]])
    st = dem.ParticleState(pos, radius=0.005, density=2500.0)
    sim = dem.Simulation(st, dt=1e-5)
    law = HertzMindlin(E=1e7, nu=0.3, restitution=0.5, friction=0.5, walls=[floor, box])
    sim.add_contact_law(law)
    sim.run(40)
    eng = law.engine()
    moved = eng._sync_walls(sim.time)
    np.testing.assert_array_equal(eng.plane_pt[0], floor.point)
    np.testing.assert_array_equal(eng.verts, box.vertices)
    np.testing.assert_array_equal(eng.wall_ref, [floor.reference_point, box.reference_point])
    offsets = np.array([floor.offset, box.offset])
    assert moved == np.max(np.linalg.norm(offsets - eng._offset_at_build, axis=1)) > 0
    np.testing.assert_array_equal(eng.prim_vel[0], floor.velocity_at(sim.time))
    np.testing.assert_array_equal(eng.prim_vel[1:], np.tile(box.velocity_at(sim.time), (12, 1)))
    assert box.offset[2] < 0 < floor.offset[2]


def test_wall_geometry_is_a_frozen_copy_of_the_input(tmp_path):
    """A wall copies what it is given and its reference geometry cannot be edited in
    place (the contact stage holds its own copy, so an edit would be silently ignored);
    a snapshot restored into a live simulation keeps it so."""
    from dem.io.snapshot import load_snapshot, save_snapshot

    point, normal, vel = np.zeros(3), np.array([0.0, 0.0, 2.0]), np.array([0.0, 0.0, -0.1])
    verts = np.array([[0, 0, 0.1], [1, 0, 0.1], [0, 1, 0.1]], float)
    faces = np.array([[0, 1, 2]])
    plane = PlaneWall(point, normal, velocity=vel)
    mesh = MeshWall((verts, faces))
    point[2], normal[2], vel[2], verts[0, 0], faces[0, 0] = 9.0, 9.0, 9.0, 9.0, 1
    assert plane.point0.tolist() == [0, 0, 0] and plane.normal.tolist() == [0, 0, 1]
    assert plane.velocity0.tolist() == [0, 0, -0.1]
    assert mesh.vertices0[0, 0] == 0.0 and mesh.faces[0, 0] == 0
    for a in (plane.point0, plane.normal, plane.velocity0, mesh.vertices0, mesh.faces,
              mesh.centroid0):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1
    with pytest.raises(dem.InputError, match="plane point"):
        PlaneWall((np.nan, 0, 0), (0, 0, 1))
    with pytest.raises(dem.InputError, match="mesh vertices must be finite; vertex 1"):
        MeshWall((np.array([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0]]), faces))
    sim, _, _ = _sim_with([plane, mesh], np.array([[0.3, 0.3, 0.05]]), 0.06)
    sim.run(3)
    save_snapshot(sim, tmp_path / "s.npz")
    sim.run(2)
    load_snapshot(sim, tmp_path / "s.npz")
    assert sim.step_count == 3
    assert not plane.point0.flags.writeable and not mesh.vertices0.flags.writeable
    assert mesh.vertices0[0, 0] == 0.0 and plane.velocity0[2] == -0.1
