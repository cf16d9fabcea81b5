"""A progress line for long runs: steps per second, time left and headline figures.

Quiet (writes nothing) when the stream is not a terminal, so logs and CI stay clean;
``force=True`` prints anyway (one line per refresh instead of a redrawn bar).
"""

from __future__ import annotations

import sys
import time as _time
from collections.abc import Callable, Mapping
from typing import TextIO

from .base import Recorder
from .fields import headline

Headline = Mapping[str, Callable[..., float]]


def _clock(seconds: float) -> str:
    if seconds != seconds or seconds == float("inf"):
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Progress(Recorder):
    """Progress bar for ``sim.run``.

    Parameters
    ----------
    total_steps
        Steps the run will take (for the bar and the time left); ``None`` for an
        open-ended run (``run_until_static``): shows the fastest particle instead.
    figures
        Headline figures ``name -> func(sim) -> float`` shown after the bar
        (stress, strain...); broken bonds are always shown when there are bonds.
    every
        Steps between checks of the clock (default 50); the line is redrawn at most
        every ``refresh`` seconds of wall time.
    stream
        Where to write (default ``sys.stdout``).
    force
        Write even when ``stream`` is not a terminal.
    """

    default_every = 50

    def __init__(self, total_steps: int | None = None, *, figures: Headline | None = None,
                 every: int | None = None, refresh: float = 0.2,
                 stream: TextIO | None = None, force: bool = False, width: int = 24):
        super().__init__(every=every, initial=True)
        self.total = None if total_steps is None else int(total_steps)
        self.figures = dict(figures or {})
        self.refresh = float(refresh)
        self.stream = stream if stream is not None else sys.stdout
        self.enabled = force or bool(getattr(self.stream, "isatty", lambda: False)())
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.width = int(width)
        self._t0 = None
        self._s0 = 0
        self._last = 0.0
        self._first = 0
        self._target: int | None = None
        self.lines = 0

    def begin(self, sim) -> None:
        """Start the clock; the bar runs from this step to ``total_steps`` later."""
        self._t0 = _time.perf_counter()
        self._s0 = sim.step_count
        if self.total is not None and self._target is None:
            self._first = sim.step_count
            self._target = sim.step_count + self.total
        super().begin(sim)

    def record(self, sim) -> None:
        if not self.enabled:
            return
        now = _time.perf_counter()
        done = self._target is not None and sim.step_count >= self._target
        if now - self._last < self.refresh and not done and self.lines:
            return
        self._last = now
        self.emit(self.format(sim, now), final=done)

    def format(self, sim, now: float | None = None) -> str:
        """The progress line for the current state of ``sim``."""
        now = _time.perf_counter() if now is None else now
        elapsed = max(now - (self._t0 or now), 1e-9)
        rate = (sim.step_count - self._s0) / elapsed
        parts = []
        if self._target is not None:
            total = self._target - self._first
            frac = min(max((sim.step_count - self._first) / total, 0.0), 1.0) if total else 1.0
            fill = int(round(frac * self.width))
            left = (self._target - sim.step_count) / rate if rate > 0 else float("inf")
            parts.append(f"[{'#' * fill}{'.' * (self.width - fill)}] {100 * frac:5.1f}%")
            parts.append(f"step {sim.step_count}/{self._target}")
            parts.append(f"{rate:,.0f} steps/s")
            parts.append(f"left {_clock(left)}")
        else:
            parts.append(f"step {sim.step_count}")
            parts.append(f"{rate:,.0f} steps/s")
            parts.append(f"fastest {sim.max_speed:.2e} m/s")
        parts.append(f"t = {sim.time:.4e} s")
        if sim.bond_laws:
            h = headline(sim)
            broken = h["broken_compression"] + h["broken_tension"] + h["broken_shear"]
            parts.append(f"broken {broken} (C {h['broken_compression']} "
                         f"T {h['broken_tension']} S {h['broken_shear']})")
        for name, fn in self.figures.items():
            parts.append(f"{name} {float(fn(sim)):.4g}")
        return "  ".join(parts)

    def emit(self, line: str, final: bool = False) -> None:
        if self.tty:
            self.stream.write("\r\x1b[2K" + line + ("\n" if final else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
        self.lines += 1

    def close(self) -> None:
        if not self.closed and self.enabled and self.sim is not None and self.lines:
            if self._target is None or self.sim.step_count < self._target:
                self.emit(self.format(self.sim), final=True)
        super().close()
