"""The SB3 runner under the RL contract: curves, checkpoints, exact resume, stop criteria."""

from __future__ import annotations

import io
import os
import tempfile
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO, SAC

from workers.training.rl import Checkpoint, LocalSession, RLJob
from workers.training.sb3 import learn, load_policy


def _job(**hyper: object) -> RLJob:
    return RLJob(key="k", policy_type="toy", objects=("none",), hyper=hyper, seed=3)


def _cartpole(rank: int) -> gym.Env:
    env = gym.make("CartPole-v1")
    env.reset(seed=100 + rank)
    return env


def _params(artifact: bytes) -> np.ndarray:
    model = load_policy(PPO, artifact)
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


def test_ppo_logs_a_curve_and_checkpoints_every_slice() -> None:
    session = LocalSession(_job(total_timesteps=512, checkpoint_every=128, n_steps=64, batch_size=32))
    artifact = learn(session, PPO, _cartpole, algo_kwargs={"n_steps": 64, "batch_size": 32})
    assert [c.step for c in session.checkpoints] == [128, 256, 384, 512]
    assert [s for s, _ in session.curve] == [128, 256, 384, 512]
    assert all("mean_return" in m for _, m in session.curve[1:])
    model = load_policy(PPO, artifact)
    action, _ = model.predict(np.zeros(4, dtype=np.float32), deterministic=True)
    assert int(action) in (0, 1)


def test_periodic_evaluation_joins_the_curve_and_leaves_the_run_unchanged() -> None:
    kwargs = {"n_steps": 64, "batch_size": 32}
    plain = LocalSession(_job(total_timesteps=256, checkpoint_every=64))
    a = learn(plain, PPO, _cartpole, algo_kwargs=kwargs)
    evaluated = LocalSession(_job(total_timesteps=256, checkpoint_every=64, eval_every=128, eval_episodes=2))
    b = learn(evaluated, PPO, _cartpole, algo_kwargs=kwargs)
    assert [s for s, m in evaluated.curve if "eval_return" in m] == [128, 256]
    assert all(m["eval_return"] >= 1.0 for s, m in evaluated.curve if "eval_return" in m)  # CartPole: >= 1 step
    np.testing.assert_array_equal(_params(a), _params(b))


def test_the_best_evaluation_is_kept_beside_the_last_and_its_score_survives_a_resume() -> None:
    hyper = {"total_timesteps": 512, "checkpoint_every": 64, "eval_every": 64, "eval_episodes": 2, "evaluate": "best"}
    kwargs = {"n_steps": 64, "batch_size": 32}
    straight = LocalSession(_job(**hyper))
    returned = learn(straight, PPO, _cartpole, algo_kwargs=kwargs)
    evals = [(s, m["eval_return"]) for s, m in straight.curve]
    best = straight.best()
    assert best is not None and best.score == max(r for _, r in evals)
    assert best.step == min(s for s, r in evals if r == best.score)
    assert straight.checkpoints[-1].step == 512  # the last is kept too
    np.testing.assert_array_equal(_params(returned), _params(best.blob))  # evaluate: best
    # This seed's run peaks before its end, and every later evaluation is lower: a resume
    # that forgot the best score would take the first one after it as the new best.
    assert best.step < 512 and max(r for s, r in evals if s > best.step) < best.score

    first = LocalSession(_job(**hyper))
    first.stop_after_checkpoints = best.step // 64  # killed right after the best's checkpoint
    learn(first, PPO, _cartpole, algo_kwargs=kwargs)
    resumed = LocalSession(_job(**hyper), resume=first.last_checkpoint, best=first.best())
    again = learn(resumed, PPO, _cartpole, algo_kwargs=kwargs)
    kept = resumed.best()
    assert kept is not None and (kept.step, kept.score) == (best.step, best.score)
    np.testing.assert_array_equal(_params(again), _params(best.blob))


def test_a_run_interrupted_at_a_checkpoint_resumes_to_the_same_weights() -> None:
    hyper = {"total_timesteps": 384, "checkpoint_every": 128}
    kwargs = {"n_steps": 64, "batch_size": 32}
    straight = learn(LocalSession(_job(**hyper)), PPO, _cartpole, algo_kwargs=kwargs)

    first = LocalSession(_job(**hyper))
    first.stop_after_checkpoints = 1  # the runner asks it to stop: as if killed after it
    learn(first, PPO, _cartpole, algo_kwargs=kwargs)
    assert [c.step for c in first.checkpoints] == [128]
    resumed = LocalSession(_job(**hyper), resume=first.last_checkpoint)
    again = learn(resumed, PPO, _cartpole, algo_kwargs=kwargs)
    assert [c.step for c in resumed.checkpoints] == [256, 384]
    np.testing.assert_allclose(_params(again), _params(straight), rtol=0, atol=1e-6)


