"""The committed studies page is what its committed run records give: written again from
``docs/studies/records`` (runs, fabric specimens, wall profiles), every line of
``docs/thesis-studies.md`` comes back, so no number on the page can drift from the runs
behind it, and a fresh clone regenerates the page (and its figures) without running a
study."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from dem.lab.studies import cached_results
from dem.lab.studies_report import write_report

ROOT = Path(__file__).resolve().parents[1]
RECORDS = ROOT / "docs" / "studies" / "records"
PAGE = ROOT / "docs" / "thesis-studies.md"
COMMAND = "dem studies --cache docs/studies/records --out docs"
DATE = re.compile(r"page written \d{4}-\d{2}-\d{2}")  # of the writing, not of the runs


def _present_source(page: str) -> str:
    """The model source the committed page names as present when it was written."""
    found = re.search(r"present model source \(`(\w+)`\)", page)
    assert found, "the page names no model source"
    return found.group(1)


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> tuple[str, str]:
    committed = PAGE.read_text()
    res = cached_results("small", cache=RECORDS)
    res.code = _present_source(committed)  # as when the page was written
    out = tmp_path_factory.mktemp("page")
    page = write_report(res, out, command=COMMAND, figures=False).read_text()
    assert not (out / "studies").exists()  # no figures asked for, none written
    return committed, page


def test_every_study_and_run_has_its_record():
    res = cached_results("small", cache=RECORDS)
    assert res.missing == []
    assert len(res.rows) == len(res.plan.runs)
    assert len(res.fabric) == 3 and set(res.walls) == {"moulded", "cored"}


def test_the_committed_page_is_written_again_from_its_records(written):
    committed, page = written
    assert f"Regenerate with `{COMMAND}`" in committed
    want = DATE.sub("-", committed).splitlines()
    got = DATE.sub("-", page).splitlines()
    assert len(got) == len(want)
    for k, (a, b) in enumerate(zip(want, got)):
        assert a == b, f"line {k + 1} differs:\ncommitted: {a[:300]}\nrecords:   {b[:300]}"


def test_a_changed_record_changes_the_page(written, tmp_path):
    """The comparison can fail: one run's f_c moved by 1 % shows on the page."""
    import shutil

    committed, _ = written
    cache = tmp_path / "records"
    shutil.copytree(RECORDS, cache, ignore=shutil.ignore_patterns("specimens"))
    res = cached_results("small", cache=cache)
    ref = next(r for r in res.plan.runs if not r.changes and r.seed == 0 and r.packing == 1)
    res.rows[ref]["f_c (MPa)"] *= 1.01
    res.code = _present_source(committed)
    page = write_report(res, tmp_path / "out", command=COMMAND, figures=False).read_text()
    assert DATE.sub("", page) != DATE.sub("", committed)
