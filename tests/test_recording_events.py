"""Event-scheduled recorders (dem.io.Events): frames when a scalar moves, bonds break and
at a peak; the rerun recording's scalar components read back through rerun's dataframe
API."""

from __future__ import annotations

import numpy as np
import pytest
from _io_scenes import cantilever

from dem.errors import InputError
from dem.io import Events, RerunRecorder
from dem.io.base import Recorder
from dem.io.fields import particle_damage


def tent(sim) -> float:
    """A scalar that rises by 1 per step to 430 at step 430, then falls."""
    s = sim.step_count
    return float(s if s <= 430 else 860 - s)


class Frames(Recorder):
    """Keeps (step, value) of each frame; can hold a frame back (``capture``)."""

    def __init__(self, fn, holds: bool = True, **kw):
        super().__init__(**kw)
        self.fn, self.holds = fn, holds
        self.steps: list[int] = []
        self.values: list[float] = []

    def record(self, sim) -> None:
        self.steps.append(sim.step_count)
        self.values.append(self.fn(sim))

    def capture(self, sim, key: bool = False):
        return (sim.step_count, self.fn(sim)) if self.holds else None

    def record_frame(self, frame) -> None:
        self.steps.append(frame[0])
        self.values.append(frame[1])


def test_frames_when_the_scalar_moves_and_at_its_peak():
    sim = cantilever(breakable=False)
    ev = Events(check_every=10, changes={"v": (tent, 100.0)}, peak="v")
    rec = sim.add_recorder(Frames(tent, events=ev))
    sim.run(1000)
    rec.finish(sim)
    # moved by 100 from the last frame: 100 ... 400, then 560 (300 against 400) ... 960;
    # the peak (430) is held until the value is 100 below it (step 530) and written then;
    # the last step (1000) by finish
    assert rec.steps == [0, 100, 200, 300, 400, 430, 560, 660, 760, 860, 960, 1000]
    assert rec.values[5] == 430.0
    assert ("peak of v" in dict(ev.log).get(430, "")) and dict(ev.log)[0] == "first step"


def test_a_recorder_that_cannot_hold_frames_writes_the_one_after_the_peak():
    sim = cantilever(breakable=False)
    ev = Events(check_every=10, changes={"v": (tent, 100.0)}, peak="v")
    rec = sim.add_recorder(Frames(tent, holds=False, events=ev))
    sim.run(700)
    assert rec.steps == [0, 100, 200, 300, 400, 530, 630]  # 530 is the new reference


def broken(sim) -> float:
    return float(sum(law.n_bonds - np.count_nonzero(law.intact) for law in sim.bond_laws))


def test_frames_each_time_a_fraction_of_the_bonds_has_broken():
    sim = cantilever()
    checks: list[tuple[int, float]] = []
    sim.add_operation(lambda s: checks.append((s.step_count, broken(s))), every=10)
    ev = Events(check_every=10, broken=0.1)  # 20 bonds: a frame per 2 more broken
    rec = sim.add_recorder(Frames(broken, events=ev))
    sim.run(5000)
    assert broken(sim) >= 3, "the test needs a few bonds to break"
    expected, ref = [0], 0.0
    for step, b in checks:
        if b - ref >= 2.0:
            expected.append(step)
            ref = b
    assert rec.steps == expected
    assert all(b - a >= 2 for a, b in zip(rec.values, rec.values[1:]))


def test_bad_event_settings_are_named():
    with pytest.raises(InputError, match="broken"):
        Events(broken=0.0)
    with pytest.raises(InputError, match="amount"):
        Events(changes={"v": (tent, -1.0)})
    with pytest.raises(InputError, match="peak"):
        Events(changes={"v": (tent, 1.0)}, peak="w")
    with pytest.raises(InputError, match="check_every"):
        Events(broken=0.1, check_every=0)
    with pytest.raises(InputError, match="needs"):
        Events()
    with pytest.raises(InputError, match="not both"):
        Frames(tent, events=Events(broken=0.1), every=5)


def _table(path, contents):
    """The recording at ``path`` as an arrow table indexed by step (rerun dataframe API)."""
    pytest.importorskip("datafusion", reason="rerun's dataframe API needs datafusion "
                                             "(installed by the dev extra)")
    from rerun.chunk import RrdReader

    store = RrdReader(path).store().stream().collect()
    return store.reader(index="step", contents=contents).to_arrow_table()


