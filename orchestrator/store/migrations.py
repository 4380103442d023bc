"""The store's schema as ordered migrations, tracked in SQLite's ``PRAGMA user_version``.

A migration is history: once released, its SQL never changes; a new table or column
is a new step at the end. ``migrate`` runs the missing steps, each in its own write
transaction together with the version bump, so a crash between steps leaves a store
at an exact earlier version that the next open continues from.

Version 1 is the first release's schema. Its stores carry ``user_version`` 0 and a
``meta`` row ``schema_version = 1``; the extension tables it created on first use
(tokens, submissions, score history) are made by step 2 for every store, so that
reads never need to create anything and never take the write lock.
"""

from __future__ import annotations

import sqlite3

from orchestrator.store.errors import StoreError

V1_CORE = """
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

V2_EXTENSIONS = """
CREATE TABLE IF NOT EXISTS tokens (
    name TEXT PRIMARY KEY, token_sha256 TEXT NOT NULL UNIQUE, admin INTEGER NOT NULL,
    created_at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS service_submissions (
    campaign TEXT PRIMARY KEY REFERENCES campaigns(name), submitted_at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS score_history (
    id INTEGER PRIMARY KEY AUTOINCREMENT, key TEXT NOT NULL REFERENCES trials(key),
    at REAL NOT NULL, source TEXT NOT NULL, prehensile_score REAL, quality_score REAL,
    success INTEGER, note TEXT, by TEXT
);
CREATE INDEX IF NOT EXISTS score_history_by_key ON score_history (key, id);
-- Errored attempts set aside by `resume --retry-errored`: a trial's history stays.
CREATE TABLE IF NOT EXISTS trial_errors (
    id INTEGER PRIMARY KEY AUTOINCREMENT, key TEXT NOT NULL REFERENCES trials(key),
    attempts INTEGER NOT NULL, error TEXT, traceback TEXT, node TEXT, finished_at REAL,
    reset_at REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS trial_errors_by_key ON trial_errors (key, id);
-- Learning curves of training jobs: one row per (job, step), metrics as JSON.
CREATE TABLE IF NOT EXISTS job_curves (
    key TEXT NOT NULL, step INTEGER NOT NULL, at REAL NOT NULL, metrics_json TEXT NOT NULL,
    PRIMARY KEY (key, step)
);
-- Why a campaign's station trials wait, per station: [{"station", "reason"}] (status json).
ALTER TABLE campaigns ADD COLUMN waiting_json TEXT;
"""

MIGRATIONS: tuple[tuple[int, str, str], ...] = (
    (1, "the first release's campaigns, trials, jobs, events and imports", V1_CORE),
    (2, "tokens, submissions, score history made up front; errored attempts; learning curves", V2_EXTENSIONS),
)
"""``(version, what it adds, SQL)``, in order."""

SCHEMA_VERSION = MIGRATIONS[-1][0]
"""The version this release writes."""


def stored_version(conn: sqlite3.Connection) -> int:
    """The schema version of the open database (0: empty)."""
    version = int(conn.execute("PRAGMA user_version").fetchone()[0])
    if version:
        return version
    has_meta = conn.execute(
        "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'meta'"
    ).fetchone()
    if not has_meta:
        return 0
    row = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
    return int(row[0]) if row else 0


def migrate(conn: sqlite3.Connection, path: object) -> int:
    """Bring the database up to ``SCHEMA_VERSION``; returns the version it had.

    Raises:
        StoreError: the store was written by a newer graspcamp.
    """
    conn.execute("BEGIN IMMEDIATE")  # one process migrates; the others wait, then see it done
    try:
        found = stored_version(conn)
        if found > SCHEMA_VERSION:
            raise StoreError(
                f"{path} has store schema {found}, but this graspcamp knows schemas up to "
                f"{SCHEMA_VERSION}: it was written by a newer release",
                hint="upgrade graspcamp (make install from a newer checkout), or point "
                "GRASPCAMP_HOME at another directory",
            )
        for version, _, sql in MIGRATIONS:
            if version <= found:
                continue
            for statement in _statements(sql):
                conn.execute(statement)
            conn.execute(
                "INSERT OR REPLACE INTO meta (key, value) VALUES ('schema_version', ?)", (str(version),)
            )
            conn.execute(f"PRAGMA user_version = {version}")
    except BaseException:
        conn.execute("ROLLBACK")
        raise
    conn.execute("COMMIT")
    return found


def _statements(sql: str) -> list[str]:
    # executescript would commit the open transaction; these scripts hold no ';' in strings.
    out, pending = [], ""
    for line in sql.splitlines():
        if line.strip().startswith("--"):
            continue
        pending += line + "\n"
        if sqlite3.complete_statement(pending):
            out.append(pending.strip())
            pending = ""
    return out


__all__ = ["MIGRATIONS", "SCHEMA_VERSION", "migrate", "stored_version"]
