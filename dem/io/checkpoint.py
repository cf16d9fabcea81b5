"""Checkpoints: snapshots written on a schedule, so a killed run can resume."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import InputError
from .base import Recorder
from .snapshot import checkpoint_files, latest_checkpoint, load_snapshot, save_snapshot

__all__ = ["CheckpointRecorder", "latest_checkpoint", "resume_from_checkpoint"]


class CheckpointRecorder(Recorder):
    """Write ``checkpoint_<step>.npz`` (or ``.h5``) into ``directory`` on a schedule.

    Each file is written aside and renamed into place, so a kill at any moment
    leaves the previous checkpoint whole. Only the newest ``keep`` are kept.
    Default schedule: every 10,000 steps; no checkpoint of the initial state.
    """

    default_every = 10_000

    def __init__(self, directory: str | os.PathLike, *, every: int | None = None,
                 interval: float | None = None, keep: int = 2, format: str = "npz",
                 initial: bool = False):
        super().__init__(every=every, interval=interval, initial=initial)
        if format not in ("npz", "h5", "hdf5"):
            raise InputError(f"checkpoint format = {format!r} is not one of ('npz', 'h5')")
        if int(keep) < 1:
            raise InputError(f"keep = {keep} is outside the allowed range [1, inf)")
        self.directory = Path(directory)
        self.keep = int(keep)
        self.suffix = "npz" if format == "npz" else "h5"
        self.written: list[Path] = []

    def record(self, sim) -> None:
        path = self.directory / f"checkpoint_{sim.step_count:010d}.{self.suffix}"
        save_snapshot(sim, path)
        self.written.append(path)
        for _, old in checkpoint_files(self.directory)[:-self.keep]:
            old.unlink(missing_ok=True)

    def resume(self, step: int) -> None:
        """Drop checkpoints after ``step`` (left by a run that went past the one resumed)."""
        super().resume(step)
        for s, p in checkpoint_files(self.directory):
            if s > step:
                p.unlink(missing_ok=True)


def resume_from_checkpoint(sim, directory: str | os.PathLike) -> int | None:
    """Load the newest checkpoint of ``directory`` into ``sim`` (built as before) and tell
    its recorders to continue their output from there. Returns the step resumed from,
    or ``None`` when there is no checkpoint (the run starts afresh)."""
    path = latest_checkpoint(directory)
    if path is None:
        return None
    meta = load_snapshot(sim, path)
    step = int(meta["step"])
    for rec in sim.recorders:
        rec.resume(step)
    return step
