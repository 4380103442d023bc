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
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from typing import Any

from orchestrator.run.tasks import STARTED_NAMESPACE, STARTED_PREFIX

log = logging.getLogger(__name__)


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

        hit, unstarted = [], []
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


def _key(ref: Any) -> str:
    return f"{STARTED_PREFIX}{ref.task_id().hex()}"
