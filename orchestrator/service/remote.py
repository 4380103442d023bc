"""HTTP client of ``graspcamp serve``: what the CLI does when a server is set.

The server comes from ``--server URL`` or ``$GRASPCAMP_SERVER``; the token from
``$GRASPCAMP_TOKEN``, else the ``token`` key of the config file
(``$GRASPCAMP_CONFIG``, default ``~/.config/graspcamp/config.toml``). Every
failure (server unreachable, token refused, spec invalid, no such campaign)
becomes one ``GraspcampError`` whose message is the server's own, so the CLI
prints one line and exits 2.

httpx is imported inside the functions: the CLI imports this module at start-up.
"""

from __future__ import annotations

import json
import os
import tomllib
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.errors import GraspcampError, RuntimeFailure

if TYPE_CHECKING:
    import httpx

CONFIG_ENV = "GRASPCAMP_CONFIG"
SERVER_ENV = "GRASPCAMP_SERVER"
TOKEN_ENV = "GRASPCAMP_TOKEN"
DEFAULT_CONFIG = Path("~/.config/graspcamp/config.toml")
TIMEOUT_S = 30.0


def server_url(option: str | None) -> str | None:
    """The server the CLI talks to: ``--server`` first, then ``$GRASPCAMP_SERVER``."""
    url = option or os.environ.get(SERVER_ENV) or None
    if url is None:
        return None
    url = url.strip().rstrip("/")
    if not url.startswith(("http://", "https://")):
        raise GraspcampError(
            f"server {url!r} is not an http(s) URL", hint="write it as http://HOST:8470"
        )
    return url


def config_path() -> Path:
    """Where the client's config file lives."""
    return Path(os.environ.get(CONFIG_ENV) or DEFAULT_CONFIG).expanduser()


def token() -> str:
    """The API token: ``$GRASPCAMP_TOKEN``, else ``token`` in the config file."""
    value = os.environ.get(TOKEN_ENV)
    if value:
        return value.strip()
    path = config_path()
    if path.is_file():
        try:
            config = tomllib.loads(path.read_text())
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise GraspcampError(f"{path}: cannot read the config file: {e}") from e
        value = config.get("token")
        if isinstance(value, str) and value.strip():
            return value.strip()
    raise GraspcampError(
        "no API token for the graspcamp server",
        hint=f"set ${TOKEN_ENV}, or write token = \"...\" in {path} "
        "(an admin creates one with `graspcamp token create NAME` on the head node)",
    )


class Client:
    """One server and its token; maps HTTP failures to ``GraspcampError``."""

    def __init__(self, server: str, api_token: str | None = None, *, timeout: float = TIMEOUT_S):
        import httpx

        self.server = server
        self._http = httpx.Client(
            base_url=server,
            headers={"Authorization": f"Bearer {api_token or token()}"},
            timeout=timeout,
        )

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self._http.close()

    def request(self, method: str, path: str, **kwargs: Any) -> httpx.Response:
        """Send one request; any non-2xx answer raises with the server's message."""
        import httpx

        try:
            response = self._http.request(method, path, **kwargs)
        except httpx.HTTPError as e:
            raise self._unreachable(e) from e
        _raise_for_status(response)
        return response

    def json(self, method: str, path: str, **kwargs: Any) -> Any:
        return self.request(method, path, **kwargs).json()

    def events(self, path: str) -> Iterator[tuple[str, Any]]:
        """The server-sent events of ``path`` as (event name, decoded JSON data)."""
        import httpx

        try:
            with self._http.stream("GET", path, timeout=httpx.Timeout(TIMEOUT_S, read=None)) as r:
                if r.is_error:
                    r.read()
                    _raise_for_status(r)
                yield from _parse_sse(r.iter_lines())
        except httpx.HTTPError as e:
            raise self._unreachable(e) from e

    def _unreachable(self, e: Exception) -> GraspcampError:
        return RuntimeFailure(
            f"cannot reach the graspcamp server at {self.server}: {e}",
            hint="check --server / $GRASPCAMP_SERVER and that `graspcamp serve` is running",
        )


def _raise_for_status(response: httpx.Response) -> None:
    if response.is_success:
        return
    detail: Any
    try:
        detail = response.json().get("detail", response.text)
    except ValueError:
        detail = response.text.strip()
    if not isinstance(detail, str):
        detail = json.dumps(detail)
    hints = {
        401: f"the server refused the API token: check ${TOKEN_ENV} or the config file",
        403: "this needs an admin token",
    }
    # A refusal (4xx) is about what was asked: bad input. A 5xx is the server failing.
    error = RuntimeFailure if response.status_code >= 500 else GraspcampError
    raise error(f"server: {detail or response.reason_phrase}", hint=hints.get(response.status_code, ""))


