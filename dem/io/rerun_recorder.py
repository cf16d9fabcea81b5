"""Rerun recorder: particles, bonds, cracks, walls and scalar series on one timeline.

Entities (all under one recording; time lines ``step`` and ``time``):

- ``world/particles``: points with their radii, coloured by displacement, speed or
  damage, and the values ``damage``, ``speed`` (m/s), ``displacement`` (m) per particle;
- ``world/bonds``: intact bonds as line segments, coloured by utilisation (stress over
  strength), stress magnitude, or one colour, and the values ``bond`` (index),
  ``utilisation``, ``stress_tension_Pa``, ``stress_compression_Pa``, ``stress_shear_Pa``;
- ``world/cracks/<mode>/step<N>``: the bonds first seen broken at frame N, as points at
  their midpoints, coloured by failure mode (blue compression, red tension, orange
  shear), with ``bond`` and ``break_step``: each logged once, so a mode or a range of
  frames can be hidden in the viewer;
- ``world/walls/<name>``: wall and plate meshes;
- ``series/energy``, ``series/max_speed``, ``series/broken_bonds`` (one line per mode),
  ``series/damage`` and ``series/utilisation`` (mean and largest),
  ``series/bond_stress_MPa`` (largest per mode) and ``series/<name>`` for each user
  series; ``events``: a text log (bond failures, instabilities, restarts);
- ``legend`` (what each colour means, with the current range) and ``legend/particles``,
  ``legend/bonds`` (the colour scales as strips).

A default blueprint lays these out (3D view and legend beside the plots), so a
recording opens ready to read: ``rerun run.rrd``. The values can be queried with
rerun's dataframe API (docs/io.md).
"""

from __future__ import annotations

import errno
import os
import shutil
import threading
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from ..errors import InputError, OutputWriteError
from ..validation import check_range
from .base import Recorder
from .colours import INTACT_COLOUR, MODE_COLOURS, RunningRange, colourise, lut
from .fields import (
    bond_stresses,
    bond_utilisation,
    headline_of,
    particle_damage,
    walls,
)

PARTICLE_COLOURS = ("displacement", "speed", "damage", "none")
BOND_COLOURS = ("utilisation", "stress", "intact", "none")
#: the per-bond stress components logged beside the bond lines (Pa)
STRESS_MODES = ("tension", "compression", "shear")
_MODE_NAMES = ("compression", "tension", "shear")
_MODE_COLOUR_NAMES = ("blue", "red", "orange")


