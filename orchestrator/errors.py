"""The one base exception of the ``orchestrator`` package, and its one "did you mean"."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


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


def did_you_mean(word: str, candidates: Iterable[str], *, otherwise: str | None = None) -> str:
    """A ``did you mean 'x'?`` hint over the close candidates (at most three).

    When none is close: ``otherwise`` if given, else the choices (``expected one of: ...``,
    the first twelve), or ``""`` when there are none.
    """
    known = sorted(set(candidates))
    close = difflib.get_close_matches(word, known, n=3, cutoff=0.6)
    if close:
        return "did you mean " + " or ".join(repr(c) for c in close) + "?"
    if otherwise is not None:
        return otherwise
    if not known:
        return ""
    shown = ", ".join(known[:12]) + (", ..." if len(known) > 12 else "")
    return f"expected one of: {shown}"
