"""``PlanFollower``: a policy that follows the nominal plan (:mod:`workers.sim.plan`) open-loop."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.errors import WorkerError

if TYPE_CHECKING:
    from workers.policies.context import PolicyContext
    from workers.sim.plan import PrehensilePlan


class PlanFollower:
    """A policy that follows the nominal plan open-loop (closure fixed per trial).

    Not a registered policy: the scripted reference for tests and benchmarks,
    and an example of the plan API. It corrects the place pose once, at the
    start of the transport, for where the object actually sits in the hand.

    Args:
        closure: finger closure of the hold (0 open .. 1 the motors' full range).
    """

    follows_plan = True  # (workers.sim.early_stop relies on it)

    def __init__(self, closure: float = 0.7) -> None:
        self.closure = closure
        self.plan: PrehensilePlan | None = None
        self._to_action: Any = None
        self._dt = 0.02
        self._replanned = False

    def reset(self, context: PolicyContext) -> None:
        self.plan = context.plan
        self._to_action = context.controller()
        self._dt = float(context.dt)
        self._replanned = False

    def act(self, observation: Mapping[str, Any]) -> np.ndarray:
        plan = self.plan
        if plan is None:
            raise WorkerError("PlanFollower.act before reset")
        t = float(observation["time"][0])
        if not self._replanned and plan.phase_at(t).name == "transport":
            plan = self.plan = plan.replanned(observation["obj_rel"][:3])
            self._replanned = True
        t_next = t + self._dt
        return np.asarray(
            self._to_action(plan.wrist_target(t_next), plan.motor_target(t_next, self.closure))
        )
