"""The one base exception of the ``orchestrator`` package."""

from __future__ import annotations


class GraspcampError(Exception):
    """Base of every error raised on purpose by the orchestrator.

    The CLI prints ``str(error)`` as one line and exits with ``exit_code``: 2, bad input.

    Attributes:
        hint: how to fix it (may be empty).
    """

    exit_code = 2

    def __init__(self, message: str, *, hint: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        return f"{self.message} ({self.hint})" if self.hint else self.message


class RuntimeFailure(GraspcampError):
    """Something graspcamp depends on failed, not the input: Ray did not start, the
    server is unreachable or answered 5xx, a node did not join. The CLI exits with 1."""

    exit_code = 1
