"""A campaign's trials: paged and filtered, one of them, its MCAP log.

    GET /campaigns/{name}/trials?offset&limit&state&policy&object&block&trained_on&condition&success
    GET /campaigns/{name}/trials/{key}        every column of one (a unique prefix will do)
    GET /campaigns/{name}/trials/{key}/mcap   its log, if it lies inside the state directory
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query
from fastapi.responses import FileResponse

from orchestrator.service.app_state import KEY_RE, Auth, Service, Svc
from orchestrator.service.auth import User
from orchestrator.service.models import TrialDetail, TrialPage
from orchestrator.service.routes import refusals

router = APIRouter(tags=["trials"])


@router.get("/campaigns/{name}/trials", response_model=TrialPage, responses=refusals(400, 404))
def trials(
    name: str, svc: Svc, user: Auth,
    offset: Annotated[int, Query(ge=0)] = 0,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
    state: Annotated[str | None, Query(description="States, comma-separated.")] = None,
    policy: str | None = None, object: str | None = None,
    block: str | None = None, trained_on: str | None = None, condition: str | None = None,
    success: bool | None = None,
) -> dict[str, Any]:  # fmt: skip
    """The campaign's trials in expansion order, those matching every filter given."""
    svc.campaign(name, user)
    wanted = {"policy": policy, "object": object, "block": block, "trained_on": trained_on,
              "condition": condition}  # fmt: skip
    wanted = {k: v for k, v in wanted.items() if v is not None}
    states = state.split(",") if state else None
    rows = [
        r for r in svc.store.trial_rows(name, states=states)
        if all(str(r[k]) == v for k, v in wanted.items())
        and (success is None or r["success"] is success)
    ]  # fmt: skip
    return {"campaign": name, "total": len(rows), "offset": offset, "limit": limit,
            "trials": rows[offset : offset + limit]}  # fmt: skip


def _one_trial(name: str, key: str, svc: Service, user: User) -> dict[str, Any]:
    svc.campaign(name, user)
    if not KEY_RE.fullmatch(key):
        raise HTTPException(400, f"{key!r} is not a trial key")
    trial = svc.store.trial(key)
    if trial["campaign"] != name:
        raise HTTPException(404, f"no trial {key!r} in campaign {name!r}")
    return trial


@router.get("/campaigns/{name}/trials/{key}", response_model=TrialDetail, responses=refusals(400, 404))
def trial(name: str, key: str, svc: Svc, user: Auth) -> dict[str, Any]:
    """Every column of one trial (``key`` may be a unique prefix of 6 characters or more)."""
    return _one_trial(name, key, svc, user)


@router.get(
    "/campaigns/{name}/trials/{key}/mcap", response_class=FileResponse, responses={
        200: {"description": "The trial's MCAP log.",
              "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}},
        **refusals(400, 404),
    },
)  # fmt: skip
def trial_mcap(name: str, key: str, svc: Svc, user: Auth) -> FileResponse:
    """The trial's MCAP log (sensors, commands, contacts, phases, outcome)."""
    trial = _one_trial(name, key, svc, user)
    root = svc.store.layout.root.resolve()
    path = Path(trial["mcap_path"]).resolve() if trial.get("mcap_path") else None
    # The store's own path is trusted only inside the state directory.
    if path is None or not path.is_relative_to(root) or not path.is_file():
        raise HTTPException(404, f"trial {trial['key']} has no MCAP log")
    return FileResponse(path, media_type="application/octet-stream", filename=f"{trial['key']}.mcap")
