"""sac-portion-v1 and random-portion-v1: registration, SAC training through sb3.learn, trials in the tray scene."""

from __future__ import annotations

import numpy as np
import pytest

from workers.contract import TrialSpec
from workers.errors import WorkerError
from workers.policies import POLICIES
from workers.policies.sac_portion import PortionTask, random_portion, sac_portion
from workers.training.rl import LocalSession, RLJob
from workers.trial import run_trial

SCENE = {"bundles": 14, "tray_load_g": 100.0, "max_grasps": 2}
PARAMS = {"augmentation": True, "target_weight_g": 50.0, "scene": SCENE}


def test_registered_as_rl_and_untrained() -> None:
    assert POLICIES.metadata("sac-portion-v1")["training"] == "rl"
    assert POLICIES.metadata("random-portion-v1")["training"] is None
    assert hasattr(POLICIES.load("sac-portion-v1"), "train_rl")


def test_bad_params_are_named() -> None:
    with pytest.raises(WorkerError, match="unknown param") as e:
        PortionTask.from_params({"augmentaton": True})
    assert "augmentation" in e.value.hint
    with pytest.raises(WorkerError, match="scene setting"):
        PortionTask.from_params({"scene": {"strands": 3}})
    with pytest.raises(WorkerError, match="needs its trained model"):
        sac_portion(PARAMS, None)


@pytest.mark.slow
def test_sac_trains_checkpoints_and_acts() -> None:
    job = RLJob(key="t", policy_type="sac-portion-v1", objects=("spaghetti",), policy_params=PARAMS,
                hyper={"episodes": 2, "update_every": 2, "learning_starts": 1, "batch_size": 2,
                       "checkpoint_every": 2}, seed=3)
    session = LocalSession(job)
    artifact = sac_portion.train_rl(session)
    assert session.checkpoints and session.curve and session.curve[-1][1]["episodes"] >= 1
    policy = sac_portion(PARAMS, artifact)
    from workers.sim.portioning.env import PortioningEnv

    obs, _ = PortioningEnv("spaghetti", **SCENE).reset(seed=1)
    action = policy.act(obs)
    assert action.shape == (4,) and np.all(np.abs(action) <= 1.0)


def test_a_trial_weighs_one_grasp_from_the_seeded_tray() -> None:
    spec = TrialSpec(
        key="k", campaign="c", spec_hash="h", block="evaluation", policy="random",
        policy_type="random-portion-v1", object="spaghetti", index=0, seed=11,
        policy_params={"target_weight_g": 50.0, "scene": SCENE},
        success={"min_prehensile": 0.0, "target_weight_g": 50.0, "weight_tolerance_g": 5.0},
    )
    first, again = run_trial(spec), run_trial(spec)
    assert first.status == "done", first.traceback
    o = first.outcome
    w = o.extras["grasped_weight_g"]
    assert 0.0 <= w <= 200.0 and o.extras["abs_error_g"] == pytest.approx(abs(w - 50.0), abs=1e-3)
    assert o.success == (abs(w - 50.0) <= 5.0) and first.mcap
    assert again.outcome.extras["grasped_weight_g"] == pytest.approx(w)  # a seed is a scene
    assert random_portion({}, None).task.target_g == 50.0
