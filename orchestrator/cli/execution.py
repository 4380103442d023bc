"""Commands that run and inspect campaigns: run, resume, cancel, status, watch, list,
results export, trial show/path, worker start/list.

Ray, rich's live view and pyarrow are imported inside the commands.
"""

from __future__ import annotations

import json
import signal
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from orchestrator.cli.options import CampaignName, DataFormat, FormatOption, RayAddress, Server
from orchestrator.errors import GraspcampError, RuntimeFailure

if TYPE_CHECKING:
    from orchestrator.run.scheduler import RunSummary
    from orchestrator.store.sqlite import Store


# Added to the app by orchestrator.cli.app.build_app.
commands = typer.Typer()
results_commands = typer.Typer()
trial_commands = typer.Typer()
worker_commands = typer.Typer()
GROUP_COMMANDS: dict[str, typer.Typer] = {"results": results_commands, "trial": trial_commands, "worker": worker_commands}



class ExportFormat(StrEnum):
    csv = "csv"
    parquet = "parquet"

TrialKey = Annotated[str, typer.Argument(help="Trial key (or a unique prefix).", show_default=False)]
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="No live view.")]
Report = Annotated[bool, typer.Option("--report/--no-report", help="Write the report at the end.")]
STALE_RUNNER_S = 30.0  # no heartbeat for this long (the scheduler beats every 5 s): the runner died
# The keys of `status --format json`, local or remote (the server's summary has them all).
STATUS_KEYS = ("campaign", "state", "total", "pending", "running", "done", "errored", "cancelled", "note",
               "waiting", "training")


def _echo(message: str) -> None:
    typer.echo(message, err=True)


def _open_store() -> Store:
    from orchestrator.store.sqlite import Store

    return Store()


def _server(option: str | None) -> str | None:
    from orchestrator.service.remote import server_url

    return server_url(option)


# --------------------------------------------------------------------- run & resume
@commands.command()
def run(
    spec: Annotated[Path, typer.Argument(help="Campaign YAML.", show_default=False)],
    as_name: Annotated[str | None, typer.Option("--as", help="Run the spec as a new campaign NAME.")] = None,
    ray_address: RayAddress = None,
    quiet: Quiet = False,
    report: Report = True,
) -> None:
    """Run a campaign: expand, train, run every trial on Ray, record, report.

    Running a spec whose campaign exists with the same spec continues it; a
    changed spec is refused (with what changed) unless --as gives a new name.
    Ctrl-C once finishes the trials in flight and stops; twice stops now.
    Either way `graspcamp resume NAME` continues exactly where it stopped.
    """
    from orchestrator.campaign.spec import load
    from orchestrator.run.prepare import SpecChangedError, prepare_campaign, rename

    loaded = load(spec)  # a bad spec (or --as) is refused before the store is created
    if as_name is not None:
        rename(loaded, as_name)
    with _open_store() as store:
        try:
            prepared = prepare_campaign(store, spec, as_name=as_name)
        except SpecChangedError as e:
            _echo(f"the spec of campaign {e.name!r} changed since it was stored:")
            for line in e.changes:
                _echo(f"  {line}")
            raise
        if prepared.created:
            _echo(f"campaign {prepared.name}: {prepared.total} trials, {prepared.jobs} training jobs")
        else:
            c = store.counts(prepared.name)
            _echo(f"campaign {prepared.name} exists with the same spec: continuing ({c['done']}/{c['total']} done)")
        _run_and_finish(store, prepared.name, ray_address, quiet=quiet, report=report)


@commands.command()
def resume(
    campaign: CampaignName,
    ray_address: RayAddress = None,
    quiet: Quiet = False,
    report: Report = True,
    retry_errored: Annotated[bool, typer.Option(
        "--retry-errored", help="Run the errored trials again (after a fix), once each; "
        "their errors stay in the trial's history.",
    )] = False,
) -> None:
    """Continue a stopped, crashed or cancelled campaign: only unfinished trials run."""
    with _open_store() as store:
        if retry_errored:
            n = store.retry_errored(campaign)
            _echo(f"{campaign}: {n} errored trial{'s' if n != 1 else ''} back to pending")
        c = store.counts(store.campaign(campaign).name)
        _echo(f"resuming {campaign}: {c['done']}/{c['total']} done, {c['errored']} errored")
        _run_and_finish(store, campaign, ray_address, quiet=quiet, report=report)


