"""The training env of an RL job on our grasping scene: ``make_grasp_env(job, rank)``.

What every trainer of ``graspcamp/ProduceGrasp-v0`` needs from an
:class:`~workers.training.rl.RLJob`: vector slot ``rank`` grasps training object
``job.objects[rank % len(job.objects)]`` (so ``n_envs`` >= the number of objects
pools them all), with the campaign's object overrides, training randomization and
sim settings; the reward is the spec's ``sim.reward`` or seed 002's ``reach_lift``.
At the end of each episode the info gains ``is_success`` (the trial scoring of
``workers.sim.scoring`` with the job's ``success`` criteria), which is what SB3's
Monitor and the runner's success rate read.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from workers.errors import WorkerError
from workers.training.rl import RLJob

TRAINING_SUCCESS = {"min_prehensile": 3.0}
"""Default success of a training episode: lifted and held until late in the move."""


class SuccessInfo(gym.Wrapper[Any, Any, Any, Any]):
    """Adds ``info["is_success"]`` (and ``prehensile_score``) when an episode ends."""

    def __init__(self, env: gym.Env[Any, Any], success: Mapping[str, float]) -> None:
        super().__init__(env)
        self.success = dict(success)

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            from workers.sim.scoring import score_trial

            base = self.env.unwrapped
            outcome = score_trial(base.monitor.record, base.object, self.success)  # type: ignore[attr-defined]
            info = {**info, "is_success": bool(outcome.success), "prehensile_score": outcome.prehensile_score}
        return obs, reward, terminated, truncated, info


def env_settings(job: RLJob) -> dict[str, Any]:
    """The ``ProduceGraspEnv`` keyword arguments of the job's sim settings."""
    from workers.sim.settings import RUNNER_SETTINGS, SIM_DEFAULTS

    # early_stop is the trial runner's (an episode ends by the env's own rules here)
    settings = {k: v for k, v in job.sim.items() if k in SIM_DEFAULTS and k not in RUNNER_SETTINGS}
    unknown = sorted(set(job.sim) - set(SIM_DEFAULTS))
    if unknown:
        raise WorkerError(f"rl job {job.key}: unknown sim setting(s) {unknown}", hint="known: " + ", ".join(SIM_DEFAULTS))
    if settings.get("reward") in (None, "none"):
        settings["reward"] = "reach_lift"  # a trial needs no reward; training does
    return settings


def make_grasp_env(job: RLJob, rank: int, *, render_mode: str | None = None) -> gym.Env[Any, Any]:
    """The env of vector slot ``rank`` (unseeded: the runner seeds every slot)."""
    from workers.sim.env import ProduceGraspEnv

    if not job.objects:
        raise WorkerError(f"rl job {job.key}: no training objects", hint="set train.objects in the spec")
    obj = job.objects[rank % len(job.objects)]
    overrides = dict(job.object_overrides.get(obj) or {}) or None
    env = ProduceGraspEnv(
        obj, overrides, dict(job.randomization) or None, render_mode=render_mode, **env_settings(job)
    )
    success = {**TRAINING_SUCCESS, **dict(job.hyper.get("success") or {})}
    return SuccessInfo(env, success)


__all__ = ["TRAINING_SUCCESS", "SuccessInfo", "env_settings", "make_grasp_env"]
