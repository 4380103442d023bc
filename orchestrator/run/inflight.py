"""What the scheduler holds for each Ray task in flight: a batch of trials or a training job."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from orchestrator.store.sqlite import PendingTrial
    from workers.contract import TrainingJob, TrialResult


@dataclass(slots=True)
class InflightTask:
    kind: str  # "trials" | "job"
    specs: list[PendingTrial] = field(default_factory=list)
    job: TrainingJob | None = None
    station: str | None = None  # a station trial's station (it asks for that resource, no CPU)
    submitted: float = 0.0  # time.monotonic() at submission


def errored_result(spec: PendingTrial, message: str, trace: str = "") -> TrialResult:
    """An errored result for a trial the scheduler gives up on (nothing of its own to report)."""
    from workers.contract import TrialResult

    return TrialResult(spec.key, "errored", error=message, traceback=trace or message)
