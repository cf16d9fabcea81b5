"""``dem verify`` prints each case's rows as soon as the case finishes."""

import argparse

from dem.verification import command, suite
from dem.verification.report import Row


def test_rows_are_printed_as_each_case_finishes(monkeypatch, capsys):
    seen = []

    def first():
        return [Row("X", "first quantity", "static (linear)", 1.0, 1.0, 1e-9)]

    def second():
        seen.append(capsys.readouterr().out)  # what was on stdout before this case ran
        return [Row("Y", "second quantity", "static (linear)", 1.0, 1.5, 1e-9)]

    monkeypatch.setattr(suite, "cases", lambda full=False: {"X": first, "Y": second})
    rc = command.main(argparse.Namespace(case=None, full=False, json=False))
    out = capsys.readouterr().out
    assert rc == 1  # the second row fails
    assert "first quantity" in seen[0] and "quantity" in seen[0].splitlines()[0]
    assert "second quantity" not in seen[0]
    assert "second quantity" in out and "1 passed, 1 failed" in out


def test_json_output_reports_progress_on_stderr(monkeypatch, capsys):
    monkeypatch.setattr(suite, "cases", lambda full=False: {
        "X": lambda: [Row("X", "q", "static (linear)", 1.0, 1.0, 1e-9)]})
    assert command.main(argparse.Namespace(case=None, full=False, json=True)) == 0
    cap = capsys.readouterr()
    assert cap.err.startswith("case X: 1 rows, 0 failed")
    assert '"passed": true' in cap.out
