"""The HTTP service ``graspcamp serve``: campaigns submitted, queued, run, watched, reported.

Routes (every one but ``/health`` needs ``Authorization: Bearer <token>``):

    GET  /health                                   liveness, no auth
    POST /campaigns?priority=N&source=NAME          submit YAML (the body); 201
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
    GET  /  and /web/{file}                         the web view (``orchestrator.service.web``): no
                                                    data in it; its own JSON routes need a token

Users see, cancel and resume their own campaigns; admins every one. Another
user's campaign answers 404, as a missing one does (a submission under its name
too: 404, where one's own name answers 409). Hostile input is refused
before anything is written: bodies over ``max_body_bytes`` (413), YAML that
``orchestrator.campaign.yaml_source`` refuses (alias bombs, deep nesting: 422 with the
located message), names and keys that are not plain identifiers (400), and
files outside the state directory (404).
"""

from __future__ import annotations

import asyncio
import json
import re
import threading
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Annotated, Any

from fastapi import Depends, FastAPI, Header, HTTPException, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse

from orchestrator import __version__
from orchestrator.campaign.spec import CAMPAIGN_NAME_PATTERN
from orchestrator.errors import GraspcampError
from orchestrator.service.auth import User, authenticate, bearer_token
from orchestrator.service.queue import (
    CampaignQueue,
    RunCampaign,
    managed_campaigns,
    register_submission,
)
from orchestrator.store.sqlite import CampaignRecord, Store
from results.errors import ResultsError
from workers.errors import WorkerError

MAX_BODY_BYTES = 1 << 20  # a campaign spec is a few kB; 1 MiB is generous
MAX_TRIALS = 1_000_000
NAME_RE = re.compile(CAMPAIGN_NAME_PATTERN)
KEY_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{5,199}")
SOURCE_RE = re.compile(r"[^A-Za-z0-9_.-]")
REPORT_FORMATS = {"json": "application/json", "md": "text/markdown; charset=utf-8",
                  "html": "text/html; charset=utf-8"}  # fmt: skip
ENDED = ("done", "cancelled", "imported")
SSE_POLL_S = 0.5
SSE_REFRESH_S = 2.0


def _status_of(error: Exception) -> int:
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


