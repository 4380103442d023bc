"""Durable campaign and trial state: one SQLite file in WAL mode, ``synchronous=FULL``.

Every state change is one transaction, so a crash at any instant leaves each
trial exactly as the last commit left it: pending (or running, which resume
treats as pending) or finished, never both and never twice. Recording a result
for a trial that is already ``done`` is a no-op (``record_results`` only touches
rows that are not done), which is what makes recording exactly-once.

Tables:
    campaigns: name, spec_hash, spec_yaml, spec_path, owner, priority, state
        (queued|running|stopped|done|cancelled|imported), retries, total, timestamps,
        runner + heartbeat_at (the process running it), note (e.g. why a station waits).
    trials: key, campaign, ord, block, policy, policy_type, trained_on, object,
        condition (label), seed, backend, training_key, spec_json, state
        (pending|running|done|errored|cancelled), attempts, node, started_at,
        finished_at, wall_s, the outcome columns, extras_json, mcap_path, error,
        traceback, source ("run" or "import:<digest>").
    jobs / campaign_jobs: training jobs (demonstrations, fits, rl) and who needs them.
    events: an append-only log per campaign (retries, node loss, station holds...).
    imports: digests of imported record sets (an import is never applied twice).

The store is safe to share between threads (one connection per thread) and
between processes (SQLite locking; ``busy_timeout`` waits for the writer).
Every table, extension tables (tokens, score history...) included, is made by the
versioned migrations of ``orchestrator.store.migrations`` when the store opens;
writes go through ``transaction()``, reads that must see one snapshot through
``read()``, which never takes the write lock.
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.store.connection import Database
from orchestrator.store.csv_import import import_trials as import_rows
from orchestrator.store.errors import (
    CampaignBusyError,
    CampaignExistsError,
    DuplicateImportError,
    ImportRowError,
    StoreError,
    UnknownCampaignError,
    UnknownTrialError,
)
from orchestrator.store.layout import Layout
from orchestrator.store.migrations import migrate
from orchestrator.store.rows import insert_campaign
from orchestrator.store.rows import record_results as record_result_rows
from orchestrator.store.runner_lease import claim
from orchestrator.store.schema import (
    CAMPAIGN_STATES,
    CampaignRecord,
    PendingTrial,
    RecordedResult,
)
from results.records import EXPORT_COLUMNS
from results.records import STATES as TRIAL_STATES
from workers.contract import Backend

if TYPE_CHECKING:
    from workers.contract import TrainingJob, TrialSpec

__all__ = [
    "CAMPAIGN_STATES", "EXPORT_COLUMNS", "TRIAL_STATES", "CampaignBusyError", "CampaignExistsError",
    "CampaignRecord", "DuplicateImportError", "ImportRowError", "PendingTrial", "RecordedResult", "Store",
    "StoreError", "UnknownCampaignError", "UnknownTrialError",
]  # fmt: skip


class Store(Database):
    """The SQLite store; a context manager (``with Store() as store: ...``).

    Args:
        path: the database file; default the store of ``Layout.from_env()``. Its
            directory is created if missing, and is the root of ``store.layout``, where
            everything that runs on this store keeps its files.
        timeout_s: how long a writer waits for another process's lock.
    """

    def __init__(self, path: str | Path | None = None, *, timeout_s: float = 60.0) -> None:
        self.layout = Layout.for_store(path) if path is not None else Layout.from_env()
        self.layout.root.mkdir(parents=True, exist_ok=True)
        super().__init__(self.layout.store, timeout_s=timeout_s)
        try:
            migrate(self._conn(), self.path)
        except BaseException:
            self.close()
            raise

    # ---------------------------------------------------------------- campaigns
    def create_campaign(
        self,
        name: str,
        *,
        spec_hash: str,
        spec_yaml: str,
        trials: Iterable[TrialSpec],
        jobs: Sequence[TrainingJob] = (),
        spec_path: str | None = None,
        owner: str = "",
        priority: int = 0,
        retries: int = 0,
    ) -> CampaignRecord:
        """Insert a campaign, its trials (state pending, in order) and its training jobs.

        All or nothing. Jobs already known (shared with another campaign) are linked,
        not duplicated.

        Raises:
            CampaignExistsError: the name is taken.
        """
        with self.transaction() as conn:
            if conn.execute("SELECT 1 FROM campaigns WHERE name = ?", (name,)).fetchone():
                raise CampaignExistsError(
                    f"campaign {name!r} already exists",
                    hint="resume it with `graspcamp resume`, or run under another name with --as",
                )
            insert_campaign(
                conn, name, (spec_hash, spec_yaml, spec_path, owner, priority, retries), trials, jobs
            )
        return self.campaign(name)

    def find_campaign(self, name: str) -> CampaignRecord | None:
        """The campaign called ``name``, or None."""
        row = self._conn().execute("SELECT * FROM campaigns WHERE name = ?", (name,)).fetchone()
        return CampaignRecord(**dict(row)) if row else None

    def campaign(self, name: str) -> CampaignRecord:
        """The campaign called ``name``.

        Raises:
            UnknownCampaignError: with a "did you mean" over the stored names.
        """
        record = self.find_campaign(name)
        if record is None:
            names = [r[0] for r in self._conn().execute("SELECT name FROM campaigns")]
            raise UnknownCampaignError(name, names)
        return record

    def campaigns(self, *, states: Iterable[str] | None = None) -> list[CampaignRecord]:
        """Every campaign (optionally only those in ``states``), oldest first."""
        rows = self._conn().execute("SELECT * FROM campaigns ORDER BY created_at, name").fetchall()
        wanted = set(states) if states is not None else None
        return [
            CampaignRecord(**dict(r)) for r in rows if wanted is None or r["state"] in wanted
        ]

    def set_campaign_state(self, name: str, state: str, *, note: str | None = None) -> None:
        """Set a campaign's state (and its note); stamps started/finished times."""
        if state not in CAMPAIGN_STATES:
            raise StoreError(f"unknown campaign state {state!r}", hint=f"one of {CAMPAIGN_STATES}")
        now = time.time()
        with self.transaction() as conn:
            self.campaign(name)
            conn.execute(
                "UPDATE campaigns SET state = ?, note = ?, updated_at = ?,"
                " started_at = CASE WHEN ? = 'running' AND started_at IS NULL THEN ? ELSE started_at END,"
                " finished_at = CASE WHEN ? IN ('done', 'cancelled') THEN ? ELSE NULL END"
                " WHERE name = ?",
                (state, note, now, state, now, state, now, name),
            )

    def set_note(
        self, name: str, note: str | None, *, waiting: Sequence[Mapping[str, str]] | None = None
    ) -> None:
        """Set the human-readable note shown by ``status`` (None clears it) and, for
        station holds, why each station's trials wait (``[{"station", "reason"}]``)."""
        waiting_json = json.dumps([dict(w) for w in waiting]) if waiting else None
        with self.transaction() as conn:
            conn.execute(
                "UPDATE campaigns SET note = ?, waiting_json = ? WHERE name = ?",
                (note, waiting_json, name),
            )

    def cancel_campaign(self, name: str) -> int:
        """Cancel: every pending or running trial becomes cancelled; returns how many.

        A scheduler running the campaign sees the state at its next poll and stops
        submitting; a result that still arrives for a cancelled trial is recorded.
        """
        with self.transaction() as conn:
            self.campaign(name)
            cur = conn.execute(
                "UPDATE trials SET state = 'cancelled' WHERE campaign = ?"
                " AND state IN ('pending', 'running')",
                (name,),
            )
            self.set_campaign_state(name, "cancelled")
            self.add_event(name, "cancelled", f"{cur.rowcount} trials cancelled")
            return cur.rowcount

    def claim_runner(self, name: str, runner: str, *, stale_s: float = 20.0) -> None:
        """Take the campaign for ``runner`` (``host:pid``) unless a live runner holds it.

        A runner on this host whose process is gone (``kill -9``) holds nothing.

        Raises:
            CampaignBusyError: another runner's heartbeat is younger than ``stale_s``.
        """
        now = time.time()
        with self.transaction() as conn:
            claim(conn, self.campaign(name), runner, now=now, stale_s=stale_s)

    def heartbeat(self, name: str, runner: str) -> None:
        """Refresh the runner's lease (the scheduler calls it every few seconds)."""
        with self.transaction() as conn:
            conn.execute(
                "UPDATE campaigns SET heartbeat_at = ? WHERE name = ? AND runner = ?",
                (time.time(), name, runner),
            )

    def release_runner(self, name: str, runner: str) -> None:
        """Give the campaign back (end of a run, clean or interrupted)."""
        with self.transaction() as conn:
            conn.execute(
                "UPDATE campaigns SET runner = NULL, heartbeat_at = NULL WHERE name = ? AND runner = ?",
                (name, runner),
            )

    # ------------------------------------------------------------------- trials
    def trial(self, key: str) -> dict[str, Any]:
        """Every column of one trial; ``key`` may be a unique prefix (>= 6 characters).

        ``success`` is a bool (or None), ``condition_values`` and ``extras`` are
        decoded from JSON, ``mcap_path`` is absolute (or None).

        Raises:
            UnknownTrialError: no trial, or a prefix that matches several.
        """
        conn = self._conn()
        row = conn.execute("SELECT * FROM trials WHERE key = ?", (key,)).fetchone()
        if row is None and len(key) >= 6:
            rows = conn.execute(
                "SELECT * FROM trials WHERE key >= ? AND key < ? LIMIT 2", (key, key + "\uffff")
            ).fetchall()
            if len(rows) > 1:
                raise UnknownTrialError(
                    f"trial key prefix {key!r} matches several trials", hint="give more characters"
                )
            row = rows[0] if rows else None
        if row is None:
            raise UnknownTrialError(
                f"unknown trial {key!r}", hint="keys are listed by `graspcamp results export`"
            )
        data = dict(row)
        data["success"] = None if data["success"] is None else bool(data["success"])
        data["extras"] = json.loads(data.pop("extras_json") or "{}")
        spec = json.loads(data["spec_json"]) if data["spec_json"] else {}
        data["condition_values"] = spec.get("condition", {})
        if data["mcap_path"]:
            data["mcap_path"] = str(self.resolve(data["mcap_path"]))
        return data

    def resolve(self, stored_path: str) -> Path:
        """An absolute path for a path stored relative to the store's directory."""
        return self.layout.resolve(stored_path)

    def trial_origins(self, campaign: str) -> list[tuple[str, str | None, str | None, str | None]]:
        """``(policy, trained_on, training_key, node)`` of every distinct combination."""
        self.campaign(campaign)
        rows = self._conn().execute(
            "SELECT DISTINCT policy, trained_on, training_key, node FROM trials WHERE campaign = ?",
            (campaign,),
        ).fetchall()
        return [tuple(r) for r in rows]

    def trial_rows(self, campaign: str, *, states: Iterable[str] | None = None) -> list[dict[str, Any]]:
        """One dict per trial in expansion order, keyed by ``EXPORT_COLUMNS``.

        ``success`` is a bool or None, ``extras`` JSON text, missing outcomes None.
        """
        self.campaign(campaign)
        sql = (
            "SELECT key, campaign, block, policy, trained_on, object, condition, seed, state,"
            " attempts, success, prehensile_score, quality_score, peak_force_n, lift_height_m,"
            " duration_s, slip_time_s, grasped_weight_g, extras_json AS extras, error"
            " FROM trials WHERE campaign = ?"
        )
        args: list[Any] = [campaign]
        if states is not None:
            wanted = list(states)
            sql += f" AND state IN ({','.join('?' * len(wanted))})"
            args += wanted
        rows = []
        for r in self._conn().execute(sql + " ORDER BY ord", args):
            d = dict(r)
            d["success"] = None if d["success"] is None else bool(d["success"])
            rows.append(d)
        return rows

    def counts(self, campaign: str) -> dict[str, Any]:
        """``{"campaign", "total", "pending", "running", "done", "errored", "cancelled"}``."""
        self.campaign(campaign)
        out: dict[str, Any] = {"campaign": campaign, "total": 0}
        out.update(dict.fromkeys(TRIAL_STATES, 0))
        rows = self._conn().execute(
            "SELECT state, COUNT(*) FROM trials WHERE campaign = ? GROUP BY state", (campaign,)
        )
        for state, n in rows:
            out[state] = n
            out["total"] += n
        return out

    def policy_stats(self, campaign: str) -> list[dict[str, Any]]:
        """Per policy: ``{"policy", "total", "done", "successes", "errored"}`` (live view)."""
        rows = self._conn().execute(
            "SELECT policy, COUNT(*), SUM(state = 'done'), SUM(state = 'done' AND success = 1),"
            " SUM(state = 'errored') FROM trials WHERE campaign = ? GROUP BY policy ORDER BY MIN(ord)",
            (campaign,),
        )
        return [
            {"policy": p, "total": t, "done": d or 0, "successes": s or 0, "errored": e or 0}
            for p, t, d, s, e in rows
        ]

    def unfinished_specs(self, campaign: str) -> list[TrialSpec]:
        """TrialSpecs of the pending and running trials, in order (what a resume reruns)."""
        from workers.contract import TrialSpec

        rows = self._conn().execute(
            "SELECT spec_json FROM trials WHERE campaign = ? AND state IN ('pending', 'running')"
            " AND spec_json IS NOT NULL ORDER BY ord",
            (campaign,),
        )
        return [TrialSpec.from_dict(json.loads(r[0])) for r in rows]

    def pending_trials(self, campaign: str) -> list[PendingTrial]:
        """The pending and running trials, in order, as ``PendingTrial`` (what a run dispatches)."""
        rows = self._conn().execute(
            "SELECT key, training_key, backend, spec_json FROM trials WHERE campaign = ?"
            " AND state IN ('pending', 'running') AND spec_json IS NOT NULL ORDER BY ord",
            (campaign,),
        )
        out = []
        for key, training_key, backend, spec_json in rows:
            out.append(PendingTrial(key, training_key, Backend.parse(backend or "").station, spec_json))
        return out

    def reopen(self, campaign: str) -> int:
        """Before a resume: running and cancelled trials go back to pending; returns how many."""
        with self.transaction() as conn:
            cur = conn.execute(
                "UPDATE trials SET state = 'pending' WHERE campaign = ? AND state IN ('running', 'cancelled')",
                (campaign,),
            )
            return cur.rowcount

    def mark_running(self, keys: Sequence[str]) -> None:
        """Dispatched trials become running (only those still pending)."""
        with self.transaction() as conn:
            conn.executemany(
                "UPDATE trials SET state = 'running' WHERE key = ? AND state = 'pending'",
                ((k,) for k in keys),
            )

    def requeue(self, keys: Sequence[str]) -> None:
        """Running trials whose task never reported go back to pending (no attempt counted)."""
        with self.transaction() as conn:
            conn.executemany(
                "UPDATE trials SET state = 'pending' WHERE key = ? AND state = 'running'",
                ((k,) for k in keys),
            )

    def retry_errored(self, campaign: str) -> int:
        """Errored trials (and failed training jobs) of ``campaign`` go back to pending.

        Each errored attempt is kept in ``trial_errors`` (error, traceback, node,
        attempts), the trial's attempts start again from 0, so the spec's ``retries``
        apply anew, and a finished campaign is runnable again. One transaction: a crash
        leaves either every errored trial reset or none. Returns how many were reset.
        """
        name = self.campaign(campaign).name
        now = time.time()
        with self.transaction() as conn:
            conn.execute(
                "INSERT INTO trial_errors (key, attempts, error, traceback, node, finished_at, reset_at)"
                " SELECT key, attempts, error, traceback, node, finished_at, ? FROM trials"
                " WHERE campaign = ? AND state = 'errored' ORDER BY ord",
                (now, name),
            )
            n = conn.execute(
                "UPDATE trials SET state = 'pending', attempts = 0, error = NULL, traceback = NULL"
                " WHERE campaign = ? AND state = 'errored'",
                (name,),
            ).rowcount
            conn.execute(
                "UPDATE jobs SET state = 'pending', attempts = 0, error = NULL, traceback = NULL"
                " WHERE state = 'errored' AND key IN (SELECT key FROM campaign_jobs WHERE campaign = ?)",
                (name,),
            )
            if n:
                conn.execute(
                    "UPDATE campaigns SET state = 'stopped', finished_at = NULL, updated_at = ?"
                    " WHERE name = ? AND state = 'done'",
                    (now, name),
                )
        return n

    def trial_errors(self, key: str) -> list[dict[str, Any]]:
        """The errored attempts of trial ``key`` set aside by ``retry_errored``, oldest first."""
        with self.read() as conn:
            rows = conn.execute(
                "SELECT attempts, error, traceback, node, finished_at, reset_at FROM trial_errors"
                " WHERE key = ? ORDER BY id",
                (key,),
            ).fetchall()
        return [dict(r) for r in rows]

    def record_results(self, results: Sequence[RecordedResult], *, retries: int) -> int:
        """Record a group of results in ONE transaction (group commit); returns rows changed.

        - ``done``: outcome columns filled, state done, attempts + 1.
        - ``errored``: error and traceback kept, attempts + 1; the trial goes back to
          pending while ``attempts <= retries``, else it is errored.
        - ``interrupted``: back to pending, attempts unchanged, error kept.

        A row that is already ``done`` is never touched: recording twice is a no-op.
        MCAP files must already be durable (see ``orchestrator.run.recording``).
        """
        with self.transaction() as conn:
            return record_result_rows(conn, results, retries)

    def states(self, keys: Sequence[str]) -> dict[str, str]:
        """key -> state for the given keys (unknown keys are left out)."""
        out: dict[str, str] = {}
        conn = self._conn()
        for i in range(0, len(keys), 500):
            chunk = list(keys[i : i + 500])
            q = f"SELECT key, state FROM trials WHERE key IN ({','.join('?' * len(chunk))})"
            out.update({k: s for k, s in conn.execute(q, chunk)})
        return out

    # ---------------------------------------------------------------- imports
    def import_trials(self, campaign: str, rows: Sequence[Mapping[str, Any]], digest: str) -> int:
        """Import finished trial records (export columns) into ``campaign``; all or nothing.

        The campaign is created (state ``imported``) if missing. A row whose key is
        new is appended; a row whose key is a not-yet-done trial of this campaign
        fills it in. Values are coerced (``"true"``/``"1"``, numbers as text, ``""``
        for None). Returns the number of rows imported.

        Raises:
            DuplicateImportError: ``digest`` was imported before.
            ImportRowError: a bad value, or a key that is done already or belongs to
                another campaign (the error names the row and column).
        """
        with self.transaction() as conn:
            imported = import_rows(conn, campaign, rows, digest)
            self.add_event(campaign, "import", f"{imported} records imported", digest=digest)
        return imported

    # ------------------------------------------------------------ jobs, events
    def jobs(self, campaign: str) -> list[dict[str, Any]]:
        """The campaign's training jobs: key, kind, object, policy_type, state, error."""
        rows = self._conn().execute(
            "SELECT j.key, j.kind, j.object, j.policy_type, j.state, j.attempts, j.error, j.job_json"
            " FROM jobs j JOIN campaign_jobs c ON c.key = j.key WHERE c.campaign = ? ORDER BY j.rowid",
            (campaign,),
        )
        return [dict(r) for r in rows]

    def set_job_state(
        self, key: str, state: str, *, error: str | None = None, traceback: str | None = None
    ) -> None:
        """pending|running|done|errored for one training job (attempts counted on errored)."""
        now = time.time()
        with self.transaction() as conn:
            conn.execute(
                "UPDATE jobs SET state = ?, error = ?, traceback = ?,"
                " attempts = attempts + (? = 'errored'),"
                " started_at = CASE WHEN ? = 'running' THEN ? ELSE started_at END,"
                " finished_at = CASE WHEN ? IN ('done', 'errored') THEN ? ELSE finished_at END"
                " WHERE key = ?",
                (state, error, traceback, state, state, now, state, now, key),
            )

    def add_event(self, campaign: str, kind: str, message: str, **data: Any) -> None:
        """Append to the campaign's event log (shown by ``status`` and the service)."""
        with self.transaction() as conn:
            conn.execute(
                "INSERT INTO events (campaign, at, kind, message, data_json) VALUES (?, ?, ?, ?, ?)",
                (campaign, time.time(), kind, message, json.dumps(data, default=str) if data else None),
            )

    def events(self, campaign: str, *, after_id: int = 0, limit: int = 1000) -> list[dict[str, Any]]:
        """Events with ``id > after_id``, oldest first: id, at, kind, message, data."""
        rows = self._conn().execute(
            "SELECT id, at, kind, message, data_json FROM events WHERE campaign = ? AND id > ?"
            " ORDER BY id LIMIT ?",
            (campaign, after_id, limit),
        )
        return [
            {"id": i, "at": at, "kind": k, "message": m, "data": json.loads(d) if d else {}}
            for i, at, k, m, d in rows
        ]
