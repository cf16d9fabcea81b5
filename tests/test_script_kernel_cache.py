"""A bond law whose kernel is written in a user's script (run as ``__main__``) has its
loops cached on disk too, keyed by the kernel's source: a second run of the script loads
them, and editing the kernel compiles anew."""

import json
import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent('''
    import json
    import numba as nb
    import numpy as np
    import dem

    STIFFNESS_SCALE = {scale}

    @nb.njit(inline="always")
    def spring_force(k, stretch):
        return STIFFNESS_SCALE * k * stretch

    @nb.njit(inline="always")
    def my_kernel(p, h, l, l0, ai, aj, du, dth, tha, thb, dt):
        zero = (0.0, 0.0, 0.0)
        return (-spring_force(p[0], l - l0), 0.0, 0.0), zero, 0, 0.0

    class Spring(dem.BondedLaw):
        name = "script spring"
        def kernel(self):
            return my_kernel
        def setup(self, state):
            self.params = np.full((self.n_bonds, 1), 1e4)

    pos = np.array([[0.0, 0, 0], [0.01, 0, 0]])
    sim = dem.Simulation(dem.ParticleState(pos, radius=0.004, density=7850.0), dt=1e-5)
    law = sim.add_bonds([0], [1], Spring())
    sim.fix(0, "all")
    sim.fix(1, "y z rx ry rz")
    sim.add_load(1, force=(1.0, 0, 0))
    sim.fuse_small_structures = False
    sim.run(100)
    serial = law.loops()["bond_loop"][0]
    print(json.dumps({{"module": serial.py_func.__module__,
                      "hits": sum(serial.stats.cache_hits.values()),
                      "misses": sum(serial.stats.cache_misses.values()),
                      "x": float(sim.state.pos[1, 0])}}))
''')


def _run(tmp_path, scale: float) -> dict:
    script = tmp_path / "my_law.py"
    script.write_text(SCRIPT.format(scale=scale))
    env = dict(os.environ, DEM_LOOPS_DIR=str(tmp_path / "loops"),
               NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       env=env, timeout=600, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_script_kernel_loops_are_cached_and_keyed_by_source(tmp_path):
    first = _run(tmp_path, 1.0)
    second = _run(tmp_path, 1.0)
    assert first["module"].startswith("dem_bond_loops_") and "script_my_kernel_" in first["module"]
    assert first["misses"] >= 1 and first["hits"] == 0
    assert second["hits"] >= 1 and second["misses"] == 0
    assert first["x"] == second["x"]
    edited = _run(tmp_path, 2.0)  # a changed constant: new source, new loops
    assert edited["module"] != first["module"] and edited["misses"] >= 1
    assert edited["x"] != first["x"]
