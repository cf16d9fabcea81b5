"""State snapshots (npz or HDF5) that load back into a simulation: checkpoint and restart.

A snapshot holds the whole dynamic state of a :class:`~dem.Simulation`: every
particle array, every bond and contact law's per-bond and per-contact arrays
(forces, frames, strengths, broken flags, contact history), loads, pipeline
stage state, the step count, time and time step. Objects are walked
generically (their attributes), so a new law needs no code here; one that
keeps state in something that is not an array, number, string or plain
container can define ``snapshot_state() -> dict`` and ``restore_state(dict)``.

Operations and recorders (callables) are not saved: the script or scene that
built the simulation attaches them again. Restoring into a simulation built
the same way and running on gives results bit-identical to a run that was
never interrupted.
"""

from __future__ import annotations

import importlib
import json
import os
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

FORMAT_VERSION = 1
#: attributes of the simulation that are rebuilt rather than saved
_SIM_SKIP = {"operations", "recorders", "_pipeline", "_dt_estimate"}
_MAX_DEPTH = 8
_SCALARS = (bool, int, float, str, type(None))


# --------------------------------------------------------------------------- flatten
class _Flattener:
    def __init__(self):
        self.arrays: dict[str, np.ndarray] = {}
        self.nodes: dict[str, dict] = {}
        self.seen: dict[int, str] = {}
        self.skipped: list[str] = []
        self._alive: list[Any] = []  # keeps seen objects alive so their ids stay unique

    def add(self, path: str, value: Any, depth: int = 0) -> None:
        if isinstance(value, np.ndarray) or not isinstance(value, _SCALARS + (np.generic,)):
            key = id(value)
            if key in self.seen and not isinstance(value, (tuple,)):
                self.nodes[path] = {"t": "ref", "to": self.seen[key]}
                return
            self.seen[key] = path
            self._alive.append(value)
        if isinstance(value, np.ndarray):
            if value.dtype == object:
                self._skip(path, value)
                return
            self.arrays[path] = value
            self.nodes[path] = {"t": "array"}
        elif isinstance(value, np.generic):
            self.nodes[path] = {"t": "value", "v": value.item(), "np": value.dtype.str}
        elif isinstance(value, _SCALARS):
            self.nodes[path] = {"t": "value", "v": value}
        elif depth >= _MAX_DEPTH:
            self._skip(path, value)
        elif isinstance(value, (list, tuple)):
            self.nodes[path] = {"t": type(value).__name__, "n": len(value)}
            for k, v in enumerate(value):
                self.add(f"{path}/{k}", v, depth + 1)
        elif isinstance(value, dict):
            if not all(isinstance(k, (str, int)) and not isinstance(k, bool) for k in value):
                self._skip(path, value)
                return
            keys = list(value)
            self.nodes[path] = {"t": "dict", "keys": keys}
            for k in keys:
                self.add(f"{path}/{_esc(k)}", value[k], depth + 1)
        elif callable(value) or not hasattr(value, "__dict__") or isinstance(value, type):
            self._skip(path, value)
        else:
            cls = type(value)
            state = value.snapshot_state() if hasattr(value, "snapshot_state") else vars(value)
            if path == "sim":
                state = {k: v for k, v in state.items() if k not in _SIM_SKIP}
            keys = list(state)
            self.nodes[path] = {"t": "object", "class": f"{cls.__module__}:{cls.__qualname__}",
                                "keys": keys, "custom": hasattr(value, "restore_state")}
            for k in keys:
                self.add(f"{path}/{_esc(k)}", state[k], depth + 1)

    def _skip(self, path: str, value: Any) -> None:
        self.nodes[path] = {"t": "skipped", "type": type(value).__qualname__}
        self.skipped.append(f"{path} ({type(value).__qualname__})")


def _esc(key: str | int) -> str:
    return f"#{key}" if isinstance(key, int) else key.replace("%", "%25").replace("/", "%2F")


