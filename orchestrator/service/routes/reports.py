"""A campaign's report: the document in json, md or html, and the files a run writes.

    GET  /campaigns/{name}/report?format=json|md|html
    POST /campaigns/{name}/report/files             (re)write the report; lists its files
    GET  /campaigns/{name}/report/files/{filename}  one of them (plots included)

The files live in ``<state dir>/<campaign>/``, where ``graspcamp run`` writes them too;
only names the report writes are served, and only from that directory.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from fastapi import APIRouter, HTTPException, Path, Query
from fastapi.responses import FileResponse, Response

from orchestrator.service.app_state import Auth, Svc
from orchestrator.service.models import ReportFiles
from orchestrator.service.routes import refusals

REPORT_FORMATS = {"json": "application/json", "md": "text/markdown; charset=utf-8",
                  "html": "text/html; charset=utf-8"}  # fmt: skip


def report_file_names() -> set[str]:
    """Every file name a campaign report may have."""
    from orchestrator.reporting import REPORT_FILES
    from results.plots import PLOT_TITLES

    return set(REPORT_FILES.values()) | set(PLOT_TITLES)


router = APIRouter(tags=["reports"])


@router.get(
    "/campaigns/{name}/report", response_class=Response, responses={
        200: {"description": "The report in the format asked for.",
              "content": {"application/json": {"schema": {"type": "object"}},
                          "text/markdown": {"schema": {"type": "string"}},
                          "text/html": {"schema": {"type": "string"}}}},
        **refusals(400, 404, 422),
    },
)  # fmt: skip
def report(
    name: str, svc: Svc, user: Auth, format: Annotated[Literal["json", "md", "html"], Query()] = "json"
) -> Response:
    """The campaign's report, written afresh from the store."""
    svc.campaign(name, user)
    path = svc.report_files(name)[format]
    return Response(path.read_bytes(), media_type=REPORT_FORMATS[format])


@router.post("/campaigns/{name}/report/files", response_model=ReportFiles, responses=refusals(400, 404, 422))
def write_report(name: str, svc: Svc, user: Auth) -> dict[str, Any]:
    """(Re)write the report's files (md, html, json, plots) and name them."""
    svc.campaign(name, user)
    return {"campaign": name, "files": sorted(p.name for p in svc.report_files(name).values())}


@router.get(
    "/campaigns/{name}/report/files/{filename}", response_class=FileResponse, responses={
        200: {"description": "The file (markdown, HTML, JSON or a PNG plot).",
              "content": {"text/markdown": {"schema": {"type": "string"}},
                          "text/html": {"schema": {"type": "string"}},
                          "application/json": {"schema": {"type": "object"}},
                          "image/png": {"schema": {"type": "string", "format": "binary"}}}},
        **refusals(400, 404),
    },
)  # fmt: skip
def report_file(
    name: str, filename: Annotated[str, Path(json_schema_extra={"enum": sorted(report_file_names())})],
    svc: Svc, user: Auth,
) -> FileResponse:  # fmt: skip
    """One file of the report, as last written."""
    svc.campaign(name, user)
    if filename not in report_file_names():
        raise HTTPException(400, f"{filename!r} is not a report file name")
    directory = svc.report_dir(name).resolve()
    path = (directory / filename).resolve()
    if path.parent != directory or not path.is_file():
        raise HTTPException(404, f"no report file {filename!r}; POST .../report/files writes them")
    return FileResponse(path)
