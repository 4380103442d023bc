"""``graspcamp train SPEC`` (training jobs in this process) and ``graspcamp artifacts list``."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.table import Table

from orchestrator.cli.options import DataFormat, FormatOption

if TYPE_CHECKING:
    from workers.contract import TrainingJob


# Added to the app by orchestrator.cli.app.build_app.
commands = typer.Typer()
artifacts_commands = typer.Typer()
GROUP_COMMANDS: dict[str, typer.Typer] = {"artifacts": artifacts_commands}

_out = Console(highlight=False, soft_wrap=True)


def training_jobs_of(spec_path: Path) -> tuple[str, list[TrainingJob]]:
    """(campaign name, training jobs) of a campaign file, via the spec owner's expansion."""
    from orchestrator.campaign.expand import expand
    from orchestrator.campaign.spec import load

    spec = load(spec_path)
    return str(spec.name), list(expand(spec).jobs)


def _job_label(job: TrainingJob) -> str:
    if job.kind == "demonstrations":
        return f"demonstrations {job.object} ({job.params.get('source', 'haptic')}, n={job.params.get('count')})"
    if job.kind == "rl":
        hyper = job.params.get("hyper") or {}
        objects = ", ".join(job.params.get("objects") or ())
        return f"rl {job.policy_type} on {objects} ({hyper.get('total_timesteps', '?')} steps, seed {job.seed})"
    target = job.object if job.object is not None else "pooled"
    return f"fit {job.policy_type} on {target}"


@commands.command()
def train(
    spec: Annotated[Path, typer.Argument(help="Campaign YAML file.", show_default=False)],
    dry_run: Annotated[bool, typer.Option("--dry-run", help="List the jobs; run nothing.")] = False,
) -> None:
    """Run a campaign's training jobs (demonstrations, fits, rl) in this process.

    Artifacts already in the store are reused, never recomputed.
    """
    from orchestrator.run.local_training import run_jobs_in_process
    from orchestrator.store.artifacts import ArtifactStore, order_jobs
    from orchestrator.store.layout import Layout

    name, jobs = training_jobs_of(spec)
    store = ArtifactStore(Layout.from_env().artifacts)
    if dry_run:
        for job in order_jobs(jobs, store):
            state = "cached" if store.has(job.key) else "to run"
            _out.print(f"{job.key}  {state:7}  {_job_label(job)}")
        _out.print(f"{len(jobs)} training job(s) for campaign {name}")
        return
    if not jobs:
        _out.print(f"campaign {name} has no training jobs")
        return
    t0 = time.perf_counter()
    done = 0

    def progress(job: TrainingJob, state: str, seconds: float) -> None:
        nonlocal done
        done += 1
        _out.print(f"[{done}/{len(jobs)}] {state:6} {seconds:6.1f}s  {_job_label(job)}  {job.key}")

    counts = run_jobs_in_process(jobs, store, name, progress=progress)
    _out.print(
        f"campaign {name}: {counts['ran']} trained, {counts['cached']} cached "
        f"in {time.perf_counter() - t0:.1f}s; artifacts in {store.root}"
    )


def _size(n: int) -> str:
    value = float(n)
    for unit in ("B", "KiB", "MiB"):
        if value < 1024 or unit == "MiB":
            return f"{value:.0f} {unit}" if unit == "B" else f"{value:.1f} {unit}"
        value /= 1024
    return f"{n} B"  # pragma: no cover


@artifacts_commands.command("list")
def list_artifacts(
    campaign: Annotated[str | None, typer.Option("--campaign", "-c", help="Only this campaign's.")] = None,
    format: FormatOption = DataFormat.text,
) -> None:
    """Show stored training artifacts with their kinds, sizes and keys."""
    from orchestrator.store.artifacts import ArtifactStore
    from orchestrator.store.layout import Layout

    infos = ArtifactStore(Layout.from_env().artifacts).entries(campaign)
    if format == "json":
        typer.echo(json.dumps([info.to_dict() for info in infos], indent=2, sort_keys=True))
        return
    if not infos:
        _out.print("no artifacts" + (f" for campaign {campaign}" if campaign else ""))
        return
    table = Table(box=None, pad_edge=False)
    for col in ("key", "kind", "object", "policy", "size", "created", "campaigns"):
        table.add_column(col, justify="right" if col == "size" else "left", no_wrap=col == "key")
    for i in infos:
        table.add_row(
            i.key, i.kind, i.object or "-", i.policy_type or "-", _size(i.size),
            time.strftime("%Y-%m-%d %H:%M", time.localtime(i.created)), ",".join(i.campaigns) or "-",
        )
    # keys must print whole (they are what users copy), whatever the terminal's width
    Console(highlight=False, width=max(_out.width, 160)).print(table)
    _out.print(f"{len(infos)} artifact(s), {_size(sum(i.size for i in infos))}")
