"""Run a scene into an output folder: recorders, checkpoints, restart, summary and plots.

``dem run SCENE.toml --out DIR`` calls :func:`run_scene`. The folder receives a
copy of the scene, what each recorder writes, ``final.npz`` (the end state, a
snapshot), ``summary.json`` and ``series.png`` when there is a CSV recorder. With
``resume=True`` the run continues from the newest checkpoint in the folder and
ends exactly where the uninterrupted run would have.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time as _time
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import InputError, InstabilityError, OutputWriteError
from .checkpoint import CheckpointRecorder, resume_from_checkpoint
from .csv_recorder import CsvRecorder, read_csv
from .fields import headline
from .progress import Progress
from .scene import Scene, load_scene, make_recorders
from .snapshot import save_snapshot


@dataclass
class RunResult:
    """What a scene run did: steps, simulated and wall time, bonds broken, files."""

    steps: int
    time: float
    wall_seconds: float
    resumed_from: int | None
    headline: dict
    files: list[str] = field(default_factory=list)

    def describe(self) -> str:
        h = self.headline
        broken = sum(h.get(f"broken_{m}", 0) for m in ("compression", "tension", "shear"))
        start = f" (resumed from step {self.resumed_from})" if self.resumed_from else ""
        return (f"ran to step {self.steps}{start}, t = {self.time:.4e} s, in "
                f"{self.wall_seconds:.1f} s; {broken} bonds broken (compression "
                f"{h.get('broken_compression', 0)}, tension {h.get('broken_tension', 0)}, "
                f"shear {h.get('broken_shear', 0)}); kinetic energy "
                f"{h.get('kinetic_energy', 0.0):.3e} J")


def run_scene(scene: Scene | str | os.PathLike, out: str | os.PathLike, *,
              resume: bool = False, progress: bool | None = None,
              report: Callable[[str], None] | None = None) -> RunResult:
    """Build (if given a path), record and run a scene into the folder ``out``.

    ``progress`` overrides the scene's ``output.progress`` (the bar is quiet anyway
    when stdout is not a terminal). ``report(line)`` receives notices such as a damaged
    checkpoint skipped on resume (default: a warning).

    Every recorder writes the final state, also when the last step is not on its
    schedule. If the run stops on an error (a failed write, an interrupt) each recorder
    that still can writes the state reached, then every recorder is closed (each in a
    bounded time) before the error is raised; a failed write raises
    :class:`~dem.errors.OutputWriteError` naming the file and the errno.
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    out = prepare_output(out)
    if scene.path is not None and scene.path.resolve() != (out / "scene.toml").resolve():
        _write("scene copy", shutil.copyfile, scene.path, out / "scene.toml")
    sim = scene.sim
    digest = scene_hash(scene)
    # checkpoints last: a checkpoint of a step then follows the other recorders' frames
    recorders = sorted(make_recorders(scene, out), key=lambda r: isinstance(
        r, CheckpointRecorder))
    for rec in recorders:
        if isinstance(rec, CheckpointRecorder):
            rec.scene_hash = digest
        sim.add_recorder(rec)
    resumed = None
    if resume:
        ck = [r for r in recorders if isinstance(r, CheckpointRecorder)]
        if not ck:
            raise InputError("resume needs a checkpoint recorder in the scene: "
                             "[[recorders]] type = \"checkpoint\"")
        resumed = resume_from_checkpoint(sim, ck[0].directory, scene_hash=digest,
                                         on_skip=report)
    total = scene.total_steps()
    show = scene.output["progress"] if progress is None else progress
    bar = None
    if show:
        left = None if total is None else max(total - sim.step_count, 0)
        bar = sim.add_recorder(Progress(left, figures=scene.series))
    t0 = _time.perf_counter()
    try:
        if "static" in scene.run:
            if resumed is None or sim.static_progress is not None:  # else it had ended
                sim.run_until_static(scene.run["tol"], max_steps=scene.run["max_steps"])
        elif total is not None and total > sim.step_count:
            sim.run(total - sim.step_count)
        for rec in recorders:  # the final state, when the last step is off a schedule
            rec.finish(sim)
    except InstabilityError:
        _close_all(sim.recorders)
        save_snapshot(sim, out / "unstable.npz")  # the state it blew up in, to inspect
        raise
    except BaseException:
        _write_last_state(sim, recorders)
        _close_all(sim.recorders)
        raise
    problems = _close_all(sim.recorders)
    if problems:
        raise problems[0]
    wall = _time.perf_counter() - t0
    files = []
    if scene.output["final_snapshot"]:
        files.append(str(save_snapshot(sim, out / "final.npz", scene_hash=digest)))
    if scene.output["plots"]:
        csvs = [r for r in recorders if isinstance(r, CsvRecorder) and r.path.exists()]
        if csvs:
            from .plots import plot_series

            files.append(str(plot_series(read_csv(csvs[0].path), out / "series.png",
                                         title=scene.title)))
    for rec in recorders:
        for attr in ("path", "directory"):
            p = getattr(rec, attr, None)
            if p is not None and Path(p).exists():
                files.append(str(p))
    result = RunResult(sim.step_count, sim.time, wall, resumed, headline(sim), files)
    summary = {"title": scene.title, **asdict(result), "dt": sim.dt,
               "particles": sim.state.n,
               "bonds": sum(law.n_bonds for law in sim.bond_laws),
               "stages": sim.describe()}
    _write("summary.json", (out / "summary.json").write_text,
           json.dumps(summary, indent=2), encoding="utf-8")
    del bar
    return result


