"""Seed 003's portioning scene: a tray of noodle strands on a scale, a two-finger gripper.

- :mod:`~workers.sim.portioning.noodles`: catalog strands -> the lumped bundles the tray holds.
- :mod:`~workers.sim.portioning.scene`: the MuJoCo model, the scale, the ray-cast depth
  view, the grasp and drop motions.
- :mod:`~workers.sim.portioning.env`: ``graspcamp/Portioning-v0``, one grasp per step.
- :mod:`~workers.sim.portioning.trial`: the sim backend's runner for portioning trials.

Importing this package is cheap (no MuJoCo): it registers the gymnasium id lazily.
"""

from __future__ import annotations

ENV_ID = "graspcamp/Portioning-v0"


def register_envs() -> None:
    """Register ``graspcamp/Portioning-v0`` with gymnasium (idempotent)."""
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:
        return
    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point="workers.sim.portioning.env:PortioningEnv")


register_envs()
