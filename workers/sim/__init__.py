"""MuJoCo produce-grasping simulation: catalog, scene builder, env, plan, runner.

Importing this package is cheap: it registers the gymnasium id
``graspcamp/ProduceGrasp-v0`` through a lazy entry-point string and imports
neither MuJoCo nor the env module (``gymnasium.make`` imports them).
"""

from __future__ import annotations

import os
import sys

ENV_ID = "graspcamp/ProduceGrasp-v0"

if sys.platform.startswith("linux") and not os.environ.get("MUJOCO_GL") and not os.environ.get("DISPLAY"):
    # Headless: MuJoCo's default (GLFW) cannot render; EGL can (GPU or Mesa). MuJoCo reads
    # this once, at import, and still imports without any GL: only a frame would fail.
    os.environ["MUJOCO_GL"] = "egl"


def register_envs() -> None:
    """Register the gymnasium ids of this package (idempotent)."""
    try:
        from gymnasium.envs.registration import register, registry
    except ImportError:  # a lab machine may run station trials without gymnasium
        return
    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point="workers.sim.env:ProduceGraspEnv")


register_envs()
