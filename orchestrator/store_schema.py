"""The store's schema: the SQLite tables, the campaign states, and the row types it hands out.

See ``orchestrator.store`` for what each table holds; everything here is
re-exported there, with the trial states and export columns, which are defined
in ``results.records`` (one contract; ``results`` cannot import us).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    from workers.trial import TrialResult

SCHEMA_VERSION = 1

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS campaigns (
    name TEXT PRIMARY KEY, spec_hash TEXT NOT NULL, spec_yaml TEXT NOT NULL, spec_path TEXT,
    owner TEXT NOT NULL DEFAULT '', priority INTEGER NOT NULL DEFAULT 0,
    state TEXT NOT NULL DEFAULT 'queued', retries INTEGER NOT NULL DEFAULT 0,
    total INTEGER NOT NULL DEFAULT 0, created_at REAL NOT NULL, updated_at REAL NOT NULL,
    started_at REAL, finished_at REAL, runner TEXT, heartbeat_at REAL, note TEXT
);
CREATE TABLE IF NOT EXISTS trials (
    key TEXT PRIMARY KEY, campaign TEXT NOT NULL REFERENCES campaigns(name), ord INTEGER NOT NULL,
    block TEXT NOT NULL DEFAULT '', policy TEXT NOT NULL, policy_type TEXT, trained_on TEXT,
    object TEXT NOT NULL, condition TEXT NOT NULL DEFAULT '-', seed INTEGER, backend TEXT,
    training_key TEXT, spec_json TEXT, state TEXT NOT NULL DEFAULT 'pending',
    attempts INTEGER NOT NULL DEFAULT 0, node TEXT, started_at REAL, finished_at REAL, wall_s REAL,
    success INTEGER, prehensile_score REAL, quality_score REAL, peak_force_n REAL,
    lift_height_m REAL, duration_s REAL, slip_time_s REAL, grasped_weight_g REAL,
    extras_json TEXT, mcap_path TEXT, error TEXT, traceback TEXT, source TEXT NOT NULL DEFAULT 'run'
);
CREATE INDEX IF NOT EXISTS trials_by_campaign ON trials (campaign, ord);
CREATE INDEX IF NOT EXISTS trials_by_state ON trials (campaign, state);
CREATE TABLE IF NOT EXISTS jobs (
    key TEXT PRIMARY KEY, kind TEXT NOT NULL, object TEXT, policy_type TEXT, job_json TEXT NOT NULL,
    state TEXT NOT NULL DEFAULT 'pending', attempts INTEGER NOT NULL DEFAULT 0, error TEXT,
    traceback TEXT, started_at REAL, finished_at REAL
);
CREATE TABLE IF NOT EXISTS campaign_jobs (
    campaign TEXT NOT NULL, key TEXT NOT NULL, PRIMARY KEY (campaign, key)
);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY AUTOINCREMENT, campaign TEXT NOT NULL, at REAL NOT NULL,
    kind TEXT NOT NULL, message TEXT NOT NULL, data_json TEXT
);
CREATE INDEX IF NOT EXISTS events_by_campaign ON events (campaign, id);
CREATE TABLE IF NOT EXISTS imports (
    digest TEXT PRIMARY KEY, campaign TEXT NOT NULL, rows INTEGER NOT NULL, imported_at REAL NOT NULL
);
"""

CAMPAIGN_STATES = ("queued", "running", "stopped", "done", "cancelled", "imported")


@dataclass(frozen=True, slots=True)
class CampaignRecord:
    """One row of ``campaigns``."""

    name: str
    spec_hash: str
    spec_yaml: str
    spec_path: str | None
    owner: str
    priority: int
    state: str
    retries: int
    total: int
    created_at: float
    updated_at: float
    started_at: float | None
    finished_at: float | None
    runner: str | None
    heartbeat_at: float | None
    note: str | None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class PendingTrial(NamedTuple):
    """What the scheduler keeps of an unfinished trial; workers rebuild the TrialSpec.

    The spec travels as its stored JSON: the driver never decodes it, which keeps
    it fast enough to dispatch thousands of short trials a second.
    """

    key: str
    training_key: str | None
    station: str | None
    spec_json: str


@dataclass(frozen=True, slots=True)
class RecordedResult:
    """A worker's ``TrialResult`` plus where its MCAP file now durably lives."""

    result: TrialResult
    mcap_path: str | None = None
