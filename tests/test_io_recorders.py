"""Rerun, CSV and VTK recorders: what they write can be read back."""

from __future__ import annotations

import io

import meshio
import numpy as np
import pytest
from _io_scenes import cantilever
from rerun.chunk import RrdReader

import dem
from dem.errors import InputError
from dem.io import (
    CsvRecorder,
    Progress,
    RerunRecorder,
    StabilityGuard,
    VtkRecorder,
    read_csv,
    read_pvd,
)
from dem.io.base import Schedule


def _rrd_index(path) -> dict[str, dict]:
    """entity -> {"steps": sorted steps, "static": bool, "columns": set of column names}"""
    out: dict[str, dict] = {}
    for ch in RrdReader(path).stream():
        e = out.setdefault(ch.entity_path, {"steps": set(), "static": False, "columns": set()})
        rb = ch.to_record_batch()
        e["columns"] |= set(rb.schema.names)
        if ch.is_static:
            e["static"] = True
        if "step" in rb.schema.names:
            e["steps"] |= set(rb.column("step").to_pylist())
    return out


def test_rerun_recording_has_entities_and_time_points(tmp_path):
    sim = cantilever()
    rec = sim.add_recorder(RerunRecorder(tmp_path / "run.rrd", every=500, colour_by="damage",
                                         series={"tip_uy": lambda s: s.displacements[-1, 1]}))
    sim.run(5000)
    rec.close()
    assert (~sim.bond_intact).any()
    idx = _rrd_index(tmp_path / "run.rrd")
    frames = set(range(0, 5001, 500))
    for entity in ("/world/particles", "/world/bonds", "/series/energy", "/series/max_speed",
                   "/series/broken_bonds", "/series/tip_uy"):
        assert idx[entity]["steps"] == frames, entity
    assert "Points3D:positions" in idx["/world/particles"]["columns"]
    assert "Points3D:radii" in idx["/world/particles"]["columns"] and \
        idx["/world/particles"]["static"]
    assert "LineStrips3D:strips" in idx["/world/bonds"]["columns"]
    # cracks appear at the frames where bonds were first seen broken
    first_break = int(sim.bond_laws[0].break_step[~sim.bond_intact].min())
    crack_steps = set().union(*(e["steps"] for name, e in idx.items()
                                if name.startswith("/world/cracks/")))
    assert min(crack_steps) == -(-first_break // 500) * 500
    assert "time" in idx["/world/particles"]["columns"]
    assert "/events" in idx
    reader = RrdReader(tmp_path / "run.rrd")
    assert reader.blueprints(), "a default blueprint travels with the recording"
    assert reader.recordings()[0].recording_id == rec.recording_id


def test_rerun_frames_by_simulated_time(tmp_path):
    sim = cantilever(breakable=False)
    interval = 50 * sim.dt
    rec = sim.add_recorder(RerunRecorder(tmp_path / "t.rrd", interval=interval,
                                         bonds="intact", colour_by="speed"))
    sim.run(200)
    rec.close()
    assert _rrd_index(tmp_path / "t.rrd")["/world/particles"]["steps"] == {0, 50, 100, 150,
                                                                            200}


def test_csv_reads_back_exactly(tmp_path):
    sim = cantilever()
    csv = sim.add_recorder(CsvRecorder(tmp_path / "out" / "series.csv", every=100,
                                       series={"tip_uy": lambda s: s.displacements[-1, 1]}))
    tips = []
    sim.add_operation(lambda s: tips.append(s.displacements[-1, 1]), every=100)
    sim.run(3000)
    csv.close()
    data = read_csv(tmp_path / "out" / "series.csv")
    np.testing.assert_array_equal(data["step"], np.arange(0, 3001, 100))
    np.testing.assert_array_equal(data["tip_uy"][1:], tips)  # 17 digits: exact
    assert data["time"][-1] == sim.time
    broken = data["broken_compression"] + data["broken_tension"] + data["broken_shear"]
    assert broken[-1] == np.count_nonzero(~sim.bond_intact)
    assert np.all(np.diff(broken) >= 0)
    assert data["bonds_intact"][0] == 20


def test_vtk_reads_back_in_meshio(tmp_path):
    sim = cantilever()
    vtk = sim.add_recorder(VtkRecorder(tmp_path, every=1000))
    sim.run(4000)
    vtk.close()
    entries = read_pvd(tmp_path / "particles.pvd")
    assert [e[1] for e in entries] == [0, 1000, 2000, 3000, 4000]
    assert entries[-1][0] == pytest.approx(sim.time)
    m = meshio.read(tmp_path / entries[-1][2])
    np.testing.assert_allclose(m.points, sim.state.pos)
    np.testing.assert_allclose(m.point_data["velocity"], sim.state.vel)
    np.testing.assert_allclose(m.point_data["radius"], sim.state.radius)
    dmg = m.point_data["damage"]
    assert dmg.shape == (21,) and dmg.max() > 0 and dmg.min() >= 0
    b = meshio.read(tmp_path / "bonds_0000004000.vtu")
    assert len(b.cells_dict["line"]) == np.count_nonzero(sim.bond_intact)
    assert set(b.cell_data) >= {"utilisation", "axial_force", "tensile_stress"}
    c = meshio.read(tmp_path / "cracks_0000004000.vtu")
    assert len(c.points) == np.count_nonzero(~sim.bond_intact)
    assert set(np.unique(c.point_data["mode"])) <= {1, 2, 3}


def test_schedule_validation():
    with pytest.raises(InputError, match="not both"):
        Schedule(every=10, interval=1e-3)
    with pytest.raises(InputError, match=r"every = 0 is outside the allowed range \[1, inf\)"):
        Schedule(every=0)
    with pytest.raises(InputError, match=r"interval = -1 is outside the allowed range"):
        Schedule(interval=-1.0)
    with pytest.raises(InputError, match="must end in .rrd"):
        RerunRecorder("x.txt")
    with pytest.raises(InputError, match="colour_by = 'colour'"):
        RerunRecorder("x.rrd", colour_by="colour")


def test_progress_lines_in_a_log_quiet_when_asked_and_informative_when_forced():
    quiet = io.StringIO()
    log = io.StringIO()  # not a terminal: a line every log_every seconds
    loud = io.StringIO()
    sim = cantilever(breakable=False)
    sim.add_recorder(Progress(1000, stream=quiet, every=100, log_every=0))
    sim.add_recorder(Progress(1000, stream=log, every=100, log_every=1e9))
    p = sim.add_recorder(Progress(1000, stream=loud, every=250, refresh=0.0, force=True,
                                  figures={"tip uy": lambda s: s.displacements[-1, 1]}))
    sim.run(1000)
    p.close()
    assert quiet.getvalue() == ""
    logged = [ln for ln in log.getvalue().splitlines() if "numba kernels" not in ln]
    assert len(logged) == 2 and "step 0/1000" in logged[0] and "step 1000/1000" in logged[1]
    lines = [ln for ln in loud.getvalue().splitlines() if "numba kernels" not in ln]
    assert len(lines) == 5 and "100.0%" in lines[-1] and "step 1000/1000" in lines[-1]
    assert "steps/s" in lines[-1] and "left" in lines[-1] and "broken 0" in lines[-1]
    assert "tip uy" in lines[-1]


@pytest.mark.parametrize("guarded", [True, False])
def test_unstable_run_keeps_what_was_recorded(tmp_path, guarded, recwarn):
    sim = cantilever(breakable=False)
    sim.dt = 3 * sim.dt  # above the critical step
    sim.allow_unstable_dt = True
    if guarded:
        StabilityGuard(fraction=0.5).attach(sim)
    csv = sim.add_recorder(CsvRecorder(tmp_path / "s.csv", every=5))
    rrd = sim.add_recorder(RerunRecorder(tmp_path / "u.rrd", every=5))
    with pytest.raises(dem.InstabilityError) as err:
        sim.run(100_000)
    e = err.value
    assert e.step == sim.step_count < 100_000
    assert f"step {e.step}" in str(e) and ("Reduce dt" in str(e) or "reduce dt" in str(e))
    if guarded:  # caught while still finite: names the particles and how far they moved
        assert e.particles and "of their radius in one step" in str(e)
        assert np.isfinite(sim.state.pos).all()
    data = read_csv(tmp_path / "s.csv")  # flushed though never closed
    assert data["step"][-1] == 5 * ((e.step - 1) // 5)
    rrd.close()
    idx = _rrd_index(tmp_path / "u.rrd")
    assert e.step in idx["/events"]["steps"]
    if guarded:
        assert "/world/unstable" in idx
    # values beyond float32 are recorded as they are (inf), without numpy's cast warning
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
    del csv
