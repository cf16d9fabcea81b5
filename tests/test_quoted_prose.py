"""The figures README's paragraph on the thesis-size gap quotes are the thesis-size study
page's (docs/thesis-studies-thesis-size.md, itself held to its records by
tests/test_study_page.py), and docs/lab.md's "What moves f_c" the small page's: each is
read off the page and looked for in the prose as the prose words it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "thesis-studies-thesis-size.md"


@pytest.fixture(scope="module")
def page() -> str:
    return PAGE.read_text()


@pytest.fixture(scope="module")
def readme() -> str:
    return " ".join((ROOT / "README.md").read_text().split())  # lines joined


def _num(pattern: str, text: str, group: int = 1) -> float:
    m = re.search(pattern, text)
    assert m, f"the page has no {pattern!r}"
    return float(m.group(group))


def _choice(page: str, label: str) -> float:
    """The mean f_c change of a model choice in the page's "What moves f_c" table (%)."""
    row = next((line for line in page.splitlines() if line.startswith(f"| {label} |")), None)
    assert row, f"no row {label!r} in the choices table"
    return float(row.split("|")[4].split("%")[0])


def test_readme_quotes_the_gauge_reading_of_the_page(page, readme):
    e_gauge = _num(r"GPa from the middle-third gauge \(([-+]\d+\.\d) %\)", page)
    e_bpp = _num(r"GPa \(([-+]\d+\.\d) %\) with the thesis' bonds per particle", page)
    nu_gauge = _num(r"with the gauge's axial strain \(([-+]\d+\.\d) %\); the packings", page)
    assert e_gauge < 0 and e_bpp < 0 and nu_gauge > 0  # the words README uses
    assert f"E_c(0.4) is {-e_gauge:.1f} % below the thesis'" in readme
    assert f"({-e_bpp:.1f} % with the thesis' 9.58 bonds per particle)" in readme
    assert f"nu(0.4) {nu_gauge:.1f} % above" in readme


def test_readme_quotes_the_strain_at_the_peak_of_the_page(page, readme):
    m = re.search(r"eps_c [\d.]+ \(([-+]\d+\.\d) % against the thesis\): f_c / E_c\(0\.4\) "
                  r"gives ([-+]\d+\.\d) % of it.*?the remaining ([-+]\d+\.\d) %", page)
    assert m, "the page has no strain-at-the-peak reading"
    total, straight, bend = (float(g) for g in m.groups())
    assert (f"eps_c's {total:+.0f} % follows: f_c over E_c(0.4) gives {straight:+.0f} % of "
            f"it, the bend of the curve before the peak {bend:+.0f} %") in readme


def test_readme_quotes_the_model_choices_of_the_page(page, readme):
    inc, dt, rate = (_choice(page, k) for k in ("incremental TBBM (the thesis' scheme)",
                                                 "dt 2e-7 s", "strain rate 0.5 /s"))
    assert f"move f_c by {inc:+.1f}, {dt:+.1f} and {rate:+.1f} %" in readme
    full = _choice(page, "contacts on the full overlap after a break")
    assert f"after a break (instead of the overlap at bonding) by {full:+.1f} %" in readme
    friction = _choice(page, "no plate friction")
    clipped = _choice(page, 'clipped ("capped") strength draw')
    assert f"(no plate friction {friction:+.1f} %, a clipped strength draw {clipped:+.1f} %)" \
        in readme


def test_readme_quotes_the_contact_studies_of_the_page(page, readme):
    m = re.search(r"mu_pp 0\.1 for 1, ([-+]\d+\.\d) % \(its table\) against our "
                  r"([-+]\d+\.\d) %; E_p 10 for 35, ([-+]\d+\.\d) % \(its table\) against "
                  r"our ([-+]\d+\.\d) %", page)
    assert m, "the page does not set the contact studies beside the thesis'"
    mu_th, mu_ours, ep_th, ep_ours = (float(g) for g in m.groups())
    assert (f"a particle friction of 0.1 for 1 moves its f_c by {mu_th:+.1f} % (Table 5.7) "
            f"and ours by {mu_ours:+.1f} %") in readme
    assert (f"E_p 10 GPa for 35 GPa its by {ep_th:+.1f} % (Table 5.6) and ours by "
            f"{ep_ours:+.1f} %") in readme


