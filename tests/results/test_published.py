"""The paper's published figures beside ours: the shipped seed-000 reference on known records."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from results.compare import ComparisonSpec
from results.errors import ResultsError
from results.published import load_reference, published_rows
from results.report import AnalysisPlan, build_report, render_json, render_markdown
from tests.results.seed000 import seed000_records

REFERENCE = Path(__file__).resolve().parents[2] / "campaigns" / "published" / "lfd_food.yaml"
WILCOXON = ComparisonSpec("svr_wht", "misimi2018", a_blocks=("tailored", "baselines"),
                          b_blocks=("tailored", "baselines"))


def test_the_shipped_reference_is_seed_000s_text() -> None:
    ref = load_reference(REFERENCE)
    by_id = {f["id"]: f for f in ref["findings"]}
    assert "lfd_food" in ref["campaigns"]
    assert by_id["wilcoxon_z"]["paper"] == 1.997 and by_id["wilcoxon_p"]["paper"] == 0.046
    assert by_id["teleop_success"]["paper"] == [0.46, 0.68]
    assert by_id["heatmap_vs_misimi"]["paper"] == 0.35
    assert by_id["gentle_damage"]["paper"] == 0.0


def test_rows_compute_our_figure_and_whether_it_goes_the_papers_way() -> None:
    records = seed000_records()
    report = build_report("lfd_food", records, AnalysisPlan(comparisons=(WILCOXON,)),
                          reference=load_reference(REFERENCE))
    rows = {r.id: r for r in report.published}
    # SVR-WHT on the five trained produce: (30 + 26 + 30 + 29 + 30) / 150
    assert rows["svr_wht_trained"].ours == pytest.approx(145 / 150) and rows["svr_wht_trained"].n == 150
    assert rows["svr_wht_trained"].agrees is True
    assert rows["wilcoxon_z"].ours == pytest.approx(1.997, abs=0.01) and rows["wilcoxon_z"].agrees
    assert rows["wilcoxon_p"].agrees is True
    assert rows["gentle_success"].ours == pytest.approx(8 / 210) and rows["gentle_success"].agrees
    assert rows["strong_damage"].ours == 1.0 and rows["strong_damage"].agrees
    assert rows["teleop_success"].ours is None and rows["teleop_success"].agrees is None
    worse = [r for r in records if not (r.policy == "svr_wht" and r.block == "tailored")]
    low = {r.id: r for r in published_rows(load_reference(REFERENCE), worse)}
    assert low["svr_wht_trained"].ours is None and low["svr_wht_trained"].agrees is None
    md = render_markdown(report)
    assert "## Published beside ours" in md and "1.997" in md
    # the JSON contract is unchanged
    assert set(json.loads(render_json(report))) == {"campaign", "group_by", "cells", "comparisons", "transfer", "provenance", "training"}


def test_a_bad_reference_file_is_located(tmp_path: Path) -> None:
    bad = tmp_path / "x.yaml"
    bad.write_text("findings:\n  - {claim: no id}\n")
    with pytest.raises(ResultsError, match=r"x.yaml: findings\[0\] needs an 'id'"):
        load_reference(bad)
