"""Helpers for the simulation tests: trial specs and tiny policies."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest

from workers.contract import TrialSpec
from workers.policies.context import PolicyContext


def make_spec(object_id: str = "navel_orange", seed: int = 1, **fields: Any) -> TrialSpec:
    base: dict[str, Any] = {
        "key": f"test-{object_id}-{seed}", "campaign": "sim-tests", "spec_hash": "h", "block": "b",
        "policy": "scripted", "policy_type": "scripted", "object": object_id, "index": 0, "seed": seed,
        "sim": {"duration_s": 6.0, "timestep_s": 0.002, "control_hz": 50.0},
    }
    base.update(fields)
    return TrialSpec(**base)


class OpenHandLift:
    """Follows the plan's wrist path with the fingers kept open."""

    def reset(self, context: PolicyContext) -> None:
        self.to_action, self.plan, self.dt = context.controller(), context.plan, context.dt

    def act(self, observation: Mapping[str, Any]) -> np.ndarray:
        t = float(observation["time"][0]) + self.dt
        return np.asarray(self.to_action(self.plan.wrist_target(t), self.plan.open_target))


class Hold:
    """Returns None: hold still, fingers open."""

    def reset(self, context: PolicyContext) -> None:
        return None

    def act(self, observation: Mapping[str, Any]) -> None:
        return None


@pytest.fixture
def spec_factory() -> Any:
    return make_spec