def _run_and_finish(store: Store, name: str, ray_address: str | None, *, quiet: bool, report: bool) -> None:
    summary = _run_with_signals(store, name, ray_address, quiet=quiet)
    c = summary.counts
    _echo(
        f"{name}: {summary.state}; {c['done']}/{c['total']} done, {c['errored']} errored, "
        f"{c['pending'] + c['running']} left ({summary.recorded} recorded in {summary.elapsed_s:.1f} s)"
    )
    if c["errored"]:
        _echo(f"  {c['errored']} errored trials are reported apart (see `graspcamp results export {name}`)")
    if summary.state == "stopped":
        _echo(f"  continue with: graspcamp resume {name}")
        raise typer.Exit(130)
    if summary.state == "cancelled":
        raise typer.Exit(1)
    if report:
        _write_report(store, name)


def _run_with_signals(store: Store, name: str, ray_address: str | None, *, quiet: bool) -> RunSummary:
    from orchestrator.run.cluster import connect_ray
    from orchestrator.run.scheduler import StopSignal, run_campaign

    connect_ray(ray_address)  # before our handler: ray.init may install its own
    stop = StopSignal()

    def on_sigint(signum: int, frame: Any) -> None:
        if stop.immediate:  # a third Ctrl-C: the user means it
            raise KeyboardInterrupt
        if stop.request() == 1:
            _echo("stopping: finishing the trials in flight (Ctrl-C again to stop now)")
        else:
            _echo("stopping now; unfinished trials stay pending")

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        if quiet:
            return run_campaign(store, name, stop=stop)
        from orchestrator.cli.progress_view import LiveView

        with LiveView() as view:
            return run_campaign(store, name, on_progress=view.update, stop=stop)
    finally:
        signal.signal(signal.SIGINT, previous)


def _write_report(store: Store, name: str) -> None:
    try:
        from orchestrator.reporting import write_campaign_reports
    except ImportError:
        _echo("report: skipped (orchestrator.reporting is not available in this install)")
        return
    written = write_campaign_reports(store, name, store.layout.campaign_dir(name))
    for kind, path in sorted(written.items()):
        _echo(f"report ({kind}): {path}")


# ------------------------------------------------------------------ cancel & status
@commands.command()
def cancel(
    campaign: CampaignName,
    server: Server = None,
) -> None:
    """Cancel a campaign: its unfinished trials become cancelled (resume undoes it)."""
    url = _server(server)
    if url:
        from orchestrator.service import remote

        result = remote.cancel(url, campaign)
        _echo(f"cancelled {campaign} on {url}: {json.dumps(result)}")
        return
    with _open_store() as store:
        n = store.cancel_campaign(campaign)
    _echo(f"cancelled {campaign}: {n} unfinished trials cancelled")


@commands.command()
def status(
    campaign: Annotated[str | None, typer.Argument(help="Campaign name (default: every campaign).")] = None,
    fmt: FormatOption = DataFormat.text,
    server: Server = None,
) -> None:
    """Trial counts of one campaign or of every campaign."""
    url = _server(server)
    rows: list[dict[str, Any]]
    if url:
        from orchestrator.service import remote

        got = remote.status(url, campaign)
        rows = got if isinstance(got, list) else [got]
    else:
        from orchestrator.store.job_curves import training_progress

        with _open_store() as store:
            names = [store.campaign(campaign).name] if campaign else [c.name for c in store.campaigns()]
            rows = []
            for n in names:
                record = store.campaign(n)
                rows.append({
                    **store.counts(n), "state": record.state, "note": record.note,
                    "waiting": record.waiting, "shown": _shown_state(record),
                    "training": training_progress(store, n),
                })  # fmt: skip
    if fmt == "json":
        out = [{k: r.get(k) for k in STATUS_KEYS} for r in rows]
        typer.echo(json.dumps(out[0] if campaign else out, indent=2))
        return
    _print_table(
        ["campaign", "state", "done", "total", "running", "pending", "errored", "cancelled", "note"],
        [[r.get(k) for k in ("campaign", "shown" if "shown" in r else "state", "done", "total", "running",
                             "pending", "errored", "cancelled", "note")] for r in rows],
    )  # fmt: skip


