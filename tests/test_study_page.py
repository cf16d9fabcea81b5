"""The committed studies pages are what their committed run records give: written again
from ``docs/studies/records`` (runs, fabric specimens, wall profiles), every line of
``docs/thesis-studies.md`` (the 50 x 100 mm specimen) and of
``docs/thesis-studies-thesis-size.md`` comes back, so no number on a page can drift from
the runs behind it, and a fresh clone regenerates the pages (and their figures) without
running a study."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from dem.lab.studies import cached_results
from dem.lab.studies_report import write_report

ROOT = Path(__file__).resolve().parents[1]
RECORDS = ROOT / "docs" / "studies" / "records"
#: each size's page, the command its header names and the reference runs it was made with
PAGES = {"small": (ROOT / "docs" / "thesis-studies.md",
                   "dem studies --choice-draws 5 --cache docs/studies/records --out docs",
                   {"choice_draws": 5}),
         "thesis": (ROOT / "docs" / "thesis-studies-thesis-size.md",
                    "dem studies --size thesis --noise-seeds 2 --choice-draws 2 --cache "
                    "docs/studies/records --out docs", {"noise_seeds": 2, "choice_draws": 2})}
#: the pages whose every run has its committed record
RECORDED = ["small", "thesis"]
DATE = re.compile(r"page written \d{4}-\d{2}-\d{2}")  # of the writing, not of the runs


def _present_source(page: str) -> str:
    """The model source the committed page names as present when it was written."""
    found = re.search(r"present model source \(`(\w+)`\)", page)
    assert found, "the page names no model source"
    return found.group(1)


@pytest.fixture(scope="module", params=RECORDED)
def written(request, tmp_path_factory) -> tuple[str, str, str]:
    size = request.param
    path, command, kw = PAGES[size]
    committed = path.read_text()
    res = cached_results(size, cache=RECORDS, **kw)
    res.code = _present_source(committed)  # as when the page was written
    out = tmp_path_factory.mktemp("page")
    page = write_report(res, out, command=command, figures=False).read_text()
    assert not any(out.glob("studies*"))  # no figures asked for, none written
    return size, committed, page


@pytest.mark.parametrize("size", RECORDED)
def test_every_study_and_run_has_its_record(size):
    res = cached_results(size, cache=RECORDS, **PAGES[size][2])
    assert res.missing == []
    assert len(res.rows) == len(res.plan.runs)
    assert len(res.fabric) == 3 and set(res.walls) == {"moulded", "cored"}


def test_the_committed_page_is_written_again_from_its_records(written):
    size, committed, page = written
    assert f"Regenerate with `{PAGES[size][1]}`" in committed
    want = DATE.sub("-", committed).splitlines()
    got = DATE.sub("-", page).splitlines()
    assert len(got) == len(want)
    for k, (a, b) in enumerate(zip(want, got)):
        assert a == b, f"line {k + 1} differs:\ncommitted: {a[:300]}\nrecords:   {b[:300]}"


def test_a_changed_record_changes_the_page(written, tmp_path):
    """The comparison can fail: one run's f_c moved by 1 % shows on the page."""
    import shutil

    size, committed, _ = written
    cache = tmp_path / "records"
    shutil.copytree(RECORDS, cache, ignore=shutil.ignore_patterns("specimens"))
    res = cached_results(size, cache=cache, **PAGES[size][2])
    ref = next(r for r in res.plan.runs if not r.changes and r.seed == 0 and r.packing == 1)
    res.rows[ref]["f_c (MPa)"] *= 1.01
    res.code = _present_source(committed)
    page = write_report(res, tmp_path / "out", command=PAGES[size][1],
                        figures=False).read_text()
    assert DATE.sub("", page) != DATE.sub("", committed)


