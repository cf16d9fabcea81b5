"""The command line as a user meets it: help pages with defaults, dem run writing to
runs/<scene name>/ in the current folder and talking while it runs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from dem.cli import COMMANDS, build_parser
from dem.io.progress import KernelCount, kernel_count, kernel_report
from dem.scene_command import default_output

SCENE = """
title = "Short cantilever"
[simulation]
damping = 0.1
[particles]
radius = 0.025
density = 7850
[particles.line]
n = 5
length = 0.2
direction = [1, 0, 0]
[[bonds]]
group = "line"
E = 200e9
nu = 0.3
[[supports]]
nodes = "start"
dofs = "all"
[[loads]]
nodes = "end"
force = [0, -100, 0]
[run]
steps = 3000
[[recorders]]
type = "csv"
every = 500
"""


def _help(capsys, *argv: str) -> str:
    """What ``dem [ARGV] --help`` prints."""
    with pytest.raises(SystemExit) as done:
        build_parser().parse_args([*argv, "--help"])
    assert done.value.code == 0
    return capsys.readouterr().out


def test_top_help_is_written_for_users(capsys):
    text = _help(capsys)
    assert "Edinburgh Bonded" in text and "Start with:" in text
    assert "subcommands registered by name" not in text  # not the module docstring
    for name in COMMANDS:
        assert f"dem {name}" in text or f"    {name}" in text


def test_subcommand_help_gives_the_defaults(capsys):
    text = _help(capsys, "compress")
    for shown in ("(default: 1)", "(default: runs/compress)", "(default: 0.004)",
                  "(default: 0.6)"):
        assert shown in text, shown
    assert "(default: None)" not in text and "(default: False)" not in text
    run = _help(capsys, "run")
    assert "runs/<scene file name>" in run and "(default: None)" not in run


def test_run_writes_to_runs_scene_name_in_the_current_folder():
    assert default_output(Path("examples/scenes/ring.toml")) == Path("runs/ring")


def test_kernel_line_says_compiled_or_loaded():
    now = kernel_count()
    assert kernel_report(now, 1.0, 50) is None  # nothing new: no line
    loaded = kernel_report(KernelCount(now.signatures - 2, now.compiled), 1.25, 50)
    assert loaded == "loaded 2 compiled numba kernels from the cache: the first 50 steps " \
                     "took 1.2 s"
    fresh = kernel_report(KernelCount(now.signatures - 3, now.compiled - 1), 30.0, 50)
    assert fresh.startswith("compiled 1 numba kernels (first use") and "loaded 2" in fresh


def test_dem_run_in_a_log_talks_and_writes_under_runs(tmp_path):
    (tmp_path / "short.toml").write_text(SCENE)
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    out = subprocess.run([sys.executable, "-m", "dem.cli", "run", "short.toml"], cwd=tmp_path,
                         capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "runs" / "short" / "summary.json").exists()
    lines = out.stdout.splitlines()
    # stdout is a pipe: progress lines anyway, and one on the kernels of the first steps
    assert any("numba kernels" in ln and "the first" in ln for ln in lines), out.stdout
    assert any("step 3000/3000" in ln for ln in lines), out.stdout
    assert lines[-1] == "output in runs/short"


def test_the_dem_command_exits_with_main_s_code_after_freezing_the_heap(monkeypatch):
    import gc

    import dem.cli
    from dem.io.scene import tomllib  # tomli before Python 3.11

    pyproject = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml")
                              .read_text())
    assert pyproject["project"]["scripts"]["dem"] == "dem.cli:entry"
    frozen = []

    def main():
        assert frozen == []  # the heap is frozen after the work, not before
        return 3

    monkeypatch.setattr(dem.cli, "main", main)
    monkeypatch.setattr(gc, "freeze", lambda: frozen.append(True))
    with pytest.raises(SystemExit) as exit_:
        dem.cli.entry()
    assert exit_.value.code == 3 and frozen == [True]
