"""Learning curves of reinforcement-learning jobs in the store, and their live progress.

A curve point is (job key, step, wall-clock time, metrics): the metrics are what
the trainer logged through its session (``mean_return``, ``success_rate``,
``episodes``, ``ep_len``, losses...). A point re-logged at the same step (a job
resumed from a checkpoint replays the slice after it) replaces the earlier one.

``training_progress(store, campaign)`` is the ``"training"`` list of ``graspcamp
status --format json`` and of the live view: per rl job its state, timesteps
done and to do, the latest mean return and success rate, steps/s and ETA.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.store.sqlite import Store

RATE_POINTS = 5
"""Steps/s is measured over the last few points (one per checkpoint slice)."""

# The table ``job_curves`` is made by the store's migrations (orchestrator.store.migrations).


def add_point(store: Store, key: str, step: int, metrics: Mapping[str, float], at: float | None = None) -> None:
    """Append (or replace) the curve point of job ``key`` at ``step``."""
    values = {k: float(v) for k, v in metrics.items()}
    with store.transaction() as conn:
        conn.execute(
            "INSERT OR REPLACE INTO job_curves (key, step, at, metrics_json) VALUES (?, ?, ?, ?)",
            (key, int(step), time.time() if at is None else float(at), json.dumps(values, sort_keys=True)),
        )


def curve(store: Store, key: str) -> list[dict[str, Any]]:
    """The job's points in step order: ``{"step", "at", **metrics}``."""
    with store.read() as conn:
        rows = conn.execute(
            "SELECT step, at, metrics_json FROM job_curves WHERE key = ? ORDER BY step", (key,)
        ).fetchall()
    return [{"step": step, "at": at, **json.loads(m)} for step, at, m in rows]


def curves(store: Store, keys: Sequence[str]) -> dict[str, list[dict[str, Any]]]:
    """``curve`` of every key (missing keys map to ``[]``)."""
    return {k: curve(store, k) for k in keys}


def job_policies(store: Store, campaign: str) -> dict[str, list[str]]:
    """Training job key -> the campaign's policy (variant) names whose trials use its artifact."""
    names: dict[str, list[str]] = {}
    for key, policy in store._conn().execute(
        "SELECT DISTINCT training_key, policy FROM trials WHERE campaign = ? AND training_key IS NOT NULL",
        (campaign,),
    ):  # fmt: skip
        names.setdefault(key, []).append(policy)
    return {k: sorted(v) for k, v in names.items()}


def training_progress(store: Store, campaign: str) -> list[dict[str, Any]]:
    """One dict per rl job of the campaign (see the module docstring)."""
    names = job_policies(store, campaign)
    out = []
    for row in store.jobs(campaign):
        if row["kind"] != "rl":
            continue
        job = json.loads(row["job_json"])
        params = job.get("params") or {}
        total = int((params.get("hyper") or {}).get("total_timesteps", 0)) or None
        points = curve(store, row["key"])
        last = points[-1] if points else {}
        steps = int(last.get("step", 0))
        rate = _rate(points[-RATE_POINTS:])
        remaining = max(0, (total or 0) - steps)
        eta = remaining / rate if rate and row["state"] == "running" else None
        out.append({
            "job": row["key"],
            "policy": ",".join(dict.fromkeys(names.get(row["key"], []))) or row["policy_type"],
            "policy_type": row["policy_type"],
            "state": row["state"],
            "timesteps": steps,
            "total_timesteps": total,
            "mean_return": last.get("mean_return"),
            "success_rate": last.get("success_rate"),
            "steps_per_s": rate,
            "eta_s": 0.0 if row["state"] == "done" else eta,
            "error": row["error"],
        })  # fmt: skip
    return out


def _rate(points: Sequence[Mapping[str, Any]]) -> float | None:
    """Steps per second between the first and last of ``points`` (None if unknown)."""
    if len(points) < 2:
        return None
    dt = float(points[-1]["at"]) - float(points[0]["at"])
    ds = float(points[-1]["step"]) - float(points[0]["step"])
    if dt <= 0 or ds <= 0 or not math.isfinite(ds / dt):
        return None
    return ds / dt


__all__ = ["add_point", "curve", "curves", "job_policies", "training_progress"]
