"""The context a policy gets on a station, shaped like the sim's.

In sim, ``policy.reset`` receives ``{"spec", "env", "plan", "dt"}`` and policies
call ``context["env"].targets_to_action(g_pos_target, f_mot_target)``. On a
station there is no env in this process, so ``env`` is a :class:`StationEnvView`:
its ``targets_to_action`` returns a :class:`TargetCommand`, which the driver
sends as a Cartesian wrist target plus motor targets (what a real arm controller
takes); the controller turns it into motion at its own, current state. A policy
that returns a plain action vector has it sent as is.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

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


class StationEnvView:
    """What policies use of ``env`` in sim, answered from the station's data.

    Attributes:
        dt: control period (s).
        object_pose: the object's world pose at the start of the trial (7).
        station: station name.
    """

    def __init__(self, station: str, dt: float, object_pose: Sequence[float] | None) -> None:
        self.station = station
        self.dt = dt
        self.object_pose = None if object_pose is None else np.asarray(object_pose, dtype=float)

    def targets_to_action(self, g_pos_target: Sequence[float], f_mot_target: Sequence[float]) -> TargetCommand:
        return TargetCommand(g_pos_target, f_mot_target)


def station_context(
    spec: TrialSpec,
    station: str,
    dt: float,
    observation: Mapping[str, Any],
    reset_reply: Mapping[str, Any],
) -> dict[str, Any]:
    """``policy.reset``'s argument for a station trial: the sim's keys, plus station data."""
    pose = reset_reply.get("object_pose")
    context: dict[str, Any] = {
        "spec": spec, "env": StationEnvView(station, dt, pose), "dt": dt, "station": station,
        "plan": station_plan(spec, reset_reply, observation),
        "observation": dict(observation), "placement": reset_reply.get("placement"),
        "object_pose": None if pose is None else np.asarray(pose, dtype=float),
    }  # fmt: skip
    return context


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
    from workers.sim.plan import DEFAULT_DURATION_S, PlanOptions, make_plan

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
