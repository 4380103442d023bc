"""Seed 002 end to end on Ray: TRPO jobs train, their trials run in the five-finger scene, a report.

A smaller version of ``campaigns/seed002_drl_hand_reduced.yaml`` (two of its policies,
two of its blocks, 200 training steps): what the slow tier can afford. The budget that
learns to lift is in the README ("Seed 002"); nothing here pretends to learn.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml

from orchestrator.reporting import write_campaign_reports
from orchestrator.run.prepare import prepare_campaign
from orchestrator.run.scheduler import run_campaign
from orchestrator.store.job_curves import curve
from orchestrator.store.sqlite import Store

CAMPAIGNS = Path(__file__).resolve().parents[2] / "campaigns"


def _tiny(tmp_path: Path) -> Path:
    spec: dict[str, Any] = yaml.safe_load((CAMPAIGNS / "seed002_drl_hand_reduced.yaml").read_text())
    spec["name"] = "seed002_tiny"
    keep = ("trpo_sphere", "trpo_noise_touch")
    spec["policies"] = {k: v for k, v in spec["policies"].items() if k in keep}
    for entry in spec["policies"].values():
        entry["train"]["params"] = {"batch_size": 100, "total_timesteps": 200, "norm_episodes": 1}
    spec["blocks"] = [
        {**b, "policies": [p for p in b["policies"] if p in keep], "trials": 1}
        for b in spec["blocks"] if b["name"] in ("generalization", "noise")
    ]
    spec["blocks"][0]["objects"] = ["sphere", "coin"]
    spec["analysis"] = {"comparisons": []}
    spec["sim"]["duration_s"] = 1.0  # 50-step episodes
    path = tmp_path / "seed002_tiny.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_the_reference_names_the_campaigns_blocks_and_policies() -> None:
    from results.reference_file import load_reference

    spec = yaml.safe_load((CAMPAIGNS / "seed002_drl_hand.yaml").read_text())
    ref = load_reference(CAMPAIGNS / "reference" / "seed002_drl_hand.yaml")
    blocks = {b["name"]: b for b in spec["blocks"]}
    assert spec["name"] in ref.campaigns
    for section, f in ref.findings():
        ours = f.ours
        for block in ours.blocks or ():
            assert block in blocks, (section.id, block)
        named = [p for p in (ours.policy, ours.a, ours.b) if p] + list(ours.policies or ())
        for name in named:
            assert name in spec["policies"], (section.id, f.id, name)
        if section.id == "table1":  # the row's batch size is each of its policies'
            size = int(f.id.removeprefix("b").removesuffix("k")) * 1000
            assert {spec["policies"][n]["train"]["params"]["batch_size"] for n in named} == {size}
        for obj in ours.objects or ():
            assert obj in blocks["generalization"]["objects"]


@pytest.mark.slow
@pytest.mark.usefixtures("ray_local")
def test_tiny_seed002_campaign_trains_runs_and_reports(graspcamp_home: Path, tmp_path: Path) -> None:
    path = _tiny(tmp_path)
    with Store() as store:
        prepare_campaign(store, path)
        assert run_campaign(store, "seed002_tiny").state == "done"
        jobs = store.jobs("seed002_tiny")
        assert sorted((j["kind"], j["policy_type"], j["state"]) for j in jobs) == [("rl", "trpo-hand-v1", "done")] * 2
        for job in jobs:
            assert [p["step"] for p in curve(store, job["key"])] == [100, 200]
        rows = store.trial_rows("seed002_tiny")
        assert len(rows) == 2 * 1 + 3 * 1 and {r["state"] for r in rows} == {"done"}
        noise = sorted(json.loads(r["extras"])["sensor_noise"] for r in rows if r["block"] == "noise")
        assert noise == [0.0, 1.0, 2.0]  # the condition reached the env
        assert all(r["duration_s"] == pytest.approx(1.0) for r in rows)
        assert all("episode_return" in json.loads(r["extras"]) for r in rows)
        written = write_campaign_reports(store, "seed002_tiny", graspcamp_home / "report")
    assert written and all(p.exists() for p in written.values())
