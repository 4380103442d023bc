"""The policy registry and ``build_policy``.

Every policy type is registered under a versioned id mapped to a lazy
``"module:attr"`` factory with signature ``factory(params, artifact) -> Policy``
(``artifact`` is the fitted model's bytes, or None for untrained policies).
Third-party policies arrive through the ``graspcamp.policies`` entry-point group.

Metadata declared per id (read by the orchestrator's expansion, without importing
the implementation):

- ``training``: None (nothing to fit), ``"per_object"`` (one fit per trained-on
  object), ``"pooled"`` (one fit over every training object's demonstrations) or
  ``"rl"`` (trained by reinforcement learning: the factory has ``train_rl(session)``).
- ``scene``: the sim scene its trials run in (default: the produce hand's).
- ``demonstrations``: ``"haptic"`` or ``"non_haptic"``, the set the fit consumes.
- ``training="rl"``: one reinforcement-learning job per policy (pooled over its
  ``train.objects``); the factory has ``train_rl(session) -> bytes`` (see
  ``workers.training.rl``).
- ``implemented``: False for ids declared for the sketched campaigns of seeds
  001-004 whose workloads are not built yet; running them fails clearly.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from workers.registry import Registry

if TYPE_CHECKING:
    from workers.trial import TrialSpec

POLICIES = Registry("policy", "graspcamp.policies")


@runtime_checkable
class Policy(Protocol):
    """A grasping policy: reset with the trial's context, then act on observations."""

    def reset(self, context: Mapping[str, Any]) -> None: ...

    def act(self, observation: Mapping[str, Any]) -> Any: ...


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

# Seed 002: trained from scratch by RL on the five-finger hand; their trials run in
# that scene (``scene`` tells the sim backend which one, see workers/sim/runner.py).
POLICIES.register("trpo-hand-v1", "workers.policies.hand_rl:trpo_hand", training="rl", scene="five_finger")
POLICIES.register("ppo-hand-v1", "workers.policies.hand_rl:ppo_hand", training="rl", scene="five_finger")


# Trained by reinforcement learning (workers.training): PPO on the grasping env.
POLICIES.register("ppo-grasp-v1", "workers.policies.ppo_grasp:PPOGrasp", training="rl")


# Seed 001 (RLMP): tabular Q-learning / SARSA over tactile grasp states, seeded by
# data-glove demonstrations, and the fixed-torque baseline (workers/policies/rlmp.py).
POLICIES.register("rlmp-qlearning-v1", "workers.policies.rlmp:rlmp_qlearning", training="rl")
POLICIES.register("rlmp-sarsa-v1", "workers.policies.rlmp:rlmp_sarsa", training="rl")
POLICIES.register("rlmp-fixed-torque-v1", "workers.policies.rlmp:rlmp_fixed_torque", training="rl")


def build_policy(spec: TrialSpec, artifact: bytes | None) -> Policy:
    """Instantiate the policy of ``spec`` (cached per worker process by artifact)."""
    factory = POLICIES.load(spec.policy_type)
    policy: Policy = factory(spec.policy_params, artifact)
    return policy


# --- Declared-only ids of the sketched campaigns of seeds 001-004 (engineer A, spec owner).
# Registered so those campaigns validate and expand; building one raises
# NotImplementedPolicyError (see workers/policies/declared.py) until its workload lands.
POLICIES.register(
    "sac-portion-v1", "workers.policies.declared:sac_portion", training="pooled", implemented=False
)
POLICIES.register(
    "touch-primitives-v1", "workers.policies.declared:touch_primitives",
    training="pooled", demonstrations="haptic", implemented=False,
)
