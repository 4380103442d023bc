"""The policy registry and ``build_policy``.

Every policy type is registered under a versioned id mapped to a lazy
``"module:attr"`` factory with signature ``factory(params, artifact) -> Policy``
(``artifact`` is the fitted model's bytes, or None for untrained policies).
Third-party policies arrive through the ``graspcamp.policies`` entry-point group.

Metadata declared per id (read by the orchestrator's expansion, without importing
the implementation):

- ``training``: None (nothing to fit), ``"per_object"`` (one fit per trained-on
  object), ``"pooled"`` (one fit over every training object's demonstrations) or
  ``"rl"`` (one reinforcement-learning job per policy, pooled over its
  ``train.objects``; the factory has ``train_rl(session) -> bytes``, see
  ``workers.training.rl``).
- ``demonstrations``: the demonstration source a fit consumes (``"haptic"``,
  ``"non_haptic"``, seed 004's ``"softhand_handle"``).
- ``scene``: the sim scene its trials run in when not the produce hand's
  (``workers.sim.runner.SCENES``: ``five_finger``, ``portioning``, ``soft_handover``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from workers.policies.context import PolicyContext
from workers.registry import Registry

if TYPE_CHECKING:
    from workers.contract import TrialSpec

POLICIES = Registry("policy", "graspcamp.policies")


@runtime_checkable
class Policy(Protocol):
    """A grasping policy: reset with the trial's :class:`PolicyContext`, then act on observations.

    ``act`` takes an observation of ``context.observation_space`` and returns an
    action of ``context.action_space`` (or, in the produce-grasping scene and on a
    station, what ``context.targets_to_action`` made; None holds still).
    """

    def reset(self, context: PolicyContext) -> None: ...

    def act(self, observation: Any) -> Any: ...


POLICIES.register("noop-v1", "workers.policies.noop:NoopPolicy", training=None)

# Seed 000's eight ways of grasping food (targets implemented in this package).
POLICIES.register("teleop-v1", "workers.policies.teleop:TeleopPolicy", training=None)
POLICIES.register("svr-v1", "workers.policies.svr:svr", training="per_object", demonstrations="haptic")
POLICIES.register("svr-w-v1", "workers.policies.svr:svr_w", training="per_object", demonstrations="haptic")
POLICIES.register("svr-wh-v1", "workers.policies.svr:svr_wh", training="per_object", demonstrations="haptic")
POLICIES.register("svr-wht-v1", "workers.policies.svr:svr_wht", training="per_object", demonstrations="haptic")
POLICIES.register(
    "misimi2018-v1", "workers.policies.svr:misimi2018", training="per_object", demonstrations="non_haptic"
)
POLICIES.register(
    "impedance-gentle-v1", "workers.policies.impedance:gentle", training="pooled", demonstrations="haptic"
)
POLICIES.register(
    "impedance-strong-v1", "workers.policies.impedance:strong", training="pooled", demonstrations="haptic"
)

# Seed 004: touch-triggered grasp primitives of a soft hand, learned from demonstrations with
# the SoftHand handle (a person grasping a tennis ball from 13 directions), and the
# no-primitive baseline that closes the hand where it was touched.
POLICIES.register(
    "touch-primitives-v1", "workers.policies.touch_primitives:touch_primitives",
    training="pooled", demonstrations="softhand_handle", scene="soft_handover",
)
POLICIES.register(
    "touch-close-v1", "workers.policies.touch_primitives:touch_close", training=None,
    scene="soft_handover",
)
# Seed 002: trained from scratch by RL on the five-finger hand; their trials run in
# that scene (``scene`` tells the sim backend which one, see workers/sim/runner.py).
POLICIES.register("trpo-hand-v1", "workers.policies.hand_rl:trpo_hand", training="rl", scene="five_finger")
POLICIES.register("ppo-hand-v1", "workers.policies.hand_rl:ppo_hand", training="rl", scene="five_finger")


# Trained by reinforcement learning (workers.training): PPO on the grasping env.
POLICIES.register("ppo-grasp-v1", "workers.policies.ppo_grasp:PPOGrasp", training="rl")
# Seed 003's portioning: SAC over a depth view and a scale, and its random floor.
POLICIES.register(
    "sac-portion-v1", "workers.policies.sac_portion:sac_portion", training="rl", scene="portioning"
)
POLICIES.register(
    "random-portion-v1", "workers.policies.sac_portion:random_portion", training=None, scene="portioning"
)


# Seed 001 (RLMP): tabular Q-learning / SARSA over tactile grasp states, seeded by
# data-glove demonstrations, and the fixed-torque baseline (workers/policies/rlmp.py).
# They grasp with the five-fingered hand's 5x5-pad variant (``hand``: workers.sim.runner.HANDS).
POLICIES.register("rlmp-qlearning-v1", "workers.policies.rlmp:rlmp_qlearning", training="rl", hand="five_finger_5x5")
POLICIES.register("rlmp-sarsa-v1", "workers.policies.rlmp:rlmp_sarsa", training="rl", hand="five_finger_5x5")
POLICIES.register("rlmp-fixed-torque-v1", "workers.policies.rlmp:rlmp_fixed_torque", training="rl",
                  hand="five_finger_5x5")


def build_policy(spec: TrialSpec, artifact: bytes | None) -> Policy:
    """Instantiate the policy of ``spec`` (cached per worker process by artifact)."""
    factory = POLICIES.load(spec.policy_type)
    policy: Policy = factory(spec.policy_params, artifact)
    return policy


__all__ = ["POLICIES", "Policy", "PolicyContext", "build_policy"]
