"""The recorder interface: an operation on a schedule that writes part of a simulation out.

A recorder is attached with :meth:`dem.Simulation.add_recorder` (or
:meth:`Recorder.attach`). It writes a first frame when the next run starts,
then every ``every`` steps or every ``interval`` seconds of simulated time,
flushes as it goes (a killed run loses at most its last interval) and is
closed with :meth:`Recorder.close` or a ``with`` block. If the run goes
unstable the simulation calls :meth:`Recorder.abort` before raising, so what
was recorded so far is kept.
"""

from __future__ import annotations

import math
import time as _time
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

from ..errors import InputError, OutputWriteError
from ..validation import check_range

if TYPE_CHECKING:  # pragma: no cover
    from ..simulation import Simulation
    from .events import Events


class Schedule:
    """When to record: every ``every`` steps, or each time the simulated time crosses a
    multiple of ``interval`` (s). Stateless, so a restarted run records the same frames."""

    def __init__(self, every: int | None = None, interval: float | None = None,
                 default_every: int = 100):
        if every is not None and interval is not None:
            raise InputError("give either every (steps) or interval (s), not both")
        if every is None and interval is None:
            every = default_every
        if every is not None:
            check_range("every", every, 1.0, None)
            if int(every) != every:
                raise InputError(f"every = {every} must be a whole number of steps")
            every = int(every)
        if interval is not None:
            interval = float(check_range("interval", interval, 0.0, None, low_inclusive=False))
        self.every = every
        self.interval = interval

    @property
    def operation_every(self) -> int:
        """The step period to register with :meth:`Simulation.add_operation`."""
        return self.every if self.every is not None else 1

    def due(self, sim: Simulation) -> bool:
        """True when the step just taken is a recording step."""
        if self.every is not None:
            return sim.step_count % self.every == 0
        eps = 1e-9
        now = math.floor(sim.time / self.interval + eps)
        before = math.floor((sim.time - sim.dt) / self.interval + eps)
        return now > before

    def __repr__(self) -> str:
        return (f"every {self.every} steps" if self.every is not None
                else f"every {self.interval:g} s")


class Recorder(ABC):
    """Base of every recorder. Subclasses implement :meth:`record` (write one frame) and
    usually :meth:`flush` and :meth:`close`.

    Parameters
    ----------
    every
        Record after every ``every``-th step (default 100 when ``interval`` is not given).
    interval
        Record whenever the simulated time crosses a multiple of ``interval`` (s).
    initial
        Also record the state when the first run starts (step 0 for a new simulation).
    events
        Record on events instead (:class:`~dem.io.events.Events`: bonds breaking, a
        scalar moving, its peak); :meth:`finish` adds the last step.
    """

    #: default step period when neither ``every`` nor ``interval`` is given
    default_every: int = 100

    def __init__(self, *, every: int | None = None, interval: float | None = None,
                 initial: bool = True, events: Events | None = None):
        if events is not None and (every is not None or interval is not None):
            raise InputError("give events or every/interval, not both")
        self.schedule = events if events is not None else Schedule(every, interval,
                                                                    self.default_every)
        self.initial = initial
        self.sim: Simulation | None = None
        self.frames = 0  # frames written by this object
        self.last_step = -1  # step of the last frame written (or resumed from)
        self.seconds = 0.0  # wall time spent writing frames (s)
        self.closed = False
        self.failed = False  # a write of this recorder raised (disk full...)
        self._started = False

    # ------------------------------------------------------------------ wiring
    def attach(self, sim: Simulation) -> Recorder:
        """Put this recorder on ``sim``'s operation schedule (same as ``sim.add_recorder``)."""
        if self.sim is not None and self.sim is not sim:
            raise InputError(f"{type(self).__name__} is already attached to another simulation")
        if self not in sim.recorders:  # attach through the simulation's list
            return sim.add_recorder(self)
        if self.sim is None:
            self.sim = sim
            sim.add_operation(self._tick, every=self.schedule.operation_every)
        return self

    def _tick(self, sim: Simulation) -> None:
        if self.closed:
            return
        tick = getattr(self.schedule, "tick", None)
        if tick is not None:  # an event schedule (dem.io.events.Events) decides itself
            tick(self, sim)
        elif self.schedule.due(sim):
            self.write(sim)

    def begin(self, sim: Simulation) -> None:
        """Called when a run starts: writes the initial frame once."""
        if self._started or self.closed:
            return
        self._started = True
        if self.initial:
            self.write(sim)

    def resume(self, step: int) -> None:
        """Continue output written by an earlier process up to ``step`` (restart from a
        checkpoint): drop anything recorded after it and skip the initial frame."""
        self._started = True
        self.last_step = int(step)

    def write(self, sim: Simulation) -> None:
        """Record the current state now (once per step at most)."""
        if self.closed or sim.step_count == self.last_step:
            return
        t0 = _time.perf_counter()
        try:
            self.record(sim)
        except OSError as exc:  # disk full, read-only, I/O error: stop, naming the file
            self.failed = True
            if isinstance(exc, OutputWriteError):
                raise
            target = getattr(self, "path", None) or getattr(self, "directory", None)
            raise OutputWriteError(target or exc.filename, exc) from exc
        self.seconds += _time.perf_counter() - t0
        self.frames += 1
        self.last_step = sim.step_count
        written = getattr(self.schedule, "written", None)
        if written is not None:  # an event schedule measures its next events from here
            written(sim)

    def capture(self, sim: Simulation, key: bool = False) -> object | None:
        """The data of one frame of ``sim``, to be written later by :meth:`write_frame`
        (an event schedule holds the frame at a peak until it is past); ``None`` when
        this recorder cannot hold frames back (the frame after the peak is written).
        ``key``: a first or last frame, which a recorder that thins its output writes in
        full."""
        return None

    def write_frame(self, frame: object, step: int) -> None:
        """Write a frame captured by :meth:`capture` at ``step``."""
        t0 = _time.perf_counter()
        self.record_frame(frame)
        self.seconds += _time.perf_counter() - t0
        self.frames += 1

    def record_frame(self, frame: object) -> None:
        """Write a captured frame (recorders whose :meth:`capture` returns one)."""
        raise NotImplementedError(f"{type(self).__name__} cannot write captured frames")

    def finish(self, sim: Simulation) -> None:
        """The run is over: write any frame an event schedule holds back, then the last
        step (if not written yet)."""
        release = getattr(self.schedule, "release", None)
        if release is not None and not self.closed:
            release(self)
            self.schedule.pending = "last step"
        self.write(sim)

    # ------------------------------------------------------------------ subclass API
    @abstractmethod
    def record(self, sim: Simulation) -> None:
        """Write one frame of ``sim``."""

    def flush(self) -> None:  # noqa: B027 (optional hook)
        """Push buffered output to its destination."""

    def close(self) -> None:
        """Flush and release files; further frames are ignored."""
        if not self.closed:
            self.flush()
            self.closed = True

    def abort(self, sim: Simulation, error: Exception) -> None:
        """The run is about to raise ``error``: keep what was recorded (flush)."""
        self.flush()

    @property
    def seconds_per_frame(self) -> float:
        """Mean wall time per written frame (s)."""
        return self.seconds / self.frames if self.frames else 0.0

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.schedule}, {self.frames} frames>"
