"""The operator desk: how a station trial and the operator's console talk.

``graspcamp station attach NAME`` registers a named Ray actor ``operator:NAME``
(namespace ``graspcamp``) whose lifetime is the console's: the console exiting
(or crashing) removes it, and the scheduler's ``station_ready`` then holds the
station's trials. The actor is a mailbox. A trial on the station node posts a
request (``reset``: place this produce there and confirm; ``score``: rate what
you saw) and waits for the answer; the console takes requests one at a time,
asks the operator and posts the answer. A trial that gives up (its station was
lost while waiting) withdraws its request.

Besides requests, the desk carries notices for the operator (a trial withdrawn
while it ran or while its prompt was open: shown within ``POLL_S``) and the
emergency stop: while a trial runs, the console may ask for it, and the trial's
step loop sees it within ``ESTOP_POLL_S`` and aborts safely (re-queued, not counted).

Blinding happens here, on the trial side, before anything leaves the station
node: a blinded request carries no policy, block, trained-on object or
condition, so no console can show them.
"""

from __future__ import annotations

import itertools
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

from workers.stations.protocol import OperatorDetachedError, OperatorStopError, Placement

if TYPE_CHECKING:
    from workers.contract import TrialSpec

NAMESPACE = "graspcamp"
POLL_S = 0.5
ESTOP_POLL_S = 0.1


def desk_actor_name(station: str) -> str:
    return f"operator:{station}"


def join_ray(address: str | None) -> bool:
    """Connect this process to the Ray cluster at ``address`` (``auto``/None: the local one).

    Returns True if it connected here (the caller shuts down), False if Ray was
    already initialised. An explicit address is checked with a plain TCP
    connection first, because ``ray.init`` retries an unreachable one for minutes.

    Raises:
        StationConfigError: nothing answers at the address.
    """
    import socket

    import ray

    from workers.stations.protocol import StationConfigError

    if ray.is_initialized():
        return False
    target = address or "auto"
    hint = "pass --ray-address HOST:PORT of the head node (`ray status` on the head shows it)"
    if target != "auto":
        host, _, port = target.rpartition(":")
        try:
            socket.create_connection((host.strip("[]") or "127.0.0.1", int(port)), timeout=3).close()
        except (OSError, ValueError) as e:
            raise StationConfigError(f"no Ray cluster answers at {target}: {e}", hint=hint) from e
    try:
        ray.init(address=target, namespace=NAMESPACE, log_to_driver=False, configure_logging=False)
    except (ConnectionError, RuntimeError, ValueError) as e:
        raise StationConfigError(f"cannot join the Ray cluster at {target}: {e}", hint=hint) from e
    return True


