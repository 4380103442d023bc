"""``graspcamp validate``, ``graspcamp expand`` and ``graspcamp schema``.

None of them writes anything. A bad spec prints one line per problem on stderr
(``file:line:column: field.path: message (hint)``) and exits with code 2.
"""

from __future__ import annotations

import json
import sys
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from orchestrator.commands import root
from orchestrator.errors import GraspcampError

if TYPE_CHECKING:
    from orchestrator.expand import Expansion
    from orchestrator.spec import CampaignSpec

SpecArgument = Annotated[Path, typer.Argument(help="Campaign YAML file.", show_default=False)]


class OutputFormat(StrEnum):
    table = "table"
    json = "json"


def _load(path: Path) -> CampaignSpec:
    """The spec at ``path``; else every problem is printed on stderr and the command fails."""
    from orchestrator.spec import load
    from orchestrator.spec_errors import SpecError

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


def _expand(path: Path) -> Expansion:
    from orchestrator.expand import expand

    return expand(_load(path))


@root.command()
def validate(spec: SpecArgument) -> None:
    """Check a campaign spec; print its counts, or every problem with file:line:column."""
    expansion = _expand(spec)
    n_blocks = len(expansion.blocks)
    print(
        f"{spec}: ok: campaign {expansion.campaign}: {expansion.total} trials in "
        f"{len(expansion.cells)} cells, {n_blocks} block{'s' if n_blocks != 1 else ''} "
        f"({', '.join(f'{b} {n}' for b, n in expansion.blocks.items())}), "
        f"{len(expansion.jobs)} training jobs"
    )


@root.command()
def expand(
    spec: SpecArgument,
    format: Annotated[
        OutputFormat, typer.Option("--format", "-f", help="table, or json for scripts.")
    ] = OutputFormat.table,
    trials: Annotated[
        bool, typer.Option("--trials", help="Also list every trial with its key and seed.")
    ] = False,
) -> None:
    """Show the cells (block, policy, trained_on, object, condition, trials) of a campaign."""
    expansion = _expand(spec)
    if format is OutputFormat.json:
        json.dump(expansion.summary(with_trials=trials), sys.stdout, indent=2)
        sys.stdout.write("\n")
        return
    out = Console(highlight=False)
    table = Table(title=f"{expansion.campaign}  (spec {expansion.spec_hash[:12]})")
    for column in ("block", "policy", "trained_on", "object", "condition"):
        table.add_column(column)
    table.add_column("trials", justify="right")
    for cell in expansion.cells:
        table.add_row(
            cell.block,
            escape(cell.policy),  # variant names look like markup: policy[seed=1]
            cell.trained_on or "-",
            cell.object,
            cell.condition_label,
            str(cell.trials),
        )
    out.print(table)
    swept = {p: v for p, v in expansion.variants.items() if v != [p]}
    for policy, names in swept.items():
        out.print(f"sweep {policy}: {len(names)} variants: {', '.join(names)}", markup=False)
    rl = [j for j in expansion.jobs if j.kind == "rl"]
    if rl:
        jobs = Table(title="reinforcement-learning jobs")
        for column in ("job", "policy", "type", "objects", "timesteps", "seed"):
            jobs.add_column(column, no_wrap=column == "job")
        for j in rl:
            jobs.add_row(
                j.key, escape(", ".join(expansion.job_policies.get(j.key, []))), j.policy_type or "-",
                ", ".join(j.params.get("objects") or ()),
                str((j.params.get("hyper") or {}).get("total_timesteps", "-")), str(j.seed),
            )  # fmt: skip
        out.print(jobs)
    blocks = ", ".join(f"{b} {n}" for b, n in expansion.blocks.items())
    out.print(
        f"total {expansion.total} trials ({blocks}); {len(expansion.jobs)} training jobs",
        markup=False,
    )
    if trials:
        # Plain lines, not a rich table: a campaign may have 100k trials.
        lines = ["key\tseed\tblock\tpolicy\ttrained_on\tobject\tcondition\tindex"]
        lines += [
            f"{t.key}\t{t.seed}\t{t.block}\t{t.policy}\t{t.trained_on or '-'}\t{t.object}"
            f"\t{t.condition_label}\t{t.index}"
            for t in expansion.trials
        ]
        sys.stdout.write("\n".join(lines) + "\n")


@root.command()
def schema() -> None:
    """Print the JSON Schema of campaign specs (for editor completion and checks)."""
    from orchestrator.spec import json_schema

    json.dump(json_schema(), sys.stdout, indent=2)
    sys.stdout.write("\n")
