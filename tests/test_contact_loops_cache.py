"""The contact loops around a law's kernel are cached on disk like the rest of the package:
a second process loads them instead of compiling; a change of any source regenerates
them; a kernel without an importable name still runs (compiled in each process)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numba as nb
import numpy as np

import dem
from dem import kernel_templates as kt
from dem.contacts import HertzMindlin, contact_loops
from dem.contacts import contact_engine as ce

PROBE = textwrap.dedent("""
    import json
    import numpy as np
    import dem
    from dem.contacts import HertzMindlin
    from dem.contacts.contact_engine import loops_for
    from dem.contacts.hertz_mindlin import hertz_mindlin_force

    st = dem.ParticleState(np.array([[0.0, 0, 0], [0.0199, 0, 0]]), radius=0.01,
                           density=2500.0, vel=[[0.1, 0, 0], [-0.1, 0, 0]])
    sim = dem.Simulation(st, dt=1e-6)
    sim.add_contact_law(HertzMindlin(E=1e7, nu=0.3, restitution=0.5, friction=0.5))
    sim.run(50)
    serial = loops_for(hertz_mindlin_force)["pp"][0]
    print(json.dumps({"hits": sum(serial.stats.cache_hits.values()),
                      "misses": sum(serial.stats.cache_misses.values()),
                      "module": serial.py_func.__module__, "x": st.pos[0, 0]}))
""")


def _run(tmp_path) -> dict:
    env = dict(os.environ, DEM_LOOPS_DIR=str(tmp_path / "loops"),
               NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    p = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                       env=env, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_second_process_loads_the_loops_from_disk(tmp_path):
    first, second = _run(tmp_path), _run(tmp_path)
    assert first["module"].startswith("dem_contact_loops_dem_contacts_hertz_mindlin_")
    assert first["misses"] == 1 and first["hits"] == 0
    assert second["hits"] == 1 and second["misses"] == 0
    assert first["x"] == second["x"]
    assert len(list((tmp_path / "loops").glob("*.py"))) == 1


def test_digest_follows_the_kernel_module_source(tmp_path, monkeypatch):
    mod = tmp_path / "my_kernel_mod.py"
    mod.write_text("X = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import my_kernel_mod  # noqa: F401

    d0 = kt.sources_digest("template", ["my_kernel_mod"])
    assert kt.sources_digest("template", ["my_kernel_mod"]) == d0
    mod.write_text("X = 2\n")
    assert kt.sources_digest("template", ["my_kernel_mod"]) != d0


def test_kernel_without_an_importable_name_still_runs():
    """A law whose kernel is made inside a function: the loops are compiled from the
    template with the kernel bound in, and give Hertz-Mindlin's answer."""
    base = HertzMindlin(E=1e7, nu=0.3, restitution=0.5, friction=0.5)
    inner = base.kernel()

    @nb.njit
    def local_kernel(params, row, hist, c, overlap, n, vn, vt, wi, wj, ri, rj, reff, meff,
                     dt, i, j, cp):
        return inner(params, row, hist, c, overlap, n, vn, vt, wi, wj, ri, rj, reff, meff,
                     dt, i, j, cp)

    assert kt.kernel_name(local_kernel) is None

    class Local(HertzMindlin):
        def kernel(self):
            return local_kernel

    xs = []
    for law in (HertzMindlin(E=1e7, nu=0.3, restitution=0.5, friction=0.5),
                Local(E=1e7, nu=0.3, restitution=0.5, friction=0.5)):
        st = dem.ParticleState(np.array([[0.0, 0, 0], [0.0199, 0, 0]]), radius=0.01,
                               density=2500.0, vel=[[0.1, 0, 0], [-0.1, 0, 0]])
        sim = dem.Simulation(st, dt=1e-6)
        sim.add_contact_law(law)
        sim.run(200)
        xs.append(st.pos.copy())
    assert np.array_equal(xs[0], xs[1])
    assert ce.loops_for(local_kernel)["pp"][0].py_func.__module__ == (
        "dem.contacts.contact_loops_fresh")


