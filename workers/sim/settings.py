"""The sim settings of a produce-grasping trial and their one set of defaults.

A trial's ``spec.sim`` (a campaign's ``sim:`` section) may set any key of
``SIM_DEFAULTS``; what it leaves out takes the value here. The campaign spec's
model (``orchestrator.campaign.spec.Sim``) reads its defaults from this module,
so a campaign, a hand-built ``TrialSpec``, the env and a station run the same
length of trial unless told otherwise. Importing it costs nothing (no MuJoCo).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

DEFAULT_DURATION_S = 8.0
"""A trial's length (s): the nominal move fills it (``workers.sim.plan.DEFAULT_TIMING``)."""
DEFAULT_TIMESTEP_S = 0.002
DEFAULT_CONTROL_HZ = 50.0
DEFAULT_MAX_LIN_SPEED = 0.3  # m/s of the wrist at action +-1
DEFAULT_MAX_ANG_SPEED = 2.0  # rad/s of the wrist at action +-1

SIM_DEFAULTS: Mapping[str, Any] = {
    "duration_s": DEFAULT_DURATION_S, "timestep_s": DEFAULT_TIMESTEP_S, "control_hz": DEFAULT_CONTROL_HZ,
    "max_lin_speed": DEFAULT_MAX_LIN_SPEED, "max_ang_speed": DEFAULT_MAX_ANG_SPEED,
    # A trial is scored, not rewarded: "none" spares the reward's per-step cost.
    "reward": "none", "reward_epsilon_m": None, "plan": None,
    "early_stop": True,
}
# Settings of the runner, not of the env (not passed to ProduceGraspEnv, not in its cache key).
RUNNER_SETTINGS = frozenset({"early_stop"})
