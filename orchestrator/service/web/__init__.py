"""The web view of the lab, served by ``graspcamp serve`` at ``/`` on the API's port.

The pages are static files (``static/``: HTML, vanilla JavaScript modules, CSS; no
build step, nothing fetched from the internet) that read the same JSON API the CLI
uses, with the token the user typed kept in the browser's ``sessionStorage``. The
HTML carries no data, so a page can show only what the API shows that token.

- ``pages``: ``GET /`` and ``GET /web/{file}`` (no token: they hold no data), served
  with a Content-Security-Policy that allows nothing but this origin.
- ``api``: the few JSON routes the pages need beyond ``orchestrator.service.server``'s
  (``/me``, ``/queue``, ``/campaigns/{name}/cells``, ``/campaigns/{name}/training``,
  ``/stations``); each needs a token and answers as the service's routes do.
"""

from __future__ import annotations

from fastapi import APIRouter


def web_router() -> APIRouter:
    """Every route of the web view (pages and their JSON routes)."""
    from orchestrator.service.web.api import api_router
    from orchestrator.service.web.pages import pages_router

    router = APIRouter()
    router.include_router(pages_router())
    router.include_router(api_router())
    return router
