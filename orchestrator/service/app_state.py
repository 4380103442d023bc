"""What every route of the service shares: the ``Service`` (store, queue, live progress)
and the two dependencies a route declares, ``Svc`` (that service) and ``Auth`` (the
token's user).

``Auth`` is also what puts the bearer security scheme into the OpenAPI document: a
route that takes it needs ``Authorization: Bearer <token>``; one that does not
(``/health``, the web pages) needs nothing. A missing, malformed or unknown token is
401 with ``WWW-Authenticate: Bearer``, never 403.

Users see, cancel and resume their own campaigns; admins every one. Another user's
campaign answers 404, as a missing one does (a submission under its name too: 404,
where one's own name answers 409).
"""

from __future__ import annotations

import re
import threading
from pathlib import Path
from typing import Annotated, Any

from fastapi import Depends, HTTPException, Request, Security
from fastapi.routing import APIRoute
from fastapi.security import HTTPBearer

from orchestrator.campaign.spec import CAMPAIGN_NAME_PATTERN
from orchestrator.service.auth import TOKEN_PREFIX, User, authenticate, bearer_token
from orchestrator.service.queue import CampaignQueue, register_submission
from orchestrator.store.sqlite import CampaignRecord, Store

MAX_BODY_BYTES = 1 << 20  # a campaign spec is a few kB; 1 MiB is generous
MAX_TRIALS = 1_000_000
NAME_RE = re.compile(CAMPAIGN_NAME_PATTERN)
KEY_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{5,199}")
ENDED = ("done", "cancelled", "imported")
"""Campaign states that do not change again without a resume."""

BEARER = HTTPBearer(
    scheme_name="token",
    bearerFormat=f"{TOKEN_PREFIX}<43 characters>",
    description="An API token made by `graspcamp token create NAME` on the service's host.",
    # Our own check answers (401 with WWW-Authenticate, one message for every way of
    # getting it wrong); the scheme object is here for the OpenAPI document.
    auto_error=False,
)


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


def _service(request: Request) -> Service:
    service: Service = request.app.state.service
    return service


def _user(request: Request, _: Annotated[Any, Security(BEARER)]) -> User:
    # The header is read as sent (not as HTTPBearer parsed it): ``bearer_token`` decides.
    return _service(request).user(request.headers.get("authorization"))


def known_query_only(request: Request) -> None:
    """Refuse a query parameter the route does not take (422, with a did-you-mean).

    FastAPI ignores them, so ``/trials?sucess=false`` would list every trial as if
    filtered; an app-wide dependency, so that every route, the web view's too, says so.
    """
    route = request.scope.get("route")
    if not isinstance(route, APIRoute) or not route.include_in_schema:
        return  # the web pages hold no data and take nothing: a stray ?utm=... still loads them
    known = _query_names(route)
    for name in request.query_params:
        if name not in known:
            from orchestrator.campaign.errors import did_you_mean

            hint = did_you_mean(name, known) if known else "this route takes no query parameters"
            raise HTTPException(422, f"unknown query parameter {name!r}: {hint}")


def _query_names(route: APIRoute) -> frozenset[str]:
    names: set[str] = set()
    pending = [route.dependant]
    while pending:  # the route's own parameters and those of its dependencies
        dependant = pending.pop()
        names.update(field.alias for field in dependant.query_params)
        pending.extend(dependant.dependencies)
    return frozenset(names)


Svc = Annotated[Service, Depends(_service)]
Auth = Annotated[User, Depends(_user)]
