"""The committed readings of the study pages (``data/study_notes.toml``), each checked
against the results it was written for.

A note reads numbers off its section's tables. With its text it keeps the digest of
those tables as they were when it was written (``results`` beside ``text``, the small
page's note; ``thesis_results`` beside ``thesis_text``, the thesis-size page's). A page
written from other results prints, under such a note, that it was written for other
results and the digest of the present ones; ``tests/test_study_notes.py`` fails on a
committed page that carries this mark, so a note is read again, and its digest updated,
whenever its numbers may have changed.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

#: the notes per study id, kept with the data
NOTES = Path(__file__).parent / "data" / "study_notes.toml"
#: the words a page prints under a note whose results changed
STALE = "was written for other results"


@dataclass(frozen=True)
class Note:
    """A committed reading: its text and the digest of the tables it read (``""``:
    none recorded)."""

    text: str
    results: str = ""


def study_notes(path: Path = NOTES, size: str = "small") -> dict[str, Note]:
    """The notes per study id for the ``size`` page: ``text`` and ``results`` for the
    small specimen's, ``thesis_text`` and ``thesis_results`` for the thesis-size one;
    none where the file is absent."""
    from .thesis_data import tomllib

    if not path.exists():
        return {}
    key = "text" if size == "small" else f"{size}_text"
    digest = "results" if size == "small" else f"{size}_results"
    with open(path, "rb") as fh:
        notes = tomllib.load(fh)
    return {k: Note(str(v[key]), str(v.get(digest, ""))) for k, v in notes.items()
            if key in v}


def results_digest(lines: Sequence[str]) -> str:
    """A short digest of the page lines a note reads (blank lines and trailing spaces
    ignored)."""
    text = "\n".join(lines).split("\n")
    kept = "\n".join(line.rstrip() for line in text if line.strip())
    return hashlib.sha1(kept.encode()).hexdigest()[:12]


def reading(note: Note | None, lines: Sequence[str]) -> list[str]:
    """The page lines of ``note`` under the section ``lines`` it reads: its text, and
    where the section's digest is not the note's, the mark that it was written for other
    results (with the digest to record once it has been read again)."""
    if note is None or not note.text.strip():
        return []
    out = [f"**Reading it.** {note.text.strip()}"]
    now = results_digest(lines)
    if note.results != now:
        was = f"`{note.results}`" if note.results else "no recorded results"
        out += ["", f"*This reading {STALE} ({was}; these tables: `{now}`): its numbers "
                "are to be read again against the tables above.*"]
    return out + [""]
