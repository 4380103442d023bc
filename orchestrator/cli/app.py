"""The CLI's command modules and the sub-command groups they share.

Each module registers its commands on ``root`` (top-level commands) or on one of
the groups below when imported; ``orchestrator.cli`` imports every module. Command modules import only typer and rich at module
level: ray, mujoco, torch and sklearn are imported inside the commands, so that
``graspcamp --help`` stays fast.
"""

from __future__ import annotations

import typer

root = typer.Typer(
    name="graspcamp",
    help="Run robot-grasping trial campaigns: YAML spec -> trials on Ray -> MCAP logs -> reports.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)

results_app = typer.Typer(help="Import and export trial records.", no_args_is_help=True)
trial_app = typer.Typer(help="Inspect and rescore single trials.", no_args_is_help=True)
worker_app = typer.Typer(help="Start and list Ray worker nodes.", no_args_is_help=True)
artifacts_app = typer.Typer(help="Training artifacts (demonstrations, fitted policies).", no_args_is_help=True)
token_app = typer.Typer(help="API tokens of the HTTP service.", no_args_is_help=True)
station_app = typer.Typer(help="Hardware stations and the operator console.", no_args_is_help=True)

GROUPS: dict[str, typer.Typer] = {
    "results": results_app,
    "trial": trial_app,
    "worker": worker_app,
    "artifacts": artifacts_app,
    "token": token_app,
    "station": station_app,
}

for _name, _group in GROUPS.items():
    root.add_typer(_group, name=_name)


def _print_version(value: bool) -> None:
    if value:
        from workers.provenance import software

        info = software()
        dirty = " (dirty)" if info["dirty"] else ""
        typer.echo(f"graspcamp {info['graspcamp']} (commit {info['commit']}{dirty}; "
                   f"mujoco {info['mujoco']}, ray {info['ray']}, python {info['python']})")  # fmt: skip
        raise typer.Exit()


@root.callback()
def _options(
    version: bool = typer.Option(
        False, "--version", callback=_print_version, is_eager=True,
        help="Print graspcamp's version, commit and engine versions, then exit.",
    ),
) -> None:
    """Run robot-grasping trial campaigns: YAML spec -> trials on Ray -> MCAP logs -> reports."""
