"""``ppo-grasp-v1``: PPO (stable-baselines3) on ``graspcamp/ProduceGrasp-v0``.

The smallest complete policy family trained by reinforcement learning, and the
reference for the others: registered with ``training="rl"``, its factory
:class:`PPOGrasp` is ``PPOGrasp(params, artifact)`` for trials (the trained
network acting deterministically on the env's Dict observation) and has
``PPOGrasp.train_rl(session)`` for its training job, which runs
:func:`workers.training.sb3.learn` on :func:`workers.training.grasp_env.make_grasp_env`.

Policy params: ``hidden`` (layer widths of the policy and value nets, default
[32, 32]), ``deterministic`` (default true). Training hyper-parameters (the
spec's ``train.params``): ``total_timesteps``, ``n_envs``, ``checkpoint_every``,
``stop``, ``success``, and any PPO argument (``n_steps``, ``batch_size``,
``learning_rate``...).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.errors import WorkerError
from workers.training.rl import TrainingSession

if TYPE_CHECKING:
    from workers.policies.context import PolicyContext


class PPOGrasp:
    """A trained PPO grasping policy (see the module docstring)."""

    metadata: Mapping[str, Any] = {"training": "rl"}

    def __init__(self, params: Mapping[str, Any], artifact: bytes | None) -> None:
        from stable_baselines3 import PPO

        from workers.training.sb3 import load_policy

        if artifact is None:
            raise WorkerError("ppo-grasp-v1 needs its trained model", hint="train it: its rl job makes it")
        self.model = load_policy(PPO, artifact)
        self.deterministic = bool(params.get("deterministic", True))

    def reset(self, context: PolicyContext) -> None:
        return None

    def act(self, observation: Mapping[str, Any]) -> np.ndarray:
        action, _ = self.model.predict(dict(observation), deterministic=self.deterministic)
        return np.asarray(action, dtype=np.float64)

    @staticmethod
    def train_rl(session: TrainingSession) -> bytes:
        """Train from scratch or from ``session.resume``; returns the model zip."""
        from stable_baselines3 import PPO

        from workers.training.grasp_env import make_grasp_env
        from workers.training.sb3 import algorithm_kwargs, learn

        job = session.job
        hidden = [int(h) for h in job.policy_params.get("hidden", [32, 32])]
        kwargs = {"policy_kwargs": {"net_arch": hidden}, **algorithm_kwargs(job.hyper)}
        return learn(
            session, PPO, lambda rank: make_grasp_env(job, rank), policy="MultiInputPolicy",
            algo_kwargs=kwargs,
        )  # fmt: skip


__all__ = ["PPOGrasp"]