class Service:
    """What the routes share: the store, the queue, and the progress of live runs."""

    def __init__(self, store: Store, queue: CampaignQueue) -> None:
        self.store = store
        self.queue = queue
        self._meters: dict[str, Any] = {}
        self._lock = threading.Lock()

    # ------------------------------------------------------------------ access
    def user(self, authorization: str | None) -> User:
        presented = bearer_token(authorization)
        user = authenticate(self.store, presented) if presented else None
        if user is None:
            raise HTTPException(
                401,
                "missing or invalid API token" if presented is None else "invalid API token",
                headers={"WWW-Authenticate": "Bearer"},
            )
        return user

    def campaign(self, name: str, user: User) -> CampaignRecord:
        """The campaign ``name`` if ``user`` may see it; 404 otherwise (also for others')."""
        if not NAME_RE.fullmatch(name):
            raise HTTPException(400, f"{name!r} is not a campaign name")
        record = self.store.find_campaign(name)
        if record is None or not user.may_see(record.owner):
            raise HTTPException(404, f"no campaign {name!r}")
        return record

    # -------------------------------------------------------------- submission
    def submit(
        self, text: str, source: str, user: User, priority: int, as_name: str | None = None
    ) -> dict[str, Any]:
        """Validate, expand and store a campaign (all or nothing), then wake the queue."""
        from orchestrator.campaign.plan import Plan
        from orchestrator.campaign.spec import load_text
        from orchestrator.run.prepare import prepare_campaign, rename

        spec = load_text(text, source)
        name = rename(spec, as_name).name if as_name is not None else spec.name
        total = Plan(spec).cell_count()  # arithmetic, before expanding: a huge spec costs nothing
        if total > MAX_TRIALS:
            raise HTTPException(
                422, f"{source}: expands to {total} trials; the service takes at most {MAX_TRIALS}"
            )
        # The name is checked inside the write transaction (BEGIN IMMEDIATE), so of racing
        # submissions of one name exactly one creates it and the others see it taken.
        with self.store.transaction() as conn:
            existing = self.store.find_campaign(name)
            if existing is not None:
                raise self._taken(name, existing, user)
            prepare_campaign(
                self.store, text=text, source=source, as_name=as_name, owner=user.name, priority=priority
            )
            register_submission(conn, name)
            self.store.add_event(name, "submitted", f"submitted by {user.name}", priority=priority)
        self.queue.wake()
        return self.summary(self.store.campaign(name))

    @staticmethod
    def _taken(name: str, existing: CampaignRecord, user: User) -> HTTPException:
        """409 for the user's own campaign; 404 for another's, as every route answers for it."""
        if user.may_see(existing.owner):
            return HTTPException(
                409,
                f"campaign {name!r} already exists (it is {existing.state}; resume it, "
                "or submit under another name with --as NAME, ?as=NAME over HTTP)",
            )
        return HTTPException(
            404,
            f"no campaign {name!r} of yours, and the name is not free: "
            "submit under another name with --as NAME (?as=NAME over HTTP)",
        )

    # ---------------------------------------------------------------- progress
    def summary(self, record: CampaignRecord, order: list[str] | None = None) -> dict[str, Any]:
        """Counts plus who, how urgent, and where it stands (``status --format json`` keys first).

        Args:
            order: the queue's start order, when the caller has it already.
        """
        from orchestrator.store.job_curves import training_progress

        out = self.store.counts(record.name)
        out["training"] = training_progress(self.store, record.name)
        out.update(
            state=record.state, owner=record.owner, priority=record.priority, note=record.note, waiting=record.waiting,
            spec_hash=record.spec_hash, created_at=record.created_at, started_at=record.started_at,
            finished_at=record.finished_at,
        )  # fmt: skip
        if record.state == "queued":
            order = self.queue.order() if order is None else order
            out["position"] = order.index(record.name) + 1 if record.name in order else None
        return out

    def progress(self, record: CampaignRecord) -> dict[str, Any]:
        """A ``Progress.to_dict()`` snapshot (what the live view draws) plus the summary fields."""
        from orchestrator.run.progress import RateMeter, snapshot

        with self._lock:
            meter = self._meters.setdefault(record.name, RateMeter())
            snap = snapshot(self.store, record.name, meter).to_dict()
        summary = self.summary(self.store.campaign(record.name))
        return {**summary, **snap, "position": summary.get("position")}

    def ended(self, name: str) -> tuple[bool, dict[str, Any]]:
        """(whether the campaign will not move again without a resume, its progress)."""
        running = name in self.queue.running()  # read before the state: see below
        snap = self.progress(self.store.campaign(name))
        # A run the queue stopped (preempted, shut down) passes through "stopped" on its way
        # back to "queued"; it has ended only if the queue was not running it before we looked.
        return snap["state"] in ENDED or (snap["state"] == "stopped" and not running), snap

    # ---------------------------------------------------------------- reports
    def report_dir(self, name: str) -> Path:
        """Where ``graspcamp run`` writes a campaign's report too: ``<state dir>/<campaign>/``."""
        return self.store.layout.campaign_dir(name)

    def report_files(self, name: str) -> dict[str, Path]:
        """(Re)write the campaign's report (md, html, json, plots); kind -> path."""
        from orchestrator.reporting import write_campaign_reports

        return write_campaign_reports(self.store, name, self.report_dir(name))


def _report_file_names() -> set[str]:
    from orchestrator.reporting import REPORT_FILES
    from results.plots import PLOT_TITLES

    return set(REPORT_FILES.values()) | set(PLOT_TITLES)


def _service(request: Request) -> Service:
    service: Service = request.app.state.service
    return service


def _user(request: Request, authorization: Annotated[str | None, Header()] = None) -> User:
    return _service(request).user(authorization)


