"""State snapshots (npz or HDF5) that load back into a simulation: checkpoint and restart.

A snapshot holds the whole dynamic state of a :class:`~dem.Simulation`: every
particle array, every bond and contact law's per-bond and per-contact arrays
(forces, frames, strengths, broken flags, contact history), loads, pipeline
stage state, the step count, time and time step. Objects are walked
generically (their attributes), so a new law needs no code here; one that
keeps state in something that is not an array, number, string or plain
container can define ``snapshot_state() -> dict`` and ``restore_state(dict)``.

Operations that are objects (a monitor with its rows) are saved with their
state; lambdas, closures and recorders are not: the script or scene that built
the simulation attaches them again. Restoring into a simulation built the same
way and running on gives results bit-identical to a run that was never
interrupted.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import re
import types
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DamagedFileError, InputError, OutputWriteError

FORMAT_VERSION = 2  # 2: checksum and scene fingerprint
#: attributes of the simulation that are rebuilt rather than saved
_SIM_SKIP = {"recorders", "_pipeline", "_dt_estimate"}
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
            keys = list(value)
            if all(isinstance(k, (str, int)) and not isinstance(k, bool) for k in keys):
                self.nodes[path] = {"t": "dict", "keys": keys}
                for k in keys:
                    self.add(f"{path}/{_esc(k)}", value[k], depth + 1)
            elif all(_plain_tuple(k) for k in keys):  # keys such as material pairs (0, 1)
                self.nodes[path] = {"t": "dict", "tuple_keys": [list(k) for k in keys]}
                for n, k in enumerate(keys):
                    self.add(f"{path}/@{n}", value[k], depth + 1)
            else:
                self._skip(path, value)
        elif (name := _importable_name(value)) is not None:
            self.nodes[path] = {"t": "function", "name": name}
        elif _opaque(value):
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


def _opaque(value: Any) -> bool:
    """Not walked: functions, methods, classes, compiled kernels, objects without
    attributes. An object that is callable (a monitor run as an operation) is walked."""
    if isinstance(value, (types.FunctionType, types.MethodType, types.BuiltinFunctionType,
                          type)) or not hasattr(value, "__dict__"):
        return True
    return callable(value) and type(value).__module__.split(".")[0] in (
        "numba", "functools", "builtins")


def _plain_tuple(key: Any) -> bool:
    return isinstance(key, tuple) and all(
        isinstance(x, (str, int)) and not isinstance(x, bool) for x in key)


def _importable_name(value: Any) -> str | None:
    """``module:qualname`` of a plain function that importing finds again, else ``None``
    (lambdas, closures, methods and compiled kernels are not saved)."""
    if not isinstance(value, types.FunctionType) or "<" in value.__qualname__:
        return None
    try:
        found = _resolve(value.__module__, value.__qualname__)
    except (ImportError, AttributeError):
        return None
    return f"{value.__module__}:{value.__qualname__}" if found is value else None


def _resolve(module: str, qualname: str) -> Any:
    obj: Any = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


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
def fingerprint(sim, scene_hash: str | None = None) -> dict:
    """What identifies the scene a snapshot belongs to: particle count, bonds per bond law,
    law classes and (from a scene file) a hash of its definition."""
    return {"particles": int(sim.state.n),
            "bonds": [int(getattr(law, "n_bonds", 0)) for law in sim.bond_laws],
            "laws": [type(law).__qualname__ for law in sim.bond_laws + sim.contact_laws],
            "scene": scene_hash}


def save_snapshot(sim, path: str | os.PathLike, *, format: str | None = None,
                  scene_hash: str | None = None) -> Path:
    """Write the state of ``sim`` to ``path`` (``.npz`` or ``.h5``/``.hdf5``).

    The file is written beside the target, flushed to disk (fsync) and renamed into
    place, so a run killed while writing leaves the previous file intact. It carries a
    SHA-256 checksum of its content and the scene's :func:`fingerprint` (``scene_hash``
    names the scene file's definition). Returns the path; a failed write raises
    :class:`~dem.errors.OutputWriteError` naming the file and leaves no partial file.
    """
    path = Path(path)
    fmt = format or _format_of(path)
    if fmt not in ("npz", "hdf5"):
        raise InputError(f"snapshot format = {fmt!r} is not one of ('npz', 'hdf5')")
    arrays, meta = snapshot_arrays(sim)
    meta["fingerprint"] = fingerprint(sim, scene_hash)
    meta["checksum"] = _checksum(arrays, meta)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if fmt == "npz":
            payload = {f"a:{k}": v for k, v in arrays.items()}
            payload["meta"] = np.array(json.dumps(meta))
            with open(tmp, "wb") as fh:
                np.savez(fh, **payload)
                fh.flush()
                os.fsync(fh.fileno())
        else:
            h5py = _h5py()
            with h5py.File(tmp, "w") as fh:
                fh.attrs["meta"] = json.dumps(meta)
                for k, v in arrays.items():
                    fh.create_dataset(k, data=v)
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputWriteError(path, exc) from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def read_snapshot(path: str | os.PathLike, *, verify: bool = True
                  ) -> tuple[dict[str, np.ndarray], dict]:
    """Read a snapshot file as ``(arrays by path, meta)``, e.g. for analysis in a notebook:
    ``arrays["sim/state/pos"]``, ``arrays["sim/bond_laws/0/intact"]``.

    A truncated, zeroed or otherwise damaged file, or one whose checksum does not match
    its content, raises :class:`~dem.errors.DamagedFileError` naming the file."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"snapshot {path} does not exist")
    if path.is_dir():
        raise InputError(f"snapshot {path} is a directory, not a file")
    fmt = _format_of(path)
    try:
        if fmt == "npz":  # the file is ours to close, also when numpy cannot parse it
            with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                arrays = {k[2:]: z[k] for k in z.files if k.startswith("a:")}
        else:
            h5py = _h5py()
            with h5py.File(path, "r") as fh:
                meta = json.loads(fh.attrs["meta"])
                arrays = {}
                fh.visititems(lambda name, obj: arrays.__setitem__(name, obj[()])
                              if isinstance(obj, h5py.Dataset) else None)
    except OSError as exc:
        if exc.errno is not None:  # a read error of the disk, not of the content
            raise
        raise DamagedFileError(f"snapshot {path} is damaged: {exc}") from None
    except Exception as exc:  # noqa: BLE001 - any failure to parse means a damaged file
        raise DamagedFileError(f"snapshot {path} is damaged or not a snapshot "
                               f"({type(exc).__name__}: {exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != "dem-snapshot":
        raise InputError(f"{path} is not a dem snapshot")
    if verify and "checksum" in meta:
        saved = meta.pop("checksum")
        if _checksum(arrays, meta) != saved:
            raise DamagedFileError(f"snapshot {path} is damaged: its checksum does not "
                                   "match its content")
        meta["checksum"] = saved
    return arrays, meta


def check_fingerprint(sim, meta: dict, path, scene_hash: str | None = None) -> None:
    """Refuse a snapshot of another scene: particle count, bonds, laws, scene hash."""
    saved = meta.get("fingerprint")
    if saved is None:  # written before fingerprints (format 1): nothing to compare
        return
    mine = fingerprint(sim, scene_hash)
    for key, what in (("particles", "particles"), ("bonds", "bonds per bond law"),
                      ("laws", "laws")):
        if saved[key] != mine[key]:
            raise InputError(f"{path} is a snapshot of another scene: it holds {saved[key]} "
                             f"{what}, this simulation {mine[key]}")
    if scene_hash is not None and saved.get("scene") not in (None, scene_hash):
        raise InputError(f"{path} is a checkpoint of another scene file: the scene's "
                         "definition changed since it was written (only [run], [output], "
                         "[[recorders]] and [[series]] may change for a resume)")


def load_snapshot(sim, path: str | os.PathLike, *, scene_hash: str | None = None) -> dict:
    """Restore the state saved in ``path`` into ``sim`` (built the same way: same particles
    and laws; a snapshot of another scene is refused). Arrays of matching shape are
    overwritten in place. Returns the meta."""
    arrays, meta = read_snapshot(path)
    check_fingerprint(sim, meta, path, scene_hash)
    r = _Restorer(arrays, meta["nodes"])
    r.restore_sim(sim)
    # the live simulation's operations (recorders, a guard) are its own to keep
    skipped = [e for e in meta["skipped"] if not e.startswith("sim/operations/")]
    lacking = _lacking(sim, skipped) + r.missing
    if lacking:
        warnings.warn("the snapshot could not hold " + ", ".join(lacking)
                      + "; the simulation keeps its own values for them", stacklevel=2)
    return meta


def load_simulation(path: str | os.PathLike):
    """Build a new simulation from a snapshot alone (without the script or scene).

    Lambdas and closures (a ``time_function`` written inline, operations, recorders) are
    not in a snapshot: attach them again; plain functions of an importable module are
    found again by name. A warning names what is missing.
    """
    from ..simulation import Simulation

    arrays, meta = read_snapshot(path)
    r = _Restorer(arrays, meta["nodes"])
    sim = Simulation(r.build("sim/state"))
    r.restore_sim(sim)
    lacking = _lacking(sim, meta["skipped"]) + r.missing
    sim.operations = [(every, fn) for every, fn in sim.operations if fn is not None]
    if lacking:
        warnings.warn("the snapshot could not hold " + ", ".join(lacking)
                      + "; set them again", stacklevel=2)
    return sim


def _checksum(arrays: dict[str, np.ndarray], meta: dict) -> str:
    h = hashlib.sha256(json.dumps(meta, sort_keys=True).encode())
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(f"{k}|{a.dtype.str}|{a.shape}".encode())
        h.update(a.view(np.uint8).reshape(-1) if a.size else b"")
    return h.hexdigest()


def _fsync_dir(directory: Path) -> None:
    """Make a rename durable (POSIX); a no-op where directories cannot be opened."""
    if not hasattr(os, "O_DIRECTORY"):  # Windows: directories cannot be opened
        return
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


_MISSING = object()


def _lacking(sim, skipped: list[str]) -> list[str]:
    """The skipped entries the restored simulation has no value for (pipeline set-up
    rebuilds compiled kernels and caches; a lambda it cannot rebuild stays missing)."""
    out = []
    for entry in skipped:
        path = entry.rsplit(" (", 1)[0]
        if _lookup(sim, path) in (_MISSING, None):
            out.append(entry)
    return out


def _lookup(sim, path: str) -> Any:
    parts = path.split("/")
    if parts[0] == "sim":
        obj: Any = sim
    elif parts[0] == "stages":
        obj = sim.pipeline.stages
    else:
        return _MISSING
    for part in parts[1:]:
        try:
            if isinstance(obj, (list, tuple)):
                obj = obj[int(part)]
            elif isinstance(obj, dict):
                if part.startswith("@"):
                    obj = obj[list(obj)[int(part[1:])]]
                else:
                    key = int(part[1:]) if part.startswith("#") else _unesc(part)
                    obj = obj[key]
            elif hasattr(obj, "snapshot_state"):
                return True  # the object keeps its own state: cannot tell, trust it
            else:
                obj = getattr(obj, _unesc(part))
        except (IndexError, KeyError, ValueError, AttributeError):
            return _MISSING
    return obj


def _unesc(part: str) -> str:
    return part.replace("%2F", "/").replace("%25", "%")


# --------------------------------------------------------------------------- restore
class _Restorer:
    def __init__(self, arrays: dict[str, np.ndarray], nodes: dict[str, dict]):
        self.arrays = arrays
        self.nodes = nodes
        self.live: dict[str, Any] = {}
        self.missing: list[str] = []

    def restore_sim(self, sim) -> None:
        self.restore_into(sim, "sim")
        sim._invalidate()
        if "stages" in self.nodes:
            stages = sim.pipeline.stages  # assembled and set up afresh, then given their state
            n = self.nodes["stages"]["n"]
            if len(stages) != n:
                raise InputError(f"the snapshot has {n} pipeline stages, the simulation "
                                 f"{len(stages)}: it was built from another scene")
            # setting the stages up may reset state the laws keep (a detector's
            # reference positions, a forced rebuild): the saved state goes over it again
            self.live.clear()
            self.restore_into(sim, "sim")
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
                if isinstance(current, np.ndarray) and not current.flags.writeable:
                    out.setflags(write=False)  # a read-only array (a wall's) stays so
        elif t == "value":
            out = np.dtype(node["np"]).type(node["v"]) if "np" in node else node["v"]
        elif t == "ref":
            out = self.live.get(node["to"])
        elif t in ("list", "tuple"):
            cur = current if isinstance(current, (list, tuple)) else None
            n = node["n"]
            if cur and len(cur) != n and self._items_skipped(path, n):
                return current  # e.g. other operations attached: keep the live list
            items = [self.value(f"{path}/{k}", cur[k] if cur is not None and k < len(cur)
                                else None) for k in range(n)]
            if t == "list" and isinstance(current, list):
                current[:] = items
                out = current
            else:
                out = items if t == "list" else tuple(items)
        elif t == "dict":
            cur = current if isinstance(current, dict) else None
            if "tuple_keys" in node:
                keys = [tuple(k) for k in node["tuple_keys"]]
                subs = [f"{path}/@{n}" for n in range(len(keys))]
            else:
                keys = node["keys"]
                subs = [f"{path}/{_esc(k)}" for k in keys]
            d = {k: self.value(sub, None if cur is None else cur.get(k))
                 for k, sub in zip(keys, subs)}
            if cur is not None:
                cur.clear()
                cur.update(d)
                out = cur
            else:
                out = d
        elif t == "function":
            try:
                out = _resolve(*node["name"].split(":"))
            except (ImportError, AttributeError):
                self.missing.append(f"{path} (function {node['name']} cannot be imported)")
                out = current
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

    def _items_skipped(self, path: str, n: int) -> bool:
        """Some items of the list at ``path`` (or members of its tuples, as in
        ``operations``: ``(every, function)``) are not in the snapshot."""
        for k in range(n):
            node = self.nodes[f"{path}/{k}"]
            subs = [f"{path}/{k}/{m}" for m in range(node["n"])] if node["t"] == "tuple" else []
            if any(self.nodes[p]["t"] == "skipped" for p in [f"{path}/{k}", *subs]):
                return True
        return False

    def build(self, path: str) -> Any:
        node = self.nodes[path]
        cls = _resolve(*node["class"].split(":"))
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
                # object.__setattr__ also fills frozen dataclasses (a Material)
                object.__setattr__(obj, k, v)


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
