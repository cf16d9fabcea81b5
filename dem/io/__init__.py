"""Outputs and the user's workflow: recorders, snapshots and restart, scene files, progress,
plots.

Recorders are attached with ``sim.add_recorder(...)`` and write on a schedule::

    sim.add_recorder(dem.io.RerunRecorder("run.rrd", every=200, colour_by="damage"))
    sim.add_recorder(dem.io.CsvRecorder("series.csv", every=20))
    sim.add_recorder(dem.io.VtkRecorder("vtk", interval=1e-4))
    sim.add_recorder(dem.io.CheckpointRecorder("checkpoints", every=10_000))
    sim.add_recorder(dem.io.RerunRecorder("crack.rrd", events=dem.io.Events(broken=0.005)))

Heavy libraries (rerun, meshio, matplotlib, h5py) are imported only when used.
"""

from .base import Recorder, Schedule
from .checkpoint import CheckpointRecorder, resume_from_checkpoint
from .csv_recorder import CsvRecorder, read_csv
from .events import Events
from .progress import Progress
from .rerun_recorder import RerunRecorder
from .snapshot import (
    latest_checkpoint,
    load_simulation,
    load_snapshot,
    read_snapshot,
    save_snapshot,
)
from .stability import StabilityGuard
from .vtk import VtkRecorder, read_pvd

__all__ = [
    "CheckpointRecorder",
    "CsvRecorder",
    "Events",
    "Progress",
    "Recorder",
    "RerunRecorder",
    "Schedule",
    "StabilityGuard",
    "VtkRecorder",
    "latest_checkpoint",
    "load_simulation",
    "load_snapshot",
    "read_csv",
    "read_pvd",
    "read_snapshot",
    "resume_from_checkpoint",
    "save_snapshot",
]
