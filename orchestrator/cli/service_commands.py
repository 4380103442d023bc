"""``graspcamp serve``, ``graspcamp submit`` and ``graspcamp token create|list|revoke``."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console

from orchestrator.cli.options import DataFormat, FormatOption
from orchestrator.cli.options import Server as ServerOption
from orchestrator.errors import GraspcampError, RuntimeFailure

if TYPE_CHECKING:
    from orchestrator.store.sqlite import Store


# Added to the app by orchestrator.cli.app.build_app.
commands = typer.Typer()
token_commands = typer.Typer()
GROUP_COMMANDS: dict[str, typer.Typer] = {"token": token_commands}

_out = Console(highlight=False, soft_wrap=True)
_err = Console(stderr=True, highlight=False, soft_wrap=True)



@commands.command()
def serve(
    host: Annotated[str, typer.Option(help="Address to bind; anything but loopback must be asked for.")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="HTTP port.", min=0, max=65535)] = 8470,
    ray_address: Annotated[
        str | None,
        typer.Option(help="Join this Ray cluster (HOST:PORT or 'auto') instead of a local Ray.", show_default=False),
    ] = None,
    ray_head_port: Annotated[
        int | None,
        typer.Option(help="Start a Ray head on this port that lab workers join (`worker start --head`).",
                     show_default=False, min=1, max=65535),
    ] = None,
    ray_head_cpus: Annotated[
        int | None,
        typer.Option(help="CPUs the Ray head offers to trials (0: trials run on workers only).",
                     show_default=False, min=0),
    ] = None,
    max_running: Annotated[
        int | None,
        typer.Option(help="Campaigns running at once (default: one per 2 cluster CPUs).", show_default=False, min=1),
    ] = None,
    node_ip: Annotated[
        str | None,
        typer.Option("--node-ip", help="The address the Ray head advertises to workers (e.g. 127.0.0.1 "
                     "on one machine; default: Ray's pick among this machine's interfaces).",
                     show_default=False),
    ] = None,
) -> None:
    """Run the HTTP service: a queue of campaigns on Ray, with API tokens.

    State lives in $GRASPCAMP_HOME (default ./runs). Campaigns that were running
    when the service last stopped are resumed; no trial is lost or run twice.
    """
    from orchestrator.service.server import create_app, serve_forever, warn_if_exposed
    from orchestrator.store.layout import Layout

    if ray_address and ray_head_port:
        raise GraspcampError("give --ray-address or --ray-head-port, not both")
    warn_if_exposed(host, _err.print)
    if node_ip is not None and ray_head_port is None:
        raise GraspcampError("--node-ip applies to the head that --ray-head-port starts")
    with _ray_head(ray_head_port, ray_head_cpus, node_ip) as head_address:
        address = head_address or ray_address
        if address and address != "auto":
            # Ray's state API (used by /workers) finds "the latest cluster on this machine"
            # unless told; on a machine with several clusters that is not necessarily ours.
            os.environ["RAY_ADDRESS"] = address
        layout = Layout.from_env()
        app = create_app(layout.store, ray_address=address, max_running=max_running)
        _err.print(f"graspcamp serve: http://{host}:{port} (state in {layout.root})")
        serve_forever(app, host, port)


@contextlib.contextmanager
def _ray_head(port: int | None, cpus: int | None, node_ip: str | None = None) -> Iterator[str | None]:
    """Start ``ray start --head --block`` as a child for the service's lifetime."""
    if port is None:
        yield None
        return
    from orchestrator.run.cluster import node_labels

    cmd = [sys.executable, "-m", "ray.scripts.scripts", "start", "--head", f"--port={port}", "--block",
           "--include-dashboard=false", "--disable-usage-stats", "--labels", node_labels()]  # fmt: skip
    if cpus is not None:
        cmd.append(f"--num-cpus={cpus}")
    cmd += head_port_options(port, node_ip)
    # Linux: the head dies with us even on kill -9 (PR_SET_PDEATHSIG = 1).
    preexec = _die_with_parent if sys.platform.startswith("linux") else None
    head = subprocess.Popen(cmd, stdout=sys.stderr, preexec_fn=preexec)
    try:
        _wait_for_port(node_ip or "127.0.0.1", port, head, timeout_s=120.0)
        yield f"{node_ip or '127.0.0.1'}:{port}"
    finally:
        with contextlib.suppress(Exception):
            import ray

            ray.shutdown()
        head.send_signal(signal.SIGTERM)  # `ray start --block` stops its processes on SIGTERM
        try:
            head.wait(30)
        except subprocess.TimeoutExpired:
            head.kill()


