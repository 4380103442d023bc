"""Seed 003's portioning policies: ``sac-portion-v1`` (SAC) and ``random-portion-v1``.

``sac-portion-v1`` is stable-baselines3's SAC with a multi-input policy over the
portioning env's observation (depth-and-mask image, w_grasp, w_tray; see
:mod:`workers.sim.portioning.env`) and its four actions (grasp pixel, insertion
depth, gripper width), trained through :func:`workers.training.sb3.learn`.

Policy params (the campaign's ``params``):
    augmentation (bool, False): the paper's image and weight augmentation in training.
    target_weight_g (50): mu of the reward. sigma_g (5): its allowable error.
    tolerance_g (5): |w - mu| that ends an episode. reward_scale (1): c of Eq. 7.
    scene (mapping): PortioningEnv's ``bundles``, ``tray_load_g``, ``max_grasps``,
        ``replenish_every``, ``physics`` (defaults in ``SCENE_DEFAULTS``).

Training params (the campaign's ``train.params``):
    episodes (5000): the paper's budget; training stops at the first checkpoint after
        that many finished episodes (or ``total_timesteps`` grasps, if set).
    update_every (99): Algorithm 1's "if t % 99 == 0": SAC trains every this many
        grasps, with as many gradient steps as grasps since the last update.
    checkpoint_every (grasps), and SAC's own keys (learning_rate, batch_size,
        buffer_size, gamma, tau, learning_starts, ent_coef...).

A trial is ``sim.grasps_per_trial`` grasps in a row (default 1; the paper's
evaluation: 100) from a tray built from the trial's seed (the tray of a seed is the
same for every policy, so two policies pair by seed and grasp index); the outcome's
extras carry every grasp's weight (workers.sim.portioning.trial).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.errors import WorkerError
from workers.training.rl import BestModel, Checkpoint, RLJob, TrainingSession

if TYPE_CHECKING:
    from workers.policies.context import PolicyContext

PARAM_KEYS = frozenset({"augmentation", "target_weight_g", "sigma_g", "tolerance_g", "reward_scale", "scene"})
SCENE_KEYS = frozenset({"bundles", "tray_load_g", "max_grasps", "replenish_every", "physics"})
LOOP_KEYS = frozenset({"episodes", "update_every"})
SAC_DEFAULTS: Mapping[str, Any] = {
    # A grasp's outcome barely depends on the ones before it (the tray is refilled
    # and stirred by every drop), so a short horizon; the rest are SB3's defaults
    # sized for a few thousand grasps.
    "gamma": 0.5, "learning_rate": 3e-4, "batch_size": 64, "buffer_size": 30_000,
    "learning_starts": 100, "tau": 0.01,
}


@dataclass(frozen=True, slots=True)
class PortionTask:
    """The env settings a policy's params describe (shared by training and trials)."""

    target_g: float = 50.0
    sigma_g: float = 5.0
    tolerance_g: float = 5.0
    reward_scale: float = 1.0
    augmentation: bool = False
    scene: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> PortionTask:
        unknown = sorted(set(params) - PARAM_KEYS)
        if unknown:
            raise WorkerError(
                f"portioning policy: unknown param(s) {unknown}", hint="known: " + ", ".join(sorted(PARAM_KEYS))
            )
        scene = dict(params.get("scene") or {})
        bad = sorted(set(scene) - SCENE_KEYS)
        if bad:
            raise WorkerError(
                f"portioning policy: unknown scene setting(s) {bad}", hint="known: " + ", ".join(sorted(SCENE_KEYS))
            )
        return cls(
            target_g=float(params.get("target_weight_g", 50.0)),
            sigma_g=float(params.get("sigma_g", 5.0)),
            tolerance_g=float(params.get("tolerance_g", 5.0)),
            reward_scale=float(params.get("reward_scale", 1.0)),
            augmentation=bool(params.get("augmentation", False)),
            scene=scene,
        )

    def env_kwargs(self, *, training: bool) -> dict[str, Any]:
        """PortioningEnv keyword arguments; augmentation only while training."""
        return {
            "target_g": self.target_g, "sigma_g": self.sigma_g, "tolerance_g": self.tolerance_g,
            "reward_scale": self.reward_scale, "augmentation": self.augmentation and training, **self.scene,
        }


class SACPortionPolicy:
    """The trained SAC actor, acting deterministically on portioning observations."""


    def __init__(self, task: PortionTask, model: Any) -> None:
        self.task = task
        self.model = model

    def reset(self, context: PolicyContext) -> None:
        return None

    def act(self, observation: Mapping[str, Any]) -> np.ndarray:
        action, _ = self.model.predict(dict(observation), deterministic=True)
        return np.asarray(action, dtype=np.float64)


