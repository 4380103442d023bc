"""The JSON the service answers, as pydantic models: the OpenAPI document's response schemas.

The routes build plain dicts (the store's rows, ``Progress.to_dict()``); FastAPI checks
each against its model on the way out, so a field that changes type here or there
fails a test instead of surprising a client. Row models (trials, nodes, artifacts)
allow extra keys: the store decides its columns, and a new one should reach the
client without a change here.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class _Answer(BaseModel):
    model_config = ConfigDict(extra="forbid")


class _Row(BaseModel):
    model_config = ConfigDict(extra="allow")


class ErrorAnswer(BaseModel):
    """Every refusal: ``detail`` says what and where; ``issues`` lists each problem of a spec."""

    detail: str | list[dict[str, Any]] = Field(
        description="The message (a list of located problems for a malformed query parameter)."
    )
    issues: list[str] | None = Field(None, description="Every located problem of a refused spec.")


class Health(_Answer):
    status: Literal["ok"]
    version: str


class TrainingJobProgress(_Answer):
    """A reinforcement-learning job of the campaign (``orchestrator.store.job_curves``)."""

    job: str
    policy: str | None
    policy_type: str | None
    state: str
    timesteps: int
    total_timesteps: int | None
    mean_return: float | None
    success_rate: float | None
    steps_per_s: float | None
    eta_s: float | None
    error: str | None


class StationWait(_Row):
    station: str
    reason: str


class CampaignSummary(_Answer):
    """Counts of trials per state plus who, how urgent, and where the campaign stands."""

    campaign: str
    total: int
    pending: int
    running: int
    done: int
    errored: int
    cancelled: int
    training: list[TrainingJobProgress]
    state: str = Field(description="queued, running, stopped, done, cancelled or imported")
    owner: str
    priority: int
    note: str | None = Field(description="Why something waits, in words.")
    waiting: list[StationWait] = Field(description="Per station, why its trials wait.")
    spec_hash: str
    created_at: float
    started_at: float | None
    finished_at: float | None
    position: int | None = Field(None, description="Place in the queue (1 starts next); queued only.")


class ListedCampaign(CampaignSummary):
    service: bool = Field(description="Submitted to this service (so resumable through it).")


class CampaignList(_Answer):
    campaigns: list[ListedCampaign]


class PolicyProgress(_Answer):
    policy: str
    total: int
    done: int
    successes: int
    errored: int
    success_rate: float | None


class CampaignEvent(_Answer):
    id: int
    at: float
    kind: str
    message: str
    data: dict[str, Any]


class CampaignSnapshot(CampaignSummary):
    """The summary plus the live view's snapshot: the data of each server-sent event."""

    rate: float = Field(description="Trials finished per second, over the last seconds.")
    eta_s: float | None
    elapsed_s: float
    policies: list[PolicyProgress]
    training_states: dict[str, int] = Field(description="Training jobs of every kind per state.")


class CampaignProgress(CampaignSnapshot):
    """The snapshot plus the newest 20 events."""

    events: list[CampaignEvent]
    service: bool = Field(description="Submitted to this service (so resumable through it).")


class ReportFiles(_Answer):
    campaign: str
    files: list[str]


class _Outcomes(_Row):
    """A trial's outcome columns (null until it has run), shared by the list and the detail."""

    success: bool | None
    prehensile_score: float | None
    quality_score: float | None
    peak_force_n: float | None
    lift_height_m: float | None
    duration_s: float | None
    slip_time_s: float | None
    grasped_weight_g: float | None


class TrialRow(_Outcomes):
    """One trial as ``results export`` writes it; outcomes are null until it has run."""

    key: str
    campaign: str
    block: str
    policy: str
    trained_on: str | None
    object: str
    condition: str
    seed: int | None
    state: str
    attempts: int
    extras: str | None = Field(description="The backend's extra outcomes, as JSON text.")
    error: str | None


class TrialPage(_Answer):
    campaign: str
    total: int = Field(description="Trials that match the filters (all pages).")
    offset: int
    limit: int
    trials: list[TrialRow]


class TrialDetail(_Outcomes):
    """Every column of one trial; ``mcap_path`` is absolute."""

    key: str
    campaign: str
    ord: int
    block: str
    policy: str
    policy_type: str | None
    trained_on: str | None
    object: str
    condition: str
    condition_values: dict[str, Any]
    seed: int | None
    backend: str | None
    training_key: str | None
    spec_json: str | None
    state: str
    attempts: int
    node: str | None
    started_at: float | None
    finished_at: float | None
    wall_s: float | None
    extras: dict[str, Any]
    mcap_path: str | None
    error: str | None
    traceback: str | None
    source: str


class WorkerNode(_Row):
    node: str
    address: str
    alive: bool
    head: bool
    cpus: float
    cpus_free: float | None
    stations: list[str]
    labels: dict[str, str]


class WorkerList(_Answer):
    workers: list[WorkerNode]


class ArtifactEntry(_Row):
    key: str
    kind: str
    object: str | None
    policy_type: str | None
    size: int
    sha256: str
    created: float
    campaigns: list[str]
    provenance: dict[str, Any]


class ArtifactList(_Answer):
    artifacts: list[ArtifactEntry]


# ------------------------------------------------------------- the web view's routes


class Me(_Answer):
    name: str
    admin: bool


class QueueState(_Answer):
    slots: int = Field(description="Campaigns that may run at once now.")
    running: int
    order: list[str] = Field(description="Queued campaigns this token may see, in start order.")


class CampaignCells(_Row):
    """The report's JSON contract (``results.report.report_json``) plus its counts and notes."""

    campaign: str
    group_by: list[str]
    cells: list[dict[str, Any]]
    comparisons: list[dict[str, Any]]
    transfer: list[dict[str, Any]]
    training: list[dict[str, Any]]
    reference: dict[str, Any] | None
    provenance: dict[str, Any]
    done: int
    errored: int
    unfinished: int
    notes: list[str]
    alpha: float
    correction: str


class TrainingJob(_Row):
    """One training job with its live figures (null while unknown) and thinned learning curve."""

    job: str
    kind: str
    policy_type: str | None
    object: str | None
    policies: list[str]
    state: str
    attempts: int
    error: str | None
    curve: list[dict[str, Any]]
    curve_points: int


class CampaignTraining(_Answer):
    campaign: str
    jobs: list[TrainingJob]


class StationRow(_Row):
    """A station: its agent's driver, readiness and operator, and what waits for it."""

    station: str
    ready: bool
    running: list[dict[str, Any]]
    pending: int
    waiting: list[dict[str, Any]]


class StationList(_Answer):
    stations: list[StationRow]
    error: str | None = Field(description="Why the agents could not be listed, if they could not.")