# Ray's default range for worker processes' ports; a head port inside it collides.
RAY_WORKER_PORTS = (10002, 19999)


def head_port_options(port: int, node_ip: str | None) -> list[str]:
    """Extra ``ray start --head`` options: the advertised address, and worker ports moved
    out of the way of a head port that falls in Ray's default worker range."""
    from orchestrator.run.cluster import check_node_ip

    out = [f"--node-ip-address={check_node_ip(node_ip)}"] if node_ip is not None else []
    low, high = RAY_WORKER_PORTS
    if low <= port <= high:
        out += ["--min-worker-port=20002", "--max-worker-port=29999"]
    return out


def _die_with_parent() -> None:
    import ctypes

    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)


def _wait_for_port(host: str, port: int, proc: subprocess.Popen[bytes], *, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeFailure(f"the Ray head exited with code {proc.returncode}", hint="see its output above")
        with contextlib.suppress(OSError), socket.create_connection((host, port), timeout=1.0):
            return
        time.sleep(0.25)
    raise RuntimeFailure(f"the Ray head did not open port {port} within {timeout_s:.0f} s")


@commands.command()
def submit(
    spec: Annotated[Path, typer.Argument(help="Campaign YAML file.", show_default=False)],
    server: ServerOption = None,
    priority: Annotated[int, typer.Option(help="Higher runs first; may preempt lower ones.")] = 0,
    as_name: Annotated[
        str | None, typer.Option("--as", help="Submit under another campaign name.", show_default=False)
    ] = None,
    watch: Annotated[bool, typer.Option("--watch", help="Follow it live after submitting.")] = False,
    format: FormatOption = DataFormat.text,
) -> None:
    """Submit a campaign to a graspcamp server (validated there as `validate` does)."""
    from orchestrator.service import remote

    url = remote.server_url(server)
    if url is None:
        raise GraspcampError(
            "submit needs a server", hint="pass --server URL or set $GRASPCAMP_SERVER; `graspcamp run` runs locally"
        )
    result = remote.submit(url, spec, priority=priority, as_name=as_name)
    if format == "json":
        _out.print_json(json.dumps(result))
    else:
        _out.print(
            f"submitted {result['campaign']}: {result['total']} trials, priority {result['priority']}, "
            f"{result['state']}" + (f" (position {result['position']})" if result.get("position") else "")
        )
    if watch:
        remote.watch(url, result["campaign"])


def _store() -> Store:
    from orchestrator.store.sqlite import Store

    return Store()


@token_commands.command("create")
def token_create(
    name: Annotated[str, typer.Argument(help="Who the token is for (a user or a script).", show_default=False)],
    admin: Annotated[bool, typer.Option("--admin", help="May see and cancel every campaign.")] = False,
) -> None:
    """Create an API token; it is printed once and only its hash is kept."""
    from orchestrator.service.auth import create_token

    with _store() as store:
        token = create_token(store, name, admin=admin)
    _err.print(f"token for {name}{' (admin)' if admin else ''}; it is shown only now:")
    _out.print(token)


@token_commands.command("list")
def token_list(format: FormatOption = DataFormat.text) -> None:
    """List token names and roles (never the tokens)."""
    from orchestrator.service.auth import list_tokens

    with _store() as store:
        rows = list_tokens(store)
    if format == "json":
        typer.echo(json.dumps([{"name": r["name"], "admin": bool(r["admin"]), "created_at": r["created_at"]}
                               for r in rows], indent=2))  # fmt: skip
        return
    if not rows:
        _err.print("no tokens; create one with `graspcamp token create NAME`")
    for row in rows:
        created = time.strftime("%Y-%m-%d %H:%M", time.localtime(row["created_at"]))
        _out.print(f"{row['name']}\t{'admin' if row['admin'] else 'user'}\t{created}")


@token_commands.command("revoke")
def token_revoke(name: Annotated[str, typer.Argument(help="Token name.", show_default=False)]) -> None:
    """Delete a token: requests with it get 401 from now on."""
    from orchestrator.service.auth import revoke_token

    with _store() as store:
        if not revoke_token(store, name):
            raise GraspcampError(f"no token named {name!r}", hint="see `graspcamp token list`")
    _err.print(f"revoked the token of {name}")