class RandomPortionPolicy:
    """Uniform random actions, drawn from the trial's seed: the floor a learner must beat."""


    def __init__(self, task: PortionTask) -> None:
        self.task = task
        self._rng = np.random.default_rng(0)

    def reset(self, context: PolicyContext) -> None:
        self._rng = np.random.default_rng(context.seed ^ 0x5EED)

    def act(self, observation: Mapping[str, Any]) -> np.ndarray:
        return self._rng.uniform(-1.0, 1.0, 4)


class SACPortionFactory:
    """``factory(params, artifact) -> SACPortionPolicy`` and ``train_rl(session) -> bytes``."""

    def __call__(self, params: Mapping[str, Any], artifact: bytes | None) -> SACPortionPolicy:
        from stable_baselines3 import SAC

        from workers.training.sb3 import load_policy

        task = PortionTask.from_params(params)
        if artifact is None:
            raise WorkerError(
                "policy sac-portion-v1 needs its trained model",
                hint="give the policy entry a train: section (it is trained by RL before its trials)",
            )
        return SACPortionPolicy(task, load_policy(SAC, artifact))

    def train_rl(self, session: TrainingSession) -> bytes:
        """Train SAC on the job's (single) noodle; returns the model zip."""
        from stable_baselines3 import SAC

        from workers.policies.sac_portion_net import DepthWeightsExtractor
        from workers.sim.portioning.env import PortioningEnv
        from workers.training.sb3 import algorithm_kwargs, learn

        job = session.job
        task = PortionTask.from_params(job.policy_params)
        noodle = job.objects[0] if job.objects else "spaghetti"
        hyper = dict(job.hyper)
        episodes = int(hyper.pop("episodes", 5000))
        update_every = int(hyper.pop("update_every", 99))
        max_grasps = int(task.scene.get("max_grasps", 5))
        hyper.setdefault("total_timesteps", episodes * max_grasps)
        hyper.setdefault("checkpoint_every", max(update_every, 500))
        sac_kwargs = {**SAC_DEFAULTS, **algorithm_kwargs(hyper)}
        sac_kwargs.update(train_freq=(update_every, "step"), gradient_steps=-1)
        sac_kwargs["policy_kwargs"] = {
            "features_extractor_class": DepthWeightsExtractor,
            "net_arch": [128, 128],
            "share_features_extractor": False,
            **dict(sac_kwargs.get("policy_kwargs") or {}),
        }
        envs: list[PortioningEnv] = []

        def make_env(rank: int) -> PortioningEnv:
            env = PortioningEnv(noodle, recover_physics=True, **task.env_kwargs(training=True))
            envs.append(env)
            return env

        # Campaign job seeds are 63-bit; SB3 seeds numpy's legacy generator (< 2**32).
        budget = _EpisodeBudget(session, replace(job, hyper=hyper, seed=job.seed % 2**31), episodes, envs)
        return learn(budget, SAC, make_env, policy="MultiInputPolicy", algo_kwargs=sac_kwargs)


class _EpisodeBudget:
    """The job's session, asking to stop once the envs have finished ``episodes`` episodes.

    ``learn`` checks ``stop_requested`` after every checkpoint slice, so training
    ends at the first checkpoint past the budget (at most ``checkpoint_every``
    grasps over it); the curve's ``episodes`` field says exactly how many ran.
    """

    def __init__(self, session: TrainingSession, job: RLJob, episodes: int, envs: list[Any]) -> None:
        self._session = session
        self._job = job
        self._episodes = episodes
        self._envs = envs

    @property
    def job(self) -> RLJob:
        return self._job

    @property
    def resume(self) -> Checkpoint | None:
        return self._session.resume

    def checkpoint(self, step: int, blob: bytes) -> None:
        self._session.checkpoint(step, blob)

    def log(self, step: int, metrics: Mapping[str, float]) -> None:
        self._session.log(step, metrics)

    def keep_best(self, step: int, score: float, blob: bytes) -> None:
        self._session.keep_best(step, score, blob)

    def best(self) -> BestModel | None:
        return self._session.best()

    def stop_requested(self) -> bool:
        # env.episodes counts resets: the one in progress is not finished yet.
        finished = sum(max(e.episodes - 1, 0) for e in self._envs)
        return self._session.stop_requested() or finished >= self._episodes


def random_portion(params: Mapping[str, Any], artifact: bytes | None) -> RandomPortionPolicy:
    """Factory of ``random-portion-v1`` (untrained)."""
    return RandomPortionPolicy(PortionTask.from_params(params))


sac_portion = SACPortionFactory()

__all__ = ["PortionTask", "RandomPortionPolicy", "SACPortionFactory", "SACPortionPolicy", "random_portion", "sac_portion"]
