"""The README's two commands: the main job is the line the fresh-clone benchmark runs, and
CI runs the README's test command as written."""

from __future__ import annotations

from pathlib import Path

from benchmarks.fresh_clone import readme_command

ROOT = Path(__file__).resolve().parents[1]


def _code_lines(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if line.startswith("    ")]


def test_main_job_and_test_command_come_first_and_ci_runs_the_test_command():
    lines = _code_lines((ROOT / "README.md").read_text())
    main, tests = lines[0], lines[1]
    assert readme_command() == main and main.endswith("dem compress")
    assert main.startswith("python3 -m venv .venv && ") and "pytest" in tests
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
          if line.strip() and not line.startswith(("#", "set ", "cd ", "export "))]
    assert ci == [tests]
