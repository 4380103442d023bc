"""The service's campaign queue: which submitted campaigns run now, and in what order.

The queue itself is durable: it is the ``campaigns`` table (state ``queued``
waits, ``running`` runs), so a restarted service picks up exactly where the last
one stopped, and the scheduler's exact resume makes sure no trial is lost or
recorded twice.

Policy:
- Up to ``slots()`` campaigns run at once, each in its own thread calling
  ``scheduler.run_campaign``. The default slot count follows the Ray cluster: one
  campaign per 2 CPUs (at least one), re-read at every dispatch, so workers that
  join make room for more.
- The next campaign to start is the queued one with the highest priority; among
  equal priorities, the one whose owner has the fewest campaigns running, then
  the owner served longest ago (round robin: one user's burst of submissions
  does not starve the others), then the oldest.
- Running campaigns share the cluster fairly because each keeps the same bounded
  window of Ray tasks in flight and Ray serves tasks in submission order.
- A queued campaign of strictly higher priority than a running one, with every
  slot taken, preempts the lowest-priority running campaign: it is asked to stop
  (in-flight trials finish and are recorded) and goes back to ``queued``.
"""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import sqlite3
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from orchestrator.store.sqlite import CampaignRecord, Store

log = logging.getLogger("graspcamp.queue")

CPUS_PER_SLOT = 2

# Which campaigns the service owns: those submitted to it (table service_submissions,
# made by the store's migrations). A campaign that a local `graspcamp run` created
# lives in the same store, and the queue leaves it alone.


def register_submission(conn: sqlite3.Connection, campaign: str) -> None:
    """Mark ``campaign`` as the service's (inside the transaction that creates it)."""
    conn.execute(
        "INSERT INTO service_submissions (campaign, submitted_at) VALUES (?, ?)", (campaign, time.time())
    )


def managed_campaigns(store: Store) -> set[str]:
    """Names of the campaigns submitted to the service."""
    with store.read() as conn:
        return {row[0] for row in conn.execute("SELECT campaign FROM service_submissions")}


class RunCampaign(Protocol):
    """``orchestrator.run.scheduler.run_campaign``'s signature."""

    def __call__(
        self,
        store: Store,
        name: str,
        *,
        ray_address: str | None = ...,
        on_progress: Callable[[Mapping[str, Any]], None] | None = ...,
        stop: threading.Event | None = ...,
    ) -> Any: ...


@dataclass
class _Run:
    name: str
    owner: str
    priority: int
    stop: threading.Event = field(default_factory=threading.Event)
    thread: threading.Thread | None = None
    # Why we asked it to stop: "cancel", "preempt" or "shutdown" (None: it ran to its end).
    reason: str | None = None


