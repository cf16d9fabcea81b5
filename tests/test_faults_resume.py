"""Resume anything: a simulation with contacts, walls, loads with time functions and a
monitor continues bit-identically from a snapshot, and every example scene from a
checkpoint (interrupted in-process, and once by a real kill -9 of ``dem run``)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest
import tomllib
from _faults import (
    SCENES,
    assert_same_arrays,
    dem_env,
    short_scene,
    sim_arrays,
    snapshot_arrays,
    toml_text,
)

import dem
from dem.contacts.hertz_mindlin import HertzMindlin
from dem.io import load_simulation, load_snapshot, read_csv, save_snapshot
from dem.io.runner import run_scene
from dem.io.scene import load_scene
from dem.materials import Interaction, Material, MaterialTable

pytestmark = pytest.mark.faults


def pulse(t: float) -> float:
    """A load history as a plain module function (a snapshot finds it again by name)."""
    return float(np.sin(2e3 * t) ** 2)


def two_spheres(time_function=pulse) -> dem.Simulation:
    """Two spheres of different materials sliding into each other, one pushed by a load
    with a time function, a plane wall under them (Hertz-Mindlin with friction)."""
    st = dem.ParticleState(np.array([[0.0, 0.0, 0.00998], [0.0199, 0.0, 0.00999]]),
                           radius=0.01, density=2500, material=np.array([0, 1]),
                           vel=np.array([[0.2, 0.05, 0.0], [-0.1, 0.0, 0.0]]))
    sim = dem.Simulation(st, dt=2e-6, gravity=(0.0, 0.0, -9.81))
    table = MaterialTable([Material("glass", 5e7, 0.25), Material("steel", 2e8, 0.3)],
                          default=Interaction(0.5, 0.5, 0.01))
    table.set_interaction(0, 1, restitution=0.3, friction=0.4)
    table.set_interaction(0, 0, friction=0.6)
    floor = dem.walls.PlaneWall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), material=1)
    sim.add_contact_law(HertzMindlin(table, walls=[floor]))
    sim.add_load([1], force=(-0.5, 0.0, 0.0), time_function=time_function)
    return sim


def test_contacts_resume_bit_identically(tmp_path):
    """Before the fix load_simulation raised FrozenInstanceError (dem.materials.Material);
    the material pairs (a dict keyed by tuples) were not saved at all."""
    ref = two_spheres()
    ref.run(200)
    snap = save_snapshot(ref, tmp_path / "mid.npz")
    mid = snapshot_arrays(snap)
    for name in ("hist", "whist"):  # pair and wall contacts carry history into the resume
        assert np.any(mid[f"sim/contact_laws/0/_engine/{name}"] != 0), name
    ref.run(800)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing the run needs is missing
        alone = load_simulation(snap)
        into = two_spheres(time_function=lambda t: 0.0)  # replaced by the saved one
        load_snapshot(into, snap)
    assert alone.contact_laws[0].materials.interaction(0, 1).friction == 0.4
    assert alone.loads[0].time_function is pulse
    alone.run(800)
    into.run(800)
    expect = sim_arrays(ref, tmp_path / "ref.npz")
    assert_same_arrays(expect, sim_arrays(alone, tmp_path / "alone.npz"))
    assert_same_arrays(expect, sim_arrays(into, tmp_path / "into.npz"))


def test_lambda_time_function_is_named_missing(tmp_path):
    sim = two_spheres(time_function=lambda t: 1.0)
    sim.run(10)
    snap = save_snapshot(sim, tmp_path / "s.npz")
    with pytest.warns(UserWarning, match=r"sim/loads/0/time_function \(function\)"):
        load_simulation(snap)


#: scene, steps, checkpoint every, interrupted at (off every schedule)
SCENE_CUTS = [("sphere_drop", 1500, 400, 1013), ("plate_crush", 2400, 600, 1517),
              ("plate_punch", 1500, 400, 1111), ("beam_fracture", 6000, 1500, 4321),
              ("cantilever", 3000, 700, 2222), ("ring", 3000, 700, 1999)]


class Interrupt(Exception):
    """Stands for a kill at a given step (in-process)."""


@pytest.mark.parametrize(("name", "steps", "every", "cut"), SCENE_CUTS,
                         ids=[c[0] for c in SCENE_CUTS])
def test_every_example_scene_resumes_to_the_same_end(tmp_path, name, steps, every, cut):
    doc = short_scene(name, steps, every)
    run_scene(load_scene(doc), tmp_path / "ref")

    scene = load_scene(short_scene(name, steps, every))

    def stop(sim):
        if sim.step_count == cut:
            raise Interrupt

    scene.sim.add_operation(stop)
    with pytest.raises(Interrupt):
        run_scene(scene, tmp_path / "cut")
    assert not (tmp_path / "cut" / "final.npz").exists()
    rows = read_csv(tmp_path / "cut" / "series.csv")["step"]
    assert rows[-1] == cut, "an interrupted run records the last state it reached"

    res = run_scene(load_scene(short_scene(name, steps, every)), tmp_path / "cut", resume=True)
    assert res.resumed_from == cut  # the checkpoint written as it stopped
    assert_same_arrays(snapshot_arrays(tmp_path / "ref" / "final.npz"),
                       snapshot_arrays(tmp_path / "cut" / "final.npz"))
    ref_csv = (tmp_path / "ref" / "series.csv").read_bytes()
    assert ref_csv == (tmp_path / "cut" / "series.csv").read_bytes()
    assert read_csv(tmp_path / "ref" / "series.csv")["step"][-1] == steps  # the last step


def test_kill_minus_9_of_a_contact_scene_then_resume(tmp_path):
    """A real SIGKILL of ``dem run`` on the sphere drop (walls, Hertz-Mindlin) after its
    second checkpoint, then ``--resume``: the same final state and CSV as a run never
    stopped."""
    steps, every = 2600, 300
    scene = tmp_path / "drop.toml"
    scene.write_text(toml_text(short_scene("sphere_drop", steps, every)))
    run_scene(load_scene(scene), tmp_path / "ref")
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "dem.cli", "run", str(scene), "--out", str(out), "--quiet"]
    proc = subprocess.Popen(cmd, env=dem_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list((out / "checkpoints").glob("checkpoint_*.npz"))) >= 2:
            break
        time.sleep(0.005)
    assert proc.poll() is None, "the run ended before it could be killed: make it longer"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "final.npz").exists()
    again = subprocess.run(cmd + ["--resume"], env=dem_env(), capture_output=True, text=True,
                           timeout=180)
    assert again.returncode == 0, again.stderr
    assert "resumed from step" in again.stdout
    assert_same_arrays(snapshot_arrays(tmp_path / "ref" / "final.npz"),
                       snapshot_arrays(out / "final.npz"))
    assert (tmp_path / "ref" / "series.csv").read_bytes() == (out / "series.csv").read_bytes()


def test_compression_test_resumes_through_the_peak(tmp_path):
    """The compression test of a small specimen (about 440 particles, bonds, plates,
    contacts, the monitor's curve) snapshotted before its peak and continued in a test
    built afresh: the same curve and end state, bit for bit, past the peak."""
    from dem.lab import BondedMaterial, CompressionTest, StopCriteria
    from dem.packing import CollectiveRearrangement, CylinderMould

    specimen = CollectiveRearrangement(r_min=1.0e-3, r_max=2.0e-3).pack(
        CylinderMould(0.02, 0.04), seed=3)
    mat = BondedMaterial.reference(dt=2e-7, strain_rate=5.0)
    stop = StopCriteria(post_peak=0.8, max_strain=0.006)
    ref = CompressionTest(specimen, mat, sample_every=50)
    ref.run(StopCriteria(post_peak=None, max_strain=0.0008))
    snap = save_snapshot(ref.sim, tmp_path / "before_peak.npz")
    rows = len(ref.monitor.rows)
    done = ref.run(stop)
    peak = int(np.argmax(done.stress))
    assert done.strain[peak] > 0.0008 and peak < done.stress.size - 1, "resume before the peak"

    again = CompressionTest(specimen, mat, sample_every=50)
    load_snapshot(again.sim, snap)
    assert len(again.monitor.rows) == rows > 1, "the monitor's curve so far is restored"
    redone = again.run(stop)
    np.testing.assert_array_equal(done.stress, redone.stress)
    np.testing.assert_array_equal(done.strain, redone.strain)
    assert_same_arrays(sim_arrays(ref.sim, tmp_path / "a.npz"),
                       sim_arrays(again.sim, tmp_path / "b.npz"))


def _particle_steps(path) -> list[int]:
    from rerun.chunk import RrdReader

    steps = []
    for ch in RrdReader(path).stream():
        if ch.entity_path == "/world/particles" and not ch.is_static:
            steps += [s for s in ch.to_record_batch().column("step").to_pylist()
                      if s is not None]
    return sorted(set(steps))  # a frame may log the particles in more than one chunk


def test_recorders_write_the_final_state_and_a_resumed_recording_repeats_nothing(tmp_path):
    """The run's last step (1450, off every schedule) is in the CSV and the .rrd; the
    recording resumed from an older checkpoint than the killed run reached continues
    after the frames its first file holds, none twice."""
    steps = 1450
    doc = short_scene("sphere_drop", steps, 400, csv_every=100, rerun_every=100)
    run_scene(load_scene(doc), tmp_path / "ref")
    assert read_csv(tmp_path / "ref" / "series.csv")["step"][-1] == steps
    ref_frames = _particle_steps(tmp_path / "ref" / "recording.rrd")
    assert ref_frames[-1] == steps and ref_frames[-2] == 1400

    scene = load_scene(short_scene("sphere_drop", steps, 400, csv_every=100,
                                   rerun_every=100))
    scene.sim.add_operation(lambda s: (_ for _ in ()).throw(Interrupt)
                            if s.step_count == 1013 else None)
    out = tmp_path / "cut"
    with pytest.raises(Interrupt):
        run_scene(scene, out)
    (out / "checkpoints" / "checkpoint_0000001013.npz").unlink()  # as if killed at 1013
    res = run_scene(load_scene(doc), out, resume=True)
    assert res.resumed_from == 800
    first = _particle_steps(out / "recording.rrd")
    more = _particle_steps(out / "recording.from0000000800.rrd")
    assert first[-1] == 1013 and more[0] == 1100  # nothing of 900, 1000 again
    assert not set(first) & set(more)
    assert set(ref_frames) <= set(first) | set(more)


@pytest.mark.filterwarnings("ignore:RRD file has no footer")  # what a cut file gets
def test_a_recording_cut_short_is_read_up_to_its_last_whole_chunk(tmp_path):
    from dem.io.rerun_recorder import last_whole_frame

    doc = short_scene("sphere_drop", 1000, 400, rerun_every=50)
    run_scene(load_scene(doc), tmp_path)
    whole = tmp_path / "recording.rrd"
    assert last_whole_frame(whole) == 1000
    frames = set(_particle_steps(whole)) | {-1}
    data = whole.read_bytes()
    cut = tmp_path / "cut.rrd"
    seen = set()
    for fraction in np.linspace(0.1, 0.9, 9):  # a kill while writing: no footer, torn end
        cut.write_bytes(data[: int(fraction * len(data))])
        seen.add(last_whole_frame(cut))
    assert seen <= frames and len(seen) > 1


@pytest.mark.parametrize("name", ["cantilever", "ring"])
def test_runs_until_static_resume_to_the_same_end(tmp_path, name):
    """A run until static, stopped 7 steps before its end (inside its final count of slow
    steps) and resumed, stops at the same step as the run never stopped, with the same
    state and CSV; before, the count started again after a resume (and a finished run
    resumed ran on)."""
    def doc():
        d = short_scene(name, 1, 20_000, csv_every=1000)
        d["run"] = tomllib.loads((SCENES / f"{name}.toml").read_text())["run"]
        return d

    ref = run_scene(load_scene(doc()), tmp_path / "ref")
    cut = ref.steps - 7  # inside the final count of slow steps
    scene = load_scene(doc())
    scene.sim.add_operation(lambda s: (_ for _ in ()).throw(Interrupt)
                            if s.step_count == cut else None)
    out = tmp_path / "cut"
    with pytest.raises(Interrupt):
        run_scene(scene, out)
    res = run_scene(load_scene(doc()), out, resume=True)  # from the checkpoint at the cut
    assert res.resumed_from == cut and res.steps == ref.steps
    assert_same_arrays(snapshot_arrays(tmp_path / "ref" / "final.npz"),
                       snapshot_arrays(out / "final.npz"))
    assert (tmp_path / "ref" / "series.csv").read_bytes() == (out / "series.csv").read_bytes()
    again = run_scene(load_scene(doc()), out, resume=True)  # resuming a finished run
    assert again.steps == ref.steps


def test_user_laws_from_a_module_resume_bit_identically(tmp_path):
    """A bond law and a contact law written outside dem (examples/user_*_law.py, imported
    as modules) come back from a snapshot alone and continue bit for bit."""
    from _examples import load_example

    bond_mod = load_example("user_bond_law")
    contact_mod = load_example("user_contact_law")

    def build():
        sim, _ = bond_mod.hanging_chain(n=6)
        sim.state.vel[:, 0] = 0.01 * np.arange(6)  # set it swinging
        sim.add_contact_law(contact_mod.LinearSpringDashpot(1e5, 0.5, mu=0.3))
        return sim

    ref = build()
    ref.run(3000)
    snap = save_snapshot(ref, tmp_path / "mid.npz")
    ref.run(3000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        alone = load_simulation(snap)
    assert type(alone.bond_laws[0]) is bond_mod.AxialSpring
    assert type(alone.contact_laws[0]) is contact_mod.LinearSpringDashpot
    alone.run(3000)
    assert_same_arrays(sim_arrays(ref, tmp_path / "a.npz"), sim_arrays(alone, tmp_path / "b.npz"))
