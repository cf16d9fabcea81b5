"""Case A (thesis Appendix A): a single bond, five load cases, any orientation; breakage."""

from __future__ import annotations

import numpy as np

from ..contacts.timoshenko import TimoshenkoBond
from ..simulation import Simulation
from ..state import ParticleState
from .common import FORMULATIONS, SHEAR_FACTOR, section, settle
from .report import Row

E, NU, L, RB, R_P, RHO = 70.2e9, 0.35, 0.02, 0.005, 0.001, 2700.0
LOAD = 1e3  # N or N m


def theory() -> dict[str, float]:
    """Closed-form answers of the five load cases (m or rad)."""
    A, I, J = section(RB)
    G = E / (2 * (1 + NU))
    phi = 12 * E * I * SHEAR_FACTOR / (G * A * L**2)
    return {
        "axial": LOAD * L / (E * A),
        "twist": LOAD * L / (G * J),
        "bending": LOAD * L * (1 + phi) / ((4 + phi) * E * I),
        "cantilever": LOAD * L**3 / (3 * E * I) + LOAD * L * SHEAR_FACTOR / (G * A),
        "guided": LOAD * L**3 * (1 + phi) / (12 * E * I),
    }


#: thesis DEM answers had four significant figures
THESIS_ERROR = 5e-4
UNITS = {"axial": "m", "twist": "rad", "bending": "rad", "cantilever": "m", "guided": "m"}


def directions(n_random: int = 20, seed: int = 2024) -> list[np.ndarray]:
    """Bond directions: along X, Y, exactly along Z, and ``n_random`` random ones."""
    rng = np.random.default_rng(seed)
    out = [np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0])]
    for v in rng.standard_normal((n_random, 3)):
        out.append(v / np.linalg.norm(v))
    return out


def _transverse(d: np.ndarray) -> np.ndarray:
    t = np.cross(d, [0.3, 0.7, 0.1])
    if np.linalg.norm(t) < 1e-6:
        t = np.cross(d, [1.0, 0, 0])
    return t / np.linalg.norm(t)


def single_bond(d, case: str, formulation: str, scale: float = 1.0, damping: float = 0.3):
    """Simulation of bond A-B along ``d`` with A clamped and B loaded; and its measure."""
    d = np.asarray(d, float) / np.linalg.norm(d)
    t = _transverse(d)
    st = ParticleState(np.array([[0.0, 0, 0], L * d]), radius=R_P, density=RHO)
    sim = Simulation(st, damping=damping)
    sim.add_bonds([0], [1], TimoshenkoBond(E=E, nu=NU, radius=RB, shear_factor=SHEAR_FACTOR,
                                           formulation=formulation, breakable=False))
    sim.fix(0, "all")
    P = LOAD * scale
    if case == "axial":
        sim.add_load(1, force=P * d)
        return sim, lambda u, r: u @ d / scale
    if case == "twist":
        sim.add_load(1, moment=P * d)
        return sim, lambda u, r: r @ d / scale
    if case == "bending":
        sim.fix(1, "translations")
        sim.add_load(1, moment=P * t)
        return sim, lambda u, r: r @ t / scale
    if case == "cantilever":
        sim.add_load(1, force=P * t)
        return sim, lambda u, r: u @ t / scale
    if case == "guided":
        sim.fix(1, "rotations")
        sim.add_load(1, force=P * t)
        return sim, lambda u, r: u @ t / scale
    raise ValueError(f"unknown load case {case!r}")


#: load scale of the dynamic runs. Twist: an axial torque of fixed direction on a free end is
#: Ziegler's non-conservative problem, unstable at any load in a geometrically exact model, so
#: it is checked at a small load; cantilever/guided: rotations of 6.6e-3 rad at full load make
#: geometric non-linearity ~1e-5; bending: the 0.2 rad end rotation with both ends held
#: stretches the bowed axis (co-rotational bowing term, -0.75 % at full load). These are
#: checked at 1/1000 of the load, where the non-linear part is below 1e-8.
DYNAMIC_SCALE = {"axial": 1.0, "twist": 1e-3, "bending": 1e-3, "cantilever": 1e-3,
                 "guided": 1e-3}


