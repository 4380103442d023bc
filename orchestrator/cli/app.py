"""The typer app ``graspcamp``, composed from its command modules.

Each command module declares its commands on typers of its own: ``commands`` for
top-level commands and ``GROUP_COMMANDS`` for what it adds to a sub-command group
(``trial``, ``worker``...). ``build_app`` adds them explicitly, so no command
exists because some module happened to be imported. Command modules import only
typer and rich at module level: ray, mujoco, torch and sklearn are imported
inside the commands, so that ``graspcamp --help`` stays fast.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

from orchestrator.cli import campaign, execution, reports, service_commands, stations, training
from orchestrator.cli.options import ENVIRONMENT

COMMAND_MODULES = (campaign, training, execution, reports, service_commands, stations)

GROUP_HELP = {
    "results": "Import and export trial records.",
    "trial": "Inspect and rescore single trials.",
    "worker": "Start and list Ray worker nodes.",
    "artifacts": "Training artifacts (demonstrations, fitted policies).",
    "token": "API tokens of the HTTP service.",
    "station": "Hardware stations and the operator console.",
}

HELP = "Run robot-grasping trial campaigns: YAML spec -> trials on Ray -> MCAP logs -> reports."
EPILOG = (
    "Environment: " + "; ".join(f"{name}: {what}" for name, what in ENVIRONMENT.items()) + ". "
    "Exit codes: 0 success; 1 a runtime failure (Ray, the server or a station failed); "
    "2 bad input (spec, arguments, names); 130 interrupted."
)


def _print_version(value: bool) -> None:
    if value:
        from workers.provenance import software

        info = software()
        dirty = " (dirty)" if info["dirty"] else ""
        typer.echo(f"graspcamp {info['graspcamp']} (commit {info['commit']}{dirty}; "
                   f"mujoco {info['mujoco']}, ray {info['ray']}, python {info['python']})")  # fmt: skip
        raise typer.Exit()


def _options(
    version: Annotated[bool, typer.Option(
        "--version", callback=_print_version, is_eager=True,
        help="Print graspcamp's version, commit and engine versions, then exit.",
    )] = False,
    home: Annotated[Path | None, typer.Option(
        "--home", envvar="GRASPCAMP_HOME", show_envvar=True, show_default=False,
        help="State directory (store, trial logs, artifacts, reports); default ./runs.",
    )] = None,
) -> None:
    """Run robot-grasping trial campaigns: YAML spec -> trials on Ray -> MCAP logs -> reports."""
    if home is not None:
        # The store layout, Ray workers and a served head all read the home from here.
        os.environ["GRASPCAMP_HOME"] = str(home)


def build_app() -> typer.Typer:
    """The ``graspcamp`` app: every command module's commands, groups last."""
    root = typer.Typer(
        name="graspcamp", help=HELP, epilog=EPILOG, no_args_is_help=True,
        pretty_exceptions_enable=False, add_completion=False,
    )  # fmt: skip
    root.callback()(_options)
    groups = {name: typer.Typer(help=text, no_args_is_help=True) for name, text in GROUP_HELP.items()}
    for module in COMMAND_MODULES:
        root.add_typer(module.commands)
        for name, sub in module.GROUP_COMMANDS.items():
            groups[name].add_typer(sub)
    for name, group in groups.items():
        root.add_typer(group, name=name)
    return root
