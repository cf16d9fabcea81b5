"""The benchmark runner's own input and output: a misspelt section is refused before any
section runs, a new results folder is made before the first section, and the results
are written aside and renamed, so an interrupted write leaves the earlier ones whole."""

from __future__ import annotations

import json

import pytest

from benchmarks import run


def test_an_unknown_section_is_refused_before_any_runs(tmp_path, monkeypatch, capsys):
    ran = []
    monkeypatch.setitem(run.SECTIONS, "cheap", lambda quick: ran.append(quick) or {})
    with pytest.raises(SystemExit) as exc:
        run.main(["--only", "cheap,kernal", "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "unknown section 'kernal'" in err and "kernel" in err and "Traceback" not in err
    assert ran == [] and not (tmp_path / "out").exists()


def test_results_go_to_a_new_folder_and_keep_the_sections_before(tmp_path, monkeypatch):
    monkeypatch.setitem(run.SECTIONS, "one", lambda quick: {"rows": [{"x": 1.5}]})
    monkeypatch.setitem(run.SECTIONS, "two", lambda quick: {"rows": [{"y": 2}]})
    out = tmp_path / "new" / "folder"
    assert run.main(["--only", "one", "--quick", "--out", str(out)]) == 0
    assert run.main(["--only", "two", "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["sections"]["one"]["result"] == {"rows": [{"x": 1.5}]}
    assert res["sections"]["one"]["quick"] is True
    assert res["sections"]["two"]["result"] == {"rows": [{"y": 2}]}
    md = (out / "results.md").read_text()
    assert "## one" in md and "## two" in md and "(quick sizes)" in md
    assert sorted(p.name for p in out.iterdir()) == ["results.json", "results.md"]


def test_an_interrupted_write_leaves_the_results_before_it(tmp_path, monkeypatch):
    import pathlib

    monkeypatch.setitem(run.SECTIONS, "one", lambda quick: {"rows": [{"x": 1}]})
    assert run.main(["--only", "one", "--out", str(tmp_path)]) == 0
    before = (tmp_path / "results.json").read_text()
    write = pathlib.Path.write_text

    def killed(self, text, *args, **kwargs):  # the process dies half-way through a write
        write(self, text[: len(text) // 2], *args, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(pathlib.Path, "write_text", killed)
    monkeypatch.setitem(run.SECTIONS, "two", lambda quick: {"rows": [{"y": 2}]})
    with pytest.raises(KeyboardInterrupt):
        run.main(["--only", "two", "--out", str(tmp_path)])
    monkeypatch.undo()
    assert (tmp_path / "results.json").read_text() == before
    assert json.loads(before)["sections"]["one"]["result"] == {"rows": [{"x": 1}]}
