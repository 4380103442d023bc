"""The operator console: what ``graspcamp station attach NAME`` runs.

For every trial of the station it shows the next trial (the produce and where
to place it; the policy label only if the spec unblinds it), waits for the
operator to confirm the reset, lets the trial run, then asks for the two scores
of seed 000's Table II (0-4, fractions allowed) and an optional note. Input and
output go through an :class:`OperatorIO`, so tests drive the console with
scripted lines and the CLI with the terminal.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from workers.errors import WorkerError
from workers.stations.desk import NAMESPACE, OperatorDesk, desk_actor_name, join_ray

# Seed 000, Table II: the operator's two continuous 0-4 scales.
PREHENSILE_SCALE = (
    (4, "complete prehensile move"),
    (3, "slips close to the landing"),
    (2, "slips mid-way"),
    (1, "slips right after lift-off"),
    (0, "robotic hand fails to clutch, action aborted"),
)
QUALITY_SCALE = (
    (4, "no visible modifications"),
    (3, "small, localized, light marks"),
    (2, "mid-sized, spread marks"),
    (1, "bruises, small tears in skin"),
    (0, "heavy bruises, spread marks and tears in skin"),
)
CONFIRM = ("y", "yes")
DETACH = ("q", "quit", "detach")
ESTOP = ("s", "stop")
INTERRUPTED = "\x00interrupted"
"""What ``ask`` returns when ``cancelled()`` fired while the operator was being asked."""


class OperatorIO(Protocol):
    """The console's terminal.

    ``ask`` returns a line, None at end of input, or ``INTERRUPTED`` once ``cancelled()``
    (polled while waiting) is true. ``estop_pressed`` waits up to ``timeout_s`` for the
    emergency stop (``s`` + Enter, while a trial runs) and takes only that: any other
    line typed ahead stays for the next ``ask``.
    """

    def show(self, text: str) -> None: ...

    def ask(self, prompt: str, cancelled: Callable[[], bool] = ...) -> str | None: ...

    def estop_pressed(self, timeout_s: float) -> bool: ...


@dataclass
class ScriptedIO:
    """An ``OperatorIO`` fed from a list of lines, recording everything shown.

    ``keys`` are what the operator types while a trial runs (one per ``poll``).
    """

    lines: Iterable[str]
    shown: list[str] = field(default_factory=list)
    keys: list[str] = field(default_factory=list)
    _it: Iterator[str] | None = None

    def show(self, text: str) -> None:
        self.shown.append(text)

    def ask(self, prompt: str, cancelled: Callable[[], bool] = lambda: False) -> str | None:
        self.shown.append(prompt)
        if cancelled():
            return INTERRUPTED
        if self._it is None:
            self._it = iter(self.lines)
        return next(self._it, None)

    def estop_pressed(self, timeout_s: float) -> bool:
        if self.keys and self.keys[0].strip().lower() in ESTOP:
            self.keys.pop(0)
            return True
        time.sleep(min(timeout_s, 0.05))
        return False

    @property
    def transcript(self) -> str:
        return "\n".join(self.shown)


ATTACH_WAIT_S = 10.0
DETACH_DRAIN_S = 2.0


def _live_desk(name: str) -> bool:
    """Whether a desk called ``name`` exists and answers (and is not detaching)."""
    import ray
    from ray.exceptions import GetTimeoutError, RayActorError

    try:
        actor = ray.get_actor(name, namespace=NAMESPACE)
    except ValueError:
        return False
    try:
        state: Any = ray.get(actor.ping.remote(), timeout=5)
    except (GetTimeoutError, RayActorError):
        return False
    return not state.get("closed")


class ConsoleError(WorkerError):
    """The console cannot attach (another console is attached, Ray is unreachable)."""


def parse_score(text: str) -> float | None:
    """A 0-4 score from ``3``, ``3.5`` or ``3,5``; None if it is not one."""
    try:
        value = float(text.strip().replace(",", "."))
    except ValueError:
        return None
    return value if math.isfinite(value) and 0.0 <= value <= 4.0 else None


class OperatorConsole:
    """One operator at one station; ``run`` serves requests until told to stop.

    Args:
        station: station name.
        io: where prompts go and answers come from.
        operator: the operator's name, stored with the scores.
        ray_address: the cluster to attach to (None: the one already initialised,
            or ``auto``).
    """

    def __init__(
        self, station: str, io: OperatorIO, *, operator: str = "", ray_address: str | None = None
    ) -> None:
        self.station = station
        self.io = io
        self.operator = operator
        self.ray_address = ray_address
        self.scored = 0
        self._actor: Any = None

    # ------------------------------------------------------------- attach
    def attach(self) -> None:
        """Connect to Ray and register ``operator:<station>``; fails if one is attached."""
        import ray
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        join_ray(self.ray_address)
        name = desk_actor_name(self.station)
        actor_cls: Any = ray.remote(OperatorDesk)
        # The desk lives on the console's own node (a driver always has one): placed by
        # Ray, it lands on some CPU node (even with a soft affinity, measured on Ray 2.61),
        # and a link cut to that unrelated machine would take the operator's desk with it.
        here = NodeAffinitySchedulingStrategy(ray.get_runtime_context().get_node_id(), soft=False)
        # A console that just detached keeps its name for a moment: wait for it, but
        # refuse to take over from a console that is alive.
        deadline = time.monotonic() + ATTACH_WAIT_S
        while True:
            if _live_desk(name):
                raise ConsoleError(
                    f"an operator console is already attached to station {self.station!r}",
                    hint="detach it first (Ctrl-C in that console)",
                )
            try:
                actor = actor_cls.options(
                    name=name, namespace=NAMESPACE, num_cpus=0, max_concurrency=16, scheduling_strategy=here
                ).remote(self.station, self.operator)
                break
            except ValueError as e:  # the name is still taken by the departing console
                if time.monotonic() > deadline:
                    raise ConsoleError(
                        f"station {self.station!r}: the previous console's desk is still registered",
                        hint="try again in a few seconds",
                    ) from e
                time.sleep(0.2)
        ray.get(actor.ping.remote())
        self._actor = actor

    @property
    def attached(self) -> bool:
        """True while this console's desk is registered."""
        return self._actor is not None

    def detach(self) -> None:
        """Tell waiting trials at once, then remove the actor."""
        import ray

        actor, self._actor = self._actor, None
        if actor is None:
            return
        try:
            ray.get(actor.detach.remote(), timeout=5)
            # Let waiting trials read "detached" before the actor goes (they would
            # see it die otherwise: the same outcome, a vaguer message).
            deadline = time.monotonic() + DETACH_DRAIN_S
            while ray.get(actor.waiting.remote(), timeout=5) and time.monotonic() < deadline:
                time.sleep(0.02)
            time.sleep(0.05)
        finally:
            ray.kill(actor)

    # ---------------------------------------------------------------- run
    def run(
        self,
        *,
        max_trials: int | None = None,
        stop: Callable[[], bool] = lambda: False,
    ) -> int:
        """Serve requests until ``max_trials`` are scored, input ends or ``stop()``.

        Returns the number of trials scored.
        """
        import ray
        from ray.exceptions import RayActorError

        self.attach()
        try:
            self.io.show(
                f"Attached to station {self.station}. Waiting for trials "
                "(answer q at a reset prompt, or Ctrl-C, to detach)."
            )
            while max_trials is None or self.scored < max_trials:
                if stop():
                    break
                self._offer_estop()
                try:
                    request = ray.get(self._actor.next_request.remote(0.2 if self._running else 0.5))
                except RayActorError as e:
                    raise ConsoleError(
                        f"the operator desk of station {self.station!r} died",
                        hint="attach again; trials that were waiting are re-queued",
                    ) from e
                if request is None:
                    continue
                if not self._serve(request):
                    break
        finally:
            self.detach()
        self.io.show(f"Detached from station {self.station} ({self.scored} trials scored).")
        return self.scored

    _running: str | None = None  # the trial confirmed last, until its run ends

    def _offer_estop(self) -> None:
        """While a confirmed trial runs: an emergency stop on ``s`` + Enter."""
        import ray

        if self._running is None:
            return
        if self.io.estop_pressed(0.3):
            ray.get(self._actor.emergency_stop.remote(self._running))
            self.io.show(f"  EMERGENCY STOP sent for trial {self._running[:12]}: the robot stops; "
                         "the trial goes back to the queue and is not counted.")  # fmt: skip
            self._running = None

    def _serve(self, request: Mapping[str, Any]) -> bool:
        """Handle one request; False when the operator detaches."""
        import ray

        kind = request.get("kind")
        if kind == "notice":
            self.io.show(f"  NOTE: {request['text']}")
            self._running = None
            return True
        self._running = None
        rid = int(request["id"])

        def withdrawn() -> bool:
            return bool(ray.get(self._actor.withdrawn.remote(rid)))

        if kind == "reset":
            answer = self._ask_reset(request, withdrawn)
        elif kind == "score":
            answer = self._ask_scores(request, withdrawn)
        else:
            answer = {"error": f"unknown request kind {kind!r}"}
        if answer is None:
            return False
        if answer.get("interrupted"):
            notice = ray.get(self._actor.pending_notice.remote())
            self.io.show(f"  NOTE: {notice or 'that trial was withdrawn; nothing was recorded.'}")
            self._post(rid, {})  # collect the withdrawal
            return True
        if kind == "reset":
            self._running = str(request["key"])
        withdrawn_reason = self._post(rid, answer)
        if withdrawn_reason:
            self._running = None
            ray.get(self._actor.pending_notice.remote())  # the same news, told just below
        if withdrawn_reason:
            self.io.show(f"  That trial was withdrawn ({withdrawn_reason}); nothing was recorded.")
        elif kind == "score":
            self.scored += 1
            self.io.show("  Scores sent.")
        return True

    def _post(self, rid: int, answer: Mapping[str, Any]) -> str | None:
        import ray

        result: str | None = ray.get(self._actor.answer.remote(rid, dict(answer)))
        return result

    def _ask_reset(
        self, request: Mapping[str, Any], withdrawn: Callable[[], bool]
    ) -> dict[str, Any] | None:
        placement = request["placement"]
        lines = [
            "",
            f"Next trial {str(request['key'])[:12]} (campaign {request['campaign']})",
            f"  Place: {request['object']}",
            f"  Where: {placement['instructions']}",
        ]
        if request.get("blinded", True):
            lines.append("  Policy: (blinded)")
        else:
            lines.append(f"  Policy: {request.get('policy')} ({request.get('policy_type')})")
            lines.append(
                f"  Block: {request.get('block')}, trained on: {request.get('trained_on') or '-'},"
                f" condition: {request.get('condition')}"
            )
        self.io.show("\n".join(lines))
        while True:
            reply = self.io.ask("Reset done and workspace clear? [y = run the trial / q = detach] ", withdrawn)
            if reply == INTERRUPTED:
                return {"interrupted": True}
            if reply is None or reply.strip().lower() in DETACH:
                return None
            if reply.strip().lower() in CONFIRM:
                self.io.show("  Running... (s + Enter: emergency stop)")
                return {"confirmed": True, "at": time.time()}
            self.io.show("  Please answer y (run) or q (detach).")

    def _ask_scores(
        self, request: Mapping[str, Any], withdrawn: Callable[[], bool]
    ) -> dict[str, Any] | None:
        self.io.show(
            f"Trial {str(request['key'])[:12]} finished after {float(request.get('duration_s', 0)):.1f} s."
        )
        prehensile = self._ask_score("Prehensile move", PREHENSILE_SCALE, withdrawn)
        if prehensile is None or prehensile == INTERRUPTED:
            return {"interrupted": True} if prehensile == INTERRUPTED else None
        quality = self._ask_score(f"Quality of the {request['object']}", QUALITY_SCALE, withdrawn)
        if quality is None or quality == INTERRUPTED:
            return {"interrupted": True} if quality == INTERRUPTED else None
        note = self.io.ask("Note (optional, Enter to skip): ")
        note = (note or "").strip() or None
        return {"prehensile": prehensile, "quality": quality, "note": note, "operator": self.operator}

    def _ask_score(
        self, title: str, scale: Iterable[tuple[int, str]], withdrawn: Callable[[], bool]
    ) -> float | str | None:
        self.io.show(f"  {title}, 0-4 (fractions allowed):")
        self.io.show("\n".join(f"    {value} - {text}" for value, text in scale))
        while True:
            reply = self.io.ask(f"  {title} score: ", withdrawn)
            if reply is None or reply == INTERRUPTED:
                return reply
            value = parse_score(reply)
            if value is not None:
                return value
            self.io.show(f"  {reply.strip()!r} is not a score: enter a number from 0 to 4, e.g. 3.5")
