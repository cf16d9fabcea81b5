"""Hertz-Mindlin against closed forms: restitution, Hertz impact, sliding, rolling."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.contacts import HertzMindlin
from dem.contacts.hertz_mindlin import damping_ratio, hertz_mindlin_force
from dem.materials import Interaction, Material, MaterialTable
from dem.walls import MeshWall, PlaneWall

R, RHO, E, NU = 0.01, 7800.0, 2e11, 0.3


def _collide(e, v=1.0, radii=(R, R), dt=2e-8, clip=False):
    """Head-on impact of two spheres; returns (rebound/approach, max overlap, duration)."""
    r1, r2 = radii
    pos = np.array([[0.0, 0, 0], [r1 + r2 + 1e-7, 0, 0]])
    st = dem.ParticleState(pos, radius=np.array(radii), density=RHO,
                           vel=np.array([[v / 2, 0, 0], [-v / 2, 0, 0]]))
    sim = dem.Simulation(st, dt=dt)
    sim.add_contact_law(HertzMindlin(E=E, nu=NU, restitution=e, friction=0.0,
                                     clip_attraction=clip))
    ov_max, steps_in, k = 0.0, 0, 0
    while True:
        sim.step()
        ov = r1 + r2 - (st.pos[1, 0] - st.pos[0, 0])
        if ov > 0:
            steps_in += 1
            ov_max = max(ov_max, ov)
        elif steps_in:
            break
        k += 1
        assert k < 200000
    sim.run(5)
    return (st.vel[1, 0] - st.vel[0, 0]) / v, ov_max, steps_in * dt, st


def _hertz(m_eff, r_eff, e_star, v):
    dmax = (15 * m_eff * v**2 / (16 * math.sqrt(r_eff) * e_star)) ** 0.4
    return dmax, 2.87 * (m_eff**2 / (r_eff * e_star**2 * v)) ** 0.2


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_restitution_particle_particle(e):
    ratio, *_ = _collide(e)
    assert ratio == pytest.approx(e, rel=2e-3)


def test_restitution_independent_of_speed_and_size():
    for v, radii in [(0.05, (R, R)), (3.0, (R, 0.5 * R))]:
        ratio, *_ = _collide(0.5, v=v, radii=radii, dt=1e-8 if v > 1 else 4e-8)
        assert ratio == pytest.approx(0.5, rel=2e-3)


def test_clipping_raises_effective_restitution():
    ratio, *_ = _collide(0.1, clip=True)
    assert 0.2 < ratio < 0.3  # spec: about 0.25 with the sticky pull removed


def test_elastic_hertz_overlap_and_duration():
    v = 1.0
    ratio, dmax, tc, st = _collide(1.0, v=v, dt=1e-8)
    m = st.mass[0]
    e_star = E / (2 * (1 - NU**2))
    d_th, t_th = _hertz(m / 2, R / 2, e_star, v)
    assert ratio == pytest.approx(1.0, abs=1e-4)
    assert dmax == pytest.approx(d_th, rel=1e-2)
    assert tc == pytest.approx(t_th, rel=1e-2)
    # tighter: the exact Hertz duration 2.9432 dmax/v
    assert tc == pytest.approx(2.943275 * d_th / v, rel=2e-3)
    assert dmax == pytest.approx(d_th, rel=1e-3)


def _wall_drop(e, wall, v=1.0, dt=2e-8):
    st = dem.ParticleState(np.array([[0.0, 0, R + 1e-7]]), radius=R, density=RHO,
                           vel=np.array([[0, 0, -v]]))
    hm = HertzMindlin(E=E, nu=NU, restitution=e, friction=0.3)
    hm.add_wall(wall)
    sim = dem.Simulation(st, dt=dt)
    sim.add_contact_law(hm)
    ov_max, n_in, fmax = 0.0, 0, 0.0
    while True:
        sim.step()
        if wall.max_overlap > 0:
            n_in += 1
            ov_max = max(ov_max, wall.max_overlap)
            fmax = max(fmax, -wall.force[2])  # the sphere pushes the wall down
        elif n_in:
            break
    sim.run(3)
    return st.vel[0, 2] / v, ov_max, n_in * dt, fmax, st


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_restitution_particle_plane(e):
    ratio, *_ = _wall_drop(e, PlaneWall((0, 0, 0), (0, 0, 1)))
    assert ratio == pytest.approx(e, rel=2e-3)


@pytest.mark.parametrize("e", [0.1, 0.9])
def test_restitution_particle_mesh(e):
    # land on the shared diagonal of the top face: one contact, not two
    box = MeshWall.box((0.1, 0.1, 0.02), center=(0.0, 0.0, -0.01))
    ratio, *_ = _wall_drop(e, box)
    assert ratio == pytest.approx(e, rel=2e-3)


def test_elastic_wall_impact_hertz():
    v = 0.5
    ratio, dmax, tc, fmax, st = _wall_drop(1.0, PlaneWall((0, 0, 0), (0, 0, 1)), v=v, dt=1e-8)
    m = st.mass[0]
    e_star = E / (2 * (1 - NU**2))  # wall of the same material
    d_th, t_th = _hertz(m, R, e_star, v)
    assert dmax == pytest.approx(d_th, rel=1e-2)
    assert tc == pytest.approx(t_th, rel=1e-2)
    assert fmax == pytest.approx(4 / 3 * e_star * math.sqrt(R) * d_th**1.5, rel=1e-2)


def test_wall_material_enters_effective_modulus():
    tab = MaterialTable([Material("glass", 60e9, 0.25), Material("rigid", 1e15, 0.3)],
                        default=Interaction(restitution=1.0, friction=0.0))
    st = dem.ParticleState(np.array([[0.0, 0, R + 1e-7]]), radius=R, density=2500.0,
                           vel=np.array([[0, 0, -1.0]]), material=0)
    wall = PlaneWall((0, 0, 0), (0, 0, 1), material=1)
    hm = HertzMindlin(tab, walls=[wall])
    sim = dem.Simulation(st, dt=1e-8)
    sim.add_contact_law(hm)
    dmax = 0.0
    for _ in range(20000):
        sim.step()
        dmax = max(dmax, wall.max_overlap)
    e_star = 1 / ((1 - 0.25**2) / 60e9 + (1 - 0.09) / 1e15)
    assert dmax == pytest.approx(_hertz(st.mass[0], R, e_star, 1.0)[0], rel=1e-2)


# --------------------------------------------------------------------------- friction
SOFT = dict(E=1e7, nu=0.3)
RS, RHOS = 0.01, 2500.0


def _on_plane(mu, g_vec, v0=(0.0, 0, 0), mu_r=0.0, e=0.3, model="constant"):
    e_star = SOFT["E"] / (2 * (1 - SOFT["nu"] ** 2))
    m = 4 / 3 * math.pi * RS**3 * RHOS
    fn = m * abs(g_vec[2])
    d_eq = (fn / (4 / 3 * e_star * math.sqrt(RS))) ** (2 / 3)
    st = dem.ParticleState(np.array([[0.0, 0, RS - d_eq]]), radius=RS, density=RHOS,
                           vel=np.array([v0]))
    hm = HertzMindlin(E=SOFT["E"], nu=SOFT["nu"], restitution=e, friction=mu,
                      rolling_friction=mu_r, rolling_model=model,
                      walls=[PlaneWall((0, 0, 0), (0, 0, 1))])
    sim = dem.Simulation(st, dt=2e-5, gravity=g_vec)
    sim.add_contact_law(hm)
    return sim, st


def test_sliding_sphere_reaches_five_sevenths():
    v0, mu = 1.0, 0.3
    sim, st = _on_plane(mu, (0, 0, -9.81), v0=(v0, 0, 0))
    t_roll = 2 * v0 / (7 * mu * 9.81)
    sim.run(until=1.5 * t_roll)
    assert st.vel[0, 0] == pytest.approx(5 / 7 * v0, rel=1e-2)
    # rolling without slip: contact-point speed ~ 0
    assert abs(st.vel[0, 0] - st.omega[0, 1] * RS) < 1e-2 * v0
    # and the sliding phase decelerated at mu g: speed at half the sliding time
    sim2, st2 = _on_plane(mu, (0, 0, -9.81), v0=(v0, 0, 0))
    sim2.run(until=0.5 * t_roll)
    assert st2.vel[0, 0] == pytest.approx(v0 - mu * 9.81 * 0.5 * t_roll, rel=1e-2)


def _incline_accel(theta_deg, mu, mu_r=0.0, t_end=0.3, model="constant"):
    th = math.radians(theta_deg)
    g = (9.81 * math.sin(th), 0.0, -9.81 * math.cos(th))
    sim, st = _on_plane(mu, g, mu_r=mu_r, model=model)
    ts, vs, xs = [], [], []
    sim.add_operation(lambda s: (ts.append(s.time), vs.append(s.state.vel[0, 0]),
                                 xs.append(s.state.pos[0, 0])))
    sim.run(until=t_end)
    ts, vs = np.array(ts), np.array(vs)
    late = ts > 0.3 * t_end
    return np.polyfit(ts[late], vs[late], 1)[0], st, np.array(xs)


def test_incline_rolls_without_slipping():
    th = 30.0
    a, st, _ = _incline_accel(th, mu=0.5)  # tan 30 = 0.577 <= 3.5 mu
    assert a == pytest.approx(5 / 7 * 9.81 * math.sin(math.radians(th)), rel=1e-2)
    arm = st.pos[0, 2]  # centre to contact point: r minus the overlap
    assert abs(st.vel[0, 0] - st.omega[0, 1] * arm) < 2e-3 * abs(st.vel[0, 0])


def test_incline_at_the_rolling_limit_still_rolls():
    mu = 0.2
    th = math.degrees(math.atan(3.5 * mu)) - 1.0
    a, _, _ = _incline_accel(th, mu=mu)
    assert a == pytest.approx(5 / 7 * 9.81 * math.sin(math.radians(th)), rel=1e-2)


def test_incline_slips_above_the_limit():
    th, mu = 30.0, 0.1  # tan 30 > 3.5 * 0.1
    a, st, _ = _incline_accel(th, mu=mu)
    t = math.radians(th)
    assert a == pytest.approx(9.81 * (math.sin(t) - mu * math.cos(t)), rel=1e-2)
    assert st.vel[0, 0] - st.omega[0, 1] * RS > 0.1  # really slipping


def test_rolling_friction_epsd_holds_at_rest_below_its_angle():
    mu_r = 0.2  # rolling-resistance angle atan(0.2) = 11.3 deg
    a, st, xs = _incline_accel(8.0, mu=0.5, mu_r=mu_r, t_end=0.4, model="epsd")
    free_roll = 0.5 * 5 / 7 * 9.81 * math.sin(math.radians(8.0)) * 0.4**2
    # elastic deflection of the springs only (tens of micrometres), then no creep at all
    m = 4 / 3 * math.pi * RS**3 * RHOS
    fn = m * 9.81 * math.cos(math.radians(8.0))
    d_eq = (fn / (4 / 3 * SOFT["E"] / (2 * (1 - 0.09)) * math.sqrt(RS))) ** (2 / 3)
    kr = 2.25 * 2 * SOFT["E"] / (2 * (1 - 0.09)) * math.sqrt(RS * d_eq) * mu_r**2 * RS**2
    roll_deflection = m * 9.81 * math.sin(math.radians(8.0)) * RS / kr * RS
    assert abs(xs[-1] - xs[0]) < 2 * roll_deflection
    assert abs(xs[-1] - xs[len(xs) // 2]) < 1e-8 * free_roll  # constant torque creeps 1e-4
    assert abs(a) < 1e-4
    # without rolling friction it rolls away
    _, _, xs0 = _incline_accel(8.0, mu=0.5, t_end=0.4)
    assert xs0[-1] - xs0[0] == pytest.approx(free_roll, rel=2e-2)


def test_rolling_friction_constant_torque_holds_but_chatters():
    """The spec's directional torque stops the roll; its chatter leaves a creep
    speed below 5e-4 of the free-rolling speed (documented limitation)."""
    _, st, xs = _incline_accel(8.0, mu=0.5, mu_r=0.2, t_end=0.4)
    v_free = 5 / 7 * 9.81 * math.sin(math.radians(8.0)) * 0.4
    assert abs(st.vel[0, 0]) < 5e-4 * v_free


@pytest.mark.parametrize("model", ["constant", "epsd"])
def test_rolling_friction_above_its_angle(model):
    mu_r, th = 0.1, 20.0
    a, _, _ = _incline_accel(th, mu=0.5, mu_r=mu_r, model=model)
    t = math.radians(th)
    assert a == pytest.approx(5 / 7 * 9.81 * (math.sin(t) - mu_r * math.cos(t)), rel=1e-2)


# --------------------------------------------------------------------------- kernel
def _params(mu=0.5, e=0.5):
    es, gs = 1e9, 4e8
    return np.array([[es, gs, float(damping_ratio(e)), mu, 0.0, 0.0, 0.0]])


def test_history_rotated_into_tangent_plane_keeps_length():
    hist = np.array([[1e-6, 0.0, 1e-6, 0, 0, 0]])  # has a normal component along z
    n = (0.0, 0.0, 1.0)
    hertz_mindlin_force(_params(mu=1e6), 0, hist, 0, 1e-5, n, 0.0, (0, 0, 0), (0, 0, 0),
                        (0, 0, 0), R, R, R / 2, 0.01, 1e-6, 0, 1, (0.0, 0.0, 0.0))
    assert hist[0, 2] == pytest.approx(0.0, abs=1e-20)
    assert np.linalg.norm(hist[0, :3]) == pytest.approx(math.sqrt(2) * 1e-6, rel=1e-12)


def test_coulomb_cut_back():
    mu, ov, reff = 0.3, 1e-5, R / 2
    hist = np.array([[5e-5, 0.0, 0.0, 0, 0, 0]])
    fn, ft, _, _ = hertz_mindlin_force(_params(mu=mu, e=1.0), 0, hist, 0, ov, (0, 0, 1.0), 0.0,
                                       (0.0, 0, 0), (0, 0, 0), (0, 0, 0), R, R, reff, 0.01,
                                       1e-7, 0, 1, (0.0, 0.0, 0.0))
    st = 8 * 4e8 * math.sqrt(reff * ov)
    assert fn == pytest.approx(4 / 3 * 1e9 * math.sqrt(reff) * ov**1.5, rel=1e-12)
    assert np.linalg.norm(ft) == pytest.approx(mu * fn, rel=1e-12)
    assert st * np.linalg.norm(hist[0, :3]) == pytest.approx(mu * fn, rel=1e-12)
    assert ft[0] < 0  # opposes the displacement


def test_damping_ratio_formula():
    assert damping_ratio(1.0) == 0.0
    e = 0.5
    assert damping_ratio(e) == pytest.approx(math.log(e) / math.hypot(math.log(e), math.pi))


def test_bad_inputs_name_the_parameter():
    with pytest.raises(dem.InputError, match="restitution"):
        HertzMindlin(E=1e9, nu=0.3, restitution=0.0)
    with pytest.raises(dem.InputError, match="friction"):
        HertzMindlin(E=1e9, nu=0.3, friction=-1)
    with pytest.raises(dem.InputError, match="nu of material"):
        HertzMindlin(E=1e9, nu=0.7)
    st = dem.ParticleState(np.zeros((1, 3)), radius=R, density=RHO, material=3)
    sim = dem.Simulation(st, dt=1e-7)
    sim.add_contact_law(HertzMindlin(E=1e9, nu=0.3))
    with pytest.raises(dem.InputError, match="particle material = 3"):
        sim.run(1)
