"""The ``sim`` backend: run one :class:`~workers.trial.TrialSpec` in MuJoCo.

``run_sim_trial(spec, policy)`` builds (or reuses) the env of the spec's object
and sim settings, resets it with the trial's seed and randomization, hands the
policy its context, steps until the trial's duration, scores the outcome on
Table II's scales and returns it with the trial's MCAP log.

Sim settings (``spec.sim``; a condition value with the same key overrides):
``duration_s`` (6), ``timestep_s`` (0.002), ``control_hz`` (50), ``max_lin_speed``,
``max_ang_speed``, ``reward``, ``reward_epsilon_m``, ``plan`` (PlanOptions
fields). Condition keys that name a randomization field override the spec's
randomization; other condition keys are for the policy (it sees the spec).

Envs are cached per worker process (compiling the model costs more than a
trial), keyed by everything their constructor takes; each trial resets one.
"""

from __future__ import annotations

import difflib
import json
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import fields
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from workers.errors import WorkerError
from workers.sim.randomize import Randomization
from workers.sim.scoring import score_trial
from workers.trial import Outcome, TrialSpec

if TYPE_CHECKING:
    from workers.mcap_log import Primitive
    from workers.sim.env import ProduceGraspEnv

SIM_DEFAULTS: Mapping[str, Any] = {
    "duration_s": 6.0, "timestep_s": 0.002, "control_hz": 50.0, "max_lin_speed": 0.3,
    # A trial is scored, not rewarded: "none" spares the reward's per-step cost.
    "max_ang_speed": 2.0, "reward": "none", "reward_epsilon_m": None, "plan": None,
}
RANDOMIZATION_KEYS = frozenset(f.name for f in fields(Randomization))
ENV_CACHE_SIZE = 8
_ENVS: OrderedDict[str, ProduceGraspEnv] = OrderedDict()


def sim_settings(spec: TrialSpec) -> dict[str, Any]:
    """The env settings of ``spec``: defaults, then ``spec.sim``, then the condition."""
    settings = dict(SIM_DEFAULTS)
    for key, value in spec.sim.items():
        if key not in SIM_DEFAULTS:
            close = difflib.get_close_matches(str(key), list(SIM_DEFAULTS), n=1)
            hint = f"did you mean {close[0]!r}?" if close else "known: " + ", ".join(SIM_DEFAULTS)
            raise WorkerError(f"trial {spec.key}: unknown sim setting {key!r}", hint=hint)
        settings[key] = value
    for key, value in spec.condition.items():
        if key in SIM_DEFAULTS:
            settings[key] = value
    return settings


def trial_randomization(spec: TrialSpec) -> dict[str, Any]:
    """The spec's randomization with condition overrides applied."""
    rand = dict(spec.randomization)
    rand.update({k: v for k, v in spec.condition.items() if k in RANDOMIZATION_KEYS})
    return rand


def env_for(spec: TrialSpec, settings: Mapping[str, Any] | None = None) -> ProduceGraspEnv:
    """A cached env for the spec's object, overrides and sim settings."""
    from workers.sim.env import ProduceGraspEnv

    settings = dict(settings if settings is not None else sim_settings(spec))
    key = json.dumps(
        {"object": spec.object, "overrides": dict(spec.object_overrides), "settings": settings},
        sort_keys=True, default=str,
    )
    env = _ENVS.get(key)
    if env is not None:
        _ENVS.move_to_end(key)
        return env
    env = ProduceGraspEnv(spec.object, dict(spec.object_overrides) or None, **settings)
    _ENVS[key] = env
    while len(_ENVS) > ENV_CACHE_SIZE:
        _ENVS.popitem(last=False)[1].close()
    return env


# Scenes other than the produce hand's, by the ``scene`` a policy type registers.
SCENE_RUNNERS: Mapping[str, str] = {"five_finger": "workers.sim.five_finger.runner:run_hand_trial"}


