"""``GET /workers``: the Ray nodes the service runs trials on."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from orchestrator.service.app_state import Auth
from orchestrator.service.models import WorkerList

router = APIRouter(tags=["cluster"])


@router.get("/workers", response_model=WorkerList)
def workers(user: Auth) -> dict[str, Any]:
    """Every node Ray knows: address, liveness, CPUs (free), stations, labels."""
    from orchestrator.run.cluster import nodes

    return {"workers": nodes()}