@commands.command()
def watch(
    campaign: CampaignName,
    server: Server = None,
    interval: Annotated[float, typer.Option("--interval", help="Seconds between refreshes.")] = 0.5,
) -> None:
    """Follow a campaign live until its run ends (Ctrl-C leaves it running)."""
    url = _server(server)
    try:
        if url:
            from orchestrator.service import remote

            remote.watch(url, campaign)
            return
        with _open_store() as store:
            from orchestrator.cli.progress_view import render_snapshots

            render_snapshots(_poll(store, campaign, interval))
    except KeyboardInterrupt:
        _echo("stopped watching (the campaign keeps running)")


def _poll(store: Store, campaign: str, interval: float) -> Any:
    import time

    from orchestrator.run.progress import RateMeter, snapshot

    store.campaign(campaign)
    meter = RateMeter()
    while True:
        snap = snapshot(store, campaign, meter)
        record = store.campaign(campaign)
        yield {**snap.to_dict(), "state": _shown_state(record)}
        if record.state not in ("running", "queued") and record.runner is None:
            return
        if _shown_state(record) != record.state:
            _echo(f"{campaign}: its runner stopped answering; continue it with `graspcamp resume {campaign}`")
            return
        time.sleep(max(0.05, interval))


def _shown_state(record: Any) -> str:
    """The campaign's state, or ``running (stale)`` when its runner died (kill -9, power cut)."""
    import time

    stale = record.heartbeat_at is None or time.time() - record.heartbeat_at > STALE_RUNNER_S
    return f"{record.state} (stale)" if record.state == "running" and stale else str(record.state)


@commands.command("list")
def list_campaigns(fmt: FormatOption = DataFormat.text) -> None:
    """Every campaign in the store, oldest first."""
    import datetime as dt

    with _open_store() as store:
        rows = []
        for c in store.campaigns():
            counts = store.counts(c.name)
            rows.append({
                "campaign": c.name, "state": _shown_state(c), "done": counts["done"], "total": counts["total"],
                "errored": counts["errored"], "owner": c.owner, "priority": c.priority,
                "created": dt.datetime.fromtimestamp(c.created_at).isoformat(timespec="seconds"),
            })  # fmt: skip
    if fmt == "json":
        typer.echo(json.dumps(rows, indent=2))
    elif not rows:
        _echo("no campaigns yet (start one with `graspcamp run SPEC`)")
    else:
        _print_table(list(rows[0]), [list(r.values()) for r in rows])


def _print_table(columns: list[str], rows: list[list[Any]]) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    table = Table(box=None, padding=(0, 2))
    for col in columns:
        table.add_column(col)
    for row in rows:
        table.add_row(*("" if v is None else escape(str(v)) for v in row))  # names like p[seed=1]
    console = Console()
    if not console.is_terminal:  # piped output: never squeeze columns to 80
        console = Console(width=max(console.width, 160))
    console.print(table)


# -------------------------------------------------------------------------- export
@results_commands.command("export")
def results_export(
    campaign: CampaignName,
    output: Annotated[Path, typer.Option("-o", "--output", help="File to write.", show_default=False)],
    fmt: Annotated[ExportFormat, typer.Option("--format", help="The file format.")] = ExportFormat.csv,
) -> None:
    """One row per trial: key, block, policy, trained_on, object, condition, seed, state, outcome."""
    from orchestrator.cli.exporting import export_rows

    with _open_store() as store:
        rows = store.trial_rows(campaign)
    export_rows(rows, output, fmt)
    _echo(f"wrote {len(rows)} trials to {output}")


