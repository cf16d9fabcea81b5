"""Every verification row can fail: finite tolerances for both formulations, and answers
off by more than the tolerance (or a solver that ignores the geometry) fail."""

import dataclasses

import numpy as np
import pytest

from dem.verification import beams, ring


def _perturbed(row, factor):
    return dataclasses.replace(row, ours=row.reference * factor)


def test_tolerances_are_finite_for_both_formulations():
    for tol in (*beams.DYNAMIC_TOL.values(), *beams.LARGE_ROTATION_TOL.values(),
                ring.RING_TOL):
        assert np.isfinite(tol) and 0 < tol <= 5e-3
    assert set(beams.LARGE_ROTATION_TOL) == {"corotational", "incremental"}


def test_ring_rows_fail_when_perturbed_or_linear():
    rows = ring.case_f(loads=(1.0,), small_load=0.0)
    assert {r.solver for r in rows} == {"static (linear)", "dynamic corotational",
                                        "dynamic incremental"}
    for r in rows:
        assert r.passed and np.isfinite(r.tolerance)
        assert not _perturbed(r, 1 + 1.5 * r.tolerance).passed
        assert not _perturbed(r, 1 - 1.5 * r.tolerance).passed
    # Roark's linear answer misses the elastica at 1 N by more than the tolerance
    dh, dv = ring.roark(1.0)
    for r in rows:
        if r.solver.startswith("dynamic"):
            lin = dh if r.quantity.startswith("D_h") else dv
            assert not dataclasses.replace(r, ours=lin).passed


def test_large_rotation_rows_fail_when_perturbed_or_linear():
    rows = beams.large_rotation()
    assert len(rows) == 4
    for r in rows:
        assert r.passed
        assert not _perturbed(r, 1 + 1.5 * r.tolerance).passed
    # small-deflection theory: tip deflection P L^3 / (3 EI) = L / 3, no shortening
    for r in rows:
        lin = 1.0 / 3.0 if "deflection" in r.quantity else 0.0
        assert not dataclasses.replace(r, ours=lin).passed


@pytest.mark.parametrize("form", ["corotational", "incremental"])
def test_dynamic_beam_tolerance_below_thesis_error(form):
    # the thesis' own DEM missed the cantilever by 0.07-0.15 %; ours must do better
    assert beams.DYNAMIC_TOL[form] < 7e-4
