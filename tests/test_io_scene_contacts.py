"""Scene files with contacts, walls and plates: [contacts], [[walls]], wall series, a saved
specimen bonded by eta; the shipped sphere_drop and plate_crush scenes."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from dem.errors import InputError
from dem.io import read_csv
from dem.io.runner import run_scene
from dem.io.scene import load_scene, tomllib

SCENES = Path(__file__).resolve().parents[1] / "examples" / "scenes"
R, RHO, G = 0.01, 2500.0, 9.81
WEIGHT = RHO * 4.0 / 3.0 * math.pi * R**3 * G  # N

RESTING = """
[simulation]
gravity = [0, 0, -9.81]
[particles]
radius = 0.01
density = 2500
[particles.points]
positions = [[0.0, 0.0, 0.0099]]
[contacts]
E = 1e7
nu = 0.3
restitution = 0.3
friction = 0.5
[[walls]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
[[series]]
name = "Fz"
quantity = "wall_force"
wall = "floor"
component = "z"
[[series]]
name = "F"
quantity = "wall_force"
wall = "floor"
[[series]]
name = "n"
quantity = "wall_contacts"
wall = "floor"
[run]
until = 0.3
[[recorders]]
type = "csv"
every = 50
[output]
progress = false
plots = false
final_snapshot = false
"""


def _doc() -> dict:
    return tomllib.loads(RESTING)


def _bad(edit, doc=None) -> str:
    doc = _doc() if doc is None else doc
    edit(doc)
    with pytest.raises(InputError) as err:
        load_scene(doc)
    return str(err.value)


def _entities(path) -> set[str]:
    return {ch.entity_path for ch in RrdReader(path).stream()}


# --------------------------------------------------------------------------- physics
def _floor(kind: str, tmp_path: Path) -> dict:
    if kind == "plane":
        return {"name": "floor", "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}
    if kind == "box":
        return {"name": "floor", "type": "box", "extents": [0.1, 0.1, 0.02],
                "center": [0.003, -0.002, -0.01]}
    import trimesh

    mesh = trimesh.creation.box(extents=(0.1, 0.1, 0.02))
    mesh.apply_translation((0.003, -0.002, -0.01))
    mesh.export(tmp_path / "floor.stl")
    return {"name": "floor", "type": "mesh", "file": "floor.stl"}


@pytest.mark.parametrize("kind", ["plane", "box", "mesh"])
def test_sphere_resting_on_a_wall_weighs_on_it(tmp_path, kind):
    """At rest the floor carries the sphere's weight: F_z on the wall = -m g (CSV)."""
    doc = _doc()
    doc["walls"] = [_floor(kind, tmp_path)]
    run_scene(load_scene(doc, base=tmp_path), tmp_path)
    rows = read_csv(tmp_path / "series.csv")
    assert rows["time"][-1] > 0.25
    assert rows["n"][-1] == 1
    assert -rows["Fz"][-1] == pytest.approx(WEIGHT, rel=1e-9)
    assert rows["F"][-1] == pytest.approx(WEIGHT, rel=1e-9)
    assert rows["Fz"][0] == 0.0  # the first row is written before the first step


def test_moving_wall_position_and_displacement_series(tmp_path):
    doc = _doc()
    doc.pop("simulation")
    doc["simulation"] = {"dt": 1e-5}
    doc["particles"]["points"]["positions"] = [[0.0, 0.0, 0.5]]  # far from the plate
    doc["walls"][0]["velocity"] = [0.0, 0.02, -0.1]
    doc["walls"][0]["point"] = [0.0, 0.0, 0.25]
    doc["series"] = [
        {"name": "dz", "quantity": "wall_displacement", "wall": "floor", "component": "z"},
        {"name": "y", "quantity": "wall_position", "wall": "floor", "component": "y",
         "scale": 1000},
        {"name": "d", "quantity": "wall_displacement", "wall": "floor"}]
    doc["run"] = {"steps": 400}
    run_scene(load_scene(doc), tmp_path)
    rows = read_csv(tmp_path / "series.csv")
    t = rows["step"] * 1e-5
    np.testing.assert_allclose(rows["dz"], -0.1 * t, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(rows["y"], 1000 * 0.02 * t, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(rows["d"], math.hypot(0.1, 0.02) * t, rtol=1e-12, atol=1e-15)
    assert rows["step"][-1] == 400


# --------------------------------------------------------------------------- shipped scenes
def test_sphere_drop_scene_comes_to_rest_on_the_floor(tmp_path):
    doc = tomllib.loads((SCENES / "sphere_drop.toml").read_text())
    doc["output"] = {"progress": False}
    scene = load_scene(doc, base=SCENES)
    assert set(scene.walls) == {"floor", "tube"}
    run_scene(scene, tmp_path)
    rows = read_csv(tmp_path / "series.csv")
    n = 13
    weight = n * 2500 * 4 / 3 * math.pi * 0.005**3 * G
    assert rows["floor_contacts"][-1] == n  # one layer on the floor
    # at rest the floor and the tube (by friction, where a sphere leans on it) carry the
    # weight; which sphere leans, or spins about the vertical (no twisting resistance),
    # depends on the last bits of the fall, so the balance is averaged over 20 samples
    carried = rows["floor_force_N"][-20:] + rows["tube_force_N"][-20:]
    assert np.mean(carried) == pytest.approx(weight, rel=1e-5)
    assert np.all(rows["floor_force_N"][-20:] > 0.99 * weight)
    assert rows["height_mm"][-1] == pytest.approx(5.0, abs=0.01)  # centres at r
    assert rows["floor_force_N"][0] == 0.0 and rows["height_mm"][0] > 50.0
    ents = _entities(tmp_path / "recording.rrd")
    assert "/world/walls/tube" in ents, "the mesh wall is drawn"
    assert {"/world/particles", "/series/floor_force_N"} <= ents
    assert (tmp_path / "series.png").stat().st_size > 10_000


def test_plate_crush_scene_loads_the_block_equally_from_both_plates(tmp_path):
    doc = tomllib.loads((SCENES / "plate_crush.toml").read_text())
    doc["run"] = {"steps": 1500}
    doc["output"] = {"progress": False}
    scene = load_scene(doc, base=SCENES)
    assert set(scene.walls) == {"top", "bottom"}
    res = run_scene(scene, tmp_path)
    rows = read_csv(tmp_path / "series.csv")
    dt = scene.sim.dt
    np.testing.assert_allclose(rows["top_travel_mm"], 1000 * 0.15 * rows["step"] * dt,
                               rtol=1e-12)
    np.testing.assert_allclose(rows["top_z_m"], 0.034 - 0.15 * rows["step"] * dt, rtol=1e-12)
    peak = int(np.argmax(rows["top_force_N"]))
    assert rows["top_force_N"][peak] > 1000.0
    # quasi-static up to the peak: the two plates carry the same load (0.5 % on average
    # over the loading branch; a few per cent of elastic-wave ripple row by row, where no
    # bond broke since the row before: a burst of breaks sends a stress wave, up to 7 %)
    up = slice(4, peak + 1)
    top, bottom = rows["top_force_N"][up], rows["bottom_force_N"][up]
    assert np.mean(bottom) == pytest.approx(np.mean(top), rel=5e-3)
    broken = rows["broken_tension"] + rows["broken_compression"] + rows["broken_shear"]
    calm = (np.diff(broken) == 0)[up.start - 1:peak]
    calm[:6] = False  # the first rows: the load is still spreading through the block
    assert calm.sum() > 0.4 * calm.size
    np.testing.assert_allclose(bottom[calm], top[calm], rtol=0.05)
    assert rows["broken_tension"][-1] > 0 and res.headline["broken_tension"] > 0
    assert "/world/walls/top" in _entities(tmp_path / "recording.rrd")


# --------------------------------------------------------------------------- a saved specimen
def test_packing_from_a_saved_specimen_bonded_by_eta(tmp_path):
    from dem.bonding import bond_pairs
    from dem.packing import BoxMould, CollectiveRearrangement, save

    packing = CollectiveRearrangement(r_min=0.002, r_max=0.003).pack(
        BoxMould((0, 0, 0), (0.02, 0.02, 0.02)), seed=3)
    save(packing, tmp_path / "block.npz")
    doc = _doc()
    doc.pop("simulation")
    doc["particles"] = {"density": 2700, "packing": {"specimen": "block.npz"}}
    doc["bonds"] = [{"eta": 1.2, "E": 35e9, "nu": 0.2}]
    doc["series"] = []
    doc["walls"][0]["point"] = [0, 0, -0.01]
    scene = load_scene(doc, base=tmp_path)
    st = scene.sim.state
    assert st.pos.tobytes() == packing.positions.tobytes()
    assert st.radius.tobytes() == packing.radii.tobytes()
    i, j = bond_pairs(packing.positions, packing.radii, 1.2)
    law = scene.sim.bond_laws[0]
    assert law.n_bonds == i.size > st.n
    np.testing.assert_array_equal(law.i, i)
    np.testing.assert_array_equal(law.j, j)
    doc["particles"]["packing"]["r_min"] = 0.001
    assert "with specimen (a saved packing) takes no packer parameters; remove ['r_min']" \
        in _bad(lambda d: None, copy.deepcopy(doc))
    doc["particles"]["packing"] = {"specimen": "nothere.npz"}
    assert "particles.packing.specimen:" in _bad(lambda d: None, doc)


# --------------------------------------------------------------------------- messages
def test_unknown_keys_in_contacts_and_walls_are_named():
    msg = _bad(lambda d: d["contacts"].update(fricton=0.3))
    assert "unknown parameter 'fricton' in [contacts]; did you mean 'friction'?" in msg
    msg = _bad(lambda d: d["walls"][0].update(normall=[0, 0, 1]))
    assert "unknown parameter 'normall' in [walls #1]; did you mean 'normal'?" in msg
    msg = _bad(lambda d: d["walls"][0].update(velocty=[0, 0, 1]))
    assert "did you mean 'velocity'?" in msg
    msg = _bad(lambda d: d["walls"][0].update(extents=[1, 1, 1]))  # a box key on a plane
    assert "unknown parameter 'extents' in [walls #1 (plane)]" in msg
    msg = _bad(lambda d: d["walls"][0].update(type="plain"))
    assert "walls #1.type = 'plain' is not one of" in msg and "did you mean 'plane'?" in msg
    msg = _bad(lambda d: d["contacts"].update(detector="cel"))
    assert "contacts.detector = 'cel' is not one of ('cell', 'kdtree'); did you mean 'cell'?" \
        in msg
    msg = _bad(lambda d: d.update(wall=[]))
    assert "unknown parameter 'wall' at the top level; did you mean 'walls'?" in msg

    def mats(d):
        d["contacts"] = {"materials": [{"name": "glass", "E": 1e7, "nu": 0.3, "densty": 1}]}
    assert "unknown parameter 'densty' in [contacts.materials #1]; did you mean 'density'?" \
        in _bad(mats)
    msg = _bad(lambda d: d["series"][0].update(wal="floor"))
    assert "unknown parameter 'wal' in [series #1]; did you mean 'wall'?" in msg


@pytest.mark.parametrize("table, key, value, expected", [
    ("contacts", "E", 0.0, "contacts.E = 0 is outside the allowed range (0, inf)"),
    ("contacts", "E", -1e9, "contacts.E = -1e+09 is outside the allowed range (0, inf)"),
    ("contacts", "nu", 0.5, "contacts.nu = 0.5 is outside the allowed range (-1, 0.5)"),
    ("contacts", "nu", -1.0, "contacts.nu = -1 is outside the allowed range (-1, 0.5)"),
    ("contacts", "restitution", 0.0,
     "contacts.restitution = 0 is outside the allowed range (0, 1]"),
    ("contacts", "restitution", 1.5,
     "contacts.restitution = 1.5 is outside the allowed range (0, 1]"),
    ("contacts", "friction", -0.1,
     "contacts.friction = -0.1 is outside the allowed range [0, inf)"),
    ("contacts", "rolling_friction", -0.01,
     "contacts.rolling_friction = -0.01 is outside the allowed range [0, inf)"),
    ("contacts", "skin", 0.0, "contacts.skin = 0 is outside the allowed range (0, inf)"),
    ("contacts", "rolling_model", "spring",
     "contacts.rolling_model = 'spring' is not one of ('constant', 'epsd')"),
    ("contacts", "law", "hertz",
     "contacts.law = 'hertz' is not a registered contact (hertz_mindlin"),
    ("walls", "normal", [0, 0, 0],
     "walls #1.normal = [0.0, 0.0, 0.0] must be a non-zero vector"),
    ("walls", "velocity", [0, 0], "walls #1 (plane).velocity = [0, 0] must be a list of 3"),
    ("walls", "material", 1,
     "walls #1.material = 1 is outside the allowed range [0, 0] of the [contacts] materials"),
    ("walls", "material", -1, "walls #1.material = -1 is outside the allowed range [0, 0]"),
    ("walls", "name", "the floor", "walls #1.name = 'the floor' must be a word"),
])
def test_bad_contact_and_wall_values_name_parameter_value_and_range(table, key, value,
                                                                    expected):
    def edit(d):
        (d[table][0] if table == "walls" else d[table])[key] = value
    msg = _bad(edit)
    assert expected in msg, msg


@pytest.mark.parametrize("wall, expected", [
    ({"type": "box", "extents": [0.1, -0.1, 0.1]},
     "walls #1.extents = [0.1, -0.1, 0.1]: -0.1 is outside the allowed range (0, inf)"),
    ({"type": "cylinder", "radius": 0.0, "height": 0.1},
     "walls #1 (cylinder).radius = 0 is outside the allowed range (0, inf)"),
    ({"type": "cylinder", "radius": 0.1, "height": 0.1, "sections": 2},
     "walls #1 (cylinder).sections = 2 is outside the allowed range [3, inf)"),
    ({"type": "mesh", "file": "missing.stl"}, "walls #1.file: "),
    ({"type": "mesh", "file": "x.stl", "scale": 0},
     "walls #1 (mesh).scale = 0 is outside the allowed range (0, inf)"),
    ({"type": "box"}, "walls #1 (box).extents is required"),
    ({"type": "plane", "normal": [0, 0, 1]}, "walls #1 (plane).point is required"),
    ({"point": [0, 0, 0]}, "walls #1.type is required; one of ('plane', 'box', 'cylinder', "
                           "'mesh')"),
])
def test_bad_wall_geometry(tmp_path, wall, expected):
    (tmp_path / "x.stl").write_text("solid x\nendsolid x\n")
    doc = _doc()
    doc["walls"] = [{"name": "floor", **wall}]
    with pytest.raises(InputError) as err:
        load_scene(doc, base=tmp_path)
    assert expected in str(err.value), str(err.value)


def test_materials_by_name_and_their_checks():
    def mats(d, extra=None):
        d["contacts"] = {"restitution": 0.4, "materials": [
            {"name": "glass", "E": 5e7, "nu": 0.25}, {"name": "steel", "E": 2e11, "nu": 0.3}],
            "interactions": [{"between": ["glass", "steel"], "friction": 0.2}]}
        d["particles"]["material"] = "glass"
        d["walls"][0]["material"] = "steel"
        if extra:
            extra(d)
        return d
    scene = load_scene(mats(_doc()))
    law = scene.sim.contact_laws[0]
    assert law.n_materials == 2 and scene.walls["floor"].material == 1
    it = law.materials.interaction(0, 1)
    assert (it.restitution, it.friction) == (0.4, 0.2)
    assert law.materials.interaction(0, 0).friction == 0.5  # the Interaction default
    assert "walls #1.material = 'stel' is not one of the [[contacts.materials]] ('glass', " \
        "'steel'); did you mean 'steel'?" in _bad(
            lambda d: mats(d, lambda d: d["walls"][0].update(material="stel")))
    assert "particles.material = 2 (particle 0) is outside the allowed range [0, 1] of the " \
        "[contacts] materials" in _bad(
            lambda d: mats(d, lambda d: d["particles"].update(material=2)))
    assert "contacts.materials #2.nu = 0.6 is outside the allowed range (-1, 0.5)" in _bad(
        lambda d: mats(d, lambda d: d["contacts"]["materials"][1].update(nu=0.6)))
    assert "contacts.interactions #1.restitution = 0 is outside the allowed range (0, 1]" in \
        _bad(lambda d: mats(d, lambda d: d["contacts"]["interactions"][0].update(
            restitution=0.0)))
    assert "[contacts] gives E and [[contacts.materials]]" in _bad(
        lambda d: mats(d, lambda d: d["contacts"].update(E=1e9)))
    assert "contacts.materials #2.name = 'glass' is used twice" in _bad(
        lambda d: mats(d, lambda d: d["contacts"]["materials"][1].update(name="glass")))


def test_walls_and_wall_series_need_their_context():
    assert "[[walls]] need a [contacts] table" in _bad(lambda d: d.pop("contacts"))
    msg = _bad(lambda d: d["series"][0].update(wall="flor"))
    assert "series #1.wall = 'flor' is not one of ('floor',); did you mean 'floor'?" in msg
    msg = _bad(lambda d: d.pop("walls"))
    assert "series #1: quantity 'wall_force' needs a wall, and the scene has no [[walls]]" \
        in msg
    msg = _bad(lambda d: d["series"][0].update(nodes="all"))
    assert "quantity 'wall_force' is a wall's" in msg
    msg = _bad(lambda d: d["series"].append({"name": "x", "quantity": "position",
                                             "nodes": "all", "wall": "floor"}))
    assert "series #4: wall = ... goes with a wall quantity" in msg
    msg = _bad(lambda d: d["walls"].append(dict(d["walls"][0])))
    assert "walls #2.name = 'floor' is used twice" in msg
