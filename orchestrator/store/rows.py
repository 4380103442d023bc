"""Conversions between the worker's dataclasses / imported records and store rows."""

from __future__ import annotations

import json
import math
import sqlite3
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.store.schema import RecordedResult
    from workers.contract import TrainingJob, TrialSpec


MEMO_LIMIT = 4096  # mappings remembered at once: a campaign's insert stays constant-memory

Memo = dict[int, tuple[Any, str]]
"""``id(mapping)`` -> (the mapping, its JSON): the mapping is held so its id cannot be reused."""


def trial_row(campaign: str, ord_: int, t: TrialSpec, memo: Memo) -> tuple[Any, ...]:
    """The INSERT parameters of one expanded trial (see ``Store.create_campaign``)."""
    return (
        t.key, campaign, ord_, t.block, t.policy, t.policy_type, t.trained_on, t.object,
        t.condition_label, t.seed, t.backend, t.training_key, spec_json(t, memo),
    )  # fmt: skip


def spec_json(t: TrialSpec, memo: Memo) -> str:
    """``json.dumps(t.to_dict())``, about five times faster for a campaign's worth of trials.

    Trials of one cell share their mapping objects (randomization, sim, ...), so each
    is encoded once: ``memo`` maps ``id(mapping)`` to the mapping and its JSON. The
    mapping itself is kept (and checked) because trials may come from a generator:
    a mapping freed after its cell would leave its id to the next one, and an id alone
    once gave one trial another cell's mapping (its policy params as object overrides).
    """
    parts = []
    for name in t.__dataclass_fields__:
        v = getattr(t, name)
        if isinstance(v, str):
            frag = _encode_str(v)
        elif v is None:
            frag = "null"
        elif isinstance(v, bool | int):
            frag = "true" if v is True else "false" if v is False else str(v)
        elif isinstance(v, dict | Mapping):
            hit = memo.get(id(v))
            if hit is None or hit[0] is not v:
                if len(memo) >= MEMO_LIMIT:
                    memo.clear()
                hit = memo[id(v)] = (v, json.dumps(dict(v), sort_keys=True, default=str))
            frag = hit[1]
        else:
            frag = json.dumps(v, default=str)
        parts.append(f"{_encode_str(name)}: {frag}")
    return "{" + ", ".join(parts) + "}"


_encode_str = json.encoder.encode_basestring_ascii


def insert_campaign(
    conn: sqlite3.Connection,
    name: str,
    fields: tuple[Any, ...],
    trials: Iterable[TrialSpec],
    jobs: Sequence[TrainingJob],
) -> None:
    """The INSERTs of ``Store.create_campaign``; ``fields`` = (spec_hash, spec_yaml,
    spec_path, owner, priority, retries). ``trials`` may be a generator: it is
    consumed once, row by row, and the total written after it."""
    now = time.time()
    memo: Memo = {}
    conn.execute(
        "INSERT INTO campaigns (name, spec_hash, spec_yaml, spec_path, owner, priority,"
        " retries, state, total, created_at, updated_at)"
        " VALUES (?, ?, ?, ?, ?, ?, ?, 'queued', 0, ?, ?)",
        (name, *fields, now, now),
    )
    total = 0

    def rows() -> Iterator[tuple[Any, ...]]:
        nonlocal total
        for i, t in enumerate(trials):
            total = i + 1
            yield trial_row(name, i, t, memo)

    conn.executemany(
        "INSERT INTO trials (key, campaign, ord, block, policy, policy_type, trained_on,"
        " object, condition, seed, backend, training_key, spec_json)"
        " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        rows(),
    )
    conn.execute("UPDATE campaigns SET total = ? WHERE name = ?", (total, name))
    conn.executemany(
        "INSERT OR IGNORE INTO jobs (key, kind, object, policy_type, job_json) VALUES (?, ?, ?, ?, ?)",
        (job_row(j) for j in jobs),
    )
    conn.executemany(
        "INSERT OR IGNORE INTO campaign_jobs (campaign, key) VALUES (?, ?)",
        ((name, j.key) for j in jobs),
    )


def job_row(j: TrainingJob) -> tuple[Any, ...]:
    return (j.key, j.kind, j.object, j.policy_type, json.dumps(j.to_dict(), sort_keys=True, default=str))


def finite_or_none(value: Any) -> float | None:
    """``float(value)``, or None for None, NaN and infinities (SQLite keeps no NaN)."""
    if value is None:
        return None
    f = float(value)
    return f if math.isfinite(f) else None


def result_params(rec: RecordedResult, now: float) -> tuple[Any, ...]:
    """UPDATE parameters of a done result (``Store.record_results``)."""
    r = rec.result
    o = r.outcome
    if o is None:  # a done result always has an outcome; keep the row consistent anyway
        return (r.node, r.started_at, now, r.wall_s, None, None, None, None, None, None, None,
                None, "{}", rec.mcap_path, r.key)  # fmt: skip
    extras = dict(o.extras)
    weight = extras.get("grasped_weight_g")
    return (
        r.node, r.started_at, now, r.wall_s, int(bool(o.success)), finite_or_none(o.prehensile_score),
        finite_or_none(o.quality_score), finite_or_none(o.peak_force_n), finite_or_none(o.lift_height_m), finite_or_none(o.duration_s),
        finite_or_none(o.slip_time_s), finite_or_none(weight) if isinstance(weight, int | float) else None,
        json.dumps(extras, sort_keys=True, default=str) if extras else "{}", rec.mcap_path, r.key,
    )  # fmt: skip


def record_results(conn: sqlite3.Connection, results: Sequence[RecordedResult], retries: int) -> int:
    """The UPDATEs of ``Store.record_results`` (inside the caller's transaction)."""
    now = time.time()
    done: list[tuple[Any, ...]] = []
    errored: list[tuple[Any, ...]] = []
    interrupted: list[tuple[Any, ...]] = []
    for rec in results:
        status = rec.result.status
        if status == "done":
            done.append(result_params(rec, now))
        elif status == "errored":
            r = rec.result
            errored.append((retries, r.node, r.started_at, now, r.wall_s, r.error, r.traceback, r.key))
        else:
            interrupted.append((rec.result.error, rec.result.traceback, rec.result.key))
    changed = 0
    cur = conn.executemany(
        "UPDATE trials SET state = 'done', attempts = attempts + 1, node = ?, started_at = ?,"
        " finished_at = ?, wall_s = ?, success = ?, prehensile_score = ?, quality_score = ?,"
        " peak_force_n = ?, lift_height_m = ?, duration_s = ?, slip_time_s = ?,"
        " grasped_weight_g = ?, extras_json = ?, mcap_path = ?, error = NULL, traceback = NULL"
        " WHERE key = ? AND state != 'done'",
        done,
    )
    changed += cur.rowcount
    cur = conn.executemany(
        "UPDATE trials SET state = CASE WHEN attempts + 1 > ? THEN 'errored' ELSE 'pending' END,"
        " attempts = attempts + 1, node = ?, started_at = ?, finished_at = ?, wall_s = ?,"
        " error = ?, traceback = ? WHERE key = ? AND state NOT IN ('done', 'errored')",
        errored,
    )
    changed += cur.rowcount
    cur = conn.executemany(
        "UPDATE trials SET state = 'pending', error = ?, traceback = ?"
        " WHERE key = ? AND state NOT IN ('done', 'errored')",
        interrupted,
    )
    changed += cur.rowcount
    return changed

