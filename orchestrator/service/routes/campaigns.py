"""Campaigns: submit one (a YAML body), list them, look at one, cancel, resume.

    POST /campaigns?priority=N&source=NAME&as=NAME   submit YAML (the body); 201
    GET  /campaigns                                   the campaigns this token may see
    GET  /campaigns/{name}                            one, with progress and its newest events
    POST /campaigns/{name}/cancel | /resume

The body of ``POST /campaigns`` is read raw (the YAML loader locates every problem by
line and column, which a parsed body would lose), so the OpenAPI document describes
it through ``openapi_extra``: ``spec_request_body`` below.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.concurrency import run_in_threadpool

from orchestrator.service.app_state import MAX_BODY_BYTES, MAX_TRIALS, NAME_RE, Auth, Svc
from orchestrator.service.models import CampaignList, CampaignProgress, CampaignSummary
from orchestrator.service.queue import managed_campaigns
from orchestrator.service.routes import refusals

SOURCE_RE = re.compile(r"[^A-Za-z0-9_.-]")
SPEC_MEDIA_TYPES = ("application/yaml", "text/yaml")
SPEC_SCHEMA_REF = "#/components/schemas/CampaignSpec"
"""The server's OpenAPI document carries the spec's JSON schema under this name."""
NEWEST_EVENTS = 20


def spec_request_body(max_body_bytes: int) -> dict[str, Any]:
    """The OpenAPI ``requestBody`` of ``POST /campaigns`` for a service taking ``max_body_bytes``."""
    return {
        "required": True,
        "description": (
            "The campaign spec, YAML text as `graspcamp validate` reads it (UTF-8; YAML 1.2 "
            f"core-schema meaning). At most {max_body_bytes} bytes: a larger body is refused "
            f"with 413 before it is read. At most {MAX_TRIALS} trials after expansion (422). "
            "Any content type is read as YAML; these two are the ones to send."
        ),
        "content": {
            media: {"schema": {"$ref": SPEC_SCHEMA_REF}, "x-max-body-bytes": max_body_bytes}
            for media in SPEC_MEDIA_TYPES
        },
    }


router = APIRouter(tags=["campaigns"])


@router.post(
    "/campaigns", status_code=201, response_model=CampaignSummary,
    responses=refusals(400, 404, 409, 413, 422),
    openapi_extra={"requestBody": spec_request_body(MAX_BODY_BYTES)},
)  # fmt: skip
async def submit(
    request: Request, svc: Svc, user: Auth,
    priority: Annotated[int, Query(ge=-1000, le=1000, description="Higher starts sooner.")] = 0,
    source: Annotated[str, Query(max_length=200, description="The file name messages cite.")] = "submitted.yaml",
    as_name: Annotated[str | None, Query(alias="as", max_length=64, json_schema_extra={"pattern": NAME_RE.pattern},
                                         description="Run it under this name, not the spec's.")] = None,
) -> dict[str, Any]:  # fmt: skip
    """Validate, expand and store a campaign (all or nothing); the queue starts it."""
    body = await request.body()
    source = SOURCE_RE.sub("_", Path(source).name) or "submitted.yaml"
    try:
        text = body.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise HTTPException(422, f"{source}: the spec is not UTF-8 text (byte {e.start})") from e
    return await run_in_threadpool(svc.submit, text, source, user, priority, as_name)


@router.get("/campaigns", response_model=CampaignList)
def list_campaigns(svc: Svc, user: Auth) -> dict[str, Any]:
    """The campaigns this token may see, oldest first."""
    managed = managed_campaigns(svc.store)
    order = svc.queue.order()
    records = [r for r in svc.store.campaigns() if user.may_see(r.owner)]
    return {"campaigns": [{**svc.summary(r, order), "service": r.name in managed} for r in records]}


@router.get("/campaigns/{name}", response_model=CampaignProgress, responses=refusals(400, 404))
def get_campaign(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
    """One campaign: its summary, live progress and newest events."""
    record = svc.campaign(name, user)
    out = svc.progress(record)
    latest: list[dict[str, Any]] = []
    page = svc.store.events(name)
    while page:  # the store pages events oldest first; keep the newest
        latest = (latest + page)[-NEWEST_EVENTS:]
        page = svc.store.events(name, after_id=page[-1]["id"]) if len(page) == 1000 else []
    out["events"] = latest
    out["service"] = name in managed_campaigns(svc.store)  # resumable through the service
    return out


@router.post("/campaigns/{name}/cancel", response_model=CampaignSummary, responses=refusals(400, 404, 409))
def cancel(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
    """Cancel its unfinished trials; a running campaign stops at its next poll."""
    record = svc.campaign(name, user)
    if record.state in ("done", "imported"):
        raise HTTPException(409, f"campaign {name!r} is {record.state}; there is nothing to cancel")
    svc.queue.cancel(name)
    return svc.summary(svc.store.campaign(name))


@router.post("/campaigns/{name}/resume", response_model=CampaignSummary, responses=refusals(400, 404, 409))
def resume(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
    """Queue a stopped or cancelled campaign of the service's again."""
    record = svc.campaign(name, user)
    if name not in managed_campaigns(svc.store):
        raise HTTPException(409, f"campaign {name!r} was run locally; resume it with `graspcamp resume`")
    if record.state in ("queued", "running", "imported"):
        raise HTTPException(409, f"campaign {name!r} is {record.state}")
    svc.queue.resume(name)
    return svc.summary(svc.store.campaign(name))
