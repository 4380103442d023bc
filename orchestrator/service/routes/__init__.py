"""The service's routes, one ``APIRouter`` per resource; ``server.create_app`` composes them.

- ``health``: ``GET /health`` (no token).
- ``campaigns``: submit (``POST /campaigns``, a YAML body), list, one, cancel, resume.
- ``events``: ``GET /campaigns/{name}/events``, the server-sent progress stream.
- ``reports``: the report in json, md or html, and its files (plots included).
- ``trials``: a campaign's trials, paged and filtered; one trial; its MCAP log.
- ``cluster``: ``GET /workers``, the Ray nodes.
- ``artifacts``: training artifacts, listed and downloaded.

``refusals`` documents the error answers a route gives, so the OpenAPI document says
what a client will meet (``orchestrator.service.models.ErrorAnswer``).
"""

from __future__ import annotations

from typing import Any

from orchestrator.service.models import ErrorAnswer

REFUSALS = {
    400: "A malformed campaign name, trial key or file name.",
    401: "A missing, malformed or unknown token (with `WWW-Authenticate: Bearer`).",
    404: "No such campaign, trial or file, or one this token may not see.",
    409: "The campaign's state does not allow it (or the name is taken).",
    413: "The body is larger than the service takes.",
    422: "A refused spec or parameter: a located message per problem.",
}


def refusals(*codes: int) -> dict[int | str, dict[str, Any]]:
    """``responses=`` for a route: each of ``codes`` answers an ``ErrorAnswer``."""
    return {code: {"model": ErrorAnswer, "description": REFUSALS[code]} for code in codes}


def refusal_object(code: int) -> dict[str, Any]:
    """The OpenAPI response object of a refusal, for a document built by hand."""
    schema = {"$ref": "#/components/schemas/ErrorAnswer"}
    return {"description": REFUSALS[code], "content": {"application/json": {"schema": schema}}}