def ray_slots() -> int:
    """One campaign per ``CPUS_PER_SLOT`` CPUs of the connected Ray cluster, at least one."""
    import ray

    cpus = float(ray.cluster_resources().get("CPU", 0.0))
    return max(1, int(cpus // CPUS_PER_SLOT))


class CampaignQueue:
    """Runs queued campaigns of the store in threads; see the module docstring.

    Args:
        store: the shared store (thread-safe).
        run: the scheduler's ``run_campaign`` (injectable for tests of the policy).
        ray_address: passed to every ``run``.
        slots: how many campaigns may run now; default ``ray_slots``.
        poll_s: how often the dispatcher looks at the store without being woken.
    """

    def __init__(
        self,
        store: Store,
        run: RunCampaign,
        *,
        ray_address: str | None = None,
        slots: Callable[[], int] = ray_slots,
        poll_s: float = 1.0,
    ) -> None:
        self.store = store
        self._run_fn = run
        self.ray_address = ray_address
        self._slots = slots
        self._poll_s = poll_s
        self._runs: dict[str, _Run] = {}
        self._cond = threading.Condition()
        self._closing = False
        self._dispatcher: threading.Thread | None = None
        self._retry_at: dict[str, float] = {}
        self._served: dict[str, float] = {}  # owner -> when a campaign of theirs last started

    # ------------------------------------------------------------------ control
    def start(self) -> None:
        """Re-queue what the last service left running, then start dispatching."""
        self._recover()
        self._dispatcher = threading.Thread(target=self._loop, name="graspcamp-queue", daemon=True)
        self._dispatcher.start()

    def wake(self) -> None:
        """Look at the queue now (after a submission, a resume, a finished run)."""
        with self._cond:
            self._cond.notify_all()

    def cancel(self, name: str) -> int:
        """Cancel a campaign: its unfinished trials become cancelled; a running one stops."""
        cancelled = self.store.cancel_campaign(name)
        with self._cond:
            run = self._runs.get(name)
            if run is not None:
                run.reason = "cancel"
                run.stop.set()
            self._cond.notify_all()
        return cancelled

    def resume(self, name: str) -> None:
        """Queue a stopped or cancelled campaign again; it continues where it stopped."""
        with self._cond:
            if name in self._runs:
                return
            self.store.reopen(name)
            self.store.set_campaign_state(name, "queued")
            self.store.add_event(name, "queued", "resumed through the service")
            self._cond.notify_all()

    def shutdown(self, timeout_s: float = 60.0) -> None:
        """Stop every run (in-flight trials finish and are recorded) and leave them queued."""
        with self._cond:
            self._closing = True
            runs = list(self._runs.values())
            for run in runs:
                if run.reason is None:
                    run.reason = "shutdown"
                run.stop.set()
            self._cond.notify_all()
        deadline = time.monotonic() + timeout_s
        for run in runs:
            if run.thread is not None:
                run.thread.join(max(0.0, deadline - time.monotonic()))
        if self._dispatcher is not None:
            self._dispatcher.join(max(0.0, deadline - time.monotonic()))

    # ------------------------------------------------------------------ queries
    def running(self) -> list[str]:
        with self._cond:
            return sorted(self._runs)

    def slots(self) -> int:
        """How many campaigns may run at once right now."""
        return self._slots()

    def order(self) -> list[str]:
        """Queued campaign names in the order they would start."""
        with self._cond:
            return [r.name for r in self._ordered(self._queued())]

    # ----------------------------------------------------------------- internals
    def _recover(self) -> None:
        """Campaigns a dead service left ``running`` go back to ``queued``."""
        host = socket.gethostname()
        ours = managed_campaigns(self.store)
        for record in self.store.campaigns(states=["running"]):
            if record.name not in ours:
                continue  # a local `graspcamp run`: `graspcamp resume` is its owner's call
            runner = record.runner or ""
            runner_host, _, rest = runner.partition(":")
            pid = rest.partition(":")[0]  # runner is host:pid:thread
            # The previous service on this host is gone: its lease need not age out.
            if runner and runner_host == host and pid.isdigit() and not _alive(int(pid)):
                self.store.release_runner(record.name, runner)
            self.store.set_campaign_state(record.name, "queued")
            self.store.add_event(record.name, "queued", "re-queued after a service restart")

    def _queued(self) -> list[CampaignRecord]:
        now = time.monotonic()
        ours = managed_campaigns(self.store)
        return [
            r
            for r in self.store.campaigns(states=["queued"])
            if r.name in ours and r.name not in self._runs and self._retry_at.get(r.name, 0.0) <= now
        ]

    def _ordered(self, queued: list[CampaignRecord]) -> list[CampaignRecord]:
        """Start order (greedy: each pick counts as running and served for the next)."""
        counts: dict[str, int] = {}
        for run in self._runs.values():
            counts[run.owner] = counts.get(run.owner, 0) + 1
        served = dict(self._served)
        pending = list(queued)
        out: list[CampaignRecord] = []
        while pending:
            best = min(pending, key=lambda r: (
                -r.priority, counts.get(r.owner, 0), served.get(r.owner, -1.0), r.created_at, r.name,
            ))  # fmt: skip
            pending.remove(best)
            counts[best.owner] = counts.get(best.owner, 0) + 1
            served[best.owner] = time.monotonic() + len(out)  # later than anyone served so far
            out.append(best)
        return out

    def _loop(self) -> None:
        while True:
            with self._cond:
                if self._closing:
                    return
                try:
                    self._dispatch()
                except Exception:  # a store hiccup must not kill the dispatcher
                    log.exception("queue dispatch failed; retrying")
                self._cond.wait(self._poll_s)

    def _dispatch(self) -> None:
        queued = self._ordered(self._queued())
        if not queued:
            return
        free = self._slots() - len(self._runs)
        for record in queued[: max(0, free)]:
            self._start(record)
        if free > 0:
            return
        # Every slot is taken: a strictly more urgent campaign preempts the least urgent run.
        stopping = any(r.reason == "preempt" for r in self._runs.values())
        victims = [r for r in self._runs.values() if r.reason is None]
        if stopping or not victims:
            return
        victim = min(victims, key=lambda r: r.priority)
        if queued[0].priority > victim.priority:
            victim.reason = "preempt"
            victim.stop.set()
            self.store.add_event(
                victim.name, "preempted", f"stopping for {queued[0].name!r} (priority {queued[0].priority})"
            )

    def _start(self, record: CampaignRecord) -> None:
        run = _Run(record.name, record.owner, record.priority)
        run.thread = threading.Thread(
            target=self._execute, args=(run,), name=f"campaign-{record.name}", daemon=True
        )
        self._runs[record.name] = run
        self._served[record.owner] = time.monotonic()
        self.store.add_event(record.name, "started", f"started by the service for {record.owner}")
        run.thread.start()

    def _execute(self, run: _Run) -> None:
        from orchestrator.store.sqlite import CampaignBusyError

        retry_in = 0.0
        try:
            self._run_fn(self.store, run.name, ray_address=self.ray_address, stop=run.stop)
        except CampaignBusyError as e:
            # Another live process holds the campaign; try again once its lease may have aged.
            retry_in = 5.0
            log.warning("%s", e)
        except Exception as e:
            log.exception("campaign %s failed", run.name)
            with contextlib.suppress(Exception):
                self.store.set_campaign_state(run.name, "stopped", note=f"service: {e}")
                self.store.add_event(run.name, "error", f"the run failed: {type(e).__name__}: {e}")
        finally:
            self._finish(run, retry_in)

    def _finish(self, run: _Run, retry_in: float) -> None:
        with self._cond:
            self._runs.pop(run.name, None)
            record = self.store.find_campaign(run.name)
            unfinished = record is not None and record.state not in ("done", "cancelled")
            if unfinished and (run.reason in ("preempt", "shutdown") or retry_in):
                self.store.set_campaign_state(run.name, "queued")
            if retry_in:
                self._retry_at[run.name] = time.monotonic() + retry_in
            self._cond.notify_all()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
