"""The store extension of the stations feature: the history of operator scores.

The table is made by the store's migrations (``orchestrator.store.migrations``).
``score_history`` holds every score a trial ever had: the first correction of a
trial also records the scores it had before (``source`` ``original``), so the
history is complete. The ``trials`` row always carries the latest scores (what
reports read), and ``success`` is recomputed from the trial's own criteria.

Station health needs no table: it is live, held by each station's agent on its
node (``workers.stations.agent``), and the scheduler writes why a station's
trials wait into the campaign's note, which ``graspcamp status`` shows.
"""

from __future__ import annotations

import json
import math
import time
from typing import TYPE_CHECKING, Any

from orchestrator.errors import GraspcampError

if TYPE_CHECKING:
    import sqlite3

    from orchestrator.store.sqlite import Store

class RescoreError(GraspcampError):
    """A correction that cannot be applied (unknown trial, not done, bad score)."""


def check_score(label: str, value: float) -> float:
    """``value`` if it is a 0-4 score (fractions allowed), else ``RescoreError``."""
    if not (math.isfinite(value) and 0.0 <= value <= 4.0):
        raise RescoreError(
            f"--{label} {value:g} is not a score", hint="scores run from 0 to 4 (seed 000, Table II)"
        )
    return value


def rescore(
    store: Store,
    key: str,
    *,
    prehensile: float | None = None,
    quality: float | None = None,
    note: str | None = None,
    by: str = "",
) -> dict[str, Any]:
    """Correct a done trial's scores, keeping every earlier score in the history.

    Either score may be left out (it keeps its value). Returns the updated
    ``{"key", "prehensile_score", "quality_score", "success", "history"}``.

    Raises:
        RescoreError: no score given, a score outside 0-4, or the trial is not done.
        UnknownTrialError: no such trial (``key`` may be a unique prefix).
    """
    from workers.stations.runner import meets_success

    if prehensile is None and quality is None:
        raise RescoreError("nothing to correct", hint="pass --prehensile and/or --quality")
    if prehensile is not None:
        check_score("prehensile", prehensile)
    if quality is not None:
        check_score("quality", quality)
    full_key = store.trial(key)["key"]  # resolves a prefix, raises UnknownTrialError
    now = time.time()
    with store.transaction() as conn:
        row = conn.execute(
            "SELECT state, prehensile_score, quality_score, success, spec_json, extras_json,"
            " finished_at FROM trials WHERE key = ?",
            (full_key,),
        ).fetchone()
        if row["state"] != "done":
            raise RescoreError(
                f"trial {full_key[:12]} is {row['state']}, not done",
                hint="only a recorded outcome can be rescored",
            )
        extras = json.loads(row["extras_json"] or "{}")
        if not conn.execute("SELECT 1 FROM score_history WHERE key = ? LIMIT 1", (full_key,)).fetchone():
            _add_history(
                conn, full_key, row["finished_at"] or now, "original", row["prehensile_score"],
                row["quality_score"], row["success"], extras.get("operator_note"),
                extras.get("operator") or extras.get("scored_by") or "",
            )  # fmt: skip
        new_p = prehensile if prehensile is not None else row["prehensile_score"]
        new_q = quality if quality is not None else row["quality_score"]
        spec = json.loads(row["spec_json"]) if row["spec_json"] else None
        if spec is None:
            # Imported records carry no criteria: keep the recorded verdict.
            success = row["success"]
        else:
            success = int(meets_success(spec.get("success") or {}, float(new_p), float(new_q)))
        _add_history(conn, full_key, now, "rescore", new_p, new_q, success, note, by)
        extras["rescored"] = int(extras.get("rescored", 0)) + 1
        if note:
            extras["rescore_note"] = note
        conn.execute(
            "UPDATE trials SET prehensile_score = ?, quality_score = ?, success = ?, extras_json = ?"
            " WHERE key = ?",
            (new_p, new_q, success, json.dumps(extras, sort_keys=True, default=str), full_key),
        )
    return {
        "key": full_key, "prehensile_score": new_p, "quality_score": new_q,
        "success": None if success is None else bool(success), "history": score_history(store, full_key),
    }  # fmt: skip


def _add_history(
    conn: sqlite3.Connection, key: str, at: float, source: str, prehensile: float | None,
    quality: float | None, success: int | None, note: str | None, by: str,
) -> None:  # fmt: skip
    conn.execute(
        "INSERT INTO score_history (key, at, source, prehensile_score, quality_score, success,"
        " note, by) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
        (key, at, source, prehensile, quality, success, note, by),
    )


def score_history(store: Store, key: str) -> list[dict[str, Any]]:
    """Every score of trial ``key``, oldest first (empty if never corrected)."""
    with store.read() as conn:
        rows = conn.execute(
            "SELECT at, source, prehensile_score, quality_score, success, note, by"
            " FROM score_history WHERE key = ? ORDER BY id",
            (key,),
        ).fetchall()
    return [
        {**dict(r), "success": None if r["success"] is None else bool(r["success"])} for r in rows
    ]
