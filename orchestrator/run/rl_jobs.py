"""The scheduler's side of reinforcement-learning jobs: sink actor, Ray resources, waits.

Each ``rl`` job runs as one Ray task (``orchestrator.run.tasks.train_rl``) asking for
its spec's ``resources`` (``num_cpus``, ``num_gpus``); Ray runs the jobs of a sweep
side by side as far as the cluster's resources allow. Their sessions write
through one :class:`~orchestrator.run.training_session.TrainingSink` actor started
on this (the scheduler's) node. A job that asks for more of a resource than the
whole cluster has is not submitted (Ray would hold it silently forever): it
waits, with the reason in the campaign's note (``graspcamp status``), until a
node that has it joins.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.store.artifacts import ArtifactStore
    from orchestrator.store.sqlite import Store
    from workers.contract import TrainingJob

log = logging.getLogger(__name__)

RAY_MAX_RETRIES = 3  # a dead worker: Ray reruns the task, which resumes from its checkpoint


def job_resources(job: TrainingJob) -> tuple[float, float]:
    """(cpus, gpus) of an rl job."""
    resources = dict(job.params.get("resources") or {})
    return float(resources.get("cpus", 1)), float(resources.get("gpus", 0.0))


class RLJobs:
    """Submits rl jobs and relays stops; one per scheduler run."""

    def __init__(self, ray: Any, store: Store, artifacts: ArtifactStore, campaign: str) -> None:
        self.ray = ray
        self.store = store
        self.artifacts = artifacts
        self.campaign = campaign
        self._sink: Any = None
        self.waiting: dict[str, str] = {}  # job key -> why it is not submitted

    def sink(self) -> Any:
        """The sink actor, started on this node at the first rl job."""
        if self._sink is None:
            from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

            from orchestrator.run.training_session import TrainingSink

            here = self.ray.get_runtime_context().get_node_id()
            actor = self.ray.remote(TrainingSink).options(
                num_cpus=0, max_restarts=-1, max_task_retries=-1,
                scheduling_strategy=NodeAffinitySchedulingStrategy(node_id=here, soft=False),
            )  # fmt: skip
            from orchestrator.store.job_curves import job_policies

            tensorboard = self.store.layout.tensorboard_dir(self.campaign)
            self._sink = actor.remote(
                str(self.artifacts.root), str(self.store.path), str(tensorboard),
                job_policies(self.store, self.campaign),
            )  # fmt: skip
        return self._sink

    def unfit(self, job: TrainingJob, cluster: dict[str, float]) -> str | None:
        """Why the cluster can never run ``job`` as it is now (None: it fits)."""
        cpus, gpus = job_resources(job)
        have_gpus, have_cpus = float(cluster.get("GPU", 0.0)), float(cluster.get("CPU", 0.0))
        if gpus > have_gpus:
            return (
                f"training job {job.key} ({job.policy_type}) needs {gpus:g} GPU(s); "
                f"the cluster has {have_gpus:g}: it waits for a node with a GPU"
            )
        if cpus > have_cpus:
            return (
                f"training job {job.key} ({job.policy_type}) needs {cpus:g} CPUs; "
                f"the cluster has {have_cpus:g}: it waits for more nodes"
            )
        return None

    def submit(self, job: TrainingJob, cluster: dict[str, float]) -> Any | None:
        """The task's ref, or None when the job must wait (``waiting`` says why)."""
        from orchestrator.run.cluster import rl_remote

        reason = self.unfit(job, cluster)
        if reason is not None:
            if self.waiting.get(job.key) != reason:
                self.store.set_job_state(job.key, "waiting", error=reason)
            self.waiting[job.key] = reason
            return None
        self.waiting.pop(job.key, None)
        cpus, gpus = job_resources(job)
        opts: dict[str, Any] = {"num_cpus": cpus, "max_retries": RAY_MAX_RETRIES, "retry_exceptions": False}
        if gpus:
            opts["num_gpus"] = gpus
        return rl_remote().options(**opts).remote(job, self.sink())

    def request_stop(self, keys: Iterable[str]) -> None:
        keys = list(keys)
        if keys and self._sink is not None:
            self._sink.request_stop.remote(keys)

    def note(self) -> str | None:
        return "; ".join(sorted(set(self.waiting.values()))) or None

    def close(self) -> None:
        if self._sink is not None:
            try:
                self.ray.kill(self._sink)
            except Exception:  # Ray already shut down
                log.debug("could not kill the training sink", exc_info=True)
            self._sink = None
