"""The best evaluated model beside the last checkpoint, in the artifact store, across kill -9."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

from orchestrator.store.artifacts import ArtifactStore

HYPER = {"total_timesteps": 384, "checkpoint_every": 64, "eval_every": 64, "eval_episodes": 2, "evaluate": "best"}
KWARGS = {"n_steps": 64, "batch_size": 32}

# A PPO job on CartPole through a DurableSession; it SIGKILLs itself right after the
# checkpoint of step KILL_AT (the trainer's process dies as a worker killed by the OS).
TRAINER = textwrap.dedent("""\
    import json, os, signal, sys
    import gymnasium as gym
    from stable_baselines3 import PPO
    from orchestrator.store.artifacts import ArtifactStore
    from orchestrator.run.training_session import DurableSession
    from workers.training.rl import RLJob
    from workers.training.sb3 import learn

    root, kill_at, hyper, kwargs = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3]), json.loads(sys.argv[4])

    def cartpole(rank):
        env = gym.make("CartPole-v1")
        env.reset(seed=100 + rank)
        return env

    class Killed(DurableSession):
        def checkpoint(self, step, blob):
            super().checkpoint(step, blob)
            if step == kill_at:
                os.kill(os.getpid(), signal.SIGKILL)

    job = RLJob(key="k", policy_type="toy", objects=("none",), hyper=hyper, seed=3)
    learn(Killed(job, ArtifactStore(root)), PPO, cartpole, algo_kwargs=kwargs)
""")


def _cartpole(rank: int) -> object:
    import gymnasium as gym

    env = gym.make("CartPole-v1")
    env.reset(seed=100 + rank)
    return env


def _params(artifact: bytes) -> np.ndarray:
    from stable_baselines3 import PPO

    from workers.training.sb3 import load_policy

    model = load_policy(PPO, artifact)
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


def test_best_and_last_are_both_kept_and_the_best_survives_kill_9(tmp_path: Path) -> None:
    from stable_baselines3 import PPO

    from orchestrator.run.training_session import DurableSession
    from workers.training.rl import LocalSession, RLJob
    from workers.training.sb3 import learn

    job = RLJob(key="k", policy_type="toy", objects=("none",), hyper=HYPER, seed=3)
    straight = LocalSession(job)
    learn(straight, PPO, _cartpole, algo_kwargs=KWARGS)
    best = straight.best()
    evals = {s: m["eval_return"] for s, m in straight.curve}
    assert best is not None and 64 < best.step < 320
    # killed one slice after the best, whose later evaluations are all lower: a resumed
    # run that forgot the best score would take the next one as the best
    kill_at = best.step + 64
    assert max(r for s, r in evals.items() if s > best.step) < best.score

    root = tmp_path / "artifacts"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = subprocess.run([sys.executable, "-c", TRAINER, str(root), str(kill_at), json.dumps(HYPER), json.dumps(KWARGS)],
                          env=env, capture_output=True, timeout=300)  # fmt: skip
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()[-2000:]
    store = ArtifactStore(root)
    assert store.checkpoint_steps("k")[-1] == kill_at
    kept = store.best_model("k")
    assert kept is not None and kept[:2] == (best.step, best.score)

    resumed = DurableSession(job, store)
    assert resumed.resume is not None and resumed.resume.step == kill_at
    returned = learn(resumed, PPO, _cartpole, algo_kwargs=KWARGS)
    kept = store.best_model("k")
    assert kept is not None and kept[:2] == (best.step, best.score)  # still the best
    assert store.checkpoint_steps("k") == [320, 384]  # the last kept beside it
    assert len(list((root / "checkpoints" / "k").glob("best-*.model"))) == 1
    np.testing.assert_array_equal(_params(returned), _params(best.blob))  # evaluate: best
    np.testing.assert_array_equal(_params(kept[2]), _params(best.blob))


def test_a_new_best_replaces_the_old_and_a_damaged_best_is_skipped(tmp_path: Path) -> None:
    store = ArtifactStore(tmp_path)
    assert store.best_model("j") is None
    store.put_best("j", 100, 1.5, b"first")
    store.put_checkpoint("j", 100, b"state")
    store.put_best("j", 200, 2.5, b"second")
    assert store.best_model("j") == (200, 2.5, b"second")
    assert store.checkpoint_steps("j") == [100]  # a best is not a checkpoint, nor pruned as one
    [model] = (tmp_path / "checkpoints" / "j").glob("best-*.model")
    model.write_bytes(b"bitrot")
    assert store.best_model("j") is None
