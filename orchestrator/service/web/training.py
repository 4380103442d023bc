"""What the web view shows of a campaign's training jobs: state, live figures, learning curve.

``GET /campaigns/{name}/training`` answers::

    {"campaign": str,
     "jobs": [{"job": key, "kind": "demonstrations" | "fit" | "rl" | ..., "policy_type",
               "object", "policies": [policy names whose trials use the job's artifact],
               "state": "pending" | "running" | "done" | "errored", "attempts", "error",
               "timesteps", "total_timesteps", "mean_return", "success_rate",
               "steps_per_s", "eta_s",                        # null when unknown
               "curve": [{"step": int, "wall_s": float, <metric>: float, ...}],
               "curve_points": int}]}                         # points before thinning

``curve`` is the job's learning curve, oldest first, thinned to at most ``points``
evenly spaced points (the last one always kept); every numeric key other than
``step`` and ``wall_s`` is a series the page draws (``mean_return``, ``success_rate``,
``eval_success_rate``, ``episode_length``, losses...). A job with no curve has ``[]``
and the page says so.

The live figures and the curve come from ``job_live`` and ``learning_curve`` below,
which read what the RL jobs record (``orchestrator.store.job_curves``); jobs that are not
``rl`` (demonstrations, fits) have neither.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.store.sqlite import Store

LIVE_FIELDS = ("timesteps", "total_timesteps", "mean_return", "success_rate", "steps_per_s", "eta_s")
MAX_POINTS = 2000


def job_live(store: Store, job_key: str, campaign: str | None = None) -> Mapping[str, Any]:
    """The job's live figures (keys of ``LIVE_FIELDS``); empty while none are recorded."""
    from orchestrator.store.job_curves import training_progress

    if campaign is None:
        return {}
    for row in training_progress(store, campaign):
        if row["job"] == job_key:
            return {f: row.get(f) for f in LIVE_FIELDS}
    return {}


def learning_curve(store: Store, job_key: str) -> Sequence[Mapping[str, Any]]:
    """The job's learning curve, oldest first: ``{"step", "wall_s", <metric>: value}`` rows."""
    from orchestrator.store.job_curves import curve

    points = curve(store, job_key)
    if not points:
        return []
    t0 = float(points[0]["at"])
    return [
        {"step": p["step"], "wall_s": float(p["at"]) - t0,
         **{k: v for k, v in p.items() if k not in ("step", "at")}}
        for p in points
    ]  # fmt: skip


def thin(curve: Sequence[Mapping[str, Any]], points: int) -> list[dict[str, Any]]:
    """At most ``points`` evenly spaced rows of ``curve``, first and last included."""
    if points < 2 or len(curve) <= points:
        return [dict(r) for r in curve]
    step = (len(curve) - 1) / (points - 1)
    return [dict(curve[round(i * step)]) for i in range(points)]


def training_jobs(store: Store, campaign: str, points: int = 500) -> list[dict[str, Any]]:
    """The campaign's training jobs in the shape of the module docstring."""
    with store.read() as conn:
        uses = conn.execute(
            "SELECT training_key, policy FROM trials WHERE campaign = ? AND training_key IS NOT NULL"
            " GROUP BY training_key, policy ORDER BY MIN(ord)",
            (campaign,),
        ).fetchall()
    policies: dict[str, list[str]] = {}
    for key, policy in uses:
        policies.setdefault(key, []).append(policy)
    out = []
    for job in store.jobs(campaign):
        live = job_live(store, job["key"], campaign)
        curve = learning_curve(store, job["key"])
        out.append({
            "job": job["key"], "kind": job["kind"], "policy_type": job["policy_type"],
            "object": job["object"], "policies": policies.get(job["key"], []),
            "state": job["state"], "attempts": job["attempts"], "error": job["error"],
            **{f: live.get(f) for f in LIVE_FIELDS},
            "curve": thin(curve, points), "curve_points": len(curve),
        })  # fmt: skip
    return out
