"""The typer app ``graspcamp``.

Commands live in ``orchestrator.cli.app.*``; importing a module registers its
commands. ``main`` turns every deliberate error (``GraspcampError``,
``WorkerError``, ``ResultsError``) and click usage error into one clear line on
stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import importlib
import sys

import typer
from rich.console import Console
from rich.text import Text

from orchestrator.cli.app import root
from orchestrator.errors import GraspcampError
from results.errors import ResultsError
from workers.errors import WorkerError

app = root

# Modules whose import registers commands; a module that is not written yet is skipped.
COMMAND_MODULES = (
    "orchestrator.cli.campaign",
    "orchestrator.cli.training",
    "orchestrator.cli.execution",
    "orchestrator.cli.reports",
    "orchestrator.cli.service_commands",
    "orchestrator.cli.stations",
)

for _module in COMMAND_MODULES:
    try:
        importlib.import_module(_module)
    except ModuleNotFoundError as _e:
        if _e.name != _module:
            raise

_err = Console(stderr=True, highlight=False, soft_wrap=True)

DELIBERATE_ERRORS = (GraspcampError, WorkerError, ResultsError)

# typer >= 0.2x vendors click: its usage errors, Abort and Exit are its own classes.
try:
    from typer._click.exceptions import ClickException
    from typer.exceptions import Abort, Exit
except ImportError:  # pragma: no cover - older typer runs on click itself
    from click.exceptions import Abort, ClickException, Exit  # type: ignore[assignment]


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns (and exits with) the exit code."""
    command = typer.main.get_command(app)
    try:
        # Without standalone mode click returns (not raises) the code of typer.Exit(n).
        rv = command.main(args=argv, prog_name="graspcamp", standalone_mode=False)
    except DELIBERATE_ERRORS as e:
        _err.print(Text.assemble(("error: ", "bold red"), str(e)))
        sys.exit(2)
    except (Abort, KeyboardInterrupt):
        _err.print("aborted")
        sys.exit(130)
    except Exit as e:
        sys.exit(e.exit_code)
    except ClickException as e:
        e.show()
        sys.exit(2)
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
