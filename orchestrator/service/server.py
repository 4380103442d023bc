"""The HTTP service ``graspcamp serve``: campaigns submitted, queued, run, watched, reported.

``create_app`` composes the routers of ``orchestrator.service.routes`` (one per
resource) and the web view's (``orchestrator.service.web``) around one ``Service``
(``orchestrator.service.app_state``). Every route but ``/health``, ``/openapi.json``
and the web pages needs ``Authorization: Bearer <token>``; the OpenAPI document at
``/openapi.json`` says which (security scheme ``token``), what each JSON answer holds
(``orchestrator.service.models``) and what ``POST /campaigns`` takes (YAML).

    GET  /health                                   liveness, no auth
    POST /campaigns?priority=N&source=NAME&as=NAME  submit YAML (the body); 201
    GET  /campaigns                                 the campaigns this token may see
    GET  /campaigns/{name}                          one, with progress
    POST /campaigns/{name}/cancel | /resume
    GET  /campaigns/{name}/events                   server-sent progress events
    GET  /campaigns/{name}/report?format=json|md|html
    POST /campaigns/{name}/report/files             (re)write the report; lists its files
    GET  /campaigns/{name}/report/files/{file}
    GET  /campaigns/{name}/trials?offset&limit&state&policy&object&success&...
    GET  /campaigns/{name}/trials/{key}  |  /trials/{key}/mcap
    GET  /workers                                   Ray nodes
    GET  /artifacts  |  /artifacts/{key}            training artifacts
    GET  /  and /web/{file}                         the web view: no data in it; its own
                                                    JSON routes need a token

Hostile input is refused before anything is written: bodies over ``max_body_bytes``
(413), YAML that ``orchestrator.campaign.yaml_source`` refuses (alias bombs, deep
nesting: 422 with the located message), names and keys that are not plain
identifiers (400), and files outside the state directory (404).
"""

from __future__ import annotations

import re
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import Depends, FastAPI, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse

from orchestrator import __version__
from orchestrator.errors import GraspcampError
from orchestrator.service.app_state import (
    ENDED,
    KEY_RE,
    MAX_BODY_BYTES,
    MAX_TRIALS,
    NAME_RE,
    Auth,
    Service,
    Svc,
    known_query_only,
)
from orchestrator.service.queue import CampaignQueue, RunCampaign
from orchestrator.service.routes import (
    artifacts,
    campaigns,
    cluster,
    events,
    health,
    reports,
    trials,
)
from orchestrator.service.web import web_router
from orchestrator.store.sqlite import Store
from results.errors import ResultsError
from workers.errors import WorkerError

# Importable from here as before the routes moved out (tests and scripts use them).
__all__ = ["ENDED", "MAX_BODY_BYTES", "MAX_TRIALS", "Auth", "Service", "Svc", "create_app",
           "serve_forever", "warn_if_exposed"]  # fmt: skip

ROUTERS = (health.router, campaigns.router, events.router, reports.router, trials.router,
           cluster.router, artifacts.router)  # fmt: skip


def status_of(error: Exception) -> int:
    """The HTTP status of one of our deliberate errors (a spec refused, a name unknown...)."""
    from orchestrator.campaign.errors import SpecError
    from orchestrator.store.sqlite import (
        CampaignBusyError,
        CampaignExistsError,
        UnknownCampaignError,
        UnknownTrialError,
    )

    for kind, code in ((SpecError, 422), (UnknownCampaignError, 404), (UnknownTrialError, 404),
                       (CampaignExistsError, 409), (CampaignBusyError, 409)):  # fmt: skip
        if isinstance(error, kind):
            return code
    return 422 if isinstance(error, WorkerError | ResultsError) else 400


async def deliberate_error(request: Request, error: Exception) -> JSONResponse:
    """Our errors as ``ErrorAnswer`` JSON: the message, and each located issue of a spec."""
    body: dict[str, Any] = {"detail": str(error)}
    issues = getattr(error, "issues", None)
    if issues:
        body["issues"] = [str(i) for i in issues]
    return JSONResponse(body, status_code=status_of(error))


async def method_not_allowed(request: Request, error: Exception) -> JSONResponse:
    """405 whose ``Allow`` lists every method of the path: Starlette names only those of
    the first route that matched it, and ``GET`` and ``POST /campaigns`` are two routes."""
    first = getattr(error, "headers", None) or {}
    allowed = {m.strip() for m in first.get("Allow", "").split(",") if m.strip()}
    for template, item in request.app.openapi()["paths"].items():
        if re.fullmatch(re.sub(r"\\{[^/]+?\\}", "[^/]+", re.escape(template)), request.url.path):
            allowed.update(method.upper() for method in item)
    return JSONResponse(
        {"detail": "Method Not Allowed"}, status_code=405, headers={"Allow": ", ".join(sorted(allowed))}
    )


