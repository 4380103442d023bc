"""``tcp-v1``: the driver for a controller that speaks the graspcamp station protocol.

The station emulator speaks it; so would a small bridge in front of a real arm.
Options (``--driver-opt key=value`` on ``graspcamp worker start``):

- ``host`` (default ``127.0.0.1``) and ``port`` (required): the controller.
- ``connect_timeout_s`` (2): how long to wait for a connection.
- ``reply_timeout_s`` (2): a command unanswered this long means the station is lost.
- ``lease_wait_s`` (30): how long to wait while another client holds the lease.
"""

from __future__ import annotations

import contextlib
import os
import socket
from collections.abc import Mapping
from types import TracebackType
from typing import TYPE_CHECKING, Any

from workers.errors import StationLostError, did_you_mean
from workers.sim.settings import DEFAULT_DURATION_S
from workers.stations.faults import TYPE_NAMES
from workers.stations.lease import StationLease
from workers.stations.protocol import (
    Placement,
    StationConfigError,
    StationRefusedError,
    StationRun,
    StationStep,
    StepSink,
)
from workers.stations.wire import PROTOCOL_VERSION, LineSocket, WireClosed

if TYPE_CHECKING:
    from workers.contract import TrialSpec

OPTIONS: dict[str, type] = {
    "host": str,
    "port": int,
    "connect_timeout_s": float,
    "reply_timeout_s": float,
    "lease_wait_s": float,
}
DEFAULTS: dict[str, Any] = {
    "host": "127.0.0.1",
    "connect_timeout_s": 2.0,
    "reply_timeout_s": 2.0,
    "lease_wait_s": 30.0,
}
# A run never lasts longer than this many times the spec's duration (a runaway guard).
MAX_RUN_FACTOR = 3.0


