"""The report's three forms and its plots."""

from __future__ import annotations

import base64
import json
import re
import struct
from html.parser import HTMLParser

import pytest

from results.compare import ComparisonSpec
from results.errors import ResultsError
from results.plots import render_plots, score_plot, success_rate_plot, transfer_plot
from results.records import TrialRecord
from results.report import AnalysisPlan, Report, build_report, render_json, report_json
from results.report_render import render_files, render_html, render_markdown
from tests.results.seed000 import seed000_records

CELL_KEYS = {"n", "successes", "rate", "ci_low", "ci_high", "prehensile_mean", "quality_mean",
             "damage_rate", "errors"}  # fmt: skip
COMPARISON_KEYS = {"a", "b", "test", "pair_by", "n_pairs", "statistic", "z", "p_value",
                   "p_adjusted", "effect_size"}  # fmt: skip


@pytest.fixture(scope="module")
def report() -> Report:
    plan = AnalysisPlan(
        comparisons=(
            ComparisonSpec.parse("svr_wht@tailored:misimi2018"),
            ComparisonSpec.parse("svr_wht@tailored:misimi2018", pair_by="trial"),
            ComparisonSpec.parse("svr_wht:svr"),  # ambiguous: reported with a note
        )
    )
    return build_report("lfd_food", seed000_records(errored=2), plan)


@pytest.fixture(scope="module")
def files(report: Report) -> dict[str, bytes]:
    return render_files(report)


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def test_json_has_exactly_the_contract_keys(report: Report) -> None:
    data = json.loads(render_json(report))
    assert set(data) == {"campaign", "group_by", "cells", "comparisons", "transfer", "training",
                         "reference", "provenance"}
    assert data["reference"] is None  # built without the paper's reference file
    assert data["campaign"] == "lfd_food"
    assert data["group_by"] == ["policy", "trained_on", "object", "condition"]
    for cell in data["cells"]:
        assert set(cell) == CELL_KEYS | set(data["group_by"])
    for comparison in data["comparisons"]:
        assert set(comparison) == COMPARISON_KEYS
    for entry in data["transfer"]:
        assert set(entry) == {"policy", "trained_on", "object", "n", "rate"}
    assert sum(c["n"] for c in data["cells"]) == 2520
    assert sum(c["errors"] for c in data["cells"]) == 2
    wilcoxon, mcnemar, failed = data["comparisons"]
    assert round(wilcoxon["z"], 3) == 1.997 and wilcoxon["pair_by"] == "object"
    assert mcnemar["test"] == "mcnemar" and mcnemar["pair_by"] == "trial"
    assert failed["p_value"] is None and failed["n_pairs"] == 0
    assert report_json(report) == data


def test_json_never_carries_nan() -> None:
    only_errors = [TrialRecord(key="k", policy="p", object="o", state="errored")]
    data = json.loads(render_json(build_report("c", only_errors)))
    assert data["cells"][0]["rate"] is None and data["cells"][0]["errors"] == 1
    same = [TrialRecord(key=f"{p}{i}", policy=p, object=o, success=True)
            for p in ("a", "b") for o in ("x", "y") for i in range(3)]  # fmt: skip
    tied = build_report("c", same, AnalysisPlan(comparisons=(ComparisonSpec("a", "b"),)))
    (comparison,) = json.loads(render_json(tied))["comparisons"]
    assert comparison["p_value"] == 1.0 and comparison["z"] is None
    assert "no difference to test" in render_markdown(tied)


def test_markdown_shows_tables_notes_and_plot_links(files: dict[str, bytes]) -> None:
    md = files["report.md"].decode()
    assert md.startswith("# graspcamp report: lfd_food")
    assert "2522 trials: 2520 done, 2 errored, 0 not finished." in md
    assert (
        "| svr_wht@tailored vs misimi2018 | Wilcoxon signed-rank | object | 7 | 1 | 1.997 | 0.0625 | 0.0458 |"
        in md
    )
    assert "not run: comparison svr_wht vs misimi2018" not in md  # that was svr_wht:svr
    assert "not run: comparison svr_wht vs svr" in md
    assert "errored trials are counted apart" in md
    for name in ("success_rates.png", "transfer.png", "scores.png"):
        assert re.search(rf"!\[[^\]]+\]\({re.escape(name)}\)", md)
        assert name in files
    # A table row for every cell.
    assert md.count("| svr_wht | aubergine | aubergine | - | 30 | 30 | 100.0% |") == 1
    assert "### svr_wht" in md and "| trained on \\ tested | aubergine |" in md


