"""``GET /`` and ``GET /web/{file}``: the static pages of the web view.

Only files that ship in ``static/`` are served (the name is looked up, never joined
into a path), with a Content-Security-Policy that lets a page load scripts, styles
and data from this origin only: a page that tried to reach the internet would be
refused by the browser, not just by our discipline.
"""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, HTTPException
from fastapi.responses import Response

STATIC_DIR = Path(__file__).resolve().parent / "static"
MEDIA_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".svg": "image/svg+xml",
}
# blob: for the plots and downloads fetched with the token; nothing else leaves this origin.
CONTENT_SECURITY_POLICY = (
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'"
)
SECURITY_HEADERS = {
    "Content-Security-Policy": CONTENT_SECURITY_POLICY,
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    # The pages change with the package; a stale app.js against a new API is worse than a reload.
    "Cache-Control": "no-cache",
}


def static_files() -> dict[str, Path]:
    """The files the web view serves, by name (``index.html``, ``app.js``...)."""
    return {
        p.name: p for p in sorted(STATIC_DIR.iterdir()) if p.is_file() and p.suffix in MEDIA_TYPES
    }


def _serve(path: Path) -> Response:
    return Response(path.read_bytes(), media_type=MEDIA_TYPES[path.suffix], headers=SECURITY_HEADERS)


def pages_router() -> APIRouter:
    router = APIRouter(include_in_schema=False)
    files = static_files()

    @router.get("/")
    def index() -> Response:
        return _serve(files["index.html"])

    @router.get("/web/{filename}")
    def static(filename: str) -> Response:
        path = files.get(filename)
        if path is None:
            raise HTTPException(404, f"no web file {filename!r}")
        return _serve(path)

    return router
