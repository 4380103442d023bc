"""``GET /health``: liveness and version, the one JSON route that needs no token."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from orchestrator import __version__
from orchestrator.service.models import Health

router = APIRouter(tags=["health"])


@router.get("/health", response_model=Health)
def health() -> dict[str, Any]:
    """Liveness, and which graspcamp answers."""
    return {"status": "ok", "version": __version__}
