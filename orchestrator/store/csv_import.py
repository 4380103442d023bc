"""Importing finished trial records (CSV rows from a lab, another store) into a campaign.

All or nothing, in one transaction; an import's digest is recorded so the same
records are never applied twice. See ``Store.import_trials``.
"""

from __future__ import annotations

import json
import sqlite3
import time
from collections.abc import Mapping, Sequence
from typing import Any

from orchestrator.store.errors import DuplicateImportError, ImportRowError
from orchestrator.store.rows import finite_or_none

_TRUE = {"1", "true", "yes", "y", "t"}
_FALSE = {"0", "false", "no", "n", "f"}
_IMPORT_STATES = ("done", "errored", "cancelled", "pending")


def import_trials(
    conn: sqlite3.Connection, campaign: str, rows: Sequence[Mapping[str, Any]], digest: str
) -> int:
    """The writes of ``Store.import_trials``, inside the caller's transaction: every row is
    validated as it is applied, so a bad one rolls the whole import back."""
    now = time.time()
    prior = conn.execute("SELECT campaign FROM imports WHERE digest = ?", (digest,)).fetchone()
    if prior:
        raise DuplicateImportError(
            f"these records were already imported into campaign {prior[0]!r}",
            hint="an import is applied once; export the campaign to see what it holds",
        )
    if conn.execute("SELECT 1 FROM campaigns WHERE name = ?", (campaign,)).fetchone() is None:
        conn.execute(
            "INSERT INTO campaigns (name, spec_hash, spec_yaml, state, created_at, updated_at)"
            " VALUES (?, '', '', 'imported', ?, ?)",
            (campaign, now, now),
        )
    next_ord = conn.execute(
        "SELECT COALESCE(MAX(ord) + 1, 0) FROM trials WHERE campaign = ?", (campaign,)
    ).fetchone()[0]
    seen: set[str] = set()
    for i, raw in enumerate(rows):
        params = import_params(i, raw, digest)
        key = params["key"]
        if key in seen:
            raise ImportRowError(i, "key", f"key {key!r} appears twice in the import")
        seen.add(key)
        existing = conn.execute(
            "SELECT campaign, state FROM trials WHERE key = ?", (key,)
        ).fetchone()
        if existing and existing[0] != campaign:
            raise ImportRowError(
                i, "key", f"key {key!r} belongs to campaign {existing[0]!r}",
                hint=f"import it into {existing[0]!r}",
            )
        if existing and existing[1] == "done":
            raise ImportRowError(i, "key", f"trial {key!r} is already done in {campaign!r}")
        cols = [c for c in params if c != "key"]
        if existing:
            sets = ", ".join(f"{c} = ?" for c in cols)
            conn.execute(
                f"UPDATE trials SET {sets} WHERE key = ?", [params[c] for c in cols] + [key]
            )
        else:
            names = ["key", "campaign", "ord", *cols]
            conn.execute(
                f"INSERT INTO trials ({', '.join(names)}) VALUES ({', '.join('?' * len(names))})",
                [key, campaign, next_ord, *(params[c] for c in cols)],
            )
            next_ord += 1
    total = conn.execute("SELECT COUNT(*) FROM trials WHERE campaign = ?", (campaign,)).fetchone()[0]
    conn.execute(
        "UPDATE campaigns SET total = ?, updated_at = ? WHERE name = ?", (total, now, campaign)
    )
    conn.execute(
        "INSERT INTO imports (digest, campaign, rows, imported_at) VALUES (?, ?, ?, ?)",
        (digest, campaign, len(rows), now),
    )
    return len(rows)


def import_params(index: int, raw: Mapping[str, Any], digest: str) -> dict[str, Any]:
    """Validate and coerce one imported record into column -> value.

    Raises:
        ImportRowError: naming the row and column.
    """
    def text(col: str, *, required: bool = False) -> str | None:
        v = raw.get(col)
        if v is None or v == "":
            if required:
                raise ImportRowError(index, col, "is missing", hint=f"every row needs {col!r}")
            return None
        return str(v)

    def number(col: str) -> float | None:
        v = raw.get(col)
        if v is None or v == "":
            return None
        try:
            return finite_or_none(v)
        except (TypeError, ValueError) as e:
            raise ImportRowError(index, col, f"{v!r} is not a number") from e

    key = text("key", required=True)
    state = text("state") or "done"
    if state not in _IMPORT_STATES:
        raise ImportRowError(index, "state", f"{state!r} is not one of {', '.join(_IMPORT_STATES)}")
    success_raw = raw.get("success")
    success: int | None
    if success_raw is None or success_raw == "":
        success = None
    elif isinstance(success_raw, bool | int | float):
        success = int(bool(success_raw))
    elif str(success_raw).strip().lower() in _TRUE:
        success = 1
    elif str(success_raw).strip().lower() in _FALSE:
        success = 0
    else:
        raise ImportRowError(index, "success", f"{success_raw!r} is not true/false")
    if state == "done" and success is None:
        raise ImportRowError(index, "success", "a done trial needs success true or false")
    extras_raw = raw.get("extras")
    if extras_raw is None or extras_raw == "":
        extras = "{}"
    elif isinstance(extras_raw, Mapping):
        extras = json.dumps(dict(extras_raw), sort_keys=True, default=str)
    else:
        try:
            decoded = json.loads(str(extras_raw))
        except json.JSONDecodeError as e:
            raise ImportRowError(index, "extras", f"not JSON: {e}") from e
        if not isinstance(decoded, dict):
            raise ImportRowError(index, "extras", "must be a JSON object")
        extras = json.dumps(decoded, sort_keys=True)
    seed = number("seed")
    attempts = number("attempts")
    out: dict[str, Any] = {
        "key": key,
        "block": text("block") or "",
        "policy": text("policy", required=True),
        "trained_on": text("trained_on"),
        "object": text("object", required=True),
        "condition": text("condition") or "-",
        "seed": None if seed is None else int(seed),
        "state": state,
        "attempts": 1 if attempts is None else int(attempts),
        "success": success,
        "extras_json": extras,
        "error": text("error"),
        "source": f"import:{digest}",
    }
    for col in ("prehensile_score", "quality_score", "peak_force_n", "lift_height_m",
                "duration_s", "slip_time_s", "grasped_weight_g"):  # fmt: skip
        out[col] = number(col)
    return out
