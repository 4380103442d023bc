"""Portioning results: the paper's table columns, histograms, and the paired |error| test against scipy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.stats import wilcoxon

from results.portioning import beside_reference, paired_error_test, weight_histogram, weight_table
from results.reference_file import load_reference

REFERENCE = Path(__file__).resolve().parents[2] / "campaigns" / "reference" / "seed003_spaghetti.yaml"


def _records() -> list[dict]:
    rng = np.random.default_rng(0)
    out = []
    for tset in (1, 2):
        for seed in range(12):
            for policy, (mu, sd) in {"sac_augmented": (50, 5), "sac_baseline": (44, 15)}.items():
                out.append({"policy": policy, "object": "spaghetti", "condition": {"trial_set": tset},
                            "seed": 100 * tset + seed, "grasped_weight_g": float(rng.normal(mu, sd))})
    out.append({"policy": "sac_baseline", "object": "spaghetti", "condition": {"trial_set": 1}, "seed": 1,
                "grasped_weight_g": None})  # an errored trial is skipped
    return out


def test_table_has_the_papers_columns() -> None:
    recs = _records()
    rows = weight_table(recs, 50.0, 5.0)
    assert [(r.policy, r.trial_set) for r in rows] == [
        ("sac_augmented", "1"), ("sac_baseline", "1"), ("sac_augmented", "2"), ("sac_baseline", "2")]
    ws = [r["grasped_weight_g"] for r in recs if r["policy"] == "sac_baseline"
          and r["condition"]["trial_set"] == 1 and r["grasped_weight_g"] is not None]
    row = rows[1]
    assert row.n == 12 and row.mean_g == pytest.approx(np.mean(ws))
    assert row.sd_g == pytest.approx(np.std(ws, ddof=1))  # the sample standard deviation
    assert row.percent_error == pytest.approx(abs(np.mean(ws) - 50) / 50 * 100)
    # The paper's own row: 50.2408 g -> 0.4816 % error.
    one = weight_table([{"policy": "p", "object": "o", "grasped_weight_g": 50.2408}], 50.0, 5.0)[0]
    assert one.percent_error == pytest.approx(0.4816)


def test_histogram_counts_every_weight_once() -> None:
    recs = _records()
    hist = weight_histogram(recs, [0, 45, 55, 200])
    assert sum(hist["sac_augmented"]) == 24 and sum(hist["sac_baseline"]) == 24
    assert weight_histogram([{"policy": "p", "grasped_weight_g": 200.0}], [0, 100, 200]) == {"p": [0, 1]}


def test_paired_error_test_matches_scipy_on_shared_scenes() -> None:
    recs = _records()
    t = paired_error_test(recs, "sac_augmented", "sac_baseline", 50.0)
    key = lambda r: (r["condition"]["trial_set"], r["seed"])  # noqa: E731
    a = {key(r): abs(r["grasped_weight_g"] - 50) for r in recs if r["policy"] == "sac_augmented"}
    b = {key(r): abs(r["grasped_weight_g"] - 50) for r in recs
         if r["policy"] == "sac_baseline" and r["grasped_weight_g"] is not None}
    shared = sorted(set(a) & set(b))
    ref = wilcoxon([a[k] for k in shared], [b[k] for k in shared])
    assert t.pairs == 24 and t.p_value == pytest.approx(ref.pvalue) and t.statistic == pytest.approx(ref.statistic)
    assert t.mean_abs_error_a < t.mean_abs_error_b


def test_reference_rows_stand_beside_ours() -> None:
    reference = load_reference(REFERENCE)
    rows = weight_table(_records(), 50.0, 5.0)
    side = beside_reference(rows, reference)
    assert len(side) == 7 and side[0]["mean_g"] == pytest.approx(50.2408)
    assert side[0]["ours"] is rows[0] and side[-1]["ours"] is None  # soba was not in these records


def test_campaign_report_gains_a_grasped_weight_section_from_trial_records() -> None:
    from results.records import TrialRecord
    from results.report import build_report
    from results.report_render import render_markdown

    recs = [TrialRecord(key=f"k{p}{s}", policy=p, object="spaghetti", condition="trial_set=1", seed=s,
                        success=abs(w - 50) <= 5, prehensile_score=4.0, quality_score=4.0, grasped_weight_g=w,
                        extras={"grasped_weight_g": w, "weight_error_g": w - 50.0})
            for s, (wa, wb) in enumerate([(49.0, 30.0), (52.0, 70.0), (47.0, 12.0)])
            for p, w in (("sac_augmented", wa), ("sac_baseline", wb))]
    md = render_markdown(build_report("c", recs))
    assert "## Grasped weight" in md and "Target 50 g" in md
    assert "| sac_augmented | spaghetti | 1 | 3 | 49.3 |" in md
    assert "sac_augmented vs sac_baseline: 3 pairs" in md
    plain = [TrialRecord(key="x", policy="p", object="o", success=True, prehensile_score=4.0, quality_score=4.0)]
    assert "Grasped weight" not in render_markdown(build_report("c", plain))


def test_a_trial_of_grasps_in_a_row_counts_each_grasp_and_pairs_them_by_index() -> None:
    from results.portioning import grasp_records
    from results.records import TrialRecord

    aug = [48.0, 51.0, 55.0, 47.5, 50.5]
    base = [30.0, 70.0, 44.0, 61.0, 20.0]
    recs = [TrialRecord(key=p, policy=p, object="spaghetti", condition="trial_set=1", seed=7, success=True,
                        prehensile_score=4.0, quality_score=4.0, grasped_weight_g=float(np.mean(ws)),
                        extras={"grasped_weight_g": float(np.mean(ws)), "grasped_weights_g": ws,
                                "weight_error_g": float(np.mean(ws)) - 50.0})
            for p, ws in (("sac_augmented", aug), ("sac_baseline", base))]
    expanded = list(grasp_records(recs))
    assert [r["grasp"] for r in expanded] == [0, 1, 2, 3, 4] * 2
    rows = weight_table(recs, 50.0, 5.0)
    assert rows[0].n == 5 and rows[0].mean_g == pytest.approx(np.mean(aug))
    assert rows[0].sd_g == pytest.approx(np.std(aug, ddof=1))  # the sample SD over the trial's grasps
    assert rows[1].percent_error == pytest.approx(abs(np.mean(base) - 50.0) / 50.0 * 100.0)
    assert sum(weight_histogram(recs, [0, 45, 55, 200])["sac_augmented"]) == 5
    test = paired_error_test(recs, "sac_augmented", "sac_baseline", 50.0)
    expected = wilcoxon([abs(w - 50) for w in aug], [abs(w - 50) for w in base])
    assert test.pairs == 5 and test.p_value == pytest.approx(expected.pvalue)
