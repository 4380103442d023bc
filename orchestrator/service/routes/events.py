"""``GET /campaigns/{name}/events``: a campaign's progress as server-sent events.

Each ``progress`` event's data is the JSON of ``GET /campaigns/{name}`` less its events
(``models.CampaignSnapshot``), sent when something
but the clock changed, and at least every ``SSE_REFRESH_S``; an ``end`` event (the
same data) closes the stream once the campaign will not move without a resume.
"""

from __future__ import annotations

import asyncio
import json
import time
from collections.abc import AsyncIterator

from fastapi import APIRouter
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import StreamingResponse

from orchestrator.service.app_state import Auth, Service, Svc
from orchestrator.service.routes import refusals

SSE_POLL_S = 0.5
SSE_REFRESH_S = 2.0
CLOCK_FIELDS = ("rate", "eta_s", "elapsed_s")  # change every poll; not news on their own

# OpenAPI 3.1 reads an event stream's schema as the schema of each event.
EVENT_SCHEMA = {
    "type": "object", "required": ["event", "data"],
    "properties": {
        "event": {"enum": ["progress", "end"]},
        "data": {"type": "string", "contentMediaType": "application/json",
                 "contentSchema": {"$ref": "#/components/schemas/CampaignSnapshot"}},
    },
}  # fmt: skip

router = APIRouter(tags=["campaigns"])


@router.get(
    "/campaigns/{name}/events", response_class=StreamingResponse, responses={
        200: {"description": "`progress` events until an `end` event; each event's data is "
                             "the JSON of a `CampaignSnapshot`.",
              "content": {"text/event-stream": {"schema": EVENT_SCHEMA}}},
        **refusals(400, 404),
    },
)  # fmt: skip
async def events(name: str, svc: Svc, user: Auth) -> StreamingResponse:
    """Follow a campaign's progress until it ends."""
    await run_in_threadpool(svc.campaign, name, user)
    return StreamingResponse(
        _stream(svc, name), media_type="text/event-stream",
        headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
    )  # fmt: skip


async def _stream(svc: Service, name: str) -> AsyncIterator[str]:
    last: str | None = None
    sent = 0.0
    while True:
        ended, snap = await run_in_threadpool(svc.ended, name)
        data = json.dumps(snap, default=str)
        changed = json.dumps({k: v for k, v in snap.items() if k not in CLOCK_FIELDS}, default=str)
        now = time.monotonic()
        if ended:
            yield f"event: end\ndata: {data}\n\n"
            return
        if changed != last or now - sent >= SSE_REFRESH_S:
            yield f"event: progress\ndata: {data}\n\n"
            last, sent = changed, now
        await asyncio.sleep(SSE_POLL_S)
