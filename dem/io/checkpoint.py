"""Checkpoints: snapshots written on a schedule, so a killed run can resume."""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from pathlib import Path

from ..errors import DamagedFileError, InputError
from .base import Recorder
from .snapshot import (
    checkpoint_files,
    latest_checkpoint,
    load_snapshot,
    save_snapshot,
)

__all__ = ["CheckpointRecorder", "latest_checkpoint", "resume_from_checkpoint"]


class CheckpointRecorder(Recorder):
    """Write ``checkpoint_<step>.npz`` (or ``.h5``) into ``directory`` on a schedule.

    Each file is written aside, flushed to disk and renamed into place, so a kill at
    any moment leaves the previous checkpoint whole; each carries a checksum and the
    scene's fingerprint (``scene_hash``: a hash of the scene file's definition). Only
    the newest ``keep`` are kept, and an older one is deleted only after the new one
    is on disk. Default schedule: every 10,000 steps; no checkpoint of the initial state.
    """

    default_every = 10_000

    def __init__(self, directory: str | os.PathLike, *, every: int | None = None,
                 interval: float | None = None, keep: int = 2, format: str = "npz",
                 initial: bool = False, scene_hash: str | None = None):
        super().__init__(every=every, interval=interval, initial=initial)
        if format not in ("npz", "h5", "hdf5"):
            raise InputError(f"checkpoint format = {format!r} is not one of ('npz', 'h5')")
        if int(keep) < 1:
            raise InputError(f"keep = {keep} is outside the allowed range [1, inf)")
        self.directory = Path(directory)
        self.keep = int(keep)
        self.suffix = "npz" if format == "npz" else "h5"
        self.written: list[Path] = []
        self.scene_hash = scene_hash

    def record(self, sim) -> None:
        path = self.directory / f"checkpoint_{sim.step_count:010d}.{self.suffix}"
        save_snapshot(sim, path, scene_hash=self.scene_hash)
        self.written.append(path)
        for _, old in checkpoint_files(self.directory)[:-self.keep]:
            old.unlink(missing_ok=True)

    def resume(self, step: int) -> None:
        """Drop checkpoints after ``step`` (left by a run that went past the one resumed)."""
        super().resume(step)
        for s, p in checkpoint_files(self.directory):
            if s > step:
                p.unlink(missing_ok=True)


def resume_from_checkpoint(sim, directory: str | os.PathLike, *,
                           scene_hash: str | None = None,
                           on_skip: Callable[[str], None] | None = None) -> int | None:
    """Load the newest checkpoint of ``directory`` that verifies into ``sim`` (built as
    before) and tell its recorders to continue their output from there.

    A damaged checkpoint (truncated, zeroed, checksum mismatch) is renamed to
    ``<name>.damaged`` and skipped for the next older one; ``on_skip(message)`` (default:
    a warning) says which and why. A checkpoint of another scene is refused with
    :class:`~dem.errors.InputError`. Returns the step resumed from, or ``None`` when
    there is no checkpoint (the run starts afresh); when there are some and none
    verifies, :class:`~dem.errors.DamagedFileError`."""
    report = on_skip or (lambda msg: warnings.warn(msg, stacklevel=3))
    skipped = []
    for _, path in reversed(checkpoint_files(directory)):
        try:  # verified as a whole before anything is restored
            meta = load_snapshot(sim, path, scene_hash=scene_hash)
        except DamagedFileError as exc:
            aside = path.with_name(path.name + ".damaged")
            os.replace(path, aside)
            report(f"skipped checkpoint {path.name}: {exc}; kept as {aside.name}")
            skipped.append(path.name)
            continue
        step = int(meta["step"])
        for rec in sim.recorders:
            rec.resume(step)
        return step
    skipped += [p.name for p in sorted(Path(directory).glob("checkpoint_*.damaged"))
                if p.name[:-len(".damaged")] not in skipped]
    if skipped:  # starting afresh would overwrite what the run recorded: refuse
        raise DamagedFileError(f"no checkpoint in {directory} verifies ({', '.join(skipped)} "
                               "damaged): remove the folder's outputs to start afresh")
    return None
