"""Policy ids declared for the sketched campaigns of seeds 001 and 003, not implemented yet.

They are registered (``implemented=False``) so that ``campaigns/seed00[13]_*.yaml``
validate and expand with their real structure: policies, training, objects and
conditions. Building one raises :class:`NotImplementedPolicyError`, which the
trial records as an error naming the seed, never as a failed grasp.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NoReturn

from workers.errors import NotImplementedPolicyError


@dataclass(frozen=True, slots=True)
class DeclaredPolicy:
    """A policy factory that refuses to build: the id exists, its workload does not.

    Attributes:
        id: the registered policy id.
        seed: which seed paper it comes from (``"002"``).
        summary: what the policy is, for the error message.
    """

    id: str
    seed: str
    summary: str

    def __call__(self, params: Mapping[str, Any], artifact: bytes | None) -> NoReturn:
        raise NotImplementedPolicyError(
            f"policy type {self.id!r} ({self.summary}, seed {self.seed}) is declared "
            "but not implemented yet",
            hint="its campaign validates and expands; to run trials now, use a seed-000 policy",
        )


# Seed 001: RL-based multimodal perception (RLMP): a Q-table seeded from data-glove
# demonstrations, refined online from 5x5 fingertip pressure matrices.
rlmp_qlearning = DeclaredPolicy(
    "rlmp-qlearning-v1", "001", "tactile Q-learning seeded by data-glove demonstrations"
)
rlmp_sarsa = DeclaredPolicy(
    "rlmp-sarsa-v1", "001", "tactile SARSA seeded by data-glove demonstrations"
)
