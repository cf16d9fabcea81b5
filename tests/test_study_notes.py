"""The study pages' committed readings are checked against the results they read: a
page written from other results marks the note, and no committed page carries the mark."""

from __future__ import annotations

from pathlib import Path

import pytest

from dem.lab.study_notes import NOTES, STALE, Note, reading, results_digest, study_notes

ROOT = Path(__file__).resolve().parents[1]
PAGES = {"small": ROOT / "docs" / "thesis-studies.md",
         "thesis": ROOT / "docs" / "thesis-studies-thesis-size.md"}


def test_a_note_is_marked_when_its_tables_change():
    table = ["## 5.2.1 Bond Young's modulus (`E_b`)", "", "| E_b | f_c |", "|---|---|",
             "| 35 | 30.19 |", ""]
    now = results_digest(table)
    assert results_digest([*table, "", "  "]) == now  # blank lines do not count
    assert reading(None, table) == []
    fresh = reading(Note("f_c is 30.19 MPa.", now), table)
    assert fresh == ["**Reading it.** f_c is 30.19 MPa.", ""]
    changed = [*table[:4], "| 35 | 30.26 |", ""]
    stale = reading(Note("f_c is 30.19 MPa.", now), changed)
    assert fresh[0] == stale[0] and STALE in stale[2]
    assert f"`{now}`" in stale[2] and f"`{results_digest(changed)}`" in stale[2]
    assert STALE in reading(Note("f_c is 30.19 MPa."), table)[2]  # none recorded


@pytest.mark.parametrize("size", sorted(PAGES))
def test_committed_pages_carry_no_stale_reading(size):
    """Each note of a committed page was read against that page's tables: it records
    their digest, so the page printed no mark."""
    page = PAGES[size].read_text()
    notes = study_notes(NOTES, size)
    assert notes, "no notes for the page"
    assert STALE not in page
    for sid, note in notes.items():
        assert note.results, f"note {sid!r} of the {size} page records no results digest"
        assert note.text.strip().split("\n")[0] in page, f"note {sid!r} is not on the page"
