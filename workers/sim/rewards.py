"""Rewards of ``graspcamp/ProduceGrasp-v0`` (trials are scored, RL is rewarded).

A reward is a callable ``(env) -> float`` evaluated after every env step; the env
takes one of these names or any such callable.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol


class RewardedEnv(Protocol):
    """What a reward reads of the env (``ProduceGraspEnv`` is one)."""

    object_pos: Any  # (3,) the object's world position now
    object_rest_z: float

    @property
    def reward_epsilon_m(self) -> float: ...

    def palm_object_distance(self) -> float: ...


RewardFn = Callable[[RewardedEnv], float]


def reward_reach_lift(env: RewardedEnv) -> float:
    """Seed 002's shaped reward: ``-0.1 D_op`` while reaching, ``D_ot`` once near.

    ``D_op`` is the palm-object distance, ``D_ot`` the object's height above its
    resting height; ``epsilon`` is about twice the object's radius (seed 002:
    0.15 for its sphere) plus the palm's clearance.
    """
    d_op = env.palm_object_distance()
    if d_op >= env.reward_epsilon_m:
        return -0.1 * d_op
    return max(0.0, float(env.object_pos[2]) - env.object_rest_z)


def reward_lift(env: RewardedEnv) -> float:
    """Sparse: the object's height above its resting height."""
    return max(0.0, float(env.object_pos[2]) - env.object_rest_z)


def reward_none(env: RewardedEnv) -> float:
    return 0.0


REWARDS: dict[str, RewardFn] = {"reach_lift": reward_reach_lift, "lift": reward_lift, "none": reward_none}