def snapshot_arrays(sim) -> tuple[dict[str, np.ndarray], dict]:
    """Flatten ``sim`` into ``(arrays, meta)``: arrays by path, and the JSON-able tree."""
    fl = _Flattener()
    fl.add("sim", sim)
    if sim._pipeline is not None:
        fl.add("stages", list(sim._pipeline.stages))
    meta = {"format": "dem-snapshot", "version": FORMAT_VERSION, "step": int(sim.step_count),
            "time": float(sim.time), "nodes": fl.nodes, "skipped": fl.skipped}
    return fl.arrays, meta


# --------------------------------------------------------------------------- files
def save_snapshot(sim, path: str | os.PathLike, *, format: str | None = None) -> Path:
    """Write the state of ``sim`` to ``path`` (``.npz`` or ``.h5``/``.hdf5``).

    The file is written beside the target and renamed into place, so a run
    killed while writing leaves the previous file intact. Returns the path.
    """
    path = Path(path)
    fmt = format or _format_of(path)
    arrays, meta = snapshot_arrays(sim)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    if fmt == "npz":
        payload = {f"a:{k}": v for k, v in arrays.items()}
        payload["meta"] = np.array(json.dumps(meta))
        with open(tmp, "wb") as fh:
            np.savez(fh, **payload)
    elif fmt == "hdf5":
        h5py = _h5py()
        with h5py.File(tmp, "w") as fh:
            fh.attrs["meta"] = json.dumps(meta)
            for k, v in arrays.items():
                fh.create_dataset(k, data=v)
    else:
        raise InputError(f"snapshot format = {fmt!r} is not one of ('npz', 'hdf5')")
    os.replace(tmp, path)
    return path


