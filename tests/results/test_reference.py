"""The papers' published numbers beside ours: the shipped reference files, the verdicts, the errors."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from results.compare import ComparisonSpec
from results.errors import ResultsError
from results.records import TrialRecord
from results.reference_check import check_reference, our_figure
from results.reference_file import Ours, load_reference, parse_reference, reference_for
from results.report import AnalysisPlan, build_report, render_json
from results.report_render import render_html, render_markdown
from tests.results.seed000 import seed000_records

ROOT = Path(__file__).resolve().parents[2]
REFERENCES = ROOT / "campaigns" / "reference"
SEEDS = ROOT.parent / "shared" / "seeds"
if not SEEDS.is_dir():  # a worktree beside the main checkout
    SEEDS = Path("/work/shared/seeds")
WILCOXON = ComparisonSpec("svr_wht", "misimi2018", a_blocks=("tailored", "baselines"),
                          b_blocks=("tailored", "baselines"))


def _numbers(text: str) -> set[float]:
    return {float(x) for x in re.findall(r"\d+(?:\.\d+)?", text)}


@pytest.mark.parametrize("path", sorted(REFERENCES.glob("*.yaml")), ids=lambda p: p.stem)
def test_each_quote_is_on_its_line_of_the_paper_and_carries_the_number(path: Path) -> None:
    ref = load_reference(path)
    assert ref.text is not None
    paper = SEEDS / ref.text
    if not paper.exists():
        pytest.skip(f"the seed texts are not here ({paper})")
    lines = paper.read_text().splitlines()

    def norm(s: str) -> str:
        return " ".join(s.split())

    for section, f in ref.findings():
        assert f.line is not None, (section.id, f.id)
        assert norm(f.quote) in norm(lines[f.line - 1]), (section.id, f.id, f.line)
        printed = _numbers(f.quote)
        if not printed or f.paper.direction:
            continue  # a statement the paper words, read as a bound (its `reading` says how)
        numbers = [f.paper.value, f.paper.mean, f.paper.sd, f.paper.percent_error, f.paper.successes,
                   f.paper.failures, *(f.paper.range or ())]
        for x in (x for x in numbers if x is not None):
            # Substrings, not parsed numbers: seed 003's text runs a table row's cells together.
            forms = {repr(float(x)), repr(x), f"{100 * x:g}%"}
            assert any(form in f.quote for form in forms), (f.id, x, f.quote)


def test_every_seed_campaign_finds_exactly_its_reference() -> None:
    campaigns = sorted(p.stem for p in (ROOT / "campaigns").glob("*.yaml")
                       if p.stem.startswith(("seed00", "lfd_food")))
    for name in campaigns:
        ref = reference_for(name, REFERENCES)
        assert ref is not None, name
    for path in REFERENCES.glob("*.yaml"):  # and every campaign a reference names exists
        for name in load_reference(path).campaigns:
            assert (ROOT / "campaigns" / f"{name}.yaml").exists(), (path.name, name)
    assert reference_for("quickstart", REFERENCES) is None


def test_verdicts_are_computed_from_our_trials() -> None:
    ref = load_reference(REFERENCES / "lfd_food.yaml")
    report = build_report("lfd_food", seed000_records(), AnalysisPlan(comparisons=(WILCOXON,)), reference=ref)
    assert report.reference is not None
    got = {c.finding.id: c for c in report.reference.checked}
    # SVR-WHT on the five trained produce: 145 / 150; the paper's 100% is outside its Wilson interval.
    svr = got["svr_wht_trained"]
    assert svr.ours.estimate == pytest.approx(145 / 150) and svr.ours.n == 150
    assert svr.ours.ci == pytest.approx(stats.binomtest(145, 150).proportion_ci(method="wilson"))
    assert svr.verdict == "not reproduced"
    assert got["wilcoxon_z"].ours.estimate == pytest.approx(1.997, abs=0.01)
    assert got["wilcoxon_z"].verdict == "reproduced" and got["wilcoxon_p"].verdict == "reproduced"
    assert got["gentle_success"].verdict == "reproduced"  # 8 / 210, interval wholly below 30%
    assert got["strong_damage"].verdict == "reproduced"
    assert got["teleop_success"].verdict == "not comparable"
    # 9 / 30 on lettuce -> aubergine: the interval straddles the paper's "fails" (read as <= 30%).
    assert got["light_to_heavy"].verdict == "inconclusive"
    # Fewer trials of a cell: the same figure loses its verdict rather than inventing one.
    worse = [r for r in seed000_records() if not (r.policy == "svr_wht" and r.block == "tailored")]
    again = {c.finding.id: c for c in check_reference(ref, worse)}
    assert again["svr_wht_trained"].ours.estimate is None
    assert again["svr_wht_trained"].verdict == "not comparable"
    md, html = render_markdown(report), render_html(report)
    assert "## The paper beside ours" in md and "(line 251)" in md and "not reproduced" in md
    assert "The paper beside ours" in html and "peaked at 100% for SVR-WHT" in html
    data = json.loads(render_json(report))
    assert data["reference"]["verdicts"]["reproduced"] >= 4
    assert {f["id"] for f in data["reference"]["findings"]} == set(got)
    assert json.loads(render_json(build_report("x", worse)))["reference"] is None


def _rec(i: int, policy: str, value: float, **kw: object) -> TrialRecord:
    return TrialRecord(key=f"k{i}", policy=policy, object="spaghetti", block="evaluation", success=True,
                       grasped_weight_g=value, extras={"grasped_weight_g": value}, **kw)  # type: ignore[arg-type]


def test_mean_and_difference_intervals_match_scipy() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.normal(50, 5, 12), rng.normal(44, 15, 9)
    records = [_rec(i, "aug", float(w)) for i, w in enumerate(a)] + \
        [_rec(100 + i, "base", float(w)) for i, w in enumerate(b)]
    mean = our_figure(records, Ours(metric="mean", policy="aug", field="grasped_weight_g"))
    assert mean.ci == pytest.approx(stats.t.interval(0.95, len(a) - 1, loc=a.mean(), scale=stats.sem(a)))
    assert mean.sd == pytest.approx(np.std(a, ddof=1))
    sd = our_figure(records, Ours(metric="sd", policy="base", field="grasped_weight_g"))
    s2 = np.var(b, ddof=1) * (len(b) - 1)
    chi_lo, chi_hi = stats.chi2.interval(0.95, len(b) - 1)
    assert sd.estimate == pytest.approx(np.std(b, ddof=1))
    assert sd.ci == pytest.approx((np.sqrt(s2 / chi_hi), np.sqrt(s2 / chi_lo)))
    diff = our_figure(records, Ours(metric="mean_difference", a="aug", b="base", field="grasped_weight_g"))
    welch = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert diff.estimate == pytest.approx(a.mean() - b.mean())
    assert diff.ci == pytest.approx((welch.low, welch.high))


def test_a_trial_of_grasps_in_a_row_counts_every_grasp() -> None:
    # Seed 003's trial is 100 grasps from one tray: the paper's mean and SD are over grasps.
    first, second = [48.0, 53.0, 50.5], [41.0, 57.0]
    records = [TrialRecord(key=f"t{i}", policy="aug", object="spaghetti", block="evaluation", success=True,
                           grasped_weight_g=float(np.mean(ws)), extras={"grasped_weights_g": ws})
               for i, ws in enumerate((first, second))]
    sd = our_figure(records, Ours(metric="sd", policy="aug", field="grasped_weights_g"))
    assert sd.estimate == pytest.approx(np.std(first + second, ddof=1))


BAD = """\
paper: a paper
campaigns: [c]
sections:
  - id: s
    title: t
    findings:
      - id: f
        quote: "x"
        paper: {value: 1.0}
        ours: {metric: success_rate, polciy: p}
