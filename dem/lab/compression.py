"""The uniaxial compression scene (thesis Chapter 4): a bonded specimen between two plates.

The specimen (a :class:`~dem.packing.Packing`, or a saved specimen file) is bonded
by ``eta``/``lam`` with TBBM bonds; two rigid plates (trimesh boxes, steel) touch
its top and bottom and move towards each other, each at ``strain_rate h0 / 2``;
particles touch each other and the plates through Hertz-Mindlin. No gravity, no
damping unless asked. A :class:`~dem.lab.monitor.CompressionMonitor` samples the
test every ``sample_every`` steps; :meth:`CompressionTest.run` steps until a
:class:`~dem.lab.stopping.StopCriteria` fires and returns a
:class:`~dem.lab.result.CompressionResult`.

>>> from dem.lab import BondedMaterial, CompressionTest, StopCriteria, small_cylinder
>>> test = CompressionTest(small_cylinder(cache="specimens"), BondedMaterial.reference())
>>> result = test.run(StopCriteria(post_peak=0.6, max_strain=0.004))
>>> print(result.bulk.table_row())
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..bonding import bond_pairs, create_bonds
from ..contacts.bonded_law import BondedLaw
from ..contacts.edem_bond import EdemBond
from ..contacts.hertz_mindlin import HertzMindlin
from ..contacts.timoshenko import TimoshenkoBond
from ..errors import InputError
from ..io.progress import kernel_count, kernel_report
from ..materials import Interaction, Material, MaterialTable
from ..packing import BoxMould, CylinderMould, Packing, load
from ..registry import lookup
from ..simulation import Simulation
from ..state import ParticleState
from ..validation import check_range
from ..walls import MeshWall
from .monitor import CompressionMonitor, radial_pairs
from .parameters import BondedMaterial
from .result import CompressionResult
from .stopping import StopCriteria

PARTICLE, PLATE = 0, 1  # material indices

#: when the recording of a test takes a frame (besides the first, the last and the peak
#: stress): each time another ``broken`` of all bonds has broken or the stress has moved
#: by ``stress_MPa``, checked ``checks_per_sample`` times per sample of the curve; bond
#: lines in a frame at most every ``bonds_every_samples`` samples (they are most of the
#: file), particle colours, values and cracks in every frame, and the positions again
#: once a particle has moved by ``position_tolerance_radii`` of the smallest radius
RECORD_EVENTS = {"broken": 0.004, "stress_MPa": 3.0, "checks_per_sample": 10,
                 "bonds_every_samples": 30, "position_tolerance_radii": 0.05}


def specimen_area(packing: Packing, area: float | None = None) -> float:
    """Loaded cross-section (m^2): ``pi D^2 / 4`` of a cylinder mould, ``l_x l_y`` of a box."""
    if area is not None:
        return float(check_range("area", area, 0.0, None, low_inclusive=False))
    m = packing.mould
    if isinstance(m, CylinderMould):
        return math.pi * m.diameter**2 / 4.0
    if isinstance(m, BoxMould):
        ext = m.hi - m.lo
        return float(ext[0] * ext[1])
    raise InputError(f"cannot infer the loaded area of a {type(m).__name__}: pass area (m^2)")


def material_table(mat: BondedMaterial) -> MaterialTable:
    """Particles (index 0) and plates (index 1) with their pair coefficients."""
    tab = MaterialTable([Material("particle", mat.E_p, mat.nu_p, mat.density),
                         Material("plate", mat.E_g, mat.nu_g)],
                        default=Interaction(mat.e_pp, mat.mu_pp, mat.mur_pp))
    tab.set_interaction(PARTICLE, PLATE, restitution=mat.e_pg, friction=mat.mu_pg,
                        rolling_friction=0.0)
    return tab


def bond_law(mat: BondedMaterial, mean_length: float | None = None) -> BondedLaw:
    """The bond law of ``mat``: the registered bond law named ``mat.bond_model`` (``"tbbm"``,
    ``"edem"``, ``"parallel_bond"``, a user's ``"module:Class"``...) built by its
    :meth:`~dem.BondedLaw.from_material` for bonds ``mean_length`` (m) long on average
    (laws with stiffness per unit area need it)."""
    cls = lookup("bond", mat.bond_model, "bond_model")
    if mean_length is None:
        mean_length = float("nan")
    return cls.from_material(mat, mean_length)


def set_legacy_strengths(law: EdemBond, mat: BondedMaterial) -> None:
    """The legacy bond's ``sigma_max`` and ``tau_max`` per bond from ``mat``
    (:meth:`dem.contacts.EdemBond.assign_material_strengths`)."""
    law.assign_material_strengths(mat)


def floor_strengths(law: TimoshenkoBond, floor: float = 1e-3) -> int:
    """Raise drawn strengths of exactly 0 Pa (the cap of spec section 4 at high CoV) to
    ``floor`` Pa. Such a bond still breaks at its first load, as it should, but the
    failure test divides stress by strength, which a zero would abort. Returns how many."""
    s = law.strength
    low = s < floor
    s[low] = floor
    return int(np.count_nonzero(low.any(axis=1)))


class CompressionTest:
    """A specimen crushed between two plates along z.

    Parameters
    ----------
    specimen
        A :class:`~dem.packing.Packing` or the path of a saved specimen (``.npz``).
    material
        :class:`~dem.lab.BondedMaterial` (model parameters, ``dt``, strain rate, seed).
    area
        Loaded area (m^2); inferred from a cylinder or box mould when omitted.
    sample_every
        Steps between samples of the curve (>= 1).
    plate_margin
        How far the plates reach beyond the specimen, as a fraction of its width.
    n_pairs
        Pairs of opposite surface particles for the radial strain (thesis: 4).
    record
        Path of a rerun recording (``.rrd``) or None. Frames are taken on events
        (:data:`RECORD_EVENTS`: bonds breaking, the stress moving, its peak, the first
        and last step), or ``record_every`` steps apart when that is given.
    """

    def __init__(self, specimen: Packing | str | Path, material: BondedMaterial | None = None,
                 *, area: float | None = None, sample_every: int = 100,
                 plate_margin: float = 0.25, n_pairs: int = 4, record: str | Path | None = None,
                 record_every: int | None = None):
        self.packing = load(specimen) if isinstance(specimen, str | Path) else specimen
        if not isinstance(self.packing, Packing):
            raise InputError(f"specimen must be a Packing or a specimen file; got {specimen!r}")
        self.material = material or BondedMaterial.reference()
        if not isinstance(self.material, BondedMaterial):
            raise InputError("material must be a dem.lab.BondedMaterial")
        self.area = specimen_area(self.packing, area)
        self.sample_every = int(check_range("sample_every", sample_every, 1, None))
        self.plate_margin = float(check_range("plate_margin", plate_margin, 0.0, 10.0))
        self.n_pairs = int(check_range("n_pairs", n_pairs, 1, 64))
        self.record = None if record is None else Path(record)
        self.record_every = record_every
        self._build()

    # ------------------------------------------------------------------ building
    def _build(self) -> None:
        mat = self.material
        pk = self.packing
        state = ParticleState(pk.positions.copy(), pk.radii.copy(), mat.density,
                              material=PARTICLE)
        sim = Simulation(state, dt=mat.dt, damping=mat.damping)
        pos, r = state.pos, state.radius
        z_top = float(np.max(pos[:, 2] + r))
        z_bot = float(np.min(pos[:, 2] - r))
        self.h0 = z_top - z_bot
        lo = np.min(pos[:, :2] - r[:, None], axis=0)
        hi = np.max(pos[:, :2] + r[:, None], axis=0)
        centre = 0.5 * (lo + hi)
        width = (hi - lo) * (1.0 + 2.0 * self.plate_margin)
        thick = 0.1 * float(np.max(hi - lo))
        v = mat.strain_rate * self.h0 / 2.0  # each plate (m/s)
        self.plate_speed = v
        self.bottom = MeshWall.box((width[0], width[1], thick),
                                   center=(centre[0], centre[1], z_bot - thick / 2),
                                   velocity=(0.0, 0.0, v), material=PLATE, name="bottom_plate")
        self.top = MeshWall.box((width[0], width[1], thick),
                                center=(centre[0], centre[1], z_top + thick / 2),
                                velocity=(0.0, 0.0, -v), material=PLATE, name="top_plate")
        self.contacts = HertzMindlin(material_table(mat), walls=[self.bottom, self.top])
        sim.add_contact_law(self.contacts)
        bi, bj = bond_pairs(pos, r, mat.eta)
        length = float(np.mean(np.linalg.norm(pos[bj] - pos[bi], axis=1))) if bi.size else 1.0
        self.bonds = create_bonds(sim, bond_law(mat, length), mat.eta,
                                  zero_overlap_at_creation=mat.reference_overlap == "creation")
        self.bonds.assign_material_strengths(mat)
        self.pairs = radial_pairs(pos, r, self.n_pairs)
        self.monitor = CompressionMonitor(self.top, self.bottom, z_top, z_bot, self.area,
                                          self.pairs, sim.bond_laws, contacts=self.contacts)
        sim.add_operation(self.monitor, self.sample_every)
        self.sim = sim
        self.n_bonds0 = int(self.bonds.n_bonds)
        self.recorder = None
        self._live_step, self._live_row = -1, {}
        if self.record is not None:
            self.recorder = sim.add_recorder(self._recorder())

    def _recorder(self):
        """The rerun recorder: every ``record_every`` steps if given, else on events
        (``RECORD_EVENTS``) so that the frames follow the crack growth."""
        from ..io import Events, RerunRecorder

        series = {"stress_MPa": lambda s: self.stress_now(s) / 1e6,
                  "strain": self.monitor.strain, "radial_strain": self.monitor.radial_strain}
        look = {"colour_by": "damage", "bonds": "utilisation", "series": series}
        if self.record_every is not None:
            return RerunRecorder(self.record, every=self.record_every, **look)
        ev = RECORD_EVENTS
        events = Events(check_every=max(1, self.sample_every // ev["checks_per_sample"]),
                        broken=ev["broken"], peak="stress_MPa",
                        changes={"stress_MPa": (series["stress_MPa"], ev["stress_MPa"])})
        return RerunRecorder(self.record, events=events,
                             bonds_every=ev["bonds_every_samples"] * self.sample_every,
                             position_tolerance=ev["position_tolerance_radii"]
                             * float(self.sim.state.radius.min()), **look)

    def stress_now(self, sim) -> float:
        """The stress (Pa) at the current step, as :meth:`live` gives it; the cheap
        measure for what checks it often (the recording's events, the peak)."""
        return self.monitor.stress()

    def live(self, sim) -> dict[str, float]:
        """The monitor's measures (stress, strain...) at the current step, without
        adding a sample to the curve; computed once per step."""
        if self._live_step != sim.step_count:
            self._live_row = dict(zip(self.monitor.columns, self.monitor.sample(sim).tolist()))
            self._live_step = sim.step_count
        return self._live_row

    def describe(self) -> list[str]:
        """One line per fact of the scene (particles, bonds, plates, dt, speeds)."""
        st = self.sim.state
        est = self.sim.time_step_estimate()
        return [f"specimen: {st.n} particles, {self.n_bonds0} bonds "
                f"({2 * self.n_bonds0 / st.n:.2f} per particle at eta = {self.material.eta:g}),"
                f" height {1e3 * self.h0:.1f} mm, area {1e6 * self.area:.0f} mm^2",
                f"plates: {self.plate_speed * 1e3:.1f} mm/s each (strain rate "
                f"{self.material.strain_rate:g} /s)",
                f"dt = {self.sim.dt:.2e} s; {est}",
                "pipeline: " + " -> ".join(self.sim.describe())]

    # ------------------------------------------------------------------ running
    def run(self, stop: StopCriteria | None = None, *, chunk: int | None = None,
            progress: Callable[[str], None] | None = None,
            progress_every: float = 10.0) -> CompressionResult:
        """Step until ``stop`` fires; return the :class:`CompressionResult`.

        ``progress`` (e.g. ``print``) gets a status line at most every
        ``progress_every`` seconds of wall-clock time.
        """
        stop = stop or StopCriteria()
        sim = self.sim
        if not self.monitor.rows:
            self.monitor(sim)  # the unloaded sample at step 0
        chunk = chunk or 10 * self.sample_every
        t0 = time.perf_counter()
        last = t0
        start_steps = sim.step_count
        reason = None
        kernels = kernel_count() if progress is not None else None
        while reason is None:
            sim.run(chunk)
            if kernels is not None:  # the first chunk compiles (or loads) the kernels
                line = kernel_report(kernels, time.perf_counter() - t0, chunk)
                kernels = None
                if line is not None:
                    progress(f"  {line}")
            data = self.monitor.arrays()
            wall = time.perf_counter() - t0
            reason = stop.reason(data["strain"], data["stress"], sim.step_count - start_steps,
                                 wall)
            if progress is not None and (time.perf_counter() - last >= progress_every
                                         or reason is not None):
                last = time.perf_counter()
                row = self.monitor.last
                broken = self.n_bonds0 - int(row["bonds_intact"])
                progress(f"  step {sim.step_count:8d}  strain {1e3 * row['strain']:6.3f} e-3  "
                         f"stress {row['stress'] / 1e6:7.2f} MPa  broken "
                         f"{100 * broken / self.n_bonds0:5.2f} %  "
                         f"({(sim.step_count - start_steps) / wall:,.0f} steps/s)")
        wall = time.perf_counter() - t0
        if self.recorder is not None:
            self.recorder.finish(sim)  # the peak frame if held back, and the last step
            self.recorder.close()
        return CompressionResult.from_test(self, reason, wall, sim.step_count - start_steps)
