"""Trials in flight on a node Ray declared dead are re-run once, by the scheduler.

Why the scheduler and not Ray: when a node's link goes down, the driver's RPC to
the worker there stays open (TCP keeps retransmitting), so Ray neither fails nor
retries the task when it declares the node dead. If the link comes back, the cut
node's worker delivers its result over the healed connection: the trial is not
re-run, and nothing runs it while its node is gone (measured with
``tests/orchestrator/test_partition.py`` before this module existed: Ray declared
the node dead after 4 s, the link came back, and the trial in flight at the cut
had run once, its result carried back from the dead node).

So every trial task notes where it started (``tasks._note_started``: task id ->
node id in the GCS key-value store). When a node leaves the alive set, the
scheduler cancels the tasks that started there, forgets their refs and re-queues
their trials as interrupted (no attempt counted, not a failed grasp): each runs
again exactly once, on another node or on that one when it rejoins. A late reply
from the cut node resolves a ref nobody waits for any more.

Tasks not started anywhere are taken back as well (cancelled, re-queued): one may be
queued for a lease on the dead node's raylet, which, when the link heals, can still
run it before it learns that it is dead (seen once in CI: a trial ran there, then
ran again after the restart). ``NodeLossRecovery`` is the scheduler's half of this.
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from orchestrator.run.inflight import InflightTask, errored_result
from orchestrator.run.stations_gate import StationGate, station_resource
from orchestrator.run.tasks import STARTED_NAMESPACE, STARTED_PREFIX

if TYPE_CHECKING:
    from orchestrator.store.sqlite import Store
    from workers.contract import TrialResult

log = logging.getLogger(__name__)

STATION_GONE_S = 10.0  # a station resource missing this long: its in-flight trial is lost
MAX_NODE_LOSSES = 3  # a trial whose node dies under it this often errors (it may be the cause)


class NodeLoss:
    """Which in-flight tasks ran on a node that has just been declared dead."""

    def __init__(self, ray: Any) -> None:
        self.ray = ray
        self._alive: set[str] | None = None
        self.dead: dict[str, str] = {}  # node id -> its address, every node seen to die

    def newly_dead(self) -> set[str]:
        """Node ids alive at the previous call and dead (or gone) now; empty on a GCS hiccup."""
        try:
            nodes = self.ray.nodes()
        except Exception:  # a GCS hiccup: look again at the next poll
            log.debug("ray.nodes() failed", exc_info=True)
            return set()
        alive = {n["NodeID"] for n in nodes if n.get("Alive")}
        before, self._alive = self._alive, alive
        gone = (before or set()) - alive
        for n in nodes:
            if n["NodeID"] in gone:
                self.dead[n["NodeID"]] = str(n.get("NodeManagerAddress") or "")
        return gone

    def started_on(self, refs: Iterable[Any], nodes: set[str]) -> tuple[list[Any], list[Any]]:
        """Of ``refs``: those whose task last started on one of ``nodes``, and those not started.

        A task not started anywhere may be waiting for a lease on the dead node's raylet:
        when a cut link heals, that raylet can grant it before it learns it is dead, and
        the trial would run there once more before its re-run. The scheduler cancels those
        too (nothing has run; cancelling a queued task only takes it off the queue).
        """
        from ray.experimental.internal_kv import _internal_kv_get

        hit: list[Any] = []
        unstarted: list[Any] = []
        for ref in refs:
            try:
                node = _internal_kv_get(_key(ref), namespace=STARTED_NAMESPACE)
            except Exception:  # unknown: leave this task to Ray
                log.debug("reading where a task started failed", exc_info=True)
                continue
            if node is None:
                unstarted.append(ref)
            elif node.decode() in nodes:
                hit.append(ref)
        return hit, unstarted

    def forget(self, ref: Any) -> None:
        """Drop the note of a task that is over (collected, cancelled or given up)."""
        from ray.experimental.internal_kv import _internal_kv_del

        try:
            _internal_kv_del(_key(ref), namespace=STARTED_NAMESPACE)
        except Exception:  # a stale note costs a few bytes in the GCS, nothing else
            log.debug("forgetting a task's start note failed", exc_info=True)


class NodeLossRecovery:
    """The scheduler's part that acts on lost nodes (mixed into its campaign run).

    Reads and changes the run's tasks in flight and its results; needs the attributes
    declared here.
    """

    ray: Any
    store: Store
    name: str
    inflight: dict[Any, InflightTask]
    results: list[TrialResult]
    gate: StationGate
    node_loss: NodeLoss
    losses: dict[str, int]
    cluster: dict[str, float]
    _gone: dict[str, float]

    def _drop_orphaned_station_tasks(self, resources: dict[str, float]) -> None:
        """A station node that died takes its resource along: Ray would hold the retry forever.

        After ``STATION_GONE_S`` without the resource, the trial is interrupted (re-queued,
        no attempt counted) and waits, like every other trial of that station, for a node
        that offers it again.
        """
        from workers.contract import TrialResult

        now = time.monotonic()
        for ref, task in list(self.inflight.items()):
            if task.station is None or resources.get(station_resource(task.station)):
                self._gone.pop(task.station or "", None)
                continue
            since = self._gone.setdefault(task.station, now)
            if now - since < STATION_GONE_S:
                continue
            self.ray.cancel(ref, force=True)
            del self.inflight[ref]
            self.node_loss.forget(ref)
            reason = f"station {task.station}: its node left the cluster mid-trial"
            self.gate.lost(task.station, reason)
            self.results += [TrialResult(s.key, "interrupted", error=reason) for s in task.specs]
            self.store.add_event(self.name, "station_lost", reason)

    def _requeue_tasks_of_dead_nodes(self) -> None:
        """Trials in flight on a node Ray just declared dead run again (see ``node_loss``)."""
        from workers.contract import TrialResult

        dead = self.node_loss.newly_dead()
        if not dead:
            return
        self.gate.nodes_died()
        trial_refs = [ref for ref, task in self.inflight.items() if task.kind == "trials"]
        where = ", ".join(sorted(self.node_loss.dead[n] or n[:12] for n in dead))
        lost, unstarted = self.node_loss.started_on(trial_refs, dead)
        # A station trial dispatched but not started yet waits for a resource that left
        # with the node: it goes back to pending now, like the station's other trials.
        gone = [
            ref for ref in unstarted
            if (station := self.inflight[ref].station) and not self.cluster.get(station_resource(station))
        ]  # fmt: skip
        # A CPU task not started may be queued on the dead node's raylet, which can still
        # run it when a cut heals: taken back (nothing ran), it runs once, elsewhere. One
        # that started on a live node between its start and its note is interrupted by
        # the cancel and runs again (recorded once). A station task whose resource is
        # still there cannot be queued on the dead node, so it is left alone: a cancel
        # could stop its robot mid-motion.
        for ref in [r for r in unstarted if r not in gone and self.inflight[r].station is None]:
            task = self.inflight.pop(ref)
            with contextlib.suppress(Exception):
                self.ray.cancel(ref, force=False)
            self.node_loss.forget(ref)
            reason = f"re-dispatched: {where} died before it started"
            self.results += [TrialResult(s.key, "interrupted", error=reason) for s in task.specs]
        for ref in [*lost, *gone]:
            task = self.inflight.pop(ref)
            with contextlib.suppress(Exception):  # its worker is out of reach: best effort
                self.ray.cancel(ref, force=True)
            self.node_loss.forget(ref)
            self._interrupt(task, f"its node {where} was declared dead mid-trial")
            self.store.add_event(
                self.name, "node_lost", f"{len(task.specs)} trial(s) in flight on {where} re-queued"
            )

    def _interrupt(self, task: InflightTask, reason: str) -> None:
        """Re-queue a task's trials without counting an attempt (a node's loss, not theirs)."""
        from workers.contract import TrialResult

        if task.station:
            self.gate.lost(task.station, reason)
        for s in task.specs:
            self.losses[s.key] = self.losses.get(s.key, 0) + 1
            if self.losses[s.key] > MAX_NODE_LOSSES:
                self.results.append(errored_result(s, f"{MAX_NODE_LOSSES + 1} nodes lost under it: {reason}"))
            else:
                self.results.append(TrialResult(s.key, "interrupted", error=reason))


def _key(ref: Any) -> str:
    return f"{STARTED_PREFIX}{ref.task_id().hex()}"
