"""``graspcamp validate``, ``graspcamp expand`` and ``graspcamp schema``.

None of them writes anything. A bad spec prints one line per problem on stderr
(``file:line:column: field.path: message (hint)``) and exits with code 2.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from orchestrator.cli.options import DataFormat, FormatOption
from orchestrator.errors import GraspcampError

if TYPE_CHECKING:
    from orchestrator.campaign.expand import Counts
    from orchestrator.campaign.spec import CampaignSpec


# Added to the app by orchestrator.cli.app.build_app.
commands = typer.Typer()
GROUP_COMMANDS: dict[str, typer.Typer] = {}

SpecArgument = Annotated[Path, typer.Argument(help="Campaign YAML file.", show_default=False)]


def _load(path: Path) -> CampaignSpec:
    """The spec at ``path``; else every problem is printed on stderr and the command fails."""
    from orchestrator.campaign.errors import SpecError
    from orchestrator.campaign.spec import load

    try:
        return load(path)
    except SpecError as e:
        err = Console(stderr=True, highlight=False, soft_wrap=True)
        for problem in e.issues:
            err.print(str(problem), markup=False)
        n = len(e.issues)
        # A GraspcampError, not typer.Exit: the CLI's main prints it as the closing line, exit 2.
        raise GraspcampError(
            f"{n} problem{'s' if n != 1 else ''} in {path}", hint="nothing was written"
        ) from e


@commands.command()
def validate(spec: SpecArgument, format: FormatOption = DataFormat.text) -> None:
    """Check a campaign spec; print its counts, or every problem with file:line:column."""
    from orchestrator.campaign.expand import count

    counts = count(_load(spec))  # arithmetic: a million trials cost no memory here
    n_blocks = len(counts.blocks)
    if format is DataFormat.json:
        print(json.dumps({
            "spec": str(spec), "ok": True, "campaign": counts.campaign, "spec_hash": counts.spec_hash,
            "trials": counts.total, "cells": counts.cells, "blocks": dict(counts.blocks),
            "jobs": len(counts.jobs),
        }))  # fmt: skip
        return
    print(
        f"{spec}: ok: campaign {counts.campaign}: {counts.total} trials in "
        f"{counts.cells} cells, {n_blocks} block{'s' if n_blocks != 1 else ''} "
        f"({', '.join(f'{b} {n}' for b, n in counts.blocks.items())}), "
        f"{len(counts.jobs)} training jobs"
    )


@commands.command()
def expand(
    spec: SpecArgument,
    format: FormatOption = DataFormat.text,
    trials: Annotated[
        bool, typer.Option("--trials", help="Also list every trial with its key and seed.")
    ] = False,
) -> None:
    """Show the cells (block, policy, trained_on, object, condition, trials) of a campaign."""
    from orchestrator.campaign.expand import count, iter_cells, iter_trials

    loaded = _load(spec)
    counts = count(loaded)  # the header by arithmetic; cells and trials then stream out
    if format is DataFormat.json:
        _stream_json(loaded, counts, with_trials=trials)
        return
    out = Console(highlight=False)
    table = Table(title=f"{counts.campaign}  (spec {counts.spec_hash[:12]})")
    for column in ("block", "policy", "trained_on", "object", "condition"):
        table.add_column(column)
    table.add_column("trials", justify="right")
    for cell in iter_cells(loaded):
        table.add_row(
            cell.block,
            escape(cell.policy),  # variant names look like markup: policy[seed=1]
            cell.trained_on or "-",
            cell.object,
            cell.condition_label,
            str(cell.trials),
        )
    out.print(table)
    swept = {p: v for p, v in counts.variants.items() if v != [p]}
    for policy, names in swept.items():
        out.print(f"sweep {policy}: {len(names)} variants: {', '.join(names)}", markup=False)
    rl = [j for j in counts.jobs if j.kind == "rl"]
    if rl:
        jobs = Table(title="reinforcement-learning jobs")
        for column in ("job", "policy", "type", "objects", "timesteps", "seed"):
            jobs.add_column(column, no_wrap=column == "job")
        for j in rl:
            jobs.add_row(
                j.key, escape(", ".join(counts.job_policies.get(j.key, []))), j.policy_type or "-",
                ", ".join(j.params.get("objects") or ()),
                str((j.params.get("hyper") or {}).get("total_timesteps", "-")), str(j.seed),
            )  # fmt: skip
        out.print(jobs)
    blocks = ", ".join(f"{b} {n}" for b, n in counts.blocks.items())
    out.print(
        f"total {counts.total} trials ({blocks}); {len(counts.jobs)} training jobs", markup=False
    )
    if trials:
        # Plain lines, not a rich table, written as they come: a campaign may have 1M trials.
        sys.stdout.write("key\tseed\tblock\tpolicy\ttrained_on\tobject\tcondition\tindex\n")
        for t in iter_trials(loaded):
            sys.stdout.write(
                f"{t.key}\t{t.seed}\t{t.block}\t{t.policy}\t{t.trained_on or '-'}\t{t.object}"
                f"\t{t.condition_label}\t{t.index}\n"
            )


def _stream_json(spec: CampaignSpec, counts: Counts, *, with_trials: bool) -> None:
    """``Expansion.summary()``'s document, written entry by entry (constant memory)."""
    from orchestrator.campaign.expand import iter_cells, iter_trials, job_summaries, trial_summary

    write = sys.stdout.write
    head = {
        "campaign": counts.campaign,
        "spec_hash": counts.spec_hash,
        "total": counts.total,
        "blocks": counts.blocks,
        "training_jobs": len(counts.jobs),
    }
    write(json.dumps(head, indent=2)[:-2] + ',\n  "cells": [')
    for i, cell in enumerate(iter_cells(spec)):
        write(("," if i else "") + "\n    " + json.dumps(cell.to_dict()))
    write("\n  ]")
    tail = {"variants": counts.variants, "jobs": job_summaries(counts.jobs, counts.job_policies)}
    write(",\n" + json.dumps(tail, indent=2)[2:-2])
    if with_trials:
        write(',\n  "trials": [')
        for i, t in enumerate(iter_trials(spec)):
            write(("," if i else "") + "\n    " + json.dumps(trial_summary(t)))
        write("\n  ]")
    write("\n}\n")


@commands.command()
def schema() -> None:
    """Print the JSON Schema of campaign specs (for editor completion and checks)."""
    from orchestrator.campaign.spec import json_schema

    json.dump(json_schema(), sys.stdout, indent=2)
    sys.stdout.write("\n")
