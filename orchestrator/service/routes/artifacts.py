"""Training artifacts (fitted and trained policies): listed, and downloaded by key.

A user sees the artifacts that one of their campaigns uses; admins every one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fastapi import APIRouter, HTTPException
from fastapi.responses import Response

from orchestrator.service.app_state import KEY_RE, Auth, Service, Svc
from orchestrator.service.auth import User
from orchestrator.service.models import ArtifactList
from orchestrator.service.routes import refusals

if TYPE_CHECKING:
    from orchestrator.store.artifacts import ArtifactStore

router = APIRouter(tags=["artifacts"])


def _artifact_store(svc: Service) -> ArtifactStore:
    from orchestrator.store.artifacts import ArtifactStore

    return ArtifactStore(svc.store.layout.artifacts)


def _may_see(svc: Service, user: User, campaigns: tuple[str, ...]) -> bool:
    if user.admin:
        return True
    owners = {r.name: r.owner for r in svc.store.campaigns()}
    return any(owners.get(c) == user.name for c in campaigns)


@router.get("/artifacts", response_model=ArtifactList)
def artifacts(svc: Svc, user: Auth) -> dict[str, Any]:
    """The artifacts this token may see, with their sidecars."""
    infos = _artifact_store(svc).entries()
    return {"artifacts": [i.to_dict() for i in infos if _may_see(svc, user, i.campaigns)]}


@router.get(
    "/artifacts/{key}", response_class=Response, responses={
        200: {"description": "The artifact's bytes.",
              "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}},
        **refusals(400, 404),
    },
)  # fmt: skip
def artifact(key: str, svc: Svc, user: Auth) -> Response:
    """One artifact, as stored."""
    if not KEY_RE.fullmatch(key):
        raise HTTPException(400, f"{key!r} is not an artifact key")
    store = _artifact_store(svc)
    if not store.has(key) or not _may_see(svc, user, store.info(key).campaigns):
        raise HTTPException(404, f"no artifact {key!r}")
    return Response(store.get(key), media_type="application/octet-stream")