def read_snapshot(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict]:
    """Read a snapshot file as ``(arrays by path, meta)``, e.g. for analysis in a notebook:
    ``arrays["sim/state/pos"]``, ``arrays["sim/bond_laws/0/intact"]``."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"snapshot {path} does not exist")
    if _format_of(path) == "npz":
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k[2:]: z[k] for k in z.files if k.startswith("a:")}
    else:
        h5py = _h5py()
        with h5py.File(path, "r") as fh:
            meta = json.loads(fh.attrs["meta"])
            arrays = {}
            fh.visititems(lambda name, obj: arrays.__setitem__(name, obj[()])
                          if isinstance(obj, h5py.Dataset) else None)
    if meta.get("format") != "dem-snapshot":
        raise InputError(f"{path} is not a dem snapshot")
    return arrays, meta


def load_snapshot(sim, path: str | os.PathLike) -> dict:
    """Restore the state saved in ``path`` into ``sim`` (built the same way: same particles
    and laws). Arrays of matching shape are overwritten in place. Returns the meta."""
    arrays, meta = read_snapshot(path)
    _Restorer(arrays, meta["nodes"]).restore_sim(sim)
    if meta["skipped"]:
        warnings.warn("the snapshot could not hold " + ", ".join(meta["skipped"])
                      + "; the simulation keeps its own values for them", stacklevel=2)
    return meta


def load_simulation(path: str | os.PathLike):
    """Build a new simulation from a snapshot alone (without the script or scene).

    Operations, recorders and callables (``time_function`` of loads) are not in a
    snapshot: attach them again.
    """
    from ..simulation import Simulation

    arrays, meta = read_snapshot(path)
    r = _Restorer(arrays, meta["nodes"])
    sim = Simulation(r.build("sim/state"))
    r.restore_sim(sim)
    if meta["skipped"]:
        warnings.warn("the snapshot could not hold " + ", ".join(meta["skipped"])
                      + "; set them again", stacklevel=2)
    return sim


# --------------------------------------------------------------------------- restore
class _Restorer:
    def __init__(self, arrays: dict[str, np.ndarray], nodes: dict[str, dict]):
        self.arrays = arrays
        self.nodes = nodes
        self.live: dict[str, Any] = {}

    def restore_sim(self, sim) -> None:
        self.restore_into(sim, "sim")
        sim._invalidate()
        if "stages" in self.nodes:
            stages = sim.pipeline.stages  # assembled and set up afresh, then given their state
            n = self.nodes["stages"]["n"]
            if len(stages) != n:
                raise InputError(f"the snapshot has {n} pipeline stages, the simulation "
                                 f"{len(stages)}: it was built from another scene")
            for k, st in enumerate(stages):
                node = self.nodes[f"stages/{k}"]
                if node["t"] == "object" and node["class"] == _cls_name(st):
                    self.restore_into(st, f"stages/{k}")

    def value(self, path: str, current: Any = None) -> Any:
        """The saved value at ``path``, reusing ``current`` (in place) where it fits."""
        node = self.nodes[path]
        t = node["t"]
        if t == "array":
            saved = self.arrays[path]
            if (isinstance(current, np.ndarray) and current.shape == saved.shape
                    and current.dtype == saved.dtype and current.flags.writeable):
                current[...] = saved
                out = current
            else:
                out = np.array(saved)
        elif t == "value":
            out = np.dtype(node["np"]).type(node["v"]) if "np" in node else node["v"]
        elif t == "ref":
            out = self.live.get(node["to"])
        elif t in ("list", "tuple"):
            cur = current if isinstance(current, list) and t == "list" else None
            items = []
            for k in range(node["n"]):
                old = cur[k] if cur is not None and k < len(cur) else None
                items.append(self.value(f"{path}/{k}", old))
            if cur is not None:
                cur[:] = items
                out = cur
            else:
                out = items if t == "list" else tuple(items)
        elif t == "dict":
            cur = current if isinstance(current, dict) else None
            d = {k: self.value(f"{path}/{_esc(k)}", None if cur is None else cur.get(k))
                 for k in node["keys"]}
            if cur is not None:
                cur.clear()
                cur.update(d)
                out = cur
            else:
                out = d
        elif t == "object":
            if current is not None and _cls_name(current) == node["class"]:
                self.restore_into(current, path)
                out = current
            else:
                out = self.build(path)
        else:  # skipped: keep what the live simulation has
            out = current
        self.live[path] = out
        return out

    def build(self, path: str) -> Any:
        node = self.nodes[path]
        mod, _, qual = node["class"].partition(":")
        cls: Any = importlib.import_module(mod)
        for part in qual.split("."):
            cls = getattr(cls, part)
        obj = cls.__new__(cls)
        self.restore_into(obj, path)
        return obj

    def restore_into(self, obj: Any, path: str) -> None:
        node = self.nodes[path]
        self.live[path] = obj
        state = {}
        for k in node["keys"]:
            cur = getattr(obj, k, None) if isinstance(k, str) else None
            sub = f"{path}/{_esc(k)}"
            if self.nodes[sub]["t"] == "skipped":
                continue
            state[k] = self.value(sub, cur)
        if node.get("custom") and hasattr(obj, "restore_state"):
            obj.restore_state(state)
        else:
            for k, v in state.items():
                setattr(obj, k, v)


def _cls_name(obj: Any) -> str:
    return f"{type(obj).__module__}:{type(obj).__qualname__}"


def _format_of(path: Path) -> str:
    suf = path.suffix.lower()
    if suf == ".npz":
        return "npz"
    if suf in (".h5", ".hdf5"):
        return "hdf5"
    raise InputError(f"snapshot file {path.name!r} must end in .npz, .h5 or .hdf5")


def _h5py():
    try:
        import h5py
    except ImportError as exc:  # pragma: no cover - h5py is a dependency
        raise InputError("HDF5 snapshots need h5py (pip install h5py); use .npz") from exc
    return h5py


# --------------------------------------------------------------------------- checkpoints
_CKPT = re.compile(r"^checkpoint_(\d+)\.(npz|h5|hdf5)$")


def checkpoint_files(directory: str | os.PathLike) -> list[tuple[int, Path]]:
    """``(step, path)`` of the checkpoints in ``directory``, oldest first."""
    d = Path(directory)
    if not d.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in d.iterdir() if (m := _CKPT.match(p.name))]
    return sorted(found)


def latest_checkpoint(directory: str | os.PathLike) -> Path | None:
    """The checkpoint with the highest step in ``directory``, or ``None``."""
    files = checkpoint_files(directory)
    return files[-1][1] if files else None
