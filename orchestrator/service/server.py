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

from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse

from orchestrator import __version__
from orchestrator.errors import GraspcampError
from orchestrator.service.app_state import ENDED, MAX_BODY_BYTES, MAX_TRIALS, Auth, Service, Svc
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

# What the web view and older callers import from here.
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
        store_path: the SQLite store (default ``orchestrator.store.layout.store_path()``).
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
    )  # fmt: skip
    for kind in (GraspcampError, WorkerError, ResultsError):
        app.add_exception_handler(kind, deliberate_error)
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
    """FastAPI's document plus what it cannot see: the YAML body of ``POST /campaigns``
    (the campaign spec's JSON schema, under ``components/schemas``) and the body limit."""
    from orchestrator.campaign.spec import CampaignSpec

    doc = get_openapi(
        title=app.title, version=app.version, description=app.description, routes=app.routes
    )
    spec = CampaignSpec.model_json_schema(ref_template="#/components/schemas/{model}")
    schemas = doc.setdefault("components", {}).setdefault("schemas", {})
    for name, schema in {**spec.pop("$defs", {}), "CampaignSpec": spec}.items():
        if name in schemas:  # a response model of the same name would be shadowed silently
            raise RuntimeError(f"OpenAPI schema name {name!r} is both a response and a spec model")
        schemas[name] = schema
    doc["paths"]["/campaigns"]["post"]["requestBody"] = campaigns.spec_request_body(max_body_bytes)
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
