"""A campaign's training jobs during one scheduler run: what exists, what may start, who waits.

Artifacts live in the ``ArtifactStore`` (content-keyed, shared by campaigns); an
artifact that exists is never recomputed. Each artifact this run needs is
``ray.put`` once (or is the output of the job's own task) and every task that
needs it gets the same ``ObjectRef``. Trials whose fit is not there yet wait
here; the others start at once. A job that fails is retried ``retries`` times;
then it fails for good, with every job downstream of it and every trial that
needs one of them.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.store.artifacts import ArtifactStore
    from orchestrator.store.sqlite import PendingTrial, Store
    from workers.contract import TrainingJob

# (trial, error message, traceback) of a trial that cannot run because of its training
Failure = tuple["PendingTrial", str, str]


class TrainingGraph:
    """Training state of one run (driver side; not thread-safe, one run owns it)."""

    def __init__(self, ray: Any, store: Store, campaign: str, artifacts: ArtifactStore, *, retries: int) -> None:
        self.ray = ray
        self.store = store
        self.campaign = campaign
        self.artifacts = artifacts
        self.retries = retries
        self.jobs: dict[str, TrainingJob] = {}  # artifacts still to make
        self.running: set[str] = set()
        self.attempts: dict[str, int] = {}
        self.refs: dict[str, Any] = {}
        self.blocked: dict[str, list[PendingTrial]] = {}

    def load(self) -> None:
        """Read the campaign's jobs; those whose artifact exists are done (and tagged)."""
        from workers.contract import TrainingJob

        for row in self.store.jobs(self.campaign):
            data = json.loads(row["job_json"])
            job = TrainingJob(**{**data, "depends_on": tuple(data["depends_on"])})
            if self.artifacts.has(job.key):  # cached by an earlier run or another campaign
                self.artifacts.tag(job.key, self.campaign)
                if row["state"] != "done":
                    self.store.set_job_state(job.key, "done")
            else:
                self.jobs[job.key] = job

    def ref(self, key: str) -> Any | None:
        """The artifact's ObjectRef, putting it into Ray once; None while it does not exist."""
        if key not in self.refs and self.artifacts.has(key):
            self.refs[key] = self.ray.put(self.artifacts.get(key))
        return self.refs.get(key)

    def admit(self, spec: PendingTrial) -> str | None:
        """None: the trial may run now. "blocked": it waits for its fit here. Else why it cannot run."""
        key = spec.training_key
        if not key or self.ref(key) is not None:
            return None
        if key not in self.jobs:
            return f"artifact {key!r} is missing and no training job of the campaign makes it"
        self.blocked.setdefault(key, []).append(spec)
        return "blocked"

    @property
    def waiting(self) -> bool:
        """Trials wait on jobs that may still finish."""
        return bool(self.blocked) and bool(self.jobs)

    def startable(self) -> Iterator[tuple[TrainingJob, list[Any]]]:
        """Jobs whose inputs all exist and that are not running, with their input refs."""
        for job in list(self.jobs.values()):
            if job.key in self.running:
                continue
            deps = [self.ref(d) for d in job.depends_on]
            if all(d is not None for d in deps):
                yield job, deps

    def unreachable(self) -> list[Failure]:
        """Fail jobs whose inputs no job makes (nothing to retry); returns the trials lost."""
        lost: list[Failure] = []
        for job in list(self.jobs.values()):
            missing = [d for d in job.depends_on if d not in self.jobs and self.ref(d) is None]
            if missing:
                self.attempts[job.key] = self.retries
                lost += self.failed(job, f"its input {missing[0]!r} is missing and no job makes it", "")
        return lost

    def started(self, job: TrainingJob) -> None:
        self.running.add(job.key)
        self.store.set_job_state(job.key, "running")

    def abandoned(self, job: TrainingJob) -> None:
        """The run stops with the job in flight: it is pending again."""
        self.running.discard(job.key)
        self.store.set_job_state(job.key, "pending")

    def finished(self, job: TrainingJob, ref: Any, data: bytes) -> list[PendingTrial]:
        """Store the artifact durably; returns the trials that may run now.

        ``ref``: the task's output when it is ``data`` itself (else None: put on demand).
        """
        self.artifacts.put(
            job.key, data, kind=job.kind, object=job.object, policy_type=job.policy_type,
            campaign=self.campaign,
        )  # fmt: skip
        if ref is not None:  # the task's output already lives in the object store
            self.refs[job.key] = ref
        self.running.discard(job.key)
        self.jobs.pop(job.key, None)
        self.store.set_job_state(job.key, "done")
        return self.blocked.pop(job.key, [])

    def failed(self, job: TrainingJob, message: str, trace: str) -> list[Failure]:
        """Count a failure; returns the trials that fail with the job (none while it is retried)."""
        self.running.discard(job.key)
        attempts = self.attempts.get(job.key, 0) + 1
        self.attempts[job.key] = attempts
        self.store.set_job_state(job.key, "errored", error=message, traceback=trace)
        if attempts <= self.retries:
            return []
        self.jobs.pop(job.key, None)
        self.store.add_event(self.campaign, "job_failed", f"training job {job.key} ({job.kind}) failed: {message}")
        why = f"training job {job.key} ({job.kind}) failed: {message}"
        lost: list[Failure] = [(s, why, trace) for s in self.blocked.pop(job.key, [])]
        for other in list(self.jobs.values()):  # everything downstream fails too
            if job.key in other.depends_on and other.key in self.jobs:
                self.attempts[other.key] = self.retries
                lost += self.failed(other, f"its input {job.key} ({job.kind}) failed", "")
        return lost
