"""`graspcamp table`: a Table II-form table of an imported campaign, against a lab's and a paper's."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.orchestrator.test_reports_cli import gc

SIM = """policy,object,success,trial,condition
primitives,pen,1,0,contact=D1
primitives,pen,1,1,contact=D1
primitives,mug,0,0,contact=D1
primitives,pen,0,0,contact=P8
"""
LAB = """policy,object,success,trial,condition
primitives,pen,1,0,contact=D1
primitives,mug,1,0,contact=D1
primitives,pen,1,0,contact=P8
"""


def test_table_against_a_lab_campaign_and_a_reference(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name, text in (("sim", SIM), ("lab", LAB)):
        (tmp_path / f"{name}.csv").write_text(text)
        assert gc(capsys, "results", "import", str(tmp_path / f"{name}.csv"), "--campaign", name)[0] == 0
    ref = tmp_path / "ref.yaml"
    ref.write_text("paper: p\ncampaigns: [sim]\nsections:\n"
                   "  - {id: all, title: all, margin: total, ours: {metric: success_rate, policy: primitives},\n"
                   "     findings: [{id: all, quote: '9 of 10', paper: {successes: 9, trials: 10}}]}\n"
                   "  - {id: zones, title: by zone, margin: contact, ours: {metric: success_rate, policy: primitives},\n"
                   "     findings: [{id: D1, quote: 'D1 5 0', paper: {successes: 5, failures: 0}}]}\n")
    code, out, err = gc(capsys, "table", "sim", "--rows", "contact", "--cols", "object",
                        "--against", "lab", "--reference", str(ref))
    assert code == 0, err
    assert "| D1 | 0/1 | 2/2 | 2/3 |" in out and "Overall: 2 / 4 = 50.00%" in out
    assert "### Against campaign lab" in out and "| D1/mug | 0/1 |" in out
    assert f"### Against {ref}" in out
    code, _, err = gc(capsys, "table", "sim", "--where", "policy")
    assert code != 0 and "is not FIELD=VALUE" in err
    code, _, err = gc(capsys, "table", "sim", "--rows", "zone")
    assert code != 0 and "fields: policy, object, block, trained_on, contact" in err