class OperatorDesk:
    """The mailbox actor between station trials and one operator console.

    Run it as a threaded Ray actor (``max_concurrency`` > 1): trials block in
    ``wait_answer`` while the console blocks in ``next_request``.
    """

    def __init__(self, station: str, operator: str = "") -> None:
        self.station = station
        self.operator = operator
        self.attached_at = time.time()
        self._cond = threading.Condition()
        self._ids = itertools.count(1)
        self._queue: deque[int] = deque()
        self._requests: dict[int, dict[str, Any]] = {}
        self._answers: dict[int, dict[str, Any]] = {}
        self._withdrawn: dict[int, str] = {}
        self._closed = False
        self._waiting = 0  # trials blocked in wait_answer
        self._notices: deque[str] = deque()
        self._running: str | None = None  # key of the trial whose robot moves now
        self._estop: set[str] = set()  # keys whose run the operator stopped (until it ends)

    def ping(self) -> dict[str, Any]:
        """Who is attached, how many requests wait and the oldest of them, ``asking``
        (``{"kind": "reset" | "score", "key", "campaign", "asked_at"}`` or None)."""
        with self._cond:
            oldest = self._requests[self._queue[0]] if self._queue else None
            asking = {k: oldest.get(k) for k in ("kind", "key", "campaign", "asked_at")} if oldest else None
            return {
                "station": self.station, "operator": self.operator, "attached_at": self.attached_at,
                "pending": len(self._queue), "closed": self._closed, "running": self._running,
                "asking": asking,
            }  # fmt: skip

    # ----------------------------------------------------------- trial side
    def submit(self, request: Mapping[str, Any]) -> int:
        """Post a request; returns its id, or 0 if the console has detached."""
        with self._cond:
            if self._closed:
                return 0
            rid = next(self._ids)
            self._requests[rid] = {**request, "id": rid, "asked_at": time.time()}
            self._queue.append(rid)
            self._cond.notify_all()
            return rid

    def wait_answer(self, rid: int, timeout_s: float) -> dict[str, Any] | None:
        """The answer to ``rid``, or None if none came within ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            self._waiting += 1
            try:
                while rid not in self._answers:
                    if self._closed:
                        return {"detached": True}
                    left = deadline - time.monotonic()
                    if left <= 0:
                        return None
                    self._cond.wait(left)
                self._requests.pop(rid, None)
                return self._answers.pop(rid)
            finally:
                self._waiting -= 1

    def withdraw(self, rid: int, reason: str) -> None:
        """The trial no longer needs the answer (its station was lost)."""
        with self._cond:
            if rid in self._requests:
                request = self._requests.pop(rid)
                self._withdrawn[rid] = reason
                if rid in self._queue:
                    self._queue.remove(rid)
                key = str(request.get("key", "?"))[:12]
                self._notices.append(f"Trial {key} was withdrawn ({reason}): it goes back to the queue.")
                self._cond.notify_all()

    def run_started(self, key: str) -> None:
        """The robot of the confirmed trial ``key`` moves now."""
        with self._cond:
            self._running = key

    def run_ended(self, key: str, withdrawn: str | None = None) -> None:
        """The run of ``key`` is over; ``withdrawn`` says why it was cut short, if it was."""
        with self._cond:
            if self._running == key:
                self._running = None
            self._estop.discard(key)  # a re-queued trial keeps its key: its next run is new
            if withdrawn is not None:
                self._notices.append(
                    f"Trial {key[:12]} was withdrawn while it ran ({withdrawn}): it goes back to "
                    "the queue, nothing was recorded."
                )
            self._cond.notify_all()

    def estop_requested(self, key: str) -> bool:
        """Whether the operator asked to stop the run of ``key`` (the trial polls this)."""
        with self._cond:
            return key in self._estop

    # --------------------------------------------------------- console side
    def next_request(self, timeout_s: float) -> dict[str, Any] | None:
        """A notice (``{"kind": "notice", "text"}``) first, else the oldest unanswered
        request, or None within ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while not self._queue and not self._notices:
                left = deadline - time.monotonic()
                if left <= 0 or self._closed:
                    return None
                self._cond.wait(left)
            if self._notices:
                return {"kind": "notice", "text": self._notices.popleft()}
            return dict(self._requests[self._queue[0]])

    def withdrawn(self, rid: int) -> bool:
        """Whether request ``rid`` was withdrawn (a console polls this while it asks)."""
        with self._cond:
            return rid in self._withdrawn

    def pending_notice(self) -> str | None:
        """The oldest notice, taken (a console polls this while its prompt is open)."""
        with self._cond:
            return self._notices.popleft() if self._notices else None

    def emergency_stop(self, key: str) -> None:
        """Stop the run of ``key`` (now, or at its first step if it has not started yet)."""
        with self._cond:
            self._estop.add(key)
            self._cond.notify_all()

    def answer(self, rid: int, answer: Mapping[str, Any]) -> str | None:
        """Answer ``rid``; returns the withdrawal reason if the trial withdrew it, else None."""
        with self._cond:
            if rid in self._withdrawn:
                return self._withdrawn.pop(rid)
            if rid not in self._requests:
                return "unknown request"
            if rid in self._queue:
                self._queue.remove(rid)
            self._answers[rid] = dict(answer)
            self._cond.notify_all()
            return None

    def detach(self) -> None:
        """The console is leaving: waiting trials are told at once."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    def waiting(self) -> int:
        """How many trials are still blocked in ``wait_answer``."""
        with self._cond:
            return self._waiting


def trial_view(spec: TrialSpec, placement: Placement, station: str) -> dict[str, Any]:
    """What the console may know about the next trial (blinded unless the spec says not)."""
    view: dict[str, Any] = {
        "station": station, "key": spec.key, "campaign": spec.campaign, "object": spec.object,
        "placement": placement.to_dict(), "blinded": is_blinded(spec),
    }  # fmt: skip
    if not view["blinded"]:
        view |= {
            "policy": spec.policy, "policy_type": spec.policy_type, "block": spec.block,
            "trained_on": spec.trained_on, "condition": spec.condition_label,
        }  # fmt: skip
    return view


def is_blinded(spec: TrialSpec) -> bool:
    """Blinded unless the spec's ``operator.blinded`` is explicitly false."""
    return spec.operator.get("blinded", True) is not False


