"""Every result says what made it: report JSON, trial MCAP metadata and artifact sidecars."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from orchestrator.reporting import build_campaign_report
from orchestrator.run.scheduler import run_campaign
from orchestrator.store.artifacts import ArtifactStore
from orchestrator.store.sqlite import Store
from results.report import render_json
from results.report_render import render_markdown
from tests.orchestrator.test_scheduler import create, specs
from workers.mcap_log import read_summary
from workers.provenance import ENGINE_PACKAGES, check_calibrated_mujoco, engine_versions

SOFTWARE = {"graspcamp", "python", "commit", "dirty", "ray", *ENGINE_PACKAGES}


@pytest.fixture
def store(graspcamp_home: Path) -> Iterator[Store]:
    with Store() as s:
        yield s


@pytest.mark.usefixtures("ray_local")
def test_report_and_every_mcap_carry_the_provenance(store: Store) -> None:
    trials = specs("prov", 4, backend="test-logged", params={"sleep_s": 0.0}, training_key=None)
    create(store, "prov", trials)
    run_campaign(store, "prov")
    report = build_campaign_report(store, "prov")
    data = json.loads(render_json(report))["provenance"]
    assert set(data) >= SOFTWARE
    assert data["spec_hash"] == "h" and data["mujoco"].startswith("4.0")
    assert data["nodes"] and all(":" not in n for n in data["nodes"])  # hosts, not host:pid
    # The appendix block a reviewer pastes.
    md = render_markdown(report)
    assert "## Provenance" in md and f"mujoco {data['mujoco']}" in md
    for row in store.trial_rows("prov"):
        prov = read_summary(store.trial(row["key"])["mcap_path"])["provenance"]
        assert set(prov) >= SOFTWARE and prov["mujoco"] == data["mujoco"]


def test_artifact_sidecars_record_the_software_that_made_them(tmp_path: Path) -> None:
    info = ArtifactStore(tmp_path).put("k1", b"data", kind="fit", policy_type="svr-v1")
    sidecar = json.loads((tmp_path / "k1.json").read_text())
    assert sidecar["provenance"] == info.provenance and set(info.provenance) >= SOFTWARE


def test_engine_versions_follow_the_installed_packages(monkeypatch: pytest.MonkeyPatch) -> None:
    real = engine_versions()
    monkeypatch.setenv("GRASPCAMP_FAKE_VERSIONS", json.dumps({"mujoco": "4.1.0"}))
    assert engine_versions() == {**real, "mujoco": "4.1.0"}
    why = check_calibrated_mujoco()
    assert why is not None and "4.1.0" in why and "4.0" in why


def test_training_keys_change_with_the_engine(monkeypatch: pytest.MonkeyPatch) -> None:
    from orchestrator.campaign.expand import expand
    from orchestrator.campaign.spec import load
    from tests.conftest import CAMPAIGNS

    spec = load(CAMPAIGNS / "quickstart.yaml")
    before = {j.key for j in expand(spec).jobs}
    monkeypatch.setenv("GRASPCAMP_FAKE_VERSIONS", json.dumps({"mujoco": "4.1.0"}))
    after = {j.key for j in expand(spec).jobs}
    assert before and before.isdisjoint(after)
