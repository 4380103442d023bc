"""What a hardware station driver is, and the errors a station trial can end with.

A driver is a context manager. Entering it connects to the robot controller and
takes the station's lease (kept alive by a heartbeat); leaving it releases the
lease and disconnects, after an emergency stop when the block raised. In between
the runner calls ``reset`` (robot home, where the produce must go), then ``run``
(the policy closes the loop over the streamed observations), then reads the
summary. Drivers are registered in ``workers.stations.STATIONS`` and built with
``factory(name, options)``.

How a trial may end, and what the scheduler does with it:

- normally: an ``Outcome`` scored by the operator (``done``);
- ``StationLostError`` (heartbeat lost, disconnect, lease busy past the wait,
  operator detached): ``interrupted``, re-queued, never an attempt;
- ``StationRefusedError`` (the robot refused a command) or any other exception:
  ``errored``, retried as the spec's ``retries`` says, never a failed grasp.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import TracebackType
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from workers.errors import StationLostError, WorkerError

if TYPE_CHECKING:
    from workers.contract import TrialSpec


class StationRefusedError(WorkerError):
    """The robot controller refused a command (joint limit, gripper fault...).

    The trial is errored (and retried as the spec says): the robot answered, so
    the station is not lost.
    """


class StationBusyError(StationLostError):
    """The station's lease stayed held by another client past the wait."""


class OperatorDetachedError(StationLostError):
    """No operator is attached to the station, or the operator detached mid-trial."""


class OperatorStopError(StationLostError):
    """The operator pressed the emergency stop during the run: the robot stops, the
    trial is re-queued and never counted."""


class StationConfigError(WorkerError):
    """A station's driver options are wrong (unknown option, bad value)."""


@dataclass(frozen=True, slots=True)
class Placement:
    """Where the operator must put the produce before the trial starts.

    Attributes:
        object: catalog id of the produce.
        position_m: table-frame position of the object's centre (x, y, z).
        yaw_deg: rotation about the table normal.
        instructions: the sentence the operator console shows.
        table_z_m: height of the table top in the same frame.
    """

    object: str
    position_m: tuple[float, float, float]
    yaw_deg: float
    instructions: str
    table_z_m: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "object": self.object,
            "position_m": list(self.position_m),
            "yaw_deg": self.yaw_deg,
            "instructions": self.instructions,
            "table_z_m": self.table_z_m,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Placement:
        x, y, z = (float(v) for v in data["position_m"])
        return cls(
            str(data["object"]), (x, y, z), float(data["yaw_deg"]), str(data["instructions"]),
            float(data.get("table_z_m", data.get("table_z", 0.0))),
        )


@dataclass(frozen=True, slots=True)
class StationStep:
    """One control step as streamed from the station, with the command sent back.

    ``observation`` has the sim's keys (``g_pos``, ``f_prs``, ``f_mot``,
    ``obj_rel``, ``time``) as float lists; ``object_pose`` is the object's
    world pose when the station tracks it (the emulator does), else None.
    """

    t: float
    observation: Mapping[str, list[float]]
    command: list[float] | None
    object_pose: list[float] | None = None
    contact_force_n: float = 0.0


@dataclass(slots=True)
class StationRun:
    """What the robot measured during one run (the operator scores come apart).

    Attributes:
        steps: control steps executed.
        duration_s: station time from start to the end of the run.
        peak_force_n: largest total contact force seen by the taxels.
        lift_height_m: highest lift of the object above its start, when tracked.
        slip_time_s: station time of the first slip, when detected.
        station_scores: the station's own estimate of the two scales, if it has
            one (the emulator scores with the sim; a real robot has none).
        extras: anything else the station reports.
    """

    steps: int
    duration_s: float
    peak_force_n: float = 0.0
    lift_height_m: float = 0.0
    slip_time_s: float | None = None
    station_scores: dict[str, float] | None = None
    extras: dict[str, Any] = field(default_factory=dict)


StepSink = Callable[[StationStep], None]


@runtime_checkable
class StationDriver(Protocol):
    """A connection to one robot station; see the module docstring for the lifecycle."""

    name: str

    def __enter__(self) -> StationDriver: ...

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None: ...

    def connect(self) -> None:
        """Connect and take the lease (raises ``StationLostError`` if unreachable)."""

    def reset(self, spec: TrialSpec) -> Placement:
        """Bring the robot home for ``spec`` and say where the produce must go."""

    def run(self, spec: TrialSpec, policy: Any, on_step: StepSink) -> StationRun:
        """Close the loop: observations to ``policy.act``, its commands to the robot.

        ``on_step`` receives every step (the runner logs it to MCAP). Raises
        ``StationLostError`` the moment the lease or the connection is lost.
        """

    def check_alive(self) -> None:
        """Raise ``StationLostError`` if the lease or the connection was lost."""

    def emergency_stop(self, reason: str) -> None:
        """Stop the robot now; never raises (it is called while unwinding)."""

    def disconnect(self) -> None:
        """Release the lease and close the connection; idempotent."""

    def probe(self) -> tuple[bool, str]:
        """Health check without the lease: (reachable and not faulted, reason)."""


DriverFactory = Callable[[str, Mapping[str, Any]], StationDriver]