def test_method_notes_name_only_the_tests_that_ran(report: Report) -> None:
    both = render_markdown(report)
    assert "Wilcoxon: p is scipy.stats.wilcoxon's default" in both
    assert "McNemar: p is the exact binomial p" in both
    records = seed000_records()
    only_mcnemar = build_report("c", records, AnalysisPlan(comparisons=(
        ComparisonSpec.parse("svr_wht@tailored:misimi2018", pair_by="trial"),
    )))  # fmt: skip
    for text in (render_markdown(only_mcnemar), render_html(only_mcnemar)):
        assert "McNemar: p is the exact binomial p" in text and "r = z / sqrt(pairs)." in text
        assert "wilcoxon's default" not in text
    # A comparison that did not run explains nothing: its note says why it did not.
    none_ran = build_report("c", records, AnalysisPlan(comparisons=(ComparisonSpec.parse("svr_wht:svr"),)))
    assert "not run:" in render_markdown(none_ran)
    assert "r = z / sqrt(pairs)" not in render_markdown(none_ran)


class _Collector(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.srcs: list[str] = []
        self.links: list[str] = []
        self.tables = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag in ("img", "script") and a.get("src"):
            self.srcs.append(a["src"] or "")
        if tag == "link":
            self.links.append(a.get("href") or "")
        self.tables += tag == "table"


def test_html_is_self_contained_with_embedded_pngs(files: dict[str, bytes]) -> None:
    page = files["report.html"].decode()
    parser = _Collector()
    parser.feed(page)
    assert parser.links == []
    assert len(parser.srcs) == 3 and all(
        s.startswith("data:image/png;base64,") for s in parser.srcs
    )
    for src in parser.srcs:
        width, height = _png_size(base64.b64decode(src.split(",", 1)[1]))
        assert width > 400 and height > 200
    assert parser.tables >= 3  # comparisons, cells, transfer
    assert "http://" not in page and "https://" not in page


def test_html_escapes_what_users_named() -> None:
    records = [TrialRecord(key=f"k{i}", policy="<b>evil</b>", object="o&o", success=i % 2 == 0)
               for i in range(4)]  # fmt: skip
    page = render_html(build_report("<script>", records))
    assert "<b>evil</b>" not in page and "&lt;b&gt;evil&lt;/b&gt;" in page
    assert "<script>" not in page


def test_plots_have_data_or_are_left_out(report: Report) -> None:
    plots = render_plots(report.records, report.transfer)
    assert set(plots) == {"success_rates.png", "transfer.png", "scores.png"}
    assert success_rate_plot([]) is None and transfer_plot([]) is None and score_plot([]) is None
    untrained = [TrialRecord(key=f"k{i}", policy="p", object="o", success=True) for i in range(3)]
    assert set(render_plots(untrained, [])) == {"success_rates.png"}  # no scores, no transfer


def test_bars_skip_transfer_trials_but_keep_tailored_ones(report: Report) -> None:
    from results.plots import bar_records

    shown = bar_records(list(report.records))
    assert not any(r.block == "transfer" for r in shown)
    assert sum(r.block == "tailored" for r in shown) == 842  # 840 + 2 errored


def test_a_report_of_nothing_says_so() -> None:
    empty = build_report("fresh", [])
    assert "the campaign has no trials" in render_markdown(empty)
    assert json.loads(render_json(empty))["cells"] == []
    assert render_files(empty, ("json",)).keys() == {"report.json"}
    pending = build_report("c", [TrialRecord(key="k", policy="p", object="o", state="pending")])
    assert "no trial has finished yet" in render_markdown(pending)


def test_plan_validates_its_grouping() -> None:
    with pytest.raises(ResultsError, match="did you mean 'trained_on'"):
        AnalysisPlan(group_by=("policy", "trained"))