def test_readme_quotes_the_broken_pairs_kept_apart(page, readme):
    label = "broken pairs never touch again (not physical)"
    thesis = _choice(page, label)
    small = _choice((ROOT / "docs" / "thesis-studies.md").read_text(), label)
    assert (f"the broken pairs move f_c by {thesis:+.1f} % at thesis size and "
            f"{small:+.1f} % on the small specimen") in readme
    m = re.search(r"At its peak [\d,]+ pairs touch \((\d+\.\d) % of its bonds\), where the "
                  r"thesis' Table 5.2 counts 617 load-carrying contacts at the same E_b "
                  r"\((\d+\.\d\d) % of", page)
    assert m, "the page does not set the touching pairs beside Table 5.2"
    assert (f"{m.group(1)} % of our reference run's bonds have their pair touching where "
            f"the thesis' Table 5.2 counts load-carrying contacts for {m.group(2)} % of "
            "its bonds") in readme


def test_the_load_shares_quoted_are_the_recorded_ones(readme):
    """README's and the notes' shares of the axial load the contacts carry at the peak are
    those of the benchmarks' ``load_share`` section (``python -m benchmarks.run --only
    load_share``)."""
    import json

    sec = json.loads((ROOT / "benchmarks" / "results.json").read_text())["sections"][
        "load_share"]
    assert not sec["quick"]
    runs = sec["result"]
    share = {k: 100 * (1 - v["at_peak"]["bonds"]) for k, v in runs.items() if k != "commands"}
    for v in (runs[k]["at_peak"] for k in share):  # "all of them broken bonds"
        assert v["n_contacts"] == v["n_contacts_once_bonded"] > 0
    assert (f"carry under 0.4 % of the axial load at the peak ({share['thesis']:.2f} % at "
            f"thesis size, {share['small']:.2f} % on the small specimen") in readme
    notes = " ".join((ROOT / "dem" / "lab" / "data" / "study_notes.toml").read_text().split())
    assert (f"carry {share['small']:.2f} % of the axial load at the peak at friction 1 and "
            f"{share['small_mu_pp_0.1']:.2f} % at 0.1") in notes
    assert (f"carry {share['small']:.2f} % of the axial load at the peak at 40 GPa and "
            f"{share['small_E_p_10']:.2f} % at 10 GPa") in notes
    assert f"touching pairs carry {share['thesis']:.2f} % of the axial load at the peak" \
        in notes
    assert f"touching pairs carry {share['small']:.2f} % of the axial load at the peak" \
        in notes


def _choice_p(page: str, label: str) -> float:
    """The paired t-test's p of a model choice in the page's "What moves f_c" table."""
    row = next(line for line in page.splitlines() if line.startswith(f"| {label} |"))
    return float(row.split("|")[5])


def test_lab_md_quotes_the_model_choices_of_the_small_page():
    page = (ROOT / "docs" / "thesis-studies.md").read_text()
    lab = " ".join((ROOT / "docs" / "lab.md").read_text().split())
    clipped = _choice(page, 'clipped ("capped") strength draw')
    apart = _choice(page, "broken pairs never touch again (not physical)")
    friction = _choice(page, "no plate friction")
    full = _choice(page, "contacts on the full overlap after a break")
    inc = _choice(page, "incremental TBBM (the thesis' scheme)")
    assert (f"The clipped strength draw ({clipped:+.1f} %), the broken pairs kept apart once "
            f"their bonds break ({apart:+.1f} %;") in lab
    assert (f"and no plate friction ({friction:+.1f} %) move f_c most, contacts on the full "
            f"overlap after a break {full:+.1f} % and the incremental formulation "
            f"{inc:+.1f} % (on every draw)") in lab
    # "on every draw": the incremental formulation's whole range of changes is below zero
    row = next(x for x in page.splitlines()
               if x.startswith("| incremental TBBM (the thesis' scheme) |"))
    assert float(re.search(r"to ([-+]\d+\.\d) %\)", row.split("|")[4]).group(1)) < 0
    ps = [_choice_p(page, k) for k in ("strain rate 0.5 /s", "plates 10 times stiffer",
                                       "dt 2e-7 s")]
    assert f"(p {min(ps):.2f}-{max(ps):.2f})" in lab
