"""Event schedules: a recorder takes a frame when something happens, not only every N steps.

An :class:`Events` schedule is checked every ``check_every`` steps and writes a frame
when

- the broken-bond count has grown by ``broken`` (a fraction of all bonds) since the
  last frame;
- a monitored scalar (``changes``: ``name -> (func(sim), amount)``) has moved by at
  least ``amount`` since the last frame;
- the scalar named by ``peak`` reached its largest value: that frame is captured when
  the value is the highest so far and written once a later check finds it lower by
  its ``amount``, so the recording holds the state at the peak (to within
  ``check_every`` steps);
- ``every`` steps have passed (an optional background rate).

The first step (``initial``) and the last step (:meth:`~dem.io.base.Recorder.finish`)
are recorded too. Frames are written in step order, except the peak frame, which is
written when the peak is confirmed, possibly after frames of later steps (rerun sorts
by the step timeline; a CSV would not: event schedules suit the rerun recorder).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..validation import check_range

if TYPE_CHECKING:  # pragma: no cover
    from ..simulation import Simulation
    from .base import Recorder

Scalar = Callable[..., float]
_NOT_HELD = object()  # the recorder cannot hold a frame: write the one after the peak


def broken_bonds(sim: Simulation) -> tuple[int, int]:
    """``(broken, total)`` bonds over every bonded law of ``sim``."""
    total = broken = 0
    for law in sim.bond_laws:
        total += int(law.n_bonds)
        broken += int(law.n_bonds - np.count_nonzero(law.intact))
    return broken, total


class Events:
    """Record on events (see the module docstring), checked every ``check_every`` steps.

    Parameters
    ----------
    check_every
        Steps between checks (>= 1); also the resolution of the peak frame.
    broken
        A frame each time another ``broken`` of all bonds (0-1, e.g. 0.005 = 0.5 %) has
        broken; at least one bond.
    changes
        ``name -> (func(sim) -> float, amount)``: a frame when ``func`` moved by
        ``amount`` (> 0, in its own unit) since the last frame.
    peak
        Name of one of ``changes`` whose largest value gets its own frame.
    every
        Also a frame every ``every`` steps (``None``: only on events).
    """

    def __init__(self, *, check_every: int = 10, broken: float | None = None,
                 changes: Mapping[str, tuple[Scalar, float]] | None = None,
                 peak: str | None = None, every: int | None = None):
        self.check_every = int(check_range("check_every", check_every, 1, None))
        if int(check_every) != check_every:
            raise InputError(f"check_every = {check_every} must be a whole number of steps")
        self.broken = None if broken is None else float(
            check_range("broken", broken, 0.0, 1.0, low_inclusive=False))
        self.changes: dict[str, tuple[Scalar, float]] = {}
        for name, pair in dict(changes or {}).items():
            if not (isinstance(pair, tuple) and len(pair) == 2 and callable(pair[0])):
                raise InputError(f"changes[{name!r}] must be (func(sim) -> float, amount)")
            amount = float(check_range(f"changes[{name!r}] amount", pair[1], 0.0, None,
                                       low_inclusive=False))
            self.changes[name] = (pair[0], amount)
        if peak is not None and peak not in self.changes:
            raise InputError(f"peak = {peak!r} must name one of changes "
                             f"{tuple(self.changes)}")
        self.peak = peak
        if every is not None:
            check_range("every", every, 1, None)
            if int(every) != every:
                raise InputError(f"every = {every} must be a whole number of steps")
        self.every = None if every is None else int(every)
        if self.broken is None and not self.changes and self.every is None:
            raise InputError("Events needs broken, changes or every")
        self._ref: dict[str, float] = {}  # values at the last frame
        self._broken_ref = 0
        #: largest value of the ``peak`` scalar seen at a check, and its step
        self.best = -np.inf
        self.best_step = -1
        self._held = None  # frame captured at the best value, not yet written
        self._held_step = -1
        self.pending: str | None = None  # why the frame being written is written
        #: why each frame was written: (step, reason)
        self.log: list[tuple[int, str]] = []

    # the interface of dem.io.base.Schedule
    @property
    def operation_every(self) -> int:
        return self.check_every

    def values(self, sim: Simulation) -> dict[str, float]:
        return {name: float(fn(sim)) for name, (fn, _) in self.changes.items()}

    def reason(self, sim: Simulation, values: Mapping[str, float]) -> str | None:
        """Why the current step is a frame, or ``None``."""
        if self.every is not None and sim.step_count % self.every == 0:
            return f"every {self.every} steps"
        if self.broken is not None:
            broken, total = broken_bonds(sim)
            if broken - self._broken_ref >= max(1.0, self.broken * total):
                return f"{broken - self._broken_ref} more bonds broken"
        for name, (_, amount) in self.changes.items():
            ref = self._ref.get(name)
            v = values[name]
            if ref is None or (np.isfinite(v) and abs(v - ref) >= amount):
                return f"{name} moved by >= {amount:g}"
        return None

    def written(self, sim: Simulation) -> None:
        """A frame of ``sim`` was just written (called by the recorder): measure the next
        changes from it and log why it was taken."""
        self._ref.update(self.values(sim))
        self._broken_ref = broken_bonds(sim)[0]
        why = self.pending or ("first step" if not self.log else "asked")
        self.pending = None
        self.log.append((int(sim.step_count), why))
        if self._held_step == sim.step_count:
            self._held = None  # this frame is the peak so far: nothing to hold back

    def tick(self, rec: Recorder, sim: Simulation) -> None:
        """Check the events after a step; write what is due through ``rec``."""
        values = self.values(sim)
        if self.peak is not None:
            v = values[self.peak]
            if np.isfinite(v) and v > self.best:
                self.best, self.best_step = v, sim.step_count
                # every new highest value is captured (each check on a rising curve), so
                # this is a light frame: a recorder that thins its output leaves it out
                self._held = rec.capture(sim)
                if self._held is None:
                    self._held = _NOT_HELD
                self._held_step = sim.step_count
            elif self._held is not None and v <= self.best - self.changes[self.peak][1]:
                # clearly past the peak (by the scalar's own amount, not a wobble)
                if self._held is _NOT_HELD:
                    self._held = None
                    self.pending = f"after the peak of {self.peak}"
                    rec.write(sim)
                    return
                self.release(rec)
        why = self.reason(sim, values)
        if why is not None:
            self.pending = why
            rec.write(sim)

    def release(self, rec: Recorder) -> None:
        """Write the frame captured at the peak, if one is held."""
        held, self._held = self._held, None
        if held is not None and held is not _NOT_HELD:
            rec.write_frame(held, self._held_step)
            self.log.append((self._held_step, f"peak of {self.peak}"))

    def __repr__(self) -> str:
        parts = [f"checked every {self.check_every} steps"]
        if self.broken is not None:
            parts.append(f"each {100 * self.broken:g} % more bonds broken")
        parts += [f"{name} moved by {amount:g}" for name, (_, amount) in self.changes.items()]
        if self.peak:
            parts.append(f"peak of {self.peak}")
        if self.every:
            parts.append(f"every {self.every} steps")
        return "on events: " + ", ".join(parts)