def create_app(
    store_path: str | Path | None = None,
    *,
    ray_address: str | None = None,
    max_running: int | Callable[[], int] | None = None,
    max_body_bytes: int = MAX_BODY_BYTES,
    run: RunCampaign | None = None,
    queue_poll_s: float = 1.0,
) -> FastAPI:
    """The FastAPI app; the queue starts with the app (lifespan) and stops with it.

    Args:
        store_path: the SQLite store (default the store of ``orchestrator.store.layout.Layout.from_env()``).
        ray_address: the Ray cluster to run on (None: a local Ray, or the one
            this process already has).
        max_running: campaigns running at once, or a function saying it (default:
            one per 2 cluster CPUs, re-read as workers come and go).
        max_body_bytes: the largest request body taken (413 beyond).
        run: the campaign runner (default ``orchestrator.run.scheduler.run_campaign``).
    """

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        from orchestrator.run.scheduler import connect_ray, run_campaign
        from orchestrator.service.queue import ray_slots

        store = Store(store_path)
        await run_in_threadpool(connect_ray, ray_address)
        slots: Callable[[], int]
        if max_running is None:
            slots = ray_slots
        elif callable(max_running):
            slots = max_running
        else:
            fixed = max_running
            slots = lambda: fixed  # noqa: E731
        queue = CampaignQueue(
            store, run or run_campaign, ray_address=ray_address, slots=slots, poll_s=queue_poll_s
        )
        queue.start()
        app.state.service = Service(store, queue)
        try:
            yield
        finally:
            await run_in_threadpool(queue.shutdown)
            store.close()

    app = FastAPI(
        title="graspcamp", version=__version__, lifespan=lifespan, max_body_size=max_body_bytes,
        # Swagger UI and ReDoc load their scripts from a CDN; the service fetches nothing
        # from the internet, so the document is served and the viewer is the reader's.
        docs_url=None, redoc_url=None,
        description="Robot-grasping campaigns: submit a YAML spec, watch it run, read its report.",
        dependencies=[Depends(known_query_only)],
    )  # fmt: skip
    for kind in (GraspcampError, WorkerError, ResultsError):
        app.add_exception_handler(kind, deliberate_error)
    app.add_exception_handler(405, method_not_allowed)
    for router in ROUTERS:
        app.include_router(router)
    app.include_router(web_router())

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            app.openapi_schema = openapi_document(app, max_body_bytes)
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    return app


def openapi_document(app: FastAPI, max_body_bytes: int) -> dict[str, Any]:
    """FastAPI's document plus what it cannot see in the routes' signatures.

    - The YAML body of ``POST /campaigns``: the campaign spec's JSON schema (under
      ``components/schemas``) and the body limit.
    - What the shared dependencies refuse, on every route that has them (the web view's
      too): 401 where the token is needed, and for a ``{name}`` or ``{key}`` in the path
      the pattern ``Service.campaign`` and the trial routes check, with 400 and 404.
    """
    from orchestrator.campaign.spec import CampaignSpec
    from orchestrator.service.models import CampaignSnapshot
    from orchestrator.service.routes import refusal_object

    doc = get_openapi(
        title=app.title, version=app.version, description=app.description, routes=app.routes
    )
    schemas = doc.setdefault("components", {}).setdefault("schemas", {})
    for model in (CampaignSpec, CampaignSnapshot):  # referenced by hand: the body, the events
        schema = model.model_json_schema(ref_template="#/components/schemas/{model}")
        for name, part in {**schema.pop("$defs", {}), model.__name__: schema}.items():
            if schemas.setdefault(name, part) != part:  # two models of one name: say so
                raise RuntimeError(f"two OpenAPI schemas are called {name!r}")
    doc["paths"]["/campaigns"]["post"]["requestBody"] = campaigns.spec_request_body(max_body_bytes)
    patterns = {"name": NAME_RE.pattern, "key": f"^{KEY_RE.pattern}$"}
    for operation in (op for item in doc["paths"].values() for op in item.values()):
        responses = operation.setdefault("responses", {})
        # Every route can refuse a query parameter it does not take (``known_query_only``),
        # and FastAPI's own 422 (a list of problems) is one of the shapes ErrorAnswer allows.
        responses["422"] = refusal_object(422)
        if operation.get("security"):
            responses.setdefault("401", refusal_object(401))
        for parameter in operation.get("parameters", []):
            if parameter["in"] == "path" and parameter["name"] in patterns:
                parameter["schema"].setdefault("pattern", patterns[parameter["name"]])
                for code in (400, 404):
                    responses.setdefault(str(code), refusal_object(code))
    return doc


def warn_if_exposed(host: str, echo: Callable[[str], Any]) -> None:
    """Say plainly what binding beyond loopback means."""
    if host in ("127.0.0.1", "localhost", "::1"):
        return
    echo(
        f"warning: serving on {host}: anyone who can reach this port can try tokens, and HTTP "
        "carries them in clear text; put a TLS proxy in front for a network you do not trust"
    )


def serve_forever(app: FastAPI, host: str, port: int) -> None:
    """Run ``app`` under uvicorn until SIGINT/SIGTERM (then the queue stops cleanly)."""
    import uvicorn

    uvicorn.run(app, host=host, port=port, log_level="info", timeout_graceful_shutdown=30)
