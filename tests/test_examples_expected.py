"""Each shipped scene (examples/scenes/*.toml) says what it should show in an
``# Expected:`` comment; each is run here as shipped and checked against it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dem.io import read_csv
from dem.io.runner import run_scene
from dem.io.scene import load_scene, tomllib
from dem.verification.nonlinear_reference import pinched_ring

SCENES = Path(__file__).resolve().parents[1] / "examples" / "scenes"

#: scenes whose expected result a test elsewhere checks on the full shipped run
CHECKED_ELSEWHERE = {"sphere_drop": ("test_io_scene_contacts.py",
                                     "def test_sphere_drop_scene_comes_to_rest_on_the_floor")}


def run(name: str, tmp_path: Path) -> dict[str, np.ndarray]:
    """Run the shipped scene ``name`` (no progress line, no plots) and read its CSV."""
    doc = tomllib.loads((SCENES / f"{name}.toml").read_text())
    doc["output"] = {"progress": False, "plots": False}
    run_scene(load_scene(doc, base=SCENES), tmp_path)
    return read_csv(tmp_path / "series.csv")


def broken(rows) -> np.ndarray:
    return rows["broken_compression"] + rows["broken_tension"] + rows["broken_shear"]


def test_cantilever_deflects_as_euler_bernoulli(tmp_path):
    rows = run("cantilever", tmp_path)
    inertia = math.pi * 0.025**4 / 4
    tip = 1000.0 * 1.0**3 / (3 * 200e9 * inertia) * 1e3  # mm
    assert tip == pytest.approx(5.43, abs=0.005)
    assert -rows["tip_uy_mm"][-1] == pytest.approx(tip, rel=0.01)
    assert -rows["reaction_fy_N"][-1] == pytest.approx(1000.0, rel=0.01)


def test_ring_pinches_as_the_elastica(tmp_path):
    rows = run("ring", tmp_path)
    sol = pinched_ring(2000.0, 0.5, 200e9 * math.pi * 0.01**4 / 4)
    assert rows["pinch_mm"][-1] == pytest.approx(1e3 * sol.vertical_change, rel=5e-3)
    assert 2 * rows["B_ux_mm"][-1] == pytest.approx(1e3 * sol.horizontal_change, rel=5e-3)
    assert 1e3 * sol.vertical_change == pytest.approx(-24.56, abs=0.01)


def test_beam_fracture_is_linear_then_breaks_at_mid_span(tmp_path):
    rows = run("beam_fracture", tmp_path)
    d, f = rows["load_point_travel_mm"], rows["load_N"]
    peak = int(np.argmax(f))
    stiffness = 48 * 30e9 * (math.pi * 0.01**4 / 4) / 0.8**3 / 1e3  # N/mm
    rising = d < 0.6 * d[peak]
    assert np.polyfit(d[rising], f[rising], 1)[0] == pytest.approx(stiffness, rel=0.02)
    assert 9.0 < f[peak] < 16.0 and 0.4 < d[peak] < 0.7
    first = int(np.argmax(broken(rows) > 0))
    assert broken(rows)[-1] >= 1 and first >= peak, "the load peaks before bonds break"
    assert abs(f[-1]) < 1.0, "split at mid-span: the load falls to zero"


def test_plate_punch_loads_the_plate_before_the_bonds_fail(tmp_path):
    rows = run("plate_punch", tmp_path)
    d, f = rows["punch_travel_mm"], rows["punch_force_N"]
    first = int(np.argmax(broken(rows) > 0))
    assert broken(rows)[-1] > 0 and rows["step"][first] > 3000
    before = slice(1, first)
    assert np.corrcoef(d[before], f[before])[0, 1] > 0.95, "the force rises with travel"
    slope = np.polyfit(d[before], f[before], 1)[0]
    assert 4000.0 < slope < 5000.0  # N/mm
    assert 250.0 < f[: first + 1].max() < 400.0 and 0.05 < d[first] < 0.09
    # then it leaves the elastic line: below 400 N where the line would reach about 600 N
    assert f[first:].max() < 400.0 < 0.75 * slope * d[-1], "the force stops rising"


@pytest.mark.slow
def test_plate_crush_loads_both_plates_equally_then_fractures(tmp_path):
    rows = run("plate_crush", tmp_path)
    top, bottom, d = rows["top_force_N"], rows["bottom_force_N"], rows["top_travel_mm"]
    peak = int(np.argmax(top))
    assert top[peak] > 1000.0 and d[peak] < 0.1
    up = slice(4, peak + 1)
    assert np.mean(bottom[up]) == pytest.approx(np.mean(top[up]), rel=0.01)
    assert rows["broken_tension"][-1] > rows["broken_compression"][-1] + \
        rows["broken_shear"][-1]
    assert top[-1] < 0.5 * top[peak]


def test_every_scene_says_what_it_expects_and_is_checked():
    here = Path(__file__).read_text()
    for path in sorted(SCENES.glob("*.toml")):
        assert "# Expected:" in path.read_text(), f"{path.name} states no expected result"
        name = path.stem
        if name in CHECKED_ELSEWHERE:
            test_file, test = CHECKED_ELSEWHERE[name]
            assert test in (Path(__file__).parent / test_file).read_text(), name
        else:
            assert f'run("{name}", tmp_path)' in here, f"{path.name} is not run here"
