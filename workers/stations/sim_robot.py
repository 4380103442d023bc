"""The robot behind the station emulator: the MuJoCo env of ``workers.sim``.

The env is built exactly as the ``sim`` backend builds it for the same trial
(``workers.sim.runner``: settings, condition overrides, randomization, seed),
so an emulated station trial and a sim trial of one spec move the same
physics. It accepts the two command forms of the station protocol: a
normalised action (the env's own action space) or Cartesian targets (wrist pose
+ motor targets), turned into an action at the current state with the env's
``targets_to_action``, as a real arm controller would. At the end of a run it
reports what a well-instrumented robot could measure (duration, peak force,
lift height, slip time, grasped weight) plus the sim's own Table II scores as
``station_scores``, to compare with the operator's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np


class SimRobot:
    """An ``EmulatedRobot`` backed by ``ProduceGraspEnv`` (envs cached as the sim runner caches them)."""

    action_dim = 10

    def __init__(self) -> None:
        self._env: Any = None
        self._spec: Any = None
        self.dt = 0.02
        self._stopped = False
        self._t = 0.0

    def reset(self, request: Mapping[str, Any]) -> dict[str, Any]:
        from workers.contract import TrialSpec
        from workers.sim.runner import env_for, trial_randomization

        spec = TrialSpec.from_dict(request["spec"])
        env = env_for(spec)
        obs, info = env.reset(seed=spec.seed, options={"randomization": trial_randomization(spec)})
        self._env, self._spec = env, spec
        self.dt = float(env.dt)
        self._stopped = False
        self._t = 0.0
        pos = env.plan_object_pos()
        table_z = float(env.scene.config.table_z)
        yaw_rad = float(info["draw"].yaw_rad)
        yaw = math.degrees(yaw_rad)
        x, y = float(pos[0]), float(pos[1])
        placement = {
            "object": env.object.id, "position_m": [x, y, float(pos[2])], "yaw_deg": yaw,
            "table_z_m": table_z,
            "instructions": (
                f"centre it {x * 100:+.1f} cm along x, {y * 100:+.1f} cm along y from the table"
                f" mark, long axis turned {yaw:+.0f} deg"
            ),
        }  # fmt: skip
        # What the station node needs to rebuild the env's nominal plan for the policy.
        plan = env.plan
        plan_inputs = {
            "object_pos": [float(v) for v in plan.object_pos],
            "half_extents": [float(v) for v in env.object.resting_half_extents_m],
            "start_pose": [float(v) for v in plan.waypoints["start"]],
            "table_z": table_z, "duration_s": float(env.duration_s), "object_yaw_rad": yaw_rad,
            "options": _jsonable(dataclasses.asdict(env.plan_options)),
        }  # fmt: skip
        return {
            "placement": placement, "observation": _lists(obs), "plan_inputs": plan_inputs,
            "object_pose": env.object_pose().tolist(), "dt": self.dt,
        }  # fmt: skip

    def step(self, command: Mapping[str, Any]) -> dict[str, Any]:
        env = self._env
        if env is None or self._stopped:
            raise RuntimeError("robot is not reset")
        targets = command.get("targets")
        if targets is not None:
            action = env.targets_to_action(np.asarray(targets[:7]), np.asarray(targets[7:]))
        elif command.get("action") is None:
            action = env.hold_action()
        else:
            action = np.asarray(command["action"], dtype=np.float64)
            if action.shape != env.action_space.shape:
                raise ValueError(f"action of shape {action.shape}, expected {env.action_space.shape}")
        obs, _, terminated, truncated, _ = env.step(action)
        self._t = float(env.data.time)
        return {
            "t": self._t, "observation": _lists(obs), "object_pose": env.object_pose().tolist(),
            "contact_force_n": float(env.grip_force_n), "done": bool(terminated or truncated),
        }  # fmt: skip

    def finish(self) -> dict[str, Any]:
        from workers.sim.scoring import score_trial

        env, spec = self._env, self._spec
        if env is None:
            return {"duration_s": 0.0}
        place = env.plan.place_pos
        scored = score_trial(env.monitor.record, env.object, spec.success, (float(place[0]), float(place[1])))
        extras = {k: v for k, v in scored.extras.items() if k in ("grasped_weight_g", "place_error_m")}
        return {
            "duration_s": self._t, "peak_force_n": float(scored.peak_force_n),
            "lift_height_m": float(scored.lift_height_m), "slip_time_s": scored.slip_time_s,
            "station_scores": {
                "prehensile": float(scored.prehensile_score), "quality": float(scored.quality_score),
            },
            "extras": extras,
        }  # fmt: skip

    def stop(self) -> None:
        self._stopped = True


def _lists(obs: Mapping[str, Any]) -> dict[str, list[float]]:
    return {k: np.asarray(v, dtype=float).ravel().tolist() for k, v in obs.items()}


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value
