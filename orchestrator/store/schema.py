"""The store's schema: the SQLite tables, the campaign states, and the row types it hands out.

See ``orchestrator.store.sqlite`` for what each table holds; everything here is
re-exported there, with the trial states and export columns, which are defined
in ``results.records`` (one contract; ``results`` cannot import us).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    from workers.contract import TrialResult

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
    waiting_json: str | None = None

    @property
    def waiting(self) -> list[dict[str, str]]:
        """Why station trials wait: ``[{"station", "reason"}]`` (empty when none wait)."""
        import json

        return list(json.loads(self.waiting_json)) if self.waiting_json else []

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
