"""Trials of seed 002 in the five-finger scene: one episode, scored as the paper does.

:func:`run_hand_trial` is what the ``sim`` backend runs for policy types registered
with ``scene="five_finger"``. It resets :class:`HandGraspEnv` with the trial's
object, seed and randomization (a condition named ``density_scale`` or
``sensor_noise`` sets that value), lets the policy act for one episode and scores:

- ``success``: the paper's "lifted off the table and held": the object ends the
  episode at least ``lift_height_m`` (5 cm) above its resting height, in the hand.
- ``prehensile_score`` on the 0-4 scale the campaign's ``success.min_prehensile``
  reads: 0 never lifted 1 cm; 1 lifted 1 cm but never clear; 2 lifted clear and
  dropped; 3 lifted and held at the end; 4 held clear for the last quarter of the
  episode. ``min_prehensile: 3`` is therefore the paper's success.
- extras: ``episode_return`` (the paper's reward, undiscounted, Table 1 and Fig. 2),
  ``mean_grip_force_n`` (hand-object normal force averaged over the steps the object
  is off the table, Fig. 2b), ``density_scale``, ``sensor_noise``, ``max_height_m``.

Sim settings come from the campaign's ``sim``: ``duration_s`` x ``control_hz``
control steps (10 s x 50 Hz = the paper's 500), ``timestep_s`` physics steps,
``reward_epsilon_m`` (default 0.07 m).
"""

from __future__ import annotations

import json
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import numpy as np

from workers.contract import Outcome, TrialSpec
from workers.errors import PhysicsError, WorkerError
from workers.policies.context import PolicyContext
from workers.sim.five_finger.env import HandGraspEnv

HAND_SIM_DEFAULTS: Mapping[str, Any] = {
    "duration_s": 10.0, "timestep_s": 0.004, "control_hz": 50.0, "reward_epsilon_m": 0.07,
}
RANDOMIZATION_CONDITIONS = frozenset({"density_scale", "sensor_noise", "pose_jitter_m", "yaw_jitter_deg"})
_ENVS: OrderedDict[str, HandGraspEnv] = OrderedDict()
_CACHE_SIZE = 8


def env_kwargs(sim: Mapping[str, Any], policy_params: Mapping[str, Any]) -> dict[str, Any]:
    """HandGraspEnv keyword arguments from a campaign's ``sim`` and a policy's ``params``."""
    s = {**HAND_SIM_DEFAULTS, **{k: v for k, v in sim.items() if v is not None}}
    timestep, hz = float(s["timestep_s"]), float(s["control_hz"])
    frame_skip = max(1, round(1.0 / (hz * timestep)))
    steps = max(1, round(float(s["duration_s"]) * hz))
    return {"touch": bool(policy_params.get("touch", False)), "episode_steps": steps,
            "frame_skip": frame_skip, "timestep": timestep,
            "reward_epsilon_m": float(s["reward_epsilon_m"])}


def _env(objects: tuple[str, ...], kwargs: Mapping[str, Any]) -> HandGraspEnv:
    key = json.dumps([objects, dict(kwargs)], sort_keys=True)
    env = _ENVS.get(key)
    if env is None:
        env = _ENVS[key] = HandGraspEnv(objects, **kwargs)
        while len(_ENVS) > _CACHE_SIZE:
            _ENVS.popitem(last=False)[1].close()
    _ENVS.move_to_end(key)
    return env


def trial_randomization(spec: TrialSpec) -> dict[str, Any]:
    rand = dict(spec.randomization)
    rand.update({k: v for k, v in spec.condition.items() if k in RANDOMIZATION_CONDITIONS})
    return rand


def run_hand_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    """Run one episode of ``spec`` with ``policy``; returns the outcome and the MCAP log."""
    from workers.mcap_log import DEFAULT_RATE_HZ, TrialLog, trial_metadata

    env = _env((spec.object,), env_kwargs(spec.sim, spec.policy_params))
    obs, info = env.reset(seed=spec.seed, options={"randomization": trial_randomization(spec)})
    policy.reset(PolicyContext.for_trial(
        spec, env.dt, observation_space=env.observation_space, action_space=env.action_space
    ))
    data, scene = env.data, env.scene
    lift_clear, steps = env.lift_height_m, env.episode_steps
    ret, max_h, peak_f = 0.0, 0.0, 0.0
    force_sum, lifted_steps, lifted_1cm, clear_since = 0.0, 0, False, None
    with TrialLog(trial_metadata(spec), rate_hz=float(spec.logging.get("rate_hz", DEFAULT_RATE_HZ)),
                  enabled=bool(spec.logging.get("enabled", True))) as log:
        for i in range(steps):
            action = np.asarray(policy.act(obs), dtype=np.float64)
            if action.shape != (16,):
                raise WorkerError(f"policy {spec.policy_type!r} returned an action of shape {action.shape}",
                                  hint="the five-finger hand expects (16,) actuator targets in [-1, 1]")
            obs, reward, _, _, info = env.step(action)
            if info.get("physics_error"):
                raise PhysicsError(f"trial {spec.key}: the five-finger simulation went unstable at step {i}")
            ret += reward
            h = env.object_height_m
            force = env.hand_object_force_n
            max_h, peak_f = max(max_h, h), max(peak_f, force)
            if h >= 0.01:
                lifted_1cm = True
                force_sum += force
                lifted_steps += 1
            if h >= lift_clear and force > 0.0:
                clear_since = i if clear_since is None else clear_since
            else:
                clear_since = None
            palm = data.xpos[scene.palm_body]
            log.step(data.time, g_pos=np.concatenate([palm, data.xquat[scene.palm_body]]),
                     obj_pose=np.concatenate([env.object_pos, data.xquat[scene.object_body]]),
                     f_prs=env.touch_n, f_mot=data.qpos[scene.qpos_idx], command=action,
                     contact_force=force)
        held = env.lifted_and_held()
        if held and clear_since is not None and steps - clear_since >= steps / 4:
            pre = 4.0
        elif held:
            pre = 3.0
        elif max_h >= lift_clear:
            pre = 2.0
        else:
            pre = 1.0 if lifted_1cm else 0.0
        crit = spec.success
        outcome = Outcome(
            success=pre >= float(crit.get("min_prehensile", 3.0)), prehensile_score=pre, quality_score=4.0,
            peak_force_n=round(float(peak_f), 4), lift_height_m=round(max(0.0, max_h), 5),
            duration_s=round(float(data.time), 4),
            extras={"episode_return": round(ret, 5),
                    "mean_grip_force_n": round(force_sum / lifted_steps, 4) if lifted_steps else 0.0,
                    "density_scale": round(env.density_scale, 5), "sensor_noise": round(env.sensor_noise, 5),
                    "max_height_m": round(max_h, 5), "lifted_and_held": bool(held)},
        )
        log.outcome(outcome.to_dict())
    return outcome, log.data
