"""The entry point of the console script ``graspcamp``.

``main`` turns every deliberate error (``GraspcampError``, ``WorkerError``,
``ResultsError``) and every usage error into one clear line on stderr, never a
traceback, and exits with the error's code: 2 for bad input (a spec, an
argument, a name), 1 for a runtime failure (Ray, the server or a station
failed), 130 when interrupted.
"""

from __future__ import annotations

import sys

import typer
from rich.console import Console
from rich.text import Text

from orchestrator.cli.app import build_app
from orchestrator.errors import GraspcampError
from results.errors import ResultsError
from workers.errors import WorkerError

app = build_app()

_err = Console(stderr=True, highlight=False, soft_wrap=True)

DELIBERATE_ERRORS = (GraspcampError, WorkerError, ResultsError)
BAD_INPUT = 2


def main(argv: list[str] | None = None) -> int:
    """Run ``graspcamp`` with ``argv`` (default: the process's); exits with the exit code."""
    command = typer.main.get_command(app)
    try:
        # Without standalone mode click returns (not raises) the code of typer.Exit(n).
        rv = command.main(args=argv, prog_name="graspcamp", standalone_mode=False)
    except DELIBERATE_ERRORS as e:
        _err.print(Text.assemble(("error: ", "bold red"), str(e)))
        sys.exit(getattr(e, "exit_code", BAD_INPUT))
    except (typer.Abort, KeyboardInterrupt):
        _err.print("aborted")
        sys.exit(130)
    except typer.Exit as e:
        sys.exit(e.exit_code)
    except typer.TyperException as e:  # a usage error: unknown option, bad value...
        show = getattr(e, "show", None)
        if callable(show):
            show()
        else:
            _err.print(Text.assemble(("error: ", "bold red"), str(e)))
        sys.exit(getattr(e, "exit_code", BAD_INPUT))
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