Svc = Annotated[Service, Depends(_service)]
Auth = Annotated[User, Depends(_user)]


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
        docs_url=None, redoc_url=None,
    )  # fmt: skip

    @app.exception_handler(GraspcampError)
    @app.exception_handler(WorkerError)
    @app.exception_handler(ResultsError)
    async def deliberate_error(request: Request, error: Exception) -> JSONResponse:
        body: dict[str, Any] = {"detail": str(error)}
        issues = getattr(error, "issues", None)
        if issues:
            body["issues"] = [str(i) for i in issues]
        return JSONResponse(body, status_code=_status_of(error))

    @app.get("/health")
    def health() -> dict[str, Any]:
        return {"status": "ok", "version": __version__}

    @app.post("/campaigns", status_code=201)
    async def submit(
        request: Request, svc: Svc, user: Auth,
        priority: Annotated[int, Query(ge=-1000, le=1000)] = 0,
        source: Annotated[str, Query(max_length=200)] = "submitted.yaml",
        as_name: Annotated[str | None, Query(alias="as", max_length=64)] = None,
    ) -> dict[str, Any]:  # fmt: skip
        body = await request.body()
        source = SOURCE_RE.sub("_", Path(source).name) or "submitted.yaml"
        try:
            text = body.decode("utf-8-sig")
        except UnicodeDecodeError as e:
            raise HTTPException(422, f"{source}: the spec is not UTF-8 text (byte {e.start})") from e
        return await run_in_threadpool(svc.submit, text, source, user, priority, as_name)

    @app.get("/campaigns")
    def list_campaigns(svc: Svc, user: Auth) -> dict[str, Any]:
        managed = managed_campaigns(svc.store)
        order = svc.queue.order()
        records = [r for r in svc.store.campaigns() if user.may_see(r.owner)]
        return {"campaigns": [{**svc.summary(r, order), "service": r.name in managed} for r in records]}

    @app.get("/campaigns/{name}")
    def get_campaign(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
        record = svc.campaign(name, user)
        out = svc.progress(record)
        latest: list[dict[str, Any]] = []
        page = svc.store.events(name)
        while page:  # the store pages events oldest first; keep the newest 20
            latest = (latest + page)[-20:]
            page = svc.store.events(name, after_id=page[-1]["id"]) if len(page) == 1000 else []
        out["events"] = latest
        out["service"] = name in managed_campaigns(svc.store)  # resumable through the service
        return out

    @app.post("/campaigns/{name}/cancel")
    def cancel(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
        record = svc.campaign(name, user)
        if record.state in ("done", "imported"):
            raise HTTPException(409, f"campaign {name!r} is {record.state}; there is nothing to cancel")
        svc.queue.cancel(name)
        return svc.summary(svc.store.campaign(name))

    @app.post("/campaigns/{name}/resume")
    def resume(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
        record = svc.campaign(name, user)
        if name not in managed_campaigns(svc.store):
            raise HTTPException(409, f"campaign {name!r} was run locally; resume it with `graspcamp resume`")
        if record.state in ("queued", "running", "imported"):
            raise HTTPException(409, f"campaign {name!r} is {record.state}")
        svc.queue.resume(name)
        return svc.summary(svc.store.campaign(name))

    @app.get("/campaigns/{name}/events")
    async def events(name: str, svc: Svc, user: Auth) -> StreamingResponse:
        await run_in_threadpool(svc.campaign, name, user)

        async def stream() -> AsyncIterator[str]:
            last: str | None = None
            sent = 0.0
            while True:
                ended, snap = await run_in_threadpool(svc.ended, name)
                data = json.dumps(snap, default=str)
                changed = json.dumps({k: v for k, v in snap.items() if k not in ("rate", "eta_s", "elapsed_s")},
                                     default=str)  # fmt: skip
                now = time.monotonic()
                if ended:
                    yield f"event: end\ndata: {data}\n\n"
                    return
                if changed != last or now - sent >= SSE_REFRESH_S:
                    yield f"event: progress\ndata: {data}\n\n"
                    last, sent = changed, now
                await asyncio.sleep(SSE_POLL_S)

        return StreamingResponse(
            stream(), media_type="text/event-stream",
            headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
        )  # fmt: skip

    @app.get("/campaigns/{name}/report")
    def report(
        name: str, svc: Svc, user: Auth,
        format: Annotated[str, Query(pattern="^(json|md|html)$")] = "json",
    ) -> Response:  # fmt: skip
        svc.campaign(name, user)
        path = svc.report_files(name)[format]
        return Response(path.read_bytes(), media_type=REPORT_FORMATS[format])

    @app.post("/campaigns/{name}/report/files")
    def write_report(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
        svc.campaign(name, user)
        return {"campaign": name, "files": sorted(p.name for p in svc.report_files(name).values())}

    @app.get("/campaigns/{name}/report/files/{filename}")
    def report_file(name: str, filename: str, svc: Svc, user: Auth) -> FileResponse:
        svc.campaign(name, user)
        if filename not in _report_file_names():
            raise HTTPException(400, f"{filename!r} is not a report file name")
        directory = svc.report_dir(name).resolve()
        path = (directory / filename).resolve()
        if path.parent != directory or not path.is_file():
            raise HTTPException(404, f"no report file {filename!r}; POST .../report/files writes them")
        return FileResponse(path)

    @app.get("/campaigns/{name}/trials")
    def trials(
        name: str, svc: Svc, user: Auth,
        offset: Annotated[int, Query(ge=0)] = 0,
        limit: Annotated[int, Query(ge=1, le=1000)] = 100,
        state: str | None = None, policy: str | None = None, object: str | None = None,
        block: str | None = None, trained_on: str | None = None, condition: str | None = None,
        success: bool | None = None,
    ) -> dict[str, Any]:  # fmt: skip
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

    def one_trial(name: str, key: str, svc: Service, user: User) -> dict[str, Any]:
        svc.campaign(name, user)
        if not KEY_RE.fullmatch(key):
            raise HTTPException(400, f"{key!r} is not a trial key")
        trial = svc.store.trial(key)
        if trial["campaign"] != name:
            raise HTTPException(404, f"no trial {key!r} in campaign {name!r}")
        return trial

    @app.get("/campaigns/{name}/trials/{key}")
    def trial(name: str, key: str, svc: Svc, user: Auth) -> dict[str, Any]:
        return one_trial(name, key, svc, user)

    @app.get("/campaigns/{name}/trials/{key}/mcap")
    def trial_mcap(name: str, key: str, svc: Svc, user: Auth) -> FileResponse:
        trial = one_trial(name, key, svc, user)
        root = svc.store.layout.root.resolve()
        path = Path(trial["mcap_path"]).resolve() if trial.get("mcap_path") else None
        # The store's own path is trusted only inside the state directory.
        if path is None or not path.is_relative_to(root) or not path.is_file():
            raise HTTPException(404, f"trial {trial['key']} has no MCAP log")
        return FileResponse(path, media_type="application/octet-stream", filename=f"{trial['key']}.mcap")

    @app.get("/workers")
    def workers(user: Auth) -> dict[str, Any]:
        from orchestrator.run.cluster import nodes

        return {"workers": nodes()}

    def artifact_store(svc: Service) -> Any:
        from orchestrator.store.artifacts import ArtifactStore

        return ArtifactStore(svc.store.layout.artifacts)

    def may_see_artifact(svc: Service, user: User, campaigns: tuple[str, ...]) -> bool:
        if user.admin:
            return True
        owners = {r.name: r.owner for r in svc.store.campaigns()}
        return any(owners.get(c) == user.name for c in campaigns)

    @app.get("/artifacts")
    def artifacts(svc: Svc, user: Auth) -> dict[str, Any]:
        infos = artifact_store(svc).entries()
        return {"artifacts": [i.to_dict() for i in infos if may_see_artifact(svc, user, i.campaigns)]}

    @app.get("/artifacts/{key}")
    def artifact(key: str, svc: Svc, user: Auth) -> Response:
        if not KEY_RE.fullmatch(key):
            raise HTTPException(400, f"{key!r} is not an artifact key")
        store = artifact_store(svc)
        if not store.has(key) or not may_see_artifact(svc, user, store.info(key).campaigns):
            raise HTTPException(404, f"no artifact {key!r}")
        return Response(store.get(key), media_type="application/octet-stream")

    from orchestrator.service.web import web_router

    app.include_router(web_router())
    return app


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
