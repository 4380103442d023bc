"""Seed 003's reduced campaign end to end: expand, train both SAC models, run trials, report weights.

The budget is cut further (2 episodes, a 14-bundle tray, one trial per cell of two
blocks) so the test checks the machinery, not learning: the job trains through
sb3.learn, the trained artifact acts in the tray scene, the grasped weight comes
from the scale, and results.portioning tables it beside the paper.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from orchestrator.campaign.expand import expand
from orchestrator.campaign.spec import load_text
from results.portioning import beside_reference, paired_error_test, weight_table
from results.reference_file import load_reference
from workers.trial import run_training_job, run_trial

ROOT = Path(__file__).resolve().parents[2]
REDUCED = ROOT / "campaigns" / "seed003_spaghetti_reduced.yaml"
SCENE = {"bundles": 14, "tray_load_g": 100.0, "max_grasps": 2}


@pytest.mark.slow
def test_reduced_campaign_trains_evaluates_and_reports() -> None:
    doc = yaml.safe_load(REDUCED.read_text())
    for entry in doc["policies"].values():
        entry["params"]["scene"] = SCENE
        if "train" in entry:
            entry["train"]["params"] = {"episodes": 2, "update_every": 2, "learning_starts": 1,
                                        "batch_size": 2, "checkpoint_every": 2}
    for block in doc["blocks"]:
        block["trials"] = 1
    plan = expand(load_text(yaml.safe_dump(doc), str(REDUCED)))
    assert len(plan.jobs) == 2  # one RL job per SAC model, none for the random floor
    artifacts = {job.key: run_training_job(job, {}) for job in plan.jobs}
    specs = [t for t in plan.trials if t.block == "evaluation" and t.condition.get("trial_set") == 1]
    specs += [t for t in plan.trials if t.block == "generalization" and t.object == "soba"]
    records = []
    for spec in specs:
        result = run_trial(spec, artifacts.get(spec.training_key) if spec.training_key else None)
        assert result.status == "done", result.traceback
        records.append({"policy": spec.policy, "object": spec.object, "seed": spec.seed,
                        "condition": dict(spec.condition), **result.outcome.extras})
    # Common random numbers: the three policies met the same tray on trial set 1.
    assert len({r["seed"] for r in records if r["object"] == "spaghetti"}) == 1
    rows = weight_table([r for r in records if r["object"] == "spaghetti"], 50.0, 5.0)
    assert {r.policy for r in rows} == {"sac_augmented", "sac_baseline", "random"}
    reference = load_reference(ROOT / "campaigns" / "reference" / "seed003_spaghetti.yaml")
    side = beside_reference(rows, reference)
    assert side[0]["ours"] is not None and side[0]["ours"].policy == "sac_augmented"
    assert paired_error_test(records, "sac_augmented", "random", 50.0, object="spaghetti").pairs == 1
