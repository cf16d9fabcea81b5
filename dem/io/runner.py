"""Run a scene into an output folder: recorders, checkpoints, restart, summary and plots.

``dem run SCENE.toml --out DIR`` calls :func:`run_scene`. The folder receives a
copy of the scene, what each recorder writes, ``final.npz`` (the end state, a
snapshot), ``summary.json`` and ``series.png`` when there is a CSV recorder. With
``resume=True`` the run continues from the newest checkpoint in the folder and
ends exactly where the uninterrupted run would have.
"""

from __future__ import annotations

import json
import os
import shutil
import time as _time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import InputError, InstabilityError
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
              resume: bool = False, progress: bool | None = None) -> RunResult:
    """Build (if given a path), record and run a scene into the folder ``out``.

    ``progress`` overrides the scene's ``output.progress`` (the bar is quiet anyway
    when stdout is not a terminal).
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if scene.path is not None and scene.path.resolve() != (out / "scene.toml").resolve():
        shutil.copyfile(scene.path, out / "scene.toml")
    sim = scene.sim
    recorders = make_recorders(scene, out)
    for rec in recorders:
        sim.add_recorder(rec)
    resumed = None
    if resume:
        ck = [r for r in recorders if isinstance(r, CheckpointRecorder)]
        if not ck:
            raise InputError("resume needs a checkpoint recorder in the scene: "
                             "[[recorders]] type = \"checkpoint\"")
        resumed = resume_from_checkpoint(sim, ck[0].directory)
    total = scene.total_steps()
    show = scene.output["progress"] if progress is None else progress
    bar = None
    if show:
        left = None if total is None else max(total - sim.step_count, 0)
        bar = sim.add_recorder(Progress(left, figures=scene.series))
    t0 = _time.perf_counter()
    try:
        if "static" in scene.run:
            sim.run_until_static(scene.run["tol"], max_steps=scene.run["max_steps"])
        elif total is not None and total > sim.step_count:
            sim.run(total - sim.step_count)
    except InstabilityError:
        save_snapshot(sim, out / "unstable.npz")  # the state it blew up in, to inspect
        raise
    finally:
        for rec in sim.recorders:
            rec.close()
    wall = _time.perf_counter() - t0
    files = []
    if scene.output["final_snapshot"]:
        files.append(str(save_snapshot(sim, out / "final.npz")))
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
    with open(out / "summary.json", "w", encoding="utf-8") as fh:
        json.dump({"title": scene.title, **asdict(result), "dt": sim.dt,
                   "particles": sim.state.n,
                   "bonds": sum(law.n_bonds for law in sim.bond_laws),
                   "stages": sim.describe()}, fh, indent=2)
    del bar
    return result
