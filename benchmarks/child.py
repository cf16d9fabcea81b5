"""A piece of code run in a fresh Python process, in this source tree or another one (a
checkout to compare against), and the JSON line it printed last."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def child_json(code: str, args: Iterable = (), *, tree: str | Path | None = None,
               env: Mapping[str, str] | None = None, timeout: float | None = None) -> dict:
    """Run ``python -c code args...`` with ``PYTHONPATH`` and the working folder set to
    ``tree`` (default: this tree) and ``env`` added to the environment; return the last
    line of its output that is a JSON object. Raises ``RuntimeError`` (with the end of
    its error output) when it fails, ``subprocess.TimeoutExpired`` past ``timeout`` s."""
    root = Path(tree).resolve() if tree is not None else ROOT
    full = {**os.environ, "PYTHONPATH": str(root), **(env or {})}
    p = subprocess.run([sys.executable, "-c", code, *map(str, args)], cwd=root, env=full,
                       capture_output=True, text=True, timeout=timeout)
    lines = [x for x in p.stdout.splitlines() if x.startswith("{")]
    if p.returncode or not lines:
        raise RuntimeError(f"{root}: exit status {p.returncode}\n{p.stderr[-2000:]}")
    return json.loads(lines[-1])
