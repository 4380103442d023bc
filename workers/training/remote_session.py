"""The session of an rl job running as a Ray task: every call goes to the scheduler's sink.

The sink (``orchestrator.run.training_session.TrainingSink``, a Ray actor on the
scheduler's node) owns the artifact store and the SQLite store; this side holds
only its handle, so a job runs on any node of the cluster. ``checkpoint`` waits
for the sink's answer (the checkpoint is durable when it returns); curve points
are sent without waiting (actor calls from one caller arrive in order) and
``flush`` waits for the last of them. ``keep_best`` (the model of a new best
evaluation) waits too, like ``checkpoint``. ``resume`` is asked of the sink when the
task starts, so a task that Ray retries after its worker died resumes from the
newest checkpoint, not from the one that existed when it was first submitted.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

from workers.training.rl import BestModel, Checkpoint, RLJob, SessionBase, check_finite

STOP_POLL_S = 1.0  # stop_requested() asks the sink at most this often


class RemoteSession(SessionBase):
    """A :class:`~workers.training.rl.TrainingSession` talking to a sink actor."""

    def __init__(self, job: RLJob, sink: Any) -> None:
        import ray

        last = ray.get(sink.resume.remote(job.key))
        super().__init__(job, Checkpoint(*last) if last is not None else None)
        self._ray = ray
        self._sink = sink
        self._pending: list[Any] = []
        self._stop = False
        self._polled = 0.0

    def checkpoint(self, step: int, blob: bytes) -> None:
        self._ray.get(self._sink.checkpoint.remote(self._job.key, int(step), blob))
        self.flush()

    def keep_best(self, step: int, score: float, blob: bytes) -> None:
        self._ray.get(self._sink.keep_best.remote(self._job.key, int(step), float(score), blob))

    def best(self) -> BestModel | None:
        kept = self._ray.get(self._sink.best.remote(self._job.key))
        return BestModel(*kept) if kept is not None else None

    def log(self, step: int, metrics: Mapping[str, float]) -> None:
        check_finite(self._job, step, metrics)
        values = {k: float(v) for k, v in metrics.items()}
        self._pending.append(self._sink.log.remote(self._job.key, int(step), time.time(), values))

    def flush(self) -> None:
        """Wait until every curve point sent so far is stored."""
        if self._pending:
            self._ray.get(self._pending)
            self._pending.clear()

    def stop_requested(self) -> bool:
        now = time.monotonic()
        if not self._stop and now - self._polled >= STOP_POLL_S:
            self._polled = now
            self._stop = bool(self._ray.get(self._sink.stop_requested.remote(self._job.key)))
        return self._stop


__all__ = ["RemoteSession"]
