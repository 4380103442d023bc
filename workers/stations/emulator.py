"""The station emulator: a robot controller on 127.0.0.1 with the MuJoCo sim behind it.

Run it as its own process (``python -m workers.stations.emulator`` or
``graspcamp station emulate``); the ``tcp-v1`` driver talks to it exactly as it
would to a bridge in front of a real arm. It grants one lease at a time, expires
a lease whose heartbeat stops (and stops the robot, as a real controller's
watchdog does), paces the sim at real time or faster, and injects the faults of
``workers.stations.faults`` on trial/step counters.

Ops (see ``workers.stations.wire`` for framing and error codes): ``hello``,
``status``, ``lease``, ``heartbeat``, ``release``, ``reset``, ``step``,
``finish``, ``estop``, plus the emulator-only ``inject`` (add a fault at run
time) and ``history`` (every lease and run, for tests of exclusivity).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import secrets
import socket
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

from workers.stations.faults import Fault, parse_fault
from workers.stations.wire import PROTOCOL_VERSION, LineSocket, WireClosed, error_reply

DEFAULT_LEASE_TTL_S = 1.0


class EmulatedRobot(Protocol):
    """What the emulator drives: a sim (or any model) stepped one control period at a time."""

    dt: float
    action_dim: int

    def reset(self, request: Mapping[str, Any]) -> dict[str, Any]:
        """Start a trial: ``{"placement", "observation", "object_pose"}``."""

    def step(self, command: Mapping[str, Any]) -> dict[str, Any]:
        """One control period for ``{"action": [...]}`` or ``{"targets": [...]}`` (None: hold).

        Returns ``{"t", "observation", "object_pose", "contact_force_n", "done"}``.
        """

    def finish(self) -> dict[str, Any]:
        """End the run: the ``StationRun`` fields as a dict."""

    def stop(self) -> None:
        """Emergency stop: hold still; the next trial needs a reset."""


class _Dropped(Exception):
    """The emulator dropped this connection on purpose (a disconnect fault)."""


class Emulator:
    """The controller: lease, watchdog, pacing, faults; one robot behind it.

    Args:
        name: station name it answers to.
        robot: the model behind it.
        pace: sim seconds per wall second (1 = real time); 0 = as fast as it runs.
        faults: faults to inject (more can be added with the ``inject`` op).
        lease_ttl_s: a lease without a heartbeat for this long expires.
        host, port: where to listen (port 0 = any free port).
    """

    def __init__(
        self,
        name: str,
        robot: EmulatedRobot,
        *,
        pace: float = 1.0,
        faults: Sequence[Fault] = (),
        lease_ttl_s: float = DEFAULT_LEASE_TTL_S,
        host: str = "127.0.0.1",
        port: int = 0,
    ) -> None:
        self.name = name
        self.robot = robot
        self.pace = pace
        self.lease_ttl_s = lease_ttl_s
        self._faults: list[Fault] = list(faults)
        self._lock = threading.RLock()  # lease, counters, faults, connections
        self._robot_lock = threading.Lock()  # one command on the robot at a time
        self._lease: dict[str, Any] | None = None
        self._history: list[dict[str, Any]] = []
        self._runs: list[dict[str, Any]] = []
        self._trial = 0
        self._step = 0
        self._run_wall0: float | None = None
        self._estopped = False
        self._events: list[dict[str, Any]] = []  # faults fired and e-stops, for logs and tests
        self._down_until = 0.0
        self._stall_until = 0.0
        self._slow: Fault | None = None
        self._delayed: dict[str, int] = {}  # op -> replies a slow fault delayed
        self._busy_refusals = 0  # lease requests refused because another client held it
        self._conns: set[LineSocket] = set()
        self._stop = threading.Event()
        self._listener = socket.create_server((host, port), reuse_port=False)
        self._listener.settimeout(0.1)
        self.address: tuple[str, int] = self._listener.getsockname()[:2]
        self._threads: list[threading.Thread] = []

    # ------------------------------------------------------------- lifecycle
    def start(self) -> Emulator:
        """Serve in background threads; returns self (use as ``with Emulator(...).start()``)."""
        for target in (self._accept_loop, self._watchdog_loop):
            t = threading.Thread(target=target, name=f"emulator-{target.__name__}", daemon=True)
            t.start()
            self._threads.append(t)
        return self

    def __enter__(self) -> Emulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._stop.set()
        self._drop_all()
        self._listener.close()
        for t in self._threads:
            t.join(timeout=2.0)

    def serve_forever(self) -> None:
        self.start()
        try:
            while not self._stop.wait(0.5):
                pass
        finally:
            self.close()

    # --------------------------------------------------------------- threads
    def _accept_loop(self) -> None:
        while not self._stop.is_set():
            try:
                sock, _ = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return  # listener closed
            if time.monotonic() < self._down_until:
                sock.close()  # rebooting: the connection is dropped at once
                continue
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            conn = LineSocket(sock, timeout_s=None)
            with self._lock:
                self._conns.add(conn)
            threading.Thread(target=self._serve, args=(conn,), daemon=True).start()

    def _watchdog_loop(self) -> None:
        while not self._stop.wait(0.02):
            with self._lock:
                lease = self._lease
                if lease and time.monotonic() - lease["beat"] > self.lease_ttl_s:
                    self._end_lease("expired")
                    self._emergency_stop()

    def _serve(self, conn: LineSocket) -> None:
        try:
            while not self._stop.is_set():
                try:
                    request = conn.recv()
                except (WireClosed, OSError):
                    return
                try:
                    reply = self._handle(request)
                except _Dropped:
                    return
                except Exception as e:  # a bug or a robot failure: answer, keep serving
                    reply = error_reply("fault", f"{type(e).__name__}: {e}")
                self._delay_reply(str(request.get("op")))
                try:
                    conn.send(reply)
                except WireClosed:
                    return
        finally:
            with self._lock:
                self._conns.discard(conn)
            conn.close()

    def _delay_reply(self, op: str) -> None:
        # A stall delays every reply (heartbeats too), as a partitioned network would.
        while (wait := self._stall_until - time.monotonic()) > 0 and not self._stop.is_set():
            time.sleep(min(wait, 0.05))
        slow = self._slow
        if slow is not None:
            with self._lock:
                self._delayed[op] = self._delayed.get(op, 0) + 1
            time.sleep(slow.seconds)

    # -------------------------------------------------------------- requests
    def _handle(self, req: Mapping[str, Any]) -> dict[str, Any]:
        op = req.get("op")
        handler: Callable[[Mapping[str, Any]], dict[str, Any]] | None = getattr(
            self, f"_op_{op}", None
        ) if isinstance(op, str) else None
        if handler is None:
            return error_reply("bad_request", f"unknown op {op!r}")
        return handler(req)

    def _op_hello(self, req: Mapping[str, Any]) -> dict[str, Any]:
        return {
            "ok": True, "station": self.name, "protocol": PROTOCOL_VERSION, "dt": self.robot.dt,
            "action_dim": self.robot.action_dim, "lease_ttl_s": self.lease_ttl_s, "pace": self.pace,
        }  # fmt: skip

    def _op_status(self, req: Mapping[str, Any]) -> dict[str, Any]:
        with self._lock:
            lease = self._lease
            return {
                "ok": True, "station": self.name, "estopped": self._estopped, "trials": self._trial,
                "lease": None if lease is None else {"holder": lease["holder"], "since": lease["since"]},
            }  # fmt: skip

    def _op_history(self, req: Mapping[str, Any]) -> dict[str, Any]:
        with self._lock:
            return {
                "ok": True, "leases": list(self._history), "runs": list(self._runs),
                "events": list(self._events),
                "delayed": dict(self._delayed), "busy_refusals": self._busy_refusals,
            }  # fmt: skip

    def _op_inject(self, req: Mapping[str, Any]) -> dict[str, Any]:
        fault = parse_fault(str(req.get("fault", "")))
        with self._lock:
            self._faults.append(fault)
        return {"ok": True, "fault": fault.describe()}

    def _op_lease(self, req: Mapping[str, Any]) -> dict[str, Any]:
        holder = str(req.get("holder", "?"))
        with self._lock:
            if self._lease is not None:
                self._busy_refusals += 1
                return error_reply("busy", f"lease held by {self._lease['holder']}")
            now = time.monotonic()
            token = secrets.token_hex(8)
            self._lease = {"token": token, "holder": holder, "beat": now, "since": time.time()}
            self._history.append(
                {"holder": holder, "token": token, "start": time.time(), "end": None, "ended": None}
            )
        return {"ok": True, "lease": token, "ttl_s": self.lease_ttl_s}

    def _op_heartbeat(self, req: Mapping[str, Any]) -> dict[str, Any]:
        with self._lock:
            lease = self._lease
            if lease is None or req.get("lease") != lease["token"]:
                return error_reply("lease_lost", "no such lease (expired or revoked)")
            lease["beat"] = time.monotonic()
        return {"ok": True}

    def _op_release(self, req: Mapping[str, Any]) -> dict[str, Any]:
        with self._lock:
            if self._holds(req):
                self._end_lease("released")
        return {"ok": True}

    def _op_estop(self, req: Mapping[str, Any]) -> dict[str, Any]:
        # Anyone may stop the robot, lease or not: that is what an e-stop is.
        with self._lock:
            self._log_event("estop", str(req.get("reason", "")))
            self._emergency_stop()
        return {"ok": True}

    def _op_reset(self, req: Mapping[str, Any]) -> dict[str, Any]:
        with self._lock:
            if not self._holds(req):
                return error_reply("lease_lost", "reset without a valid lease")
            self._trial += 1
            self._step = 0
            self._run_wall0 = None
            if (refused := self._fire("reset")) is not None:
                return refused
        with self._robot_lock:
            reply = self.robot.reset(req)
        with self._lock:
            self._estopped = False
            self._runs.append({
                "trial": self._trial, "key": req.get("key"), "holder": self._lease_holder(),
                "reset_at": time.time(), "first_step_at": None, "finished_at": None,
            })  # fmt: skip
        return {"ok": True, "trial": self._trial, **reply}

    def _op_step(self, req: Mapping[str, Any]) -> dict[str, Any]:
        with self._lock:
            if not self._holds(req):
                return error_reply("lease_lost", "step without a valid lease")
            if self._estopped:
                return error_reply("refused", "robot is emergency-stopped; reset first")
            self._step += 1
            if (refused := self._fire("step")) is not None:
                return refused
            if self._run_wall0 is None:
                self._run_wall0 = time.monotonic()
                if self._runs:
                    self._runs[-1]["first_step_at"] = time.time()
            wall0 = self._run_wall0
        with self._robot_lock:
            reply = self.robot.step(req)
        if self.pace > 0:  # real time (or a multiple): never run ahead of the wall clock
            ahead = wall0 + float(reply["t"]) / self.pace - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)
        return {"ok": True, **reply}

    def _op_finish(self, req: Mapping[str, Any]) -> dict[str, Any]:
        with self._lock:
            if not self._holds(req):
                return error_reply("lease_lost", "finish without a valid lease")
        with self._robot_lock:
            summary = self.robot.finish()
        with self._lock:
            if self._runs:
                self._runs[-1]["finished_at"] = time.time()
        return {"ok": True, "summary": summary}

    # --------------------------------------------------------------- helpers
    def _holds(self, req: Mapping[str, Any]) -> bool:
        return self._lease is not None and req.get("lease") == self._lease["token"]

    def _lease_holder(self) -> str | None:
        return None if self._lease is None else str(self._lease["holder"])

    def _end_lease(self, how: str) -> None:
        if self._lease is None:
            return
        token = self._lease["token"]
        for entry in reversed(self._history):
            if entry["token"] == token:
                entry["end"], entry["ended"] = time.time(), how
                break
        self._lease = None

    def _log_event(self, kind: str, what: str) -> None:
        """Every fault it injects and every e-stop, on stderr as it happens (and in history)."""
        event = {"at": time.time(), "kind": kind, "what": what, "trial": self._trial, "step": self._step}
        self._events.append(event)
        print(f"[emulator {self.name}] {kind}: {what} (trial {self._trial}, step {self._step})",
              file=sys.stderr, flush=True)  # fmt: skip

    def _emergency_stop(self) -> None:
        self._estopped = True
        self.robot.stop()

    def _fire(self, op: str) -> dict[str, Any] | None:
        """Fire the faults due at this op; a refusal is returned as the reply."""
        if self._slow is not None and self._slow.trial not in (0, self._trial):
            self._slow = None
        due = [f for f in self._faults if f.matches(op, self._trial, self._step)]
        for fault in due:
            self._log_event("fault", fault.describe())
            if fault.kind != "slow" or fault.trial != 0:
                self._faults.remove(fault)
            if fault.kind == "slow":
                self._slow = fault
            elif fault.kind == "refuse":
                return error_reply("refused", fault.reason or f"{op} refused")
            elif fault.kind == "stall":
                self._stall_until = time.monotonic() + fault.seconds
            elif fault.kind == "disconnect":
                self._down_until = time.monotonic() + fault.seconds
                self._end_lease("disconnect")
                self._emergency_stop()
                self._drop_all()
                raise _Dropped
        return None

    def _drop_all(self) -> None:
        with self._lock:
            conns = list(self._conns)
            self._conns.clear()
        for conn in conns:
            conn.close()


# --------------------------------------------------------------------- process
def build_robot(physics: str, *, name: str) -> EmulatedRobot:
    """The model behind the emulator (``sim``: MuJoCo via ``workers.sim``)."""
    if physics == "sim":
        from workers.stations.sim_robot import SimRobot

        return SimRobot()
    from workers.stations.protocol import StationConfigError

    raise StationConfigError(f"unknown physics {physics!r} for station {name!r}", hint="use 'sim'")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m workers.stations.emulator``: serve until SIGTERM or Ctrl-C.

    Prints one JSON line ``{"station", "host", "port"}`` once listening, so a
    parent process (a test, a script) learns the port it got.
    """
    parser = argparse.ArgumentParser(prog="python -m workers.stations.emulator")
    parser.add_argument("--name", default="emulator")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=0)
    parser.add_argument("--pace", type=float, default=1.0, help="sim s per wall s; 0 = flat out")
    parser.add_argument("--lease-ttl", type=float, default=DEFAULT_LEASE_TTL_S)
    parser.add_argument("--fault", action="append", default=[], help="KIND:key=value,...")
    parser.add_argument("--physics", default="sim")
    args = parser.parse_args(argv)
    from workers.errors import WorkerError

    try:
        emulator = serve(
            args.name, physics=args.physics, pace=args.pace, faults=args.fault,
            lease_ttl_s=args.lease_ttl, host=args.host, port=args.port,
        )  # fmt: skip
    except WorkerError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(json.dumps({"station": args.name, "host": emulator.address[0], "port": emulator.address[1]}), flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        emulator.serve_forever()
    return 0


def serve(
    name: str,
    *,
    physics: str = "sim",
    pace: float = 1.0,
    faults: Sequence[str] = (),
    lease_ttl_s: float = DEFAULT_LEASE_TTL_S,
    host: str = "127.0.0.1",
    port: int = 0,
) -> Emulator:
    """Build an emulator (not yet serving): faults parsed first, so a typo fails fast."""
    parsed = [parse_fault(f) for f in faults]
    if pace < 0:
        from workers.stations.protocol import StationConfigError

        raise StationConfigError(f"--pace {pace}: must be >= 0", hint="1 = real time, 0 = flat out")
    robot = build_robot(physics, name=name)
    return Emulator(name, robot, pace=pace, faults=parsed, lease_ttl_s=lease_ttl_s, host=host, port=port)


if __name__ == "__main__":
    sys.exit(main())