def parse_options(name: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """Typed options with defaults; unknown or malformed ones raise ``StationConfigError``."""
    out = dict(DEFAULTS)
    for key, raw in options.items():
        if key not in OPTIONS:
            hint = did_you_mean(key, OPTIONS, choices="options")
            raise StationConfigError(f"station {name!r}: unknown tcp-v1 option {key!r}", hint=hint)
        try:
            out[key] = OPTIONS[key](raw)
        except (TypeError, ValueError) as e:
            raise StationConfigError(
                f"station {name!r}: option {key}={raw!r} is not {TYPE_NAMES[OPTIONS[key]]}"
            ) from e
    if "port" not in out:
        raise StationConfigError(
            f"station {name!r}: tcp-v1 needs a port", hint="pass --driver-opt port=PORT"
        )
    return out


class TcpStationDriver:
    """A ``StationDriver`` over TCP; see the module docstring for the options."""

    def __init__(self, name: str, options: Mapping[str, Any]) -> None:
        self.name = name
        self.options = parse_options(name, options)
        self._control: LineSocket | None = None
        self._lease: StationLease | None = None
        self._hello: dict[str, Any] = {}
        self._reset: dict[str, Any] = {}

    # -------------------------------------------------------------- lifecycle
    def __enter__(self) -> TcpStationDriver:
        self.connect()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc is not None:
            self.emergency_stop(f"{type(exc).__name__}: {exc}")
        self.disconnect()

    def _open(self) -> LineSocket:
        o = self.options
        try:
            conn = LineSocket.connect(o["host"], o["port"], o["connect_timeout_s"])
        except OSError as e:
            raise StationLostError(
                f"station {self.name!r}: cannot connect to {o['host']}:{o['port']}: {e}",
                hint="is the controller (or `graspcamp station emulate`) running?",
            ) from e
        conn.sock.settimeout(o["reply_timeout_s"])
        return conn

    def connect(self) -> None:
        self._control = self._open()
        hello = self._request({"op": "hello", "protocol": PROTOCOL_VERSION})
        if hello.get("protocol") != PROTOCOL_VERSION:
            raise StationConfigError(
                f"station {self.name!r} speaks protocol {hello.get('protocol')}, not {PROTOCOL_VERSION}"
            )
        self._hello = hello
        holder = f"{socket.gethostname()}:{os.getpid()}"
        lease = StationLease.acquire(
            self.name, self._control, self._open, holder=holder,
            wait_s=self.options["lease_wait_s"], on_lost=self._lease_lost,
        )  # fmt: skip
        self._lease = lease

    def disconnect(self) -> None:
        lease, self._lease = self._lease, None
        if lease is not None:
            lease.release()
        control, self._control = self._control, None
        if control is not None:
            control.close()

    def _lease_lost(self, reason: str) -> None:
        # Wake the control loop at once instead of letting it wait for a reply timeout.
        control = self._control
        if control is not None:
            with contextlib.suppress(OSError):  # already closed
                control.sock.shutdown(socket.SHUT_RDWR)

    # --------------------------------------------------------------- commands
    def _request(self, message: dict[str, Any]) -> dict[str, Any]:
        if self._lease is not None:
            self._lease.check()
            message = {**message, "lease": self._lease.token}
        if self._control is None:
            raise StationLostError(f"station {self.name!r}: not connected")
        op = message["op"]
        try:
            reply = self._control.request(message)
        except (TimeoutError, WireClosed) as e:
            if self._lease is not None:
                self._lease.check()  # a lost heartbeat is the better explanation
            raise StationLostError(f"station {self.name!r}: {op}: {e}") from e
        if reply.get("ok"):
            return reply
        code, error = reply.get("code"), reply.get("error")
        if code == "lease_lost":
            raise StationLostError(f"station {self.name!r}: lease lost during {op}: {error}")
        if code == "refused":
            raise StationRefusedError(f"station {self.name!r} refused {op}: {error}")
        raise StationRefusedError(f"station {self.name!r}: {op} failed ({code}): {error}")

    def reset(self, spec: TrialSpec) -> Placement:
        # The whole spec: a controller takes what it needs (the emulator rebuilds the sim from it).
        reply = self._request({"op": "reset", "key": spec.key, "object": spec.object, "spec": spec.to_dict()})
        self._reset = reply
        return Placement.from_dict(reply["placement"])

    def run(self, spec: TrialSpec, policy: Any, on_step: StepSink) -> StationRun:
        from workers.stations.context import encode_command, station_context

        if not self._reset:
            raise StationRefusedError(f"station {self.name!r}: run before reset")
        dt = float(self._hello["dt"])
        duration = float(spec.sim.get("duration_s", DEFAULT_DURATION_S))
        max_steps = int(MAX_RUN_FACTOR * duration / dt) + 1
        obs = _arrays(self._reset["observation"])
        pose = self._reset.get("object_pose")
        policy.reset(station_context(spec, self.name, dt, obs, self._reset))
        t, steps = 0.0, 0
        while steps < max_steps:
            fields = encode_command(policy.act(obs))
            reply = self._request({"op": "step", **fields})
            command = fields.get("targets", fields.get("action"))
            on_step(StationStep(
                t, {k: v.tolist() for k, v in obs.items()}, command, pose,
                float(reply.get("contact_force_n", 0.0)),
            ))  # fmt: skip
            steps += 1
            obs, pose, t = _arrays(reply["observation"]), reply.get("object_pose"), float(reply["t"])
            if reply.get("done"):
                break
        summary = self._request({"op": "finish"})["summary"]
        return StationRun(
            steps=steps,
            duration_s=float(summary.get("duration_s", t)),
            peak_force_n=float(summary.get("peak_force_n", 0.0)),
            lift_height_m=float(summary.get("lift_height_m", 0.0)),
            slip_time_s=summary.get("slip_time_s"),
            station_scores=summary.get("station_scores"),
            extras=dict(summary.get("extras", {})),
        )

    def check_alive(self) -> None:
        if self._lease is None:
            raise StationLostError(f"station {self.name!r}: not connected")
        self._lease.check()

    def emergency_stop(self, reason: str) -> None:
        # A fresh connection: the control one may be the thing that failed.
        try:
            conn = self._open()
        except StationLostError:
            return  # unreachable: the controller's watchdog stops the robot by itself
        try:
            conn.request({"op": "estop", "reason": reason})
        except (TimeoutError, WireClosed, OSError):
            pass  # same: the lease expiry stops it
        finally:
            conn.close()

    def probe(self) -> tuple[bool, str]:
        try:
            conn = self._open()
        except StationLostError as e:
            return False, str(e)
        try:
            status = conn.request({"op": "status"})
        except (TimeoutError, WireClosed, OSError) as e:
            return False, f"station {self.name!r} does not answer: {e}"
        finally:
            conn.close()
        if not status.get("ok"):
            return False, f"station {self.name!r}: {status.get('error')}"
        return True, "ok"


def _arrays(observation: Mapping[str, Any]) -> dict[str, Any]:
    import numpy as np

    return {k: np.asarray(v, dtype=np.float64) for k, v in observation.items()}