class OperatorLink:
    """The trial side of the desk: post a request and wait, watching the station.

    Args:
        station: station name (the actor is ``operator:<station>``).

    Raises:
        OperatorDetachedError: no console is attached to the station.
    """

    def __init__(self, station: str) -> None:
        import ray

        self.station = station
        self._estop_ref: Any = None  # the one estop_requested call in flight
        self._estop_at = 0.0
        try:
            self._actor = ray.get_actor(desk_actor_name(station), namespace=NAMESPACE)
        except ValueError as e:
            raise OperatorDetachedError(
                f"no operator is attached to station {station!r}",
                hint=f"run `graspcamp station attach {station}`; the trial is re-queued",
            ) from e

    def run_started(self, key: str) -> None:
        import ray

        ray.get(self._actor.run_started.remote(key))
        self._estop_ref, self._estop_at = None, 0.0

    def run_ended(self, key: str, withdrawn: str | None = None) -> None:
        """Best effort: a console that went away needs no notice."""
        import ray

        try:
            ray.get(self._actor.run_ended.remote(key, withdrawn), timeout=5)
        except Exception:
            return

    def check_estop(self, key: str) -> None:
        """Raise ``OperatorStopError`` once the operator asked to stop ``key``'s run.

        Called on every control step: it asks the desk at most every ``ESTOP_POLL_S``,
        with one call in flight and never waited for, so the step loop keeps its pace.
        """
        import ray

        ref = self._estop_ref
        if ref is not None:
            ready, _ = ray.wait([ref], timeout=0)
            if not ready:
                return
            self._estop_ref = None
            if ray.get(ref):
                raise OperatorStopError(f"the operator of station {self.station!r} stopped the run")
        now = time.monotonic()
        if now - self._estop_at >= ESTOP_POLL_S:
            self._estop_at = now
            self._estop_ref = self._actor.estop_requested.remote(key)

    def ask(self, request: Mapping[str, Any], alive: Callable[[], None] = lambda: None) -> dict[str, Any]:
        """Post ``request`` and block until the operator answers.

        ``alive`` is called between polls; if it raises (the station was lost while
        the operator was being asked), the request is withdrawn and the error raised.
        """
        import ray
        from ray.exceptions import RayActorError

        try:
            rid: Any = ray.get(self._actor.submit.remote(dict(request)))
            if not rid:
                raise OperatorDetachedError(f"the operator of station {self.station!r} detached")
            while True:
                try:
                    alive()
                except BaseException as e:
                    self._actor.withdraw.remote(rid, str(e))
                    raise
                answer = ray.get(self._actor.wait_answer.remote(rid, POLL_S))
                if answer is None:
                    continue
                if answer.get("detached"):
                    raise OperatorDetachedError(f"the operator of station {self.station!r} detached")
                return dict(answer)
        except RayActorError as e:
            raise OperatorDetachedError(
                f"the operator console of station {self.station!r} went away",
                hint="re-attach with `graspcamp station attach`; the trial is re-queued",
            ) from e
