"""Policy ids declared for the sketched campaigns of seeds 001, 003 and 004, not implemented yet.

They are registered (``implemented=False``) so that ``campaigns/seed00[134]_*.yaml``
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


# Seed 003: SAC choosing a grasp pose and gripper width to portion a target weight.
sac_portion = DeclaredPolicy("sac-portion-v1", "003", "SAC portioning of noodle-like food")
# Seed 004: 13 touch-triggered wrist primitives extracted from human demonstrations.
touch_primitives = DeclaredPolicy(
    "touch-primitives-v1", "004", "touch-triggered grasp primitives of a soft hand"
)
