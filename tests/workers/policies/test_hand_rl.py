"""trpo-hand-v1 / ppo-hand-v1: training through the RL contract, trials in the five-finger scene."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest

from workers.contract import TrialSpec
from workers.errors import WorkerError
from workers.policies import POLICIES
from workers.sim.five_finger.env import HandGraspEnv
from workers.training.rl import LocalSession, RLJob
from workers.trial import run_trial

SIM = {"duration_s": 1.0, "timestep_s": 0.004, "control_hz": 50.0}  # 50-step episodes


def _job(policy_type: str = "trpo-hand-v1", touch: bool = False, **hyper: object) -> RLJob:
    return RLJob(
        key="k", policy_type=policy_type, objects=("sphere",),
        policy_params={"hidden": [32, 32], "init_std": 3.0, "touch": touch},
        hyper={"batch_size": 200, "total_timesteps": 400, "norm_episodes": 2, **hyper},
        randomization={"sensor_noise": 0.5}, sim=SIM, seed=4,
    )


def _spec(artifact_touch: bool, **kw: object) -> TrialSpec:
    base: dict[str, object] = {
        "key": "t", "campaign": "c", "spec_hash": "h", "block": "b", "policy": "p",
        "policy_type": "trpo-hand-v1", "object": "cuboid", "index": 0, "seed": 11,
        "policy_params": {"touch": artifact_touch}, "sim": SIM, "success": {"min_prehensile": 3.0},
        "logging": {"enabled": True}, "condition": {"density_scale": 2.0},
    }
    base.update(kw)
    return TrialSpec(**base)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def trained() -> tuple[LocalSession, bytes]:
    session = LocalSession(_job(touch=True))
    artifact = POLICIES.load("trpo-hand-v1").train_rl(session)
    return session, artifact


def test_registered_as_rl_policies_of_the_five_finger_scene() -> None:
    for pid in ("trpo-hand-v1", "ppo-hand-v1"):
        meta = POLICIES.metadata(pid)
        assert meta["training"] == "rl" and meta["scene"] == "five_finger"
        assert hasattr(POLICIES.load(pid), "train_rl")


def test_training_logs_one_point_per_update_and_normalises_observations(trained: tuple[LocalSession, bytes]) -> None:
    session, artifact = trained
    assert [step for step, _ in session.curve] == [200, 400]
    assert all("mean_return" in point for _, point in session.curve)
    policy = POLICIES.load("trpo-hand-v1")({"touch": True}, artifact)
    model = policy.model
    assert model.policy.action_net.in_features == 32  # hidden (32, 32)
    assert float(model.policy.log_std.detach().exp().mean()) == pytest.approx(3.0, rel=0.2)  # init_std 3, 2 updates
    assert policy.obs_mean.shape == (72,) and np.abs(policy.obs_mean).sum() > 0  # random-episode stats
    assert np.all(policy.obs_std > 0)
    assert sorted(zipfile.ZipFile(io.BytesIO(artifact)).namelist()) == ["model.zip", "obs_norm.npz"]


def test_trained_policy_samples_reproducibly_and_expected_is_the_clipped_mean(
    trained: tuple[LocalSession, bytes],
) -> None:
    factory = POLICIES.load("trpo-hand-v1")
    obs, _ = HandGraspEnv(touch=True).reset(seed=0)
    sampler = factory({"touch": True}, trained[1])  # act: sample, the default
    assert sampler.act_mode == "sample"
    sampler.seed(3)
    a, b = sampler.act(obs), sampler.act(obs)
    assert a.shape == (16,) and not np.array_equal(a, b)  # drawn, as in training
    sampler.seed(3)
    np.testing.assert_array_equal(sampler.act(obs), a)  # a trial's seed gives the same draws
    mu, sd = sampler.gaussian(obs)
    assert np.all(sd > 1.5)  # the paper's wide initial Gaussian: most samples are clipped
    expected = factory({"touch": True, "act": "expected"}, trained[1])
    e = expected.act(obs)
    np.testing.assert_array_equal(e, expected.act(obs))
    draws = np.clip(mu + sd * np.random.default_rng(0).standard_normal((20000, 16)), -1.0, 1.0)
    np.testing.assert_allclose(e, draws.mean(0), atol=0.02)  # E[clip(a)], not clip(E[a])
    mean = factory({"touch": True, "act": "mean"}, trained[1]).act(obs)
    np.testing.assert_allclose(mean, np.clip(mu, -1.0, 1.0), atol=1e-6)
    with pytest.raises(WorkerError, match=r"params\.act"):
        factory({"act": "greedy"}, trained[1])


def test_clipped_gaussian_mean_limits() -> None:
    from workers.policies.hand_rl import clipped_gaussian_mean

    out = clipped_gaussian_mean(np.array([0.0, 0.5, 5.0, -5.0]), np.array([3.0, 1e-6, 0.1, 0.1]))
    np.testing.assert_allclose(out, [0.0, 0.5, 1.0, -1.0], atol=1e-9)


def test_a_trial_runs_in_the_hand_scene_and_is_scored(trained: tuple[LocalSession, bytes]) -> None:
    result = run_trial(_spec(True), trained[1])
    assert result.status == "done", result.traceback
    out = result.outcome
    assert out is not None and out.success is False  # 400 training steps lift nothing
    assert out.extras["density_scale"] == 2.0 and out.extras["episode_return"] < 0
    assert out.duration_s == pytest.approx(1.0)
    assert result.mcap and result.mcap[:8] == b"\x89MCAP0\r\n"
    again = run_trial(_spec(True), trained[1])
    assert again.outcome is not None and again.outcome.extras == out.extras  # same seed, same trial


def test_touch_mismatch_and_missing_artifact_are_errors_not_failed_grasps(
    trained: tuple[LocalSession, bytes],
) -> None:
    mismatch = run_trial(_spec(False), trained[1])
    assert mismatch.status == "errored" and "params.touch" in (mismatch.traceback or "")
    untrained = run_trial(_spec(False), None)
    assert untrained.status == "errored" and "needs its trained model" in (untrained.error or "")


def test_resume_from_a_checkpoint_continues_the_same_run() -> None:
    straight = POLICIES.load("ppo-hand-v1").train_rl(LocalSession(_job("ppo-hand-v1", minibatch_size=100)))
    first = LocalSession(_job("ppo-hand-v1", minibatch_size=100))
    first.stop_after_checkpoints = 1
    POLICIES.load("ppo-hand-v1").train_rl(first)
    resumed = LocalSession(_job("ppo-hand-v1", minibatch_size=100), resume=first.last_checkpoint)
    final = POLICIES.load("ppo-hand-v1").train_rl(resumed)
    obs, _ = HandGraspEnv().reset(seed=1)
    a = POLICIES.load("ppo-hand-v1")({}, straight).act(obs)
    b = POLICIES.load("ppo-hand-v1")({}, final).act(obs)
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)


def test_trpo_damps_the_fisher_by_1e3_unless_told(trained: tuple[LocalSession, bytes]) -> None:
    """sb3-contrib's 0.1 shrank every update to a fifth of its KL target on this hand."""

    def damping(session: LocalSession) -> float:
        checkpoint = session.last_checkpoint
        assert checkpoint is not None
        state = json.loads(zipfile.ZipFile(io.BytesIO(checkpoint.blob)).read("state.json"))
        return float(state["scalars"]["cg_damping"])

    assert damping(trained[0]) == pytest.approx(1e-3)
    told = LocalSession(_job(total_timesteps=200, cg_damping=0.05))
    POLICIES.load("trpo-hand-v1").train_rl(told)
    assert damping(told) == pytest.approx(0.05)
