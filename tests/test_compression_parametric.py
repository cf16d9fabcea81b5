"""Parametric helper and calibration arithmetic (the runs are tiny and short)."""

import pytest

from dem import InputError
from dem.lab import BondedMaterial, StopCriteria
from dem.lab.calibration import THESIS_RELATIONS, choose_parameters, solve_strength
from dem.lab.parametric import cases, format_table, parametric_study
from dem.packing import CollectiveRearrangement, CylinderMould


def test_cases_grid_and_one_at_a_time():
    base = BondedMaterial.reference()
    g = cases(base, {"E_b": [1e9, 2e9], "lam": [0.5, 1.0, 1.2]})
    assert len(g) == 6 and g[0] == {"E_b": 1e9, "lam": 0.5}
    o = cases(base, {"E_b": [1e9, 2e9], "lam": [0.5, 1.0, 1.2]}, mode="one_at_a_time")
    assert len(o) == 5 and o[2] == {"lam": 0.5}
    with pytest.raises(InputError, match="unknown parameter 'E_bond'"):
        cases(base, {"E_bond": [1.0]})


@pytest.mark.slow
def test_parametric_study_keeps_going_after_a_failed_run(tmp_path):
    pk = CollectiveRearrangement(r_min=1.0e-3, r_max=2.0e-3).pack(CylinderMould(0.016, 0.032),
                                                                  seed=2)
    base = BondedMaterial.reference(dt=2e-7, strain_rate=5.0)
    rows = parametric_study(pk, base, {"E_b": [20e9, 50e9], "dt": [2e-7, 5e-5]},
                            stop=StopCriteria(post_peak=None, max_strain=3e-4),
                            processes=2, out=tmp_path, log=lambda s: None)
    assert len(rows) == 4
    bad = [r for r in rows if r["dt"] == 5e-5]
    good = [r for r in rows if r["dt"] == 2e-7]
    assert all("critical step" in r["status"] for r in bad)
    assert all(r["status"] == "ok" for r in good)
    soft, stiff = sorted(good, key=lambda r: r["E_b"])
    assert stiff["E_c(0.4) (GPa)"] > soft["E_c(0.4) (GPa)"]
    assert (tmp_path / "parametric.csv").read_text().count("\n") == 5
    assert "E_b" in format_table(rows)


def test_choose_parameters_reproduces_the_thesis_case_2():
    # thesis 6.3: f_c 55 MPa -> E_c 38.8 GPa -> E_b 60.3 GPa; S_T 136 and 154 MPa on the
    # two curves, 145 MPa "interpolated" (their midpoint; linear in E_b gives 147.7)
    assert solve_strength(55.0, 0.0003, 0.3627) == pytest.approx(136, abs=1)
    assert solve_strength(55.0, 0.0002, 0.3273) == pytest.approx(154, abs=1)
    c = choose_parameters(55e6, THESIS_RELATIONS, "thesis")
    assert c["E_b"] / 1e9 == pytest.approx(60.2, abs=0.2)
    assert c["S_T"] / 1e6 == pytest.approx(147.7, abs=0.2)
    lo = choose_parameters(10e6, THESIS_RELATIONS, "thesis")
    assert lo["E_b"] / 1e9 == pytest.approx(34.1, abs=0.1)


def _fake_runs(calls):
    """A stand-in for run_materials: a specimen whose E_c(0.4) is E_b / 1.7 lowered by
    damage that grows with S_T, and whose f_c is 0.33 S_T lowered a little by E_b (both
    unlike the thesis relations, so the first choice misses)."""

    def run(path, mats, stop, processes=None):
        calls.append(len(mats))
        return [{"status": "ok", "E_c(0.4) (GPa)": m.E_b / 1.7e9 * (1 - 0.2 * m.S_T / 200e6),
                 "f_c (MPa)": 0.33 * m.S_T / 1e6 * (m.E_b / 35e9) ** -0.1,
                 "eps_c": 0.002, "nu(0.4)": 0.2} for m in mats]
    return run


def test_calibration_reruns_until_both_targets_are_hit(monkeypatch, tmp_path):
    import dem.lab.calibration as C

    calls = []
    monkeypatch.setattr(C, "run_materials", _fake_runs(calls))
    spec = tmp_path / "specimen.npz"
    first = C.calibrate(str(spec), (10e6, 55e6, 100e6), refine=0, log=lambda s: None)
    assert max(r["misfit"] for r in first) > 0.05  # the relations alone miss this specimen
    calls.clear()
    rows = C.calibrate(str(spec), (10e6, 55e6, 100e6), refine=5, tolerance=0.01,
                       log=lambda s: None)
    for r in rows:
        t, p = r["target"], r["predicted"]
        assert p["f_c (MPa)"] == pytest.approx(t["f_c"] / 1e6, rel=0.01)
        assert p["E_c(0.4) (GPa)"] == pytest.approx(t["E_c"] / 1e9, rel=0.01)
        assert 2 <= r["rounds"] <= 6
    assert calls[0] == 3 and all(c <= 3 for c in calls[1:])  # only the misses rerun
    # the flat records (calibration.csv) and their table keep target, inputs and result
    flat = C.flat_rows(rows)
    assert [f["target f_c (MPa)"] for f in flat] == pytest.approx([10, 55, 100])
    assert flat[1]["target E_c (GPa)"] == pytest.approx(rows[1]["target"]["E_c"] / 1e9)
    assert flat[2]["runs"] == rows[2]["rounds"]
    table = C.markdown_table(flat)
    assert len(table) == 5 and table[3].startswith(f"| 55 | {flat[1]['E_b (GPa)']:.2f} |")


def test_calibration_keeps_a_failed_run_and_rejects_bad_settings(monkeypatch, tmp_path):
    import dem.lab.calibration as C

    monkeypatch.setattr(C, "run_materials",
                        lambda path, mats, stop, processes=None: [{"status": "boom"}] * len(mats))
    rows = C.calibrate(str(tmp_path / "s.npz"), (30e6,), log=lambda s: None)
    assert rows[0]["predicted"]["status"] == "boom" and rows[0]["rounds"] == 1
    with pytest.raises(InputError, match="tolerance"):
        C.calibrate(str(tmp_path / "s.npz"), (30e6,), tolerance=0.0)
    with pytest.raises(InputError, match="refine"):
        C.calibrate(str(tmp_path / "s.npz"), (30e6,), refine=-1)
