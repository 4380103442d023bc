"""The sim backend for portioning trials: one grasp from a fresh tray per trial.

``run_portioning_trial(spec, policy)`` builds (or reuses) the env of the spec's
noodle and the policy's task, fills the tray with a pile drawn from the trial's
seed (the same pile for every policy given that seed: scenes pair by seed), lets
the policy choose one grasp from the first observation, executes and weighs it.

Outcome: ``success`` is |w_grasp - target| <= tolerance (the campaign's
``success.target_weight_g`` and ``weight_tolerance_g``, else the policy's); the
prehensile score is 4 when something was lifted (>= 1 g) and 0 otherwise; the
quality score is 4 (strand damage is not modelled). Extras: ``grasped_weight_g``
(the scale's w_grasp, clipped to [0, 200] g), ``weight_error_g`` (w - target),
``abs_error_g``, ``tray_weight_g`` (w_tray before the grasp), ``grasp`` (pixel,
insertion depth, width), ``noodle``.
"""

from __future__ import annotations

import json
import math
from collections import OrderedDict
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.contract import Outcome, TrialSpec
from workers.policies.context import PolicyContext

if TYPE_CHECKING:
    from workers.sim.portioning.env import PortioningEnv

ENV_CACHE_SIZE = 4
_ENVS: OrderedDict[str, PortioningEnv] = OrderedDict()
MIN_LIFTED_G = 1.0


def portioning_env(noodle: str, env_kwargs: dict[str, Any]) -> PortioningEnv:
    """A cached evaluation env for ``noodle`` and the task's settings."""
    from workers.sim.portioning.env import PortioningEnv

    key = json.dumps({"noodle": noodle, **env_kwargs}, sort_keys=True, default=str)
    env = _ENVS.get(key)
    if env is None:
        env = PortioningEnv(noodle, **env_kwargs)
        _ENVS[key] = env
        while len(_ENVS) > ENV_CACHE_SIZE:
            _ENVS.popitem(last=False)
    _ENVS.move_to_end(key)
    return env


def run_portioning_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    """Run one portioning grasp; raises PhysicsError when the simulation fails."""
    from workers.mcap_log import DEFAULT_RATE_HZ, Primitive, TrialLog, trial_metadata
    from workers.sim.portioning.scene import TRAY_HALF_XY, WALL_HEIGHT_M

    task = policy.task
    env = portioning_env(spec.object, task.env_kwargs(training=False))
    obs, info = env.reset(seed=spec.seed, options={"new_pile": True})
    tray_before = float(info["tray_g"])
    # One decision per trial (a grasp attempt): no control loop, so no control period.
    policy.reset(PolicyContext.for_trial(
        spec, math.inf, observation_space=env.observation_space, action_space=env.action_space
    ))
    action = np.asarray(policy.act(obs), dtype=np.float64).reshape(4)
    _, _, _, _, step_info = env.step(action)
    grasp = env.last_grasp
    assert grasp is not None  # set by every step
    w = float(step_info["grasped_g"])
    target = float(spec.success.get("target_weight_g", task.target_g))
    tolerance = float(spec.success.get("weight_tolerance_g", task.tolerance_g))
    outcome = Outcome(
        success=abs(w - target) <= tolerance,
        prehensile_score=4.0 if w >= MIN_LIFTED_G else 0.0,
        quality_score=4.0,
        lift_height_m=float(grasp.z_m),
        duration_s=float(grasp.sim_time_s),
        extras={
            "grasped_weight_g": round(w, 3),
            "weight_error_g": round(w - target, 3),
            "abs_error_g": round(abs(w - target), 3),
            "tray_weight_g": round(tray_before, 3),
            "noodle": spec.object,
            "grasp": {
                "pixel": list(step_info["pixel"]), "insert_m": round(float(step_info["insert_m"]), 5),
                "width_m": round(float(step_info["width_m"]), 5), "action": [round(float(v), 4) for v in action],
            },
        },
    )
    logging = spec.logging
    hx, hy = TRAY_HALF_XY
    with TrialLog(
        trial_metadata(spec), rate_hz=float(logging.get("rate_hz", DEFAULT_RATE_HZ)),
        enabled=bool(logging.get("enabled", True)),
    ) as log:
        log.scene([Primitive("tray", "box", (2 * hx, 2 * hy, WALL_HEIGHT_M), position=(0.0, 0.0, WALL_HEIGHT_M / 2),
                             color=(0.8, 0.8, 0.85, 0.4))])
        log.event(0.0, "weighed_before", tray_g=round(tray_before, 3))
        log.event(float(grasp.sim_time_s), "weighed_after", grasped_g=round(w, 3),
                  x_m=round(grasp.x_m, 4), y_m=round(grasp.y_m, 4), width_m=round(grasp.width_m, 4))
        log.outcome(outcome.to_dict())
    return outcome, log.data


__all__ = ["run_portioning_trial"]