def test_unwritable_loops_directory_falls_back_to_compiling(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("DEM_LOOPS_DIR", str(blocker / "loops"))  # under a file: no mkdir
    from dem.contacts.hertz_mindlin import hertz_mindlin_force

    assert kt._cached(contact_loops, ("pp_loop",), {"kernel": hertz_mindlin_force}) is None


def test_old_loop_versions_are_pruned_when_a_new_one_is_written(tmp_path, monkeypatch):
    """Each package version writes its own loop module per kernel: writing one keeps the
    KEEP_LOOP_VERSIONS most recently used for that kernel, with numba's files beside
    them, and leaves other kernels' modules alone (even one whose name extends it)."""
    from dem.contacts.hertz_mindlin import hertz_mindlin_force

    loops = tmp_path / "loops"
    (loops / "__pycache__").mkdir(parents=True)
    monkeypatch.setenv("DEM_LOOPS_DIR", str(loops))
    mod, name = kt.kernel_name(hertz_mindlin_force)
    prefix = f"dem_contact_loops_{mod.replace('.', '_')}_{name}_"
    now = os.path.getmtime(loops)
    old = [f"{prefix}{k:020x}" for k in range(6)]  # k = 0 the most recently used
    for k, stem in enumerate(old):
        for f in (loops / f"{stem}.py", loops / "__pycache__" / f"{stem}.pp_loop-9.nbi"):
            f.write_text("")
            os.utime(f, (now - 100 * (k + 1), now - 100 * (k + 1)))
    other = loops / f"{prefix}damped_{0:020x}.py"  # another kernel, older than all
    other.write_text("")
    os.utime(other, (now - 10_000, now - 10_000))
    template = Path(contact_loops.__file__).read_text()
    current = f"{prefix}{kt.sources_digest(template, [mod])}"
    saved = sys.modules.get(current)
    try:
        assert kt._cached(contact_loops, ("pp_loop", "pw_loop"),
                          {"kernel": hertz_mindlin_force}) is not None
    finally:
        if saved is not None:
            sys.modules[current] = saved
    left = sorted(f.stem for f in loops.glob(f"{prefix}*.py"))
    keep = kt.KEEP_LOOP_VERSIONS
    assert left == sorted([current, *old[:keep - 1], other.stem])
    cached = sorted(f.name.split(".")[0] for f in (loops / "__pycache__").glob("*.nbi"))
    assert cached == sorted(old[:keep - 1])


def test_serial_and_parallel_pair_loops_give_the_same_bits(monkeypatch):
    """A granular heap on a plate run with the particle and the wall contact loops always
    serial and always parallel: the same positions to the last bit (each contact writes
    its own rows; the loads reach the particles in the same order either way)."""
    from dem.contacts import contact_engine
    from dem.walls import MeshWall

    runs = []
    for threshold in (10**9, 1):
        monkeypatch.setattr(contact_engine, "PARALLEL_CONTACTS", threshold)
        monkeypatch.setattr(contact_engine, "PARALLEL_WALL_CONTACTS", threshold)
        g = np.arange(6) * 0.0199
        pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
        rng = np.random.default_rng(3)
        st = dem.ParticleState(pos, radius=0.01, density=2500.0,
                               vel=0.2 * rng.standard_normal(pos.shape))
        sim = dem.Simulation(st, dt=1e-6)
        plate = MeshWall.box((0.3, 0.3, 0.01), center=(0.05, 0.05, -0.0149))  # touched
        sim.add_contact_law(HertzMindlin(E=1e7, nu=0.3, restitution=0.5, friction=0.5,
                                         walls=[plate]))
        sim.run(300)
        assert sim.contact_laws[0].n_particle_contacts > 0
        assert plate.n_contacts > 0
        runs.append((st.pos.copy(), st.omega.copy()))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_serial_and_parallel_integrators_give_the_same_bits(monkeypatch):
    """The same spinning, damped, partly fixed particles advanced with the integrator
    always serial and always parallel: the same state to the last bit (each particle is
    its own; the top speed is a maximum)."""
    from dem import simulation

    runs = []
    for threshold in (10**9, 1):
        monkeypatch.setattr(simulation, "PARALLEL_INTEGRATION", threshold)
        rng = np.random.default_rng(4)
        pos = rng.random((600, 3))
        st = dem.ParticleState(pos, radius=0.001, density=2500.0,
                               vel=rng.standard_normal((600, 3)),
                               omega=1e3 * rng.standard_normal((600, 3)))
        st.fixed[::7, 2] = True
        st.prescribed[::7, 2] = 0.5
        sim = dem.Simulation(st, dt=1e-5, damping=0.2)
        sim.gravity = np.array([0.0, 0.0, -9.81])
        sim.run(50)
        runs.append((st.pos.copy(), st.vel.copy(), st.quat.copy(), sim.max_speed))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