def test_recording_holds_the_fields_as_values_and_cracks_by_mode(tmp_path):
    sim = cantilever()
    path = tmp_path / "events.rrd"
    rec = sim.add_recorder(RerunRecorder(path, colour_by="damage",
                                         events=Events(check_every=50, broken=0.1,
                                                       every=1000)))
    sim.run(5000)
    rec.finish(sim)
    rec.close()
    law = sim.bond_laws[0]
    assert (~law.intact).sum() >= 3
    t = _table(path, ["/world/particles", "/world/bonds", "/series/damage"])
    steps = t.column("step").to_pylist()
    last = steps.index(sim.step_count)
    dmg = np.array(t.column("/world/particles:damage").to_pylist()[last])
    np.testing.assert_allclose(dmg, particle_damage(sim.state.n, law.i, law.j, law.intact),
                               atol=1e-7)
    speed = np.array(t.column("/world/particles:speed").to_pylist()[last])
    np.testing.assert_allclose(speed, np.linalg.norm(sim.state.vel, axis=1), rtol=1e-6)
    disp = np.array(t.column("/world/particles:displacement").to_pylist()[last])
    np.testing.assert_allclose(disp, np.linalg.norm(sim.state.pos - sim.state.pos0, axis=1),
                               rtol=1e-6, atol=1e-12)
    # bond values line up with the drawn bonds: intact ones, by bond index
    ids = np.array(t.column("/world/bonds:bond").to_pylist()[last])
    np.testing.assert_array_equal(ids, np.flatnonzero(law.intact))
    stress = law.stresses()[ids]
    for k, mode in enumerate(("tension", "compression", "shear")):
        got = np.array(t.column(f"/world/bonds:stress_{mode}_Pa").to_pylist()[last])
        np.testing.assert_allclose(got, stress[:, k], rtol=1e-6, atol=1e-3 * stress.max())
    util = np.array(t.column("/world/bonds:utilisation").to_pylist()[last])
    assert util.shape == ids.shape and np.all((util >= 0) & (util <= 1.0 + 1e-6))
    mean_max = t.column("/series/damage:Scalars:scalars").to_pylist()[last]
    assert mean_max == pytest.approx([dmg.mean(), dmg.max()], rel=1e-6)
    # every broken bond is one crack point, under its mode, with its break step
    cracks = _table(path, ["/world/cracks/**"])
    seen: dict[int, tuple[str, int]] = {}
    for name in cracks.column_names:
        if name.endswith(":bond"):
            entity = name.split(":")[0]
            mode = entity.split("/")[3]
            for bonds, br in zip(cracks.column(name).to_pylist(),
                                 cracks.column(f"{entity}:break_step").to_pylist()):
                for b, s in zip(bonds or [], br or []):
                    seen[b] = (mode, s)
    gone = np.flatnonzero(~law.intact)
    assert sorted(seen) == gone.tolist()
    names = {1: "compression", 2: "tension", 3: "shear"}
    for b in gone:
        assert seen[b] == (names[int(law.mode[b])], int(law.break_step[b]))


def test_legend_and_blueprint_travel_with_the_recording(tmp_path):
    from rerun.chunk import RrdReader

    sim = cantilever()
    path = tmp_path / "legend.rrd"
    rec = sim.add_recorder(RerunRecorder(path, every=500, colour_by="displacement"))
    sim.run(1000)
    rec.close()
    t = _table(path, ["/legend/**"])
    text = [v for v in t.column("/legend:TextDocument:text").to_pylist() if v][-1]
    text = text[0] if isinstance(text, list) else text
    assert "particles: displacement (m) from 0 to" in text and "tension red" in text
    entities = {ch.entity_path for ch in RrdReader(path).stream()}
    assert {"/legend/particles", "/legend/bonds"} <= entities
    assert RrdReader(path).blueprints()


@pytest.mark.slow
def test_compression_recording_follows_the_failure(tmp_path):
    from dem.lab import BondedMaterial, CompressionTest, StopCriteria
    from dem.packing import CollectiveRearrangement, CylinderMould

    specimen = CollectiveRearrangement(r_min=1.0e-3, r_max=2.0e-3).pack(
        CylinderMould(0.02, 0.04), seed=3)
    path = tmp_path / "compress.rrd"
    test = CompressionTest(specimen, BondedMaterial.reference(dt=2e-7, strain_rate=5.0),
                           sample_every=50, record=path)
    res = test.run(StopCriteria(post_peak=0.6, max_strain=0.006))
    t = _table(path, ["/series/stress_MPa"])
    steps = np.array(t.column("step").to_pylist())
    stress = np.array([v[0] for v in t.column("/series/stress_MPa:Scalars:scalars")
                       .to_pylist()])[np.argsort(steps)]
    steps = np.sort(steps)
    k = int(np.argmax(stress))
    events = test.recorder.schedule
    # the highest frame is the highest value seen at any check (held, or an event frame
    # written at that very step)
    assert stress[k] == pytest.approx(events.best, rel=1e-12)
    assert steps[k] == events.best_step
    # checked 10 times per sample: the peak frame is at least the sampled f_c
    assert stress[k] >= res.bulk.f_c / 1e6 - 1e-9
    before = np.flatnonzero(stress[:k] < 0.9 * stress[k])[-1]
    after = k + np.flatnonzero(stress[k:] < 0.8 * stress[k])[0]
    assert after - before - 1 >= 10, "frames follow the crack growth round the peak"
    assert steps[0] == 0 and steps[-1] == test.sim.step_count
