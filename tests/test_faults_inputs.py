"""Bad input gets one clear line before any step: on the command line (exit code 2, no
traceback) and in the API; and the guards a new user needs are on by default."""

from __future__ import annotations

import os
import subprocess

import numpy as np
import pytest

import dem
from dem.cli import main as dem_main
from dem.contacts.hertz_mindlin import HertzMindlin

pytestmark = pytest.mark.faults

SCENE = """
title = "two beads"
[simulation]
dt = 1e-4
[particles]
radius = 0.01
density = 1000
{particles}
[run]
steps = 10
[output]
progress = false
plots = false
"""
POINTS = "[particles.points]\npositions = [[0, 0, 0], [0.02, 0, 0]]"


def cli(capsys, *argv: str) -> tuple[int, str]:
    """Run ``dem ARGV`` in this process; a traceback would raise here."""
    code = dem_main(list(argv))
    err = capsys.readouterr().err.strip()
    return code, err


def scene_file(tmp_path, particles: str = POINTS, extra: str = "") -> str:
    path = tmp_path / "scene.toml"
    path.write_text(SCENE.format(particles=particles) + extra)
    return str(path)


def one_line(code: int, err: str, *words: str) -> None:
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err


def test_run_on_a_folder(tmp_path, capsys):
    one_line(*cli(capsys, "run", str(tmp_path)), "is a folder")


def test_scene_of_random_bytes(tmp_path, capsys):
    path = tmp_path / "noise.toml"
    path.write_bytes(np.random.default_rng(1).bytes(300))
    one_line(*cli(capsys, "run", str(path)), str(path.name))


@pytest.mark.parametrize("target", ["file", "/dev/full"])
def test_out_that_is_not_a_folder(tmp_path, capsys, target):
    out = tmp_path / "taken.txt" if target == "file" else target
    if target == "file":
        out.write_text("mine")
    elif not os.path.exists(target):
        pytest.skip("/dev/full is not available")
    one_line(*cli(capsys, "run", scene_file(tmp_path), "--out", str(out)),
             "--out", "is not a folder")
    if target == "file":
        assert out.read_text() == "mine"


def test_out_on_a_read_only_file_system(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(ro)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("mounting a read-only tmpfs is not permitted here (needs root)")
    try:
        one_line(*cli(capsys, "run", scene_file(tmp_path), "--out", str(ro / "run")),
                 "--out", "cannot be written", "Errno 30")
    finally:
        subprocess.run(["umount", str(ro)], check=True)


def test_non_numeric_particle_csv(tmp_path, capsys):
    (tmp_path / "p.csv").write_text("x,y,z,radius\n0,0,0,0.01\n0.02,zero,0,0.01\n")
    code, err = cli(capsys, "run", scene_file(tmp_path, '[particles.file]\npath = "p.csv"'))
    one_line(code, err, "p.csv", "zero")


def test_non_numeric_pairs_file(tmp_path, capsys):
    (tmp_path / "pairs.csv").write_text("i,j\n0,1\n1,one\n")
    bonds = '\n[[bonds]]\npairs_file = "pairs.csv"\nE = 1e9\nnu = 0.3\n'
    one_line(*cli(capsys, "run", scene_file(tmp_path, extra=bonds)), "pairs.csv", "one")


def test_random_bytes_as_a_mesh(tmp_path, capsys):
    (tmp_path / "wall.stl").write_bytes(np.random.default_rng(2).bytes(2000))
    walls = ('\n[contacts]\nE = 1e7\nnu = 0.3\n[[walls]]\nname = "w"\ntype = "mesh"\n'
             'file = "wall.stl"\n')
    one_line(*cli(capsys, "run", scene_file(tmp_path, extra=walls)), "wall.stl")


@pytest.mark.parametrize(("argv", "words"), [
    (["--seeds", "0"], ["--seeds = 0", "[1, 100]"]),
    (["--threads", "0"], ["--threads = 0"]),
    (["--max-strain", "-1"], ["--max-strain"]),
    (["--post-peak", "1.5"], ["--post-peak"]),
])
def test_compress_arguments(tmp_path, capsys, argv, words):
    one_line(*cli(capsys, "compress", "--out", str(tmp_path / "c"), *argv), *words)


def test_compress_out_is_a_file(tmp_path, capsys):
    (tmp_path / "f").write_text("")
    one_line(*cli(capsys, "compress", "--out", str(tmp_path / "f")), "--out")


def beads(**kw) -> dem.Simulation:
    st = dem.ParticleState(np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]]), radius=0.01,
                           density=1000)
    sim = dem.Simulation(st, dt=1e-5, **kw)
    sim.add_contact_law(HertzMindlin(E=1e7, nu=0.3))
    return sim


