"""The sim backend for portioning trials: grasps in a row from a tray.

``run_portioning_trial(spec, policy)`` builds (or reuses) the env of the spec's
noodle and the policy's task, fills the tray with a pile drawn from the trial's
seed (the same pile for every policy given that seed: scenes pair by seed), then
grasps ``spec.sim["grasps_per_trial"]`` times in a row (default 1) as the paper's
evaluation does ("two trials, with 100 grasping attempts performed per trial"):
each grasp is weighed and the portion dropped back into the tray, so the tray
keeps its load; it is topped up with a fresh pile only when strands lost over the
walls bring it under ``REFILL_BELOW`` of its load (the env's rule). Each grasp
starts as an episode does (w_grasp shown as 0): the policy decides from the tray.

Outcome, per grasp in lists: ``grasped_weights_g`` (the scale's w_grasp, clipped
to [0, 200] g), ``tray_weights_g`` (w_tray before each grasp), ``grasps`` (pixel,
insertion depth, width, action). Summary: ``grasped_weight_g`` the mean,
``weight_error_g`` mean - target, ``abs_error_g`` the mean |w - target|,
``within_tolerance`` the share of grasps within ``tolerance`` of the target;
``success`` is |mean - target| <= tolerance (the campaign's
``success.target_weight_g`` and ``weight_tolerance_g``, else the policy's); the
prehensile score is 4 times the share of grasps that lifted something (>= 1 g),
the quality score 4 (strand damage is not modelled). results.portioning expands
the lists into one record per grasp.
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
    """Run a trial's grasps in a row; raises PhysicsError when the simulation fails."""
    from workers.mcap_log import DEFAULT_RATE_HZ, Primitive, TrialLog, trial_metadata
    from workers.sim.portioning.scene import TRAY_HALF_XY, WALL_HEIGHT_M

    task = policy.task
    env = portioning_env(spec.object, task.env_kwargs(training=False))
    count = int(spec.sim.get("grasps_per_trial", 1))
    target = float(spec.success.get("target_weight_g", task.target_g))
    tolerance = float(spec.success.get("weight_tolerance_g", task.tolerance_g))
    obs, info = env.reset(seed=spec.seed, options={"new_pile": True})
    # One decision per grasp attempt: no control loop, so no control period.
    policy.reset(PolicyContext.for_trial(
        spec, math.inf, observation_space=env.observation_space, action_space=env.action_space
    ))
    weights: list[float] = []
    trays: list[float] = []
    grasps: list[dict[str, Any]] = []
    events: list[tuple[float, str, dict[str, Any]]] = []
    sim_s = 0.0
    for k in range(count):
        if k:
            obs, info = env.reset()  # keeps the pile; refills it when depleted
        trays.append(float(info["tray_g"]))
        action = np.asarray(policy.act(obs), dtype=np.float64).reshape(4)
        _, _, _, _, step_info = env.step(action)
        grasp = env.last_grasp
        assert grasp is not None  # set by every step
        w = float(step_info["grasped_g"])
        weights.append(w)
        grasps.append({
            "pixel": list(step_info["pixel"]), "insert_m": round(float(step_info["insert_m"]), 5),
            "width_m": round(float(step_info["width_m"]), 5), "action": [round(float(v), 4) for v in action],
        })
        events.append((sim_s, "weighed_before", {"grasp": k, "tray_g": round(trays[-1], 3)}))
        sim_s += float(grasp.sim_time_s)
        events.append((sim_s, "weighed_after", {"grasp": k, "grasped_g": round(w, 3), "x_m": round(grasp.x_m, 4),
                                                "y_m": round(grasp.y_m, 4), "width_m": round(grasp.width_m, 4)}))
    mean = float(np.mean(weights))
    outcome = Outcome(
        success=abs(mean - target) <= tolerance,
        prehensile_score=4.0 * sum(w >= MIN_LIFTED_G for w in weights) / count,
        quality_score=4.0,
        lift_height_m=float(env.last_grasp.z_m) if env.last_grasp else 0.0,
        duration_s=sim_s,
        extras={
            "grasped_weight_g": round(mean, 3),
            "weight_error_g": round(mean - target, 3),
            "abs_error_g": round(float(np.mean([abs(w - target) for w in weights])), 3),
            "within_tolerance": round(sum(abs(w - target) <= tolerance for w in weights) / count, 4),
            "grasped_weights_g": [round(w, 3) for w in weights],
            "tray_weights_g": [round(t, 3) for t in trays],
            "tray_weight_g": round(trays[0], 3),
            "noodle": spec.object,
            "grasps": grasps,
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
        for t, name, fields in events:
            log.event(t, name, **fields)
        log.outcome(outcome.to_dict())
    return outcome, log.data


__all__ = ["run_portioning_trial"]
