"""Rerun recorder: particles, bonds, cracks, walls and scalar series on one timeline.

Entities (all under one recording; time lines ``step`` and ``time``):

- ``world/particles``: points with their radii, coloured by displacement, speed or damage;
- ``world/bonds``: intact bonds as line segments, coloured by utilisation (stress over
  strength), stress magnitude, or one colour;
- ``world/cracks``: every broken bond, as a point where and from the frame when it was
  first seen broken, coloured by failure mode (blue compression, red tension, orange shear);
- ``world/walls/<name>``: wall and plate meshes;
- ``series/energy``, ``series/max_speed``, ``series/broken_bonds`` (one line per mode) and
  ``series/<name>`` for each user series; ``events``: a text log (bond failures,
  instabilities, restarts).

A default blueprint lays these out (3D view beside the plots), so a recording opens
ready to read: ``rerun run.rrd``.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from ..errors import InputError
from .base import Recorder
from .colours import INTACT_COLOUR, MODE_COLOURS, RunningRange, colourise
from .fields import (
    bond_stress_magnitude,
    bond_utilisation,
    displacement_magnitude,
    headline,
    particle_damage,
    speed,
    walls,
)

PARTICLE_COLOURS = ("displacement", "speed", "damage", "none")
BOND_COLOURS = ("utilisation", "stress", "intact", "none")
_MODE_NAMES = ("compression", "tension", "shear")


class RerunRecorder(Recorder):
    """Stream a simulation to a rerun ``.rrd`` file and/or a live viewer.

    Parameters
    ----------
    path
        ``.rrd`` file to write (``None`` for a live viewer or memory only).
    spawn
        Start a rerun viewer and stream to it live.
    memory
        Keep the recording in memory (``recorder.stream.notebook_show()`` in Jupyter).
    colour_by
        Particle colour: ``"displacement"`` (m), ``"speed"`` (m/s), ``"damage"`` (0-1,
        ``1 - B/B0``) or ``"none"``.
    colour_range
        Fixed ``(low, high)`` for the particle colours; default: widens as the run goes.
    bonds
        Bond colour: ``"utilisation"`` (largest stress/strength ratio, 0-1), ``"stress"``
        (Pa), ``"intact"`` (one colour) or ``"none"`` (no bond lines).
    series
        Extra scalar series ``name -> func(sim) -> float`` (stress, strain...).
    every, interval, initial
        Schedule, see :class:`~dem.io.base.Recorder` (default every 100 steps).
    application_id, recording_id
        Rerun identifiers; files with the same recording id merge in the viewer.
    """

    def __init__(self, path: str | os.PathLike | None = None, *, spawn: bool = False,
                 memory: bool = False, colour_by: str = "displacement",
                 colour_range: tuple[float, float] | None = None, bonds: str = "utilisation",
                 series: Mapping[str, Callable[..., float]] | None = None,
                 every: int | None = None, interval: float | None = None, initial: bool = True,
                 application_id: str = "dem", recording_id: str | None = None):
        super().__init__(every=every, interval=interval, initial=initial)
        if colour_by not in PARTICLE_COLOURS:
            raise InputError(f"colour_by = {colour_by!r} is not one of {PARTICLE_COLOURS}")
        if bonds not in BOND_COLOURS:
            raise InputError(f"bonds = {bonds!r} is not one of {BOND_COLOURS}")
        if path is None and not spawn and not memory:
            raise InputError("RerunRecorder needs a path, spawn=True or memory=True")
        if path is not None and Path(path).suffix != ".rrd":
            raise InputError(f"rerun recording {str(path)!r} must end in .rrd")
        self.path = None if path is None else Path(path)
        self.spawn = spawn
        self.memory = memory
        self.colour_by = colour_by
        self.range = RunningRange(colour_range)
        self.bond_colour = bonds
        self.bond_range = RunningRange((0.0, 1.0) if bonds == "utilisation" else None)
        self.series = dict(series or {})
        self.application_id = application_id
        self.recording_id = recording_id or str(uuid.uuid4())
        self.stream = None
        self._memory = None
        self._crack_pos: np.ndarray | None = None
        self._broken_seen: np.ndarray | None = None
        self._wall_cache: dict[str, np.ndarray] = {}
        self._last_pos: np.ndarray | None = None

    # ------------------------------------------------------------------ stream
    def _open(self, sim) -> None:
        import rerun as rr

        rec = rr.RecordingStream(self.application_id, recording_id=self.recording_id)
        bp = self.blueprint()
        if self.memory:
            self._memory = rec.memory_recording()
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.spawn:
            rec.spawn(default_blueprint=bp)
            if self.path is not None:
                rec.set_sinks(rr.FileSink(str(self.path)), rr.GrpcSink())
                rec.send_blueprint(bp)
        elif self.path is not None:
            rec.save(self.path, default_blueprint=bp)
        self.stream = rec
        self._log_static(sim)

    def blueprint(self):
        """The default viewer layout: the specimen in 3D beside the time series."""
        import rerun.blueprint as rrb

        plots = [rrb.TimeSeriesView(origin="/series/broken_bonds", name="Broken bonds"),
                 rrb.TimeSeriesView(origin="/series/energy", name="Kinetic energy (J)")]
        plots += [rrb.TimeSeriesView(origin=f"/series/{name}", name=name)
                  for name in self.series]
        plots.append(rrb.TextLogView(origin="/events", name="Events"))
        return rrb.Blueprint(
            rrb.Horizontal(rrb.Spatial3DView(origin="/world", name="Specimen"),
                           rrb.Vertical(*plots), column_shares=[3, 2]),
            rrb.TimePanel(state="expanded"), collapse_panels=False)

    def _log_header(self, sim) -> None:
        import rerun as rr

        nb = sum(law.n_bonds for law in sim.bond_laws)
        self.stream.log("events", rr.TextLog(
            f"{sim.state.n} particles, {nb} bonds, dt = {sim.dt:.3e} s; "
            f"stages: {', '.join(sim.describe())}", level="INFO"))

    def _log_static(self, sim) -> None:
        import rerun as rr

        rec = self.stream
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("world/particles", rr.Points3D.from_fields(radii=sim.state.radius.astype(
            np.float32)), static=True)
        rec.log("series/broken_bonds", rr.SeriesLines(
            names=list(_MODE_NAMES), colors=MODE_COLOURS[1:4]), static=True)
        rec.log("series/energy", rr.SeriesLines(names=["kinetic"]), static=True)
        rec.log("series/max_speed", rr.SeriesLines(names=["fastest particle (m/s)"]),
                static=True)

    # ------------------------------------------------------------------ frames
    def record(self, sim) -> None:
        import rerun as rr

        opened = self.stream is None
        if opened:
            self._open(sim)
        rec = self.stream
        st = sim.state
        rec.set_time("step", sequence=int(sim.step_count))
        rec.set_time("time", duration=float(sim.time))
        if opened:
            self._log_header(sim)
        with np.errstate(over="ignore", invalid="ignore"):  # a run blowing up still records
            pos = st.pos.astype(np.float32)
            cols = self._particle_colours(sim)
        if cols is None:
            rec.log("world/particles", rr.Points3D.from_fields(positions=pos))
        else:
            rec.log("world/particles", rr.Points3D.from_fields(positions=pos, colors=cols))
        self._last_pos = st.pos.copy()
        if sim.bond_laws:
            with np.errstate(over="ignore", invalid="ignore"):
                self._log_bonds(sim, pos)
        for name, verts, faces in walls(sim):
            old = self._wall_cache.get(name)
            if old is None or old.shape != verts.shape or not np.array_equal(old, verts):
                rec.log(f"world/walls/{name}", rr.Mesh3D(
                    vertex_positions=verts.astype(np.float32), triangle_indices=faces,
                    albedo_factor=[170, 170, 190, 120]))
                self._wall_cache[name] = verts.copy()
        head = headline(sim)
        rec.log("series/energy", rr.Scalars(head["kinetic_energy"]))
        rec.log("series/max_speed", rr.Scalars(head["max_speed"]))
        rec.log("series/broken_bonds", rr.Scalars(
            [head[f"broken_{m}"] for m in _MODE_NAMES]))
        for name, fn in self.series.items():
            rec.log(f"series/{name}", rr.Scalars(float(fn(sim))))

    def _particle_colours(self, sim) -> np.ndarray | None:
        if self.colour_by == "none":
            return None
        if self.colour_by == "displacement":
            v = displacement_magnitude(sim)
        elif self.colour_by == "speed":
            v = speed(sim)
        else:
            i, j, intact = self._bond_ends(sim)
            v = particle_damage(sim.state.n, i, j, intact)
            return colourise(v, 0.0, 1.0, "magma_r")
        lo, hi = self.range.update(v)
        return colourise(v, lo, hi)

    def _bond_ends(self, sim) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        laws = sim.bond_laws
        if not hasattr(self, "_bi") or self._bi.size != sum(law.n_bonds for law in laws):
            self._bi = np.concatenate([law.i for law in laws]) if laws else np.zeros(0, int)
            self._bj = np.concatenate([law.j for law in laws]) if laws else np.zeros(0, int)
        intact = np.concatenate([law.intact for law in laws]) if laws else np.zeros(0, bool)
        return self._bi, self._bj, intact

    def _log_bonds(self, sim, pos: np.ndarray) -> None:
        import rerun as rr

        rec = self.stream
        laws = sim.bond_laws
        i, j, intact = self._bond_ends(sim)
        if self.bond_colour != "none":
            live = np.flatnonzero(intact)
            cols = self._bond_colours(laws, live)
            rec.log("world/bonds", rr.LineStrips3D.from_fields(
                strips=segments_array(pos[i[live]], pos[j[live]]), colors=cols))
        # cracks: where each bond was first seen broken
        if self._broken_seen is None or self._broken_seen.size != intact.size:
            self._broken_seen = np.zeros(intact.size, bool)
            self._crack_pos = np.zeros((intact.size, 3), np.float32)
            self._rb = np.concatenate([getattr(law, "rb", np.full(law.n_bonds, np.nan))
                                       for law in laws]).astype(np.float32)
        new = ~intact & ~self._broken_seen
        if new.any():
            self._crack_pos[new] = 0.5 * (pos[i[new]] + pos[j[new]])
            self._broken_seen |= new
            modes = np.concatenate([law.mode for law in laws]).astype(np.intp)
            gone = np.flatnonzero(self._broken_seen)
            radii = self._rb[gone]
            radii = np.where(np.isfinite(radii), radii, 0.5 * sim.state.radius.min())
            rec.log("world/cracks", rr.Points3D(self._crack_pos[gone], radii=radii,
                                                colors=MODE_COLOURS[np.clip(modes[gone], 0, 4)]))
            counts = np.bincount(modes[new], minlength=5)
            parts = ", ".join(f"{counts[k]} {n}" for k, n in enumerate(_MODE_NAMES, 1)
                              if counts[k])
            rec.log("events", rr.TextLog(f"{int(new.sum())} bonds broke ({parts}); "
                                         f"{gone.size} broken in all", level="INFO"))

    def _bond_colours(self, laws, live: np.ndarray) -> np.ndarray:
        if self.bond_colour == "intact":
            return INTACT_COLOUR
        fn = bond_utilisation if self.bond_colour == "utilisation" else bond_stress_magnitude
        parts = []
        for law in laws:
            v = fn(law)
            if v is None and self.bond_colour == "utilisation":
                v = bond_stress_magnitude(law)
                if v is not None:  # unbreakable bonds: stress relative to the largest
                    m = float(np.max(v)) if v.size else 0.0
                    v = v / m if m > 0 else v
            parts.append(np.zeros(law.n_bonds) if v is None else v)
        v = np.concatenate(parts)[live]
        lo, hi = self.bond_range.update(v)
        return colourise(v, lo, hi, "turbo")

    # ------------------------------------------------------------------ lifecycle
    def resume(self, step: int) -> None:
        """Continue a recording after a restart: a new file ``<stem>.from<step>.rrd`` with
        the same recording id, so the viewer merges both (``rerun out/*.rrd``)."""
        super().resume(step)
        if self.path is not None and self.path.exists():
            try:
                from rerun.chunk import RrdReader

                self.recording_id = RrdReader(self.path).recordings()[0].recording_id
            except Exception:  # noqa: BLE001 - an unreadable file just gets a new id
                pass
            self.path = self.path.with_name(f"{self.path.stem}.from{int(step):010d}.rrd")

    def note(self, text: str, level: str = "INFO") -> None:
        """Add a line to the ``events`` log at the current time."""
        import rerun as rr

        if self.stream is not None:
            self.stream.log("events", rr.TextLog(text, level=level))

    def abort(self, sim, error: Exception) -> None:
        """Log the instability (message, and the particles involved in red) and flush."""
        import rerun as rr

        if self.stream is not None:
            rec = self.stream
            rec.set_time("step", sequence=int(sim.step_count))
            rec.set_time("time", duration=float(sim.time))
            rec.log("events", rr.TextLog(str(error), level="ERROR"))
            ids = np.asarray(getattr(error, "particles", ()), dtype=np.intp)
            if ids.size and self._last_pos is not None:
                r = sim.state.radius[ids] * 1.5
                with np.errstate(over="ignore", invalid="ignore"):  # far beyond float32
                    where = self._last_pos[ids].astype(np.float32)
                rec.log("world/unstable", rr.Points3D(where, radii=r, colors=[255, 0, 0]))
        self.flush()

    def flush(self) -> None:
        if self.stream is not None:
            self.stream.flush()

    def close(self) -> None:
        if not self.closed:
            super().close()
            if self.stream is not None and self.path is not None:
                self.stream.disconnect()  # finishes the file (footer)


def segments_array(a: np.ndarray, b: np.ndarray):
    """Line segments ``a[k] -> b[k]`` as rerun's LineStrip3D arrow array, built without a
    Python loop over segments (rerun's own conversion loops over strips)."""
    import pyarrow as pa
    from rerun.components import LineStrip3DBatch

    typ = LineStrip3DBatch._ARROW_DATATYPE
    n = a.shape[0]
    flat = np.stack([a, b], axis=1).astype(np.float32, copy=False).reshape(-1)
    inner = pa.FixedSizeListArray.from_arrays(pa.array(flat, type=pa.float32()),
                                              type=typ.value_type)
    offsets = pa.array(np.arange(0, 2 * n + 1, 2, dtype=np.int32))
    return pa.ListArray.from_arrays(offsets, inner, type=typ)
