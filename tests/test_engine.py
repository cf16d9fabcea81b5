"""The engine around the bond law: pipeline assembly, integration, loads, supports, errors."""


import numba
import numpy as np
import pytest
from _examples import load_example

import dem
from dem.gather import build_csr, gather
from dem.structures import line


def _cantilever(n=5, **kw):
    s = line(n, 1.0)
    sim = dem.Simulation(dem.ParticleState(s.positions, radius=0.02, density=7850), **kw)
    law = sim.add_bonds(*s.bonds["line"], dem.TimoshenkoBond(E=2e11, nu=0.3, radius=0.02))
    sim.fix(0, "all")
    return sim, law


def test_pipeline_runs_only_what_the_scene_needs():
    sim, _ = _cantilever()
    # no contact search, walls, loads, gravity or damping in a bare structure
    assert sim.describe() == ["reset loads", "bonds: timoshenko (4)", "leapfrog integrator"]
    sim2, _ = _cantilever(damping=0.2, gravity=(0, 0, -9.81))
    sim2.add_load(4, force=(0, 1.0, 0))
    assert sim2.describe()[2:] == ["point loads", "gravity",
                                   "leapfrog integrator + non-viscous damping 0.2"]


def test_stage_profile_accounts_for_every_stage_and_changes_nothing():
    """With ``profile_stages`` each stage, the integrator and the operations are timed in
    pipeline order (the small structure then runs through the stage loop, not the fused
    one); the results are the same to the last bit."""
    import time

    runs = []
    for timed in (False, True):
        sim, _ = _cantilever(gravity=(0, 0, -9.81))
        sim.add_load(4, force=(0, 1.0, 0))
        calls = []
        sim.add_operation(lambda s, calls=calls: calls.append(s.step_count), every=50)
        sim.profile_stages = timed
        t0 = time.perf_counter()
        sim.run(500)
        wall = time.perf_counter() - t0
        runs.append(sim.state.pos.copy())
    rows = sim.profile()
    assert [r["stage"] for r in rows] == ["reset loads", "bonds: timoshenko (4)", "point loads",
                                          "gravity", "integrator", "operations"]
    assert sim.profiled_steps == 500 and len(calls) == 10
    assert all(r["s"] > 0.0 for r in rows)
    assert sum(r["s"] for r in rows) <= wall
    assert sum(r["share"] for r in rows) == pytest.approx(1.0)
    assert rows[1]["ms_per_step"] == pytest.approx(1e3 * rows[1]["s"] / 500)
    assert np.array_equal(runs[0], runs[1])


def test_csr_gather_equals_scatter_add():
    rng = np.random.default_rng(0)
    n, nb_ = 500, 3000
    i = rng.integers(0, n, nb_)
    j = (i + 1 + rng.integers(0, n - 1, nb_)) % n
    out = rng.standard_normal((nb_, 12))
    ptr, ent = build_csr(i, j, n)
    for parallel in (False, True):
        f = np.zeros((n, 3))
        t = np.zeros((n, 3))
        gather(ptr, ent, out, f, t, parallel)
        fe = np.zeros((n, 3))
        te = np.zeros((n, 3))
        np.add.at(fe, i, out[:, 0:3])
        np.add.at(fe, j, out[:, 6:9])
        np.add.at(te, i, out[:, 3:6])
        np.add.at(te, j, out[:, 9:12])
        assert np.allclose(f, fe, rtol=0, atol=1e-12) and np.allclose(t, te, rtol=0, atol=1e-12)


def test_free_flight_and_constant_force_are_exact():
    """Leapfrog integrates constant acceleration exactly: x = v0 t + a t^2 / 2."""
    st = dem.ParticleState(np.zeros((1, 3)), radius=0.01, density=1000, vel=[[1.0, 0, 0]],
                           omega=[[0, 0, 2.0]])
    sim = dem.Simulation(st, dt=1e-3, gravity=(0, 0, -9.81))
    sim.run(1000)
    # half-step velocities: the position after N steps of the leapfrog from v(-dt/2)=v0
    t = 1.0
    assert st.pos[0, 0] == pytest.approx(1.0, rel=1e-12)
    assert st.pos[0, 2] == pytest.approx(-9.81 * t * (t + 1e-3) / 2, rel=1e-9)
    assert sim.rotations[0, 2] == pytest.approx(2.0 - 2 * np.pi * 0, abs=1e-9)
    assert np.linalg.norm(st.quat[0]) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("half_angle", [1e-9, 1e-6, 1e-4, 3e-3, 9.99e-3, 1.001e-2, 0.3, 1.5])
def test_rotation_update_series_agrees_with_trigonometric_exp(half_angle):
    """The integrator's trig-free exp (series below a half angle of 0.01 rad) equals the
    trigonometric one to rounding, on both sides of the switch; a wrong coefficient
    shows at 1e-7 (the h^4 term at h = 0.01 is 4e-10)."""
    from dem.integrator import _qexp_step
    from dem.quaternion import qexp

    rng = np.random.default_rng(int(half_angle * 1e9) % 2**32)
    dt = 1e-7
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        w = axis * 2.0 * half_angle / dt
        got = np.array(_qexp_step(w[0], w[1], w[2], float(w @ w), dt))
        ref = np.array(qexp(tuple(w * dt)))
        assert np.abs(got - ref).max() <= 4e-16
        assert np.linalg.norm(got) == pytest.approx(1.0, abs=4e-16)


