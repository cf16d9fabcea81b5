"""The whole verification suite, quick (a minute) or full (the thesis' tables in full)."""

from __future__ import annotations

import time
from collections.abc import Callable

from . import beams, case_a, plate, plates, portal, ring
from .invariance import sweep_through_vertical
from .report import Row


def breakage_rows() -> list[Row]:
    """Each mode breaks at its strength (1e-9 margin): 1 = held above and broke below."""
    rows = []
    for form in ("corotational", "incremental"):
        for mode in case_a.BREAK_MODES:
            held, broke, _ = case_a.breakage_check(mode, form)
            rows.append(Row("A", f"breaks at strength: {mode}", f"kernel {form}", 1.0,
                            float(held and broke), 0.0, reference_kind="held at s(1+1e-9), "
                            "broke at s(1-1e-9) in its mode"))
    return rows


def invariance_rows() -> list[Row]:
    rows = []
    for form in ("corotational", "incremental"):
        res = sweep_through_vertical(form)
        rows.append(Row("INV", "local forces through vertical (1 + change)", f"kernel {form}",
                        1.0, 1.0 + res["local_change"], 1e-8,
                        reference_kind="rigid rotation changes nothing"))
    return rows


def cases(full: bool = False) -> dict[str, Callable[[], list[Row]]]:
    """Named case runners; ``full`` runs every particle count, load and grid dynamically."""
    if full:
        return {
            "A": lambda: case_a.run() + breakage_rows(),
            "B": beams.case_b,
            "C": beams.case_c,
            "D": portal.case_d,
            "E": lambda: plate.case_e(dynamic_grids=plate.GRIDS[:4]),
            "E2": lambda: plates.case_e2(dynamic=True),
            "F": ring.case_f,
            "LR": beams.large_rotation,
            "INV": invariance_rows,
        }
    return {
        "A": lambda: case_a.run(n_random=20) + breakage_rows(),
        "B": lambda: beams.case_b(),
        "C": lambda: beams.case_c(),
        "D": lambda: portal.case_d(),
        "E": lambda: plate.case_e(dynamic_grids=(4, 8), linear_check_grids=(4,)),
        "E2": plates.case_e2,
        "F": lambda: ring.case_f(loads=(0.2, 1.0)),
        "LR": beams.large_rotation,
        "INV": invariance_rows,
    }


def run(selected=None, full: bool = False,
        on_case: Callable[[str, list[Row], float], None] | None = None) -> list[Row]:
    """Rows of the ``selected`` cases (all by default); ``on_case(name, rows, seconds)`` is
    called as each case finishes."""
    rows: list[Row] = []
    for name, fn in cases(full).items():
        if selected and name not in selected:
            continue
        t0 = time.perf_counter()
        case_rows = fn()
        if on_case is not None:
            on_case(name, case_rows, time.perf_counter() - t0)
        rows += case_rows
    return rows