def bond_values(laws) -> tuple[np.ndarray, np.ndarray]:
    """Utilisation (0-1; for unbreakable bonds the stress over the largest stress) and
    the peak tensile, compressive and shear stress (Pa, (n, 3)) of every bond of
    ``laws``, concatenated; zeros where a law reports no stresses. A law reporting a
    normal (tension positive) and a shear stress gives tension and compression from the
    sign of the normal one."""
    utils, stresses = [], []
    for law in laws:
        s = bond_stresses(law)
        n = law.n_bonds
        if s is None:
            s3 = np.zeros((n, 3))
        elif s.shape[1] == 2:
            s3 = np.column_stack([np.maximum(s[:, 0], 0.0), np.maximum(-s[:, 0], 0.0), s[:, 1]])
        else:
            s3 = s
        u = None if s is None else bond_utilisation(law, s)
        if u is None:
            m = float(np.max(s3)) if s3.size else 0.0
            with np.errstate(invalid="ignore"):  # a run blowing up: inf / inf
                u = s3.max(axis=1) / m if m > 0 else np.zeros(n)
        utils.append(u)
        stresses.append(s3)
    if not utils:
        return np.zeros(0), np.zeros((0, 3))
    return np.concatenate(utils), np.concatenate(stresses)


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
    every, interval, initial, events
        Schedule, see :class:`~dem.io.base.Recorder` (default every 100 steps);
        ``events`` (:class:`~dem.io.events.Events`) records when bonds break or a series
        moves, and at its peak.
    bonds_every
        Log the bond lines and their values at most every ``bonds_every`` steps (and at
        the first and last frame); ``None``: every frame. Bonds are most of a
        frame's size; particle colours, values and cracks are in every frame.
    position_tolerance
        Log the particle positions again only when one has moved by more than this (m)
        since they were last logged (default 0: when any moved at all).
    application_id, recording_id
        Rerun identifiers; files with the same recording id merge in the viewer.
    """

    #: longest wait (s) for the sink to write out what was logged, at a flush or close
    flush_timeout: float = 20.0

    def __init__(self, path: str | os.PathLike | None = None, *, spawn: bool = False,
                 memory: bool = False, colour_by: str = "displacement",
                 colour_range: tuple[float, float] | None = None, bonds: str = "utilisation",
                 series: Mapping[str, Callable[..., float]] | None = None,
                 every: int | None = None, interval: float | None = None, initial: bool = True,
                 events=None, bonds_every: int | None = None,
                 position_tolerance: float = 0.0,
                 application_id: str = "dem", recording_id: str | None = None):
        super().__init__(every=every, interval=interval, initial=initial, events=events)
        if bonds_every is not None:
            check_range("bonds_every", bonds_every, 1, None)
        self.bonds_every = None if bonds_every is None else int(bonds_every)
        self._bond_step = -1  # step of the last frame with bond lines
        self.position_tolerance = float(check_range("position_tolerance", position_tolerance,
                                                    0.0, None))
        self._logged_pos: np.ndarray | None = None  # particle positions last logged
        self._logged_step = -1
        self._crack_step = -1  # step of the last frame whose cracks were logged
        self._key_next = False
        #: frames up to this step are in the files of the run resumed from (not rewritten)
        self.held_until = -1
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
        self._rb: np.ndarray | None = None
        self._pending_header: str | None = None
        self._wall_cache: dict[str, np.ndarray] = {}
        self._last_pos: np.ndarray | None = None
        self._pos0: np.ndarray | None = None  # reference positions of the displacement
        self._bi = self._bj = np.zeros(0, np.intp)  # every bond's ends, all laws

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
        """The default viewer layout: the specimen in 3D beside the colour legend, the
        time series and the event log."""
        import rerun.blueprint as rrb

        plots = [rrb.TimeSeriesView(origin="/series/broken_bonds", name="Broken bonds"),
                 rrb.TimeSeriesView(origin="/series/damage", name="Damage 1 - B/B0"),
                 rrb.TimeSeriesView(origin="/series/utilisation",
                                    name="Bond utilisation (stress / strength)"),
                 rrb.TimeSeriesView(origin="/series/energy", name="Kinetic energy (J)")]
        plots += [rrb.TimeSeriesView(origin=f"/series/{name}", name=name)
                  for name in self.series]
        plots.append(rrb.TextLogView(origin="/events", name="Events"))
        side = rrb.Vertical(rrb.TextDocumentView(origin="/legend", name="Colour legend"),
                            rrb.Spatial2DView(origin="/legend", name="Colour scales"),
                            row_shares=[3, 1])
        return rrb.Blueprint(
            rrb.Horizontal(rrb.Vertical(rrb.Spatial3DView(origin="/world", name="Specimen"),
                                        side, row_shares=[3, 1]),
                           rrb.Vertical(*plots), column_shares=[3, 2]),
            rrb.TimePanel(state="expanded"), collapse_panels=False)

    @staticmethod
    def _header(sim) -> str:
        nb = sum(law.n_bonds for law in sim.bond_laws)
        return (f"{sim.state.n} particles, {nb} bonds, dt = {sim.dt:.3e} s; "
                f"stages: {', '.join(sim.describe())}")

    def _log_static(self, sim) -> None:
        import rerun as rr

        rec = self.stream
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("world/particles", rr.Points3D.from_fields(radii=sim.state.radius.astype(
            np.float32)), static=True)
        rec.log("series/broken_bonds", rr.SeriesLines(
            names=list(_MODE_NAMES), colors=MODE_COLOURS[1:4]), static=True)
        rec.log("series/damage", rr.SeriesLines(names=["mean", "largest"]), static=True)
        rec.log("series/utilisation", rr.SeriesLines(names=["mean", "largest"]), static=True)
        rec.log("series/bond_stress_MPa", rr.SeriesLines(
            names=[f"largest {m}" for m in STRESS_MODES]), static=True)
        rec.log("series/energy", rr.SeriesLines(names=["kinetic"]), static=True)
        rec.log("series/max_speed", rr.SeriesLines(names=["fastest particle (m/s)"]),
                static=True)
        for name, cmap in (("particles", self._particle_cmap()), ("bonds", "turbo")):
            if cmap is not None:
                strip = np.repeat(lut(cmap)[None, :, :], 12, axis=0)
                rec.log(f"legend/{name}", rr.Image(strip), static=True)

    def _particle_cmap(self) -> str | None:
        return {"damage": "magma_r", "none": None}.get(self.colour_by, "viridis")

    def legend(self, frame: dict) -> str:
        """The colour legend (markdown) of a frame: what each colour scale means."""
        lines = ["**Colours** (scales below, low on the left)", ""]
        if self.colour_by != "none":
            unit = {"displacement": "m", "speed": "m/s", "damage": "0-1, 1 - B/B0"}
            lo, hi = frame["particle_range"]
            cmap = self._particle_cmap()
            lines.append(f"- particles: {self.colour_by} ({unit[self.colour_by]}) from "
                         f"{lo:.3g} to {hi:.3g}, {cmap} scale (top strip)")
        if self.bond_colour in ("utilisation", "stress"):
            lo, hi = self.bond_range.fixed or (self.bond_range.low, self.bond_range.high)
            what = ("utilisation, largest stress / strength (0-1)"
                    if self.bond_colour == "utilisation" else "largest bond stress (Pa)")
            lines.append(f"- bonds: {what} from {lo:.3g} to {hi:.3g}, turbo scale (bottom)")
        lines.append("- cracks (broken bonds, /world/cracks/<mode>): "
                     + ", ".join(f"{m} {c}" for m, c in zip(_MODE_NAMES, _MODE_COLOUR_NAMES))
                     + "; each point carries break_step")
        return "\n".join(lines)

    # ------------------------------------------------------------------ frames
    def record(self, sim) -> None:
        self.record_frame(self.capture(sim))

    def capture(self, sim, key: bool = False) -> dict:
        """Everything one frame logs, copied from ``sim`` now; a held peak frame is
        written later by :meth:`record_frame`. An event schedule captures at every check
        on a rising curve, so this copies the state and the scalars only; the fields,
        colours and bond lines are derived when the frame is written. A ``key`` frame
        (first, last) always carries the bond lines."""
        key = key or self._key_next or self._bond_step < 0
        self._key_next = False
        if self.stream is None:
            self._open(sim)
            self._pending_header = self._header(sim)
        st = sim.state
        laws = sim.bond_laws
        frame = {"step": int(sim.step_count), "time": float(sim.time),
                 "pos64": st.pos.copy(), "vel": st.vel.copy(), "n": st.n,
                 "kinetic_energy": sim.kinetic_energy(), "max_speed": float(sim.max_speed)}
        if laws:
            if self._bi.size != sum(law.n_bonds for law in laws):
                self._bi = np.concatenate([law.i for law in laws])
                self._bj = np.concatenate([law.j for law in laws])
                self._rb = np.concatenate([getattr(law, "rb", np.full(law.n_bonds, np.nan))
                                           for law in laws]).astype(np.float32)
            frame["intact"] = np.concatenate([law.intact for law in laws])
            frame["mode"] = np.concatenate([law.mode for law in laws])
            frame["break_step"] = np.concatenate([law.break_step for law in laws])
            full = key or self.bonds_every is None or (
                frame["step"] - self._bond_step >= self.bonds_every)
            if full:  # the stresses are the laws' state now: taken now
                frame["live"] = np.flatnonzero(frame["intact"])
                util, stress = bond_values(laws)
                with np.errstate(over="ignore", invalid="ignore"):  # a run blowing up
                    frame["utilisation"] = util[frame["live"]].astype(np.float32)
                    frame["stress"] = stress[frame["live"]].astype(np.float32)
        with np.errstate(over="ignore", invalid="ignore"):
            frame["walls"] = [(name, verts.astype(np.float32), faces)
                              for name, verts, faces in walls(sim)]
        frame["series"] = {name: float(fn(sim)) for name, fn in self.series.items()}
        frame["min_radius"] = float(st.radius.min()) if st.n else 0.0
        self._last_pos = frame["pos64"]
        if self._pos0 is None or self._pos0.shape != st.pos0.shape \
                or not np.array_equal(self._pos0, st.pos0):
            self._pos0 = st.pos0.copy()
        return frame

    def _derive(self, frame: dict) -> None:
        """Fill a captured frame with what is computed from its copies: positions as
        float32, speed, displacement, damage, colours, the headline and the bond lines."""
        if "pos" in frame:
            return  # derived already
        pos64 = frame["pos64"]
        with np.errstate(over="ignore", invalid="ignore"):  # a run blowing up still records
            frame["pos"] = pos64.astype(np.float32)
            frame["speed"] = np.linalg.norm(frame["vel"], axis=1).astype(np.float32)
            frame["displacement"] = np.linalg.norm(pos64 - self._pos0, axis=1).astype(
                np.float32)
        n = frame["n"]
        if "intact" in frame:
            intact = frame["intact"]
            frame["damage"] = particle_damage(n, self._bi, self._bj, intact).astype(
                np.float32)
            frame["headline"] = headline_of(frame["kinetic_energy"], frame["max_speed"],
                                            intact, frame["mode"])
            if "live" in frame and self.bond_colour != "none":
                live = frame["live"]
                frame["strips"] = segments_array(frame["pos"][self._bi[live]],
                                                 frame["pos"][self._bj[live]])
                frame["bond_colours"] = self._bond_colours(live, frame)
        else:
            frame["damage"] = np.zeros(n, np.float32)
            frame["headline"] = headline_of(frame["kinetic_energy"], frame["max_speed"],
                                            np.zeros(0, bool), np.zeros(0, np.int8))
        frame["particle_colours"] = self._particle_colours(frame)

    def record_frame(self, frame: dict) -> None:
        """Log a frame made by :meth:`capture`."""
        import rerun as rr

        self._derive(frame)
        rec = self.stream
        rec.set_time("step", sequence=frame["step"])
        rec.set_time("time", duration=frame["time"])
        if self._pending_header:
            rec.log("events", rr.TextLog(self._pending_header, level="INFO"))
            self._pending_header = None
        pos = frame["pos"]
        cols = frame["particle_colours"]
        fields = {} if cols is None else {"colors": cols}
        old = self._logged_pos
        if (old is None or old.shape != pos.shape or frame["step"] < self._logged_step
                or not np.all(np.abs(pos - old) <= self.position_tolerance)):
            fields["positions"] = pos
            self._logged_pos, self._logged_step = pos, frame["step"]
        if fields:
            rec.log("world/particles", rr.Points3D.from_fields(**fields))
        rec.log("world/particles", rr.AnyValues(
            damage=frame["damage"], speed=frame["speed"], displacement=frame["displacement"]))
        if "intact" in frame:
            if "live" in frame:
                self._log_bonds(frame)
                self._bond_step = max(self._bond_step, frame["step"])
            self._log_cracks(frame)
        for name, verts, faces in frame["walls"]:
            old = self._wall_cache.get(name)
            if old is None or old.shape != verts.shape or not np.array_equal(old, verts):
                rec.log(f"world/walls/{name}", rr.Mesh3D(
                    vertex_positions=verts, triangle_indices=faces,
                    albedo_factor=[170, 170, 190, 120]))
                self._wall_cache[name] = verts.copy()
        head = frame["headline"]
        rec.log("series/energy", rr.Scalars(head["kinetic_energy"]))
        rec.log("series/max_speed", rr.Scalars(head["max_speed"]))
        rec.log("series/broken_bonds", rr.Scalars(
            [head[f"broken_{m}"] for m in _MODE_NAMES]))
        d = frame["damage"]
        rec.log("series/damage", rr.Scalars([float(d.mean()) if d.size else 0.0,
                                             float(d.max()) if d.size else 0.0]))
        for name, value in frame["series"].items():
            rec.log(f"series/{name}", rr.Scalars(value))
        rec.log("legend", rr.TextDocument(self.legend(frame), media_type="text/markdown"))

    def _particle_colours(self, frame: dict) -> np.ndarray | None:
        if self.colour_by == "none":
            return None
        if self.colour_by == "damage":
            frame["particle_range"] = (0.0, 1.0)
            return colourise(frame["damage"], 0.0, 1.0, "magma_r")
        v = frame[self.colour_by]
        lo, hi = self.range.update(v)
        frame["particle_range"] = (lo, hi)
        return colourise(v, lo, hi)

    def _new_cracks(self, frame: dict) -> np.ndarray:
        """Bonds first seen broken in this frame (cracks are logged in step order)."""
        intact = frame["intact"]
        if self._broken_seen is None or self._broken_seen.size != intact.size:
            self._broken_seen = np.zeros(intact.size, bool)
            self._crack_pos = np.zeros((intact.size, 3), np.float32)
        new = ~intact & ~self._broken_seen
        if new.any():
            pos = frame["pos"]
            self._crack_pos[new] = 0.5 * (pos[self._bi[new]] + pos[self._bj[new]])
            self._broken_seen |= new
        return new

    def _log_bonds(self, frame: dict) -> None:
        import rerun as rr

        rec = self.stream
        live = frame["live"]
        if "strips" in frame:
            rec.log("world/bonds", rr.LineStrips3D.from_fields(
                strips=frame["strips"], colors=frame["bond_colours"]))
        s = frame["stress"]
        rec.log("world/bonds", rr.AnyValues(
            bond=live.astype(np.int32), utilisation=frame["utilisation"],
            **{f"stress_{m}_Pa": s[:, k] for k, m in enumerate(STRESS_MODES)}))
        u = frame["utilisation"]
        rec.log("series/utilisation", rr.Scalars(
            [float(np.nanmean(u)) if u.size else 0.0, float(np.nanmax(u)) if u.size else 0.0]))
        rec.log("series/bond_stress_MPa", rr.Scalars(
            [float(np.nanmax(s[:, k])) / 1e6 if s.size else 0.0
             for k in range(len(STRESS_MODES))]))

    def _log_cracks(self, frame: dict) -> None:
        import rerun as rr

        rec = self.stream
        if frame["step"] < self._crack_step:
            return  # a held (peak) frame written late: its cracks are in the later frames
        self._crack_step = frame["step"]
        new = self._new_cracks(frame)
        if not new.any():
            return
        # cracks: the bonds broken since the last frame, at their midpoints then, as one
        # entity per failure mode and frame, world/cracks/<mode>/step<step>: each is
        # logged once and stays in view from then on, and a mode or a range of frames
        # can be hidden in the viewer's entity tree
        ids = np.flatnonzero(new)
        modes = frame["mode"][ids]
        radii = self._rb[ids]
        radii = np.where(np.isfinite(radii), radii, 0.5 * frame["min_radius"])
        seen = np.full(ids.size, frame["step"], np.int64)
        broke = frame["break_step"][ids]
        for k, name in enumerate(_MODE_NAMES + ("other",), start=1):
            sel = modes == k
            if sel.any():
                path = f"world/cracks/{name}/step{frame['step']:09d}"
                rec.log(path, rr.Points3D(self._crack_pos[ids[sel]], radii=radii[sel],
                                          colors=MODE_COLOURS[k]))
                rec.log(path, rr.AnyValues(bond=ids[sel].astype(np.int32),
                                           break_step=np.where(broke[sel] >= 0, broke[sel],
                                                               seen[sel])))
        counts = np.bincount(modes, minlength=5)
        parts = ", ".join(f"{counts[k]} {n}" for k, n in enumerate(_MODE_NAMES, 1)
                          if counts[k])
        rec.log("events", rr.TextLog(f"{ids.size} bonds broke ({parts}); "
                                     f"{int(self._broken_seen.sum())} broken in all",
                                     level="INFO"))

    def _bond_colours(self, live: np.ndarray, frame: dict):
        if self.bond_colour == "intact":
            return INTACT_COLOUR
        if self.bond_colour == "utilisation":
            v = frame["utilisation"]
        else:
            v = frame["stress"].max(axis=1) if frame["stress"].size else np.zeros(0)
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
            # frames the earlier files already hold (a killed run went past the
            # checkpoint, with the same state) are not written again
            earlier = sorted(self.path.parent.glob(f"{self.path.stem}*.rrd"))
            self.held_until = max((last_whole_frame(p) for p in earlier), default=-1)
            new = self.path.with_name(f"{self.path.stem}.from{int(step):010d}.rrd")
            k = 1
            while new.exists():
                k += 1
                new = self.path.with_name(f"{self.path.stem}.from{int(step):010d}.{k}.rrd")
            self.path = new

    def write(self, sim) -> None:
        if sim.step_count > self.held_until:
            super().write(sim)

    def finish(self, sim) -> None:
        """The run is over: the held peak frame, then the last step as a key frame."""
        self._key_next = True
        super().finish(sim)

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
        """Wait (at most ``flush_timeout`` s) for the sink to write what was logged. A
        sink that failed (disk full) or does not finish in time raises
        :class:`~dem.errors.OutputWriteError` instead of hanging the run; the stream is
        then abandoned (see :func:`_abandon`)."""
        if self.stream is not None:
            try:
                self.stream.flush(timeout_sec=self.flush_timeout)
            except RuntimeError as exc:  # rerun's file writer stopped (ENOSPC, EIO...)
                self.failed = True
                _abandon(self.stream)
                raise OutputWriteError(self.path, _sink_error(self.path, exc)) from exc

    def close(self) -> None:
        if not self.closed:
            try:
                super().close()
            finally:
                self.closed = True
                if self.stream is not None and self.path is not None and not self.failed:
                    done = threading.Thread(target=self.stream.disconnect, daemon=True)
                    done.start()  # finishes the file (footer), bounded like the flush
                    done.join(self.flush_timeout)
                    if done.is_alive():
                        _abandon(self.stream)
                self.stream = None


def last_whole_frame(path: Path) -> int:
    """The last step of ``path`` at which both the particles and the energy series were
    written; a file cut short by a kill is read up to its last complete chunk (-1: none)."""
    from rerun.chunk import RrdReader

    last = {"/world/particles": -1, "/series/energy": -1}
    try:
        for ch in RrdReader(path).stream():
            if ch.entity_path in last and not ch.is_static:
                steps = [s for s in ch.to_record_batch().column("step").to_pylist()
                         if s is not None]
                last[ch.entity_path] = max([last[ch.entity_path], *steps])
    except Exception:  # noqa: BLE001 - a torn last chunk: the frames before it count
        return min(last.values())
    return min(last.values())


def _abandon(stream) -> None:
    """Give up a rerun stream whose file writer is stuck or dead (disk full): freeing it,
    or rerun's own flush at exit, would wait on that writer for ever. Its at-exit flush
    is removed and one reference leaked on purpose, so the process can still exit."""
    import ctypes

    import rerun as rr

    rr.unregister_shutdown()
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(stream))


def _sink_error(path: Path | None, exc: RuntimeError) -> OSError:
    """The errno behind a stopped rerun file sink: ENOSPC when its disk is full, else EIO."""
    try:
        full = path is not None and shutil.disk_usage(path.parent).free < 65536
    except OSError:  # the folder itself is gone or unreadable
        full = False
    code = errno.ENOSPC if full else errno.EIO
    return OSError(code, f"{os.strerror(code)} (rerun: {exc})")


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
