"""``noop-v1``: does nothing; the policy of orchestration benchmarks."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from workers.policies.context import PolicyContext


class NoopPolicy:
    """Returns None for every observation."""

    metadata: Mapping[str, Any] = {"training": None}

    def __init__(self, params: Mapping[str, Any], artifact: bytes | None) -> None:
        self.params = params

    def reset(self, context: PolicyContext) -> None:
        return None

    def act(self, observation: Mapping[str, Any]) -> None:
        return None

    @staticmethod
    def act_batch(policies: Sequence[NoopPolicy], observations: Sequence[Mapping[str, Any]]) -> list[None]:
        """The batched ``act`` of ``workers.sim.batch``: one call for every noop trial of a step."""
        return [None] * len(policies)
