"""How a spec resolves, without building trials: ``Plan(spec)``.

The training kind of each policy, its training objects, the (trained_on, object)
pairs of a block and its condition combinations. The expansion builds trials from
it and the spec's cross-reference checks (``orchestrator.campaign.checks``) test it,
so both read one resolution. Condition combinations are generated lazily and
counted arithmetically (``orchestrator.campaign.conditions``), so no check ever
materialises them.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from orchestrator.campaign.conditions import combinations, count_combinations
from orchestrator.campaign.models import Block, CampaignFields
from workers.policies import POLICIES


class Plan:
    """How a spec resolves, without building trials. Assumes references are valid."""

    def __init__(self, spec: CampaignFields) -> None:
        self.spec = spec
        self.metadata = {name: POLICIES.metadata(p.type) for name, p in spec.policies.items()}
        self._default_training: tuple[str, ...] | None = None

    def training_kind(self, policy: str) -> str | None:
        """None (untrained), ``per_object`` or ``pooled``."""
        kind: str | None = self.metadata[policy].get("training")
        return kind

    def demonstration_source(self, policy: str) -> str | None:
        """The demonstrations a policy learns from, None for one trained without any."""
        train = self.spec.policies[policy].train
        declared: str | None = self.metadata[policy].get("demonstrations")
        if declared is None:
            return None
        return train.source if train is not None and train.source else declared

    def test_objects(self, block: Block) -> tuple[str, ...]:
        return block.objects if block.objects is not None else tuple(sorted(self.spec.objects))

    def default_training_objects(self) -> tuple[str, ...]:
        """Every object a per-object policy is trained on by a 'same' or mapped block."""
        if self._default_training is None:
            found: set[str] = set()
            for block in self.spec.blocks:
                if block.trained_on == "transfer":
                    continue
                if any(self.training_kind(p) == "per_object" for p in block.policies):
                    mapping = block.trained_on if isinstance(block.trained_on, dict) else {}
                    found.update(mapping.get(o, o) for o in self.test_objects(block))
            self._default_training = tuple(sorted(found))
        return self._default_training

    def training_objects(self, policy: str) -> tuple[str, ...]:
        train = self.spec.policies[policy].train
        if train is not None and train.objects is not None:
            return train.objects
        return self.default_training_objects()

    def pairs(self, block: Block, policy: str) -> list[tuple[str | None, str]]:
        """(trained_on, test object) pairs of ``policy`` in ``block``."""
        objects = self.test_objects(block)
        if self.training_kind(policy) != "per_object":
            return [(None, o) for o in objects]
        if block.trained_on == "transfer":
            return [(t, o) for t in self.training_objects(policy) for o in objects if o != t]
        mapping = block.trained_on if isinstance(block.trained_on, dict) else {}
        return [(mapping.get(o, o), o) for o in objects]

    @staticmethod
    def conditions(block: Block) -> Iterator[dict[str, Any]]:
        """Condition combinations of ``block``, lazily (``{}`` alone without conditions)."""
        return combinations(block.conditions)

    def block_trials(self, block: Block, policy: str) -> int:
        """Trials of ``policy`` in ``block``, counted without building a combination."""
        return len(self.pairs(block, policy)) * count_combinations(block.conditions) * block.trials

    def cell_count(self) -> int:
        """Trials of the whole campaign (a product per block, nothing materialised)."""
        return sum(self.block_trials(b, p) for b in self.spec.blocks for p in b.policies)
