"""Rows of a verification table: theory, ours, error, and the thesis' own DEM error."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass
class Row:
    """One compared quantity. ``error`` is relative, (ours - reference) / reference."""

    case: str
    quantity: str
    solver: str
    reference: float
    ours: float
    tolerance: float
    thesis_error: float = float("nan")  # relative, as the thesis reported it
    reference_kind: str = "linear theory"
    unit: str = ""
    note: str = ""

    @property
    def error(self) -> float:
        return (self.ours - self.reference) / self.reference

    @property
    def passed(self) -> bool:
        return bool(abs(self.error) <= self.tolerance)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["error"] = self.error
        d["passed"] = self.passed
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                for k, v in d.items()}


def format_header() -> str:
    """The table's header line and rule."""
    head = (f"{'case':<5} {'quantity':<44} {'solver':<22} {'reference':>13} {'ours':>13} "
            f"{'error %':>10} {'thesis %':>9} {'tol %':>8}  ok")
    return head + "\n" + "-" * len(head)


def format_row(r: Row) -> str:
    """One row of the table."""
    th = "" if not np.isfinite(r.thesis_error) else f"{100 * r.thesis_error:9.3f}"
    return (f"{r.case:<5} {r.quantity[:44]:<44} {r.solver[:22]:<22} {r.reference:13.6g} "
            f"{r.ours:13.6g} {100 * r.error:10.2e} {th:>9} {100 * r.tolerance:8.1e}  "
            f"{'yes' if r.passed else 'NO'}")


def format_table(rows: list[Row]) -> str:
    """Thesis-style table: theory, ours, error, the thesis' DEM error, pass/fail."""
    return "\n".join([format_header()] + [format_row(r) for r in rows])
