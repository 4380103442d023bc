"""Seed 002's five-fingered anthropomorphic hand: MJCF builder, scene and grasp env.

Importing this package is cheap (no MuJoCo): it registers the gymnasium id
``graspcamp/HandGrasp-v0`` through a lazy entry-point string.
"""

from __future__ import annotations

ENV_ID = "graspcamp/HandGrasp-v0"


def register_envs() -> None:
    """Register the gymnasium ids of this package (idempotent)."""
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:  # a lab machine may run station trials without gymnasium
        return
    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point="workers.sim.five_finger.env:HandGraspEnv",
                 max_episode_steps=None)


register_envs()
