"""The study runner: the thesis' data, trend shapes, planning, caching and the page."""

from __future__ import annotations

import json
import math
import platform
import shutil

import numpy as np
import pytest

from dem.errors import InputError
from dem.lab import studies
from dem.lab.parameters import BondedMaterial
from dem.lab.study_trends import agrees, change_over, shape
from dem.lab.thesis_data import ThesisStudy, thesis_reference, thesis_studies


def test_thesis_data_reads_and_matches_the_thesis_tables():
    all_ = thesis_studies()
    assert list(all_)[:3] == ["E_b", "nu_b", "S_C"]
    # Table 5.3 and the reference run (Table 4.6), as printed in the thesis
    nu = all_["nu_b"]
    assert nu.values == (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
    assert nu.thesis_column("f_c") == (30.2, 30.5, 31.2, 31.9, 32.5, 33.6)
    assert nu.thesis_column("E_c")[2] == 28.4
    assert all_["E_b"].thesis_column("broken_at_peak")[3] == 16848
    # Fig 5.5's 7 % is stated between 35 and 80 GPa only, Fig 5.3's relation as linear
    (part,) = [c for c in all_["E_b"].claims if c.figure == "5.5" and c.change is not None]
    assert part.over == (35.0, 80.0) and part.change == pytest.approx(1 / 1.07 - 1, abs=5e-4)
    assert [c.direction for c in all_["E_b"].claims if c.figure == "5.3"][0] == "linear"
    ref = thesis_reference()
    assert ref["f_c"] == pytest.approx(30.95) and ref["E_c"] == pytest.approx(28.46)
    for s in all_.values():
        for col in s.table.values():
            assert len(col) == len(s.values)
        known = set(studies.DERIVED) | set(BondedMaterial.__dataclass_fields__)
        if s.runnable and s.parameter in known:
            for v in s.values:
                changes = studies.material_changes(s, v)
                BondedMaterial.reference().with_(**changes)  # every value is a valid input


def test_trend_shapes_against_the_scatter():
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    up = shape(x, [0.9, 0.95, 1.0, 1.05, 1.1], 1.0, cov=0.01)
    assert up["direction"] == "increasing" and up["change"] == pytest.approx(1.1 / 0.9 - 1)
    assert agrees("increasing", up) and not agrees("decreasing", up)
    assert not agrees("none", up)
    flat = shape(x, [1.0, 1.01, 0.99, 1.0, 1.01], 1.0, cov=0.01)
    assert flat["direction"] == "none" and agrees("none", flat)
    # the same wiggle is a trend when the scatter is small enough
    assert shape(x, [1.0, 1.03, 1.06, 1.09, 1.12], 1.0, cov=0.001)["direction"] == "increasing"
    assert shape(x, [1.0, 1.03, 1.06, 1.09, 1.12], 1.0, cov=0.1)["direction"] == "none"
    sat = shape(x, [0.5, 0.8, 0.95, 0.99, 1.0], 1.0, cov=0.01)
    assert sat["saturating"] and agrees("saturating", sat)
    lin = shape(x, [0.6, 0.7, 0.8, 0.9, 1.0], 1.0, cov=0.01)
    assert not lin["saturating"] and not agrees("saturating", lin)
    assert not lin["nonlinear"] and agrees("nonlinear", sat)
    pk = shape(x, [0.8, 0.95, 1.1, 0.95, 0.8], 1.0, cov=0.01)
    assert pk["peak"] and agrees("peak", pk) and pk["direction"] == "none"
    assert shape(x[:2], [1.0, 2.0], 1.0, 0.01)["direction"] == "unknown"
    # "no significant influence" as the thesis uses it: up to 5 % (its Table 5.3's E_c)
    small = shape(x, [1.0, 1.01, 1.02, 1.03, 1.04], 1.0, cov=0.001)
    assert small["direction"] == "increasing" and agrees("none", small)
    assert not agrees("none", shape(x, [1.0, 1.02, 1.04, 1.06, 1.08], 1.0, cov=0.001))
    # a large spread with no direction (a peak, a scatter) is an influence, not none
    assert not agrees("none", pk)
    scatter = shape(x, [1.0, 1.12, 0.95, 1.1, 1.01], 1.0, cov=0.01)
    assert scatter["direction"] == "none" and not agrees("none", scatter)
    # "linear": a direction and not nonlinear (off a straight line by more than the band
    # and 5 % of the spread); the two verdicts never both hold
    assert lin["r2"] == pytest.approx(1.0) and agrees("linear", lin)
    assert sat["nonlinear"] and not agrees("linear", sat)
    assert not agrees("linear", flat)
    wide = shape([5, 10, 20, 35, 50, 60, 80], [.2, .35, .62, 1, 1.45, 1.65, 2.2], 1.0, 0.01)
    assert agrees("linear", wide) != agrees("nonlinear", wide)
    # "none" against pure scatter: n draws of CoV 5 % spread beyond the limit one time
    # in twenty (the 95th percentile of the normal range), so the verdict fails only then
    rng = np.random.default_rng(7)
    draws = 1.0 + 0.05 * rng.standard_normal((4000, 5))
    limit = shape(x, draws[0], 1.0, cov=0.05)["none_limit"]
    assert limit == pytest.approx(3.858 * 0.05, rel=1e-3)
    fails = np.mean([not agrees("none", shape(x, d, 1.0, cov=0.05)) for d in draws[:800]])
    assert 0.02 < fails < 0.09
    assert shape(x, draws[0], 1.0, cov=0.001)["none_limit"] == pytest.approx(0.05)
    # a change stated over part of the range, read between those values
    assert change_over(x, [1.0, 2.0, 4.0, 5.0, 6.0], (2.0, 4.0)) == pytest.approx(1.5)
    assert change_over(x, [1.0, 2.0, 4.0, 5.0, 6.0], (5.0, 1.0)) == pytest.approx(-5 / 6)
    assert np.isnan(change_over(x, [1.0, 2.0, 4.0, 5.0, 6.0], (2.5, 4.0)))
    assert np.isnan(change_over(x, [0.0, 2.0, 4.0, 5.0, 6.0], (1.0, 4.0)))


def test_plan_shares_the_reference_and_leaves_out_the_expensive_values():
    p = studies.plan(size="small")
    assert len(p.runs) == len(set(p.runs))
    ref = studies.make_run("small", 0, {})
    assert p.noise[0] == ref
    # every study's run at the reference value is the one reference run
    for sid, runs in p.by_study.items():
        if not sid.startswith("cal_"):  # the calibration sweeps have their own base
            assert ref in [r for per_value in runs for r in per_value], sid
    # 0.01 /s only for the start of loading (Fig 4.18), not to the peak
    assert all(dict(r.changes).get("strain_rate") != 0.01 or r.until_strain
               for r in p.runs)
    assert any(dict(r.changes).get("strain_rate") == 0.01 and not r.until_strain
               for r in studies.plan(["strain_rate"], all_values=True).runs)
    # the model choices and the calibration sweeps come with every study by default
    assert set(p.choices) == set(studies.CHOICES) and p.fabric
    assert dict(p.choices["incremental TBBM (the thesis' scheme)"][0].changes) == {
        "formulation": "incremental"}
    # each choice on packing 1 with the first choice_draws strength draws of the
    # scatter, paired with them (default one); with all five, the time step's runs are
    # the failure path's
    assert [len(v) for v in p.choices.values()] == [1] * len(studies.CHOICES)
    assert p.choices["no plate friction"][0].seed == 0
    five = studies.plan(size="small", choice_draws=studies.NOISE_SEEDS)
    inc = five.choices["incremental TBBM (the thesis' scheme)"]
    assert [(r.seed, r.packing) for r in inc] == [(k, 1) for k in range(studies.NOISE_SEEDS)]
    assert [(r.seed, r.packing) for r in five.noise] == [(r.seed, r.packing) for r in inc]
    assert five.choices["dt 2e-7 s"] == five.path
    assert len(five.runs) == len(p.runs) + (len(studies.CHOICES) - 1) * (
        studies.NOISE_SEEDS - 1)
    with pytest.raises(InputError, match="choice_draws = 6: must be 1 to noise_seeds"):
        studies.plan(size="small", choice_draws=6)
    cal = studies.calibration_studies()["cal_S_T_34.2"]
    ch = studies.material_changes(cal, 90.0)
    assert (ch["S_T"], ch["S_S"], ch["S_C"], ch["E_b"], ch["eta"]) == (90e6, 90e6, 450e6,
                                                                      34.2e9, 1.1)
    only = studies.plan(["choices"])
    assert not only.studies and not only.fabric and len(only.choices) == len(studies.CHOICES)
    assert not studies.plan(["nu_b"]).choices
    big = studies.plan(size="thesis")
    assert {s.id for s in big.studies} == set(studies.THESIS_SIZE)
    with pytest.raises(InputError, match="unknown study 'S_X'.*S_T"):
        studies.plan(["S_X"])
    with pytest.raises(InputError, match="size"):
        studies.plan(size="huge")


def test_nu_with_the_gauge_strain_is_derived_from_the_row():
    row = studies.with_derived({"E_c(0.4) gauge (GPa)": 30.0, "E_c(0.4) (GPa)": 25.0,
                                "nu(0.4)": 0.18})
    assert row["nu(0.4) gauge"] == pytest.approx(0.18 * 30.0 / 25.0, rel=1e-15)
    assert "nu(0.4) gauge" not in studies.with_derived(
        {"E_c(0.4) gauge (GPa)": float("nan"), "E_c(0.4) (GPa)": 25.0, "nu(0.4)": 0.18})
    assert "nu(0.4) gauge" not in studies.with_derived({"nu(0.4)": 0.18})


def test_wall_ring_fits_a_ring_that_carries_no_load():
    from dem.lab.study_gaps import wall_ring

    core, t = 40.0, 2.0
    f = {d: core * (1 - 4 * t / d) for d in (50.0, 100.0)}
    got_t, got_core = wall_ring(50.0, f[50.0], 100.0, f[100.0])
    assert got_t == pytest.approx(t, rel=1e-12) and got_core == pytest.approx(core, rel=1e-12)
    assert wall_ring(100.0, f[100.0], 50.0, f[50.0]) == pytest.approx((got_t, got_core))


def _tiny_studies() -> dict[str, ThesisStudy]:
    return {"nu_b": ThesisStudy(id="nu_b", title="Bond Poisson's ratio", section="5.2.2",
                                parameter="nu_b", unit="", to_si=1.0, reference_value=0.2,
                                values=(0.0, 0.5), figures=("5.7",),
                                table={"f_c": (30.2, 33.6)}, table_source="Table 5.3"),
            "dt": ThesisStudy(id="dt", title="Time step", section="5.5.1", parameter="dt",
                              unit="s", to_si=1.0, reference_value=1e-7, values=(3e-5,))}


@pytest.mark.slow
def test_runner_caches_each_run_and_writes_the_page(tmp_path, monkeypatch):
    monkeypatch.setitem(studies.SIZES, "tiny", (0.02, 0.04))
    monkeypatch.setattr(studies, "thesis_studies", _tiny_studies)
    lines: list[str] = []
    res = studies.run_studies(["nu_b", "dt"], "tiny", noise_seeds=2, cache=tmp_path / "c",
                              processes=1, log=lines.append)
    assert "6 runs (0 cached, 6 to run)" in lines[0]
    assert len(list((tmp_path / "c" / "runs").glob("*.json"))) == 6
    x, fc = res.series("nu_b", "f_c (MPa)")
    assert list(x) == [0.0, 0.2, 0.5] and np.all(np.isfinite(fc)) and np.all(fc > 0)
    unstable = res.run_rows("dt")[1][0]
    assert "unstable" in unstable and "f_c (MPa)" not in unstable
    mean, cov = res.noise("f_c (MPa)")
    assert math.isfinite(mean) and 0 <= cov < 1
    # everything again: nothing runs, the same numbers come back
    again: list[str] = []
    res2 = studies.run_studies(["nu_b", "dt"], "tiny", noise_seeds=2, cache=tmp_path / "c",
                               processes=1, log=again.append)
    assert "(6 cached, 0 to run)" in again[0] and len(again) == 1
    assert np.array_equal(res2.series("nu_b", "f_c (MPa)")[1], fc)
    # the reference run's record holds the Chapter 4 diagnostics; one made before they were
    # recorded is run again (alone), to the same results
    ref_path = tmp_path / "c" / "runs" / f"{res.plan.reference.key()}.json"
    full = json.loads(ref_path.read_text())
    assert studies.has_diagnostics(full) and len(full["curve_radial_pairs"]) == 4
    assert all(len(full[k]) == len(full["curve_strain"])
               for k in ("curve_radial_strain", "curve_gauge_strain"))
    assert len(full["inclination_shares_at_peak"]) == 9
    assert abs(sum(full["inclination_shares_before"]) - 1.0) < 1e-5
    ref_path.write_text(json.dumps({k: v for k, v in full.items()
                                    if k not in studies.DIAGNOSTICS}))
    assert "(5 cached, 1 to run)" in studies.plan_status(["nu_b", "dt"], "tiny", 1, 2,
                                                         tmp_path / "c")
    studies.run_studies(["nu_b", "dt"], "tiny", noise_seeds=2, cache=tmp_path / "c",
                        processes=1, log=None)
    rerun = json.loads(ref_path.read_text())
    assert studies.has_diagnostics(rerun)
    assert {k: v for k, v in rerun.items() if k != "wall_s"} == \
        {k: v for k, v in full.items() if k != "wall_s"}
    # the start of loading (Fig 4.18): runs to a strain, logged by their steps
    monkeypatch.setattr(studies, "INITIAL_RATES", (1.0, 0.5))
    monkeypatch.setattr(studies, "INITIAL_STRAIN", 1e-4)
    start: list[str] = []
    first = studies.run_studies(["initial"], "tiny", noise_seeds=2, cache=tmp_path / "c",
                                processes=1, log=start.append)
    assert len(start) == 3 and "2 to run" in start[0]
    assert all("strain reached 0.0001" in x for x in start[1:])
    for rate, run in first.plan.initial.items():
        row = first.rows[run]
        assert row["strain_rate"] == rate and "f_c (MPa)" not in row
        assert 1e-4 <= row["curve_strain"][-1] < 1.2e-4
    # after a change of the model's source the runs are stale: said, and rerun on request
    monkeypatch.setattr(studies, "code_hash", lambda: "changed")
    line = studies.plan_status(["nu_b", "dt"], "tiny", 1, 2, tmp_path / "c")
    assert "(6 cached, 0 to run); 6 cached runs are from other model source" in line
    assert "(0 cached, 6 to run)" in studies.plan_status(["nu_b", "dt"], "tiny", 1, 2,
                                                         tmp_path / "c", rerun_stale=True)
    from dem.lab.studies_report import write_report

    page = write_report(res, tmp_path / "out")
    assert page.name == "thesis-studies-tiny-size.md"  # the small specimen's is the default
    text = page.read_text()
    assert "## 5.2.2 Bond Poisson's ratio (`nu_b`)" in text
    assert "| 0.5 |" in text and "unstable" in text
    assert "## 4.6 The reference run's secant modulus" in text
    assert "## 4.6 The start of loading at two loading rates (Fig 4.18)" not in text
    fig_418 = write_report(studies.cached_results("tiny", noise_seeds=2,
                                                  cache=tmp_path / "c"),
                           tmp_path / "out3").read_text()
    assert "## 4.6 The start of loading at two loading rates (Fig 4.18)" in fig_418
    # read at the runs' own strain: every row of its table has numbers
    assert "loaded to 0.0001 strain at 1 /s" in fig_418 and "| 0.0001 | " in fig_418
    section = fig_418.split("(Fig 4.18)")[1].split("\n## ")[0]
    assert "| - |" not in section and "nan" not in section
    for fig in ("secant_poisson", "radial_pairs", "bond_orientation"):
        assert (tmp_path / "out" / "studies-tiny-size" / f"{fig}.png").stat().st_size
    assert "thesis / ref" in text
    # a summary table shows only the studies run: nu_b's row of Table 5.4, no Table 5.9
    assert "| nu_b | up / " in text and "| E_b |" not in text and "Table 5.9" not in text
    assert (tmp_path / "out" / "studies-tiny-size" / "nu_b.png").stat().st_size
    # the page of everything cached at this size: after running only dt, nu_b stays on it
    monkeypatch.setattr(studies, "THESIS_SIZE", ("nu_b", "dt"))
    shown = studies.cached_results("tiny", noise_seeds=2, cache=tmp_path / "c")
    assert {s.id for s in shown.plan.studies if s.runnable} == {"nu_b", "dt"}
    assert np.array_equal(shown.series("nu_b", "f_c (MPa)")[1], fc) and not shown.missing
    empty = studies.cached_results("tiny", noise_seeds=2, cache=tmp_path / "none")
    assert set(empty.missing) == {"nu_b", "dt"} and not empty.rows
    text = write_report(empty, tmp_path / "out2").read_text()
    assert "Not run yet at this size: nu_b, dt (`dem studies --only nu_b,dt --size tiny`)" \
        in text


def test_a_moulded_run_keeps_its_cache_key_and_a_cored_one_has_its_own(monkeypatch):
    ref = studies.make_run("small", 0, {})
    assert ref.specimen == "moulded"
    # the key the reference run had before specimens had a kind (its cached results hold)
    assert ref.key() == "57bea4586d1172dc"
    cored = studies.make_run("small", 0, {}, specimen="cored")
    assert cored.key() != ref.key() and "(cored)" in cored.label()
    from dem.lab import specimens

    key = cored.key()
    monkeypatch.setattr(specimens, "CORE_MARGIN", 0.03)  # other cores: other results
    assert cored.key() != key and ref.key() == "57bea4586d1172dc"
    with pytest.raises(InputError, match="specimen = 'drilled' is not one of"):
        studies.make_run("small", 0, {}, specimen="drilled")
    p = studies.plan(["choices"], "thesis", noise_seeds=2)
    assert [(r.packing, r.seed, r.specimen) for r in p.cored] == [(1, 0, "cored"),
                                                                   (2, 1, "cored")]
    assert not studies.plan(["nu_b"]).cored


@pytest.mark.slow
def test_cored_runs_measure_the_wall_layer_on_the_page(tmp_path, monkeypatch):
    from dem.lab import specimens, wall_layer
    from dem.lab.studies_report import write_report

    monkeypatch.setitem(studies.SIZES, "tiny", (0.02, 0.04))
    monkeypatch.setattr(studies, "CHOICES", {})
    monkeypatch.setattr(specimens, "CORE_MARGIN", 0.01)
    res = studies.run_studies(["choices"], "tiny", noise_seeds=2, cache=tmp_path / "c",
                              processes=1, log=None)
    assert len(res.plan.cored) == 2 and all(r in res.rows for r in res.plan.cored)
    assert {res.rows[r]["specimen"] for r in res.plan.cored} == {"cored"}
    assert {res.rows[r]["specimen"] for r in res.plan.packings} == {"moulded"}
    moulded, cored = wall_layer.paired_rows(res)
    assert len(cored) == 2 and cored[0]["particles"] != moulded[0]["particles"]
    shift = wall_layer.shifts(res)
    fc = np.mean([r["f_c (MPa)"] for r in cored]) / np.mean([r["f_c (MPa)"] for r in moulded])
    assert shift["f_c (MPa)"] == pytest.approx(fc - 1, rel=1e-12)
    assert set(res.walls) == {"moulded", "cored"}
    assert 0.3 < res.walls["moulded"].bulk < 0.8
    text = write_report(res, tmp_path / "out").read_text()
    row = next(line for line in text.splitlines()
               if line.startswith("| the layer at the mould wall |"))
    assert "each of the 2 moulded specimens' seeds" in row
    assert "solid fraction within one mean diameter" in row and "different model" not in row
    nu = [np.mean([r["nu(0.4) gauge"] for r in rows]) for rows in (cored, moulded)]
    assert f"gauge's axial strain {nu[0]:.3f} against {nu[1]:.3f}" in row
    assert (tmp_path / "out" / "studies-tiny-size" / "wall_profile.png").stat().st_size
    assert "Cut from the bulk of a wider packing" in text
    assert f"(machine: {platform.machine()}, numba on one thread per run)" in text

    # the profiles are kept beside the runs, so a page needs no specimen; a cache that
    # cannot be written still gives the profile, measured afresh
    walls = tmp_path / "c" / "walls"
    assert len(list(walls.glob("*.json"))) == 2
    for f in walls.glob("*.json"):
        f.unlink()

    def unwritable(path, row):
        raise OSError(28, "No space left on device")

    with monkeypatch.context() as m:
        m.setattr(studies, "_write", unwritable)
        measured = studies.specimen_wall_profile(res.plan.cored[0], tmp_path / "c")
    assert not list(walls.glob("*.json"))
    assert np.array_equal(measured.lateral, res.walls["cored"].lateral)
    again = studies.run_studies(["choices"], "tiny", noise_seeds=2, cache=tmp_path / "c",
                                report_only=True, log=None)  # measures and keeps them
    shutil.rmtree(tmp_path / "c" / "specimens")
    kept = studies.run_studies(["choices"], "tiny", noise_seeds=2, cache=tmp_path / "c",
                               report_only=True, log=None)
    for kind, p in res.walls.items():
        for q in (again.walls[kind], kept.walls[kind]):
            assert all(np.array_equal(getattr(p, k), getattr(q, k))
                       for k in ("edges", "lateral", "ends"))
            assert (q.bulk, q.error, q.r_mean, q.radius) == (p.bulk, p.error, p.r_mean,
                                                             p.radius)


def test_cli_names_the_bad_input_without_a_traceback(capsys, tmp_path):
    from dem.cli import main
    from dem.lab import studies_command

    assert studies_command.NOISE_SEEDS == studies.NOISE_SEEDS

    assert main(["studies", "--only", "S_X", "--cache", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "dem studies: unknown study 'S_X'" in err and "Traceback" not in err
    assert main(["studies", "--seeds", "0"]) == 2
    assert "seeds = 0" in capsys.readouterr().err
    assert main(["studies", "--choice-draws", "6"]) == 2
    err = capsys.readouterr().err
    assert "choice-draws = 6" in err and "Traceback" not in err
    assert main(["studies", "--list"]) == 0
    out = capsys.readouterr().out
    assert "S_T" in out and "Figs 5.16" in out and "strain rate" not in out.splitlines()[0]


def test_each_page_prints_its_own_notes(tmp_path):
    from dem.lab.studies_report import _claim_metric
    from dem.lab.study_notes import Note, study_notes
    from dem.lab.thesis_data import Claim

    f = tmp_path / "notes.toml"
    f.write_text('[E_b]\ntext = "small"\nresults = "abc"\nthesis_text = "big"\n'
                 '[nu_b]\ntext = "only small"\n')
    assert study_notes(f, "small") == {"E_b": Note("small", "abc"), "nu_b": Note("only small")}
    assert study_notes(f, "thesis") == {"E_b": Note("big")}
    # a statement on the bonds broken after the peak is not judged on those at the peak
    after = Claim("broken", "decreasing", "the eventual number", at="eventual (total) count")
    assert _claim_metric(after) == "broken_end"
    assert _claim_metric(Claim("broken", "none", "at 40% of the strength")) == "broken_04"
    assert _claim_metric(Claim("broken", "none", "by the ultimate strength")) == "broken"


@pytest.mark.parametrize("over, match", [("[35.0, 70.0]", "two of the study's values"),
                                         ("35.0", "must be two"), ('"ab"', "must be two")])
def test_a_stated_change_over_values_the_study_lacks_is_refused(tmp_path, over, match):
    from dem.errors import InputError

    path = tmp_path / "studies.toml"
    path.write_text(f"""[[study]]
id = "E_b"
parameter = "E_b"
values = [5.0, 35.0, 80.0]
[[study.claim]]
quantity = "f_c"
direction = "decreasing"
change = -0.065
over = {over}
text = "the bulk strength increases slightly"
""")
    with pytest.raises(InputError, match=match):
        thesis_studies(path)


def test_paired_changes_pair_each_run_with_its_own_draw():
    """A run's change is taken against the reference run of its own packing and strength
    draw; a pair with a run missing, or without the metric, is left out."""
    p = studies.plan(["choices"], "small", noise_seeds=3, choice_draws=3)
    runs = p.choices["no plate friction"]
    rows = {p.noise[0]: {"f_c (MPa)": 30.0}, p.noise[1]: {"f_c (MPa)": 32.0},
            p.noise[2]: {"f_c (MPa)": 31.0},
            runs[0]: {"f_c (MPa)": 33.0}, runs[1]: {"f_c (MPa)": 32.0},
            runs[2]: {"unstable": "NaN"}}
    res = studies.StudyResults(p, rows, "x")
    got = res.paired_changes(runs, "f_c (MPa)")
    assert got == pytest.approx([0.1, 0.0], abs=1e-15)
    assert res.paired_changes(runs[::-1], "f_c (MPa)") == pytest.approx([0.0, 0.1], abs=1e-15)
    assert res.paired_changes(runs, "nu(0.4)").size == 0
    rows[runs[1]]["eps_c"], rows[p.noise[1]]["eps_c"] = float("nan"), 0.0015
    rows[runs[0]]["eps_c"], rows[p.noise[0]]["eps_c"] = 0.0016, 0.0015
    assert [r for r, _ in res.paired(runs, "eps_c")] == [runs[0]]  # a NaN change left out


def test_the_gap_sets_the_contact_studies_beside_the_thesis_tables():
    from dem.lab.study_gaps import contact_changes

    p = studies.plan(["mu_pp", "E_p"], "small", noise_seeds=2)
    fc = {0.1: 27.0, 0.5: 29.0, 1.0: 30.0, 10.0: 24.0, 35.0: 32.0, 40.0: 30.0, 70.0: 33.0}
    rows = {}
    for sid in ("mu_pp", "E_p"):
        values, _ = studies.StudyResults(p, {}, "x", []).series(sid, "f_c (MPa)")
        for value, runs in zip(values, p.by_study[sid], strict=True):
            for r in runs:
                rows[r] = {"f_c (MPa)": fc[value], "E_c(0.4) (GPa)": 20.0 + 0.01 * value,
                           "nu(0.4)": 0.2}
    got = contact_changes(studies.StudyResults(p, rows, "x", []))
    v, base, par, ours, theirs = got["particle friction (Table 5.7)"]
    assert (v, base, par) == (0.1, 1.0, "mu_pp")
    assert ours["f_c (MPa)"] == pytest.approx(27.0 / 30.0 - 1)
    assert theirs["f_c (MPa)"] == pytest.approx(30.6 / 30.5 - 1)  # Table 5.7
    assert ours["nu(0.4)"] == 0.0
    v, base, par, ours, theirs = got["particle Young's modulus (Table 5.6)"]
    assert (v, base) == (10.0, 35.0)
    assert ours["f_c (MPa)"] == pytest.approx(24.0 / 32.0 - 1)
    assert theirs["f_c (MPa)"] == pytest.approx(29.9 / 30.5 - 1)  # Table 5.6
    assert ours["E_c(0.4) (GPa)"] == pytest.approx(20.1 / 20.35 - 1)
    # a study without its runs is left out
    del rows[p.by_study["mu_pp"][0][0]]
    assert list(contact_changes(studies.StudyResults(p, rows, "x", []))) == \
        ["particle Young's modulus (Table 5.6)"]


def test_broken_pairs_kept_apart_is_a_run_option_and_a_measured_cause():
    from dem.lab.study_gaps import gaps_section

    apart = studies.make_run("thesis", 0, {"broken_pairs": "apart"}, packing=1)
    ref = studies.make_run("thesis", 0, {}, packing=1)
    assert apart.key() != ref.key() and apart.option("broken_pairs") == "apart"
    assert apart.material() == ref.material() and "broken_pairs = apart" in apart.label()
    with pytest.raises(InputError, match="broken_pairs = 'glued' is not one of"):
        studies.make_run("thesis", 0, {"broken_pairs": "glued"})
    p = studies.plan(["choices"], "thesis", noise_seeds=2)
    assert p.choices["broken pairs never touch again (not physical)"] == [apart]
    eps = np.linspace(0.0, 1.5e-3, 151)
    curve = {"curve_strain": eps.tolist(),
             "curve_stress_MPa": (33.82 * np.sin(eps / 1.5e-3 * np.pi / 2)).tolist()}

    def row(fc: float) -> dict:
        return {"f_c (MPa)": fc, "E_c(0.4) (GPa)": 26.0, "nu(0.4)": 0.184,
                "eps_c": 0.0015, "contacts_at_peak": 5966, "bonds": 97380, **curve}

    rows = {r: row(33.82 + r.seed) for r in p.packings + p.noise}
    rows[ref] = row(33.82)
    rows[apart] = row(28.52)
    text = "\n".join(gaps_section(studies.StudyResults(p, rows, "x", []), None, "f"))
    assert "| contacts of broken pairs | broken pairs kept apart" in text
    assert "take our reference run's f_c from 33.82 to 28.52 MPa (-15.7 % over the " \
        "paired draws)" in text
    # 20,561 particles (Table 4.1) with 9.58 bonds each: 98,487 bonds
    assert "At its peak 5,966 pairs touch (6.1 % of its bonds), where the thesis' Table 5.2 " \
        "counts 617 load-carrying contacts at the same E_b (0.63 % of the about 98,487 " \
        "bonds" in text
    assert "the thesis' f_c lies between ours with and without them" in text  # 30.95 MPa
    assert "the broken pairs kept apart (-15.7 %, not a physical model)" in text
    # without the thesis' contact studies beside ours, the gap is not laid at the contacts
    assert "it stays open" in text and "most likely in how the thesis' contacts" not in text