def run(n_random: int = 20, dynamic: bool = True, formulations=FORMULATIONS) -> list[Row]:
    """Static and dynamic answers for every load case over all directions (worst kept)."""
    th = theory()
    dirs = directions(n_random)
    rows: list[Row] = []
    for case, ref in th.items():
        worst = 0.0
        worst_val = ref
        for d in dirs:
            sim, measure = single_bond(d, case, "corotational")
            res = sim.solve_static()
            val = measure(res.displacement[1], res.rotation[1])
            if abs(val / ref - 1) >= abs(worst):
                worst, worst_val = val / ref - 1, val
        rows.append(Row("A", f"{case} ({len(dirs)} directions, worst)", "static (linear)",
                        ref, worst_val, 1e-6, THESIS_ERROR, unit=UNITS[case]))
        if not dynamic:
            continue
        for form in formulations:
            worst = 0.0
            worst_val = ref
            for d in dirs:
                sim, measure = single_bond(d, case, form, DYNAMIC_SCALE[case])
                settle(sim, 1e-9)
                val = measure(sim.displacements[1], sim.rotations[1])
                if abs(val / ref - 1) >= abs(worst):
                    worst, worst_val = val / ref - 1, val
            sc = DYNAMIC_SCALE[case]
            rows.append(Row("A", f"{case} ({len(dirs)} dirs, load x{sc:g})",
                            f"dynamic {form}", ref, worst_val, 1e-6, THESIS_ERROR,
                            unit=UNITS[case]))
    return rows


# ----------------------------------------------------------------------------- breakage
BREAK_MODES = ("tension", "compression", "shear", "bending", "direct shear")


def breakage_check(mode: str, formulation: str, margin: float = 1e-9,
                   direction=(0.3, -0.5, 0.8), shear_stress: str = "uniform",
                   ) -> tuple[bool, bool, int]:
    """Deform a single bond to a known stress and set its strength just above / below it.

    Returns ``(held_above, broke_below, recorded_mode)``: the bond must hold with the
    strength ``s (1 + margin)`` and break, in ``mode``, with ``s (1 - margin)``.
    """
    from ..contacts.timoshenko import SHEAR_STRESS
    from ..quaternion import rotvec_to_quat

    tau_factor = SHEAR_STRESS[shear_stress]
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    t = _transverse(d)
    A, I, J = section(RB)
    G = E / (2 * (1 + NU))
    k_ax, k_to = E * A / L, G * J / L
    phi = 12 * E * I * SHEAR_FACTOR / (G * A * L**2)
    k3 = (4 + phi) * E * I / ((1 + phi) * L)
    delta, angle = 1e-6, 1e-6
    if mode == "tension":
        du, rv = delta * d, np.zeros(3)
        stress, strength_index = k_ax * delta / A, 1
    elif mode == "compression":
        du, rv = -delta * d, np.zeros(3)
        stress, strength_index = k_ax * delta / A, 0
    elif mode == "shear":  # pure torsion: tau = T r / J
        du, rv = np.zeros(3), angle * d
        stress, strength_index = k_to * angle * RB / J, 2
    elif mode == "bending":  # end rotation, translations fixed: sigma = M r / I at end B
        du, rv = np.zeros(3), angle * t
        stress, strength_index = k3 * angle * RB / I, 1
        if formulation == "corotational":  # the bowed axis stretches: N = k_ax L/30 2 angle^2
            n_ax = k_ax * L / 30.0 * 2.0 * angle**2
            stress = n_ax / A + (k3 * angle + n_ax * L / 30.0 * 4.0 * angle) * RB / I
    elif mode == "direct shear":  # guided transverse offset: tau = f V / A (tension off)
        du, rv = 1e-8 * t, np.zeros(3)
        k1 = 12 * E * I / ((1 + phi) * L**3)
        stress, strength_index = tau_factor * k1 * 1e-8 / A, 2
    else:
        raise ValueError(mode)
    results = []
    for factor in (1 + margin, 1 - margin):
        means = [np.inf, np.inf, np.inf]
        means[strength_index] = stress * factor
        st = ParticleState(np.array([[0.0, 0, 0], L * d]), radius=R_P, density=RHO)
        law = TimoshenkoBond(E=E, nu=NU, radius=RB, shear_factor=SHEAR_FACTOR,
                             formulation=formulation, strength=tuple(means),
                             shear_stress=shear_stress)
        law.bind(st, [0], [1])
        dt = 1e-9
        law.compute(st, dt, 0, 0.0)  # reference state, no deformation
        st.pos[1] += du
        st.quat[1] = rotvec_to_quat(rv)
        st.vel[1] = du / dt
        st.omega[1] = rv / dt
        law.compute(st, dt, 1, dt)
        results.append((bool(law.intact[0]), int(law.mode[0])))
    expected = {"tension": 2, "compression": 1, "shear": 3, "bending": 2,
                "direct shear": 3}[mode]
    held = results[0][0]
    broke = (not results[1][0]) and results[1][1] == expected
    return held, broke, results[1][1]
