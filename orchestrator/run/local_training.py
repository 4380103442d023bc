"""A campaign's training jobs run in this process, in dependency order (``graspcamp train``).

Artifacts already in the store are only tagged with the campaign; an ``rl`` job
checkpoints into the artifact store as it learns (:class:`DurableSession`), so a
killed ``graspcamp train`` resumes where it was.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from orchestrator.run.training_session import DurableSession
from orchestrator.store.artifacts import ArtifactStore, order_jobs
from workers.contract import TrainingJob
from workers.trial import run_training_job

Progress = Callable[[TrainingJob, str, float], None]
"""``progress(job, state, seconds)`` with state ``cached`` or ``done``."""


def run_jobs_in_process(
    jobs: Sequence[TrainingJob],
    store: ArtifactStore,
    campaign: str | None,
    progress: Progress | None = None,
) -> dict[str, int]:
    """Run every job whose artifact is missing, in dependency order, in this process.

    Existing artifacts are never recomputed (only tagged with ``campaign``).

    Returns:
        ``{"ran": n, "cached": m}``.
    """
    counts = {"ran": 0, "cached": 0}
    for job in order_jobs(jobs, store):
        t0 = time.perf_counter()
        if store.has(job.key):
            if campaign:
                store.tag(job.key, campaign)
            counts["cached"] += 1
            if progress:
                progress(job, "cached", time.perf_counter() - t0)
            continue
        inputs = {dep: store.get(dep) for dep in job.depends_on}
        session = None
        if job.kind == "rl":  # checkpoints into the store: a killed `graspcamp train` resumes
            from workers.training.jobs import rl_job

            session = DurableSession(rl_job(job), store)
        data = run_training_job(job, inputs, session)
        store.put(
            job.key, data, kind=job.kind, object=job.object, policy_type=job.policy_type,
            campaign=campaign,
        )
        counts["ran"] += 1
        if progress:
            progress(job, "done", time.perf_counter() - t0)
    return counts