"""


def test_a_bad_reference_file_is_located_with_a_did_you_mean(tmp_path: Path) -> None:
    bad = tmp_path / "ref.yaml"
    bad.write_text(BAD)
    with pytest.raises(ResultsError, match=r"ref\.yaml:10: sections\[0\]\.findings\[0\]\.ours\.polciy: "
                                           r"unknown field \(did you mean 'policy'\?\)"):
        load_reference(bad)
    cases = [
        ("metric: success_rate, polciy: p", "metric: sucess_rate, policy: p",
         r":10: sections\[0\]\.findings\[0\]\.ours\.metric: unknown metric 'sucess_rate' \(did you mean 'success_rate'"),
        ("metric: success_rate, polciy: p", "metric: mean, policy: p",
         r":10: sections\[0\]\.findings\[0\]\.ours: metric mean needs field"),
        ("{value: 1.0}", "{value: 1.0, range: [0, 1]}",
         r":9: sections\[0\]\.findings\[0\]\.paper: give exactly one of .* \(got value, range\)"),
        ("{value: 1.0}", "{successes: 3}", r":9: .*paper: successes needs failures or trials"),
        ('quote: "x"', "quote: [x", r"ref\.yaml:\d+: not valid YAML"),
    ]
    for old, new, message in cases:
        with pytest.raises(ResultsError, match=message):
            parse_reference(BAD.replace(old, new), str(bad))
    with pytest.raises(ResultsError, match="no such reference file"):
        load_reference(tmp_path / "missing.yaml")
