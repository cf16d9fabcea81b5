"""The case G, case H and FRP tables README and docs/lab.md quote are the ones rendered
from the rows the benchmarks' ``case_g``, ``case_h`` and ``frp`` sections recorded
(``python -m benchmarks.run --only case_g,case_h,frp``, the commands a user runs), line
for line; and the rendering itself against hand-made rows."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dem.errors import InputError
from dem.lab import calibration
from dem.lab.compare import markdown_table
from dem.lab.seed_tables import read_rows, seeds_table, summary_table

ROOT = Path(__file__).resolve().parents[1]


def _section(name: str) -> dict:
    sec = json.loads((ROOT / "benchmarks" / "results.json").read_text())["sections"][name]
    assert not sec["quick"]
    return sec["result"]


@pytest.fixture(scope="module")
def recorded() -> dict:
    return _section("case_g")


def _block(lines: list[str], text: str, where: str) -> None:
    """``lines`` appear in ``text`` one after another, as a whole table."""
    got = text.splitlines()
    k = next((i for i, x in enumerate(got) if x == lines[0]), None)
    assert k is not None, f"{where}: no table headed {lines[0]!r}"
    for n, want in enumerate(lines):
        assert got[k + n] == want, f"{where}, table line {n + 1}:\nquoted:   {got[k + n]}\n" \
                                   f"recorded: {want}"
    assert k + len(lines) == len(got) or not got[k + len(lines)].startswith("|"), \
        f"{where}: the quoted table has rows the record has not"


def test_the_records_are_the_commands_as_run(recorded):
    commands = {c["table"]: c["command"] for c in recorded["commands"]}
    assert commands == {"small": "dem compress --seeds 5 --no-record",
                        "thesis_size": "dem compress --full --seeds 5 --no-record",
                        "bond_models": "dem compress --bond-models tbbm,edem,parallel_bond"}
    assert [r["seed"] for r in recorded["small"]] == [0, 1, 2, 3, 4]
    assert [r["seed"] for r in recorded["thesis_size"]] == [0, 1, 2, 3, 4]
    assert {r["particles"] for r in recorded["thesis_size"]} == {20623}
    assert [r["model"] for r in recorded["bond_models"]] == ["tbbm", "edem", "parallel_bond"]
    # one packing and one strength draw: the TBBM row is seed 0 of the small table
    assert recorded["bond_models"][0]["f_c_MPa"] == pytest.approx(
        recorded["small"][0]["f_c (MPa)"], rel=1e-5)


def test_docs_quote_the_recorded_tables(recorded):
    lab = (ROOT / "docs" / "lab.md").read_text()
    _block(seeds_table(recorded["small"]), lab.split("## Five strength seeds (50")[1],
           "docs/lab.md, five seeds at 50 x 100 mm")
    _block(seeds_table(recorded["thesis_size"]),
           lab.split("## Five strength seeds at thesis size")[1],
           "docs/lab.md, five seeds at thesis size")
    _block(markdown_table(recorded["bond_models"]), lab, "docs/lab.md, bond models")
    readme = (ROOT / "README.md").read_text()
    _block(summary_table(recorded["small"], recorded["thesis_size"]), readme, "README")


def test_docs_quote_the_recorded_calibration():
    rec = _section("case_h")
    assert [c["command"] for c in rec["commands"]] == ["python examples/calibration.py"]
    rows = rec["calibration"]
    assert [r["target f_c (MPa)"] for r in rows] == [10, 55, 100]
    assert all(r["status"] == "ok" for r in rows)
    _block(calibration.markdown_table(rows), (ROOT / "docs" / "lab.md").read_text(),
           "docs/lab.md, calibration")
    fc = max(abs(r["f_c (MPa)"] / r["target f_c (MPa)"] - 1) for r in rows)
    ec = max(abs(r["E_c(0.4) (GPa)"] / r["target E_c (GPa)"] - 1) for r in rows)
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert (f"f_c within {100 * fc:.1f} % and E_c(0.4) within {100 * ec:.1f} % of the 10, "
            "55 and 100 MPa targets") in readme


def test_docs_quote_the_recorded_frp_tables():
    from _examples import load_example

    ex = load_example("frp_single_shear")
    rec = _section("frp")
    assert [c["command"] for c in rec["commands"]] == [
        "python examples/frp_single_shear.py --quick", "python examples/frp_single_shear.py",
        "python examples/frp_single_shear.py --quick --sensitivity",
        "python examples/frp_single_shear.py --quick --speed 0.02",
        "python examples/frp_single_shear.py --quick --speed 0.05"]
    lab = (ROOT / "docs" / "lab.md").read_text()
    _block(ex.markdown_runs({"`--quick`": rec["quick"], "default": rec["default"]}), lab,
           "docs/lab.md, FRP runs")
    _block(ex.markdown_sensitivity(rec["sensitivity"]), lab, "docs/lab.md, FRP sensitivity")
    peaks = [rec[k]["peak_kN"] for k in ("quick_20_mm_s", "quick_50_mm_s", "quick")]
    text = " ".join(lab.split())
    assert (f"the quick block peaks at {peaks[0]:.2f}, {peaks[1]:.2f} and {peaks[2]:.2f} kN "
            "at 20, 50 and 100 mm/s") in text
    # the sensitivity's unchanged row is the quick run itself
    assert rec["sensitivity"][0]["peak_kN"] == pytest.approx(rec["quick"]["peak_kN"], rel=1e-5)


def test_calibration_rows_render():
    row = {"target f_c (MPa)": 55, "target E_c (GPa)": 38.8271, "target eps_c": 0.00241866,
           "E_b (GPa)": 79.1912, "S_T (MPa)": 166.413, "f_c (MPa)": 54.83,
           "E_c(0.4) (GPa)": 39.0, "eps_c": 0.00148, "nu(0.4)": 0.1921, "status": "ok"}
    assert calibration.markdown_table([row])[2] == (
        "| 55 | 79.19 | 166.41 | 54.83 (-0.3 %) | 39.00 (+0.4 %), 38.83 | 0.00148, 0.00242 "
        "| 0.192 |")
    failed = {**row, "status": "ValueError: unstable"}
    assert "failed: ValueError: unstable" in calibration.markdown_table([failed])[2]


def test_a_changed_record_changes_the_quoted_table(recorded):
    rows = [dict(r) for r in recorded["small"]]
    rows[2]["f_c (MPa)"] *= 1.001
    lab = (ROOT / "docs" / "lab.md").read_text().split("## Five strength seeds (50")[1]
    with pytest.raises(AssertionError, match="table line"):
        _block(seeds_table(rows), lab, "changed")


def _rows() -> list[dict]:
    base = {"broken at 0.4 f_c (%)": 3.5, "broken at f_c (%)": 17.0, "broken at end (%)": 35.0,
            "residual (MPa)": 9.0, "tension share (%)": 97.0, "eps_c": 0.0015,
            "E_c(0.4) (GPa)": 21.0, "nu(0.4)": 0.18, "failure plane (deg)": 58.0}
    return [{**base, "seed": k, "f_c (MPa)": f} for k, f in enumerate((30.0, 31.0, 32.0))]


def test_the_tables_render_mean_cov_and_the_thesis():
    rows = _rows()
    rows[1]["failure plane (deg)"] = float("nan")  # under 10 bonds broke after the peak
    lines = seeds_table(rows)
    cov = 100 * np.std([30.0, 31.0, 32.0], ddof=1) / 31.0
    assert lines[3].startswith("| 1 | 31.00 | 0.001500 | 21.00 | 0.180 | 3.50 / 17.0 / 35.0 ")
    assert lines[3].endswith("| - |")
    assert lines[5].startswith(f"| mean (CoV %) | 31.00 ({cov:.2f}) | 0.001500 (0.00) |")
    assert lines[6].startswith("| thesis, Table 4.6 | 30.95 (1.28) | 0.001248 (1.61) | "
                               "28.46 (0.12) | 0.196 (0.67) |")
    one = seeds_table(rows[:1])  # one seed: no CoV to give
    assert one[3].startswith("| mean (CoV %) | 30.00 (-) | 0.001500 (-) |")
    s = summary_table(rows, rows)
    assert s[2] == (f"| f_c (MPa) | 31.00 ({cov:.2f} %) | 31.00 ({cov:.2f} %), "
                    f"{100 * (31 / 30.95 - 1):+.1f} % | 30.95 (1.28 %) |")


def test_bond_model_rows_render():
    row = {"model": "edem", "f_c_MPa": 67.09, "eps_c": 0.00253, "E_c04_GPa": 28.53,
           "nu04": 0.129, "broken_compression": 0, "broken_tension": 1241,
           "broken_shear": 1606, "broken_other": 0, "residual_MPa": 37.75, "dt_s": 5.1e-8,
           "steps": 91000, "wall_s": 97.3}
    assert markdown_table([row])[2] == ("| edem | 67.09 | 0.00253 | 28.53 | 0.129 | "
                                        "0 / 1,241 / 1,606 | 37.75 | 5.1e-08 | 91,000 | 97.3 |")


def test_a_table_file_without_a_column_is_refused(tmp_path):
    p = tmp_path / "bulk_properties.csv"
    p.write_text("seed,f_c (MPa)\n0,30.0\n")
    with pytest.raises(InputError, match="failure plane"):
        read_rows(p)
    p.write_text("seed,f_c (MPa)\n")
    with pytest.raises(InputError, match="no seed rows"):
        read_rows(p)
