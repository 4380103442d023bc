"""Where an rl job's checkpoints and curve go: the artifact store and the SQLite store.

:class:`DurableSession` is the :class:`~workers.training.rl.TrainingSession` of a job
run in this process (``graspcamp train``): each checkpoint is written atomically
into the ``ArtifactStore`` under the job's key before ``checkpoint`` returns, each
curve point into the store's ``job_curves``, the model of each new best evaluation
beside the checkpoints (``keep_best``), and ``resume`` is the newest intact
checkpoint an earlier (killed) attempt left.

:class:`TrainingSink` does the same for jobs running as Ray tasks anywhere in the
cluster: the scheduler starts one per run as a Ray actor pinned to its own node
(where the artifact store and the SQLite file live), and each task's
:class:`~workers.training.remote_session.RemoteSession` calls it. A graceful stop
of the run is passed to the trainers through it (``request_stop``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from workers.training.rl import BestModel, Checkpoint, RLJob, SessionBase, check_finite

if TYPE_CHECKING:
    from orchestrator.store.artifacts import ArtifactStore
    from orchestrator.store.sqlite import Store


class DurableSession(SessionBase):
    """An in-process session backed by the artifact store (and the store, for the curve)."""

    def __init__(
        self,
        job: RLJob,
        artifacts: ArtifactStore,
        store: Store | None = None,
        stop: Callable[[], bool] | None = None,
    ) -> None:
        last = artifacts.latest_checkpoint(job.key)
        super().__init__(job, Checkpoint(*last) if last is not None else None)
        self._artifacts = artifacts
        self._store = store
        self._stop = stop

    def checkpoint(self, step: int, blob: bytes) -> None:
        self._artifacts.put_checkpoint(self._job.key, step, blob)

    def keep_best(self, step: int, score: float, blob: bytes) -> None:
        self._artifacts.put_best(self._job.key, step, score, blob)

    def best(self) -> BestModel | None:
        kept = self._artifacts.best_model(self._job.key)
        return BestModel(*kept) if kept is not None else None

    def log(self, step: int, metrics: Mapping[str, float]) -> None:
        check_finite(self._job, step, metrics)
        if self._store is not None:
            from orchestrator.store.job_curves import add_point

            add_point(self._store, self._job.key, step, metrics)

    def stop_requested(self) -> bool:
        return bool(self._stop and self._stop())


class TrainingSink:
    """The scheduler's actor that makes remote jobs' checkpoints and curves durable.

    Args:
        artifacts_root: the ``ArtifactStore`` directory.
        store_path: the SQLite store file.
        tensorboard_root: where the campaign's TensorBoard runs go (None: none written).
        labels: job key -> the policy variants it trains (the TensorBoard run names).
    """

    def __init__(
        self,
        artifacts_root: str,
        store_path: str,
        tensorboard_root: str | None = None,
        labels: Mapping[str, list[str]] | None = None,
    ) -> None:
        from orchestrator.store.artifacts import ArtifactStore
        from orchestrator.store.sqlite import Store

        self.artifacts = ArtifactStore(Path(artifacts_root))
        self.store = Store(Path(store_path))
        self.tensorboard = Path(tensorboard_root) if tensorboard_root else None
        self.labels = {k: list(v) for k, v in (labels or {}).items()}
        self.stopping: set[str] = set()

    def resume(self, key: str) -> tuple[int, bytes] | None:
        """The newest intact checkpoint of job ``key`` (a retried task asks again)."""
        return self.artifacts.latest_checkpoint(key)

    def checkpoint(self, key: str, step: int, blob: bytes) -> int:
        """Durable once this returns; returns the step."""
        self.artifacts.put_checkpoint(key, step, blob)
        return step

    def keep_best(self, key: str, step: int, score: float, blob: bytes) -> int:
        """The model of job ``key``'s new best evaluation, durable once this returns."""
        self.artifacts.put_best(key, step, score, blob)
        return step

    def best(self, key: str) -> tuple[int, float, bytes] | None:
        return self.artifacts.best_model(key)

    def log(self, key: str, step: int, at: float, metrics: Mapping[str, float]) -> None:
        from orchestrator.store.job_curves import add_point

        add_point(self.store, key, step, metrics, at=at)
        if self.tensorboard is not None:
            from orchestrator.run.tensorboard_logs import append_point

            for label in self.labels.get(key, [key]):
                append_point(self.tensorboard, label, key, {"step": step, "at": at, **metrics})

    def request_stop(self, keys: Iterable[str]) -> None:
        self.stopping.update(keys)

    def stop_requested(self, key: str) -> bool:
        return key in self.stopping

    def ping(self) -> float:
        return time.time()


__all__ = ["DurableSession", "TrainingSink"]
