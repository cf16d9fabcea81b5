"""A progress line for long runs: steps per second, time left and headline figures.

On a terminal the line is a bar redrawn in place; in a log (stdout not a terminal) it
is one line every ``log_every`` seconds, so a log or CI shows the run going on. The
first line also says how long the kernels took to compile (first use) or to load from
numba's cache.
"""

from __future__ import annotations

import sys
import time as _time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TextIO

from ..validation import check_range
from .base import Recorder
from .fields import headline

Headline = Mapping[str, Callable[..., float]]


@dataclass
class KernelCount:
    """Numba kernels of the ``dem`` modules: compiled signatures and cache misses."""

    signatures: int
    compiled: int  # signatures compiled in this process (not loaded from the cache)


def kernel_count() -> KernelCount:
    """Count the numba kernels of every loaded ``dem`` module now."""
    from numba.core.registry import CPUDispatcher

    sigs = compiled = 0
    seen: set[int] = set()
    for name, mod in list(sys.modules.items()):
        if not (name == "dem" or name.startswith("dem.")) or mod is None:
            continue
        for obj in list(vars(mod).values()):
            if isinstance(obj, CPUDispatcher) and id(obj) not in seen:
                seen.add(id(obj))
                sigs += len(obj.overloads)
                compiled += sum(obj.stats.cache_misses.values())
    return KernelCount(sigs, compiled)


def kernel_report(before: KernelCount, seconds: float, steps: int) -> str | None:
    """A line on the kernels that the first ``steps`` steps (``seconds`` of wall time)
    compiled or loaded since ``before``; ``None`` when they needed none."""
    now = kernel_count()
    new = now.signatures - before.signatures
    if new <= 0:
        return None
    fresh = now.compiled - before.compiled
    what = (f"compiled {fresh} numba kernels (first use; cached for the next runs)"
            + (f" and loaded {new - fresh} from the cache" if new > fresh else "")
            if fresh > 0 else f"loaded {new} compiled numba kernels from the cache")
    return f"{what}: the first {steps} steps took {seconds:.1f} s"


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
    log_every
        Seconds between lines when ``stream`` is not a terminal (``0``: none there).
    force
        Redraw as often as on a terminal even when ``stream`` is not one.
    """

    default_every = 50

    def __init__(self, total_steps: int | None = None, *, figures: Headline | None = None,
                 every: int | None = None, refresh: float = 0.2,
                 stream: TextIO | None = None, force: bool = False, width: int = 24,
                 log_every: float = 10.0):
        super().__init__(every=every, initial=True)
        self.total = None if total_steps is None else int(total_steps)
        self.figures = dict(figures or {})
        self.stream = stream if stream is not None else sys.stdout
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        log_every = float(check_range("log_every", log_every, 0.0, None))
        self.refresh = float(refresh) if self.tty or force else log_every
        self.enabled = force or self.tty or log_every > 0
        self.width = int(width)
        self._t0 = None
        self._s0 = 0
        self._last = 0.0
        self._first = 0
        self._target: int | None = None
        self._kernels: KernelCount | None = None
        self.lines = 0
        self._shown_step = -1  # step of the last progress line written
        self._line_open = False

    def begin(self, sim) -> None:
        """Start the clock; the bar runs from this step to ``total_steps`` later."""
        self._t0 = _time.perf_counter()
        self._s0 = sim.step_count
        if self._kernels is None and self.enabled:
            self._kernels = kernel_count()
        if self.total is not None and self._target is None:
            self._first = sim.step_count
            self._target = sim.step_count + self.total
        super().begin(sim)

    def record(self, sim) -> None:
        if not self.enabled:
            return
        now = _time.perf_counter()
        if self._kernels is not None and sim.step_count > self._s0:
            line = kernel_report(self._kernels, now - self._t0, sim.step_count - self._s0)
            self._kernels = None
            if line is not None:
                self.emit(line, final=True)
                self._last = now
        done = self._target is not None and sim.step_count >= self._target
        if now - self._last < self.refresh and not done and self.lines:
            return
        self._last = now
        self.emit(self.format(sim, now), final=done)
        self._shown_step = sim.step_count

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
        self._line_open = self.tty and not final

    def close(self) -> None:
        """Write the line of the last step reached, unless it was the last one written."""
        if not self.closed and self.enabled and self.sim is not None and self.lines:
            if self._shown_step != self.sim.step_count:
                self.emit(self.format(self.sim), final=True)
                self._shown_step = self.sim.step_count
            elif self._line_open:
                self.stream.write("\n")
        super().close()
