"""The warm-up of ``dem compress`` (:mod:`dem.lab.warmup`): its stand-in specimen makes the
crush pick the kernels' variants the real 50 x 100 mm specimen picks (2,519 particles,
11,052 bonds: serial particle loops, the bonds added directly), and the packing runs
while the warm-up's processes run, which are waited for."""

from __future__ import annotations

import numpy as np
import pytest

from dem.lab import warmup
from dem.lab.compression import CompressionTest
from dem.lab.parameters import BondedMaterial
from dem.lab.specimens import R_MAX, R_MIN
from dem.parallel import (
    PARALLEL_BONDS,
    PARALLEL_CONTACTS,
    PARALLEL_INTEGRATION,
    PARALLEL_PARTICLES,
    PARALLEL_WALL_CONTACTS,
)


def test_stand_in_inside_the_mould_and_of_the_same_variants():
    r = (R_MIN + R_MAX) / 2
    p = warmup.stand_in(0.05, 0.1, r)
    assert np.all(np.hypot(p.positions[:, 0], p.positions[:, 1]) <= 0.025 - r + 1e-12)
    assert np.all((p.positions[:, 2] >= r - 1e-12) & (p.positions[:, 2] <= 0.1 - r + 1e-12))
    test = CompressionTest(p, BondedMaterial.reference(dt=2e-7))
    assert test.sim.state.n < PARALLEL_PARTICLES  # as the real specimen's 2,519
    assert PARALLEL_INTEGRATION <= test.sim.state.n
    assert test.bonds.n_bonds >= PARALLEL_BONDS  # as its 11,052
    assert test.bonds.adds_loads_directly
    test.sim.run(1)
    eng = test.sim.contact_laws[0].engine()
    # the "loops" part compiles the pair loop's variant these steps do not run and the
    # wall loop's variant they do
    assert eng.active.size < PARALLEL_CONTACTS
    assert eng.wp.size >= PARALLEL_WALL_CONTACTS


class _Proc:
    started: list = []

    def __init__(self, args, **kw):
        self.args, self.waited, self.killed = args, False, False
        _Proc.last = self
        _Proc.started.append(self)

    def poll(self):
        return None if not (self.waited or self.killed) else 0  # compiling until waited

    def wait(self, timeout=None):
        self.waited = True
        return 0

    def kill(self):
        self.killed = True


def test_meanwhile_starts_the_warm_up_and_waits(monkeypatch):
    monkeypatch.delenv("DEM_WARM_UP", raising=False)
    monkeypatch.setattr(warmup.subprocess, "Popen", _Proc)
    monkeypatch.setattr(warmup.nb, "get_num_threads", lambda: 2)
    imported = []  # while it waits, the main process imports what the crush imports
    monkeypatch.setattr(warmup, "import_what_the_crush_imports",
                        lambda: imported.append(_Proc.last.waited))
    _Proc.started = []
    with warmup.crush_kernels_meanwhile(0.05, 0.1, 2e-7):
        assert [p.args[1:] for p in _Proc.started] == [  # beside the packing
            ["-m", "dem.lab.warmup", "0.05", "0.1", "2e-07", part] for part in ("steps",
                                                                                 "loops")]
        assert not _Proc.last.waited and not imported
    # once the packing is done, the last part; all waited for
    assert [p.args[-1] for p in _Proc.started] == ["steps", "loops", "later"]
    assert all(p.waited for p in _Proc.started)
    assert imported == [False]  # before the wait, not after
    _Proc.last = None
    monkeypatch.setenv("DEM_WARM_UP", "0")  # turned off: the packing alone
    with warmup.crush_kernels_meanwhile(0.05, 0.1, 2e-7):
        pass
    assert _Proc.last is None
    monkeypatch.delenv("DEM_WARM_UP")
    monkeypatch.setattr(warmup.nb, "get_num_threads", lambda: 1)  # one thread: packing alone
    with warmup.crush_kernels_meanwhile(0.05, 0.1, 2e-7):
        pass
    assert _Proc.last is None


def test_the_crush_imports_are_importable():
    import sys

    warmup.import_what_the_crush_imports()
    assert "rerun" in sys.modules and "matplotlib.pyplot" in sys.modules


def test_a_failed_packing_starts_no_second_part_and_stops_the_first(monkeypatch):
    monkeypatch.delenv("DEM_WARM_UP", raising=False)
    monkeypatch.setattr(warmup.subprocess, "Popen", _Proc)
    monkeypatch.setattr(warmup.nb, "get_num_threads", lambda: 2)
    _Proc.started = []
    with pytest.raises(KeyboardInterrupt):
        with warmup.crush_kernels_meanwhile(0.05, 0.1, 2e-7):
            raise KeyboardInterrupt  # the user stops the packing
    assert [p.args[-1] for p in _Proc.started] == ["steps", "loops"]
    assert all(p.killed for p in _Proc.started)  # then reaped


@pytest.mark.parametrize("part", warmup.PARTS)
def test_each_part_runs_on_a_small_stand_in(part):
    assert warmup.main(["0.02", "0.04", "2e-7", part]) == 0


def test_an_unknown_part_is_refused():
    with pytest.raises(SystemExit, match="unknown warm-up part"):
        warmup.main(["0.02", "0.04", "2e-7", "everything"])


def test_compile_integrator_moves_nothing():
    """``Simulation.compile_integrator`` compiles the variant the run picks (serial below
    PARALLEL_INTEGRATION particles, parallel from it) and leaves the state as it was."""
    import dem
    from dem.integrator import leapfrog_parallel, leapfrog_serial

    for n, kernel in ((10, leapfrog_serial), (PARALLEL_INTEGRATION, leapfrog_parallel)):
        rng = np.random.default_rng(n)
        st = dem.ParticleState(rng.random((n, 3)), radius=0.001, density=2500.0,
                               vel=rng.standard_normal((n, 3)))
        st.force[:] = rng.standard_normal((n, 3))
        sim = dem.Simulation(st, dt=1e-5, damping=0.1)
        before = [a.copy() for a in (st.pos, st.vel, st.omega, st.quat, st.force)]
        sim.compile_integrator()
        assert kernel.signatures
        for a, b in zip(before, (st.pos, st.vel, st.omega, st.quat, st.force)):
            np.testing.assert_array_equal(a, b)
        assert sim.step_count == 0