def _parse_sse(lines: Iterator[str]) -> Iterator[tuple[str, Any]]:
    event = "message"
    data: list[str] = []
    for line in lines:
        if not line:
            if data:
                yield event, json.loads("\n".join(data))
            event, data = "message", []
        elif line.startswith(":"):
            continue  # keep-alive comment
        else:
            field, _, value = line.partition(":")
            value = value.removeprefix(" ")
            if field == "event":
                event = value
            elif field == "data":
                data.append(value)


def submit(
    server: str, spec_path: Path, *, priority: int = 0, as_name: str | None = None
) -> dict[str, Any]:
    """Submit a campaign spec file; the server validates it as ``graspcamp validate`` does.

    Args:
        as_name: run it under this campaign name instead of the spec's.
    """
    try:
        text = spec_path.read_text()
    except OSError as e:
        raise GraspcampError(f"{spec_path}: cannot read the spec: {e.strerror or e}") from e
    params: dict[str, Any] = {"priority": priority, "source": spec_path.name}
    if as_name:
        params["as"] = as_name
    with Client(server) as c:
        result: dict[str, Any] = c.json(
            "POST",
            "/campaigns",
            params=params,
            content=text.encode(),
            headers={"Content-Type": "application/yaml"},
        )
    return result


def status(server: str, campaign: str | None) -> dict[str, Any] | list[dict[str, Any]]:
    """One campaign's progress, or every campaign the token may see.

    Each dict has at least ``campaign, total, pending, running, done, errored,
    cancelled`` (the shape of ``graspcamp status --format json``) plus ``state``,
    ``owner`` and ``priority``.
    """
    with Client(server) as c:
        if campaign is None:
            campaigns: list[dict[str, Any]] = c.json("GET", "/campaigns")["campaigns"]
            return campaigns
        one: dict[str, Any] = c.json("GET", f"/campaigns/{_segment(campaign)}")
        return one


def cancel(server: str, campaign: str) -> dict[str, Any]:
    """Cancel a campaign (its owner's or, with an admin token, anyone's)."""
    with Client(server) as c:
        result: dict[str, Any] = c.json("POST", f"/campaigns/{_segment(campaign)}/cancel")
    return result


def resume(server: str, campaign: str) -> dict[str, Any]:
    """Queue a stopped or cancelled campaign again; it continues where it stopped."""
    with Client(server) as c:
        result: dict[str, Any] = c.json("POST", f"/campaigns/{_segment(campaign)}/resume")
    return result


def worker_list(server: str) -> list[dict[str, Any]]:
    """The Ray nodes of the server's cluster: node, address, alive, CPUs, stations."""
    with Client(server) as c:
        workers: list[dict[str, Any]] = c.json("GET", "/workers")["workers"]
    return workers


def progress_events(server: str, campaign: str) -> Iterator[dict[str, Any]]:
    """Progress snapshots of a campaign as the server streams them, until it ends."""
    with Client(server) as c:
        for event, data in c.events(f"/campaigns/{_segment(campaign)}/events"):
            if event == "error":
                raise GraspcampError(f"server: {data.get('detail', data)}")
            yield data
            if event == "end":
                return


def watch(
    server: str,
    campaign: str,
    *,
    render: Callable[[Iterator[Mapping[str, Any]]], Any] | None = None,
) -> dict[str, Any]:
    """Follow a campaign live until it ends; returns the last snapshot.

    Args:
        render: consumes the snapshot stream and draws it; the default is the
            same live view ``graspcamp run`` shows.
    """
    last: dict[str, Any] = {}

    def snapshots() -> Iterator[dict[str, Any]]:
        nonlocal last
        for snapshot in progress_events(server, campaign):
            last = snapshot
            yield snapshot

    (render or _default_render)(snapshots())
    return last


def _default_render(snapshots: Iterator[Mapping[str, Any]]) -> None:
    from orchestrator.cli.progress_view import render_snapshots

    render_snapshots(snapshots)


def pull_report(server: str, campaign: str, out_dir: Path) -> list[Path]:
    """Download a campaign's report (md, html, json and plots) into ``out_dir``.

    The server (re)writes the report first. Returns the written paths.
    """
    with Client(server, timeout=300.0) as c:
        names: list[str] = c.json("POST", f"/campaigns/{_segment(campaign)}/report/files")["files"]
        out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        for name in names:
            # Never trust a name from the network with a path: it must be a plain file name.
            if Path(name).name != name or name in {"", ".", ".."}:
                raise GraspcampError(f"server sent an unsafe report file name {name!r}")
            data = c.request("GET", f"/campaigns/{_segment(campaign)}/report/files/{name}").content
            path = out_dir / name
            tmp = path.with_name(f".{name}.part")
            tmp.write_bytes(data)
            tmp.replace(path)
            written.append(path)
    return written


def _segment(value: str) -> str:
    from urllib.parse import quote

    return quote(value, safe="")