@pytest.mark.parametrize(("kw", "match"), [
    ({"steps": -5}, r"steps = -5 is outside the allowed range \[0"),
    ({"steps": 2.5}, "whole number"),
    ({"until": -1.0}, "before the simulation's time"),
    ({"until": float("nan")}, "until"),
])
def test_run_arguments(kw, match):
    sim = beads()
    with pytest.raises(dem.InputError, match=match):
        sim.run(**kw)
    assert sim.step_count == 0


def test_until_before_now():
    sim = beads()
    sim.run(10)
    with pytest.raises(dem.InputError, match="before the simulation's time"):
        sim.run(until=0.5 * sim.time)
    sim.run(until=sim.time)  # now: nothing to do
    assert sim.step_count == 10


@pytest.mark.parametrize(("field", "value", "match"), [
    ("pos", np.nan, "positions"), ("pos", np.inf, "positions"), ("radius", np.nan, "radius"),
    ("density", np.inf, "density"), ("vel", np.nan, "vel"), ("omega", np.inf, "omega"),
])
def test_non_finite_particle_data(field, value, match):
    args = {"pos": np.zeros((3, 3)), "radius": np.full(3, 0.01), "density": np.full(3, 1e3),
            "vel": np.zeros((3, 3)), "omega": np.zeros((3, 3))}
    args["pos"][:, 0] = [0.0, 0.1, 0.2]
    args[field] = args[field].copy()
    args[field].flat[1] = value
    with pytest.raises(dem.InputError, match=match):
        dem.ParticleState(**args)


def test_particle_state_copies_its_inputs():
    pos = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]])
    rad = np.array([0.01, 0.02])
    vel = np.zeros((2, 3))
    st = dem.ParticleState(pos, radius=rad, density=1000.0, vel=vel)
    pos[0, 0] = 5.0
    rad[0] = 1.0
    vel[1, 1] = 3.0
    assert st.pos[0, 0] == 0.0 and st.radius[0] == 0.01 and st.vel[1, 1] == 0.0
    st.pos[1, 0] = 9.0
    assert pos[1, 0] == 0.1


def test_time_adds_up_when_dt_changes():
    sim = beads()
    sim.run(10)
    t1 = sim.time
    sim.dt = 2e-5
    sim.run(10)
    assert sim.time == t1 + 10 * 2e-5  # before: step_count * dt = 4e-4, not 3e-4
    assert sim.time == pytest.approx(3e-4, rel=1e-12)
    sim.run(until=5e-4)
    assert sim.step_count == 20 + 10


def test_coincident_particles_are_named_and_the_guard_stops_them():
    st = dem.ParticleState(np.array([[0.0, 0.0, 0.0], [0.0005, 0.0, 0.0], [0.05, 0.0, 0.0]]),
                           radius=0.01, density=1000)
    sim = dem.Simulation(st)  # the time step a new user gets: estimated
    sim.add_contact_law(HertzMindlin(E=1e7, nu=0.3))
    with pytest.warns(UserWarning, match=r"overlap by more than half .* 0-1 \(195 %\)"):
        with pytest.raises(dem.InstabilityError, match=r"particles \[0, 1\] moved up to"):
            sim.run(2000)  # before: ran on, the pair flung apart with 71 J from nothing
    assert sim.step_count == 1


def test_guard_off_is_documented_and_works():
    st = dem.ParticleState(np.array([[0.0, 0.0, 0.0], [0.0005, 0.0, 0.0]]), radius=0.01,
                           density=1000)
    sim = dem.Simulation(st, stability_guard=None)
    sim.add_contact_law(HertzMindlin(E=1e7, nu=0.3))
    with pytest.warns(UserWarning, match="0-1"):
        sim.run(200)
    assert sim.step_count == 200 and sim.kinetic_energy() > 10.0  # the energy from nothing
    with pytest.raises(dem.InputError, match="stability_guard"):
        dem.Simulation(st, stability_guard=-1.0)


@pytest.mark.parametrize("how", ["random", "truncated"])
def test_damaged_specimen_file(tmp_path, capsys, how):
    from dem.packing import CollectiveRearrangement, CylinderMould

    spec = tmp_path / "spec.npz"
    CollectiveRearrangement(r_min=2e-3, r_max=3e-3).pack(CylinderMould(0.02, 0.02),
                                                         seed=1).save(spec)
    data = spec.read_bytes()
    spec.write_bytes(np.random.default_rng(3).bytes(len(data)) if how == "random"
                     else data[: len(data) // 3])
    particles = '[particles.packing]\nspecimen = "spec.npz"'
    one_line(*cli(capsys, "run", scene_file(tmp_path, particles)), "spec.npz")
