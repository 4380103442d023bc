"""The one base exception of the ``workers`` package, its common subclasses, and its one
"did you mean"."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence


def close_matches(word: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    """The ``n`` candidates closest to ``word`` (difflib's ratio >= 0.6), closest first."""
    return difflib.get_close_matches(word, list(candidates), n=n, cutoff=0.6)


def _suggest(close: Sequence[str]) -> str:
    return "did you mean " + " or ".join(repr(c) for c in close) + "?"


def did_you_mean(word: str, candidates: Iterable[str], *, n: int = 1, choices: str = "known") -> str:
    """``did you mean 'x'?`` over the ``n`` closest candidates, else ``<choices>: a, b, ...``."""
    known = list(candidates)
    close = close_matches(word, known, n)
    return _suggest(close) if close else f"{choices}: " + ", ".join(known)


class WorkerError(Exception):
    """Base of every error raised on purpose by ``workers``.

    Attributes:
        hint: one sentence telling the user how to fix it (may be empty).
        exit_code: the CLI's exit code: 2 for bad input, 1 for a runtime failure.
    """

    exit_code = 2

    def __init__(self, message: str, *, hint: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        return f"{self.message} ({self.hint})" if self.hint else self.message


class UnknownIdError(WorkerError, KeyError):
    """An id that no registry knows; carries close matches for a 'did you mean'."""

    def __init__(self, kind: str, id_: str, suggestions: list[str], known: list[str]) -> None:
        self.kind = kind
        self.id = id_
        self.suggestions = suggestions
        self.known = known
        if suggestions:
            hint = _suggest(suggestions)
        else:
            hint = "known: " + ", ".join(known) if known else f"no {kind} is registered"
        super().__init__(f"unknown {kind} {id_!r}", hint=hint)

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return WorkerError.__str__(self)


class PhysicsError(WorkerError):
    """The simulation became unstable (NaN, warnings, exploding penetration).

    A trial that raises this is recorded as errored, never as a failed grasp.
    """

    exit_code = 1


class StationLostError(WorkerError):
    """A hardware station stopped answering mid-trial (heartbeat lost, disconnect).

    The trial is interrupted and re-queued; it is neither a failure nor an error.
    """

    exit_code = 1