@pytest.mark.parametrize("rate", [2.0, 3e4])  # rad/s: series path, trigonometric path
def test_steady_spin_accumulates_its_angle(rate):
    st = dem.ParticleState(np.zeros((1, 3)), radius=0.01, density=1000,
                           omega=[[0.6 * rate, 0.0, 0.8 * rate]])
    sim = dem.Simulation(st, dt=1e-6)
    sim.run(1000)
    angle = rate * 1e-3
    axis = np.array([0.6, 0.0, 0.8])
    want = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])
    assert np.abs(st.quat[0] - want).max() < 1e-12


def test_prescribed_velocity_and_partial_fixity():
    sim, _ = _cantilever()
    sim.prescribe(4, "y", velocity=(0, 0.01, 0, 0, 0, 0))
    sim.run(100)
    assert sim.displacements[4, 1] == pytest.approx(0.01 * 100 * sim.dt, rel=1e-12)
    assert np.all(sim.displacements[0] == 0)


def test_ramped_load_reaches_full_value_and_static_solution():
    sim, _ = _cantilever(damping=0.3)
    sim.add_load(4, force=(0, 100.0, 0), ramp_time=0.01)
    assert sim.loads[0].factor(0.005) == pytest.approx(0.5)
    ref = sim.solve_static().displacement[4, 1]
    sim.run_until_static(1e-9)
    assert sim.time >= 0.01
    assert sim.displacements[4, 1] == pytest.approx(ref, rel=1e-5)


def test_solve_static_apply_then_continue_dynamically_stays_put():
    sim, _ = _cantilever(damping=0.3)
    sim.add_load(4, force=(0, 1.0, 0))
    res = sim.solve_static(apply=True)
    sim.run(200)
    assert sim.max_speed < 1e-6
    assert sim.displacements[4, 1] == pytest.approx(res.displacement[4, 1], rel=1e-5)


def test_not_static_error_says_what_to_do():
    sim, _ = _cantilever()
    sim.add_load(4, force=(0, 100.0, 0))
    with pytest.raises(dem.NotStaticError, match="add global damping"):
        sim.run_until_static(1e-9, max_steps=50)


def test_time_step_above_critical_is_refused_unless_insisted():
    sim, _ = _cantilever()
    crit = sim.time_step_estimate().critical
    sim.dt = 1.5 * crit
    with pytest.raises(dem.InputError, match="above the critical step"):
        sim.run(1)
    sim2, _ = _cantilever(dt=3 * crit, allow_unstable_dt=True)
    sim2.add_load(4, force=(0, 1e3, 0))
    with pytest.raises(dem.InstabilityError, match="unstable at step") as err:
        sim2.run(5000)
    assert err.value.step > 0 and len(err.value.particles) > 0
    assert np.all(np.isfinite(crit))


def test_auto_time_step_is_stable_and_reports_governing_limit():
    sim, _ = _cantilever()
    est = sim.time_step_estimate()
    assert est.governing in est.limits and "critical dt" in str(est)
    assert sim.dt == pytest.approx(0.8 * est.critical)
    sim.add_load(4, force=(0, 10.0, 0))
    sim.run(20000)
    assert sim.max_speed < 10.0  # no blow-up


def test_mechanism_is_reported_by_the_static_solver():
    sim, _ = _cantilever()
    sim.state.free(0, "all")
    sim.add_load(4, force=(0, 1.0, 0))
    with pytest.raises(dem.SingularStructureError, match="mechanism|no stiffness"):
        sim.solve_static()


@pytest.mark.parametrize("make, message", [
    (lambda: dem.ParticleState(np.zeros((2, 3)), radius=[0.01, -0.01], density=1000),
     r"radius = -0.01 \(entry 1\) is outside the allowed range \(0, inf\)"),
    (lambda: dem.ParticleState(np.zeros((1, 3)), radius=0.0, density=1000),
     r"radius = 0 is outside the allowed range \(0, inf\)"),
    (lambda: dem.ParticleState(np.zeros((1, 3)), radius=0.01, density=0),
     r"density = 0 is outside"),
    (lambda: dem.Simulation(dem.ParticleState(np.zeros((0, 3)), radius=0.01, density=1)),
     "empty specimen"),
    (lambda: dem.Simulation(dem.ParticleState(np.zeros((1, 3)), radius=0.01, density=1),
                            damping=1.0), r"damping \(iota\) = 1 is outside .*\[0, 1\)"),
])
def test_bad_input_names_parameter_value_and_range(make, message):
    with pytest.raises(dem.InputError, match=message):
        make()


def test_user_bond_law_plugs_in_at_compiled_speed():
    mod = load_example("user_bond_law")
    assert isinstance(mod.axial_spring_kernel, numba.core.registry.CPUDispatcher)
    sim, law = mod.hanging_chain()
    sim.run_until_static(1e-9)
    stretch = np.diff(sim.state.pos[:, 2]) - np.diff(sim.state.pos0[:, 2])
    carried = sim.state.mass[1] * 9.81 * np.arange(sim.state.n - 1, 0, -1)
    assert np.allclose(-law.k * stretch, carried, rtol=1e-5)
    serial, _ = law.loops()["bond_loop"]  # the engine's loop around the kernel
    assert serial.signatures or law.fused()[0].signatures  # compiled, not interpreted
