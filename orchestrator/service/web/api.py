"""The JSON routes the web pages need beyond ``orchestrator.service.server``'s.

    GET /me                              who the token is: {"name", "admin"}
    GET /queue                           {"slots", "running", "order"}: why queued ones wait
    GET /campaigns/{name}/cells          the report's live figures, without files or plots
    GET /campaigns/{name}/facets         the values each trial filter can take
    GET /campaigns/{name}/training       training jobs and learning curves (see .training)
    GET /stations                        station agents, readiness, operators, the trial each
                                         operator is asked about, campaigns waiting and why

Each needs a token; a campaign another user owns answers 404, as in the service.
"""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Query
from fastapi.concurrency import run_in_threadpool

from orchestrator.service.app_state import ENDED, Auth, Service, Svc
from orchestrator.service.models import CampaignCells, CampaignTraining, Me, QueueState, StationList
from orchestrator.service.web.training import MAX_POINTS, training_jobs
from orchestrator.store.schema import CampaignRecord
from workers.contract import Backend


def campaign_cells(svc: Service, name: str) -> dict[str, Any]:
    """The report's JSON contract plus what a reader of it needs (counts, notes, alpha)."""
    from orchestrator.reporting import build_campaign_report
    from results.report import report_json

    report = build_campaign_report(svc.store, name)
    out = report_json(report)
    for entry, comparison in zip(out["comparisons"], report.comparisons, strict=True):
        r = comparison.result
        entry["notes"] = [*comparison.notes, *(r.notes if r else ())]
    out.update(
        done=report.done, errored=report.errored, unfinished=report.unfinished,
        notes=list(report.notes), alpha=report.plan.alpha, correction=report.plan.correction,
    )  # fmt: skip
    return out


FACETS = ("policy", "object", "condition", "block", "trained_on", "state")


def campaign_facets(svc: Service, name: str) -> dict[str, list[str]]:
    """Distinct values of each filterable trial column, in expansion order."""
    out: dict[str, list[str]] = {}
    with svc.store.read() as conn:
        for column in FACETS:  # fixed names, never user input
            rows = conn.execute(
                f"SELECT {column} FROM trials WHERE campaign = ? AND {column} IS NOT NULL"
                f" GROUP BY {column} ORDER BY MIN(ord)",
                (name,),
            ).fetchall()
            out[column] = [str(r[0]) for r in rows]
    return out


def station_trials(svc: Service, visible: list[str]) -> dict[str, dict[str, Any]]:
    """Per station named by a visible unfinished campaign: its running trials and pending count."""
    out: dict[str, dict[str, Any]] = {}
    with svc.store.read() as conn:
        for campaign in visible:
            rows = conn.execute(
                "SELECT key, object, state, started_at, backend FROM trials WHERE campaign = ?"
                " AND state IN ('pending', 'running') AND backend LIKE 'station:%' ORDER BY ord",
                (campaign,),
            ).fetchall()
            for key, obj, state, started_at, backend in rows:
                entry = out.setdefault(Backend.parse(backend).name, {"running": [], "pending": 0})
                if state == "running":
                    entry["running"].append(
                        {"campaign": campaign, "key": key, "object": obj, "started_at": started_at}
                    )
                else:
                    entry["pending"] += 1
    return out


def stations(svc: Service, visible: list[CampaignRecord]) -> dict[str, Any]:
    """The agents the cluster runs, merged with what the visible unfinished campaigns
    ask of stations: their trials there, and why a campaign waits for one (``waiting``,
    the per-station reasons its scheduler publishes)."""
    from orchestrator.run.cluster import nodes
    from workers.stations import stations_overview

    error = None
    try:
        agents = stations_overview()
        where = {n["node"]: n["address"].rpartition(":")[0] for n in nodes()}
        for agent in agents:  # the node's address reads better than Ray's node id
            agent["node"] = where.get(agent.get("node_id", ""), agent.get("node_id"))
    except Exception as e:  # Ray unreachable for a moment: say so, still list the waits
        agents, error = [], f"cannot list the station agents: {type(e).__name__}: {e}"
    names = {r.name for r in visible}
    rows = {a["station"]: {**a, "running": [], "pending": 0, "waiting": []} for a in agents}

    def row(name: str) -> dict[str, Any]:
        return rows.setdefault(name, {
            "station": name, "ready": False, "operator": None, "asking": None,
            "running": [], "pending": 0, "waiting": [],
            "reason": f"no agent runs for station {name!r}: run `graspcamp worker start "
                      f"--station {name} --driver ID` on its machine",
        })  # fmt: skip

    for name, wait in station_trials(svc, sorted(names)).items():
        row(name).update(wait)
    for record in visible:
        for wait in record.waiting:
            row(wait["station"])["waiting"].append({"campaign": record.name, "reason": wait["reason"]})
    for entry in rows.values():  # another user's trial is not this token's to see
        asking = entry.get("asking")
        if asking and asking.get("campaign") not in names:
            entry["asking"] = {"kind": asking.get("kind"), "hidden": True}
    return {"stations": [rows[n] for n in sorted(rows)], "error": error}


def api_router() -> APIRouter:
    router = APIRouter()

    @router.get("/me", response_model=Me)
    def me(user: Auth) -> dict[str, Any]:
        return {"name": user.name, "admin": user.admin}

    @router.get("/queue", response_model=QueueState)
    def queue(svc: Svc, user: Auth) -> dict[str, Any]:
        owners = {r.name: r.owner for r in svc.store.campaigns(states=["queued"])}
        order = [n for n in svc.queue.order() if user.may_see(owners.get(n))]
        return {"slots": svc.queue.slots(), "running": len(svc.queue.running()), "order": order}

    @router.get("/campaigns/{name}/cells", response_model=CampaignCells)
    def cells(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
        svc.campaign(name, user)
        return campaign_cells(svc, name)

    @router.get("/campaigns/{name}/facets")
    def facets(name: str, svc: Svc, user: Auth) -> dict[str, list[str]]:
        svc.campaign(name, user)
        return campaign_facets(svc, name)

    @router.get("/campaigns/{name}/training", response_model=CampaignTraining)
    def training(
        name: str, svc: Svc, user: Auth,
        points: Annotated[int, Query(ge=2, le=MAX_POINTS)] = 500,
    ) -> dict[str, Any]:  # fmt: skip
        svc.campaign(name, user)
        return {"campaign": name, "jobs": training_jobs(svc.store, name, points)}

    @router.get("/stations", response_model=StationList)
    async def station_list(svc: Svc, user: Auth) -> dict[str, Any]:
        visible = [r for r in svc.store.campaigns() if user.may_see(r.owner) and r.state not in ENDED]
        # stations_overview waits on Ray actors (seconds at worst): not on the event loop.
        return await run_in_threadpool(stations, svc, visible)

    return router