def prepare_output(out: str | os.PathLike) -> Path:
    """Create the output folder ``out`` and prove it writable, or raise
    :class:`~dem.errors.InputError` naming it (before any step runs)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a folder: give a folder (it is "
                         "created when missing)")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".dem-write-test-{os.getpid()}"
        with open(probe, "wb") as fh:
            fh.write(b"0" * 4096)
            fh.flush()
            os.fsync(fh.fileno())
        probe.unlink()
    except OSError as exc:
        raise InputError(f"--out {out} cannot be written: [Errno {exc.errno}] "
                         f"{exc.strerror or exc}") from None
    return out


def scene_hash(scene: Scene) -> str:
    """SHA-256 of the scene's definition: everything but ``[run]``, ``[output]``,
    ``[[recorders]]`` and ``[[series]]``, which a resumed run may change."""
    kept = {k: v for k, v in scene.raw.items()
            if k not in ("run", "output", "recorders", "series")}
    text = json.dumps(kept, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _write(what: str, fn: Callable, *args, **kw):
    try:
        return fn(*args, **kw)
    except OSError as exc:
        raise OutputWriteError(args[-1] if what == "scene copy" else what, exc) from exc


def _write_last_state(sim, recorders: list) -> None:
    """An interrupted run: every recorder that has not failed records the state reached
    (a second failure is reported as a warning, the first error is the one raised)."""
    for rec in recorders:
        if rec.failed or rec.closed:
            continue
        try:
            rec.write(sim)
        except Exception as exc:  # noqa: BLE001 - reported; the run's own error goes on
            warnings.warn(f"{type(rec).__name__} could not record the last state: {exc}",
                          RuntimeWarning, stacklevel=3)


def _close_all(recorders: list) -> list[Exception]:
    """Close every recorder (each bounds its own flush), even when some fail; returns
    the errors, each also reported as a warning when more than one."""
    problems: list[Exception] = []
    for rec in recorders:
        try:
            rec.close()
        except Exception as exc:  # noqa: BLE001 - collected; the others still close
            problems.append(exc)
    for exc in problems[1:]:
        warnings.warn(f"also failed while closing: {exc}", RuntimeWarning, stacklevel=3)
    return problems