# --------------------------------------------------------------------------- trials
@trial_commands.command("show")
def trial_show(
    key: TrialKey,
    fmt: FormatOption = DataFormat.text,
) -> None:
    """A trial's record and its MCAP log's outcome, channels and message counts."""
    from orchestrator.cli.exporting import trial_report

    with _open_store() as store:
        row = store.trial(key)
    info = trial_report(row)
    if fmt == "json":
        typer.echo(json.dumps(info, indent=2, default=str))
        return
    for name, value in info["record"].items():
        if value not in (None, "", {}):
            typer.echo(f"{name:>17}: {value}")
    log = info.get("log")
    if log:
        typer.echo(f"{'log':>17}: {log['bytes']} bytes, {log['message_count']} messages")
        for topic, count in log["channels"].items():
            typer.echo(f"{'':>17}  {topic}: {count} ({log['schemas'].get(topic, '')})")
        if log.get("outcome"):
            typer.echo(f"{'logged outcome':>17}: {json.dumps(log['outcome'])}")
    elif info.get("log_error"):
        typer.echo(f"{'log':>17}: {info['log_error']}")
    if row.get("traceback"):
        typer.echo("traceback:\n" + row["traceback"])


@trial_commands.command("path")
def trial_path(key: TrialKey) -> None:
    """The path of a trial's MCAP log (open it in Foxglove)."""
    with _open_store() as store:
        row = store.trial(key)
    if not row["mcap_path"]:
        raise GraspcampError(
            f"trial {row['key']} has no MCAP log (state {row['state']})",
            hint="only done trials with logging enabled have one",
        )
    typer.echo(row["mcap_path"])


# -------------------------------------------------------------------------- workers
@worker_commands.command("start")
def worker_start(
    head: Annotated[str, typer.Option("--head", help="The head's HOST:PORT.", show_default=False)],
    cpus: Annotated[int | None, typer.Option("--cpus", help="CPUs to offer (default: all).")] = None,
    station: Annotated[str | None, typer.Option("--station", help="Robot station attached here.")] = None,
    driver: Annotated[str | None, typer.Option("--driver", help="Station driver id (e.g. tcp-v1).")] = None,
    driver_opt: Annotated[
        list[str] | None, typer.Option("--driver-opt", help="Driver option KEY=VALUE (repeatable).")
    ] = None,
    block: Annotated[bool, typer.Option(
        "--block", help="Stay in the foreground; Ctrl-C stops this node only.",
    )] = False,
    node_ip: Annotated[str | None, typer.Option(
        "--node-ip", help="The address this node advertises (default: Ray's pick).", show_default=False,
    )] = None,
) -> None:
    """Join the cluster as a Ray worker node (with the station's resource, label and agent)."""
    from orchestrator.run.cluster import start_worker

    code = start_worker(
        head, cpus=cpus, station=station, driver=driver, driver_options=driver_opt or (), block=block,
        node_ip=node_ip,
    )
    if code == 130:
        _echo("worker node stopped (the rest of the cluster goes on)")
        return
    if code:
        raise RuntimeFailure(f"ray start exited with code {code}", hint="see its output above")
    if station:
        agent = f"its agent runs driver {driver}" if driver else "no agent (give --driver to start one)"
        _echo(f"station {station}: resource station:{station} offered; {agent}")


@worker_commands.command("list")
def worker_list(
    ray_address: Annotated[str | None, typer.Option(
        "--ray-address", envvar="GRASPCAMP_RAY_ADDRESS", help="Cluster to inspect."
    )] = "auto",
    server: Server = None,
    fmt: FormatOption = DataFormat.text,
) -> None:
    """The cluster's nodes: CPUs, stations, liveness."""
    url = _server(server)
    if url:
        from orchestrator.service import remote

        rows = remote.worker_list(url)
    else:
        from orchestrator.run.cluster import connect_ray, nodes

        connect_ray(ray_address)
        rows = nodes()
    if fmt == "json":
        typer.echo(json.dumps(rows, indent=2))
        return
    _print_table(
        ["node", "address", "alive", "head", "cpus", "stations"],
        [[str(r.get("node", ""))[:12], r.get("address"), r.get("alive"), r.get("head"), r.get("cpus"),
          ",".join(r.get("stations") or []) or "-"] for r in rows],
    )  # fmt: skip