def _row(page: str, start: str) -> list[str]:
    line = next(x for x in page.splitlines() if x.startswith(f"| {start}"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_the_reference_section_reads_as_the_thesis_built_its_checks():
    """Table 4.7, Fig 4.15's constructions and Fig 4.10 on the small page, against the
    closed forms they come from: E_cm = 22 (f_c/10)^(1/3) GPa (the thesis'), 22
    (f_c/10)^0.3 (EN 1992-1-1), the thesis' run 3 at -10.8 % (28.47 against 31.92 GPa)."""
    from dem.lab.studies import make_run

    page = PAGES["small"][0].read_text()
    res = cached_results("small", cache=RECORDS, **PAGES["small"][2])
    ref = res.rows[make_run("small", 0, {})]
    fc, ec = ref["f_c (MPa)"], ref["E_c(0.4) (GPa)"]
    assert float(_row(page, "f_c (MPa)")[1]) == pytest.approx(fc, abs=0.006)
    assert _row(page, "f_c (MPa)")[4:6] == ["10-70", "yes"]
    thesis = _row(page, "the thesis' (Fig 4.15)")
    e_cm = 22.0 * (fc / 10.0) ** (1.0 / 3.0)
    assert float(thesis[1]) == pytest.approx(e_cm, abs=0.006)
    assert float(thesis[3].rstrip(" %")) == pytest.approx(100 * (ec / e_cm - 1), abs=0.06)
    assert thesis[4:] == ["31.92", "1.28", "-10.8 %"]
    code = _row(page, "EN 1992-1-1 (3.14)")
    assert float(code[1]) == pytest.approx(22.0 * (fc / 10.0) ** 0.3, abs=0.006)
    # Fig 4.10: the reference specimen's distribution, from its histogram at eta 1.2
    hist = np.asarray(res.fabric[0]["histogram_eta_1.2"])
    counts = np.repeat(np.arange(hist.size), hist)
    lines = page.splitlines()
    head = next(k for k, x in enumerate(lines) if x.startswith("| specimen | mode |"))
    row = [c.strip() for c in lines[head + 2].strip("|").split("|")]
    assert row[0] == "Reference specimen"
    assert int(row[1]) == int(np.argmax(hist))
    assert float(row[2]) == pytest.approx(counts.std(), abs=0.006)
    assert float(row[3].rstrip(" %")) == pytest.approx(100 * np.mean(counts <= 3), abs=0.06)


def test_the_page_reads_the_records_as_it_says():
    """Three readings checked against the records directly: a change the thesis states
    over part of a range (Fig 5.5: f_c 7 % higher at 35 than at 80 GPa), the value the
    loading-rate study leaves out and why, and the summary's largest gap with its sign."""
    from dem.lab.studies import make_run

    page = PAGES["small"][0].read_text()
    res = cached_results("small", cache=RECORDS, **PAGES["small"][2])
    f = {e: res.rows[make_run("small", 0, {"E_b": e * 1e9} if e != 35 else {})]["f_c (MPa)"]
         for e in (35, 80)}
    ours = f[80] / f[35] - 1
    gap = (1 + ours) / (1 - 0.065) - 1  # the data file keeps 1 / 1.07 - 1 as -0.065
    row = next(x for x in page.splitlines() if x.startswith("| Fig 5.5: f_c")
               and "from 35 to 80" in x)
    assert (f"thesis' change -6.5 % from 35 to 80, ours {100 * ours:+.1f} %: normalised "
            f"gap {100 * gap:+.1f} %") in row
    rate = next(x for x in page.splitlines() if x.startswith("Thesis: Figs 5.57"))
    assert "Values run: 0.1, 1, 10 (1/s)" in rate
    assert "the thesis' 0.01 not run (0.01 /s needs" in rate and "--all-values" in rate
    # lambda's table: its gap column's largest entry, sign kept, is the summary's
    lines = page.splitlines()
    k = lines.index(next(x for x in lines if x.startswith("## 5.4.2 Bond radius")))
    head = next(i for i in range(k, len(lines)) if lines[i].startswith("| lam"))
    gaps = []
    for x in lines[head + 2:]:
        if not x.startswith("| "):
            break
        gaps += [float(c.strip().rstrip(" %")) for c in x.split("|")
                 if c.strip().endswith("%") and c.strip()[0] in "+-"]
    largest = max(gaps, key=abs)
    assert largest < 0
    assert _row(page, "[Bond radius multiplier]")[-1] == f"{largest:+.1f} %"


def test_the_failure_path_row_is_the_paired_draws():
    """The gap table's failure-path row: each strength draw's f_c at dt 2e-7 s over its f_c
    at 1e-7 s, from the records, and their standard deviation."""
    from dem.lab.studies import make_run

    page = PAGES["small"][0].read_text()
    res = cached_results("small", cache=RECORDS, **PAGES["small"][2])
    shifts = [res.rows[make_run("small", k, {"dt": 2e-7}, packing=1)]["f_c (MPa)"]
              / res.rows[make_run("small", k, {}, packing=1)]["f_c (MPa)"] - 1
              for k in range(5)]
    row = _row(page, "the failure's path")
    assert ", ".join(f"{100 * v:+.1f} %" for v in shifts) in row[1]
    assert row[2] == f"+/- {100 * np.std(shifts, ddof=1):.1f} %"
    assert min(shifts) < -0.05  # one draw's path moves f_c by more than 5 %


def test_values_run_lists_only_the_runs_that_finished(tmp_path):
    """"Values run" names the values with a finished run; a value whose runs went unstable
    and one not yet run are named as such, not listed as run."""
    from dem.lab.studies import make_run

    res = cached_results("small", cache=RECORDS, **PAGES["small"][2])
    res.rows[make_run("small", 0, {"strain_rate": 10.0})] = {"unstable": "NaN at step 9"}
    del res.rows[make_run("small", 0, {"strain_rate": 0.1})]
    page = write_report(res, tmp_path, command=PAGES["small"][1], figures=False).read_text()
    rate = next(x for x in page.splitlines() if x.startswith("Thesis: Figs 5.57"))
    assert "Values run: 1 (1/s)" in rate
    assert "; went unstable at 10; planned but not yet run 0.1; the thesis' 0.01 not" in rate