def run_sim_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    """Run one simulated trial; raises PhysicsError when the simulation fails."""
    from workers.mcap_log import DEFAULT_RATE_HZ, TrialLog, trial_metadata
    from workers.policies import POLICIES

    scene = POLICIES.metadata(spec.policy_type).get("scene") if spec.policy_type in POLICIES else None
    if scene is not None:
        import importlib

        module, _, attr = SCENE_RUNNERS[scene].partition(":")
        run: Any = getattr(importlib.import_module(module), attr)
        result: tuple[Outcome, bytes | None] = run(spec, policy)
        return result

    env = env_for(spec)
    obs, _ = env.reset(seed=spec.seed, options={"randomization": trial_randomization(spec)})
    plan = env.plan
    policy.reset({"spec": spec, "env": env, "plan": plan, "dt": env.dt})
    logging = spec.logging
    hold = env.hold_action()
    n_act = hold.shape[0]
    phases = plan.phases
    # The nominal phase events: the start time of the next one, inf after the last.
    starts = [p.start_s for p in phases] + [np.inf]
    next_phase = 0
    events = _MonitorEvents()
    data = env.data
    act, step = policy.act, env.step
    terminated = False
    with TrialLog(
        trial_metadata(spec), rate_hz=float(logging.get("rate_hz", DEFAULT_RATE_HZ)),
        enabled=bool(logging.get("enabled", True)),
    ) as log:
        log.scene(scene_primitives(env))
        log_step = log.step
        for _ in range(env.max_steps):
            t = data.time
            while starts[next_phase] <= t + 1e-9:
                log.event(t, phases[next_phase].name, nominal=True)
                next_phase += 1
            action = act(obs)
            if action is None:
                action = hold
            else:
                action = np.asarray(action, dtype=np.float64)
                if action.shape != (n_act,):
                    raise WorkerError(
                        f"policy {spec.policy_type!r} returned an action of shape {action.shape}",
                        hint=f"the sim expects ({n_act},): 6 wrist velocities + {n_act - 6} motor targets",
                    )
            obs, _, terminated, truncated, _ = step(action)
            log_step(  # numpy arrays are what TrialLog.step concatenates
                data.time, g_pos=obs["g_pos"], obj_pose=env.object_pose(), f_prs=obs["f_prs"],
                f_mot=obs["f_mot"], command=action, contact_force=env.grip_force_n,
            )
            if events.pending:
                events.emit(env, log)
            if terminated or truncated:
                break
        place = env.plan.place_pos
        outcome = score_trial(env.monitor.record, env.object, spec.success, (float(place[0]), float(place[1])))
        outcome.extras["off_table"] = bool(terminated)
        log.outcome(outcome.to_dict())
    return outcome, log.data


class _MonitorEvents:
    """Turns the monitor's first lift-off / slip / landing into log events, once each."""

    def __init__(self) -> None:
        # (event, MonitorRecord field) not logged yet, in the order they are checked.
        self.pending: list[tuple[str, str]] = [
            ("lift_off", "lifted_at"), ("slip", "slipped_at"), ("landed", "landed_at"),
        ]

    def emit(self, env: ProduceGraspEnv, log: Any) -> None:
        rec = env.monitor.record
        for item in tuple(self.pending):
            t = getattr(rec, item[1])
            if t is not None:
                self.pending.remove(item)
                log.event(t, item[0], height_m=round(float(env.object_pos[2]) - env.object_rest_z, 4))


def scene_primitives(env: ProduceGraspEnv) -> list[Primitive]:
    """The static scene for the MCAP log: table, object (in its frame), palm (wrist frame)."""
    from workers.mcap_log import Primitive

    cfg = env.scene.config
    from workers.sim.scene import TABLE_HALF_XY

    hx, hy = TABLE_HALF_XY
    obj = env.object
    ex = obj.half_extents_m
    shapes: dict[str, Literal["box", "sphere", "cylinder"]] = {
        "sphere": "sphere", "ellipsoid": "sphere", "box": "box",
    }
    shape = shapes.get(obj.shape, "cylinder")
    prims = [
        Primitive("table", "box", (2 * hx, 2 * hy, 0.02), position=(0.0, 0.0, cfg.table_z - 0.01),
                  color=(0.55, 0.42, 0.3, 1.0)),
        Primitive("object", shape, (2 * ex[0], 2 * ex[1], 2 * ex[2]), frame="object",
                  color=tuple(obj.rgba)),  # type: ignore[arg-type]
    ]
    hand = env.hand
    palm = getattr(hand, "palm_half", (0.05, 0.04, 0.02))
    prims.append(Primitive("hand", "box", (2 * palm[0], 2 * palm[1], 2 * palm[2]), frame="wrist",
                           position=(0.0, 0.0, -palm[2]), color=(0.25, 0.25, 0.28, 1.0)))
    return prims
