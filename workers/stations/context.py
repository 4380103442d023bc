"""The :class:`~workers.policies.context.PolicyContext` of a station trial: the sim's, from the station's data.

A policy gets the same context on a station as in sim: the trial, the control
period, the observation and action spaces, the nominal plan (built on this node
from what the controller reports) and ``targets_to_action``. There it returns a
:class:`TargetCommand`, which the driver sends as a Cartesian wrist target plus
motor targets (what a real arm controller takes); the controller turns it into
motion at its own, current state. A policy that returns a plain action vector
has it sent as is. The station does not describe its hand (``hand`` is None) and
no one reports the produce's damage to a policy (``operator_view`` is None).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from workers.policies.context import PolicyContext

if TYPE_CHECKING:
    from workers.contract import TrialSpec


class TargetCommand:
    """A wrist pose target (7: xyz + unit quaternion wxyz) and 4 motor targets."""

    __slots__ = ("f_mot", "g_pos")

    def __init__(self, g_pos: Sequence[float], f_mot: Sequence[float]) -> None:
        self.g_pos = [float(v) for v in np.asarray(g_pos, dtype=float).ravel()]
        self.f_mot = [float(v) for v in np.asarray(f_mot, dtype=float).ravel()]

    def to_list(self) -> list[float]:
        return self.g_pos + self.f_mot

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        return np.asarray(self.to_list(), dtype=dtype)


def station_context(
    spec: TrialSpec,
    station: str,
    dt: float,
    observation: Mapping[str, Any],
    reset_reply: Mapping[str, Any],
) -> PolicyContext:
    """``policy.reset``'s argument for a station trial.

    The spaces follow the protocol: the observation's arrays as the controller sent
    them after the reset, and the sim's action layout (6 wrist velocities, then one
    target per motor in ``f_mot``), which a ``step`` request's ``action`` takes.
    """
    from gymnasium import spaces

    observation_space = spaces.Dict({
        k: spaces.Box(-np.inf, np.inf, np.shape(v), np.float64) for k, v in observation.items()
    })
    n_motors = int(np.size(observation.get("f_mot", ())))
    return PolicyContext.for_trial(
        spec, dt, observation_space=observation_space,
        action_space=spaces.Box(-1.0, 1.0, (6 + n_motors,), np.float32),
        plan=station_plan(spec, reset_reply, observation), targets_to_action=TargetCommand, station=station,
    )  # fmt: skip


def station_plan(
    spec: TrialSpec, reset_reply: Mapping[str, Any], observation: Mapping[str, Any]
) -> Any:
    """The nominal prehensile move of this trial (``workers.sim.plan``), built on this node.

    From the controller's ``plan_inputs`` when it reports them (the emulator
    does: they are its env's), else from where the produce was placed and the
    catalog's size of it.
    """
    import math

    from workers.sim.catalog import get_object
    from workers.sim.plan import PlanOptions, make_plan
    from workers.sim.settings import DEFAULT_DURATION_S

    inputs = reset_reply.get("plan_inputs")
    if inputs:
        return make_plan(
            inputs["object_pos"], inputs["half_extents"], start_pose=inputs["start_pose"],
            table_z=float(inputs["table_z"]), duration_s=float(inputs["duration_s"]),
            options=PlanOptions.from_mapping(inputs.get("options")),
            object_yaw_rad=float(inputs.get("object_yaw_rad", 0.0)),
        )  # fmt: skip
    placement = reset_reply["placement"]
    obj = get_object(spec.object, spec.object_overrides or None)
    return make_plan(
        placement["position_m"], obj.resting_half_extents_m,
        start_pose=np.asarray(observation["g_pos"], dtype=float),
        table_z=float(placement.get("table_z_m", 0.0)),
        duration_s=float(spec.sim.get("duration_s", DEFAULT_DURATION_S)),
        options=PlanOptions.from_mapping(spec.sim.get("plan")),
        object_yaw_rad=math.radians(float(placement.get("yaw_deg", 0.0))),
    )  # fmt: skip


def encode_command(action: Any) -> dict[str, Any]:
    """The ``step`` request fields for a policy's return value."""
    if action is None:
        return {"action": None}
    if isinstance(action, TargetCommand):
        return {"targets": action.to_list()}
    return {"action": [float(v) for v in np.asarray(action, dtype=float).ravel()]}