def test_sac_checkpoint_carries_the_replay_buffer_and_stop_criteria_end_early() -> None:
    def pendulum(rank: int) -> gym.Env:
        return gym.make("Pendulum-v1")

    session = LocalSession(_job(total_timesteps=400, checkpoint_every=200, stop={"mean_return": -1e9}))
    learn(session, SAC, pendulum, algo_kwargs={"learning_starts": 50, "batch_size": 32})
    # the criterion is met at the first slice that has a finished episode (Pendulum: 200 steps)
    assert [c.step for c in session.checkpoints] == [200]
    with zipfile.ZipFile(io.BytesIO(session.checkpoints[0].blob)) as z:
        assert set(z.namelist()) == {"meta.json", "tensors.pt", "state.json", "replay.npz"}
        with np.load(io.BytesIO(z.read("replay.npz")), allow_pickle=False) as replay:
            assert int(replay["pos"]) == 200 and replay["observations"].shape[0] == 200


def test_sac_resumed_from_a_checkpoint_continues_exactly() -> None:
    def pendulum(rank: int) -> gym.Env:
        return gym.make("Pendulum-v1")

    hyper = {"total_timesteps": 120, "checkpoint_every": 60}
    kwargs = {"learning_starts": 30, "batch_size": 16, "policy_kwargs": {"net_arch": [16]}}
    straight = learn(LocalSession(_job(**hyper)), SAC, pendulum, algo_kwargs=kwargs)
    first = LocalSession(_job(**hyper))
    first.stop_after_checkpoints = 1
    learn(first, SAC, pendulum, algo_kwargs=kwargs)
    again = learn(LocalSession(_job(**hyper), resume=first.last_checkpoint), SAC, pendulum, algo_kwargs=kwargs)
    flat = [np.concatenate([p.detach().numpy().ravel() for p in load_policy(SAC, a).policy.parameters()])
            for a in (straight, again)]  # fmt: skip
    np.testing.assert_allclose(flat[1], flat[0], rtol=0, atol=1e-6)


class _Exploit:
    """Unpickling this touches ``MARKER``: proof that a loader ran code."""

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return (Path.touch, (str(MARKER),))


MARKER = Path(tempfile.gettempdir()) / f"graspcamp-exploit-{os.getpid()}"


def test_a_checkpoint_crafted_to_run_code_on_load_is_refused() -> None:
    import pickle

    from workers.training.sb3_state import UnsafeCheckpointError

    MARKER.unlink(missing_ok=True)
    session = LocalSession(_job(total_timesteps=128, checkpoint_every=128),
                           resume=Checkpoint(64, pickle.dumps(_Exploit())))  # fmt: skip
    with pytest.raises(UnsafeCheckpointError, match="not a graspcamp zip"):
        learn(session, PPO, _cartpole, algo_kwargs={"n_steps": 64, "batch_size": 32})
    # the right members, but a tensor file that is a plain pickle of an object
    good = LocalSession(_job(total_timesteps=64, checkpoint_every=64))
    learn(good, PPO, _cartpole, algo_kwargs={"n_steps": 64, "batch_size": 32})
    buf = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(good.checkpoints[0].blob)) as src, zipfile.ZipFile(buf, "w") as dst:
        for name in src.namelist():
            dst.writestr(name, pickle.dumps(_Exploit()) if name == "tensors.pt" else src.read(name))
    crafted = LocalSession(_job(total_timesteps=128, checkpoint_every=64), resume=Checkpoint(64, buf.getvalue()))
    with pytest.raises(UnsafeCheckpointError):
        learn(crafted, PPO, _cartpole, algo_kwargs={"n_steps": 64, "batch_size": 32})
    # and SB3's own zip (cloudpickle inside) is not a model graspcamp loads
    model = PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32, device="cpu")
    sb3_zip = io.BytesIO()
    model.save(sb3_zip)
    with pytest.raises(UnsafeCheckpointError):
        load_policy(PPO, sb3_zip.getvalue())
    assert not MARKER.exists()
