"""Two-way success tables and their comparison with a published-margins file or another campaign."""

from __future__ import annotations

from pathlib import Path

import pytest

from results.crosstab import compare_tables, compare_with_reference, crosstab, load_reference
from results.crosstab_report import render_json, render_markdown
from results.errors import ResultsError
from results.records import TrialRecord


def _records(pattern: dict[tuple[str, str], list[bool]], policy: str = "primitives") -> list[TrialRecord]:
    out = []
    for (zone, obj), outcomes in pattern.items():
        for i, ok in enumerate(outcomes):
            out.append(TrialRecord(key=f"{policy}-{zone}-{obj}-{i}", policy=policy, object=obj,
                                   block="handover", condition=f"contact={zone}", success=ok))
    out.append(TrialRecord(key="pending", policy=policy, object="pen", condition="contact=D1",
                           state="pending"))
    return out


PATTERN = {("D1", "pen"): [True, True, False], ("D10", "pen"): [True], ("D2", "mug"): [False, False]}


def test_table_counts_cells_and_margins_of_finished_trials_in_natural_order() -> None:
    tab = crosstab(_records(PATTERN), "contact", "object", {"policy": "primitives"})
    assert tab.rows == ("D1", "D2", "D10") and tab.cols == ("mug", "pen")
    assert (tab.cells[("D1", "pen")].successes, tab.cells[("D1", "pen")].n) == (2, 3)
    assert tab.col_margins["pen"].n == 4 and tab.total.successes == 3 and tab.total.n == 6
    md = render_markdown(tab)
    assert "| D1 |  | 2/3 | 2/3 |" in md and "Overall: 3 / 6 = 50.00%" in md
    with pytest.raises(ResultsError, match="fields: policy, object, block, trained_on, contact"):
        crosstab(_records(PATTERN), "zone", "object")


def _margins_file(tmp_path: Path, rows: str) -> Path:
    ref = tmp_path / "ref.yaml"
    ref.write_text("paper: p\ncampaigns: [c]\nsections:\n"
                   "  - {id: all, title: t, margin: total, ours: {metric: success_rate, policy: primitives},\n"
                   "     findings: [{id: all, quote: '80 of 100', paper: {successes: 80, trials: 100}}]}\n"
                   "  - id: zones\n    title: by zone\n    margin: contact\n"
                   "    ours: {metric: success_rate, policy: primitives}\n    findings:\n" + rows)
    return ref


def test_reference_margins_are_compared_where_the_table_has_them(tmp_path: Path) -> None:
    ref = _margins_file(tmp_path, "".join(
        f"      - {{id: {z}, quote: '{z} {s} {f}', paper: {{successes: {s}, failures: {f}}}, ours: {{condition: {{contact: {z}}}}}}}\n"
        for z, s, f in (("D1", 9, 1), ("D2", 10, 0), ("P8", 1, 9))))
    tab = crosstab(_records(PATTERN), "contact", "object")
    cmp = compare_with_reference(tab, load_reference(ref))
    keys = [c.key for c in cmp.margins["contact"]]
    assert keys == ["D1", "D2"]  # P8 was not run, D10 is not in the reference
    d2 = cmp.margins["contact"][1]
    assert d2.difference == pytest.approx(-1.0) and d2.p_value is not None and d2.p_value < 0.05
    assert cmp.total is not None and cmp.total.difference == pytest.approx(0.5 - 0.8)
    assert render_json(tab, (cmp,))["comparisons"][0]["total"]["theirs"]["n"] == 100


def test_the_shipped_table_ii_sums_to_the_papers_1914_handovers() -> None:
    ref = load_reference(Path(__file__).resolve().parents[2] / "campaigns" / "reference" / "seed004_touch_primitives.yaml")
    assert ref.total is not None and (ref.total.successes, ref.total.n) == (1645, 1914)
    for name in ("contact", "object"):
        margin = ref.margins[name]
        assert sum(t.successes for t in margin.values()) == 1645 and sum(t.n for t in margin.values()) == 1914
    assert len(ref.margins["contact"]) == 29 and len(ref.margins["object"]) == 22


def test_a_bad_reference_names_the_file_line_and_entry(tmp_path: Path) -> None:
    ref = _margins_file(tmp_path, "      - {id: D1, quote: q, paper: {successes: 9}}\n")
    with pytest.raises(ResultsError, match=r"ref.yaml:11: sections\[1\].findings\[0\].paper: successes needs failures"):
        load_reference(ref)
    ref = _margins_file(tmp_path, "      - {id: D1, quote: q, paper: {successes: 9, trials: 3}}\n")
    with pytest.raises(ResultsError, match="9 successes out of 3 trials"):
        load_reference(ref)


def test_two_campaigns_compare_cell_by_cell() -> None:
    lab = {("D1", "pen"): [True, True, True], ("D2", "mug"): [True, False]}
    ours = crosstab(_records(PATTERN), "contact", "object")
    theirs = crosstab(_records(lab, "primitives"), "contact", "object")
    cmp = compare_tables(ours, theirs, "campaign lab")
    cells = {c.key: c for c in cmp.cells}
    assert set(cells) == {"D1/pen", "D2/mug", "D10/pen"}
    assert cells["D10/pen"].theirs.n == 0 and cells["D10/pen"].p_value is None
    assert cells["D2/mug"].difference == pytest.approx(-0.5)
