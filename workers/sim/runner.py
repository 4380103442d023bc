"""The ``sim`` backend: run one :class:`~workers.contract.TrialSpec` in MuJoCo.

``run_sim_trial(spec, policy)`` builds (or reuses) the env of the spec's object
and sim settings, resets it with the trial's seed and randomization, hands the
policy its context, steps until the trial's duration, scores the outcome on
Table II's scales and returns it with the trial's MCAP log.

Sim settings (``spec.sim``; a condition value with the same key overrides; defaults in
:mod:`workers.sim.settings`): ``duration_s`` (8), ``timestep_s`` (0.002), ``control_hz`` (50), ``max_lin_speed``,
``max_ang_speed``, ``reward``, ``reward_epsilon_m``, ``plan`` (PlanOptions
fields), ``early_stop`` (true: a decided trial stops early, see
:mod:`workers.sim.early_stop`; its outcome is the full-length run's and its MCAP
ends with an ``early_stop`` event saying when and why). Condition keys that name a randomization field override the spec's
randomization; other condition keys are for the policy (it sees the spec).

Envs are cached per worker process (compiling the model costs more than a
trial), keyed by everything their constructor takes; each trial resets one.
"""

from __future__ import annotations

import json
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import fields
from typing import TYPE_CHECKING, Any

from workers.contract import Outcome, TrialSpec
from workers.errors import WorkerError, did_you_mean
from workers.registry import Registry
from workers.sim.randomize import Randomization
from workers.sim.settings import RUNNER_SETTINGS, SIM_DEFAULTS

if TYPE_CHECKING:
    from workers.sim.env import ProduceGraspEnv

RANDOMIZATION_KEYS = frozenset(f.name for f in fields(Randomization))
ENV_CACHE_SIZE = 8
_ENVS: OrderedDict[str, ProduceGraspEnv] = OrderedDict()


def sim_settings(spec: TrialSpec) -> dict[str, Any]:
    """The env settings of ``spec``: defaults, then ``spec.sim``, then the condition."""
    settings = dict(SIM_DEFAULTS)
    for key, value in spec.sim.items():
        if key not in SIM_DEFAULTS:
            hint = did_you_mean(str(key), SIM_DEFAULTS)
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
    for name in RUNNER_SETTINGS:
        settings.pop(name, None)
    hand = policy_hand(spec)
    key = json.dumps(
        {"object": spec.object, "overrides": dict(spec.object_overrides), "settings": settings,
         "hand": getattr(hand, "name", None)},
        sort_keys=True, default=str,
    )
    env = _ENVS.get(key)
    if env is not None:
        _ENVS.move_to_end(key)
        return env
    env = ProduceGraspEnv(spec.object, dict(spec.object_overrides) or None, hand=hand, **settings)
    _ENVS[key] = env
    while len(_ENVS) > ENV_CACHE_SIZE:
        _ENVS.popitem(last=False)[1].close()
    return env


# Scenes other than the produce hand's, by the ``scene`` a policy type registers
# (``POLICIES.register(..., scene=NAME)``); labs add theirs by entry point.
SCENES = Registry("sim scene", "graspcamp.sim_scenes")
SCENES.register("five_finger", "workers.sim.five_finger.runner:run_hand_trial")
SCENES.register("soft_handover", "workers.sim.soft_hand.runner:run_handover_trial")
SCENES.register("portioning", "workers.sim.portioning.trial:run_portioning_trial")


# Hands of the produce scene other than the default ReFlex-like one, by the ``hand`` a
# policy type registers (``POLICIES.register(..., hand=NAME)``): seed 001's RLMP policies
# grasp with the five-fingered hand and its 5x5 fingertip pads.
HANDS = Registry("sim hand", "graspcamp.sim_hands")
HANDS.register("five_finger_5x5", "workers.sim.five_finger.grip_hand:FiveFingerGripHand")


def make_hand(name: str | None) -> Any:
    """The hand registered as ``name`` (None: the scene's default hand)."""
    return None if name is None else HANDS.load(name)()


def policy_hand(spec: TrialSpec) -> Any:
    """The produce-scene hand ``spec``'s policy type registered, or None for the default."""
    from workers.policies import POLICIES

    name = POLICIES.metadata(spec.policy_type).get("hand") if spec.policy_type in POLICIES else None
    return make_hand(None if name is None else str(name))


def policy_scene(spec: TrialSpec) -> str | None:
    """The other scene ``spec``'s policy type registered, or None for the produce hand's."""
    from workers.policies import POLICIES

    scene = POLICIES.metadata(spec.policy_type).get("scene") if spec.policy_type in POLICIES else None
    return None if scene is None else str(scene)


def run_sim_trial(
    spec: TrialSpec, policy: Any, *, early_stop: bool | None = None
) -> tuple[Outcome, bytes | None]:
    """Run one simulated trial; raises PhysicsError when the simulation fails.

    A policy type registered with another ``scene`` (seed 002's ``five_finger``, seed
    003's ``portioning``, seed 004's ``soft_handover``) runs there instead of the
    produce-grasping env (and without early stop).

    Args:
        early_stop: stop once the outcome is decided (default: the ``early_stop`` sim
            setting). Demonstrations pass False: their recorded steps are the data.
    """
    from workers.sim.trial_loop import SimTrial

    scene = policy_scene(spec)
    if scene is not None:
        run_scene = SCENES.load(scene)
        result: tuple[Outcome, bytes | None] = run_scene(spec, policy)
        return result
    settings = sim_settings(spec)
    env = env_for(spec, settings)
    if early_stop is None:
        early_stop = bool(settings["early_stop"])
    trial = SimTrial(spec, policy, env, trial_randomization(spec), early_stop=early_stop)
    act, advance = policy.act, trial.advance
    try:
        while not trial.done:
            advance(act(trial.observation))
    except BaseException as e:
        trial.abort(e)
        raise
    return trial.finish()
