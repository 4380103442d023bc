"""A seed campaign's report shows the paper's numbers beside ours; a broken reference file is one located line.

The campaign is seed 004's reduced one cut to 4 handovers and 1 bump (2 demonstrated
primitives): trained, run on the session's Ray in MuJoCo, recorded in SQLite and
reported by ``graspcamp run``, then by ``graspcamp report`` in each form.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from tests.conftest import CAMPAIGNS
from tests.orchestrator.test_reports_cli import gc


def _tiny_seed004(tmp_path: Path) -> Path:
    spec = yaml.safe_load((CAMPAIGNS / "seed004_touch_primitives_reduced.yaml").read_text())
    spec["objects"] = ["pen", "mug", "wrench", "tennis_ball"]
    spec["policies"] = {"primitives": {**spec["policies"]["primitives"],
                                       "train": {"demonstrations": 2, "objects": ["tennis_ball"]}}}
    blocks = {b["name"]: b for b in spec["blocks"]}
    handover = {**blocks["handover"], "objects": ["pen", "mug"], "conditions": {"cartesian": {"contact": ["D1", "D2"]}}}
    bumps = {**blocks["bumps"], "trials": 1, "conditions": {"cartesian": {"contact": ["B1"]}}}
    spec["blocks"] = [handover, bumps]
    spec.pop("analysis", None)
    path = tmp_path / "seed004_tiny.yaml"  # the name inside is the reduced campaign's: its reference applies
    path.write_text(yaml.safe_dump(spec))
    return path


@pytest.mark.slow
@pytest.mark.usefixtures("ray_local")
def test_a_real_seed_campaign_reports_the_papers_numbers_beside_ours(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = gc(capsys, "run", str(_tiny_seed004(tmp_path)), "-q")
    assert code == 0, err
    name = "seed004_touch_primitives_reduced"
    md = (graspcamp_home / name / "report.md").read_text()
    assert "## The paper beside ours" in md
    assert "“D1 58 8 87.88%” (line 161)" in md and "| 58/66 (87.9%) |" in md
    assert "Not run in this campaign (27): D3, D4," in md  # 29 zones, 2 run
    assert "### Successes by contact x object (policy=primitives, block=handover)" in md
    code, out, _ = gc(capsys, "report", name, "--format", "json")
    data = json.loads(out)["reference"]
    by_id = {f["id"]: f for f in data["findings"]}
    d1 = by_id["D1"]
    assert d1["n"] == 2 and d1["verdict"] in ("reproduced", "not reproduced")
    # The verdict is the paper's rate against our Wilson interval, computed here from the trials.
    inside = d1["ci_low"] <= 58 / 66 <= d1["ci_high"]
    assert d1["verdict"] == ("reproduced" if inside else "not reproduced")
    assert by_id["D3"]["verdict"] == "not comparable" and by_id["D3"]["ours"] is None
    assert by_id["rejected"]["n"] == 1  # the bump
    assert sum(data["verdicts"].values()) == len(data["findings"]) == 53
    out_html = tmp_path / "r.html"
    assert gc(capsys, "report", name, "-o", str(out_html))[0] == 0
    assert "The paper beside ours" in out_html.read_text() and "D1 58 8 87.88%" in out_html.read_text()


def test_a_broken_reference_file_is_one_located_line_and_exit_2(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import orchestrator.reporting as reporting

    refs = tmp_path / "reference"
    refs.mkdir()
    (refs / "lab.yaml").write_text(
        "paper: p\ncampaigns: [lab]\nsections:\n  - id: s\n    title: t\n    findings:\n"
        "      - {id: f, quote: q, paper: {value: 0.5}, ours: {metric: success_rate, polcy: svr}}\n")
    monkeypatch.setattr(reporting, "REFERENCE_DIR", refs)
    csv = tmp_path / "lab.csv"
    csv.write_text("policy,object,success\nsvr,apple,1\nsvr,pear,0\n")
    assert gc(capsys, "results", "import", str(csv), "--campaign", "lab")[0] == 0
    code, out, err = gc(capsys, "report", "lab")
    assert code == 2 and out == ""
    assert f"{refs / 'lab.yaml'}:7: sections[0].findings[0].ours.polcy: unknown field (did you mean 'policy'?)" in err
    assert "Traceback" not in err
    code, _, err = gc(capsys, "table", "lab", "--reference", str(refs / "lab.yaml"))
    assert code == 2 and "lab.yaml:7: sections[0].findings[0].ours.polcy" in err


def test_a_campaign_run_under_another_name_keeps_its_papers_reference() -> None:
    from orchestrator.reporting import campaign_reference

    spec_yaml = (CAMPAIGNS / "seed004_touch_primitives_reduced.yaml").read_text()  # stored as given, before --as
    renamed = campaign_reference("my_rerun", spec_yaml)
    assert renamed is not None and "seed004_touch_primitives_reduced" in renamed.campaigns
    assert campaign_reference("my_rerun") is None  # nothing else says where it came from
    assert campaign_reference("my_rerun", "name: [not, a, name]") is None
    assert campaign_reference("quickstart", (CAMPAIGNS / "quickstart.yaml").read_text()) is None
