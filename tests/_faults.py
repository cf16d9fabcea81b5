"""Helpers of the fault-injection tests: scenes cut short, bitwise comparison of outputs,
and a ``dem run`` subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import tomllib

from dem.io import read_snapshot, save_snapshot

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "examples" / "scenes"


def short_scene(name: str, steps: int, checkpoint_every: int, *, csv_every: int = 50,
                rerun_every: int | None = None) -> dict:
    """``examples/scenes/<name>.toml`` run for ``steps`` steps, with a checkpoint recorder
    and a CSV (and optionally a rerun) recorder on step schedules; no progress, no plots."""
    doc = tomllib.loads((SCENES / f"{name}.toml").read_text())
    doc["run"] = {"steps": steps}
    doc["recorders"] = [{"type": "checkpoint", "every": checkpoint_every, "keep": 3},
                        {"type": "csv", "every": csv_every}]
    if rerun_every is not None:
        doc["recorders"].append({"type": "rerun", "every": rerun_every})
    doc["output"] = {"progress": False, "plots": False}
    return doc


def toml_text(doc: dict) -> str:
    """A scene dict back as TOML (the subset the example scenes use)."""
    lines: list[str] = []

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    def table(prefix: str, t: dict) -> None:
        for k, v in t.items():
            if not isinstance(v, dict) and not (isinstance(v, list) and v
                                                and isinstance(v[0], dict)):
                lines.append(f"{k} = {value(v)}")
        for k, v in t.items():
            name = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                lines.append(f"[{name}]")
                table(name, v)
            elif isinstance(v, list) and v and isinstance(v[0], dict):
                for item in v:
                    lines.append(f"[[{name}]]")
                    table(name, item)

    table("", doc)
    return "\n".join(lines) + "\n"


def snapshot_arrays(path: Path) -> dict[str, np.ndarray]:
    return read_snapshot(path)[0]


def sim_arrays(sim, tmp: Path) -> dict[str, np.ndarray]:
    """Every array of a simulation's state (particles, every law, contact history), as
    its snapshot holds them."""
    return snapshot_arrays(save_snapshot(sim, tmp))


def assert_same_arrays(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    """Same keys, and every array equal bit for bit (NaN equals NaN as bytes)."""
    assert a.keys() == b.keys(), set(a) ^ set(b)
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape, k
        assert np.ascontiguousarray(a[k]).tobytes() == np.ascontiguousarray(b[k]).tobytes(), k


def dem_run(*args: str, timeout: float = 180, **popen) -> subprocess.CompletedProcess:
    """``python -m dem.cli run ARGS`` from the repository, output captured."""
    return subprocess.run([sys.executable, "-m", "dem.cli", "run", *args], env=dem_env(),
                          capture_output=True, text=True, timeout=timeout, cwd=popen.get("cwd"))


def dem_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env
